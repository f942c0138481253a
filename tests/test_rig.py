"""Rigging against a hand computation: with the stick at neutral, the bellcranks
sit at their design position, so the rigged CD is the distance from C to D turned
by the held aileron angle about its hinge (a closed form, no solver)."""
import json
from pathlib import Path

import numpy as np
import pytest

import aerolink as al
from aerolink.cli import main
from aerolink.rig import rig
from refgeom import turn

SEED = Path(__file__).resolve().parents[1] / "examples" / "aileron.yaml"


def test_rigged_lengths_equal_the_hand_distance():
    m = al.load(SEED)
    res = rig(m, {"aileron_r": 2.0, "aileron_l": -1.0}, ["CD", "C1D1"])
    for rod, body, angle, (c, d) in (("CD", "aileron_r", 2.0, ("C", "D")), ("C1D1", "aileron_l", -1.0, ("C1", "D1"))):
        j = m.bodies[body].joint
        D = turn(m.points[d].at, j.origin, j.axis, np.radians(angle))
        assert np.isclose(res.lengths[rod], np.linalg.norm(D - np.asarray(m.points[c].at)), rtol=0, atol=1e-9)
        assert np.isclose(res.changes[rod], res.lengths[rod] - m.rod_length(rod), atol=1e-12)
    # the rigged model puts the ailerons there with the stick at neutral
    r = al.sweep(res.model, "roll_input", [0.0])
    assert np.allclose([r.coordinate("aileron_r")[0], r.coordinate("aileron_l")[0]], [2.0, -1.0], atol=1e-9)


def test_cli_rig(tmp_path, capsys):
    out = tmp_path / "rigged.yaml"
    assert main(["rig", str(SEED), "--hold", "aileron_r=0,aileron_l=0", "--adjust", "CD,C1D1", "--json",
                 "-o", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"lengths", "changes"} and np.allclose(list(data["changes"].values()), 0.0, atol=1e-9)
    assert al.load(out).constraints["CD"].length == pytest.approx(data["lengths"]["CD"])


@pytest.mark.parametrize("args", [
    ["--hold", "aileron_r=0", "--adjust", "CD,C1D1"],          # counts differ
    ["--hold", "stick=0", "--adjust", "CD"],                   # a driven coordinate
    ["--hold", "aileron_r=x", "--adjust", "CD"],               # not a number
    ["--hold", "aileron_r=0", "--adjust", "XY"],               # unknown rod
])
def test_cli_rig_bad_input(tmp_path, capsys, args):
    assert main(["rig", str(SEED), *args, "-o", str(tmp_path / "r.yaml")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("hold, adjust, location", [
    ({"nobody": 0.0}, ["CD"], "--hold nobody"),                # unknown body
    ({"wing": 0.0}, ["CD"], "--hold wing"),                    # the ground: no coordinate
    ({"stick": 0.0}, ["CD"], "--hold stick"),                  # driven
    ({"aileron_r": float("nan")}, ["CD"], "--hold aileron_r"),
    ({"aileron_r": float("inf")}, ["CD"], "--hold aileron_r"),
    ({"aileron_r": 10 ** 400}, ["CD"], "--hold aileron_r"),    # an integer beyond floating point
    ({"aileron_r": "2"}, ["CD"], "--hold aileron_r"),
    ({"aileron_r": True}, ["CD"], "--hold aileron_r"),
    ({"aileron_r": 0.0}, ["XY"], "--adjust XY"),               # unknown rod
    ({"aileron_r": 0.0, "aileron_l": 0.0}, ["CD", "CD"], "--adjust CD"),   # named twice
    ({"aileron_r": 0.0}, "CD", "--adjust"),                    # a string, not a list of names
    ({"aileron_r": 0.0}, [], "--hold/--adjust"),
])
def test_bad_hold_and_adjust_name_the_entry(hold, adjust, location):
    with pytest.raises(al.ModelError) as e:
        rig(al.load(SEED), hold, adjust)
    assert e.value.location == location


def test_rig_of_a_rod_that_is_not_a_rod():
    """A constraint that is not a rod (the closure of the Bricard linkage) is refused by name."""
    m = al.load(SEED.parent / "iftomm" / "a04_bricard.yaml")
    with pytest.raises(al.ModelError) as e:
        rig(m, {"rod2": 0.0}, ["joint6"])
    assert e.value.location == "--adjust joint6" and "not a rod" in e.value.message
