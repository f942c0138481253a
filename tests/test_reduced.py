"""The compiled reduced equations (aerolink.reduced) against independent routes.

- The general route of Dynamics (joint-space mass matrix M, velocity terms h and the
  statics' generalized forces, reduced with B = dq/dz from the kinematics) computes the
  same Mr, Fr, q, B and b by other formulas: agreement to 1e-10 relative, on models with
  every force element (a bushing too), bodies on bodies, a slider, tilted axes and two
  independent coordinates.
- Conservative forces: Fr(z, zd = 0) = -dV/dz by central differences of the potential.
- Kinetic energy: Mr = d^2 T / dzd^2 (T is quadratic in zd) by central differences.
"""
from pathlib import Path

import numpy as np
import pytest

import aerolink as al
from aerolink.dynamics import Dynamics

ROOT = Path(__file__).resolve().parents[1]


def seed_everything():
    """The seed with every force element, loads with torques and per-input parts, a table
    hinge moment on one side, a force law on the stick and a rod with mass."""
    d = al.load(ROOT / "examples" / "aileron.yaml").to_dict()
    d["elements"] = {
        "centring": {"type": "torsion_spring", "coordinate": "stick", "stiffness": 2.0e5, "damping": 50.0,
                     "free_play": 0.5, "neutral": 1.0},
        "bungee": {"type": "spring", "between": ["grip", "TE_r"], "stiffness": 3.0, "damping": 0.2, "preload": 5.0},
    }
    d["loads"] = {
        "hand": {"body": "stick", "point": "grip", "force": [10, 5, 0], "torque": [1000, 200, 30],
                 "per_input": {"driver": "roll_input", "force": [1, 2, 3], "torque": [0, 0, 40]}},
        "gust": {"body": "aileron_l", "torque": [0, 3000, 0]},
    }
    d["surfaces"]["left"]["hinge_moment"] = {"table": {"deflection": [-30, 0, 30], "moment": [9e4, 1e4, -8e4]}}
    d["drivers"]["roll_input"]["force"] = {"type": "sine", "amplitude": 5e3, "frequency": 2.0}
    d["constraints"]["AB"]["mass"] = 0.8
    return al.model_from_dict(d)


_A = np.random.default_rng(11).normal(size=(6, 6))
BUSHING_K = _A @ _A.T + 6 * np.eye(6)          # symmetric positive definite, with coupling terms


def two_inputs():
    """k = 2: an arm on a crank (a body on a body, both driven), a rod from the arm to a
    rocker on a tilted axis, a slider pushed by a second rod, a bushing from the arm to
    the rocker; masses everywhere (m, N, kg)."""
    b = al.ModelBuilder("two inputs", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", [0, 0, 0], [0, 0.1, 1])
    b.add_revolute("arm", [0.3, 0, 0], [0.2, 0, 1], parent="crank")
    b.add_revolute("rocker", [0.9, 0.3, 0.05], [0.1, -0.2, 1])
    b.add_prismatic("slider", [1, 0.1, 0], origin=[0.0, -0.6, 0.0])
    b.add_point("T", "arm", [0.55, 0.1, 0.02])
    b.add_point("R", "rocker", [0.95, 0.55, 0.05])
    b.add_point("R2", "rocker", [0.9, 0.0, 0.1])
    b.add_point("S", "slider", [0.4, -0.6, 0.0])
    b.add_rod("coupler", "T", "R")
    b.add_rod("pusher", "R2", "S")
    b.add_driver("a", {"type": "constant", "value": 0}, coordinate="crank")
    b.add_driver("b", {"type": "constant", "value": 0}, coordinate="arm")
    d = b._d
    d["bodies"]["crank"] |= {"mass": 2.0, "com": [0.15, 0.01, 0], "inertia": [0.01, 0.02, 0.03, 0.001, 0, 0.002]}
    d["bodies"]["arm"] |= {"mass": 1.0, "com": [0.45, 0.05, 0.01], "inertia": [0.002, 0.004, 0.005, 0, 0.0005, 0]}
    d["bodies"]["rocker"] |= {"mass": 1.5, "com": [0.92, 0.3, 0.07], "inertia": [0.03, 0.01, 0.02, 0, 0, 0.001]}
    d["bodies"]["slider"] |= {"mass": 0.7, "com": [0.4, -0.6, 0.0], "inertia": [0.001, 0.001, 0.001, 0, 0, 0]}
    d["gravity"] = [0.5, -9.81, -1.0]
    d["elements"] = {"s": {"type": "spring", "between": ["S", "R"], "stiffness": 40.0, "damping": 2.0,
                           "free_length": 1.0, "preload": 3.0},
                     "t": {"type": "torsion_spring", "coordinate": "slider", "stiffness": 100.0, "damping": 1.0},
                     "bush": {"type": "bushing", "bodies": ["arm", "rocker"], "at": [0.7, 0.2, 0.03],
                              "stiffness": BUSHING_K.tolist(), "damping": (0.3 * BUSHING_K / BUSHING_K.max()).tolist()}}
    d["loads"] = {"p": {"body": "arm", "point": "T", "force": [1, 2, 3], "torque": [0.1, 0.2, 0.3],
                        "per_input": {"driver": "b", "torque": [0, 0, 0.5]}}}
    return al.model_from_dict(d)


def haug_with_masses():
    d = al.load(ROOT / "tests" / "models" / "haug_slider_crank.yaml").to_dict()
    d["bodies"]["crank"] |= {"mass": 0.5, "com": [0, 0.14, 0.12], "inertia": [0.001, 0.0005, 0.0005, 0, 0, 0]}
    d["bodies"]["slider"] |= {"mass": 0.3, "com": [0.2, 0, 0], "inertia": [0.0001, 0.0001, 0.0001, 0, 0, 0]}
    d["gravity"] = [0, 0, -9.81]
    d["constraints"]["rod"]["mass"] = 0.2
    return al.model_from_dict(d)


MODELS = {"seed": seed_everything, "two_inputs": two_inputs, "haug": haug_with_masses}


@pytest.mark.parametrize("name", list(MODELS))
def test_compiled_equals_general(name):
    model = MODELS[name]()
    fast, slow = Dynamics(model), Dynamics(model, route="general")
    assert fast.route == "compiled" and slow.route == "general"
    rng = np.random.default_rng(3)
    for t in (0.0, 0.137):
        z = rng.uniform(-0.15, 0.15, fast.k) * fast.cm.driver_scale / fast.cm.driver_scale.max()
        zd = rng.uniform(-2.0, 2.0, fast.k)
        a = fast.equations(t, z, zd, np.zeros(fast.cm.n))
        b = slow.equations(t, z, zd, np.zeros(fast.cm.n))
        for x, y in zip(a, b):
            assert np.allclose(x, y, rtol=1e-10, atol=1e-10 * np.abs(y).max()), (name, x, y)
        Tk, V = fast.compiled.energies[:2]
        assert np.isclose(Tk, slow.energies(b.q, b.B @ zd)[0], rtol=1e-10)
        assert np.isclose(V, slow.potential(b.q), rtol=1e-10, atol=1e-10)


def conservative(model_dict):
    """Only gravity and springs (no damping, loads, hinge moments or force laws)."""
    d = dict(model_dict)
    d["surfaces"], d["loads"] = {}, {}
    d["elements"] = {k: v | {"damping": [0.0] * 6 if v["type"] == "bushing" else 0.0}
                     for k, v in d.get("elements", {}).items()}
    d["drivers"] = {k: {kk: vv for kk, vv in v.items() if kk != "force"} for k, v in d["drivers"].items()}
    return al.model_from_dict(d)


@pytest.mark.parametrize("name", list(MODELS))
def test_generalized_force_is_minus_gradient_of_potential(name):
    dyn = Dynamics(conservative(MODELS[name]().to_dict()))
    z0 = np.full(dyn.k, 0.05)
    zero = np.zeros(dyn.k)
    Fr = dyn.equations(0.0, z0, zero, np.zeros(dyn.cm.n)).Fr
    h = 1e-6
    for i in range(dyn.k):
        e = np.eye(dyn.k)[i] * h
        dyn.equations(0.0, z0 + e, zero, np.zeros(dyn.cm.n))
        Vp = dyn.compiled.energies[1]
        dyn.equations(0.0, z0 - e, zero, np.zeros(dyn.cm.n))
        Vm = dyn.compiled.energies[1]
        assert np.isclose(Fr[i], -(Vp - Vm) / (2 * h), rtol=1e-6, atol=1e-8 * np.abs(Fr).max())


@pytest.mark.parametrize("name", list(MODELS))
def test_reduced_mass_is_the_hessian_of_kinetic_energy(name):
    dyn = Dynamics(MODELS[name]())
    z = np.full(dyn.k, 0.03)
    Mr = dyn.equations(0.0, z, np.zeros(dyn.k), np.zeros(dyn.cm.n)).Mr

    def T(zd):
        dyn.equations(0.0, z, zd, np.zeros(dyn.cm.n))
        return dyn.compiled.energies[0]

    h = 1e-3
    for i in range(dyn.k):
        for j in range(dyn.k):
            ei, ej = np.eye(dyn.k)[i] * h, np.eye(dyn.k)[j] * h
            d2 = (T(ei + ej) - T(ei - ej) - T(-ei + ej) + T(-ei - ej)) / (4 * h * h)
            assert np.isclose(Mr[i, j], d2, rtol=1e-7, atol=1e-9 * np.abs(Mr).max())


def test_forward_runs_agree_between_routes():
    model = seed_everything()
    times = np.linspace(0.0, 0.2, 21)
    a = Dynamics(model).run(times)
    b = Dynamics(model, route="general").run(times)
    assert np.abs(a.kinematics.q - b.kinematics.q).max() < 1e-6        # deg
    for col in ("energy.kinetic", "energy.potential", "energy.dissipated", "energy.applied", "force:CD"):
        x, y = a.columns()[col], b.columns()[col]
        assert np.allclose(x, y, rtol=1e-6, atol=1e-6 * np.abs(y).max()), col


def test_kernel_workspace_is_bounded_and_reused():
    # the derivative writes only into its workspace: the exact size gives the same numbers as a
    # larger one (bit for bit), a shorter one is refused with its status and touches nothing else
    from aerolink import _kernels as K

    dyn = Dynamics(seed_everything())
    c = dyn.compiled
    args = (*c.kernel_args, c.DI, c.IO, c.DF, c.FO)
    need = c.work.shape[0]
    y = np.array([0.05, 0.7, 0.0, 0.0])
    fext = np.array([1.5e3])
    big = np.full(need + 50, np.nan)
    out_a, out_b = np.zeros_like(c.out), np.zeros_like(c.out)
    a = K.derivative(*args, y, fext, -1, out_a, np.full(need, 7.0), np.ones(2, dtype=bool)).copy()
    b = K.derivative(*args, y, fext, -1, out_b, big, np.zeros(5, dtype=bool)).copy()
    assert out_a[-1] == -1 and np.array_equal(a, b) and np.array_equal(out_a, out_b)
    assert np.isfinite(a).all() and a[0] == y[1]
    out_c = np.zeros_like(c.out)
    K.derivative(*args, y, fext, -1, out_c, np.zeros(need - 1), np.zeros(2, dtype=bool))
    assert out_c[-1] == K.SMALL_WORK and not out_c[:-1].any()
    from aerolink.reduced import SINGULAR

    assert SINGULAR == K.SINGULAR


def test_kernel_linear_solve_and_interpolation_match_numpy():
    # the kernels' own LU with partial pivoting and table interpolation (so that they allocate
    # nothing) against numpy's
    from aerolink._kernels import _interp, _lu_solve

    rng = np.random.default_rng(5)
    for m in range(1, 6):
        for _ in range(20):
            A = rng.normal(size=(m, m))
            r = rng.normal(size=m)
            K, x = A.copy(), r.copy()
            assert _lu_solve(K, x, m)
            assert np.allclose(x, np.linalg.solve(A, r), rtol=1e-10, atol=1e-12)
    S = np.array([[1.0, 2.0], [2.0, 4.0]])
    assert not _lu_solve(S.copy(), np.ones(2), 2)
    xp = np.array([-30.0, -10.0, 0.0, 5.0, 30.0, 0.0, 0.0])      # 5 entries used, padded as in the layout
    fp = np.array([9e4, 2e4, 1e4, 1e4, -8e4, 0.0, 0.0])
    xs = np.concatenate([rng.uniform(-40, 40, 200), xp[:5], [-40.0, 40.0]])
    for x in xs:
        assert _interp(x, xp, fp, 5) == np.interp(x, xp[:5], fp[:5])
    assert np.isnan(_interp(np.nan, xp, fp, 5))
