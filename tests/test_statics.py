"""Statics along a sweep: driver efforts, rod forces, joint reactions, hinge moments.

Every expected value comes from outside ``aerolink.statics``:

- virtual power at every sample (docs/references.md, "Stick force by virtual work"):
  effort * ds + sum_i H_i d(delta_i) + sum of the loads' powers = 0, with the
  surface rates, point rates and body rates taken by finite differences of the
  sweep's deflections, point positions and coordinates (never from ``qd``);
- finite differences of a potential for conservative loads; gravity's power and
  potential from each body's weight m g (mass in kg x gravity in m/s^2 / newtons per
  force unit) at its centre of mass, a point added to the model at ``com`` so that the
  sweep carries it (a rod's mass half at each end);
- planar statics solved by hand: a crank held by a rod or an actuator,
  T = -tau / (r sin(gamma)); a crank and rocker; joint reactions from the free
  body of one crank and from the balance of the whole mechanism;
- unit conversions (1 lbf = 4.4482216152605 N exactly, by definition of the
  international pound: 0.45359237 kg x 9.80665 m/s^2);
- hinge moments H = q S c (C_h0 + b1 alpha + b2 delta), per radian (docs/references.md,
  "Hinge moments"), trailing edge down positive;
- rod sizing by hand (docs/references.md, "Rod sizing"): stress P / A, Euler load
  pi^2 E I / L^2 with L the distance of the rod's points in the file, margins
  allowable / |P| - 1.

Tolerances: 1e-9 relative for the virtual-power and potential checks (fourth-order
central differences with a step of 1e-3 of the input unit: truncation ~1e-13,
round-off ~1e-12); 1e-10 relative for the closed forms.
"""
from __future__ import annotations

import copy
import csv
import math
from pathlib import Path

import numpy as np
import pytest
from refgeom import rodrigues, rssr_terms, unit

import aerolink
from aerolink.cli import main
from aerolink.errors import ModelError
from aerolink.model import ModelBuilder, model_from_dict
from aerolink.statics import hinge_moment, loads

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "examples" / "aileron.yaml"
FLAP = ROOT / "examples" / "flap.yaml"
HAUG = Path(__file__).resolve().parent / "models" / "haug_slider_crank.yaml"
LBF = 4.4482216152605          # N per lbf (exact: 0.45359237 kg * 9.80665 m/s^2)
DEG = math.pi / 180.0
SINE = {"type": "sine", "amplitude": 1.0, "frequency": 1.0}      # value 0 at t = 0
WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")


def seed_dict() -> dict:
    return aerolink.load(SEED).to_dict()


def flap_dict() -> dict:
    return aerolink.load(FLAP).to_dict()


# ---- finite differences on a sweep ------------------------------------------------------------
H_FD = 1e-3                                                   # of the input unit (deg or mm)
STENCIL = ((-2, 1.0 / 12), (-1, -8.0 / 12), (1, 8.0 / 12), (2, -1.0 / 12))


def stencil_values(s):
    """The samples s followed by s + k h for each stencil offset k."""
    s = np.asarray(s, dtype=float)
    return np.concatenate([s] + [s + k * H_FD for k, _ in STENCIL])


def fd(a, n):
    """d/ds at the first n samples of an array laid out by stencil_values (leading axis)."""
    a = np.asarray(a)
    return sum(w * a[(i + 1) * n:(i + 2) * n] for i, (_, w) in enumerate(STENCIL)) / H_FD


def chain(model, body):
    """Tree joints from the ground down to `body`."""
    out = []
    while body != model.ground:
        out.append(body)
        body = model.bodies[body].joint.parent
    return out[::-1]


def rotations(model, res, body, n):
    """(n, 3, 3) rotation of `body` at the first n samples, by Rodrigues from the coordinates."""
    R = np.tile(np.eye(3), (n, 1, 1))
    k = model.angle_scale()
    for b in chain(model, body):
        j = model.bodies[b].joint
        if j.type == "revolute":
            q = res.kinematics.coordinate(b)[:n] * k
            R = R @ np.array([rodrigues(j.axis, t) for t in q])
    return R


def omega(model, res, body, n):
    """Angular velocity of `body` per unit input (rad per input unit), global, by finite
    differences of the coordinates: sum over its revolute ancestors of R_parent u dq/ds."""
    w = np.zeros((n, 3))
    k = model.angle_scale()
    for b in chain(model, body):
        j = model.bodies[b].joint
        if j.type == "revolute":
            u = np.einsum("nij,j->ni", rotations(model, res, j.parent, n) if j.parent != model.ground
                          else np.tile(np.eye(3), (n, 1, 1)), unit(j.axis))
            w += u * fd(res.kinematics.coordinate(b), n)[:, None] * k
    return w


def current_axis(model, res, body, n):
    """A tree joint's axis in the global frame at the first n samples."""
    j = model.bodies[body].joint
    if j.parent == model.ground:
        return np.tile(unit(j.axis), (n, 1))
    return np.einsum("nij,j->ni", rotations(model, res, j.parent, n), unit(j.axis))


def load_values(model, ld, driver, s):
    """Force and torque of a load at input values s: constant part plus per-input part
    (the swept driver's value, or another driver's value at t = 0, which it holds)."""
    n = len(s)
    F = np.zeros((n, 3)) + (np.asarray(ld.force) if ld.force is not None else 0.0)
    T = np.zeros((n, 3)) + (np.asarray(ld.torque) if ld.torque is not None else 0.0)
    if ld.per_input is not None:
        d = ld.per_input.driver
        v = s if d == driver else np.full(n, float(model.drivers[d].motion.evaluate(0.0)[0]))
        if ld.per_input.force is not None:
            F = F + v[:, None] * np.asarray(ld.per_input.force)
        if ld.per_input.torque is not None:
            T = T + v[:, None] * np.asarray(ld.per_input.torque)
    return F, T


KG = {"kg": 1.0, "lb": 0.45359237}                            # kg per mass unit (exact)
METRE = {"mm": 1e-3, "m": 1.0, "in": 0.0254}                  # m per length unit (exact)
NEWTON = {"N": 1.0, "lbf": LBF}                               # N per force unit


def with_weights(model):
    """The model with a point ``com_<body>`` at each body's centre of mass, and the
    weights [(point, W (3,) in the model's force unit)]: the bodies' at their centres of
    mass, each massive rod's half at each end."""
    d = model.to_dict()
    u = d.get("units", {})
    g = np.asarray(d.get("gravity") or (0.0, 0.0, 0.0), dtype=float)
    k = KG[u.get("mass", "kg")] * METRE[u.get("length", "mm")] / NEWTON[u.get("force", "N")]
    out = []
    for name, b in d["bodies"].items():
        if b.get("mass") is not None:
            d["points"][f"com_{name}"] = {"body": name, "at": list(b["com"])}
            out.append((f"com_{name}", k * b["mass"] * g))
    for c in d.get("constraints", {}).values():
        if c.get("type") == "rod" and c.get("mass") is not None:
            out += [(p, 0.5 * k * c["mass"] * g) for p in c["between"]]
    return model_from_dict(d), out


def power_terms(model, driver, s):
    """The terms of the virtual power per unit input at samples s, force x length per input
    unit: effort, each surface's H d(delta)/ds, each load's F . dX/ds + T . omega, and
    gravity's sum of W . dX_com/ds."""
    n = len(s)
    model, weights = with_weights(model)
    res = loads(model, driver, stencil_values(s))
    terms = {"effort": res.effort[driver][:n] * model.driver_scale(driver)}
    for name in model.surfaces:
        terms[f"surface {name}"] = res.hinge_moment[name][:n] * fd(res.deflection[name], n) * model.angle_scale()
    for name, ld in model.loads.items():
        F, T = load_values(model, ld, driver, np.asarray(s, dtype=float))
        p = np.zeros(n)
        if ld.point is not None:
            p += np.einsum("ni,ni->n", F, fd(res.kinematics.point(ld.point), n))
        if ld.body != model.ground:
            p += np.einsum("ni,ni->n", T, omega(model, res, ld.body, n))
        terms[f"load {name}"] = p
    if weights:
        terms["gravity"] = sum(W @ fd(res.kinematics.point(pt), n).T for pt, W in weights)
    return terms


def assert_power_balance(terms, rtol=1e-9):
    total = sum(terms.values())
    scale = sum(np.abs(t) for t in terms.values())
    assert np.all(scale > 0)
    bad = np.abs(total) > rtol * scale
    assert not bad.any(), f"virtual power off by {np.max(np.abs(total) / scale):.3g} relative: {terms}"


# ---- models ----------------------------------------------------------------------------------

def seed_with_loads() -> aerolink.Model:
    """The seed plus a grip force, a trim spring (a torque per degree of stick), forces and
    torques on an aileron, the idler (also per input) and a bellcrank, off their axes too."""
    d = seed_dict()
    d["points"]["hand_pt"] = {"body": "stick", "at": [0, 0, 400]}
    d["loads"] = {
        "hand": {"body": "stick", "point": "hand_pt", "force": [0, 30, 5]},
        "trim_spring": {"body": "stick", "per_input": {"driver": "roll_input", "torque": [-200, 50, 0]}},
        "gust": {"body": "aileron_r", "point": "TE_r", "force": [0, 0, -40], "torque": [10, 0, 3000]},
        "push": {"body": "idler", "point": "E", "force": [5, -10, 20]},
        "spring": {"body": "idler", "point": "A1", "per_input": {"driver": "roll_input", "force": [0, 2, 1]}},
        "twist": {"body": "bellcrank_l", "torque": [0, 0, 1500]},
    }
    return model_from_dict(d)


def nested_model():
    """An arm on the ground (driven) carrying a tab on its own revolute joint, held by a rod to
    the ground; a trim wheel driven by a second driver, held at 3 deg during the arm's sweep,
    whose value scales a load on the arm (per_input of the held driver)."""
    b = ModelBuilder("arm and tab")
    b.add_revolute("arm", origin=[0, 0, 0], axis=[0, 0, 1])
    b.add_revolute("tab", origin=[200, 0, 0], axis=[0, 1, 0], parent="arm")
    b.add_revolute("wheel", origin=[0, 0, -300], axis=[1, 0, 0])
    b.add_point("Tp", "tab", [200, 0, -60])
    b.add_point("TT", "tab", [260, 10, 5])
    b.add_point("G", "ground", [-100, 0, -60])
    b.add_point("K", "arm", [100, 20, 0])
    b.add_rod("link", "Tp", "G")
    b.add_driver("turn", SINE, coordinate="arm")
    b.add_driver("trim", {"type": "sine", "amplitude": 1.0, "frequency": 1.0, "offset": 3.0}, coordinate="wheel")
    b.add_load("tab_air", "tab", point="TT", force=[3, -4, 12], torque=[50, 300, -20])
    b.add_load("arm_spring", "arm", point="K", force=[0, -2, 0], per_input={"driver": "turn", "torque": [0, 0, -40]})
    b.add_load("trim_bias", "arm", per_input={"driver": "trim", "torque": [1, 2, 25]})
    b.add_load("wheel_torque", "wheel", torque=[-70, 5, 0])
    return b.build()


def haug_with_load():
    """The spatial slider-crank (tests/models) with a force on the slider and a torque on the crank."""
    d = aerolink.load(HAUG).to_dict()
    d["loads"] = {"press": {"body": "slider", "point": "sleeve", "force": [-50, 3, 4]},
                  "drag": {"body": "crank", "torque": [2, 1, -1]}}
    return model_from_dict(d)


MODELS = {
    "seed": (lambda: aerolink.load(SEED), "roll_input", np.linspace(-14.5, 14.5, 9)),
    "flap": (lambda: aerolink.load(FLAP), "stroke", np.linspace(0.0, 59.0, 9)),
    "seed_with_loads": (seed_with_loads, "roll_input", np.linspace(-14.5, 14.5, 9)),
    "nested": (nested_model, "turn", np.linspace(-12.0, 12.0, 7)),
    "haug": (haug_with_load, "phi", np.linspace(-60.0, 60.0, 7)),
    "cardan_rack": (lambda: aerolink.load(SEED.parent / "cardan_rack.yaml"), "wheel_input", np.linspace(-50.0, 50.0, 5)),
}


# ---- virtual power ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", list(MODELS))
def test_virtual_power_balances_at_every_sample(name):
    build, driver, s = MODELS[name]
    assert_power_balance(power_terms(build(), driver, s))


def test_batched_efforts_balance_virtual_power():
    """The batched statics (statics.variant_loads) of variants of the seed with loads and
    gravity, each with its own holes, trailing edge, rod lengths and hinge and stick axes:
    effort * ds + sum H d(delta) + the loads' and gravity's powers = 0 at every sample, with
    the rates by finite differences of each variant's own kinematics (Kinematics.variants at
    the stencil's input values) and each load's torque on its variant's own axis."""
    from aerolink.kinematics import Kinematics
    from aerolink.statics import Design, variant_loads

    model, weights = with_weights(seed_with_loads())
    kin = Kinematics(model)
    cm, k = kin.cm, model.angle_scale()
    rng = np.random.default_rng(4)
    s = np.linspace(-12.0, 12.0, 5)
    n, values, V = len(s), stencil_values(s), 3
    rows = len(stencil_values(s))
    rep = lambda v: np.repeat(np.asarray(v, dtype=float), rows, axis=0)
    points = {p: rep(np.asarray(model.points[p].at) + rng.normal(0.0, 0.5, (V, 3))) for p in ("C", "TE_r", "hand_pt", "E")}
    axes = {b: rep([unit(np.asarray(model.bodies[b].joint.axis) + rng.normal(0.0, 0.01, 3)) for _ in range(V)])
            for b in ("aileron_r", "stick", "idler")}
    lengths = {r: rep(model.rod_length(r) + rng.uniform(-0.5, 0.5, V)) for r in ("CD", "EF")}
    r = kin.variants("roll_input", np.tile(values, V), points=points, axes=axes, lengths=lengths)
    assert not r.failed.any()
    res = variant_loads(kin, "roll_input", r, Design({cm.point_names.index(p): v for p, v in points.items()},
                                                     {cm.body_names.index(b): v for b, v in axes.items()}))
    for i in range(V):
        at = slice(i * rows, (i + 1) * rows)
        X = lambda p: r.X[at, cm.point_names.index(p)]
        terms = {"effort": res.effort["roll_input"][at][:n] * model.driver_scale("roll_input")}
        for name in model.surfaces:
            terms[f"surface {name}"] = res.hinge_moment[name][at][:n] * fd(res.deflection[name][at], n) * k
        for name, ld in model.loads.items():
            F, T = load_values(model, ld, "roll_input", s)
            u = axes[ld.body][at][:n] if ld.body in axes else np.tile(unit(model.bodies[ld.body].joint.axis), (n, 1))
            w = u * fd(r.q[at, cm.coordinates.index(ld.body)], n)[:, None] * k     # every body hangs on the wing
            terms[f"load {name}"] = (np.einsum("ni,ni->n", F, fd(X(ld.point), n)) if ld.point else 0.0) + \
                np.einsum("ni,ni->n", T, w)
        terms["gravity"] = sum(W @ fd(X(pt), n).T for pt, W in weights)
        assert_power_balance(terms)


def test_jacobian_of_a_configuration_is_the_jacobian():
    """CompiledModel.jacobian_at, the statics' Jacobian from a configuration given whole, on
    the model of every joint and closure kind: equals CompiledModel.jacobian (itself checked
    against finite differences in test_compiled) to 1e-13 of its largest entry."""
    from test_compiled import _mixed_model

    from aerolink.compiled import compile_model

    cm = compile_model(_mixed_model())
    q = np.random.default_rng(2).normal(scale=0.4, size=(6, cm.n))
    R, t, S = frames = cm.frames(q)
    J = cm.jacobian(q)
    assert np.max(np.abs(cm.jacobian_at(q, R, cm.positions(q, frames), S) - J)) <= 1e-13 * np.max(np.abs(J))
    assert len(cm.line_row) and len(cm.dot_row) and len(cm.sph_row) and len(cm.cpl_row)


def test_frames_of_many_rows_are_the_frames():
    """The statics' frames of many rows (laid out rows-last, with a design study's varied axes)
    on the model of every joint kind: equal to CompiledModel.frames on the design axes, and on
    axes turned per row equal to CompiledModel.frames of that row's model compiled anew."""
    from test_compiled import _mixed_model

    from aerolink.compiled import compile_model
    from aerolink.statics import _frames

    m = _mixed_model()
    cm = compile_model(m)
    q = np.random.default_rng(3).normal(scale=0.4, size=(4, cm.n))
    for got, want in zip(_frames(cm, q, {}), cm.frames(q)):
        assert np.max(np.abs(got - want)) <= 1e-13 * max(1.0, np.max(np.abs(want)))
    axes = {"crank": [0.3, 0.1, 1.0], "arm": [0.1, 1.0, 0.5], "gear": [0.1, 0.2, 1.0], "rack": [1.0, 0.4, 0.1]}
    rows = {cm.body_names.index(b): np.tile(unit(u), (4, 1)) for b, u in axes.items()}
    d = m.to_dict()
    for b, u in axes.items():
        d["bodies"][b]["joint"]["axis"] = u
    other = compile_model(model_from_dict(d))
    for got, want in zip(_frames(cm, q, rows), other.frames(q)):
        assert np.max(np.abs(got - want)) <= 1e-13 * max(1.0, np.max(np.abs(want)))


def test_virtual_power_of_the_flap_actuator_per_mm():
    """Actuator force (N) times 1 mm of stroke against H d(delta) (N mm x rad per mm)."""
    m = aerolink.load(FLAP)
    terms = power_terms(m, "stroke", np.linspace(0.0, 59.0, 5))
    assert set(terms) == {"effort", "surface main_flap"} | ({"gravity"} if m.gravity else set())
    assert_power_balance(terms)


def test_stick_force_is_the_sum_of_hinge_moments_times_gearing():
    """docs/references.md: F ds = sum(H_i d delta_i); the effort the driver supplies is its
    negative (here with the weights' power sum W . dX_com, the seed having gravity)."""
    m, weights = with_weights(aerolink.load(SEED))
    assert weights
    s = np.linspace(-10.0, 10.0, 5)
    res = loads(m, "roll_input", stencil_values(s))
    n = len(s)
    pilot = sum(res.hinge_moment[k][:n] * fd(res.deflection[k], n) for k in m.surfaces)  # N mm per rad of stick
    pilot = pilot + sum(W @ fd(res.kinematics.point(pt), n).T for pt, W in weights) / DEG
    np.testing.assert_allclose(res.effort["roll_input"][:n], -pilot, rtol=1e-9, atol=1e-9 * np.abs(pilot).max())


# ---- potentials of conservative loads ---------------------------------------------------------

def test_effort_is_the_derivative_of_a_potential_seed():
    """Constant force F at a hand point, constant hinge moments and a linear trim spring about the
    stick axis: V(s) = -F . X_hand(s) - sum H_i delta_i(s) - k s^2 / 2 (rad) - sum W . X_com(s)
    (the seed's gravity), effort = dV/d(theta)."""
    d = seed_dict()
    d["points"]["hand_pt"] = {"body": "stick", "at": [0, 0, 400]}
    H = {"right": -2000.0, "left": 3500.0}
    for name, h in H.items():
        d["surfaces"][name]["hinge_moment"] = {"constant": h}
    kt = 150.0                                                      # N mm per deg of stick, about +x
    F = np.array([7.0, -40.0, 12.0])
    d["loads"] = {"hand": {"body": "stick", "point": "hand_pt", "force": F.tolist()},
                  "trim": {"body": "stick", "per_input": {"driver": "roll_input", "torque": [kt, 0, 0]}}}
    m, weights = with_weights(model_from_dict(d))
    s = np.linspace(-14.0, 14.0, 8)
    n = len(s)
    v = stencil_values(s)
    res = loads(m, "roll_input", v)
    V = -res.kinematics.point("hand_pt") @ F - sum(h * res.deflection[k] * DEG for k, h in H.items()) \
        - kt * v * v * DEG / 2 - sum(res.kinematics.point(pt) @ W for pt, W in weights)   # N mm
    dV = fd(V, n) / DEG                                              # N mm per rad of stick
    np.testing.assert_allclose(res.effort["roll_input"][:n], dV, rtol=1e-9, atol=1e-9 * np.abs(dV).max())


def test_effort_is_the_derivative_of_a_potential_actuator():
    """The flap without its hinge moment, a constant force at the trailing edge: the
    actuator's push (N) is dV/ds with V = -F . X_TE(s), s the stroke in mm."""
    d = flap_dict()
    del d["surfaces"]
    F = np.array([30.0, 0.0, 800.0])                                # up and aft: lifts the flap
    d["loads"] = {"air": {"body": "flap", "point": "TE", "force": F.tolist()}}
    m = model_from_dict(d)
    s = np.linspace(0.0, 59.0, 6)
    n = len(s)
    res = loads(m, "stroke", stencil_values(s))
    dV = fd(-res.kinematics.point("TE") @ F, n)
    np.testing.assert_allclose(res.effort["stroke"][:n], dV, rtol=1e-9, atol=1e-9 * np.abs(dV).max())
    assert np.all(res.effort["stroke"][:n] > 0)        # holding a flap against upward air: push


# ---- a crank held by a rod or an actuator: closed forms --------------------------------------

def crank_actuator(torque, Q=(-60.0, -180.0, 0.0), r=100.0, units=None, k=1.0):
    """Crank about z through the origin, pin P = (r, 0, 0); a linear actuator from P to the
    ground point Q; a torque load on the crank.  Lengths times k (for unit changes)."""
    b = ModelBuilder("crank and actuator", units=units)
    b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 0, 1])
    b.add_point("P", "crank", [r * k, 0, 0])
    b.add_point("Q", "ground", [x * k for x in Q])
    b.add_rod("act", "P", "Q")
    b.add_driver("stroke", SINE, constraint="act")
    b.add_load("spring", "crank", torque=list(torque))
    return b.build()


def crank_angle(s, Q, r):
    """Crank angle (rad) at actuator extension s, by hand: |P(t) - Q| = L0 + s with
    P(t) = r (cos t, sin t): Qx cos t + Qy sin t = (r^2 + |Q|^2 - L^2) / (2 r)."""
    Qx, Qy = Q[0], Q[1]
    L0 = math.hypot(r - Qx, Qy)
    rho = math.hypot(Qx, Qy)
    out = []
    for si in s:
        d = (r * r + rho * rho - (L0 + si) ** 2) / (2 * r)
        roots = [math.atan2(Qy, Qx) + sg * math.acos(d / rho) for sg in (1, -1)]
        out.append(min((math.remainder(t, 2 * math.pi) for t in roots), key=abs))
    return np.array(out)


def rod_tension_by_hand(t, Q, r, tau_z):
    """Crank free body about its pivot: tau_z + T (r_hat x e_hat)_z r = 0, e_hat from the
    pin towards Q (a tension pulls the pin towards Q); (r_hat x e_hat)_z = sin(gamma)."""
    P = np.stack([r * np.cos(t), r * np.sin(t)], axis=1)
    e = (np.asarray(Q[:2]) - P) / np.linalg.norm(np.asarray(Q[:2]) - P, axis=1, keepdims=True)
    sin_gamma = np.cos(t) * e[:, 1] - np.sin(t) * e[:, 0]
    return -tau_z / (r * sin_gamma), P, e


@pytest.mark.parametrize("Q", [(-60.0, -180.0, 0.0), (100.0, -200.0, 0.0), (250.0, -190.0, 0.0)])
def test_crank_and_actuator_rod_force_closed_form(Q):
    tau = 5000.0                                            # N mm about +z
    m = crank_actuator([0, 0, tau], Q=Q)
    s = np.linspace(-20.0, 20.0, 7)
    res = loads(m, "stroke", s)
    t = crank_angle(s, Q, 100.0)
    np.testing.assert_allclose(res.kinematics.coordinate("crank") * DEG, t, atol=1e-10)
    T, _, _ = rod_tension_by_hand(t, Q, 100.0, tau)
    np.testing.assert_allclose(res.force["act"], T, rtol=1e-10)
    np.testing.assert_allclose(res.effort["stroke"], -T, rtol=1e-10)   # push positive


def test_tension_and_compression_signs():
    """Rod at right angles to the crank arm: P = (100, 0, 0), Q = (100, -200, 0).  A torque
    +z swings P towards +y, away from Q: the rod holds it back in tension, T = tau / r; the
    actuator must pull (effort negative).  The reversed torque puts it in compression."""
    Q = (100.0, -200.0, 0.0)
    for tau, sign in ((800.0, 1.0), (-800.0, -1.0)):
        res = loads(crank_actuator([0, 0, tau], Q=Q), "stroke", [0.0])
        assert res.force["act"][0] == pytest.approx(sign * 8.0, rel=1e-12)
        assert res.effort["stroke"][0] == pytest.approx(-sign * 8.0, rel=1e-12)


def test_actuator_pushes_to_hold_the_flap_against_its_hinge_moment():
    """examples/flap.yaml: the air pushes the trailing edge up (H < 0 for delta > 0) and
    extending the actuator lowers the flap, so the actuator pushes (effort > 0, rod in
    compression)."""
    m = aerolink.load(FLAP)
    s = np.linspace(1.0, 59.0, 8)
    res = loads(m, "stroke", stencil_values(s))
    n = len(s)
    assert np.all(fd(res.deflection["main_flap"], n) > 0)
    assert np.all(res.hinge_moment["main_flap"][:n] < 0)
    assert np.all(res.effort["stroke"][:n] > 0)
    np.testing.assert_array_equal(res.force["actuator"], -res.effort["stroke"])


def crank_rocker(H0=-20000.0, units=None):
    """Crank (driven, axis y through the origin) and rocker (a surface, axis y through
    (400, 0, 0)) joined by a rod P1-H drawn at general angles in the x-z plane."""
    b = ModelBuilder("crank and rocker", units=units)
    b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 1, 0])
    b.add_revolute("rocker", origin=[400, 0, 0], axis=[0, 1, 0])
    b.add_point("P1", "crank", [30, 0, -75])
    b.add_point("H", "rocker", [380, 0, -110])
    b.add_point("TE", "rocker", [650, 0, 0])
    b.add_rod("rod", "P1", "H")
    b.add_driver("input", SINE, coordinate="crank")
    b.add_surface("surf", "rocker", "TE", {"constant": H0})
    return b.build()


def rssr(O, u, p, Q, L):
    """docs/references.md, RSSR loop: a cos t + b sin t = d; the root nearest 0."""
    a, b, base = rssr_terms(O, u, p, Q)
    d = L * L - base
    roots = [math.atan2(b, a) + sg * math.acos(d / math.hypot(a, b)) for sg in (1, -1)]
    return min((math.remainder(t, 2 * math.pi) for t in roots), key=abs)


@pytest.mark.parametrize("H0", [-20000.0, 15000.0])
def test_crank_and_rocker_by_hand(H0):
    """Rocker free body: H0 (about +y: it turns the trailing edge, aft of the hinge, down)
    + ((H - O2) x T e)_y = 0, e from H towards P1; crank free body: E + ((P1 - O1) x (-T e))_y
    = 0.  A negative hinge moment swings the horn (below the hinge) aft, away from the
    crank: tension; a positive one: compression."""
    m = crank_rocker(H0)
    y = np.array([0.0, 1.0, 0.0])
    O2, P10, H_0 = np.array([400.0, 0, 0]), np.array([30.0, 0, -75]), np.array([380.0, 0, -110])
    L = np.linalg.norm(P10 - H_0)
    s = np.linspace(-15.0, 15.0, 7)
    res = loads(m, "input", s)
    for i, si in enumerate(s):
        P1 = rodrigues(y, si * DEG) @ P10
        t2 = rssr(O2, y, H_0, P1, L)
        assert res.kinematics.coordinate("rocker")[i] * DEG == pytest.approx(t2, abs=1e-10)
        Hc = O2 + rodrigues(y, t2) @ (H_0 - O2)
        e = unit(P1 - Hc)
        T = -H0 / (np.cross(Hc - O2, e) @ y)
        E = -np.cross(P1, -T * e) @ y
        assert res.force["rod"][i] == pytest.approx(T, rel=1e-10)
        assert res.effort["input"][i] == pytest.approx(E, rel=1e-10)
        assert res.deflection["surf"][i] == pytest.approx(res.kinematics.coordinate("rocker")[i], rel=1e-12)
        # reactions: the rocker and the crank are each pinned and loaded by one rod end and
        # pure torques about their axes, so their reactions are the rod end forces reversed
        np.testing.assert_allclose(res.reaction["rocker"][i], np.r_[-T * e, 0, 0, 0], atol=1e-9 * abs(T) * 100)
        np.testing.assert_allclose(res.reaction["crank"][i], np.r_[T * e, 0, 0, 0], atol=1e-9 * abs(T) * 100)
    assert np.all(np.sign(res.force["rod"]) == (1.0 if H0 < 0 else -1.0))


def test_reaction_by_hand_crank_with_off_axis_torque():
    """Crank free body: parent reaction R + rod force T e + applied torque tau (about the
    pivot, with moment of the rod force r x T e along z only): R_F = -T e,
    R_M = -(tau + r x T e) = (-tau_x, -tau_y, 0)."""
    Q, tau = (-60.0, -180.0, 0.0), np.array([30.0, -40.0, 5000.0])
    m = crank_actuator(tau, Q=Q)
    s = np.linspace(-20.0, 20.0, 5)
    res = loads(m, "stroke", s)
    t = crank_angle(s, Q, 100.0)
    T, _, e = rod_tension_by_hand(t, Q, 100.0, tau[2])
    R = res.reaction["crank"]
    np.testing.assert_allclose(R[:, 0], -T * e[:, 0], rtol=1e-10)
    np.testing.assert_allclose(R[:, 1], -T * e[:, 1], rtol=1e-10)
    np.testing.assert_allclose(R[:, 2], 0.0, atol=1e-10)
    np.testing.assert_allclose(R[:, 3:], np.tile([-tau[0], -tau[1], 0.0], (len(s), 1)), atol=1e-9)


def test_reaction_by_hand_nested_tab():
    """The tab (on the arm) is loaded by its rod and its load only: its reaction from the arm
    is minus their sum, and minus their moment about the tab's joint origin (which moves
    with the arm)."""
    m = nested_model()
    s = np.linspace(-12.0, 12.0, 5)
    res = loads(m, "turn", s)
    n = len(s)
    X = res.kinematics.point
    R_arm = rotations(m, res, "arm", n)
    o = np.einsum("nij,j->ni", R_arm, [200.0, 0, 0])
    e = (X("G") - X("Tp")) / np.linalg.norm(X("G") - X("Tp"), axis=1, keepdims=True)
    Frod = res.force["link"][:, None] * e                       # on the tab at Tp
    F, T = np.array([3.0, -4, 12]), np.array([50.0, 300, -20])
    RF = -(Frod + F)
    RM = -(T + np.cross(X("TT") - o, F) + np.cross(X("Tp") - o, Frod))
    np.testing.assert_allclose(res.reaction["tab"][:, :3], RF, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(res.reaction["tab"][:, 3:], RM, rtol=1e-10, atol=1e-7)


def test_held_driver_effort_and_per_input_load_of_a_held_driver():
    """The trim wheel is held (value 3 at t = 0) while the arm sweeps: its effort balances the
    torque on it about its axis, and the arm's per-input load of 'trim' is 3 x its rate."""
    m = nested_model()
    s = np.linspace(-12.0, 12.0, 5)
    res = loads(m, "turn", s)
    np.testing.assert_allclose(res.kinematics.coordinate("wheel"), 3.0, rtol=1e-12)
    np.testing.assert_allclose(res.effort["trim"], 70.0, rtol=1e-10)     # -(tau . x) with tau_x = -70
    assert set(res.effort) == {"turn", "trim"}


@pytest.mark.parametrize("name", ["seed_with_loads", "flap", "nested", "haug"])
def test_joint_reactions_carry_no_moment_about_their_axis(name):
    """A revolute joint transmits no moment about its own (current) axis, driven or not (the
    driver's torque is the effort, not a reaction); a prismatic one no force along its slide."""
    build, driver, s = MODELS[name]
    m = build()
    res = loads(m, driver, s)
    n = len(s)
    scale = max(np.abs(w).max() for w in res.reaction.values())
    for body, w in res.reaction.items():
        j = m.bodies[body].joint
        a = current_axis(m, res, body, n)
        part = w[:, 3:] if j.type == "revolute" else w[:, :3]
        along = np.einsum("ni,ni->n", part, a)
        assert np.all(np.abs(along) <= 1e-9 * scale), (body, along)


def external_wrench(m, res, driver, s, weights=()):
    """Sum of the forces and of the moments about the global origin on the whole moving
    mechanism, from everything but the ground joints' reactions: applied loads, hinge moments
    (H about the hinge direction that turns the trailing edge down), drivers' efforts on
    ground-hinged coordinates, and rods that end on the ground (T along the rod towards the
    ground point), and the weights (`weights`, as from with_weights)."""
    n = len(s)
    F = np.zeros((n, 3))
    M = np.zeros((n, 3))
    X = res.kinematics.point
    for pt, W in weights:
        F += W
        M += np.cross(X(pt), W)
    for name, ld in m.loads.items():
        if ld.body == m.ground:
            continue
        f, t = load_values(m, ld, driver, s)
        F += f
        M += t
        if ld.point is not None:
            M += np.cross(X(ld.point), f)
    up = unit(m.up)
    for name, srf in m.surfaces.items():
        j = m.bodies[srf.body].joint
        assert j.parent == m.ground
        u = unit(j.axis)
        down = u if np.cross(u, np.subtract(m.points[srf.trailing_edge].at, j.origin)) @ up < 0 else -u
        M += res.hinge_moment[name][:, None] * down
    for name, drv in m.drivers.items():
        if drv.coordinate is not None and m.bodies[drv.coordinate].joint.parent == m.ground:
            M += res.effort[name][:, None] * unit(m.bodies[drv.coordinate].joint.axis)
    for name, c in m.constraints.items():
        p, q = c.between
        for a, g in ((p, q), (q, p)):
            if m.points[g].body == m.ground and m.points[a].body != m.ground:
                e = (X(g) - X(a)) / np.linalg.norm(X(g) - X(a), axis=1, keepdims=True)
                f = res.force[name][:, None] * e
                F += f
                M += np.cross(X(a), f)
    return F, M


@pytest.mark.parametrize("name", ["seed_with_loads", "flap", "nested", "crank"])
def test_whole_mechanism_balance(name):
    """Sum over the ground-attached bodies of their reactions = minus the external wrench
    (forces, and moments about the origin with each reaction moved from its joint origin)."""
    if name == "crank":
        m, driver, s = crank_actuator([30, -40, 5000]), "stroke", np.linspace(-20.0, 20.0, 5)
    else:
        build, driver, s = MODELS[name]
        m = build()
    m, weights = with_weights(m)
    res = loads(m, driver, s)
    F, M = external_wrench(m, res, driver, s, weights)
    RF, RM = np.zeros_like(F), np.zeros_like(M)
    for body, w in res.reaction.items():
        j = m.bodies[body].joint
        if j.parent != m.ground:
            continue
        o = np.asarray(getattr(j, "origin", None) or (0.0, 0.0, 0.0))
        RF += w[:, :3]
        RM += w[:, 3:] + np.cross(o, w[:, :3])
    fscale = max(np.abs(F).max(), np.abs(RF).max(), 1.0)
    mscale = max(np.abs(M).max(), np.abs(RM).max(), 1.0)
    np.testing.assert_allclose(RF, -F, atol=1e-9 * fscale)
    np.testing.assert_allclose(RM, -M, atol=1e-9 * mscale)


# ---- unit conversions ------------------------------------------------------------------------

def seed_loads_dict() -> dict:
    return seed_with_loads().to_dict()


def scale_forces(d: dict, k: float) -> dict:
    """Every force and moment of the model times k (q too: S and c are lengths)."""
    d = copy.deepcopy(d)
    for srf in d["surfaces"].values():
        hm = srf["hinge_moment"]
        if "q" in hm:
            hm["q"] *= k
        if "constant" in hm:
            hm["constant"] *= k
        if "table" in hm:
            hm["table"]["moment"] = [x * k for x in hm["table"]["moment"]]
    for ld in d.get("loads", {}).values():
        for part in (ld, ld.get("per_input", {})):
            for key in ("force", "torque"):
                if key in part:
                    part[key] = [x * k for x in part[key]]
    return d


def to_metres(d: dict) -> dict:
    """The same model in m: lengths / 1000; q (N/mm^2) x 1e6, S / 1e6, c / 1000; torques
    (N mm) / 1000; forces unchanged; gravity (mm/s^2) and centres of mass / 1000, inertias
    (kg mm^2) / 1e6."""
    d = copy.deepcopy(d)
    k = 1e-3
    d["units"]["length"] = "m"
    if d.get("gravity") is not None:
        d["gravity"] = [x * k for x in d["gravity"]]
    for p in d["points"].values():
        p["at"] = [x * k for x in p["at"]]
    for b in d["bodies"].values():
        if b.get("com") is not None:
            b["com"] = [x * k for x in b["com"]]
        if b.get("inertia") is not None:
            b["inertia"] = [x * k * k for x in b["inertia"]]
        if "origin" in b["joint"]:
            b["joint"]["origin"] = [x * k for x in b["joint"]["origin"]]
        if b["joint"]["type"] == "prismatic":
            for side in ("min", "max"):
                if side in b["joint"]:
                    b["joint"][side] *= k
    for c in d["constraints"].values():
        if "length" in c:
            c["length"] *= k
    for drv in d["drivers"].values():
        if "constraint" in drv:
            mo = drv["motion"]
            for key in ("amplitude", "offset", "from", "to"):
                if key in mo:
                    mo[key] *= k
    for srf in d["surfaces"].values():
        hm = srf["hinge_moment"]
        if "q" in hm:
            hm["q"] /= k * k
            hm["S"] *= k * k
            hm["c"] *= k
        if "constant" in hm:
            hm["constant"] *= k
        if "table" in hm:
            hm["table"]["moment"] = [x * k for x in hm["table"]["moment"]]
    for ld in d.get("loads", {}).values():
        for part in (ld, ld.get("per_input", {})):
            if "torque" in part:
                part["torque"] = [x * k for x in part["torque"]]
        pi = ld.get("per_input")
        if pi and "force" in pi and d["drivers"][pi["driver"]].get("constraint"):
            pi["force"] = [x / k for x in pi["force"]]         # per mm of stroke -> per m
    return d


def assert_results_scale(a, b, force_k, moment_k, effort_k, size=1000.0):
    """b = a with forces x force_k, moments x moment_k, efforts x effort_k (size: a length of
    model a, for the scale of moments that are all round-off)."""
    for name in a.effort:
        np.testing.assert_allclose(b.effort[name], a.effort[name] * effort_k, rtol=1e-9,
                                   atol=1e-10 * np.abs(a.effort[name]).max() * effort_k)
    for name in a.force:
        np.testing.assert_allclose(b.force[name], a.force[name] * force_k, rtol=1e-9,
                                   atol=1e-10 * np.abs(a.force[name]).max() * force_k)
    for name in a.hinge_moment:
        np.testing.assert_allclose(b.hinge_moment[name], a.hinge_moment[name] * moment_k, rtol=1e-9)
    fs = max(np.abs(w[:, :3]).max() for w in a.reaction.values())
    ms = max(max(np.abs(w[:, 3:]).max() for w in a.reaction.values()), fs * size)
    for body in a.reaction:
        np.testing.assert_allclose(b.reaction[body][:, :3], a.reaction[body][:, :3] * force_k, atol=1e-9 * fs * force_k)
        np.testing.assert_allclose(b.reaction[body][:, 3:], a.reaction[body][:, 3:] * moment_k, atol=1e-9 * ms * moment_k)


def test_lbf_and_newton_models_agree():
    d = seed_loads_dict()
    dl = scale_forces(d, 1.0 / LBF)
    dl["units"]["force"] = "lbf"
    s = np.linspace(-14.0, 14.0, 5)
    a = loads(model_from_dict(d), "roll_input", s)
    b = loads(model_from_dict(dl), "roll_input", s)
    assert b.units["force"] == "lbf" and a.units["force"] == "N"
    assert_results_scale(a, b, 1.0 / LBF, 1.0 / LBF, 1.0 / LBF)


def test_metre_and_millimetre_models_agree_seed():
    """Moments in N m are the N mm values / 1000 (stick effort is a torque); forces agree."""
    d = seed_loads_dict()
    s = np.linspace(-14.0, 14.0, 5)
    a = loads(model_from_dict(d), "roll_input", s)
    b = loads(model_from_dict(to_metres(d)), "roll_input", s)
    np.testing.assert_allclose(b.kinematics.q, a.kinematics.q, atol=1e-9)
    assert_results_scale(a, b, 1.0, 1e-3, 1e-3)


def test_metre_and_millimetre_models_agree_actuator():
    """A rod-length driver: stroke in m, its effort a force, the same number of N."""
    d = flap_dict()
    d["loads"] = {"spring": {"body": "flap", "point": "TE", "per_input": {"driver": "stroke", "force": [0, 0, 3]}}}
    s = np.linspace(0.0, 59.0, 5)
    a = loads(model_from_dict(d), "stroke", s)
    b = loads(model_from_dict(to_metres(d)), "stroke", s * 1e-3)
    np.testing.assert_allclose(b.deflection["main_flap"], a.deflection["main_flap"], atol=1e-9)
    assert_results_scale(a, b, 1.0, 1e-3, 1.0)


def test_radian_and_degree_models_agree():
    """Angles in rad: the inputs, alpha and the per-degree trim spring (x 180/pi per rad)
    change; torques, forces and reactions do not."""
    d = seed_loads_dict()
    dr = copy.deepcopy(d)
    dr["units"]["angle"] = "rad"
    for srf in dr["surfaces"].values():
        srf["hinge_moment"]["alpha"] *= DEG
    for b in dr["bodies"].values():
        for side in ("min", "max"):
            if side in b["joint"]:
                b["joint"][side] *= DEG
    dr["drivers"]["roll_input"]["motion"]["amplitude"] *= DEG
    for ld in dr["loads"].values():
        pi = ld.get("per_input")
        if pi:
            for key in ("force", "torque"):
                if key in pi:
                    pi[key] = [x / DEG for x in pi[key]]
    s = np.linspace(-14.0, 14.0, 5)
    a = loads(model_from_dict(d), "roll_input", s)
    b = loads(model_from_dict(dr), "roll_input", s * DEG)
    for k in a.deflection:
        np.testing.assert_allclose(b.deflection[k], a.deflection[k] * DEG, atol=1e-12)
    assert_results_scale(a, b, 1.0, 1.0, 1.0)


# ---- hinge-moment models ---------------------------------------------------------------------

def one_surface(hm: dict, units=None, up=None, axis=(0, 1, 0)):
    """A driven surface hinged on the y axis, trailing edge 250 aft of the hinge."""
    b = ModelBuilder("surface", units=units)
    b.add_revolute("flap", origin=[0, 0, 0], axis=list(axis))
    b.add_point("TE", "flap", [250, 0, 0])
    b.add_driver("d", SINE, coordinate="flap")
    b.add_surface("s", "flap", "TE", hm)
    if up is not None:
        b.set_up(up)
    return b.build()


def test_constant_hinge_moment():
    m = one_surface({"constant": -1234.5})
    np.testing.assert_array_equal(hinge_moment(m, "s", [-10.0, 0.0, 25.0]), [-1234.5] * 3)


def test_table_hinge_moment_interpolates_linearly():
    m = one_surface({"table": {"deflection": [-20, 0, 10, 30], "moment": [4000, 500, -1000, -7000]}})
    delta = np.array([-20.0, -15.0, 0.0, 2.5, 10.0, 22.0, 30.0])
    expected = [4000, 4000 - 0.25 * 3500, 500, 500 - 0.25 * 1500, -1000, -1000 - 0.6 * 6000, -7000]
    np.testing.assert_allclose(hinge_moment(m, "s", delta), expected, rtol=1e-14)
    res = loads(m, "d", delta)                        # the sweep uses the same table
    np.testing.assert_allclose(res.deflection["s"], delta, atol=1e-12)
    np.testing.assert_allclose(res.hinge_moment["s"], expected, rtol=1e-12)


def test_coefficient_hinge_moment_in_radians():
    """H = q S c (C_h0 + b1 alpha + b2 delta), alpha and delta converted from deg to rad."""
    hm = {"ch0": 0.01, "ch_alpha": -0.565, "ch_delta": -0.944, "q": 0.001313, "S": 375000, "c": 250, "alpha": 2}
    m = one_surface(hm)
    delta = np.array([-20.0, -5.0, 0.0, 7.5, 15.0])
    qSc = 0.001313 * 375000 * 250
    expected = qSc * (0.01 - 0.565 * math.radians(2) - 0.944 * np.radians(delta))
    np.testing.assert_allclose(hinge_moment(m, "s", delta), expected, rtol=1e-13)
    np.testing.assert_allclose(loads(m, "d", delta).hinge_moment["s"], expected, rtol=1e-11)


def test_coefficient_hinge_moment_in_a_radian_model_and_defaults():
    m = one_surface({"ch_delta": -0.9, "q": 2.0, "S": 3.0, "c": 0.5}, units={"angle": "rad"})
    delta = np.array([-0.3, 0.0, 0.2])
    np.testing.assert_allclose(hinge_moment(m, "s", delta), 2.0 * 3.0 * 0.5 * (-0.9) * delta, rtol=1e-14)


def test_seed_hinge_moments_are_the_thin_aerofoil_values():
    """examples/aileron.yaml: E = 0.25 thin aerofoil b1 = -0.565, b2 = -0.944 per rad, q = 1313 Pa,
    S = 1500 x 250 mm, c = 250 mm, alpha = 2 deg (docs/references.md, Hinge moments)."""
    m = aerolink.load(SEED)
    res = loads(m, "roll_input", np.linspace(-12.0, 12.0, 5))
    for k in ("right", "left"):
        d = res.deflection[k]
        expected = 0.001313 * 1500 * 250 * 250 * (-0.565 * math.radians(2) - 0.944 * np.radians(d))
        np.testing.assert_allclose(res.hinge_moment[k], expected, rtol=1e-11)


def test_deflection_is_trailing_edge_down_positive_by_geometry():
    """|delta| = 2 asin(chord of the trailing edge's arc / (2 x its radius)); the sign is
    minus that of the trailing edge's displacement along up."""
    for path, driver, s in ((SEED, "roll_input", np.linspace(-14.0, 14.0, 9)), (FLAP, "stroke", np.linspace(0, 59, 6))):
        m = aerolink.load(path)
        res = loads(m, driver, s)
        for name, srf in m.surfaces.items():
            j = m.bodies[srf.body].joint
            te0 = np.asarray(m.points[srf.trailing_edge].at)
            u = unit(j.axis)
            r = te0 - np.asarray(j.origin)
            radius = np.linalg.norm(r - u * (u @ r))
            disp = res.kinematics.point(srf.trailing_edge) - te0
            mag = 2 * np.arcsin(np.linalg.norm(disp, axis=1) / (2 * radius)) / DEG
            expected = -np.sign(disp @ unit(m.up)) * mag
            np.testing.assert_allclose(res.deflection[name], expected, atol=1e-9)


def test_flipping_up_flips_the_deflection():
    s = np.linspace(-10.0, 10.0, 5)
    hm = {"table": {"deflection": [-30, 30], "moment": [-600, 900]}}
    a = loads(one_surface(hm), "d", s)
    b = loads(one_surface(hm, up=[0, 0, -1]), "d", s)
    # axis +y, trailing edge aft (+x): a positive turn moves it to -z, down for up = +z
    np.testing.assert_allclose(a.deflection["s"], s, atol=1e-12)
    np.testing.assert_allclose(b.deflection["s"], -s, atol=1e-12)
    np.testing.assert_allclose(b.hinge_moment["s"], np.interp(-s, [-30, 30], [-600, 900]), rtol=1e-12)
    assert_power_balance(power_terms(one_surface(hm, up=[0, 0, -1]), "d", s))


def test_reversing_the_hinge_axis_keeps_the_deflection():
    """The left aileron's axis reversed: its coordinate changes sign, nothing physical does."""
    d = seed_dict()
    d["bodies"]["aileron_l"]["joint"]["axis"] = [0, -1, 0]
    d["bodies"]["aileron_l"]["joint"]["min"], d["bodies"]["aileron_l"]["joint"]["max"] = -15, 20
    s = np.linspace(-14.0, 14.0, 5)
    a = loads(aerolink.load(SEED), "roll_input", s)
    b = loads(model_from_dict(d), "roll_input", s)
    np.testing.assert_allclose(b.kinematics.coordinate("aileron_l"), -a.kinematics.coordinate("aileron_l"), atol=1e-9)
    for k in ("right", "left"):
        np.testing.assert_allclose(b.deflection[k], a.deflection[k], atol=1e-9)
    np.testing.assert_allclose(b.effort["roll_input"], a.effort["roll_input"], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(b.force["C1D1"], a.force["C1D1"], rtol=1e-9)


# ---- result object -----------------------------------------------------------------------------

def expected_columns(m, driver):
    cols = ["input"] + [f"deflection:{k}" for k in m.surfaces] + [f"hinge_moment:{k}" for k in m.surfaces]
    cols += [f"effort:{k}" for k in m.drivers] + ([f"grip_force:{driver}"] if "grip" in m.points else [])
    cols += [f"force:{k}" for k in m.constraints if m.constraints[k].type == "rod"]
    cols += [f"reaction:{b}.{c}" for b in m.body_order() for c in WRENCH]
    sized = [k for k, c in m.constraints.items() if c.type == "rod" and c.section is not None]
    return cols + [f"stress:{k}" for k in sized] + [f"margin:{k}" for k in sized]


def test_columns_and_to_pandas():
    m = aerolink.load(SEED)
    s = np.linspace(-5.0, 5.0, 3)
    res = loads(m, "roll_input", s)
    assert len(res) == 3
    cols = res.columns()
    assert list(cols) == expected_columns(m, "roll_input")
    np.testing.assert_array_equal(cols["input"], s)
    np.testing.assert_array_equal(cols["reaction:aileron_r.my"], res.reaction["aileron_r"][:, 4])
    df = res.to_pandas()
    assert list(df.columns) == list(cols)
    assert df.shape == (3, len(cols))
    assert {k: res.units[k] for k in ("length", "angle", "force")} == {"length": "mm", "angle": "deg", "force": "N"}
    assert set(res.reaction) == set(m.bodies)
    assert all(w.shape == (3, 6) for w in res.reaction.values())


def test_unknown_driver_is_a_model_error():
    with pytest.raises(ModelError, match="nope"):
        loads(aerolink.load(SEED), "nope", [0.0])


# ---- bad definitions -----------------------------------------------------------------------------

def _prismatic_surface(d):
    d["bodies"]["slide"] = {"joint": {"type": "prismatic", "parent": "wing", "axis": [1, 0, 0]}}
    d["points"]["TS"] = {"body": "slide", "at": [900, 0, 0]}
    d["surfaces"]["right"].update(body="slide", trailing_edge="TS")


def _fixed_surface(d):
    d["bodies"]["tab"] = {"joint": {"type": "fixed", "parent": "aileron_r"}}
    d["points"]["TS"] = {"body": "tab", "at": [900, 2580, 0]}
    d["surfaces"]["right"].update(body="tab", trailing_edge="TS")


def _te_on_axis(d):
    d["points"]["T3"] = {"body": "aileron_r", "at": [600, 3000, 0]}
    d["surfaces"]["right"]["trailing_edge"] = "T3"


def _load(**kw):
    return lambda d: d.update(loads={"L1": kw})


def _joint(**kw):
    return lambda d: d["bodies"]["aileron_r"]["joint"].update(**kw)


def _hm(**kw):
    return lambda d: d["surfaces"]["right"]["hinge_moment"].update(**kw)


def _hm_without(key):
    return lambda d: d["surfaces"]["right"]["hinge_moment"].pop(key)


BAD = {
    "surface body unknown": (lambda d: d["surfaces"]["right"].update(body="aileron_x"), "surfaces.right.body"),
    "surface on a prismatic joint": (_prismatic_surface, "surfaces.right.body"),
    "surface on a fixed joint": (_fixed_surface, "surfaces.right.body"),
    "trailing edge on another body": (lambda d: d["surfaces"]["right"].update(trailing_edge="TE_l"),
                                      "surfaces.right.trailing_edge"),
    "trailing edge unknown": (lambda d: d["surfaces"]["right"].update(trailing_edge="TE_x"),
                              "surfaces.right.trailing_edge"),
    "trailing edge on the hinge axis": (_te_on_axis, "surfaces.right.trailing_edge"),
    "two hinge-moment forms": (_hm(constant=5.0), "surfaces.right.hinge_moment"),
    "constant and table": (lambda d: d["surfaces"]["right"].update(
        hinge_moment={"constant": 1.0, "table": {"deflection": [0, 1], "moment": [0, 1]}}), "surfaces.right.hinge_moment"),
    "no hinge-moment form": (lambda d: d["surfaces"]["right"].update(hinge_moment={}), "surfaces.right.hinge_moment"),
    "coefficients without q": (_hm_without("q"), "surfaces.right.hinge_moment"),
    "coefficients without S": (_hm_without("S"), "surfaces.right.hinge_moment"),
    "coefficients without c": (_hm_without("c"), "surfaces.right.hinge_moment"),
    "coefficients without ch_delta": (_hm_without("ch_delta"), "surfaces.right.hinge_moment"),
    "table of unequal lengths": (lambda d: d["surfaces"]["right"].update(
        hinge_moment={"table": {"deflection": [0, 1, 2], "moment": [0, 1]}}), "surfaces.right.hinge_moment"),
    "load force without point": (_load(body="stick", force=[1, 0, 0]), "loads.L1"),
    "per-input force without point": (_load(body="stick", per_input={"driver": "roll_input", "force": [1, 0, 0]}),
                                      "loads.L1"),
    "load with nothing": (_load(body="stick"), "loads.L1"),
    "load point not on its body": (_load(body="stick", point="B", force=[1, 0, 0]), "loads.L1.point"),
    "load point unknown": (_load(body="stick", point="Z", force=[1, 0, 0]), "loads.L1.point"),
    "load body unknown": (_load(body="stik", torque=[1, 0, 0]), "loads.L1.body"),
    "per_input unknown driver": (_load(body="stick", per_input={"driver": "pitch", "torque": [1, 0, 0]}),
                                 "loads.L1.per_input.driver"),
    "stops min = max": (_joint(min=10, max=10), "bodies.aileron_r.joint"),
    "stops min > max": (_joint(min=10, max=-5), "bodies.aileron_r.joint"),
    "stops above 0": (_joint(min=5, max=20), "bodies.aileron_r.joint"),
    "stops below 0": (_joint(min=-20, max=-5), "bodies.aileron_r.joint"),
    "unknown force unit": (lambda d: d["units"].update(force="kgf"), "units.force"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_definitions_raise_model_error_with_location(case):
    mutate, location = BAD[case]
    d = seed_dict()
    mutate(d)
    with pytest.raises(ModelError) as info:
        model_from_dict(d)
    assert info.value.location.startswith(location), (info.value.location, info.value.message)
    assert "\n" not in str(info.value)


def test_builder_surface_errors():
    b = ModelBuilder("x")
    b.add_revolute("flap", origin=[0, 0, 0], axis=[0, 1, 0], min=-10, max=30)
    b.add_point("TE", "flap", [0, 50, 0])                     # on the hinge axis
    b.add_driver("d", SINE, coordinate="flap")
    b.add_surface("s", "flap", "TE", {"constant": 1.0})
    with pytest.raises(ModelError, match="hinge axis") as info:
        b.build()
    assert info.value.location == "surfaces.s.trailing_edge"


CLI_BAD = {
    "surfaces.right.body": ("body: aileron_r, trailing_edge: TE_r", "body: aileron_x, trailing_edge: TE_r"),
    "surfaces.left.trailing_edge": ("body: aileron_l, trailing_edge: TE_l", "body: aileron_l, trailing_edge: TE_r"),
    "surfaces.right.hinge_moment": ("hinge_moment: {ch0: 0, ch_alpha: -0.565, ch_delta: -0.944, q: 0.001313",
                                    "hinge_moment: {constant: 3, ch_alpha: -0.565, ch_delta: -0.944, q: 0.001313"),
    "bodies.aileron_r.joint": ("origin: [600, 2580, 0], axis: [0, 1, 0], min: -20, max: 15}",
                               "origin: [600, 2580, 0], axis: [0, 1, 0], min: 15, max: -20}"),
    "units.force": ("force: N,", "force: kN,"),
}


@pytest.mark.parametrize("location", list(CLI_BAD))
@pytest.mark.parametrize("command", ["loads", "travel"])
def test_cli_bad_model_exits_2_with_one_line(tmp_path, capsys, location, command):
    old, new = CLI_BAD[location]
    text = SEED.read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    out = tmp_path / "out.csv"
    argv = ["loads", str(path), "--driver", "roll_input", "--from", "-5", "--to", "5", "--steps", "3", "-o", str(out)] \
        if command == "loads" else ["travel", str(path), "--json"]
    assert main(argv) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in cap.err, cap.err
    assert location in lines[0] and "bad.yaml" in lines[0]
    assert cap.out == ""
    assert not out.exists()


def test_cli_loads_unknown_driver_exits_2(tmp_path, capsys):
    assert main(["loads", str(SEED), "--driver", "pitch", "--from", "0", "--to", "1", "--steps", "2",
                 "-o", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pitch" in err[0]
    assert list(tmp_path.iterdir()) == []


# ---- CLI loads ----------------------------------------------------------------------------------

def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.mark.parametrize("path, driver, a, b", [(SEED, "roll_input", -14, 14), (FLAP, "stroke", 0, 59)])
def test_cli_loads_csv(tmp_path, capsys, path, driver, a, b):
    out = tmp_path / "loads.csv"
    assert main(["loads", str(path), "--driver", driver, "--from", str(a), "--to", str(b), "--steps", "8",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    m = aerolink.load(path)
    header, data = read_csv(out)
    assert header == expected_columns(m, driver)
    assert data.shape == (8, len(header))
    ref = loads(m, driver, np.linspace(a, b, 8)).columns()
    for j, name in enumerate(header):
        np.testing.assert_allclose(data[:, j], ref[name], rtol=1e-9, atol=1e-9 * (np.abs(ref[name]).max() + 1e-6))
    assert f"effort:{driver}" in text and "N" in text


# ---- pilot-force case ---------------------------------------------------------------------------

def crank_rocker_with_grip(units=None):
    d = crank_rocker(units=units).to_dict()
    d["points"]["hand_pt"] = {"body": "crank", "at": [0, 0, 300]}
    return model_from_dict(d)


def test_pilot_case_by_hand():
    """Grip force f along the grip's motion (y x r for a crank on the y axis), the rocker
    locked: crank free body (X_g x F + P1 x T e1)_y = 0, e1 from P1 to H; rocker free body
    L + ((H - O2) x (-T e1))_y = 0 for the torque L the lock applies about +y."""
    from aerolink.statics import pilot_case

    m = crank_rocker_with_grip()
    y = np.array([0.0, 1.0, 0.0])
    s = np.linspace(-15.0, 15.0, 5)
    f = 300.0
    res = pilot_case(m, "input", s, "hand_pt", f, "rocker")
    X = res.kinematics.point
    for i in range(len(s)):
        Xg, P1, Hc = X("hand_pt")[i], X("P1")[i], X("H")[i]
        F = f * unit(np.cross(y, Xg))
        np.testing.assert_allclose(res.grip_force[i], F, rtol=1e-10, atol=1e-9)
        e1 = unit(Hc - P1)
        T = -(np.cross(Xg, F) @ y) / (np.cross(P1, e1) @ y)
        assert res.force["rod"][i] == pytest.approx(T, rel=1e-10)
        lock = -(np.cross(Hc - [400.0, 0, 0], -T * e1) @ y)
        assert res.lock[i] == pytest.approx(lock, rel=1e-10)
    # pushing the grip aft swings the pin P1 (below the pivot) forward, away from the locked
    # rocker's horn: the rod holds it back in tension
    assert np.all(res.force["rod"] > 0)


@pytest.mark.parametrize("force_unit, expected", [("N", 67.0 * LBF), ("lbf", 67.0)])
def test_pilot_case_preset_in_the_models_force_unit(force_unit, expected):
    """14 CFR 23.397(b): aileron stick 67 lbf (docs/references.md), converted to N in an N model."""
    from aerolink.statics import pilot_case

    m = crank_rocker_with_grip(units={"force": force_unit})
    res = pilot_case(m, "input", [0.0, 5.0], "hand_pt", "far23-aileron-stick", "rocker")
    np.testing.assert_allclose(np.linalg.norm(res.grip_force, axis=1), expected, rtol=1e-12)
    ref = pilot_case(m, "input", [0.0, 5.0], "hand_pt", expected, "rocker")
    np.testing.assert_allclose(res.force["rod"], ref.force["rod"], rtol=1e-12)


# ---- stick force at the grip ----------------------------------------------------------------------

def test_stick_force_by_virtual_work_and_by_hand():
    """The seed's grip is 600 mm above the stick pivot, on the stick (axis x): a torque E
    (N mm) at the stick is a force E / 600 mm at the grip.  Independently, by virtual work
    F |dp| = E d(theta): F = E (pi / 180) / |dp/ds|, with dp/ds from fourth-order finite
    differences of the grip's path along the sweep (s in deg), 1e-9 relative."""
    m = aerolink.load(SEED)
    s = np.linspace(-12.0, 12.0, 7)
    res = loads(m, "roll_input", stencil_values(s))
    n = len(s)
    E = res.effort["roll_input"][:n]
    F = res.grip_force["roll_input"][:n]
    assert res.grip == "grip"
    dp = fd(res.kinematics.point("grip"), n)                      # mm per deg
    np.testing.assert_allclose(F, E * DEG / np.linalg.norm(dp, axis=1), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(F, E / 600.0, rtol=1e-12, atol=1e-12)
    assert list(res.columns()).index("grip_force:roll_input") == list(res.columns()).index("effort:roll_input") + 1


def test_grip_force_of_an_actuator_by_virtual_work():
    """The flap's actuator (a rod driver, mm of stroke) with the trailing edge taken as the
    grip: F |dp/ds| = E (the actuator force times the stroke), so F = E / |dTE/ds| with the
    rate from finite differences of TE's path.  1e-9 relative."""
    m = aerolink.load(FLAP)
    s = np.linspace(5.0, 50.0, 4)
    res = loads(m, "stroke", stencil_values(s), grip="TE")
    n = len(s)
    dp = fd(res.kinematics.point("TE"), n)
    np.testing.assert_allclose(res.grip_force["stroke"][:n], res.effort["stroke"][:n] / np.linalg.norm(dp, axis=1),
                               rtol=1e-9)
    assert loads(m, "stroke", s).grip_force == {}                   # no point named grip: no stick force


def test_grip_that_does_not_move_is_a_model_error():
    with pytest.raises(ModelError, match="grip"):
        loads(aerolink.load(FLAP), "stroke", [0.0, 10.0], grip="G")     # G is on the wing
    with pytest.raises(ModelError, match="grip"):
        loads(aerolink.load(FLAP), "stroke", [0.0, 10.0], grip="nowhere")


def test_pilot_case_carries_the_force_it_applied():
    """far23-elevator-stick is 167 lbf (14 CFR 23.397(b)) = 742.85 N; a number is kept as given."""
    from aerolink.statics import pilot_case

    m = crank_rocker_with_grip()
    res = pilot_case(m, "input", [0.0, 5.0], "hand_pt", "far23-elevator-stick", "rocker")
    assert res.pilot_force == pytest.approx(167.0 * LBF, rel=1e-12)
    assert res.pilot_force == pytest.approx(742.85, abs=0.005)
    assert res.preset == "far23-elevator-stick"
    res = pilot_case(m, "input", [0.0, 5.0], "hand_pt", -120.0, "rocker")
    assert (res.pilot_force, res.preset) == (-120.0, None)
    np.testing.assert_allclose(np.linalg.norm(res.grip_force, axis=1), 120.0, rtol=1e-12)


@pytest.mark.parametrize("force", [1 + 2j, np.complex128(3.0), "3", True, float("nan"), [1.0, 2.0]])
def test_pilot_force_must_be_a_real_number_or_a_3_vector(force):
    from aerolink.statics import pilot_case

    with pytest.raises(ModelError, match="pilot force"):
        pilot_case(crank_rocker_with_grip(), "input", [0.0, 5.0], "hand_pt", force, "rocker")


@pytest.mark.parametrize("values", ["abc", [1 + 2j, 2.0], np.array([0.0, 1.0], dtype=complex), [0.0, float("nan")]])
def test_loads_values_must_be_real_numbers(values):
    with pytest.raises(ModelError, match="values"):
        loads(aerolink.load(SEED), "roll_input", values)


def test_a_column_written_twice_is_a_model_error():
    """The safety net under the column names: two entries that would write one column."""
    from dataclasses import replace

    from aerolink.statics import LoadsResult

    kin = replace(aerolink.sweep(aerolink.load(SEED), "roll_input", [0.0, 1.0]), variable="effort:roll_input")
    res = LoadsResult(kin, {}, {}, {"roll_input": np.zeros(2)}, {}, {}, {})
    with pytest.raises(ModelError, match="driver roll_input") as info:
        res.columns()
    assert "effort:roll_input" in str(info.value)


# ---- rod sizing: stress and margin columns ------------------------------------------------------

# a 1/2 in x 0.035 in 2024-T3 tube in N and mm: E = 10.6e6 psi = 73 084 N/mm^2, tensile yield
# 345 N/mm^2 (docs/references.md, "Rod sizing")
TUBE = {"od": 12.7, "id": 12.7 - 2 * 0.889, "E": 10.6e6 * LBF / 25.4 ** 2, "yield": 345.0}
C_PT, D_PT = [-51.423, 2561.284, -120], [600, 2580, -80]       # the seed's points C and D (file)


def seed_with_tube(**section):
    d = seed_dict()
    d["constraints"]["CD"]["section"] = TUBE | section
    return model_from_dict(d)


def hand_margin(force, od, id, E, yield_=None, length=None):
    """allowable / |P| - 1 at each force by hand: compression min(P_cr, Fy A) (P_cr alone
    without a yield), tension Fy A (NaN without), +inf at zero."""
    L = math.dist(C_PT, D_PT) if length is None else length
    A = math.pi * (od ** 2 - id ** 2) / 4
    crit = math.pi ** 2 * E * math.pi * (od ** 4 - id ** 4) / 64 / L ** 2
    out = []
    for P in force:
        if P == 0:
            out.append(math.inf)
        elif P < 0:
            out.append((crit if yield_ is None else min(crit, yield_ * A)) / -P - 1)
        else:
            out.append(math.nan if yield_ is None else yield_ * A / P - 1)
    return np.array(out)


def test_loads_gain_stress_and_margin_columns_of_a_rod_with_a_section():
    """The seed with a tube on CD: every column of the plain seed, unchanged and in its
    order, then stress:CD = force:CD / A and margin:CD by hand; the sweep puts CD in
    tension at one end and in compression at the other."""
    s = np.linspace(-14.0, 14.0, 15)
    m = seed_with_tube()
    plain = loads(aerolink.load(SEED), "roll_input", s).columns()
    cols = loads(m, "roll_input", s).columns()
    assert list(cols) == list(plain) + ["stress:CD", "margin:CD"] == expected_columns(m, "roll_input")
    for name, v in plain.items():
        np.testing.assert_array_equal(cols[name], v)
    F = cols["force:CD"]
    assert F.min() < 0 < F.max()
    A = math.pi * (TUBE["od"] ** 2 - TUBE["id"] ** 2) / 4
    np.testing.assert_allclose(cols["stress:CD"], F / A, rtol=1e-15, atol=0)
    np.testing.assert_allclose(cols["margin:CD"], hand_margin(F, TUBE["od"], TUBE["id"], TUBE["E"], TUBE["yield"]),
                               rtol=1e-9)


def test_the_long_tube_buckles_before_it_yields():
    """CD is 652.9 mm: P_cr = pi^2 x 73 084 x 578.4 / 652.9^2 = 978.8 N (I = 0.0013897 in^4
    = 578.4 mm^4) against Fy A = 345 x 32.99 = 11 380 N: in compression buckling sets the
    margin, P_cr / |P| - 1 whatever the yield (ten times the yield changes nothing there;
    in tension it multiplies allowable / |P| by ten)."""
    from aerolink.sizing import buckling_load

    assert buckling_load(seed_with_tube().constraints["CD"].section, math.dist(C_PT, D_PT)) == \
        pytest.approx(978.8, rel=1e-4)
    s = np.linspace(-14.0, 14.0, 9)
    a = loads(seed_with_tube(), "roll_input", s)
    b = loads(seed_with_tube(**{"yield": 3450.0}), "roll_input", s)
    comp = a.force["CD"] < 0
    assert comp.any()
    np.testing.assert_allclose(a.margin["CD"][comp], b.margin["CD"][comp], rtol=1e-14)
    np.testing.assert_allclose(b.margin["CD"][~comp] + 1, 10 * (a.margin["CD"][~comp] + 1), rtol=1e-12)


def test_a_section_without_yield_has_no_tension_margin():
    s = np.linspace(-14.0, 14.0, 9)
    section = {k: v for k, v in TUBE.items() if k != "yield"}
    d = seed_dict()
    d["constraints"]["CD"]["section"] = section
    res = loads(model_from_dict(d), "roll_input", s)
    F, ms = res.force["CD"], res.margin["CD"]
    assert np.all(np.isnan(ms[F > 0])) and np.all(np.isfinite(ms[F < 0]))
    np.testing.assert_allclose(ms[F < 0], hand_margin(F[F < 0], TUBE["od"], TUBE["id"], TUBE["E"]), rtol=1e-9)


def test_zero_force_gives_an_infinite_margin_in_the_table(tmp_path):
    """No gravity and zero hinge moments: CD carries nothing, its margin is +inf, written
    'inf' in the CSV of aerolink loads."""
    import yaml

    d = seed_dict()
    d["gravity"] = [0, 0, 0]
    for surf in d["surfaces"].values():
        surf["hinge_moment"] = {"constant": 0.0}
    d["constraints"]["CD"]["section"] = TUBE
    res = loads(model_from_dict(d), "roll_input", np.linspace(-10.0, 10.0, 3))
    np.testing.assert_array_equal(res.force["CD"], 0.0)
    assert np.all(res.margin["CD"] == math.inf)
    path, out = tmp_path / "m.yaml", tmp_path / "loads.csv"
    path.write_text(yaml.safe_dump(d))
    assert main(["loads", str(path), "--driver", "roll_input", "--from", "-10", "--to", "10", "--steps", "3",
                 "-o", str(out)]) == 0
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["margin:CD"] for r in rows] == ["inf"] * 3
    assert [float(r["stress:CD"]) for r in rows] == [0.0] * 3


def test_pilot_case_gains_stress_and_margin_columns():
    """14 CFR 23.397(b) aileron stick force, 67 lbf, at the grip, reacted at the right
    aileron: the columns of the plain case, then stress:CD = force:CD / A and margin:CD by hand."""
    from aerolink.statics import pilot_case

    s = np.linspace(-10.0, 10.0, 5)
    plain = pilot_case(aerolink.load(SEED), "roll_input", s, "grip", "far23-aileron-stick", "aileron_r").columns()
    res = pilot_case(seed_with_tube(), "roll_input", s, "grip", "far23-aileron-stick", "aileron_r")
    np.testing.assert_allclose(np.linalg.norm(res.grip_force, axis=1), 67.0 * LBF, rtol=1e-12)
    cols = res.columns()
    assert list(cols) == list(plain) + ["stress:CD", "margin:CD"]
    F = cols["force:CD"]
    A = math.pi * (TUBE["od"] ** 2 - TUBE["id"] ** 2) / 4
    np.testing.assert_allclose(cols["stress:CD"], F / A, rtol=1e-15, atol=0)
    np.testing.assert_allclose(cols["margin:CD"], hand_margin(F, TUBE["od"], TUBE["id"], TUBE["E"], TUBE["yield"]),
                               rtol=1e-9)
