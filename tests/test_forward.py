"""Forward dynamics (aerolink.forward) against closed forms and independent routes.

- IFToMM A01 pendulum (docs/references.md): energy conserved, period against the
  exact elliptic-integral value T = 4 sqrt(L/g) K(m = sin^2(theta0/2)).
- Energy balance with damping: kinetic + potential + dissipated constant.
- Joint stops: an elastic stop returns the bar to its height; with restitution e
  the rebound keeps e^2 of the energy; a plastic stop holds the bar until the
  torque lifts it, at t = (2/pi) asin(m g L cos 60 / 10 N m).
- The efforts of a forward run are its force laws (the statics' equilibrium).
- At rtol = 100 eps the bar released horizontal follows th = -g t^2 / 2; a massless
  crank stalls where the rocker turns back (law of cosines).
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.special import ellipk

import aerolink as al
from aerolink.cli import main
from aerolink.dynamics import Dynamics
from test_dynamics import crank_rocker, pendulum

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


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


def test_energy_balance_with_damping():
    r = Dynamics(pendulum(damping=0.5, stiffness=2.0, theta0=-30.0)).run(np.linspace(0.0, 5.0, 501))
    total = r.kinetic + r.potential + r.dissipated
    assert r.dissipated[-1] > 0.1
    assert np.abs(total - total[0]).max() < 1e-6 * max(1.0, abs(total[0]))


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


@pytest.mark.parametrize("route", ["auto", "general"])
def test_the_loads_on_a_stop_carry_the_stops_force(route):
    """Resting on the stop under the torque above: the effort is the torque applied (not the
    torque plus the stop's), and the pivot carries the weight, m g = 9.81 N."""
    law = {"type": "sine", "amplitude": 10.0, "frequency": 0.25}
    r = Dynamics(pendulum_on_stop(0.0, law, q0=-60.0), route).run(np.linspace(0.0, 0.3, 31))
    loads, t = r.loads.columns(), r.kinematics.values
    assert np.abs(loads["effort:swing"] - 10.0 * np.sin(np.pi * t / 2)).max() < 1e-9
    resting = t > 0.0                       # (at t = 0 the run has not met the stop yet: it falls)
    assert np.abs(loads["reaction:bar.fx"][resting]).max() < 1e-9
    assert np.abs(loads["reaction:bar.fy"][resting] - 9.81).max() < 1e-9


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


# ---- bad input -------------------------------------------------------------------------------
@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("call, location", [
    (lambda d: d.run([0.0, np.nan]), "times"),
    (lambda d: d.run([0.0, np.inf]), "times"),
    (lambda d: d.run([0.0, 1j]), "times"),
    (lambda d: d.run([]), "times"),
    (lambda d: d.run([0.1, 0.0]), "times"),
    (lambda d: d.run([0.0, 0.1], rtol=1e-300), "rtol"),
    (lambda d: d.run([0.0, 0.1], rtol=np.nan), "rtol"),
    (lambda d: d.run([0.0, 0.1], rtol=1e-8 + 0j), "rtol"),
    (lambda d: d.run([0.0, 0.1], rtol=1.0), "rtol"),
    (lambda d: d.run([0.0, 0.1], method="Euler"), "method"),
])
def test_bad_arguments_are_model_errors(call, location):
    with pytest.raises(al.ModelError) as e:
        call(Dynamics(pendulum()))
    assert e.value.location == location


def test_rtol_floor_is_accepted():
    """At rtol = 100 eps the bar released horizontal follows th = -g t^2 / 2 (the next term
    of its series is of order g^3 t^6 / 240: 4e-12 rad at 10 ms)."""
    from aerolink.dynamics import RTOL_MIN

    r = Dynamics(pendulum()).run([0.0, 0.01], rtol=RTOL_MIN)
    assert np.isclose(np.radians(r.kinematics.q[-1, 0]), -9.81 * 0.01 ** 2 / 2, rtol=1e-7)


def test_a_run_of_one_sample_is_the_initial_state(tmp_path):
    """t-end 0: the bar at rest at -30 deg, kinetic energy 0 and potential -m g L sin 30
    (measured from the design position, horizontal)."""
    r = Dynamics(pendulum(theta0=-30.0)).run([0.0])
    assert len(r) == 1 and np.isclose(r.kinematics.q[0, 0], -30.0)
    assert r.kinetic[0] == 0.0 and np.isclose(r.potential[0], -9.81 * 0.5)
    assert np.isclose(r.loads.effort["swing"][0], 0.0)
    model = str(EXAMPLES / "iftomm" / "a01_pendulum.yaml")
    assert main(["dynamics", model, "--t-end", "0", "--dt", "0.1", "-o", str(tmp_path / "d.csv")]) == 0
    assert main(["inverse", model, "--t-end", "0", "--dt", "0.1"]) == 0


@pytest.mark.parametrize("route", ["auto", "general"])
def test_a_massless_crank_stalls_where_the_rocker_turns_back(route):
    """The crank without mass, gravity off, a constant torque: at the rocker's extreme (crank
    and coupler folded, |OB| = coupler - crank) the crank moves no mass and its acceleration is
    unbounded.  Closed form: B on the rocker's circle at |OB| = 2.50799 - 0.6 m from the crank
    pivot, the crank pointing away from B: q = phi + pi/2 with cos phi by the law of cosines."""
    import re

    d = crank_rocker({"type": "constant", "value": 5.0}).to_dict()
    d["bodies"]["crank"] = {k: v for k, v in d["bodies"]["crank"].items() if k not in ("mass", "com", "inertia")}
    d["gravity"] = [0, 0, 0]
    d["initial"] = {"crank": {"q": 0.0, "qd": 2.0}}
    with pytest.raises(al.SolveError, match="the independent coordinate drive moves no mass") as e:
        Dynamics(al.model_from_dict(d), route).run(np.linspace(0, 3, 31))
    coupler, rocker = np.hypot(2.3, 1.0), np.hypot(0.3, 1.6)
    ob = coupler - 0.6
    q = np.arccos((ob ** 2 + 2.0 ** 2 - rocker ** 2) / (2 * ob * 2.0)) + np.pi / 2
    assert np.isclose(float(re.search(r"drive = ([-+.\de]+)", str(e.value)).group(1)), q, atol=2e-5)
