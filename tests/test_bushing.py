"""Bushings (6x6 compliant connections) and the free coordinates they leave.

- Frequencies against closed forms: a disc on a revolute joint held by a bushing at a
  lever arm r, translational stiffness k across the lever and torsional stiffness c about
  the axis: f = sqrt((k r^2 + c) / I) / 2 pi.
- The bushing's generalized forces are minus the gradient of its energy 1/2 x^T K x
  (central differences), for a full symmetric 6x6 stiffness, at large rotations: this
  checks the rotation-vector Jacobian by an independent route.
- Energy balance of a damped forward run; a loop opened by a bushing.
"""
from pathlib import Path

import numpy as np
import pytest

import aerolink as al
from aerolink.dynamics import Dynamics, inverse


def disc(k=500.0, c=3.0, r=0.2):
    b = al.ModelBuilder("disc", units={"length": "m", "angle": "deg"})
    b.add_revolute("disc", [0, 0, 0], [0, 0, 1])
    b.add_point("P", "disc", [r, 0, 0])
    d = b._d
    d["bodies"]["disc"] |= {"mass": 1.0, "com": [0, 0, 0], "inertia": [0.01, 0.01, 0.02, 0, 0, 0]}
    d["elements"] = {"mount": {"type": "bushing", "bodies": ["ground", "disc"], "at": [r, 0, 0],
                               "stiffness": [0, k, 0, 0, 0, c]}}
    return al.model_from_dict(d)


def test_bushing_frequency_lever_and_torsion():
    dyn = Dynamics(disc())
    assert dyn.free == ("disc",)                      # no driver: the bushing leaves it free
    f, _ = dyn.modes()
    assert np.isclose(f[0], np.sqrt((500.0 * 0.2 ** 2 + 3.0) / 0.02) / (2 * np.pi), rtol=1e-6)


def arm_on_arm(damping=0.0):
    """Two bodies, the second on the first, skew axes; a bushing with a full symmetric
    stiffness (coupling terms too) from the second body to the ground."""
    rng = np.random.default_rng(5)
    A = rng.normal(size=(6, 6))
    K = A @ A.T + 6 * np.eye(6)
    K[:3, :3] *= 200.0
    b = al.ModelBuilder("arms", units={"length": "m", "angle": "rad"})
    b.add_revolute("a1", [0, 0, 0], [0, 0.3, 1])
    b.add_revolute("a2", [0.5, 0, 0], [1, 0.2, 0.1], parent="a1")
    b.add_point("T", "a2", [0.8, 0.1, 0])
    d = b._d
    d["bodies"]["a1"] |= {"mass": 2.0, "com": [0.25, 0, 0], "inertia": [0.01, 0.04, 0.04, 0, 0, 0]}
    d["bodies"]["a2"] |= {"mass": 1.0, "com": [0.65, 0.05, 0], "inertia": [0.002, 0.01, 0.01, 0.001, 0, 0]}
    d["elements"] = {"mount": {"type": "bushing", "bodies": ["ground", "a2"], "at": [0.8, 0.1, 0.05],
                               "stiffness": K.tolist(), "damping": (damping * np.eye(6)).tolist()}}
    return al.model_from_dict(d)


@pytest.mark.parametrize("route", ["auto", "general"])
@pytest.mark.parametrize("z", [[0.05, -0.02], [0.9, -1.3], [2.6, 0.7]])
def test_bushing_forces_are_minus_the_gradient_of_its_energy(z, route):
    dyn = Dynamics(arm_on_arm(), route)
    assert dyn.free == ("a1", "a2") and dyn.route == {"auto": "compiled", "general": "general"}[route]
    z, zero, guess = np.asarray(z), np.zeros(2), np.zeros(2)
    Fr = dyn.equations(0.0, z, zero, guess).Fr
    h = 1e-6
    for i in range(2):
        e = np.eye(2)[i] * h
        Vp = dyn.potential(dyn.equations(0.0, z + e, zero, guess).q)
        Vm = dyn.potential(dyn.equations(0.0, z - e, zero, guess).q)
        assert np.isclose(Fr[i], -(Vp - Vm) / (2 * h), rtol=1e-6, atol=1e-8 * np.abs(Fr).max())


@pytest.mark.parametrize("route", ["auto", "general"])
def test_damped_bushing_energy_balance(route):
    d = arm_on_arm(damping=0.05).to_dict()
    d["initial"] = {"a1": {"q": 0.2, "qd": 0.0}, "a2": {"q": -0.1, "qd": 1.0}}
    r = Dynamics(al.model_from_dict(d), route).run(np.linspace(0.0, 0.5, 51))
    E = r.kinetic + r.potential + r.dissipated
    assert r.dissipated[-1] > 0.01 * E[0]
    assert np.abs(E - E[0]).max() < 1e-6 * E[0]


def test_inverse_dynamics_needs_every_freedom_driven():
    with pytest.raises(al.ModelError) as e:
        inverse(disc(), np.linspace(0.0, 0.1, 3))
    assert e.value.location == "drivers" and "disc" in str(e.value)


@pytest.mark.parametrize("patch, location", [
    ({"stiffness": [[1, 2, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0]] + [[0] * 6] * 4}, "elements.mount"),
    ({"stiffness": [1, 2, 3]}, "elements.mount.stiffness"),
    ({"stiffness": [1, 2, 3, 4, 5, "x"]}, "elements.mount.stiffness"),
    ({"bodies": ["ground", "nobody"]}, "elements.mount.bodies"),
    ({"bodies": ["disc", "disc"]}, "elements.mount"),
])
def test_bad_bushings(patch, location):
    d = disc().to_dict()
    d["elements"]["mount"] |= patch
    with pytest.raises(al.ModelError) as e:
        al.model_from_dict(d)
    assert e.value.location == location


def test_check_names_the_free_coordinates(capsys):
    import json

    from aerolink.cli import main

    path = str(Path(__file__).resolve().parents[1] / "examples" / "iftomm" / "a02_four_bar_compliant.yaml")
    assert main(["check", path, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["dof_with_drivers"] == 2 and out["free_coordinates"] == ["crank2", "crank3"]
