"""Hard-point optimisation: the optimised model, solved again independently (Newton
path, hand-built transmission angle), meets the targets and the constraints."""
from pathlib import Path

import numpy as np
import pytest
import yaml

import aerolink as al
from aerolink.cli import main
from aerolink.optimize import OptFile, optimize
from refgeom import unit

SEED = Path(__file__).resolve().parents[1] / "examples" / "aileron.yaml"
OPT = {"driver": "roll_input",
       "variables": {"points.C.at.x": {"min": -70, "max": -30}, "points.C.at.y": {"min": 2540, "max": 2580}},
       "targets": [{"response": "q:aileron_r@15", "value": -20}, {"response": "q:aileron_r@-15", "value": 15}]}


def test_targets_met_cessna_travel():
    """20 deg up / 15 deg down at full stick (Cessna 172 travel, docs/references.md)."""
    res = optimize(al.load(SEED), OptFile.model_validate(OPT))
    assert res.success
    r = al.sweep(res.model, "roll_input", [-15.0, 15.0], method="newton")
    assert np.allclose(r.coordinate("aileron_r"), [15.0, -20.0], atol=1e-4)


def test_binding_constraint_is_respected():
    opt = OPT | {"constraints": [{"response": "min(transmission:CD)", "min": 75.0}]}
    m = al.load(SEED)
    res = optimize(m, OptFile.model_validate(opt))
    # the transmission angle of CD by hand over the travel: asin |rod . pin direction| at D
    r = al.sweep(res.model, "roll_input", np.linspace(-15, 15, 41), method="newton")
    j = res.model.bodies["aileron_r"].joint
    C, D = r.point("C"), r.point("D")
    w = np.cross(unit(j.axis), D - np.asarray(j.origin))
    mu = np.degrees(np.arcsin(np.abs(np.einsum("ni,ni->n", C - D, w)) /
                              (np.linalg.norm(C - D, axis=1) * np.linalg.norm(w, axis=1))))
    assert mu.min() >= 75.0 - 1e-3
    assert abs(res.responses["min(transmission:CD)"] - 75.0) < 1e-3      # it binds


def _line(text: str, needle: str) -> int:
    """1-based line of the first line of text holding needle (found here, not by aerolink)."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


TRAVEL = {"driver": "roll_input", "from": -15, "to": 15, "steps": 31}


@pytest.mark.parametrize("patch, location, needle", [
    ({"variables": {"points.ZZ.at.x": {"min": 0, "max": 1}}}, "variables.points.ZZ.at.x", "points.ZZ.at.x"),
    ({"variables": {"points.C.at.x": {"min": 1, "max": 0}}}, "variables.points.C.at.x", "points.C.at.x"),
    ({"targets": [{"response": "q:nobody@0", "value": 0}]}, "targets.0.response", "q:nobody@0"),
    ({"targets": [{"response": "q:aileron_r@1.2.3", "value": 0}]}, "targets.0.response", "1.2.3"),
    ({"targets": [{"response": "q:aileron_r@1e999", "value": 0}]}, "targets.0.response", "1e999"),
    ({"driver": "nobody"}, "driver", "nobody"),
    ({"driver": None, "travel": TRAVEL | {"driver": "nobody"}}, "travel.driver", "nobody"),
    ({"travel": TRAVEL | {"driver": "other"}}, "driver", "driver: roll_input"),
    ({"driver": None}, "travel", "targets:"),          # a missing key: the line of the mapping lacking it
    ({"travel": TRAVEL | {"steps": 10 ** 10}}, "travel.steps", "steps"),
    ({"targets": [{"response": "max(q:aileron_r)", "value": 15}]}, "targets.0.response", "max(q:aileron_r)"),
    ({"constraints": [{"response": "max(q:aileron_r)"}]}, "constraints.0", "max(q:aileron_r)"),
])
def test_cli_optimize_bad_input(tmp_path, capsys, patch, location, needle):
    """One line naming the file, the line of the entry (found in the text here) and the entry."""
    p = tmp_path / "o.yaml"
    text = yaml.safe_dump({k: v for k, v in (OPT | patch).items() if v is not None}, width=1000)
    p.write_text(text)
    assert main(["optimize", str(SEED), str(p), "-o", str(tmp_path / "out.yaml")]) == 2
    err = capsys.readouterr().err
    assert f"{p}:{_line(text, needle)}: {location}" in err and err.count("\n") == 1, err
    assert not (tmp_path / "out.yaml").exists()


def test_min_and_max_are_over_the_travel():
    """The driven coordinate is the driver's value, so its min and max over the travel are the
    travel's ends (not +-1 driver unit); the aileron's are those of a Newton sweep over the grid."""
    from aerolink.optimize import evaluate
    from aerolink.study import Travel

    m = al.load(SEED)
    travel = Travel.model_validate({"driver": "roll_input", "from": -12, "to": 14, "steps": 27})
    r = evaluate(m, "roll_input", ["max(q:stick)", "min(q:stick)", "max(q:aileron_r)", "min(q:aileron_r)"], travel)
    assert r["max(q:stick)"] == pytest.approx(14.0, abs=1e-12)
    assert r["min(q:stick)"] == pytest.approx(-12.0, abs=1e-12)
    q = al.sweep(m, "roll_input", np.linspace(-12, 14, 27), method="newton").coordinate("aileron_r")
    assert r["max(q:aileron_r)"] == pytest.approx(q.max(), abs=1e-9)
    assert r["min(q:aileron_r)"] == pytest.approx(q.min(), abs=1e-9)


def test_targets_on_the_extremes_over_the_travel():
    """Targets on max/min of the aileron over the travel only (no @ value): the optimised model,
    swept by Newton over the travel, reaches 15 deg down and 20 deg up at its ends."""
    opt = {k: v for k, v in OPT.items() if k != "driver"} | {
        "travel": TRAVEL, "targets": [{"response": "max(q:aileron_r)", "value": 15},
                                      {"response": "min(q:aileron_r)", "value": -20}]}
    res = optimize(al.load(SEED), OptFile.model_validate(opt))
    assert res.success
    q = al.sweep(res.model, "roll_input", np.linspace(-15, 15, 31), method="newton").coordinate("aileron_r")
    assert q.max() == pytest.approx(15.0, abs=1e-4) and q.min() == pytest.approx(-20.0, abs=1e-4)


def test_not_converged_is_explicit(tmp_path, capsys, monkeypatch):
    """Stopped at the iteration limit (one SLSQP iteration from a start far from the targets):
    the result says so (success False, the targets not met), and the command exits 3."""
    import aerolink.optimize

    monkeypatch.setattr(aerolink.optimize, "MAX_ITERATIONS", 1)
    opt = OPT | {"variables": {"points.C.at.x": {"min": -70, "max": -60}, "points.C.at.y": {"min": 2540, "max": 2545}}}
    res = optimize(al.load(SEED), OptFile.model_validate(opt))
    q = al.sweep(res.model, "roll_input", [-15.0, 15.0], method="newton").coordinate("aileron_r")
    assert not res.success and "limit" in res.message.lower()
    assert np.max(np.abs(q - [15.0, -20.0])) > 0.01
    p = tmp_path / "o.yaml"
    p.write_text(yaml.safe_dump(opt))
    assert main(["optimize", str(SEED), str(p), "-o", str(tmp_path / "out.yaml")]) == 3
    assert capsys.readouterr().out.startswith("not converged")


def test_cli_optimize_writes_the_model(tmp_path):
    p = tmp_path / "o.yaml"
    p.write_text(yaml.safe_dump(OPT))
    out = tmp_path / "out.yaml"
    assert main(["optimize", str(SEED), str(p), "-o", str(out), "--json"]) == 0
    m = al.load(out)
    assert m.points["C"].at != al.load(SEED).points["C"].at


def test_recovers_a_known_geometry_from_its_own_travel():
    """Move C to a known place, take that linkage's deflections at full stick both ways and
    its gearing at neutral as targets, start from the seed: the optimiser finds that C."""
    m = al.load(SEED)
    known = np.asarray(m.points["C"].at) + [-6.0, 4.0, 0.0]
    d = m.to_dict()
    d["points"]["C"]["at"] = known.tolist()
    r = al.sweep(al.model_from_dict(d), "roll_input", [-15.0, 0.0, 15.0], method="newton")
    q, qd = r.coordinate("aileron_r"), r.qd[:, r.coordinates.index("aileron_r")]
    opt = OPT | {"targets": [{"response": "q:aileron_r@15", "value": float(q[2])},
                             {"response": "q:aileron_r@-15", "value": float(q[0])},
                             {"response": "qd:aileron_r@0", "value": float(qd[1]), "scale": 0.01}]}
    res = optimize(m, OptFile.model_validate(opt))
    assert res.success
    assert np.allclose(res.model.points["C"].at[:2], known[:2], atol=1e-3)     # mm
