"""The compiled DOP853 of forward dynamics (aerolink.dop853) against closed forms and scipy.

- A bar on a torsion spring without gravity (m L^2 = 1 kg m^2, k = 10 N m/rad) is the
  oscillator theta0 cos(sqrt(k) t): the default route's error over 2 s is below 10 rtol
  (of theta0) at rtol 1e-6 and 1e-9.
- The seed with its centring spring (benchmarks/dynamics.py), 1 s: the compiled route and
  scipy's DOP853 (method="DOP853") agree to a few rtol (degrees) at rtol 1e-8 and 1e-10, both
  within 100 rtol of scipy at rtol 1e-12; the same algorithm takes the same steps: the kernel
  evaluations (counted in scipy's right-hand side) within 10%.
- Stops: A01 falling onto a stop at -60 deg (e = 1, 0.5): the same impact times as scipy's
  route to 1e-9 s and the same final state; a dead centre stops both at the same time.
- The outputs come from the dense output: the steps do not depend on the output times.
"""
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate

import aerolink as al
from aerolink import dop853
from aerolink.dynamics import Dynamics
from aerolink.forward import ATOL, _stops
from test_dynamics import crank_rocker
from test_forward import pendulum_on_stop
from test_realtime import bar_on_spring

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def seed():
    """benchmarks/dynamics.py's model: the seed with a centring spring, released from 5 deg of stick."""
    d = al.load(EXAMPLES / "aileron.yaml").to_dict()
    d["elements"] = {"centring": {"type": "torsion_spring", "coordinate": "stick", "stiffness": 2.0e5,
                                  "damping": 50.0}}
    d["initial"] = {"stick": {"q": 5.0, "qd": 0.0}}
    return al.model_from_dict(d)


@pytest.fixture
def spy(monkeypatch):
    """Record every aerolink.dop853.solve (native) and solve_ivp (scipy) call: (route, Solution)."""
    calls = []
    native, scipy_ = dop853.solve, scipy.integrate.solve_ivp

    def solve(*a, **kw):
        s = native(*a, **kw)
        calls.append(("native", s))
        return s

    def solve_ivp(*a, **kw):
        s = scipy_(*a, **kw)
        calls.append(("scipy", s))
        return s

    monkeypatch.setattr(dop853, "solve", solve)
    monkeypatch.setattr(scipy.integrate, "solve_ivp", solve_ivp)
    return calls


def impacts(calls):
    """The event times of the recorded calls."""
    out = []
    for route, s in calls:
        if route == "native" and s.status == dop853.EVENT:
            out.append(s.t_event)
        elif route == "scipy" and s.status == 1:
            out.append(next(te[0] for te in s.t_events if len(te)))
    return np.array(out)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_oscillator_against_the_closed_form(spy, rtol):
    theta0, k = 10.0, 10.0
    t = np.linspace(0.0, 2.0, 201)
    r = Dynamics(bar_on_spring(k, theta0=theta0)).run(t, rtol)
    assert [c[0] for c in spy] == ["native"]
    err = np.abs(r.kinematics.coordinate("bar") - theta0 * np.cos(np.sqrt(k) * t)).max()
    assert err < 10 * rtol * theta0


@pytest.mark.parametrize("rtol", [1e-8, 1e-10])
def test_seed_equals_scipy_dop853(spy, rtol):
    dyn = Dynamics(seed())
    t = np.linspace(0.0, 1.0, 101)
    ref = dyn.run(t, 1e-12, "DOP853").kinematics.q
    spy.clear()
    a = dyn.run(t, rtol).kinematics.q
    b = dyn.run(t, rtol, "DOP853").kinematics.q
    assert [c[0] for c in spy] == ["native", "scipy"]
    scale = np.abs(ref).max()                       # deg
    assert np.abs(a - b).max() < 5 * rtol * scale
    assert np.abs(a - ref).max() < 100 * rtol * scale and np.abs(b - ref).max() < 100 * rtol * scale


@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
def test_seed_takes_scipys_steps(rtol):
    dyn = Dynamics(seed())
    c, k = dyn.compiled, dyn.k
    z0, zd0 = dyn.initial()
    y0 = np.concatenate([z0, zd0, [0.0, 0.0]])
    t = np.linspace(0.0, 1.0, 101)
    events = [(j, bound, side) for j, bound, side, _, _ in _stops(dyn)]
    s = dop853.solve(c, y0, 0.0, 1.0, t, rtol, rtol * ATOL, -1, None, events)
    n = [0]

    def rhs(t_, y):
        n[0] += 1
        return c.derivative(y, np.zeros(k), -1)

    ref = scipy.integrate.solve_ivp(rhs, (0.0, 1.0), y0, t_eval=t, method="DOP853", rtol=rtol, atol=rtol * ATOL)
    assert s.status == dop853.DONE and np.array_equal(s.t, ref.t)
    assert abs(s.nfev - n[0]) <= 0.1 * n[0]
    assert np.abs(s.y - ref.y).max() < 10 * rtol * np.abs(ref.y).max()


@pytest.mark.parametrize("e", [1.0, 0.5])
def test_stop_impacts_as_scipy(spy, e):
    dyn = Dynamics(pendulum_on_stop(e))
    t = np.linspace(0.0, 2.5, 251)
    a = dyn.run(t)
    native = impacts(spy)
    spy.clear()
    b = dyn.run(t, method="DOP853")
    ref = impacts(spy)
    assert len(native) == len(ref) >= 3
    assert np.abs(native - ref).max() < 1e-9
    assert np.abs(a.kinematics.q[-1] - b.kinematics.q[-1]).max() < 1e-6          # deg, 60 deg swings
    assert np.abs(a.kinematics.qd[-1] - b.kinematics.qd[-1]).max() < 1e-5        # deg/s
    assert abs(a.dissipated[-1] - b.dissipated[-1]) < 1e-8 * max(1.0, b.dissipated[-1])


def test_dead_centre_as_scipy():
    """test_realtime's crank-rocker with the rocker independent, thrown at 300 rad/s: both
    routes stop at the coupler's dead centre, at the same time (each to 1e-9 s)."""
    d = crank_rocker().to_dict()
    d["drivers"]["drive"]["coordinate"] = "rocker"
    d["initial"] = {"rocker": {"q": 0.0, "qd": 300.0}}
    m = al.model_from_dict(d)
    at = []
    for method in (None, "DOP853"):
        with pytest.raises(al.SolveError, match="dead centre or singular position of rod coupler") as err:
            Dynamics(m).run(np.linspace(0.0, 0.1, 11), method=method)
        at.append(err.value.at)
    assert 0.0 < at[0] < 0.01 and abs(at[0] - at[1]) < 2e-9


def test_outputs_are_dense_output_not_steps(spy):
    dyn = Dynamics(seed())
    coarse, fine = np.linspace(0.0, 0.5, 6), np.linspace(0.0, 0.5, 501)
    a = dyn.run(coarse)
    b = dyn.run(fine)
    (_, sa), (_, sb) = spy
    assert sa.nsteps == sb.nsteps and sa.nrejected == sb.nrejected
    assert np.abs(a.kinematics.q - b.kinematics.q[::100]).max() < 1e-12


def test_explicit_methods_and_force_laws_keep_scipy(spy):
    t = np.linspace(0.0, 0.2, 3)
    Dynamics(bar_on_spring(10.0, theta0=5.0)).run(t, method="DOP853")
    Dynamics(pendulum_on_stop(0.5, {"type": "constant", "value": 1.0})).run(t)
    assert [c[0] for c in spy] == ["scipy", "scipy"]
