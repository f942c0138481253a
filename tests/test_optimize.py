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
    """20 deg up / 15 deg down at full stick (Cessna 172 travel, REFERENCES.md)."""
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


@pytest.mark.parametrize("patch, location", [
    ({"variables": {"points.ZZ.at.x": {"min": 0, "max": 1}}}, "variables.points.ZZ.at.x"),
    ({"variables": {"points.C.at.x": {"min": 1, "max": 0}}}, "variables.points.C.at.x"),
    ({"targets": [{"response": "q:nobody@0", "value": 0}]}, "response q:nobody@0"),
])
def test_cli_optimize_bad_input(tmp_path, capsys, patch, location):
    p = tmp_path / "o.yaml"
    p.write_text(yaml.safe_dump(OPT | patch))
    assert main(["optimize", str(SEED), str(p), "-o", str(tmp_path / "out.yaml")]) == 2
    assert location in capsys.readouterr().err
    assert not (tmp_path / "out.yaml").exists()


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
