"""Natural frequencies and mode shapes (aerolink.modes) against closed forms.

- Small oscillations: a pendulum, sqrt(g/L)/2pi; a torsion spring on an inertia,
  sqrt(k/I)/2pi, with the unit conversion of a mm / N*mm model.
- An aileron swinging against the control-system stiffness (rod CD replaced by a
  spring, the stick locked): k (e . u x r_D)^2 plus the hinge moment's stiffness on
  its inertia about the hinge.
- Mode shapes against K and M written by hand in SI.
- The tangent stiffness with free play: inside the dead band, at its edge, outside.
"""
from pathlib import Path

import numpy as np
import pytest

import aerolink as al
from aerolink.cli import main
from aerolink.dynamics import Dynamics
from test_dynamics import pendulum

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_pendulum_small_oscillation_frequency():
    freq, _ = Dynamics(pendulum()).modes([-90.0])
    assert np.isclose(freq[0], np.sqrt(9.81 / 1.0) / (2 * np.pi), rtol=1e-6)


def test_torsion_spring_frequency_with_unit_conversion():
    """A disc, I = 2000 kg mm^2 about its axis, on a torsion spring of 5e4 N mm/rad:
    f = sqrt(k / I) / 2 pi with k = 50 N m/rad and I = 2e-3 kg m^2."""
    b = al.ModelBuilder("disc", units={"length": "mm", "angle": "deg", "force": "N"})
    b.add_revolute("disc", [0, 0, 0], [0, 0, 1])
    b.add_point("P", "disc", [100, 0, 0])
    b.add_driver("turn", {"type": "constant", "value": 0}, coordinate="disc")
    d = b._d
    d["bodies"]["disc"] |= {"mass": 1.0, "com": [0, 0, 0], "inertia": [1000, 1000, 2000, 0, 0, 0]}
    d["elements"] = {"spring": {"type": "torsion_spring", "coordinate": "disc", "stiffness": 5e4}}
    freq, _ = Dynamics(b.build()).modes()
    assert np.isclose(freq[0], np.sqrt(50.0 / 2e-3) / (2 * np.pi), rtol=1e-6)


def test_aileron_frequency_against_control_system_stiffness(tmp_path, capsys):
    """The seed with rod CD replaced by a spring of k = 50 N/mm (the control-system stiffness)
    and the stick locked: the right aileron alone swings, on k (e . u x r_D)^2 plus the hinge
    moment's q S c |ch_delta| per rad, with its inertia about the hinge Iyy + m d^2."""
    d = al.load(EXAMPLES / "aileron.yaml").to_dict()
    del d["constraints"]["CD"]
    d["elements"] = {"CD": {"type": "spring", "between": ["C", "D"], "stiffness": 50.0}}
    m = al.model_from_dict(d)
    C, D = np.array(m.points["C"].at), np.array(m.points["D"].at)
    lever = (D - C) / np.linalg.norm(D - C) @ np.cross([0.0, 1.0, 0.0], D - np.array([600.0, 2580.0, 0.0]))
    K = 50.0 * lever ** 2 + 0.001313 * 375000 * 250 * 0.944          # N mm / rad
    I = 20833 + 4.0 * 60.0 ** 2                                       # kg mm^2 about the hinge
    exact = np.sqrt((K / 1e3) / (I / 1e6)) / (2 * np.pi)
    res = Dynamics(m).modes(lock=["roll_input"])
    freq, shapes = res
    assert np.isclose(freq[0], exact, rtol=1e-6) and shapes[0, 0] == 0.0
    df = res.to_pandas()
    assert list(df.columns) == ["frequency", "shape:roll_input", "shape:free_aileron_r"] and len(df) == 1
    assert (tmp_path / "modes.png").exists() is False and res.plot(tmp_path / "modes.png") is not None
    assert (tmp_path / "modes.png").stat().st_size > 1000
    import json

    p = tmp_path / "m.yaml"
    p.write_text(al.dumps(m))
    assert main(["modes", str(p), "--lock", "roll_input", "--json"]) == 0
    assert np.isclose(json.loads(capsys.readouterr().out)["frequencies"][0], exact, rtol=1e-6)
    assert main(["modes", str(p), "--lock", "nobody"]) == 2
    assert main(["modes", str(EXAMPLES / "aileron.yaml"), "--lock", "roll_input"]) == 2      # nothing left free


def slider_and_disc(disc_mass=True):
    """A slider on x (mm) with a spring kx to the ground and a disc on z (deg) with a torsion
    spring kt, coupled by a spring kc between the disc's point P (radius r) and the slider's S
    (along x): V = kx x^2 / 2 + kt th^2 / 2 + kc (x + r th)^2 / 2 for small motions, since a
    turn th moves P by -r th along x."""
    b = al.ModelBuilder("slider and disc", units={"length": "mm", "angle": "deg", "force": "N"})
    b.add_prismatic("slider", [1, 0, 0], origin=[0, 0, 0])
    b.add_revolute("disc", [0, 0, 0], [0, 0, 1])
    b.add_point("P", "disc", [0, 50, 0])
    b.add_point("S", "slider", [200, 50, 0])
    b.add_driver("push", {"type": "constant", "value": 0}, coordinate="slider")
    b.add_driver("turn", {"type": "constant", "value": 0}, coordinate="disc")
    d = b._d
    d["bodies"]["slider"] |= {"mass": 2.0, "com": [200, 50, 0]}
    if disc_mass:
        d["bodies"]["disc"] |= {"mass": 1.0, "com": [0, 0, 0], "inertia": [1000, 1000, 3000, 0, 0, 0]}
    d["elements"] = {"kx": {"type": "torsion_spring", "coordinate": "slider", "stiffness": 30.0},   # N/mm
                     "kt": {"type": "torsion_spring", "coordinate": "disc", "stiffness": 4e4},     # N mm/rad
                     "kc": {"type": "spring", "between": ["P", "S"], "stiffness": 10.0}}            # N/mm
    return al.model_from_dict(d)


def test_mode_shapes_normalised_in_model_units_against_hand_matrices():
    """K and M by hand in SI (x in m, th in rad; kg, N/m, N m/rad), eigenvectors taken to
    model units (mm, deg), scaled to a largest absolute value of +1; and the mass-normalised
    shapes in kernel units (mm, rad): shapes^T Mr shapes = 1 with Mr = diag(m, I) in N mm s^2."""
    from scipy.linalg import eigh

    kx, kt, kc, r, m, I = 30e3, 40.0, 10e3, 0.05, 2.0, 3000e-6
    K = np.array([[kx + kc, kc * r], [kc * r, kt + kc * r * r]])
    w2, v = eigh(K, np.diag([m, I]))
    res = Dynamics(slider_and_disc()).modes()
    assert np.allclose(res.frequencies, np.sqrt(w2) / (2 * np.pi), rtol=1e-6)
    assert res.coordinates == ("push", "turn") and res.units == ("mm", "deg")
    expected = v * np.array([[1e3], [np.degrees(1.0)]])
    expected /= expected[np.argmax(np.abs(expected), axis=0), [0, 1]]
    assert np.allclose(res.normalised, expected, atol=1e-6)
    assert np.allclose(res.normalised.max(axis=0), 1.0) and res.warnings == ()
    Mr = np.diag([m, I * 1e6]) * 1e-3          # kg -> N mm s^2 per mm^2 (slider) and per rad^2 (disc, I in kg mm^2)
    assert np.allclose(res.shapes.T @ Mr @ res.shapes, np.eye(2), atol=1e-6)
    assert np.all(np.sign(res.shapes) == np.sign(res.normalised))


@pytest.mark.parametrize("position, stiffness, warning", [
    (-88.0, 0.0, "inside its free play"),       # the spring does not count
    (-80.0, 100.0, None),                       # outside the dead band: all of it
    (-85.0, 50.0, "edge of its free play"),     # on the edge: the central difference takes half
])
def test_modes_with_free_play_against_the_tangent_stiffness(position, stiffness, warning):
    """A01 (1 kg at 1 m, I = 1 kg m^2) with a 100 N m/rad spring about -90 deg, free play 10 deg
    (dead band -95 to -85 deg): gravity's stiffness at q is -m g L sin q, so
    f = sqrt(k_spring + 9.81 sin(-q)) / 2 pi."""
    res = Dynamics(pendulum(stiffness=100.0, free_play=10.0)).modes([position])
    exact = np.sqrt(stiffness + 9.81 * np.sin(np.radians(-position))) / (2 * np.pi)
    assert np.isclose(res.frequencies[0], exact, rtol=1e-6)
    if warning is None:
        assert res.warnings == ()
    else:
        assert len(res.warnings) == 1 and warning in res.warnings[0] and "'hinge'" in res.warnings[0]


def test_modes_of_a_model_without_freedoms(tmp_path, capsys):
    d = {"name": "welded", "ground": "g", "bodies": {"b": {"joint": {"type": "fixed", "parent": "g"},
                                                           "mass": 1.0, "com": [0, 0, 0]}},
         "points": {"P": {"body": "b", "at": [1, 0, 0]}}}
    with pytest.raises(al.ModelError, match="no freedom to vibrate") as e:
        Dynamics(al.model_from_dict(d)).modes()
    assert "lock" not in str(e.value)
    p = tmp_path / "w.yaml"
    p.write_text(al.dumps(al.model_from_dict(d)))
    capsys.readouterr()
    assert main(["modes", str(p)]) == 2
    assert "lock" not in capsys.readouterr().err
