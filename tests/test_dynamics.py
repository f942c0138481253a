"""Dynamics against closed forms and independent routes.

- IFToMM A01 pendulum (REFERENCES.md): energy conserved, period against the
  exact elliptic-integral value T = 4 sqrt(L/g) K(m = sin^2(theta0/2)).
- Small-oscillation frequencies: pendulum sqrt(g/L)/2pi, torsion spring on an
  inertia sqrt(k/I)/2pi (with unit conversion from a mm / N*mm model).
- Energy balance with damping: kinetic + potential + dissipated constant.
- Inverse against forward: the efforts from inverse dynamics, fed back as a
  force law, reproduce the prescribed motion.
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.special import ellipk

import aerolink as al
from aerolink.cli import main
from aerolink.dynamics import Dynamics, inverse

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def pendulum(damping=0.0, stiffness=0.0, free_play=0.0, theta0=0.0):
    d = al.load(EXAMPLES / "iftomm" / "a01_pendulum.yaml").to_dict()
    if damping or stiffness:
        d["elements"] = {"hinge": {"type": "torsion_spring", "coordinate": "bar", "stiffness": stiffness,
                                   "damping": damping, "neutral": -90.0, "free_play": free_play}}
    if theta0:
        d["initial"] = {"bar": {"q": theta0, "qd": 0.0}}
    return al.model_from_dict(d)


def test_a01_pendulum_period_and_energy():
    r = Dynamics(pendulum()).run(np.linspace(0.0, 10.0, 2001))
    E = r.kinetic + r.potential
    assert np.abs(E - E[0]).max() < 1e-6            # J, over 10 s
    t, qd = r.kinematics.values, r.kinematics.qd[:, 0]
    i = np.flatnonzero((qd[:-1] < 0) & (qd[1:] >= 0))
    crossings = t[i] - qd[i] * (t[i + 1] - t[i]) / (qd[i + 1] - qd[i])
    exact = 4.0 * np.sqrt(1.0 / 9.81) * ellipk(np.sin(np.radians(90.0) / 2) ** 2)   # released horizontal
    assert np.allclose(np.diff(crossings), exact, rtol=1e-6)
    assert r.kinematics.residual.max() < 1e-10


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


def test_energy_balance_with_damping():
    r = Dynamics(pendulum(damping=0.5, stiffness=2.0, theta0=-30.0)).run(np.linspace(0.0, 5.0, 501))
    total = r.kinetic + r.potential + r.dissipated
    assert r.dissipated[-1] > 0.1
    assert np.abs(total - total[0]).max() < 1e-6 * max(1.0, abs(total[0]))


def test_free_play_dead_band_has_no_stiffness():
    """Inside the dead band the spring does nothing: the bar at -90 deg +- 2 deg stays put."""
    dyn = Dynamics(pendulum(stiffness=100.0, free_play=10.0))
    Q, _, _ = dyn.applied(0.0, np.radians([-88.0]), np.zeros(1), np.radians([-88.0]))
    assert np.isclose(Q[0], -9.81 * 1.0 * np.cos(np.radians(-88.0)), rtol=1e-9)   # gravity only


def crank_rocker(force_law=None, t0=0.0):
    """A four-bar of rods with masses on crank and rocker, driven crank (m, rad)."""
    b = al.ModelBuilder("crank-rocker", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_revolute("rocker", [2.0, 0.0, 0], [0, 0, 1])
    b.add_point("A", "crank", [0.0, 0.6, 0])
    b.add_point("B", "rocker", [2.3, 1.6, 0])
    b.add_rod("coupler", "A", "B")
    b.add_driver("drive", {"type": "sine", "amplitude": 0.6, "frequency": 0.7}, coordinate="crank")
    d = b._d
    d["bodies"]["crank"] |= {"mass": 2.0, "com": [0, 0.3, 0], "inertia": [0, 0, 0.06, 0, 0, 0]}
    d["bodies"]["rocker"] |= {"mass": 3.0, "com": [2.15, 0.8, 0], "inertia": [0, 0, 0.2, 0, 0, 0]}
    d["gravity"] = [0, -9.81, 0]
    if force_law is not None:
        d["drivers"]["drive"]["force"] = force_law
        w = 2 * np.pi * 0.7
        d["initial"] = {"crank": {"q": 0.6 * np.sin(w * t0), "qd": 0.6 * w * np.cos(w * t0)}}
    return al.model_from_dict(d)


def test_inverse_efforts_reproduce_the_motion_forward():
    times = np.linspace(0.0, 1.0, 401)
    inv = inverse(crank_rocker(), times)
    law = {"type": "table", "times": times.tolist(), "values": inv.effort["drive"].tolist()}
    run = times[20:381]                 # away from the table's clamped (zero-slope) ends
    fwd = Dynamics(crank_rocker(law, t0=run[0])).run(run)
    prescribed = 0.6 * np.sin(2 * np.pi * 0.7 * run)
    assert np.abs(fwd.kinematics.q[:, 0] - prescribed).max() < 1e-5


def test_inverse_effort_balances_power():
    """Effort x crank rate = d(kinetic)/dt + d(potential)/dt along the prescribed motion."""
    times = np.linspace(0.0, 1.0, 2001)
    model = crank_rocker()
    inv = inverse(model, times)
    dyn = Dynamics(model)
    r = inv.kinematics
    E = np.array([0.5 * qd @ dyn.mass_matrix(q, qd)[0] @ qd + dyn.potential(q) for q, qd in zip(r.q, r.qd)])
    dEdt = np.gradient(E, times, edge_order=2)
    power = inv.effort["drive"] * r.qd[:, 0]
    assert np.abs(power - dEdt)[5:-5].max() < 1e-5 * np.abs(power).max()


def test_cli_dynamics_and_modes(tmp_path, capsys):
    out = tmp_path / "p.csv"
    model = str(EXAMPLES / "iftomm" / "a01_pendulum.yaml")
    assert main(["dynamics", model, "--t-end", "1", "--dt", "0.1", "-o", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert {"time", "q:bar", "energy.kinetic", "energy.potential", "energy.dissipated"} <= set(header)
    capsys.readouterr()
    assert main(["modes", model, "--at", "-90", "--json"]) == 0
    import json

    assert np.isclose(json.loads(capsys.readouterr().out)["frequencies"][0], np.sqrt(9.81) / (2 * np.pi), rtol=1e-6)
    assert main(["inverse", model, "--t-end", "1", "--dt", "0.5", "-o", str(tmp_path / "i.csv")]) == 0
    assert main(["modes", model, "--at", "1", "2"]) == 2


@pytest.mark.parametrize("patch, location", [
    ({"bodies": {"bar": {"joint": {"type": "revolute", "parent": "ground", "origin": [0, 0, 0], "axis": [0, 0, 1]},
                         "mass": 1.0}}}, "bodies.bar"),
    ({"initial": {"ground": {"q": 1}}}, "initial.ground"),
    ({"elements": {"s": {"type": "torsion_spring", "coordinate": "nobody", "stiffness": 1}}}, "elements.s.coordinate"),
])
def test_bad_dynamics_input(patch, location):
    d = al.load(EXAMPLES / "iftomm" / "a01_pendulum.yaml").to_dict() | patch
    with pytest.raises(al.ModelError) as e:
        al.model_from_dict(d)
    assert e.value.location == location


# ---- joint stops ------------------------------------------------------------------------------
def pendulum_on_stop(restitution, law=None, q0=0.0):
    """A01 with a stop at -60 deg (the bar falls from horizontal, q = 0, onto it)."""
    d = al.load(EXAMPLES / "iftomm" / "a01_pendulum.yaml").to_dict()
    d["bodies"]["bar"]["joint"] |= {"min": -60.0, "restitution": restitution}
    if law is not None:
        d["drivers"]["swing"]["force"] = law
    d["initial"] = {"bar": {"q": q0, "qd": 0.0}}
    return al.model_from_dict(d)


DROP = 9.81 * np.sin(np.radians(60.0))          # J: m g L sin 60, the energy the fall releases


@pytest.mark.parametrize("route", ["auto", "general"])
def test_elastic_stop_returns_the_bar_to_horizontal(route):
    r = Dynamics(pendulum_on_stop(1.0), route).run(np.linspace(0.0, 1.5, 1501))
    q = r.kinematics.q[:, 0]
    assert q.min() >= -60.0 - 1e-6
    first = np.argmax(q < -59.0)
    assert abs(q[first:].max()) < 1e-4                # deg: back up to horizontal
    E = r.kinetic + r.potential + r.dissipated
    assert np.abs(E - E[0]).max() < 1e-7 and r.dissipated.max() < 1e-9


@pytest.mark.parametrize("route", ["auto", "general"])
def test_rebound_height_and_energy_lost_with_restitution(route):
    """e = 0.5: the rebound keeps e^2 of the energy, so sin(peak) = -sin 60 (1 - e^2), and the
    bounces die out (a geometric series of shorter flights) with the bar resting on the stop."""
    e = 0.5
    r = Dynamics(pendulum_on_stop(e), route).run(np.linspace(0.0, 4.0, 4001))
    q, t = r.kinematics.q[:, 0], r.kinematics.values
    hit = np.argmax(r.dissipated > 0)
    assert np.isclose(r.dissipated[hit], (1 - e * e) * DROP, rtol=1e-6)
    peak = q[hit:hit + 400].max()
    assert np.isclose(peak, np.degrees(np.arcsin(-np.sin(np.radians(60.0)) * (1 - e * e))), atol=1e-3)
    assert np.isclose(r.dissipated[-1], DROP, rtol=1e-6)          # all of it, at rest
    assert np.abs(q[t > 3.0] + 60.0).max() < 1e-6
    E = r.kinetic + r.potential + r.dissipated
    assert np.abs(E - E[0]).max() < 1e-6


def test_plastic_stop_holds_until_the_torque_lifts_the_bar():
    """Resting on the stop (e = 0) under a torque 10 sin(pi t / 2) N m: the stop lets go when the
    torque reaches m g L cos 60 = 4.905 N m, at t = (2 / pi) asin(0.4905) = 0.3263 s."""
    law = {"type": "sine", "amplitude": 10.0, "frequency": 0.25}
    r = Dynamics(pendulum_on_stop(0.0, law, q0=-60.0)).run(np.linspace(0.0, 0.6, 601))
    q, t = r.kinematics.q[:, 0], r.kinematics.values
    release = 2 / np.pi * np.arcsin(9.81 * 0.5 / 10.0)
    assert np.abs(q[t < release] + 60.0).max() < 1e-9
    lifted = t[np.argmax(q > -60.0 + 1e-6)]
    assert release <= lifted < release + 0.005
    assert q[-1] > -59.0
    E = r.kinetic + r.potential + r.dissipated - r.applied
    assert np.abs(E - E[0]).max() < 1e-6


def test_initial_position_beyond_a_stop_is_bad_input():
    with pytest.raises(al.ModelError) as e:
        Dynamics(pendulum_on_stop(0.5, q0=-70.0)).run(np.linspace(0.0, 0.1, 3))
    assert e.value.location == "bodies.bar.joint.min"


def test_restitution_outside_zero_one_is_bad_input():
    d = al.load(EXAMPLES / "iftomm" / "a01_pendulum.yaml").to_dict()
    d["bodies"]["bar"]["joint"] |= {"min": -60.0, "restitution": 1.5}
    with pytest.raises(al.ModelError) as e:
        al.model_from_dict(d)
    assert e.value.location == "bodies.bar.joint.restitution"


def test_forward_efforts_equal_the_force_laws():
    """Inverse dynamics of the forward motion gives back the applied efforts: the force law
    where there is one (an independent route through the statics' equilibrium)."""
    law = {"type": "sine", "amplitude": 3.0, "frequency": 1.0}
    r = Dynamics(crank_rocker(law)).run(np.linspace(0.0, 0.5, 51))
    t = r.kinematics.values
    assert np.allclose(r.loads.effort["drive"], 3.0 * np.sin(2 * np.pi * t), atol=1e-6)
    free = Dynamics(pendulum(theta0=-30.0)).run(np.linspace(0.0, 0.5, 51))
    assert np.abs(free.loads.effort["swing"]).max() < 1e-9 * 9.81     # no force law: no effort


def test_result_table_and_plot(tmp_path):
    r = Dynamics(pendulum(damping=0.5, theta0=-30.0)).run(np.linspace(0.0, 0.5, 11))
    df = r.to_pandas()
    assert len(df) == 11 and {"time", "q:bar", "effort:swing", "energy.applied"} <= set(df.columns)
    fig = r.plot(tmp_path / "d.png")
    assert (tmp_path / "d.png").stat().st_size > 1000 and len(fig.axes) == 2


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
