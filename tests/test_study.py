"""Monte Carlo studies: each sample equals the same variant built as its own model
and solved by the Newton path (an independent route); failures are counted, kept."""
from pathlib import Path

import numpy as np
import pytest
import yaml

import aerolink as al
from aerolink import statics
from aerolink.cli import main
from aerolink.study import StudyFile, run_study

SEED = Path(__file__).resolve().parents[1] / "examples" / "aileron.yaml"
STUDY = {"samples": 40, "seed": 3, "travel": {"driver": "roll_input", "from": -10, "to": 10, "steps": 21},
         "parameters": {"points.C.at": {"tolerance": 0.3}, "constraints.CD.length": {"tolerance": 0.5,
                                                                                   "distribution": "uniform"},
                        "bodies.aileron_r.joint.axis": {"tolerance": 0.2}},
         "responses": ["q:aileron_r@10", "qd:aileron_r@0", "min(q:aileron_r)", "max(toggle:CD)"]}


def variant_model(m, t, i):
    """Sample i of a study table as a model of its own (rods at their nominal lengths),
    and the varied aileron_r axis."""
    from aerolink.rotations import perpendiculars, unit

    u0 = unit(np.asarray(m.bodies["aileron_r"].joint.axis))
    e1, e2 = perpendiculars(u0)
    d = m.to_dict()
    for rod in d["constraints"]:
        d["constraints"][rod]["length"] = m.rod_length(rod)
    d["points"]["C"]["at"] = (np.asarray(m.points["C"].at) + [t[f"points.C.at.{a}"][i] for a in "xyz"]).tolist()
    d["constraints"]["CD"]["length"] = m.rod_length("CD") + t["constraints.CD.length"][i]
    a, b = np.radians(t["bodies.aileron_r.joint.axis.tilt1"][i]), np.radians(t["bodies.aileron_r.joint.axis.tilt2"][i])
    u = u0 + a * e1 + b * e2
    d["bodies"]["aileron_r"]["joint"]["axis"] = u.tolist()
    return al.model_from_dict(d), unit(u)


def test_samples_equal_separate_models():
    m = al.load(SEED)
    res = run_study(m, StudyFile.model_validate(STUDY))
    t = res.table
    for i in (0, 7, 39):
        ref = al.sweep(variant_model(m, t, i)[0], "roll_input", np.linspace(-10, 10, 21), method="newton")
        q = ref.coordinate("aileron_r")
        assert np.isclose(t["q:aileron_r@10"][i], q[-1], atol=1e-9)
        assert np.isclose(t["qd:aileron_r@0"][i], ref.qd[10, ref.coordinates.index("aileron_r")], atol=1e-9)
        assert np.isclose(t["min(q:aileron_r)"][i], q.min(), atol=1e-9)
    s = res.summary["responses"]["q:aileron_r@10"]
    assert s["min"] <= s["p00135"] <= s["mean"] <= s["p99865"] <= s["max"]
    assert set(s["src"]) == {"points.C.at.x", "points.C.at.y", "points.C.at.z", "constraints.CD.length",
                             "bodies.aileron_r.joint.axis.tilt1", "bodies.aileron_r.joint.axis.tilt2"}


def test_failed_samples_are_counted_and_kept():
    study = dict(STUDY, parameters={"constraints.CD.length": {"tolerance": 150.0, "distribution": "uniform"}},
                 samples=60)
    res = run_study(al.load(SEED), StudyFile.model_validate(study))
    f = res.table["failed"]
    assert 0 < f.sum() < 60 and res.summary["failed"] == f.sum()
    assert np.isnan(res.table["q:aileron_r@10"][f]).all() and np.isfinite(res.table["q:aileron_r@10"][~f]).all()
    assert len(res.table["q:aileron_r@10"]) == 60


def _line(text: str, needle: str) -> int:
    """1-based line of the first line of text holding needle (found here, not by aerolink)."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.mark.parametrize("responses, samples", [(["q:aileron_r@10", "max(toggle:CD)"], 400),
                                                (["max(force:CD)"], 60)])
def test_samples_that_make_no_model_count_as_failed(responses, samples):
    """CD uniform within +-1400 mm of its 652.9 mm: a quarter of the samples have a length of zero
    or less, which makes no model; they are failed, not the end of the study.  The others fail
    exactly when some travel position cannot meet the length: C moves as in the nominal sweep
    (nothing before CD changes), and the distance from C to the circle D turns on ranges over
    base -+ sqrt(a^2 + b^2) (the RSSR terms of refgeom).  Some negative lengths lie inside that
    window in size: a kernel that lost the sign would assemble them."""
    from refgeom import rssr_terms

    m = al.load(SEED)
    study = dict(STUDY, samples=samples, responses=responses,
                 parameters={"constraints.CD.length": {"tolerance": 1400.0, "distribution": "uniform"}})
    res = run_study(m, StudyFile.model_validate(study))
    L = m.rod_length("CD") + res.table["constraints.CD.length"]
    C = al.sweep(m, "roll_input", np.linspace(-10, 10, 21), method="newton").point("C")
    j = m.bodies["aileron_r"].joint
    a, b, base = np.array([rssr_terms(j.origin, j.axis, m.points["D"].at, c) for c in C]).T
    meets = np.all((L[:, None] ** 2 >= base - np.hypot(a, b)) & (L[:, None] ** 2 <= base + np.hypot(a, b)), axis=1)
    expected = (L <= 0) | ~meets
    assert (L <= 0).any() and meets.any() and ((L <= 0) & meets).any()
    assert np.array_equal(res.table["failed"], expected) and res.summary["failed"] == expected.sum()
    for name in responses:
        assert np.isnan(res.table[name][expected]).all() and np.isfinite(res.table[name][~expected]).all()


def _builds(model, draws, i) -> bool:
    """Whether sample i of draws makes a model: the variant built here and validated."""
    d = model.to_dict()
    for rod, c in d["constraints"].items():
        if c["type"] == "rod":
            c["length"] = model.rod_length(rod)
    for kind, name, value in draws:
        v = value[i].tolist()
        if kind == "point":
            d["points"][name]["at"] = v
        elif kind == "length":
            d["constraints"][name]["length"] = v
        else:
            d["bodies"][name]["joint"]["axis"] = v
    try:
        al.model_from_dict(d)
    except al.ModelError:
        return False
    return True


def test_the_failed_samples_are_those_that_make_no_model():
    """Hand-made samples, each breaking one rule of the model (or none), flagged as the model
    validation of each variant says: lengths of zero or less, non-finite values, a size that
    overflows, a zero axis, the trailing edge on the hinge axis or moving horizontally, and the
    two points of a revolute closure apart."""
    from aerolink.study import _invalid

    m = al.load(SEED)
    n = 12
    good_axis, good_te = np.array(m.bodies["aileron_r"].joint.axis), np.array(m.points["TE_r"].at)
    axis, te = np.tile(good_axis, (n, 1)), np.tile(good_te, (n, 1))
    length, c = np.full(n, 600.0), np.tile(np.array(m.points["C"].at), (n, 1))
    length[1], length[2], length[3] = 0.0, -600.0, np.inf
    c[4] = [1e200, 0, 0]                          # finite, but the model's size overflows
    c[5] = [np.nan, 0, 0]
    c[6] = [1e10, -1e10, 5]                       # far, and valid
    axis[7], axis[8], axis[9] = [0, 0, 0], [1, 0, 0], [0, 0, 1]   # zero; TE on the hinge; TE moving horizontally
    te[10] = [600, 2580, 5]                       # the lever from the hinge is vertical: TE moves horizontally
    te[11] = [600, 2590, 0]                       # on the hinge axis
    draws = [("length", "CD", length), ("point", "C", c), ("axis", "aileron_r", axis), ("point", "TE_r", te)]
    expected = np.array([not _builds(m, draws, i) for i in range(n)])
    assert expected.tolist() == [False] + [True] * 5 + [False] + [True] * 5     # each rule bites
    assert np.array_equal(_invalid(m, draws), expected)
    bricard = al.load(SEED.parent / "iftomm" / "a04_bricard.yaml")
    p5 = np.array([[0, 0, 1], [0, 0, 1 + 1e-3], [0, 0, 1 + 1e-12]], dtype=float)
    draws = [("point", "P5", p5)]
    expected = np.array([not _builds(bricard, draws, i) for i in range(3)])
    assert expected.tolist() == [False, True, False]
    assert np.array_equal(_invalid(bricard, draws), expected)


@pytest.mark.parametrize("patch, location, needle", [
    ({"parameters": {"points.ZZ.at": {"tolerance": 1}}}, "parameters.points.ZZ.at", "points.ZZ.at"),
    ({"responses": ["q:aileron_r@3.3"]}, "responses.q:aileron_r@3.3", "q:aileron_r@3.3"),
    ({"responses": ["q:nobody@0"]}, "responses.q:nobody@0", "q:nobody@0"),
    ({"responses": ["q:aileron_r@1.2.3"]}, "responses.q:aileron_r@1.2.3", "1.2.3"),
    ({"travel": STUDY["travel"] | {"driver": "nobody"}}, "travel.driver", "driver: nobody"),
    ({"parameters": {"points.C.at": {"levels": [0, 1]}}, "samples": None}, "parameters.points.C.at.levels",
     "levels:"),
    ({"seed": -1}, "seed", "seed:"),
    ({"seed": True}, "seed", "seed:"),
    ({"seed": 2.0}, "seed", "seed:"),
    ({"samples": 10 ** 9}, "samples", "samples:"),
    ({"travel": STUDY["travel"] | {"steps": 10 ** 10}}, "travel.steps", "steps:"),
    ({"design": "sobol", "samples": 2 ** 21}, "samples", "samples:"),        # 2^21 (6 + 2) rows
    ({"design": "nope"}, "design", "design:"),
])
def test_cli_study_bad_input(tmp_path, capsys, patch, location, needle):
    """One line naming the file, the line of the entry (found in the text here) and the entry,
    for problems of the file itself and for those found against the model."""
    p = tmp_path / "s.yaml"
    text = yaml.safe_dump({k: v for k, v in (STUDY | patch).items() if v is not None}, width=1000)
    p.write_text(text)
    assert main(["study", str(SEED), str(p), "-o", str(tmp_path / "o.parquet")]) == 2
    err = capsys.readouterr().err
    assert f"{p}:{_line(text, needle)}: {location}: " in err and err.count("\n") == 1, err
    assert not (tmp_path / "o.parquet").exists()


@pytest.mark.parametrize("study, message", [
    (STUDY | {"samples": 10 ** 9}, "samples: must be from 2 to 10,000,000 samples per study (got 1000000000)"),
    # ten parameters of ten levels each: 10^10 rows, counted without overflow
    ({"travel": STUDY["travel"], "responses": ["q:aileron_r@10"],
      "parameters": {f"points.{p}.at": {"levels": [[i, 0, 0] for i in range(10)]}
                       for p in ("A", "B", "C", "D", "E", "F", "A1", "B1", "C1", "D1")}},
     "parameters: a full factorial of these levels has 10,000,000,000 samples; at most 10,000,000"),
    # 2^65 rows: beyond int64, were the level counts multiplied in numpy
    ({"travel": STUDY["travel"], "responses": ["q:aileron_r@10"],
      "parameters": {f"constraints.{r}.length": {"levels": list(range(2 ** 13))}
                       for r in ("AB", "CD", "EF", "A1B1", "C1D1")}},
     f"has {2 ** 65:,} samples"),
    (STUDY | {"samples": 10 ** 7, "responses": [f"q:aileron_r@{v}" for v in range(-10, 11)]},
     "samples: 10,000,000 samples x 27 columns (parameters and responses) make 270,000,000 table entries; "
     "at most 200,000,000"),
])
def test_sizes_beyond_the_limits_are_refused_before_allocating(study, message):
    """The limits are checked on the file alone: validation allocates next to nothing (a bound on
    memory, measured with tracemalloc, which numpy reports to)."""
    import tracemalloc

    from pydantic import ValidationError

    from aerolink.model import error_from_validation

    tracemalloc.start()
    try:
        with pytest.raises(ValidationError) as e:
            StudyFile.model_validate(study)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert message in str(error_from_validation(e.value))
    assert peak < 50e6           # bytes


def test_cli_study_writes_parquet_and_summary(tmp_path):
    import json

    import pandas as pd

    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(STUDY))
    assert main(["study", str(SEED), str(p), "-o", str(tmp_path / "o.parquet"), "--summary",
                 str(tmp_path / "s.json")]) == 0
    df = pd.read_parquet(tmp_path / "o.parquet")
    assert len(df) == 40 and "q:aileron_r@10" in df and "failed" in df
    assert set(json.loads((tmp_path / "s.json").read_text())["responses"]) == set(STUDY["responses"])


def test_latin_hypercube_fills_every_stratum():
    """design: lhs -- each uniform parameter has exactly one sample in each of the S equal bins."""
    study = StudyFile.model_validate(STUDY | {"design": "lhs", "samples": 50})
    x = run_study(al.load(SEED), study).table["constraints.CD.length"]
    bins = np.floor((x + 0.5) / 1.0 * 50).astype(int)         # uniform on [-0.5, 0.5]
    assert sorted(bins) == list(range(50))


def test_dask_cluster_gives_the_same_samples(tmp_path):
    """The chunks spread over a local Dask cluster of two processes give the serial result."""
    import pandas as pd

    pytest.importorskip("distributed")
    p = tmp_path / "s.yaml"
    from aerolink.study import STUDY_CHUNK_ROWS

    steps = 101
    assert 1200 > STUDY_CHUNK_ROWS // steps                            # two chunks
    p.write_text(yaml.safe_dump(STUDY | {"samples": 1200, "travel": STUDY["travel"] | {"steps": steps}}))
    assert main(["study", str(SEED), str(p), "-o", str(tmp_path / "serial.parquet")]) == 0
    assert main(["study", str(SEED), str(p), "-o", str(tmp_path / "dask.parquet"), "--workers", "2"]) == 0
    a, b = pd.read_parquet(tmp_path / "serial.parquet"), pd.read_parquet(tmp_path / "dask.parquet")
    pd.testing.assert_frame_equal(a, b)
    assert main(["study", str(SEED), str(p), "-o", str(tmp_path / "x.parquet"), "--scheduler",
                 "tcp://127.0.0.1:1"]) == 2


def test_study_report_has_histograms_and_tornado(tmp_path):
    import re

    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(STUDY))
    out = tmp_path / "study.html"
    assert main(["study", str(SEED), str(p), "-o", str(tmp_path / "o.parquet"), "--report", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src=", text)
    for i in range(len(STUDY["responses"])):
        assert f'id="hist{i}"' in text
    assert 'id="tornado0"' in text


def test_transmission_response_equals_the_variant_by_hand():
    """min(transmission:CD) of a sample equals asin |rod . pin direction| of that variant,
    computed by hand from the Newton solution of its own model."""
    study = dict(STUDY, responses=["min(transmission:CD)"], samples=5)
    m = al.load(SEED)
    t = run_study(m, StudyFile.model_validate(study)).table
    i = 3
    model, u = variant_model(m, t, i)
    ref = al.sweep(model, "roll_input", np.linspace(-10, 10, 21), method="newton")
    C, D = ref.point("C"), ref.point("D")
    w = np.cross(u, D - np.asarray(m.bodies["aileron_r"].joint.origin))
    mu = np.degrees(np.arcsin(np.abs(np.einsum("ni,ni->n", C - D, w)) /
                              (np.linalg.norm(C - D, axis=1) * np.linalg.norm(w, axis=1))))
    assert np.isclose(t["min(transmission:CD)"][i], mu.min(), atol=1e-9)


def test_loads_responses_equal_the_statics_of_each_variant():
    """max(force:CD) and effort@10 of a sample equal aerolink loads on that variant built
    as its own model (rod lengths fixed at nominal, then the CD tolerance)."""
    study = dict(STUDY, samples=4, responses=["max(force:CD)", "effort:roll_input@10", "min(hinge_moment:right)"])
    m = al.load(SEED)
    t = run_study(m, StudyFile.model_validate(study)).table
    for i in (0, 3):
        ref = statics.loads(variant_model(m, t, i)[0], "roll_input", np.linspace(-10, 10, 21))
        assert np.isclose(t["max(force:CD)"][i], ref.force["CD"].max(), rtol=1e-9)
        assert np.isclose(t["effort:roll_input@10"][i], ref.effort["roll_input"][-1], rtol=1e-9)
        assert np.isclose(t["min(hinge_moment:right)"][i], ref.hinge_moment["right"].min(), rtol=1e-9)


FACTORIAL = {"travel": {"driver": "roll_input", "from": -10, "to": 10, "steps": 21},
             "parameters": {"constraints.CD.length": {"levels": [-0.5, 0.0, 0.5]},
                            "points.C.at": {"levels": [[0, 0, 0], [0, 0.4, 0]]}},
             "responses": ["q:aileron_r@10"]}


def test_full_factorial_rows_and_main_effects():
    """Every combination of levels once; the first-order indices are the variances of the
    level means (computed here from separately solved models) over the total variance."""
    m = al.load(SEED)
    res = run_study(m, StudyFile.model_validate(FACTORIAL))
    t = res.table
    assert res.summary["samples"] == 6 and res.summary["design"] == "factorial"
    combos = {(round(float(a), 9), round(float(b), 9)) for a, b in zip(t["constraints.CD.length"], t["points.C.at.y"])}
    assert combos == {(a, b) for a in (-0.5, 0.0, 0.5) for b in (0.0, 0.4)}
    y = []
    for L, dy in zip(t["constraints.CD.length"], t["points.C.at.y"]):
        d = m.to_dict()
        for rod in d["constraints"]:
            d["constraints"][rod]["length"] = m.rod_length(rod)
        d["constraints"]["CD"]["length"] = m.rod_length("CD") + L
        d["points"]["C"]["at"] = (np.asarray(m.points["C"].at) + [0, dy, 0]).tolist()
        y.append(al.sweep(al.model_from_dict(d), "roll_input", [10.0], method="newton").coordinate("aileron_r")[0])
    y = np.array(y)
    assert np.allclose(t["q:aileron_r@10"], y, atol=1e-9)
    s = res.summary["responses"]["q:aileron_r@10"]["sobol_first"]
    for path, col in (("constraints.CD.length", "constraints.CD.length"), ("points.C.at", "points.C.at.y")):
        means = [y[t[col] == v].mean() for v in np.unique(t[col])]
        assert np.isclose(s[path], np.var(means) / np.var(y), rtol=1e-9)
    assert 0.99 < sum(s.values()) <= 1.0 + 1e-9          # nearly additive over these small offsets


def test_sobol_indices_of_a_nearly_linear_response():
    """For a response linear in independent inputs the first-order (and total) Sobol index of
    each input is its squared standardised regression coefficient: two routes, one answer."""
    study = dict(STUDY, samples=1024, design="sobol", responses=["q:aileron_r@10"])
    s = run_study(al.load(SEED), StudyFile.model_validate(study)).summary["responses"]["q:aileron_r@10"]
    first, total, src = s["sobol_first"], s["sobol_total"], s["src"]
    assert set(first) == set(src)
    for k in src:
        assert abs(first[k] - src[k] ** 2) < 0.03, (k, first[k], src[k] ** 2)
        assert abs(total[k] - src[k] ** 2) < 0.03, (k, total[k], src[k] ** 2)
    assert abs(sum(first.values()) - 1.0) < 0.05


@pytest.mark.parametrize("patch, message", [
    ({"parameters": {"constraints.CD.length": {"tolerance": 0.5, "levels": [0, 1]}}}, "either a 'tolerance' or"),
    ({"design": "sobol", "samples": 100}, "power of 2"),
    ({"design": "factorial"}, "needs 'levels'"),
    ({"parameters": {"constraints.CD.length": {"levels": [0, 1]}, "points.C.at": {"tolerance": 0.3}}}, "'levels' make"),
    ({"parameters": {"points.C.at": {"levels": [0, 1]}}, "samples": None}, "parameters.points.C.at.levels"),
    ({"responses": ["max(force:ZZ)"]}, "unknown column"),
])
def test_bad_designs(tmp_path, capsys, patch, message):
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(STUDY | patch))
    assert main(["study", str(SEED), str(p), "-o", str(tmp_path / "o.parquet")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_model_report_carries_the_study(tmp_path):
    """aerolink report --study: the model report gains the study's histograms and a tornado
    chart with the factorial design's first-order Sobol indices beside the regression ones."""
    import re

    p = tmp_path / "f.yaml"
    p.write_text(yaml.safe_dump(FACTORIAL))
    out = tmp_path / "r.html"
    assert main(["report", str(SEED), "-o", str(out), "--t-end", "0.5", "--study", str(p)]) == 0
    text = out.read_text(encoding="utf-8")
    assert "<h2>Tolerance study</h2>" in text and 'id="hist0"' in text and 'id="tornado0"' in text
    assert "first-order Sobol index" in text and "factorial design" in text
    assert not re.search(r"<script[^>]+src=", text)


def test_zero_tolerances_reproduce_the_nominal_model():
    study = dict(STUDY, samples=5, parameters={k: {"tolerance": 0} for k in STUDY["parameters"]},
                 responses=["q:aileron_r@10", "min(q:aileron_r)", "max(force:CD)"])
    m = al.load(SEED)
    res = run_study(m, StudyFile.model_validate(study))
    grid = np.linspace(-10, 10, 21)
    nominal = al.sweep(m, "roll_input", grid).coordinate("aileron_r")
    assert np.all(res.table["q:aileron_r@10"] == nominal[-1])
    assert np.all(res.table["min(q:aileron_r)"] == nominal.min())
    assert np.all(res.table["max(force:CD)"] == statics.loads(m, "roll_input", grid).force["CD"].max())
    assert res.summary["responses"]["q:aileron_r@10"]["std"] < 1e-12       # deg (the mean of equal values rounds)


def test_mean_and_spread_against_an_independent_monte_carlo():
    """The study's mean and standard deviation of q:aileron_r@10 against a Monte Carlo written
    here: its own random draws of the hole C (normal, 3 sigma = 0.6 mm), each variant built as a
    model and solved by Newton.  Within sampling error (4 standard errors)."""
    study = dict(STUDY, samples=4000, parameters={"points.C.at": {"tolerance": 0.6}}, responses=["q:aileron_r@10"])
    m = al.load(SEED)
    s = run_study(m, StudyFile.model_validate(study)).summary["responses"]["q:aileron_r@10"]
    rng = np.random.default_rng(12345)
    y = []
    for _ in range(300):
        d = m.to_dict()
        for rod in d["constraints"]:
            d["constraints"][rod]["length"] = m.rod_length(rod)
        d["points"]["C"]["at"] = (np.asarray(m.points["C"].at) + rng.normal(0.0, 0.2, 3)).tolist()
        y.append(al.sweep(al.model_from_dict(d), "roll_input", [10.0], method="newton").coordinate("aileron_r")[0])
    y = np.array(y)
    se = y.std(ddof=1) / np.sqrt(len(y))
    assert abs(s["mean"] - y.mean()) < 4 * np.hypot(se, s["std"] / np.sqrt(4000))
    assert abs(s["std"] / y.std(ddof=1) - 1.0) < 4 * np.sqrt(0.5 / len(y))     # se of a std estimate


def test_spring_force_response_is_the_tension_by_hand():
    """max(force:trim) of a sample, a spring from the stick's grip to a structure point,
    equals max over the travel of k (|grip - anchor| - l0) + preload, the grip's path
    taken from the Newton solution of that sample's own model."""
    d = al.load(SEED).to_dict()
    d["points"]["anchor"] = {"body": "wing", "at": [-300.0, 0.0, 200.0]}
    k, l0, pre = 2.5, 250.0, 40.0
    d["elements"] = {"trim": {"type": "spring", "between": ["grip", "anchor"], "stiffness": k, "free_length": l0,
                              "preload": pre}}
    m = al.model_from_dict(d)
    study = dict(STUDY, responses=["max(force:trim)"], samples=4)
    t = run_study(m, StudyFile.model_validate(study)).table
    for i in range(4):
        model, _ = variant_model(m, t, i)
        grip = al.sweep(model, "roll_input", np.linspace(-10, 10, 21), method="newton").point("grip")
        tension = k * (np.linalg.norm(grip - np.array([-300.0, 0.0, 200.0]), axis=1) - l0) + pre
        assert t["max(force:trim)"][i] == pytest.approx(tension.max(), rel=1e-9)


def test_sizing_and_friction_responses_equal_the_statics_of_each_variant():
    """min(margin:AB), max(stress:CD) and max(friction:roll_input) of a sample of the sized seed
    equal aerolink loads on that variant built as its own model."""
    members = Path(__file__).resolve().parents[1] / "examples" / "aileron_members.yaml"
    study = dict(STUDY, samples=3, responses=["min(margin:AB)", "max(stress:CD)", "max(friction:roll_input)"])
    m = al.load(members)
    t = run_study(m, StudyFile.model_validate(study)).table
    for i in (0, 2):
        ref = statics.loads(variant_model(m, t, i)[0], "roll_input", np.linspace(-10, 10, 21))
        assert np.isclose(t["min(margin:AB)"][i], ref.margin["AB"].min(), rtol=1e-9)
        assert np.isclose(t["max(stress:CD)"][i], ref.stress["CD"].max(), rtol=1e-9)
        assert np.isclose(t["max(friction:roll_input)"][i], ref.friction["roll_input"].max(), rtol=1e-9)


def test_cable_tension_responses_equal_the_statics_of_each_variant():
    """max(tension:cable_rb) of samples of the wheel-and-cable example with its bellcrank arm
    moved equals aerolink loads on that variant built as its own model."""
    m = al.load(Path(__file__).resolve().parents[1] / "examples" / "cessna_aileron.yaml")
    study = {"samples": 3, "seed": 5, "travel": {"driver": "roll", "from": -80, "to": 80, "steps": 9},
             "parameters": {"points.arm_r.at": {"tolerance": 0.05}},
             "responses": ["max(tension:cable_rb)", "min(margin:cable_ra)"]}
    t = run_study(m, StudyFile.model_validate(study)).table
    assert len(set(np.round(t["max(tension:cable_rb)"], 9))) == 3                # the arm's place matters
    for i in range(3):
        d = m.to_dict()
        d["points"]["arm_r"]["at"] = [float(x + t[f"points.arm_r.at.{a}"][i])
                                      for x, a in zip(m.points["arm_r"].at, "xyz")]      # the table holds deviations
        d["constraints"]["rod_r"]["length"] = m.rod_length("rod_r")
        ref = statics.loads(al.model_from_dict(d), "roll", np.linspace(-80, 80, 9))
        assert t["max(tension:cable_rb)"][i] == pytest.approx(ref.cables.tension["cable_rb"].max(), rel=1e-9)
        assert t["min(margin:cable_ra)"][i] == pytest.approx(ref.cables.margin["cable_ra"].min(), rel=1e-9)


# ---- the loads responses: one batched statics over every sample x travel value ----------------

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
BATCHED = {
    "seed": ("aileron.yaml", {"driver": "roll_input", "from": -12, "to": 12, "steps": 13},
             {"points.C.at": {"tolerance": 0.3}, "points.grip.at": {"tolerance": 5.0},
              "points.TE_r.at": {"tolerance": 3.0}, "constraints.CD.length": {"tolerance": 0.5},
              "constraints.AB.length": {"tolerance": 0.5}, "bodies.aileron_r.joint.axis": {"tolerance": 0.5},
              "bodies.stick.joint.axis": {"tolerance": 0.5}}),
    "members": ("aileron_members.yaml", {"driver": "roll_input", "from": -10, "to": 10, "steps": 11},
                {"points.C1.at": {"tolerance": 0.3}, "points.A.at": {"tolerance": 0.5},
                 "constraints.C1D1.length": {"tolerance": 0.5}, "bodies.bellcrank_r.joint.axis": {"tolerance": 0.5},
                 "bodies.stick.joint.axis": {"tolerance": 0.3}}),
    "flap": ("flap.yaml", {"driver": "stroke", "from": 0, "to": 59, "steps": 12},
             {"points.B2.at": {"tolerance": 0.5}, "points.TE.at": {"tolerance": 2.0}, "points.G.at": {"tolerance": 0.5},
              "constraints.push_rod.length": {"tolerance": 0.5}, "bodies.flap.joint.axis": {"tolerance": 0.5},
              "bodies.bellcrank.joint.axis": {"tolerance": 0.5}}),
    "cardan_rack": ("cardan_rack.yaml", {"driver": "wheel_input", "from": -50, "to": 50, "steps": 11},
                    {"points.B2.at": {"tolerance": 0.5}, "points.grip.at": {"tolerance": 2.0},
                     "constraints.rod2.length": {"tolerance": 0.5}, "bodies.aileron.joint.axis": {"tolerance": 0.5},
                     "bodies.bellcrank.joint.axis": {"tolerance": 0.5}, "bodies.rack.joint.axis": {"tolerance": 0.3}}),
}


def _loads_study(m, travel, parameters, samples=5, seed=1):
    """A study of every loads column of `m` (at one travel value and as max over the travel),
    and what `_chunk` takes: (grid, draws, responses)."""
    from aerolink.kinematics import Kinematics
    from aerolink.study import LOADS, _draws, _offsets, _parameters, _responses

    kin = Kinematics(m)
    grid = np.linspace(travel["from"], travel["to"], travel["steps"])
    cols = [c for c in statics.loads(m, travel["driver"], grid[:1]).columns() if c.startswith(LOADS)]
    study = StudyFile.model_validate({"samples": samples, "seed": seed, "travel": travel, "parameters": parameters,
                                      "responses": [f"{c}@{grid[2]:g}" for c in cols] + [f"max({c})" for c in cols]})
    params = _parameters(m, kin, study)
    _, draws = _draws(params, _offsets(params, study)[0])
    return grid, draws, _responses(m, kin, study, grid)


def _scale(out, name):
    """The scale a response is compared at: its largest magnitude over the samples or, for a
    joint reaction's component, that of the body's forces (fx, fy, fz) or moments (mx, my, mz)
    (a moment about the joint's own axis is zero up to rounding)."""
    col = name.split("(")[-1].split("@")[0].rstrip(")")
    if col.startswith("reaction:"):
        group = [k for k in out if col[:-1] in k]
    else:
        group = [name]
    return max(np.nanmax(np.abs(out[k])) for k in group) or 1.0


@pytest.mark.parametrize("name", list(BATCHED))
def test_batched_loads_equal_the_per_model_route(name, monkeypatch):
    """Every loads column (efforts, rod and actuator forces, reactions, hinge moments and
    deflections, grip force, stresses and margins, friction) of samples that move points,
    rod lengths and joint axes: the batched statics of all samples x travel values equals
    each sample built as a model of its own and solved by aerolink loads, to 1e-9 of the
    column's scale; the batched route builds no per-sample model."""
    import aerolink.study as study_module

    file, travel, parameters = BATCHED[name]
    m = al.load(EXAMPLES / file)
    grid, draws, responses = _loads_study(m, travel, parameters)
    ref, ref_failed = study_module._chunk(m, travel["driver"], grid, draws, responses, per_model=True)

    def no_model(*a):
        raise AssertionError("the batched route built a model per sample")

    monkeypatch.setattr(study_module, "_sample_model", no_model)
    out, failed = study_module._chunk(m, travel["driver"], grid, draws, responses)
    assert not failed.any() and not ref_failed.any()
    assert any(k.startswith("grip_force:") or k.startswith("max(grip_force:") for k in out) or name == "flap"
    for k in out:
        assert np.isfinite(out[k]).all(), k
        assert np.max(np.abs(out[k] - ref[k])) <= 1e-9 * _scale(ref, k), (k, out[k], ref[k])


def test_batched_loads_keep_failed_samples_nan_and_counted(monkeypatch):
    """Rod lengths far off make some samples fail to assemble on the travel: their loads
    responses are NaN and counted, the same samples as the per-model route's, and the others
    equal it."""
    import aerolink.study as study_module

    m = al.load(SEED)
    grid, draws, responses = _loads_study(m, STUDY["travel"], {"constraints.CD.length": {"tolerance": 150.0,
                                                                                        "distribution": "uniform"},
                                                               "points.C.at": {"tolerance": 0.3}}, samples=30)
    ref, ref_failed = study_module._chunk(m, "roll_input", grid, draws, responses, per_model=True)
    monkeypatch.setattr(study_module, "_sample_model", lambda *a: pytest.fail("built a model per sample"))
    out, failed = study_module._chunk(m, "roll_input", grid, draws, responses)
    assert 0 < failed.sum() < len(failed)
    assert np.array_equal(failed, ref_failed)
    for k in out:
        assert np.isnan(out[k][failed]).all()
        assert np.max(np.abs(out[k] - ref[k])[~failed]) <= 1e-9 * _scale(ref, k), k
    study = dict(STUDY, samples=30, parameters={"constraints.CD.length": {"tolerance": 150.0, "distribution": "uniform"}},
                 responses=["max(force:CD)", "effort:roll_input@10"])
    res = run_study(m, StudyFile.model_validate(study))
    f = res.table["failed"]
    assert res.summary["failed"] == f.sum() > 0
    assert np.isnan(res.table["max(force:CD)"][f]).all() and np.isfinite(res.table["max(force:CD)"][~f]).all()


@pytest.mark.parametrize("change, reason", [
    (lambda d: d, None),
    (lambda d: d["elements"].update(trim={"type": "spring", "between": ["grip", "anchor"], "stiffness": 2.0}),
     "spring trim's free length"),
    (lambda d: d["elements"].update(trim={"type": "spring", "between": ["grip", "anchor"], "stiffness": 2.0,
                                          "free_length": 300.0}), None),
    (lambda d: d["constraints"]["AB"].update(mass=0.2), "rod AB's mass"),
    (lambda d: d["constraints"]["CD"].update(mass=0.2), None),
])
def test_what_the_batched_route_refuses(change, reason):
    """The batched statics takes a model unless it would read the model's own design geometry
    where a sample moves it (a spring's default free length, a rod's lumped mass at a moved
    point, cables, closure friction); a study of such a model takes the per-model route."""
    from aerolink.statics import variants_refusal

    d = al.load(SEED).to_dict()
    d["points"]["anchor"] = {"body": "wing", "at": [-300.0, 0.0, 200.0]}
    d.setdefault("elements", {})
    change(d)
    got = variants_refusal(al.model_from_dict(d), points={"grip", "A"}, axes={"aileron_r"})
    assert (got is None) if reason is None else (reason in got)
    cables = al.load(EXAMPLES / "cessna_aileron.yaml")
    assert "cables" in variants_refusal(cables, points={"arm_r"})
