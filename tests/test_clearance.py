"""Clearance over a sweep (aerolink.clearance) against closed forms, on gmsh-built STEP files.

A plate [0, L] x [0, w] x [0, h] turns about the z axis through the origin: its far corner
(L, w) sweeps a circle of radius r = hypot(L, w) and points along +x at theta = -atan(w / L).
- A block on the ground at x >= X > r: the least distance is X - r there, to 1e-9 (the
  search refines between samples); the closest points are the corner and its foot on the
  block's face.
- A block at X < r: interference, over the samples where a corner of the plate reaches
  x >= X (the plate is convex: its largest x is at a corner), exactly those samples.
- The plate wholly inside a large block (no surfaces meet): interference over the whole sweep.
- A second plate held by its own driver: three pairs, the held plate's distance to the block
  constant and equal to its own closed form.
- In a model in metres the distance comes out in metres; fewer than two bodies with geometry,
  or a sweep too long, is one line and exit 2.
"""
import json
import math

import numpy as np
import pytest
import yaml

import aerolink as al
from aerolink.cli import main

pytest.importorskip("OCP", reason="the CAD extra (cadquery-ocp) is not installed")
stepfiles = pytest.importorskip("stepfiles", reason="gmsh builds the test files")

L, W, H = 100.0, 20.0, 5.0
R_CORNER = math.hypot(L, W)
THETA0 = math.degrees(math.atan2(W, L))


def model_file(tmp_path, X, second=False, units="mm"):
    """The plate on a revolute joint driven by `turn`, the block at x >= X on the ground; with
    second, another plate about (0, 300, 0) held at 90 deg by `hold`."""
    def parts(occ, s):
        occ.addBox(0, 0, 0, L * s, W * s, H * s)
        occ.addBox(X * s, -200 * s, -50 * s, 50 * s, 600 * s, 100 * s)
        if second:
            occ.addBox(0, 300 * s, 0, L * s, W * s, H * s)

    stepfiles.write(tmp_path / "parts.step", parts, ["plate", "block", "plate2"][:3 if second else 2])
    k = 1e-3 if units == "m" else 1.0
    d = {"name": "clearance", "units": {"length": units, "angle": "deg"},
         "bodies": {"plate": {"joint": {"type": "revolute", "parent": "ground", "origin": [0, 0, 0],
                                        "axis": [0, 0, 1]},
                              "geometry": {"file": "parts.step", "solid": "plate"}}},
         "ground_geometry": {"file": "parts.step", "solid": "block"},
         "drivers": {"turn": {"coordinate": "plate", "motion": {"type": "constant", "value": 0}}}}
    if second:
        d["bodies"]["plate2"] = {"joint": {"type": "revolute", "parent": "ground", "origin": [0, 300 * k, 0],
                                           "axis": [0, 0, 1]}, "geometry": {"file": "parts.step", "solid": "plate2"}}
        d["drivers"]["hold"] = {"coordinate": "plate2", "motion": {"type": "constant", "value": -90}}
    path = tmp_path / "model.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def corners_x(theta_deg):
    """The largest x of the plate's corners turned by theta (deg)."""
    t = np.radians(theta_deg)
    return max(c * np.cos(t) - s_ * np.sin(t) for c in (0.0, L) for s_ in (0.0, W))


def test_the_least_distance_to_a_block_is_x_minus_r(tmp_path, capsys):
    X = 130.0
    path = model_file(tmp_path, X)
    assert main(["clearance", str(path), "--driver", "turn", "--from", "-30", "--to", "30", "--steps", "1001",
                 "--json"]) == 0
    (pair,) = json.loads(capsys.readouterr().out)["pairs"]
    assert {pair["a"], pair["b"]} == {"plate", "ground"} and not pair["interference"] and pair["overlap"] == []
    assert abs(pair["min_distance"] - (X - R_CORNER)) < 1e-9
    assert abs(pair["at"] - (-THETA0)) < 1e-6                 # deg: the distance is flat there
    corner, foot = sorted(pair["points"], key=lambda p: p[0])
    assert abs(corner[0] - R_CORNER) < 1e-9 and abs(foot[0] - X) < 1e-12 and abs(corner[1] - foot[1]) < 1e-9
    assert abs(corner[1]) < 1e-6                              # the corner on the x axis


def test_an_overlap_is_flagged_over_the_right_range(tmp_path, capsys):
    X = R_CORNER - 5.0
    values = np.linspace(-40, 40, 801)
    path = model_file(tmp_path, X)
    assert main(["clearance", str(path), "--driver", "turn", "--from", "-40", "--to", "40", "--steps", "801",
                 "--json"]) == 0
    (pair,) = json.loads(capsys.readouterr().out)["pairs"]
    inside = values[[corners_x(v) >= X for v in values]]
    assert pair["interference"] and pair["min_distance"] == 0.0
    assert pair["overlap"] == [[pytest.approx(inside.min(), abs=1e-9), pytest.approx(inside.max(), abs=1e-9)]]
    assert main(["clearance", str(path), "--driver", "turn", "--from", "-40", "--to", "40", "--steps", "801"]) == 0
    assert "INTERFERENCE over" in capsys.readouterr().out


def test_a_solid_inside_another_is_interference(tmp_path, capsys):
    # the plate (reaching r = 102 from the axis, z in [0, 5]) turns inside a block 600 x 600 x 100
    # about the axis: the surfaces never meet, but the plate is within the block at every angle
    path = model_file(tmp_path, 130.0)

    def parts(occ, s):
        occ.addBox(0, 0, 0, L, W, H)
        occ.addBox(-300, -300, -50, 600, 600, 100)

    stepfiles.write(tmp_path / "parts.step", parts, ["plate", "block"])
    assert main(["clearance", str(path), "--driver", "turn", "--from", "-30", "--to", "30", "--steps", "61",
                 "--json"]) == 0
    (pair,) = json.loads(capsys.readouterr().out)["pairs"]
    assert pair["interference"] and pair["min_distance"] == 0.0
    assert pair["overlap"] == [[-30.0, 30.0]]


def test_every_pair_of_owners_is_measured(tmp_path):
    X = 130.0
    res = al.clearance.clearance(al.load(model_file(tmp_path, X, second=True)), "turn", np.linspace(-30, 30, 121))
    by = {frozenset((p.a, p.b)): p for p in res.pairs}
    assert set(by) == {frozenset(x) for x in (("plate", "ground"), ("plate2", "ground"), ("plate", "plate2"))}
    # plate2 turned -90 deg about (0, 300): it spans x in [0, W], far from the block: X - W
    assert abs(by[frozenset(("plate2", "ground"))].min_distance - (X - W)) < 1e-9
    assert abs(by[frozenset(("plate", "ground"))].min_distance - (X - R_CORNER)) < 1e-9


def test_a_model_in_metres_gives_metres(tmp_path):
    X = 130.0
    res = al.clearance.clearance(al.load(model_file(tmp_path, X, units="m")), "turn", np.linspace(-30, 30, 61))
    assert res.unit == "m" and abs(res.pairs[0].min_distance - (X - R_CORNER) * 1e-3) < 1e-12


def test_bad_requests_are_one_line_and_exit_2(tmp_path, capsys):
    path = model_file(tmp_path, 130.0)
    d = yaml.safe_load(path.read_text())
    del d["ground_geometry"]
    (tmp_path / "one.yaml").write_text(yaml.safe_dump(d))
    assert main(["clearance", str(tmp_path / "one.yaml"), "--driver", "turn", "--from", "0", "--to", "1",
                 "--steps", "3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "needs two or more bodies with geometry" in err
    assert main(["clearance", str(path), "--driver", "turn", "--from", "0", "--to", "1", "--steps", "1000000"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_without_coal_clearance_names_the_install(tmp_path, capsys, monkeypatch):
    import sys

    path = model_file(tmp_path, 130.0)
    monkeypatch.setitem(sys.modules, "coal", None)
    assert main(["clearance", str(path), "--driver", "turn", "--from", "0", "--to", "1", "--steps", "3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install -e '.[cad]'" in err
