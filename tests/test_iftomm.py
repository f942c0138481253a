"""IFToMM benchmarks A03 and A04 (docs/references.md, "Dynamics benchmarks").

- A04 Bricard linkage under gravity (examples/iftomm/a04_bricard.yaml): five 1 m, 1 kg slender
  rods on revolute tree joints, closed to the ground by a revolute closure of which one equation
  is redundant; released from rest, 10 s.  Energy drift over 10 s, the closure (all five of its
  equations, the redundant one too), and the threefold symmetry of the Bricard motion
  (alternate joint angles equal).
- A03 Andrews' squeezing mechanism (examples/iftomm/a03_andrews.yaml): the Hairer & Wanner test
  set's "andrews" problem.  Parameters from the test-set description (the same values in the
  deTestSet R package, ex_andrews.R, and the Assimulo / Modelica squeezer models); q at
  t = 0.03 s against the test-set reference to 1e-6 relative, and the work-energy balance of
  the driving torque.

Measured (DOP853, rtol 1e-9, one core): A04 10 s in ~19 s of wall time, energy drift 4.9e-8 J
(max kinetic energy 4.55 J), closure residual 3e-14 m; A03 0.03 s in ~15 s, largest relative
error against the reference 5.5e-9 (gamma), closure residual 1e-15 m, work-energy balance
9.5e-9 J against 0.52 J of work by the torque.
"""
from pathlib import Path

import numpy as np
import pytest

import aerolink as al
from aerolink.dynamics import Dynamics

IFTOMM = Path(__file__).resolve().parents[1] / "examples" / "iftomm"


# ---- A04 Bricard -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def bricard():
    return al.load(IFTOMM / "a04_bricard.yaml")


@pytest.fixture(scope="module")
def bricard_run(bricard):
    return Dynamics(bricard).run(np.linspace(0.0, 10.0, 1001))


def test_a04_bricard_structure(bricard):
    s = al.check(bricard)
    assert s.gruebler == 0
    assert s.mobility == 1
    assert len(s.redundant) == 1 and s.redundant[0]["constraint"] == "joint6"
    assert s.dof_with_drivers == 0


def test_a04_bricard_energy_over_10s(bricard_run):
    r = bricard_run
    E = r.kinetic + r.potential
    assert r.kinetic.max() > 4.0                     # J: it does fall and swing (4.55 J measured)
    assert np.abs(E - E[0]).max() < 1e-6             # J over 10 s (4.9e-8 measured)
    assert np.all(r.dissipated == 0.0)


def test_a04_bricard_closure_holds(bricard_run):
    k = bricard_run.kinematics
    assert k.residual.max() < 1e-10                  # every closure equation, redundant one included
    X = dict(zip(k.point_names, np.moveaxis(k.X, 1, 0)))
    assert np.abs(X["P5"] - [0.0, 0.0, 1.0]).max() < 1e-10          # sixth joint's centre
    # rod 5 turns about the sixth joint's axis x through (0, 0, 1): its far end P4 stays in x = 0
    assert np.abs(X["P4"][:, 0] - X["P5"][:, 0]).max() < 1e-10
    assert np.allclose(np.linalg.norm(X["P5"] - X["P4"], axis=1), 1.0, atol=1e-12)


def test_a04_bricard_threefold_symmetry(bricard_run):
    """The rotation by 120 deg about the cube diagonal (1, -1, 1) maps joint i to joint i + 2, so the
    one-degree-of-freedom motion from the symmetric start keeps q1 = q3 = q5 and q2 = q4."""
    q = bricard_run.kinematics.q
    assert np.ptp(q[:, 0]) > 170.0                   # deg: swings through most of a half turn
    assert np.abs(q[:, 2] - q[:, 0]).max() < 1e-6
    assert np.abs(q[:, 4] - q[:, 0]).max() < 1e-6
    assert np.abs(q[:, 3] - q[:, 1]).max() < 1e-6


def test_sparse_output_times_stay_on_the_integrated_branch(bricard):
    dense = Dynamics(bricard).run(np.linspace(0.0, 1.5, 16))
    sparse = Dynamics(bricard).run(np.array([0.0, 1.5]))
    # measured: rod2 = -152.58 deg instead of -27.42, energy 67.1 J instead of 0
    assert np.allclose(sparse.kinematics.q[-1], dense.kinematics.q[-1], atol=1e-6)
    assert abs(sparse.kinetic[-1] + sparse.potential[-1]) < 1e-6


# ---- A03 Andrews' squeezing mechanism ---------------------------------------------------------
# Test-set initial (design) position and reference solution at t = 0.03 s, absolute angles
# (beta, theta, gamma, phi, delta, Omega, epsilon), rad.
Q0 = np.array([-0.0617138900142764496358948458001, 0.0, 0.455279819163070380255912382449,
               0.222668390165885884674473185609, 0.487364979543842550225598953530,
               -0.222668390165885884674473185609, 1.23054744454982119249735015568])
Q_REF = np.array([15.81077119629904, -15.75637105984298, 0.04082224013073101, -0.5347301163226948,
                  0.5244099658805304, 0.5347301163226948, 1.048080741042263])
# aerolink body of each test-set angle; every tree joint is relative to its parent, as the test
# set's theta (rod on crank), phi (body 4 on body 5) and Omega (body 6 on body 7) are
ANDREWS_BODIES = ["crank", "rod", "lever", "link4", "arm5", "link6", "arm7"]
MOM = 0.033


@pytest.fixture(scope="module")
def andrews_run():
    model = al.load(IFTOMM / "a03_andrews.yaml")
    return Dynamics(model).run(np.linspace(0.0, 0.03, 301))


def test_a03_andrews_structure():
    s = al.check(al.load(IFTOMM / "a03_andrews.yaml"))
    assert s.mobility == 1 and s.rank == 6
    assert len(s.redundant) == 9                     # z, and the two tilts, of each planar closure


def test_a03_andrews_against_test_set(andrews_run):
    k = andrews_run.kinematics
    idx = [list(k.coordinates).index(b) for b in ANDREWS_BODIES]
    q = Q0 + k.q[-1, idx]
    err = np.abs(q - Q_REF) / np.abs(Q_REF)
    assert err.max() < 1e-6, err                     # 5.5e-9 measured
    assert k.residual.max() < 1e-10


def test_a03_andrews_work_energy_balance(andrews_run):
    """kinetic + potential (spring) - work of the driving torque = constant."""
    r = andrews_run
    k = r.kinematics
    beta = k.q[:, list(k.coordinates).index("crank")]
    balance = r.kinetic + r.potential - MOM * beta
    assert r.kinetic[-1] > 1.0                      # J
    assert np.abs(balance - balance[0]).max() < 1e-6 * np.abs(MOM * beta).max()   # 1.8e-8 measured


def test_a03_andrews_applied_work_is_the_torques(andrews_run):
    """energy.applied (the integrated power of the force law) = MOM (beta - beta_0)."""
    k = andrews_run.kinematics
    beta = k.q[:, list(k.coordinates).index("crank")]
    assert np.allclose(andrews_run.applied, MOM * (beta - beta[0]), rtol=1e-7, atol=1e-9)


# ---- A02 N-four-bar (N = 2) -----------------------------------------------------------------
# All three cranks turn together (two parallelograms): T = 3/2 phi'^2, V = 3.5 g sin(phi)
# (cranks: 1 kg, 1/3 kg m^2 about the pivot, centre at 0.5 m; couplers: 1 kg translating at
# the crank tips), so 3 phi'' = -3.5 g cos(phi), from phi = 45 deg at rest.
def a02_reference(times):
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda t, y: [y[1], -3.5 * 9.81 * np.cos(y[0]) / 3.0], (times[0], times[-1]),
                    [np.pi / 4, 0.0], t_eval=times, rtol=1e-12, atol=1e-12)
    return sol.y[0]


def test_a02_rigid_stops_at_the_first_singular_position():
    """The branches cross where every link is horizontal: aerolink stops there (exit 3) rather
    than continue on the anti-parallelogram branch.  Time to fall from 45 deg to 0 from
    energy: t* = integral_0^{pi/4} dphi / sqrt(7 g / 3 (sin 45 - sin phi))."""
    from scipy.integrate import quad

    t_star = quad(lambda p: 1.0 / np.sqrt(7 * 9.81 / 3 * (np.sin(np.pi / 4) - np.sin(p))), 0.0, np.pi / 4)[0]
    with pytest.raises(al.SolveError) as e:
        Dynamics(al.load(IFTOMM / "a02_four_bar.yaml")).run(np.linspace(0.0, 1.0, 101))
    assert e.value.constraint == "coupler1"
    assert abs(e.value.at - t_star) < 5e-5           # s (0.4195139 against 0.4195389)


def test_a02_compliant_couplers_pass_the_singular_positions():
    times = np.linspace(0.0, 1.0, 101)
    r = Dynamics(al.load(IFTOMM / "a02_four_bar_compliant.yaml")).run(times)
    q = r.kinematics.q
    phi = np.radians(45.0 + q[:, 0])
    assert phi.min() < -1.0                          # through the horizontal, down past -57 deg
    assert np.abs(phi - a02_reference(times)).max() < 0.01        # rad, couplers of 1e6 N/m
    assert np.abs(q[:, 1] - q[:, 0]).max() < 2.0 and np.abs(q[:, 2] - q[:, 0]).max() < 2.0   # deg: parallelogram
    E = r.kinetic + r.potential
    assert np.abs(E - E[0]).max() < 1e-6 * np.abs(r.potential).max()
