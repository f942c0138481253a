"""Tests of the closed-form kinematics path (aerolink.closedform, method="closed-form").

The closed form solves a linkage block by block (a driven coordinate, a
revolute coordinate closed by one rod = RSSR loop, a prismatic coordinate
closed by one rod = slider, the rod possibly driven = linear actuator).
Every expected value here comes from outside that code:

- the general Newton-Raphson path (``method="newton"``), an independent route
  through the compiled kernel's residual, Jacobian and gamma;
- closed forms computed in this file with plain numpy: the RSSR loop of
  docs/references.md ("RSSR loop"), circle intersections;
- central finite differences of the closed form's own positions.

Tolerance: 1e-9 in model units (deg, mm, m, and their rates) between the two
paths, the figure the closed form promises; 1e-12 where one path is compared with itself
(stepping, chunks), where nothing but round-off may differ.
"""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import aerolink
from refgeom import circle_intersections, rodrigues, rssr_terms, turn, unit
from aerolink import AssemblyError, ModelBuilder, ModelError, ToggleError

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "examples" / "aileron.yaml"
DATA = Path(__file__).resolve().parent / "data"
SEED_DATA = yaml.safe_load(SEED.read_text())

TOL = 1e-9
FIELDS = ("q", "qd", "qdd", "X", "V", "A")
SEED_DEAD_CENTRE = 39.188256
"""Stick angle (deg) of the CD loop's dead centre (recomputed below)."""

# ---------------------------------------------------------------------------------------------
# Independent geometry (plain numpy; nothing from aerolink)
# ---------------------------------------------------------------------------------------------








def perp(u):
    """A unit vector normal to u."""
    u = unit(u)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return unit(np.cross(u, helper))


def rssr_abd(origin, axis, p, q, length):
    """a, b, d of the RSSR loop (docs/references.md): a cos t + b sin t = d."""
    a, b, base = rssr_terms(origin, axis, p, q)
    return a, b, length**2 - base


def rssr_root(origin, axis, p, q, length, near=0.0):
    """The RSSR root nearest `near` (rad) and the loop's ratio k = d / sqrt(a^2 + b^2)."""
    a, b, d = rssr_abd(origin, axis, p, q, length)
    k = d / math.hypot(a, b)
    if abs(k) > 1.0:
        return math.nan, k
    roots = [math.atan2(b, a) + s * math.acos(k) for s in (1.0, -1.0)]
    roots = [(t - near + math.pi) % (2 * math.pi) - math.pi + near for t in roots]
    return min(roots, key=lambda t: abs(t - near)), k




# ---- the seed linkage, loop by loop (docs/references.md: EF 2->3, AB 2->4, CD 4->5, A1B1 3->6, C1D1 6->7)

SEED_AT = {k: np.array(v["at"], float) for k, v in SEED_DATA["points"].items()}
SEED_JOINT = {k: (np.array(v["joint"]["origin"], float), np.array(v["joint"]["axis"], float))
              for k, v in SEED_DATA["bodies"].items()}
SEED_LOOPS = (("EF", "stick", "F", "idler", "E"),
              ("AB", "stick", "A", "bellcrank_r", "B"),
              ("CD", "bellcrank_r", "C", "aileron_r", "D"),
              ("A1B1", "idler", "A1", "bellcrank_l", "B1"),
              ("C1D1", "bellcrank_l", "C1", "aileron_l", "D1"))


def seed_loops(stick_deg):
    """Body angles (rad) and each loop's ratio |d| / sqrt(a^2 + b^2) at a stick angle
    (deg), by the RSSR closed form, each root the one nearest the design (0)."""
    ang, ratio = {"stick": math.radians(stick_deg)}, {}
    for rod, known, kp, body, bp in SEED_LOOPS:
        q = turn(SEED_AT[kp], *SEED_JOINT[known], ang[known])
        length = np.linalg.norm(SEED_AT[bp] - SEED_AT[kp])
        ang[body], k = rssr_root(*SEED_JOINT[body], SEED_AT[bp], q, length)
        ratio[rod] = abs(k)
    return ang, ratio


def seed_dead_centre():
    """Stick angle (deg) where the CD loop's ratio reaches 1 (bisection on the closed form)."""
    lo, hi = 30.0, 40.0
    f = lambda s: seed_loops(s)[1]["CD"] - 1.0
    assert f(lo) < 0 < f(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def seed_model(amplitude=None, constraints=None):
    data = copy.deepcopy(SEED_DATA)
    if amplitude is not None:
        data["drivers"]["roll_input"]["motion"]["amplitude"] = amplitude
    for name, length in (constraints or {}).items():
        data["constraints"][name]["length"] = float(length)
    return aerolink.model_from_dict(data)


# ---------------------------------------------------------------------------------------------
# Models
# ---------------------------------------------------------------------------------------------

# a general rotation of the whole seed linkage, and a small tilt of each joint axis on top
SEED_TURN = rodrigues([0.3, -0.8, 0.5], 0.9)
SEED_TILTS = {"stick": [0.02, 0.05, -0.03], "idler": [-0.04, 0.01, 0.06], "bellcrank_r": [0.05, -0.03, 0.0],
              "aileron_r": [0.03, 0.0, -0.05], "bellcrank_l": [-0.02, 0.06, 0.0], "aileron_l": [0.0, -0.04, 0.03]}


def tilted_seed():
    """The seed geometry turned by SEED_TURN, every axis tilted by a few degrees
    (rods take the design distances, so the tilted linkage is assembled at its
    design position)."""
    data = copy.deepcopy(SEED_DATA)
    for name, body in data["bodies"].items():
        j = body["joint"]
        j["origin"] = (SEED_TURN @ np.array(j["origin"], float)).tolist()
        j["axis"] = (SEED_TURN @ unit(unit(j["axis"]) + SEED_TILTS[name])).tolist()
    for p in data["points"].values():
        p["at"] = (SEED_TURN @ np.array(p["at"], float)).tolist()
    return aerolink.model_from_dict(data)


def slider_crank(rod_length=None):
    """(a) Tilted slider-crank, crank driven, slider solved: a SLIDER block.  Crank
    0.12 m about a tilted axis, rod 0.3 m, slide axis tilted and 0.03 m off the
    crank centre; the crank can turn full revolutions.  Units m, deg."""
    o, u = np.array([0.02, -0.01, 0.03]), unit([0.15, -0.1, 1.0])
    pin = o + 0.12 * perp(u)
    slide = unit([1.0, 0.2, -0.1])
    line = o + 0.03 * perp(slide)                    # a point of the slide line
    # the sleeve on the slide line, 0.3 m from the pin
    c = line - pin
    s = -c @ slide + math.sqrt((c @ slide) ** 2 - c @ c + 0.09)
    sleeve = line + s * slide
    b = ModelBuilder("tilted slider-crank", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", o.tolist(), u.tolist())
    b.add_prismatic("slider", slide.tolist())
    b.add_point("pin", "crank", pin.tolist())
    b.add_point("sleeve", "slider", sleeve.tolist())
    b.add_rod("rod", "pin", "sleeve", length=rod_length)
    b.add_driver("turn", {"type": "sine", "amplitude": 150.0, "frequency": 0.5}, coordinate="crank")
    return b.build()


def slider_driven_crank():
    """(b) A driven slider (prismatic coordinate driver) swings a crank through a
    rod: an RSSR block whose far point moves.  Tilted axes; units mm, deg."""
    o, u = np.array([10.0, -20.0, 5.0]), unit([0.1, 0.05, 1.0])
    e = perp(u)
    pin = o + 120.0 * e
    tangent = unit(np.cross(u, e))
    sleeve = pin + 260.0 * unit(tangent + 0.3 * e)
    slide = unit(tangent + [0.1, -0.2, 0.15])
    b = ModelBuilder("slider-driven crank", units={"length": "mm", "angle": "deg"})
    b.add_revolute("crank", o.tolist(), u.tolist())
    b.add_prismatic("slider", slide.tolist())
    b.add_point("pin", "crank", pin.tolist())
    b.add_point("sleeve", "slider", sleeve.tolist())
    b.add_rod("rod", "pin", "sleeve")
    b.add_driver("push", {"type": "sine", "amplitude": 40.0, "frequency": 0.8}, coordinate="slider")
    return b.build()


def actuator_crank():
    """(c) A rod-length driver (linear actuator) swings a tilted crank; a second,
    fixed-length rod from the crank closes a slider (a SLIDER block whose far
    point moves).  Units m, deg."""
    o, u = np.array([0.0, 0.1, -0.05]), unit([-0.2, 0.1, 1.0])
    e = perp(u)
    tangent = unit(np.cross(u, e))
    pin = o + 0.3 * e
    anchor = pin - 1.0 * unit(tangent + 0.25 * e + 0.1 * u)
    pin2 = o - 0.2 * e
    slide = unit(-tangent + [0.05, 0.1, -0.1])
    sleeve = pin2 + 0.5 * unit(slide + 0.2 * e)
    b = ModelBuilder("actuator crank", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", o.tolist(), u.tolist())
    b.add_prismatic("slider", slide.tolist())
    b.add_point("pin", "crank", pin.tolist())
    b.add_point("pin2", "crank", pin2.tolist())
    b.add_point("anchor", "ground", anchor.tolist())
    b.add_point("sleeve", "slider", sleeve.tolist())
    b.add_rod("jack", "anchor", "pin")
    b.add_rod("link", "pin2", "sleeve")
    b.add_driver("stroke", {"type": "sine", "amplitude": 0.08, "frequency": 0.7}, constraint="jack")
    return b.build()


def hanging_bodies():
    """(d) Bodies on bodies, every block still a closed form:

    - 'crank' (ground, tilted axis) is driven; a fixed 'bracket' on it carries
      the end R of the rod 'link' that closes the ground 'rocker' (RSSR, far
      point on a fixed child of a driven body);
    - 'arm' turns on the crank and is closed by the rod 'tie' to the ground
      (RSSR on a moving axis);
    - 'slide' runs on the arm and is closed by the rod 'strut' to the ground,
      whose length is driven by 'jack' (slider with an actuator, on a moving
      axis whose parent is itself solved by a rod).

    Each rod leaves its solved point roughly along that point's direction of
    motion (a good transmission angle).  Units mm, deg; the crank's sine has an
    offset, so the first sample is away from the design position.
    """
    o2, u2 = np.array([600.0, 300.0, -50.0]), unit([-0.1, 0.2, 1.0])
    e2 = perp(u2)
    K = o2 + 200.0 * e2
    R = K + 450.0 * unit(np.cross(u2, e2) + 0.3 * e2 + 0.2 * u2)
    u1 = unit([0.2, -0.1, 1.0])
    o1 = R - 150.0 * perp(u1)                            # R turns on a 150 mm radius
    o3, u3 = o1 + [100.0, -50.0, 60.0], unit([1.0, 0.3, 0.2])
    u4 = unit([0.3, 1.0, -0.2])
    e3 = perp(u3)
    H = o3 + 150.0 * e3
    G1 = H + 350.0 * unit(np.cross(u3, e3) + 0.2 * e3)
    S = o3 + [120.0, 80.0, 90.0]
    G2 = S + 400.0 * unit(u4 + 0.3 * perp(u4))
    b = ModelBuilder("hanging bodies", units={"length": "mm", "angle": "deg"})
    b.add_revolute("crank", o1.tolist(), u1.tolist())
    b.add_fixed("bracket", parent="crank")
    b.add_revolute("rocker", o2.tolist(), u2.tolist())
    b.add_revolute("arm", o3.tolist(), u3.tolist(), parent="crank")
    b.add_prismatic("slide", u4.tolist(), parent="arm")
    b.add_point("R", "bracket", R.tolist())
    b.add_point("K", "rocker", K.tolist())
    b.add_point("H", "arm", H.tolist())
    b.add_point("G1", "ground", G1.tolist())
    b.add_point("S", "slide", S.tolist())
    b.add_point("G2", "ground", G2.tolist())
    b.add_point("T", "slide", (o3 + [200.0, -30.0, 40.0]).tolist())        # a marker riding on the deepest body
    b.add_rod("link", "K", "R")
    b.add_rod("tie", "H", "G1")
    b.add_rod("strut", "S", "G2")
    b.add_driver("turn", {"type": "sine", "amplitude": 8.0, "frequency": 0.5, "offset": 3.0}, coordinate="crank")
    b.add_driver("jack", {"type": "sine", "amplitude": 15.0, "frequency": 0.9}, constraint="strut")
    return b.build()


def haug_rod_body():
    """Haug's spatial slider-crank (docs/references.md, sec. 12.2) with the connecting
    rod as a body on a universal joint, closed by a spherical joint: a 3x3
    block, which has no closed form here.  Units m, deg."""
    x0 = math.sqrt(0.09 - 0.18**2 - 0.12**2)
    swing = unit(np.cross([1.0, 0.0, 0.0], [-x0, 0.18, 0.12]))
    b = ModelBuilder("Haug slider-crank, rod body", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", [0, 0.1, 0.12], [1, 0, 0])
    b.add_prismatic("slider", [1, 0, 0])
    b.add_revolute("yoke", [x0, 0, 0], [1, 0, 0], parent="slider")
    b.add_revolute("rod", [x0, 0, 0], swing.tolist(), parent="yoke")
    b.add_point("pin", "crank", [0, 0.18, 0.12])
    b.add_point("rod_end", "rod", [0, 0.18, 0.12])
    b.add_spherical("ball", "rod_end", "pin")
    b.add_driver("phi", {"type": "sine", "amplitude": 90.0, "frequency": 0.25}, coordinate="crank")
    return b.build()


# ---- four-bars made with rods (docs/references.md, planar four-bar: l1 = 1, l2 = 3, l3 = 2.2, G = (2, 0.5))

FB_L1, FB_L2, FB_L3 = 1.0, 3.0, 2.2
FB_G = np.array([2.0, 0.5])


def crank_rocker(branch=0, coupler_body=False):
    """Crank-rocker (Grashof: 1 + 3 < 2.2 + |G|) drawn at crank angle pi/2, with B
    the `branch`-th intersection of the coupler and rocker circles (0 and 1 are
    mirror images about the line A-G).  The coupler is the SS rod A-B between
    the crank and rocker bodies; with `coupler_body` it is a body on the crank
    and the rocker is the SS rod B-G instead (an RSSR block on a moving axis
    whose angle, relative to the crank, runs through -2 pi per crank turn).
    Units m, rad."""
    A = np.array([0.0, FB_L1])
    B = circle_intersections(A, FB_L2, FB_G, FB_L3)[branch]
    b = ModelBuilder(f"crank-rocker, branch {branch}", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_point("A", "crank", [*A, 0])
    b.add_point("G", "ground", [*FB_G, 0])
    if coupler_body:
        b.add_revolute("coupler", [*A, 0], [0, 0, 1], parent="crank")
        b.add_point("B", "coupler", [*B, 0])
        b.add_rod("rocker_rod", "B", "G")
    else:
        b.add_revolute("rocker", [*FB_G, 0], [0, 0, 1])
        b.add_point("B", "rocker", [*B, 0])
        b.add_rod("coupler", "A", "B")
    b.add_driver("drive", {"type": "sine", "amplitude": 1.0, "frequency": 1.0}, coordinate="crank")
    return b.build()


def drag_link():
    """Double crank (ground link 1 m the shortest: crank 2.5, coupler 3, follower
    3.5): the follower, solved by the coupler rod, also turns full revolutions.
    Units m, rad."""
    A = np.array([0.0, 2.5])
    B = circle_intersections(A, 3.0, [1.0, 0.0], 3.5)[0]
    b = ModelBuilder("drag link", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_revolute("follower", [1, 0, 0], [0, 0, 1])
    b.add_point("A", "crank", [*A, 0])
    b.add_point("B", "follower", [*B, 0])
    b.add_rod("coupler", "A", "B")
    b.add_driver("drive", {"type": "sine", "amplitude": 1.0, "frequency": 1.0}, coordinate="crank")
    return b.build()


# ---------------------------------------------------------------------------------------------
# Checks
# ---------------------------------------------------------------------------------------------


def assert_same(a, b, atol=TOL, what=""):
    """Two results agree in every sample, coordinate and point (absolute tolerance, model units)."""
    assert a.coordinates == b.coordinates and a.point_names == b.point_names
    np.testing.assert_array_equal(a.values, b.values)
    for f in FIELDS:
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=0, atol=atol, err_msg=f"{what}: {f}")


def compile_both(model):
    """The model compiled on each path; the closed form must really be the one used."""
    cf = aerolink.Kinematics(model, method="closed-form")
    nw = aerolink.Kinematics(model, method="newton")
    assert cf.method == "closed-form"
    assert nw.method == "newton"
    assert aerolink.Kinematics(model).method == "closed-form"       # "auto" picks it too
    return cf, nw


def concat(parts):
    return {f: np.concatenate([getattr(p, f) for p in parts]) for f in FIELDS + ("values",)}


# ---------------------------------------------------------------------------------------------
# 1. Closed form equals Newton
# ---------------------------------------------------------------------------------------------


def test_seed_simulate_sine_equals_newton():
    """The seed (15 deg sine at 0.5 Hz, two periods): closed form = Newton to 1e-9 in
    q, qd, qdd (deg, deg/s, deg/s^2) and X, V, A (mm, mm/s, mm/s^2); every rod is
    solved in closed form and reports its toggle ratio, the Newton path none."""
    model = aerolink.load(SEED)
    times = np.linspace(0.0, 2.0, 41)
    cf = aerolink.simulate(model, times, method="closed-form")
    nw = aerolink.simulate(model, times, method="newton")
    assert_same(cf, nw, what="seed simulate")
    assert set(cf.toggle_ratio) == {"EF", "AB", "CD", "A1B1", "C1D1"}
    assert not nw.toggle_ratio
    assert aerolink.Kinematics(model).method == "closed-form"


def test_seed_sweep_equals_newton():
    """Stick swept -35..35 deg: closed form = Newton to 1e-9 (derivatives per deg of
    stick).  The first sample is 35 deg from the design: Newton reaches it by
    assembly from the design, the closed form directly."""
    model = aerolink.load(SEED)
    values = np.linspace(-35.0, 35.0, 71)
    cf = aerolink.sweep(model, "roll_input", values, method="closed-form")
    nw = aerolink.sweep(model, "roll_input", values, method="newton")
    assert_same(cf, nw, what="seed sweep")
    # and both equal the RSSR closed form computed here, loop by loop (1e-9 deg)
    for k in (0, 20, 35, 50, 70):
        ang, _ = seed_loops(values[k])
        want = [math.degrees(ang[c]) for c in cf.coordinates]
        np.testing.assert_allclose(cf.q[k], want, rtol=0, atol=TOL)


def test_tilted_seed_equals_newton():
    """The seed turned by a general rotation with every axis tilted a few degrees
    off (no axis along a global one): closed form = Newton to 1e-9, along a sine
    and a sweep."""
    model = tilted_seed()
    axes = np.array([b.joint.axis for b in model.bodies.values()])
    assert np.all(np.abs(axes) > 0.01)                 # really tilted
    cf, nw = compile_both(model)
    times = np.linspace(0.0, 2.0, 21)
    assert_same(cf.simulate(times), nw.simulate(times), what="tilted simulate")
    values = np.linspace(-30.0, 30.0, 31)
    assert_same(cf.sweep("roll_input", values), nw.sweep("roll_input", values), what="tilted sweep")


PRISMATIC_CASES = {
    "slider-crank": (slider_crank, "turn", np.linspace(0.0, 360.0, 37), np.linspace(0.0, 2.0, 21)),
    "haug-yaml": (lambda: aerolink.load(Path(__file__).parent / "models" / "haug_slider_crank.yaml"),
                  "phi", np.linspace(0.0, 360.0, 37), np.linspace(0.0, 4.0, 21)),
    "slider-driven-crank": (slider_driven_crank, "push", np.linspace(-40.0, 40.0, 33), np.linspace(0.0, 1.5, 16)),
    "actuator": (actuator_crank, "stroke", np.linspace(-0.08, 0.08, 33), np.linspace(0.0, 1.5, 16)),
    "hanging-bodies": (hanging_bodies, "turn", np.linspace(-8.0, 12.0, 21), np.linspace(0.0, 2.0, 21)),
}


@pytest.mark.parametrize("case", list(PRISMATIC_CASES))
def test_prismatic_and_hanging_models_equal_newton(case):
    """(a) crank-driven slider (SLIDER block, tilted; and Haug's model file), (b) a
    driven slider swinging a crank (RSSR with a moving far point), (c) a rod-length
    driver swinging a crank plus a slider closed from the crank, (d) bodies hanging
    on bodies: the closed form is used and equals Newton to 1e-9 along the
    drivers' laws and along a sweep."""
    build, driver, values, times = PRISMATIC_CASES[case]
    cf, nw = compile_both(build())
    assert_same(cf.simulate(times), nw.simulate(times), what=f"{case} simulate")
    assert_same(cf.sweep(driver, values), nw.sweep(driver, values), what=f"{case} sweep")


def test_models_have_the_intended_blocks():
    """The models exercise the block kinds they are meant to (the structure's block
    order names the unknown each equation solves): a slider solved by a rod, a
    crank solved by a rod whose far end slides, a rod-length driver solving a
    crank, and rods solving bodies that hang on bodies."""
    order = lambda m: {tuple(b["equations"]): tuple(b["unknowns"]) for b in aerolink.check(m).blocks}
    assert order(slider_crank())[("rod",)] == ("slider",)
    assert order(slider_driven_crank())[("rod",)] == ("crank",)
    act = order(actuator_crank())
    assert act[("jack",)] == ("crank",) and act[("link",)] == ("slider",)
    hb = order(hanging_bodies())
    assert hb[("link",)] == ("rocker",) and hb[("tie",)] == ("arm",) and hb[("strut",)] == ("slide",)


def test_closed_form_derivatives_match_finite_differences():
    """On the hanging-bodies model (every block kind, moving axes, an actuator),
    the closed form's qd, qdd, V, A equal central differences (h = 1e-5 s) of its
    own q, qd, X, V: relative 1e-6 of each column's largest magnitude (the
    truncation error is ~h^2 = 1e-10 relative, round-off ~1e-16 / h = 1e-11)."""
    model = hanging_bodies()
    kin = aerolink.Kinematics(model, method="closed-form")
    mid, h = np.array([0.25, 0.8, 1.3, 1.9]), 1e-5
    r = kin.simulate((mid[:, None] + np.array([-h, 0.0, h])).ravel())
    for f, df in (("q", "qd"), ("qd", "qdd"), ("X", "V"), ("V", "A")):
        x = getattr(r, f).reshape(len(mid), 3, -1)
        dx = getattr(r, df).reshape(len(mid), 3, -1)
        fd = (x[:, 2] - x[:, 0]) / (2 * h)
        scale = np.maximum(np.abs(dx[:, 1]).max(axis=0), 1e-3)
        err = np.max(np.abs(fd - dx[:, 1]) / scale)
        assert err < 1e-6, f"{df}: {err:.3g}"


FALLBACK = {"revolute-closure": lambda: aerolink.load(DATA / "four_bar.yaml"),
            "spherical-closure": haug_rod_body}


@pytest.mark.parametrize("case", list(FALLBACK))
def test_models_without_closed_form_fall_back_to_newton(case):
    """A revolute closure (5 equations) or a spherical joint (3 equations) is not a
    closed-form block: "auto" uses Newton, "closed-form" raises ModelError (on
    compile, simulate and sweep alike), "newton" works."""
    model = FALLBACK[case]()
    assert aerolink.Kinematics(model).method == "newton"
    assert aerolink.Kinematics(model, method="auto").method == "newton"
    with pytest.raises(ModelError):
        aerolink.Kinematics(model, method="closed-form")
    driver = next(iter(model.drivers))
    with pytest.raises(ModelError):
        aerolink.simulate(model, [0.0, 0.1], method="closed-form")
    with pytest.raises(ModelError):
        aerolink.sweep(model, driver, [0.0, 0.1], method="closed-form")
    auto = aerolink.simulate(model, [0.0, 0.05, 0.1])
    assert_same(auto, aerolink.simulate(model, [0.0, 0.05, 0.1], method="newton"), atol=0.0)
    assert not auto.toggle_ratio


def test_unknown_method_is_a_model_error():
    with pytest.raises(ModelError, match="method"):
        aerolink.Kinematics(aerolink.load(SEED), method="closed_form")


# ---------------------------------------------------------------------------------------------
# 2. step()
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("build", [lambda: aerolink.load(SEED), hanging_bodies], ids=["seed", "hanging-bodies"])
def test_steps_equal_simulate(build):
    """kin.step(t) over a sequence of times equals kin.simulate(times) to 1e-12 in
    every quantity (the step's motion laws are scalar copies of the arrays')."""
    kin = aerolink.Kinematics(build(), method="closed-form")
    times = np.linspace(0.0, 2.0, 41)
    ref = kin.simulate(times)
    for k, t in enumerate(times):
        s = kin.step(t)
        assert s.time == t
        assert s.q.shape == (len(ref.coordinates),) and s.X.shape == (len(ref.point_names), 3)
        for f in FIELDS:
            np.testing.assert_allclose(getattr(s, f), getattr(ref, f)[k], rtol=0, atol=1e-12, err_msg=f"{f} at {t}")


def test_steps_back_and_forth_keep_the_branch():
    """Seed with a 45 deg sine: steps out to t = 0.33 s (38.7 deg, 0.45 deg short of
    the CD dead centre, where the two CD roots are 25 deg apart), back through 0 to
    -0.33 s and forth again: each step equals the Newton path stepped over the same
    times (1e-9 absolute plus 1e-11 relative: near the dead centre the right
    aileron's acceleration reaches 7.5e4 deg/s^2) and returning to t = 0 gives
    the design position (q = 0)."""
    model = seed_model(amplitude=45.0)
    cf, nw = compile_both(model)
    times = [0.0, 0.1, 0.2, 0.3, 0.33, 0.2, 0.1, 0.0, -0.1, -0.33, -0.1, 0.0, 0.15, 0.33, 0.0]
    for t in times:
        a, b = cf.step(t), nw.step(t)
        for f in FIELDS:
            np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=1e-11, atol=TOL, err_msg=f"{f} at {t}")
        if t == 0.0:
            np.testing.assert_allclose(a.q, 0.0, atol=1e-12)
            np.testing.assert_allclose(a.X, [p.at for p in model.points.values()], atol=1e-9)
    # the CD branch really was at stake: at 38.7 deg the two roots are 2 acos(ratio) apart
    _, ratio = seed_loops(45.0 * math.sin(math.pi * 0.33))
    assert 0.97 < ratio["CD"] < 1.0


def test_step_past_toggle_raises_toggle_error_naming_cd():
    """Seed with a 45 deg sine, stepped every 10 ms: the step past the CD dead
    centre raises ToggleError naming CD, with .at (s) the time the stick reaches
    the dead centre, t* = asin(s* / 45) / pi (1e-7 s, i.e. ~1e-5 deg; s* from the
    RSSR closed form here).  Stepping back afterwards still works and equals
    simulate."""
    s_star = seed_dead_centre()
    assert s_star == pytest.approx(SEED_DEAD_CENTRE, abs=1e-6)
    t_star = math.asin(s_star / 45.0) / math.pi
    kin = aerolink.Kinematics(seed_model(amplitude=45.0), method="closed-form")
    last = None
    with pytest.raises(ToggleError) as info:
        for t in np.arange(0.0, 0.5, 0.01):
            kin.step(t)
            last = t
    assert info.value.constraint == "CD"
    assert "CD" in str(info.value)
    assert last < t_star < last + 0.01
    assert info.value.at == pytest.approx(t_star, abs=1e-7)
    s = kin.step(0.2)
    ref = kin.simulate([0.0, 0.2])
    np.testing.assert_allclose(s.q, ref.q[1], rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["closed-form", "newton"])
def test_reset_returns_to_the_design_start(method):
    """After steps, reset() makes the next step start from the design position:
    a step to t = 0 gives q = 0 and the design points, and later steps equal
    those of a freshly compiled model (1e-12)."""
    model = aerolink.load(SEED)
    kin = aerolink.Kinematics(model, method=method)
    for t in (0.3, 0.6, 0.9):
        kin.step(t)
    kin.reset()
    s0 = kin.step(0.0)
    np.testing.assert_allclose(s0.q, 0.0, atol=1e-12)
    np.testing.assert_allclose(s0.X, [p.at for p in model.points.values()], rtol=0, atol=1e-9)
    kin.reset()
    fresh = aerolink.Kinematics(model, method=method)
    for t in (0.7, 0.4):
        a, b = kin.step(t), fresh.step(t)
        for f in FIELDS:
            np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=0, atol=1e-12, err_msg=f)


# ---------------------------------------------------------------------------------------------
# 3. chunks()
# ---------------------------------------------------------------------------------------------


def test_chunks_concatenate_to_one_simulate():
    """Chunks of 7 samples, each continuing from the one before, concatenate to one
    simulate (1e-12), toggle ratios included; the same for a sweep's chunks."""
    kin = aerolink.Kinematics(aerolink.load(SEED), method="closed-form")
    times = np.linspace(0.0, 2.0, 45)
    parts = list(kin.chunks(times, size=7))
    assert [len(p) for p in parts] == [7] * 6 + [3]
    whole = kin.simulate(times)
    cat = concat(parts)
    for f in FIELDS + ("values",):
        np.testing.assert_allclose(cat[f], getattr(whole, f), rtol=0, atol=1e-12, err_msg=f)
    for rod, ratio in whole.toggle_ratio.items():
        np.testing.assert_allclose(np.concatenate([p.toggle_ratio[rod] for p in parts]), ratio, atol=1e-15)
    values = np.linspace(-30.0, 30.0, 30)
    cat = concat(list(kin.chunks(values, driver="roll_input", size=7)))
    whole = kin.sweep("roll_input", values)
    for f in FIELDS + ("values",):
        np.testing.assert_allclose(cat[f], getattr(whole, f), rtol=0, atol=1e-12, err_msg=f)


@pytest.mark.parametrize("build", [lambda: crank_rocker(0), lambda: crank_rocker(0, coupler_body=True), drag_link],
                         ids=["crank-rocker", "coupler-body", "drag-link"])
def test_chunks_over_several_turns_stay_continuous(build):
    """Crank driven through 0..6 pi (three turns) in chunks of 7: every coordinate
    is continuous across chunks (no sample-to-sample jump beyond what the
    sampling allows), the chunks equal the Newton path (1e-9 rad), and after the
    three turns each body is back at the design position with its angle count:
    crank 6 pi; rocker 0; a coupler on the crank -6 pi relative to it; the drag
    link's follower 6 pi."""
    model = build()
    cf, nw = compile_both(model)
    values = np.linspace(0.0, 6 * math.pi, 217)
    cat = concat(list(cf.chunks(values, driver="drive", size=7)))
    ref = nw.sweep("drive", values)
    for f in FIELDS:
        np.testing.assert_allclose(cat[f], getattr(ref, f), rtol=0, atol=TOL, err_msg=f)
    assert np.max(np.abs(np.diff(cat["q"], axis=0))) < 1.0
    back = {"crank": 6 * math.pi, "rocker": 0.0, "coupler": -6 * math.pi, "follower": 6 * math.pi}
    np.testing.assert_allclose(cat["q"][-1], [back[c] for c in ref.coordinates], rtol=0, atol=TOL)


# ---------------------------------------------------------------------------------------------
# 4. Toggle
# ---------------------------------------------------------------------------------------------


def test_seed_toggle_at_matches_newton_and_dead_centre():
    """Seed swept 0..45 deg: both paths raise ToggleError naming CD; the closed
    form's .at is within 1e-6 deg of the Newton path's and within 0.01 deg of the
    dead centre 39.188256 deg (and 1e-6 deg of the one computed here)."""
    model = aerolink.load(SEED)
    values = np.linspace(0.0, 45.0, 46)
    errs = {}
    for method in ("closed-form", "newton"):
        with pytest.raises(ToggleError) as info:
            aerolink.sweep(model, "roll_input", values, method=method)
        errs[method] = info.value
        assert info.value.constraint == "CD"
        assert "CD" in str(info.value) and "\n" not in str(info.value)
    cf, nw = errs["closed-form"].at, errs["newton"].at
    assert cf == pytest.approx(nw, abs=1e-6)
    assert cf == pytest.approx(SEED_DEAD_CENTRE, abs=0.01)
    assert cf == pytest.approx(seed_dead_centre(), abs=1e-6)


def test_seed_simulate_toggle_at_matches_newton():
    """The same in time: a 45 deg sine; .at (s) of the two paths within 1e-8 s."""
    model = seed_model(amplitude=45.0)
    ats = []
    for method in ("closed-form", "newton"):
        with pytest.raises(ToggleError) as info:
            aerolink.simulate(model, np.linspace(0.0, 1.0, 51), method=method)
        assert info.value.constraint == "CD"
        ats.append(info.value.at)
    assert ats[0] == pytest.approx(ats[1], abs=1e-8)
    assert ats[0] == pytest.approx(math.asin(seed_dead_centre() / 45.0) / math.pi, abs=1e-8)


def test_seed_toggle_ratio_is_the_rssr_ratio():
    """toggle_ratio of every rod equals |d| / sqrt(a^2 + b^2) of its RSSR loop
    (docs/references.md), computed here loop by loop, at a few stick angles (1e-9);
    CD's ratio rises towards 1 as the stick nears the dead centre."""
    values = np.array([-30.0, -12.5, 0.0, 10.0, 25.0, 35.0, 39.0, 39.18])
    r = aerolink.sweep(aerolink.load(SEED), "roll_input", values, method="closed-form")
    for k, s in enumerate(values):
        _, ratio = seed_loops(s)
        for rod, want in ratio.items():
            assert r.toggle_ratio[rod][k] == pytest.approx(want, abs=TOL), (rod, s)
    cd = r.toggle_ratio["CD"]
    assert np.all(np.diff(cd[3:]) > 0)
    assert 0.999 < cd[-1] < 1.0


# ---------------------------------------------------------------------------------------------
# 5. Branch
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("branch", [0, 1])
def test_crank_rocker_tracked_on_its_own_branch(branch):
    """The crank-rocker drawn on either branch (B mirrored about the line A-G): both
    paths track the design branch through a full crank turn and back, and agree
    (1e-9); B equals the circle intersection on the same side of A-G as at the
    design, computed here (1e-9 m)."""
    model = crank_rocker(branch)
    cf, nw = compile_both(model)
    values = np.r_[np.linspace(0.0, 2 * math.pi, 73), np.linspace(2 * math.pi, -1.0, 40)[1:]]
    a, b = cf.sweep("drive", values), nw.sweep("drive", values)
    assert_same(a, b, what=f"branch {branch}")
    A0 = np.array([0.0, FB_L1])
    cross = lambda a, b: a[0] * b[1] - a[1] * b[0]
    side = lambda A, B: np.sign(cross(B - A, FB_G - A))
    design_side = side(A0, np.asarray(model.points["B"].at[:2]))
    for k in range(0, len(values), 9):
        th = math.pi / 2 + values[k]
        A = FB_L1 * np.array([math.cos(th), math.sin(th)])
        B = [x for x in circle_intersections(A, FB_L2, FB_G, FB_L3) if side(A, x) == design_side][0]
        np.testing.assert_allclose(a.point("B")[k, :2], B, rtol=0, atol=TOL)
    # the two drawings really are two branches: the rocker stands far apart
    other = aerolink.sweep(crank_rocker(1 - branch), "drive", values[:1], method="closed-form")
    assert np.linalg.norm(other.point("B")[0] - a.point("B")[0]) > 1.0


# ---------------------------------------------------------------------------------------------
# 6. Assembly
# ---------------------------------------------------------------------------------------------


def test_rod_length_off_design_equals_newton():
    """Rods with explicit lengths off the design distance (seed: CD 3 mm longer, AB
    2 mm shorter; tilted slider-crank: rod 0.305 m for 0.3): both paths assemble,
    agree to 1e-9 and meet the lengths (1e-9, from the points)."""
    seed = seed_model(constraints={"CD": np.linalg.norm(SEED_AT["C"] - SEED_AT["D"]) + 3.0,
                                   "AB": np.linalg.norm(SEED_AT["A"] - SEED_AT["B"]) - 2.0})
    for model, times in ((seed, np.linspace(0.0, 2.0, 21)), (slider_crank(rod_length=0.305), np.linspace(0.0, 2.0, 21))):
        cf, nw = compile_both(model)
        a = cf.simulate(times)
        assert_same(a, nw.simulate(times), what=model.name)
        for name, c in model.constraints.items():
            p, q = c.between
            np.testing.assert_allclose(np.linalg.norm(a.point(p) - a.point(q), axis=-1), model.rod_length(name),
                                       rtol=0, atol=TOL, err_msg=name)
    assert seed.rod_length("CD") != pytest.approx(seed.design_distance("C", "D"))


def impossible_models():
    """(model, rod): the seed's CD 5 mm beyond D's farthest reach from C (RSSR:
    sqrt(|c|^2 + |r_perp|^2 + sqrt(a^2 + b^2))); the slider-crank's rod shorter than
    the pin's distance from the slide line, so no slider position reaches."""
    a, b, d = rssr_abd(*SEED_JOINT["aileron_r"], SEED_AT["D"], SEED_AT["C"], 0.0)
    far = math.sqrt(-d + math.hypot(a, b))
    sc = slider_crank()
    pin, sleeve = np.array(sc.points["pin"].at), np.array(sc.points["sleeve"].at)
    u = unit(sc.bodies["slider"].joint.axis)
    gap = np.linalg.norm((pin - sleeve) - u * (u @ (pin - sleeve)))
    return {"seed-CD": (seed_model(constraints={"CD": far + 5.0}), "CD"),
            "slider-rod": (slider_crank(rod_length=0.5 * gap), "rod")}


@pytest.mark.parametrize("case", ["seed-CD", "slider-rod"])
def test_impossible_rod_length_raises_assembly_error_on_both_paths(case):
    """A rod that cannot reach: AssemblyError naming the rod on both paths, from
    compile (the design position is checked once, for every analysis) and from
    simulate and sweep."""
    model, rod = impossible_models()[case]
    driver = next(iter(model.drivers))
    for method in ("closed-form", "newton"):
        for run in (lambda: aerolink.Kinematics(model, method=method),
                    lambda: aerolink.simulate(model, [0.0, 0.1], method=method),
                    lambda: aerolink.sweep(model, driver, [0.0, 1.0], method=method)):
            with pytest.raises(AssemblyError) as info:
                run()
            assert info.value.constraint == rod, method
            assert rod in str(info.value)


# ---------------------------------------------------------------------------------------------
# Bugs found (strict xfail: each passes once the bug is fixed)
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("api", ["simulate", "step"])
def test_closed_form_detects_toggle_between_samples(api):
    """Seed with a 45 deg sine at 0.5 Hz sampled at t = 0 and 1 s: both samples are
    at stick 0, but in between the stick goes to 45 deg, past the CD dead centre
    (39.19 deg).  Newton raises ToggleError naming CD; so must the closed form."""
    model = seed_model(amplitude=45.0)
    with pytest.raises(ToggleError):
        aerolink.simulate(model, [0.0, 1.0], method="newton")
    kin = aerolink.Kinematics(model, method="closed-form")
    with pytest.raises(ToggleError) as info:
        if api == "simulate":
            kin.simulate([0.0, 1.0])
        else:
            kin.step(0.0)
            kin.step(1.0)
    assert info.value.constraint == "CD"


def test_first_sample_far_from_design_keeps_the_angle_count():
    """Drag link swept from crank = 3 pi: Newton assembles from the design and the
    follower has turned ~1.4 revolutions (q ~ 8.66 rad); the closed form gives the
    same position less 2 pi (2.38 rad).  The two paths should agree."""
    values = np.linspace(3 * math.pi, 3 * math.pi + 2.0, 5)
    nw = aerolink.sweep(drag_link(), "drive", values, method="newton")
    cf = aerolink.sweep(drag_link(), "drive", values, method="closed-form")
    np.testing.assert_allclose(cf.q, nw.q, rtol=0, atol=TOL)


def test_slider_toggle_ratio_approaches_one_at_dead_centre():
    """Slider-crank with crank 0.3 m > rod 0.2 m on a slide through the crank centre:
    the slider block's dead centre is where the rod stands normal to the slide,
    crank angle asin(0.2 / 0.3) = 41.81 deg (ToggleError on both paths there).
    Approaching it (41.8 deg) the toggle ratio should approach 1, as documented."""
    b = ModelBuilder("short rod", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_prismatic("slider", [1, 0, 0])
    b.add_point("pin", "crank", [0.3, 0, 0])
    b.add_point("sleeve", "slider", [0.5, 0, 0])
    b.add_rod("rod", "pin", "sleeve")
    b.add_driver("turn", {"type": "constant", "value": 0.0}, coordinate="crank")
    model = b.build()
    dead = math.degrees(math.asin(0.2 / 0.3))
    for method in ("closed-form", "newton"):
        with pytest.raises(ToggleError) as info:
            aerolink.sweep(model, "turn", np.linspace(0.0, 50.0, 11), method=method)
        assert info.value.constraint == "rod"
        assert info.value.at == pytest.approx(dead, abs=1e-6)
    r = aerolink.sweep(model, "turn", [0.0, 20.0, 41.8], method="closed-form")
    assert r.toggle_ratio["rod"][-1] > 0.99


def test_rod_end_on_a_bracket_fixed_to_the_solved_body_is_closed_form():
    """The crank-rocker with the coupler's B end on a bracket fixed to the rocker:
    still a revolute coordinate closed by one rod (the bracket is rigid with the
    rocker), so the closed form should apply and equal Newton."""
    A = np.array([0.0, FB_L1])
    B = circle_intersections(A, FB_L2, FB_G, FB_L3)[0]
    b = ModelBuilder("bracket on the rocker", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_revolute("rocker", [*FB_G, 0], [0, 0, 1])
    b.add_fixed("bracket", parent="rocker")
    b.add_point("A", "crank", [*A, 0])
    b.add_point("B", "bracket", [*B, 0])
    b.add_rod("coupler", "A", "B")
    b.add_driver("drive", {"type": "sine", "amplitude": 1.0, "frequency": 1.0}, coordinate="crank")
    model = b.build()
    assert aerolink.Kinematics(model).method == "closed-form"
    values = np.linspace(0.0, 2 * math.pi, 25)
    assert_same(aerolink.sweep(model, "drive", values, method="closed-form"),
                aerolink.sweep(model, "drive", values, method="newton"))


@pytest.mark.parametrize("method", ["auto", "newton"])
def test_parallelogram_singular_position_stops_rather_than_switch_branch(method):
    """IFToMM A02 driven through its singular position (every link horizontal, where the
    parallelogram and anti-parallelogram branches cross; the RSSR terms a = b = d = 0): the
    crank is at 45 - 60 sin(pi t) deg, horizontal at t = asin(0.75) / pi = 0.269947 s."""
    d = aerolink.load(ROOT / "examples" / "iftomm" / "a02_four_bar.yaml").to_dict()
    d["drivers"]["swing"]["motion"] = {"type": "sine", "amplitude": -60, "frequency": 0.5}
    with pytest.raises(aerolink.SolveError) as e:
        aerolink.simulate(aerolink.model_from_dict(d), np.linspace(0.0, 1.0, 1001), method=method)
    assert e.value.constraint in ("coupler1", "coupler2")
    assert abs(e.value.at - np.arcsin(0.75) / np.pi) < 1e-4
