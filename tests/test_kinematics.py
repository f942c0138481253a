"""Tests of position, velocity and acceleration analysis (aerolink.kinematics).

Every expected value comes from outside the code under test:

- closed forms implemented here with plain numpy (the RSSR loop, circle
  intersections, the law of cosines, Freudenstein's equation, Rodrigues'
  rotation for forward kinematics);
- published numbers collected in docs/references.md
  (Skorbiz Kinem.m four-bar, Nikravesh Ex. 5.1, Haug sec. 12.2);
- central finite differences of the solver's own positions for every
  velocity and acceleration.

Each reference-value test names its source and its tolerance.
"""
from __future__ import annotations

import copy
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import aerolink
from refgeom import circle_intersections, rodrigues, rssr_terms, turn, unit, wrap_near
from aerolink import AssemblyError, ModelBuilder, ModelError, SolveError, ToggleError

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "examples" / "aileron.yaml"
MODELS = Path(__file__).resolve().parent / "models"

# ---------------------------------------------------------------------------------------------
# Independent geometry (plain numpy; nothing from aerolink)
# ---------------------------------------------------------------------------------------------












def rssr(origin, axis, p, q, length):
    """Closed-form RSSR loop of docs/references.md ("RSSR loop").

    A body turns by t about unit axis u through O; its point p (design
    position) must lie at distance `length` from the known point q.

    Returns (root_plus, root_minus, k) with k = d / sqrt(a^2 + b^2); |k| = 1 is
    the dead centre.  The roots are NaN when |k| > 1 (no assembly).
    """
    a, b, base = rssr_terms(origin, axis, p, q)
    d = length**2 - base
    k = d / math.hypot(a, b)
    if abs(k) > 1.0:
        return math.nan, math.nan, k
    base, half = math.atan2(b, a), math.acos(k)
    return base + half, base - half, k


def rssr_near(origin, axis, p, q, length, near=0.0):
    """The RSSR root nearest `near` (rad) and the loop's k."""
    t1, t2, k = rssr(origin, axis, p, q, length)
    t1, t2 = wrap_near(t1, near), wrap_near(t2, near)
    return (t1 if abs(t1 - near) <= abs(t2 - near) else t2), k


def rssr_reach(origin, axis, p, q):
    """Smallest and largest distance from q the point p can reach by turning."""
    a, b, base = rssr_terms(origin, axis, p, q)
    amp = math.hypot(a, b)
    return math.sqrt(base - amp), math.sqrt(base + amp)




def planar_rate(d, dv):
    """d/dt of the angle of the planar vector d, from its rate dv: (d x dv)_z / |d|^2."""
    return (d[..., 0] * dv[..., 1] - d[..., 1] * dv[..., 0]) / (d[..., 0] ** 2 + d[..., 1] ** 2)


def angle_of(d):
    return np.arctan2(d[..., 1], d[..., 0])


# ---------------------------------------------------------------------------------------------
# Checks shared by every test
# ---------------------------------------------------------------------------------------------


def model_size(model):
    """Diagonal of the box around every point and joint origin (computed here, not by aerolink)."""
    pts = [p.at for p in model.points.values()]
    pts += [b.joint.origin for b in model.bodies.values() if getattr(b.joint, "origin", None) is not None]
    a = np.asarray(pts, dtype=float)
    return float(np.linalg.norm(a.max(axis=0) - a.min(axis=0)))


def assert_solved(result, model, rod_lengths=None):
    """Every sample satisfies every constraint: the reported residual is below
    1e-10 x model size (item 10 of the test plan), and, recomputed here from
    the point positions, every rod has its length and every spherical or
    revolute closure has its two points coincident.

    rod_lengths : optional {rod: (N,) lengths} for driven rods; other rods
    must keep their nominal length (``length`` or the design distance).
    """
    tol = 1e-10 * model_size(model)
    assert result.residual.shape == (len(result),)
    assert np.all(np.isfinite(result.residual))
    assert result.residual.max() < tol, f"residual {result.residual.max():.3g} >= {tol:.3g}"
    rod_lengths = rod_lengths or {}
    driven = {d.constraint for d in model.drivers.values() if d.constraint is not None}
    for name, c in model.constraints.items():
        p, q = c.between
        gap = result.point(p) - result.point(q)
        if c.type == "rod":
            if name in driven and name not in rod_lengths:
                continue
            if name in rod_lengths:
                want = np.asarray(rod_lengths[name], float)
            elif c.length is not None:
                want = c.length
            else:
                want = np.linalg.norm(np.subtract(model.points[p].at, model.points[q].at))
            np.testing.assert_allclose(np.linalg.norm(gap, axis=-1), want, rtol=0, atol=tol, err_msg=name)
        else:
            np.testing.assert_allclose(gap, 0.0, rtol=0, atol=tol, err_msg=name)


def interleaved(mid, h):
    """Times t - h, t, t + h for each t in mid (strictly increasing when h < spacing / 2)."""
    return (np.asarray(mid, float)[:, None] + np.array([-h, 0.0, h])).ravel()


def assert_derivative(f, df, h, rtol, what):
    """Central difference of f (rows t-h, t, t+h) against the analytic derivative at t,
    per column, relative to the column's largest analytic magnitude.  A column whose
    derivative vanishes (a body locked to the driver, a point that stays put) is
    compared on the scale 1e-6 max|f| / h instead: the differences carry noise of
    about 1e-11 max|f| / h from the Newton tolerance, so that floor keeps the
    noise at 1e-5 of it."""
    fd = (f[:, 2] - f[:, 0]) / (2.0 * h)
    an = df[:, 1]
    scale = np.maximum(np.max(np.abs(an), axis=0), 1e-6 * np.max(np.abs(f)) / h)
    scale = np.where(scale > 0, scale, 1.0)
    err = np.max(np.abs(fd - an) / scale)
    assert err < rtol, f"{what}: finite difference differs by {err:.3g} (relative) > {rtol:g}"


def triples(result, mid):
    g = lambda a: a.reshape(len(mid), 3, *a.shape[1:])
    return g(result.q), g(result.qd), g(result.qdd), g(result.X), g(result.V), g(result.A)


# ---------------------------------------------------------------------------------------------
# The seed aileron linkage and its closed-form solution, loop by loop
# ---------------------------------------------------------------------------------------------

SEED_DATA = yaml.safe_load(SEED.read_text())
SEED_AT = {k: np.array(v["at"], float) for k, v in SEED_DATA["points"].items()}
SEED_JOINT = {k: (np.array(v["joint"]["origin"], float), np.array(v["joint"]["axis"], float))
              for k, v in SEED_DATA["bodies"].items()}
SEED_ORDER = ("stick", "idler", "bellcrank_r", "aileron_r", "bellcrank_l", "aileron_l")
# (rod, known body, its point, unknown body, its point), solved in this order (docs/references.md)
SEED_LOOPS = (("EF", "stick", "F", "idler", "E"),
              ("AB", "stick", "A", "bellcrank_r", "B"),
              ("CD", "bellcrank_r", "C", "aileron_r", "D"),
              ("A1B1", "idler", "A1", "bellcrank_l", "B1"),
              ("C1D1", "bellcrank_l", "C1", "aileron_l", "D1"))


def seed_closed_form(stick, near=None):
    """Body angles (rad) of the seed linkage at stick angle `stick` (rad) by the RSSR
    closed form, loop by loop; each root is the one nearest `near` (a dict of
    angles, default the design value 0).  Returns ({body: angle}, {rod: k})."""
    near = near or {}
    ang = {"stick": stick}
    ks = {}
    for rod, known, kp, body, bp in SEED_LOOPS:
        q = turn(SEED_AT[kp], *SEED_JOINT[known], ang[known])
        length = np.linalg.norm(SEED_AT[bp] - SEED_AT[kp])
        ang[body], ks[rod] = rssr_near(*SEED_JOINT[body], SEED_AT[bp], q, length, near.get(body, 0.0))
    return ang, ks


def seed_closed_form_path(stick_deg):
    """Closed form along a path of stick angles (deg), each root nearest the previous sample."""
    out, near = [], None
    for s in stick_deg:
        ang, _ = seed_closed_form(math.radians(s), near)
        out.append([math.degrees(ang[b]) for b in SEED_ORDER])
        near = ang
    return np.array(out)


def seed_with_driver(motion, name="roll_input"):
    data = copy.deepcopy(SEED_DATA)
    data["drivers"] = {name: {"coordinate": "stick", "motion": motion}}
    return aerolink.model_from_dict(data)


def seed_toggle_stick():
    """Stick angle (deg) where the CD loop reaches |k| = 1 (closed form plus bisection)."""
    f = lambda s: abs(seed_closed_form(math.radians(s))[1]["CD"]) - 1.0
    lo, hi = 30.0, 40.0        # (the AB and A1B1 loops fail to close beyond ~41 deg)
    assert f(lo) < 0 < f(hi)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.fixture(scope="module")
def seed():
    return aerolink.load(SEED)


@pytest.fixture(scope="module")
def seed_sweep(seed):
    return aerolink.sweep(seed, "roll_input", np.linspace(-30.0, 30.0, 61))


def test_seed_sweep_matches_rssr_closed_form(seed, seed_sweep):
    """Stick swept -30..30 deg: every body angle equals the RSSR closed form of
    docs/references.md applied loop by loop (EF, AB, CD, A1B1, C1D1), root nearest the
    design value.  Tolerance 1e-9 deg, the test plan's figure: the Newton stopping
    rule alone only guarantees ~3e-8 deg, but with the tangent predictor every
    sample converges far below it (observed ~1e-11 deg)."""
    r = seed_sweep
    assert r.variable == "input" and r.driver == "roll_input"
    assert set(r.coordinates) == set(SEED_ORDER)
    for k, s in enumerate(r.values):
        ang, _ = seed_closed_form(math.radians(s))
        for body in SEED_ORDER:
            assert r.coordinate(body)[k] == pytest.approx(math.degrees(ang[body]), abs=1e-9), (body, s)
    assert_solved(r, seed)


def test_seed_sweep_gearing_matches_closed_form_derivative(seed_sweep):
    """Sweep derivatives are d(angle)/d(stick) in deg/deg: compare with a central
    difference (step 1e-4 deg) of the closed form itself.  Tolerance 1e-6 deg/deg."""
    r = seed_sweep
    h = 1e-4
    for k in range(0, len(r), 6):
        s = r.values[k]
        plus = np.array([seed_closed_form(math.radians(s + h))[0][b] for b in r.coordinates])
        minus = np.array([seed_closed_form(math.radians(s - h))[0][b] for b in r.coordinates])
        np.testing.assert_allclose(r.qd[k], np.degrees(plus - minus) / (2 * h), rtol=0, atol=1e-6)
    np.testing.assert_allclose(r.coordinate("stick"), r.values, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.qd[:, r.coordinates.index("stick")], 1.0, atol=1e-12)
    np.testing.assert_allclose(r.qdd[:, r.coordinates.index("stick")], 0.0, atol=1e-12)


def test_seed_aileron_travel_at_15_deg_stick(seed):
    """At +15 deg stick the right aileron is about 20.3 deg trailing edge up (negative
    about +y) and the left about 15.3 deg down: the numbers a user reported
    (the Cessna 172 travel of docs/references.md is 20 up / 15 down).  Tolerance 0.05 deg
    against the published travel, 1e-7 deg against the closed form.  The sine driver reaches
    15 deg at t = 0.5 s (amplitude set to 15 deg here: the example's is smaller)."""
    data = copy.deepcopy(SEED_DATA)
    data["drivers"]["roll_input"]["motion"]["amplitude"] = 15.0
    seed = aerolink.model_from_dict(data)
    r = aerolink.simulate(seed, np.linspace(0.0, 0.5, 11))
    right, left = r.coordinate("aileron_r")[-1], r.coordinate("aileron_l")[-1]
    assert r.coordinate("stick")[-1] == pytest.approx(15.0, abs=1e-9)
    assert right == pytest.approx(-20.3, abs=0.05)
    assert left == pytest.approx(15.3, abs=0.05)
    ang, _ = seed_closed_form(math.radians(15.0))
    assert right == pytest.approx(math.degrees(ang["aileron_r"]), abs=1e-7)
    assert left == pytest.approx(math.degrees(ang["aileron_l"]), abs=1e-7)
    # control sense (14 CFR 25.779): stick right -> right trailing edge up, left down
    assert right < 0 < left
    assert_solved(r, seed)
    df = r.to_pandas()
    np.testing.assert_array_equal(df["q:aileron_r"].to_numpy(), r.coordinate("aileron_r"))
    np.testing.assert_array_equal(df["D.x"].to_numpy(), r.point("D")[:, 0])


@settings(max_examples=12, deadline=None)
@given(stick=st.floats(min_value=-35.0, max_value=35.0))
def test_seed_constant_driver_assembles_on_design_branch(stick):
    """Property: a constant stick angle (non-zero at t = 0) assembles from the design
    position onto the design branch: the closed form's root nearest 0, and every
    constraint holds.  Tolerance 1e-7 deg: Newton stops once every residual is below
    1e-11 x size (5e-8 mm here), which on a ~100 mm lever is up to ~3e-8 deg."""
    model = seed_with_driver({"type": "constant", "value": stick})
    r = aerolink.simulate(model, [0.0, 1.0])
    ang, _ = seed_closed_form(math.radians(stick))
    for body in SEED_ORDER:
        np.testing.assert_allclose(r.coordinate(body), math.degrees(ang[body]), rtol=0, atol=1e-7)
    np.testing.assert_allclose(r.qd, 0.0, atol=1e-12)
    np.testing.assert_allclose(r.qdd, 0.0, atol=1e-12)
    assert_solved(r, model)


def test_seed_sine_with_offset_assembles_from_design(seed):
    """A sine with offset -10 deg starts away from the design position: the first
    sample equals the closed form at -10 deg (1e-7 deg, see the note on the
    Newton tolerance in test_seed_constant_driver_assembles_on_design_branch)."""
    model = seed_with_driver({"type": "sine", "amplitude": 5.0, "frequency": 0.5, "offset": -10.0})
    r = aerolink.simulate(model, np.linspace(0.0, 1.0, 11))
    ref = seed_closed_form_path(-10.0 + 5.0 * np.sin(math.pi * r.values))
    np.testing.assert_allclose(r.q, ref[:, [SEED_ORDER.index(c) for c in r.coordinates]], rtol=0, atol=1e-7)
    assert_solved(r, model)


# ---- toggle ---------------------------------------------------------------------------------


def test_seed_sweep_to_45_deg_raises_toggle_at_cd():
    """The CD loop reaches its dead centre (|d| / sqrt(a^2 + b^2) = 1 in the RSSR closed
    form) at about 39.19 deg stick; a sweep to 45 deg stops there with ToggleError
    naming CD.  Tolerance on .at: 0.01 deg."""
    s_star = seed_toggle_stick()
    assert s_star == pytest.approx(39.2, abs=0.05)
    model = aerolink.load(SEED)
    with pytest.raises(ToggleError) as info:
        aerolink.sweep(model, "roll_input", np.linspace(0.0, 45.0, 46))
    err = info.value
    assert isinstance(err, SolveError)
    assert err.constraint == "CD"
    assert err.at == pytest.approx(s_star, abs=0.01)
    assert "CD" in str(err) and "\n" not in str(err)


def test_seed_simulate_past_toggle_raises_toggle_at_cd():
    """A 45 deg sine (0.5 Hz) passes the CD dead centre at t* = asin(s*/45) / pi; the
    simulation raises ToggleError naming CD with .at (s) near t*: 1e-4 s
    (about 0.01 deg of stick)."""
    s_star = seed_toggle_stick()
    t_star = math.asin(s_star / 45.0) / math.pi
    model = seed_with_driver({"type": "sine", "amplitude": 45.0, "frequency": 0.5})
    with pytest.raises(ToggleError) as info:
        aerolink.simulate(model, np.linspace(0.0, 1.0, 51))
    assert info.value.constraint == "CD"
    assert info.value.at == pytest.approx(t_star, abs=1e-4)


def test_seed_sweep_short_of_toggle_keeps_branch(seed):
    """Sweep 0 -> 39 -> 0 deg in 0.5 deg steps (39 deg is 0.19 deg short of the dead
    centre, where the two CD roots are only ~16 deg apart): every sample equals
    the closed form followed root-by-root from the previous sample, and the linkage
    comes back to the design position, q = 0.  Tolerance 1e-6 deg: near the dead
    centre the aileron angle is ill-conditioned (it goes as the square root of the
    distance to the toggle), so the Newton tolerance shows up ~10x amplified."""
    values = np.r_[np.linspace(0.0, 39.0, 79), np.linspace(39.0, 0.0, 79)[1:]]
    r = aerolink.sweep(seed, "roll_input", values)
    ref = seed_closed_form_path(values)
    np.testing.assert_allclose(r.q, ref[:, [SEED_ORDER.index(c) for c in r.coordinates]], rtol=0, atol=1e-6)
    np.testing.assert_allclose(r.q[-1], 0.0, atol=1e-6)
    # the other CD root at 39 deg is well away: the branch really was at stake
    t1, t2, k = rssr(*SEED_JOINT["aileron_r"], SEED_AT["D"],
                     turn(SEED_AT["C"], *SEED_JOINT["bellcrank_r"], math.radians(ref[78, 2])),
                     np.linalg.norm(SEED_AT["D"] - SEED_AT["C"]))
    assert 0.98 < abs(k) < 1.0
    assert abs(math.degrees(t1 - t2)) > 10.0
    assert_solved(r, seed)


# ---------------------------------------------------------------------------------------------
# Planar four-bar (docs/references.md: skorbiz/matlab-workspace rob2/Ch4_Matlab/Kinem_DE/Kinem.m)
# l1 u1 + l2 u2 - l3 u3 = (a, b): crank l1 from the origin, coupler l2, rocker l3 from (a, b).
# ---------------------------------------------------------------------------------------------

FB_L1, FB_L2, FB_L3 = 1.0, 3.0, 2.2
FB_G = np.array([2.0, 0.5])
FB_THETA1_DESIGN = math.pi / 2 - 0.4      # design away from the published crank angle


def fb_joint_b(theta1, branch_sign):
    """Coupler-rocker joint B at crank angle theta1 on the branch where
    sign((B - A) x (G - A)) == branch_sign."""
    A = FB_L1 * np.array([math.cos(theta1), math.sin(theta1)])
    for B in circle_intersections(A, FB_L2, FB_G, FB_L3):
        s = np.sign(np.cross(np.r_[B - A, 0.0], np.r_[FB_G - A, 0.0])[2])
        if s == branch_sign:
            return A, B
    raise AssertionError("no intersection on that branch")


def fb_branch_sign():
    """The branch of the published case (theta2 = 0.578180 at theta1 = pi/2)."""
    A = np.array([0.0, FB_L1])
    for B in circle_intersections(A, FB_L2, FB_G, FB_L3):
        if abs(angle_of(B - A) - 0.578180) < 1e-3:
            return np.sign(np.cross(np.r_[B - A, 0.0], np.r_[FB_G - A, 0.0])[2])
    raise AssertionError("published branch not found")


FB_BRANCH = fb_branch_sign()


def fb_angles(theta1):
    """(theta2, theta3) by circle intersection on the published branch."""
    A, B = fb_joint_b(theta1, FB_BRANCH)
    return float(angle_of(B - A)), float(angle_of(B - FB_G))


FB_TILT = rodrigues([1.0, 1.0, 0.5], 0.7)   # a plane that is aligned with no global axis


def four_bar(variant, tilt=False, motion=None):
    """The four-bar in 3-D, units m and rad, design at theta1 = FB_THETA1_DESIGN.

    variant "revolute": crank on ground, coupler hanging on the crank, rocker on
    ground, closed by a revolute closure at B (5 equations, 3 redundant);
    "coupler_rod": crank and rocker bodies, the coupler an SS rod A-B;
    "rocker_rod": crank and coupler bodies, the rocker an SS rod B-G.
    tilt: the whole linkage turned by FB_TILT, so that no axis is a global one.
    """
    R = FB_TILT if tilt else np.eye(3)
    g = lambda xy, z=0.0: [float(x) for x in R @ np.array([xy[0], xy[1], z])]
    z_axis = [float(x) for x in R @ np.array([0.0, 0.0, 1.0])]
    A, B = fb_joint_b(FB_THETA1_DESIGN, FB_BRANCH)
    motion = motion or {"type": "sine", "amplitude": 1.0, "frequency": 1.0, "offset": 0.4}
    b = ModelBuilder(f"four-bar ({variant})", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", g([0.0, 0.0]), z_axis)
    b.add_point("O", "ground", g([0.0, 0.0]))
    b.add_point("A", "crank", g(A))
    b.add_point("G", "ground", g(FB_G))
    if variant == "revolute":
        b.add_revolute("coupler", g(A), z_axis, parent="crank")
        b.add_revolute("rocker", g(FB_G), z_axis)
        b.add_point("B", "coupler", g(B))
        b.add_point("B_rocker", "rocker", g(B))
        # off-plane markers: their coincidence is the two axis equations set aside
        b.add_point("Bz", "coupler", g(B, 1.0))
        b.add_point("Bz_rocker", "rocker", g(B, 1.0))
        b.add_revolute_closure("pin_B", "B", "B_rocker", z_axis)
    elif variant == "coupler_rod":
        b.add_revolute("rocker", g(FB_G), z_axis)
        b.add_point("B", "rocker", g(B))
        b.add_rod("coupler_rod", "A", "B")
    elif variant == "rocker_rod":
        b.add_revolute("coupler", g(A), z_axis, parent="crank")
        b.add_point("B", "coupler", g(B))
        b.add_rod("rocker_rod", "B", "G")
    else:
        raise ValueError(variant)
    b.add_driver("crank_drive", motion, coordinate="crank")
    return b.build()


def fb_link_angles(r, tilt=False):
    """theta1, theta2, theta3 (N,) and their derivatives from the point positions and velocities."""
    R = FB_TILT if tilt else np.eye(3)
    loc = lambda a: a @ R                       # global -> plane frame (R^T x)
    A, B, G = (loc(r.point(n)) for n in ("A", "B", "G"))
    vA, vB = (loc(r.V[:, r.point_names.index(n)]) for n in ("A", "B"))
    th = np.stack([angle_of(A), angle_of(B - A), angle_of(B - G)], -1)
    thd = np.stack([planar_rate(A, vA), planar_rate(B - A, vB - vA), planar_rate(B - G, vB)], -1)
    return th, thd, (A, B, G)


FB_VARIANTS = ("revolute", "coupler_rod", "rocker_rod")


@pytest.mark.parametrize("tilt", [False, True], ids=["xy-plane", "tilted-plane"])
@pytest.mark.parametrize("variant", FB_VARIANTS)
def test_four_bar_published_case(variant, tilt):
    """Skorbiz Kinem.m (docs/references.md): at theta1 = pi/2, theta1_dot = 2 pi:
    theta2 = 0.578180, theta3 = 1.335740, theta2_dot = 0.709860, theta3_dot = 3.480717
    (recomputed values, 6 decimals: tolerance 1e-6).  The crank is driven by
    0.4 + sin(2 pi t) rad from a design at pi/2 - 0.4, so t = 0 is the published
    case and the assembly starts away from the design."""
    model = four_bar(variant, tilt)
    r = aerolink.simulate(model, [0.0, 0.01, 0.02])
    th, thd, _ = fb_link_angles(r, tilt)
    assert th[0, 0] == pytest.approx(math.pi / 2, abs=1e-12)
    assert thd[0, 0] == pytest.approx(2 * math.pi, abs=1e-10)
    assert th[0, 1] == pytest.approx(0.578180, abs=1e-6)
    assert th[0, 2] == pytest.approx(1.335740, abs=1e-6)
    assert thd[0, 1] == pytest.approx(0.709860, abs=1e-6)
    assert thd[0, 2] == pytest.approx(3.480717, abs=1e-6)
    # coordinates: link angle minus design angle; the coupler's is relative to the crank
    t2_0, t3_0 = fb_angles(FB_THETA1_DESIGN)
    q = {c: r.coordinate(c) for c in r.coordinates}
    qd = {c: r.qd[:, r.coordinates.index(c)] for c in r.coordinates}
    np.testing.assert_allclose(q["crank"], th[:, 0] - FB_THETA1_DESIGN, atol=1e-12)
    np.testing.assert_allclose(qd["crank"], 2 * math.pi * np.cos(2 * math.pi * r.values), atol=1e-12)
    if "coupler" in q:
        np.testing.assert_allclose(q["crank"] + q["coupler"], th[:, 1] - t2_0, atol=1e-10)
        assert qd["crank"][0] + qd["coupler"][0] == pytest.approx(0.709860, abs=1e-6)
    if "rocker" in q:
        np.testing.assert_allclose(q["rocker"], th[:, 2] - t3_0, atol=1e-10)
        assert qd["rocker"][0] == pytest.approx(3.480717, abs=1e-6)
    assert_solved(r, model)


@pytest.mark.parametrize("variant", FB_VARIANTS)
def test_four_bar_full_turn_freudenstein(variant):
    """Crank swept through a full turn (crank-rocker: Grashof, no dead centre):
    angles from the points equal the circle-intersection closed form (1e-9 rad)
    and satisfy Freudenstein's equation K1 cos t4 - K2 cos t2 + K3 = cos(t2 - t4)
    (docs/references.md, angles from the ground link O -> G) to 1e-9."""
    model = four_bar(variant, tilt=True)
    values = np.linspace(0.0, 2 * math.pi, 73)
    r = aerolink.sweep(model, "crank_drive", values)
    th, _, (A, B, G) = fb_link_angles(r, tilt=True)
    ref = np.array([fb_angles(FB_THETA1_DESIGN + v) for v in values])
    np.testing.assert_allclose(wrap_near(th[:, 0], FB_THETA1_DESIGN + values), FB_THETA1_DESIGN + values, atol=1e-12)
    np.testing.assert_allclose(wrap_near(th[:, 1:], ref), ref, atol=1e-9)
    a, b, c, d = FB_L1, FB_L2, FB_L3, float(np.linalg.norm(FB_G))
    ground = math.atan2(FB_G[1], FB_G[0])
    t2, t4 = th[:, 0] - ground, th[:, 2] - ground
    K1, K2, K3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    np.testing.assert_allclose(K1 * np.cos(t4) - K2 * np.cos(t2) + K3, np.cos(t2 - t4), atol=1e-9)
    # the linkage stays in its plane (tilted frame z = 0) and the links keep their lengths
    np.testing.assert_allclose(np.stack([A[:, 2], B[:, 2], G[:, 2]]), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(B - A, axis=-1), FB_L2, atol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(B - G, axis=-1), FB_L3, atol=1e-10)
    np.testing.assert_allclose(r.values[-1], 2 * math.pi)
    # after a full turn the crank is at 2 pi, the rocker back at 0, and the coupler,
    # measured relative to the crank, at -2 pi (its absolute angle is back)
    back = {"crank": 2 * math.pi, "coupler": -2 * math.pi, "rocker": 0.0}
    np.testing.assert_allclose(r.q[-1], [back[c] for c in r.coordinates], atol=1e-8)
    assert_solved(r, model)


def test_four_bar_revolute_closure_equals_rod_variant():
    """Overconstrained four-bar (revolute closure, 3 of its 5 equations set aside):
    it simulates, the set-aside equations stay satisfied (B and the off-plane
    markers Bz coincide on coupler and rocker: 1e-10 m), and positions,
    velocities and accelerations equal those of the coupler-rod variant (1e-9)."""
    motion = {"type": "sine", "amplitude": 2.0, "frequency": 0.4, "offset": 0.4}
    t = np.linspace(0.0, 2.5, 51)
    assert len(aerolink.check(four_bar("revolute", True, motion)).redundant) == 3   # 6*3 - 4*5 = -2 vs 1
    rev = aerolink.simulate(four_bar("revolute", True, motion), t)
    rod = aerolink.simulate(four_bar("coupler_rod", True, motion), t)
    for name in ("B", "Bz"):
        gap = rev.point(name) - rev.point(f"{name}_rocker")
        np.testing.assert_allclose(gap, 0.0, atol=1e-10)
        vgap = rev.V[:, rev.point_names.index(name)] - rev.V[:, rev.point_names.index(f"{name}_rocker")]
        agap = rev.A[:, rev.point_names.index(name)] - rev.A[:, rev.point_names.index(f"{name}_rocker")]
        np.testing.assert_allclose(vgap, 0.0, atol=1e-9)
        np.testing.assert_allclose(agap, 0.0, atol=1e-8)
    for c in ("crank", "rocker"):
        j, k = rev.coordinates.index(c), rod.coordinates.index(c)
        np.testing.assert_allclose(rev.q[:, j], rod.q[:, k], atol=1e-9)
        np.testing.assert_allclose(rev.qd[:, j], rod.qd[:, k], atol=1e-9)
        np.testing.assert_allclose(rev.qdd[:, j], rod.qdd[:, k], atol=1e-8)
    for p in ("A", "B", "G"):
        i, k = rev.point_names.index(p), rod.point_names.index(p)
        np.testing.assert_allclose(rev.X[:, i], rod.X[:, k], atol=1e-9)
        np.testing.assert_allclose(rev.V[:, i], rod.V[:, k], atol=1e-9)
        np.testing.assert_allclose(rev.A[:, i], rod.A[:, k], atol=1e-8)
    assert_solved(rev, four_bar("revolute", True, motion))
    assert_solved(rod, four_bar("coupler_rod", True, motion))


# ---------------------------------------------------------------------------------------------
# Planar slider-crank (docs/references.md: Nikravesh, Planar Multibody Dynamics, Ex. 5.1 inputs)
# ---------------------------------------------------------------------------------------------

SC_CRANK, SC_ROD = 0.12, 0.26


def slider_crank(units=("m", "rad"), motion=None, rod_length=None):
    """Crank about z at the origin (design theta1 = 0, pin at (0.12, 0)), slider
    on a prismatic joint along x, rod as an SS constraint pin-sleeve."""
    f = 1000.0 if units[0] == "mm" else 1.0
    b = ModelBuilder("slider-crank", units={"length": units[0], "angle": units[1]})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_prismatic("slider", [1, 0, 0])
    b.add_point("pin", "crank", [SC_CRANK * f, 0, 0])
    b.add_point("sleeve", "slider", [(SC_CRANK + SC_ROD) * f, 0, 0])
    b.add_rod("rod", "pin", "sleeve", length=None if rod_length is None else rod_length * f)
    b.add_driver("theta1", motion or {"type": "sine", "amplitude": 1.2, "frequency": 0.6}, coordinate="crank")
    return b.build()


def slider_x(theta, r=SC_CRANK, l=SC_ROD):
    return r * np.cos(theta) + np.sqrt(l * l - (r * np.sin(theta)) ** 2)


def test_slider_crank_nikravesh():
    """Nikravesh Ex. 5.1 inputs (docs/references.md, recomputed): crank 0.12 m, rod 0.26 m,
    theta1 = 65 deg: rod angle -0.431568 rad, slider x 0.286875 m; theta1_dot = 1.6
    rad/s: rod rate -0.343591 rad/s, slider -0.211379 m/s.  Tolerance 1e-6 (6
    decimals).  The sweep's derivatives (per rad of crank) are scaled by 1.6 rad/s.
    Along the sweep, x(theta) = r cos + sqrt(l^2 - r^2 sin^2) to 1e-10 m (Newton
    stops at residuals below 1e-11 x size = 4e-12 m)."""
    model = slider_crank()
    values = np.linspace(0.0, math.radians(65.0), 14)
    r = aerolink.sweep(model, "theta1", values)
    pin, sleeve = r.point("pin"), r.point("sleeve")
    d = sleeve - pin
    dv = r.V[:, r.point_names.index("sleeve")] - r.V[:, r.point_names.index("pin")]
    assert angle_of(d)[-1] == pytest.approx(-0.431568, abs=1e-6)
    assert sleeve[-1, 0] == pytest.approx(0.286875, abs=1e-6)
    assert 1.6 * planar_rate(d, dv)[-1] == pytest.approx(-0.343591, abs=1e-6)
    assert 1.6 * r.qd[-1, r.coordinates.index("slider")] == pytest.approx(-0.211379, abs=1e-6)
    assert 1.6 * r.V[-1, r.point_names.index("sleeve"), 0] == pytest.approx(-0.211379, abs=1e-6)
    np.testing.assert_allclose(sleeve[:, 0], slider_x(values), atol=1e-10)
    np.testing.assert_allclose(r.coordinate("slider"), slider_x(values) - (SC_CRANK + SC_ROD), atol=1e-10)
    np.testing.assert_allclose(sleeve[:, 1:], 0.0, atol=1e-15)
    assert_solved(r, model)


def inverted_slider_crank():
    """The slider-crank driven by its slider (prismatic driver), design at
    theta1 = 90 deg: pin (0, 0.12), slider x0 = sqrt(0.26^2 - 0.12^2); m and deg."""
    x0 = math.sqrt(SC_ROD**2 - SC_CRANK**2)
    b = ModelBuilder("slider-driven crank", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_prismatic("slider", [1, 0, 0])
    b.add_point("pin", "crank", [0, SC_CRANK, 0])
    b.add_point("sleeve", "slider", [x0, 0, 0])
    b.add_rod("rod", "pin", "sleeve")
    b.add_driver("push", {"type": "sine", "amplitude": 0.05, "frequency": 1.0}, coordinate="slider")
    return b.build(), x0


def test_slider_driven_crank_law_of_cosines_and_toggle():
    """Driving the slider: l^2 = r^2 + x^2 - 2 r x cos(theta1), so
    theta1 = acos((r^2 + x^2 - l^2) / (2 r x)) on the design branch (theta1 > 0);
    1e-8 deg.  At x = r + l = 0.38 m crank and rod line up (dead centre): a sweep
    beyond raises ToggleError naming the rod, .at within 1e-6 m of 0.38 - x0."""
    model, x0 = inverted_slider_crank()
    e = np.linspace(-0.08, 0.14, 23)
    r = aerolink.sweep(model, "push", e)
    x = x0 + e
    theta = np.degrees(np.arccos((SC_CRANK**2 + x * x - SC_ROD**2) / (2 * SC_CRANK * x)))
    np.testing.assert_allclose(r.coordinate("crank"), theta - 90.0, atol=1e-8)
    np.testing.assert_allclose(r.coordinate("slider"), e, atol=1e-12)
    assert_solved(r, model)
    with pytest.raises(ToggleError) as info:
        aerolink.sweep(model, "push", np.linspace(0.0, 0.2, 21))
    assert info.value.constraint == "rod"
    assert info.value.at == pytest.approx(SC_CRANK + SC_ROD - x0, abs=1e-6)


def test_units_mm_deg_equal_m_rad():
    """The same slider-crank in mm/deg and in m/rad: coordinates, their derivatives
    and point motion differ exactly by the unit factors (relative 1e-10)."""
    t = np.linspace(0.0, 1.5, 16)
    si = aerolink.simulate(slider_crank(("m", "rad"), {"type": "sine", "amplitude": 1.2, "frequency": 0.6}), t)
    mm = aerolink.simulate(slider_crank(("mm", "deg"), {"type": "sine", "amplitude": math.degrees(1.2),
                                                          "frequency": 0.6}), t)
    assert (mm.units["length"], mm.units["angle"]) == ("mm", "deg")
    f = np.where(si.is_angle, 180.0 / math.pi, 1000.0)
    for a, b in ((si.q, mm.q), (si.qd, mm.qd), (si.qdd, mm.qdd)):
        np.testing.assert_allclose(b, a * f, rtol=1e-10, atol=1e-9)
    for a, b in ((si.X, mm.X), (si.V, mm.V), (si.A, mm.A)):
        np.testing.assert_allclose(b, a * 1000.0, rtol=1e-10, atol=1e-9)


# ---------------------------------------------------------------------------------------------
# Spatial slider-crank (docs/references.md: Haug, Computer Aided Kinematics and Dynamics, sec. 12.2)
# ---------------------------------------------------------------------------------------------


def haug_x(phi):
    y, z = 0.1 + 0.08 * np.cos(phi), 0.12 + 0.08 * np.sin(phi)
    return np.sqrt(0.09 - y * y - z * z)


def haug_dx(phi):
    """dx/dphi (per rad) of haug_x."""
    y, z = 0.1 + 0.08 * np.cos(phi), 0.12 + 0.08 * np.sin(phi)
    return -(y * -0.08 * np.sin(phi) + z * 0.08 * np.cos(phi)) / haug_x(phi)


HAUG_X0 = math.sqrt(0.09 - 0.18**2 - 0.12**2)


def haug_rod_body():
    """Haug's slider-crank with the connecting rod as a body: it hangs on the slider
    by a universal joint (a yoke turning about x, the rod about the axis normal
    to x and to the rod) and meets the crank pin in a spherical closure (3
    equations).  Units m and deg, design at phi = 0."""
    rod = np.array([-HAUG_X0, 0.18, 0.12])
    swing = unit(np.cross([1.0, 0.0, 0.0], rod))
    b = ModelBuilder("Haug slider-crank, rod body", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", [0, 0.1, 0.12], [1, 0, 0])
    b.add_prismatic("slider", [1, 0, 0])
    b.add_revolute("yoke", [HAUG_X0, 0, 0], [1, 0, 0], parent="slider")
    b.add_revolute("rod", [HAUG_X0, 0, 0], list(swing), parent="yoke")
    b.add_point("pin", "crank", [0, 0.18, 0.12])
    b.add_point("rod_end", "rod", [0, 0.18, 0.12])
    b.add_point("sleeve", "slider", [HAUG_X0, 0, 0])
    b.add_spherical("ball", "rod_end", "pin")
    b.add_driver("phi", {"type": "sine", "amplitude": 90.0, "frequency": 0.25}, coordinate="crank")
    return b.build()


HAUG_MODELS = {"yaml-rod-constraint": lambda: aerolink.load(MODELS / "haug_slider_crank.yaml"),
               "rod-body-spherical-closure": haug_rod_body}


@pytest.mark.parametrize("which", list(HAUG_MODELS))
def test_haug_spatial_slider_crank(which):
    """Haug sec. 12.2 (docs/references.md): x(phi) = 0.207846, 0.200000, 0.274226,
    0.280000 m at phi = 0, 90, 180, 270 deg, tolerance 1e-6 m; the x > 0 root
    (design at phi = 0).  Along the full turn: x(phi) to 1e-10 m and dx/dphi
    (m/deg, the sweep's derivative) to 1e-10 from the closed form.  Both as an
    SS rod constraint (tests/models/haug_slider_crank.yaml) and as a rod body
    on a universal joint closed by a spherical joint."""
    model = HAUG_MODELS[which]()
    values = np.arange(0.0, 361.0, 10.0)
    r = aerolink.sweep(model, "phi", values)
    x = r.point("sleeve")[:, 0]
    for phi, want in ((0, 0.207846), (90, 0.200000), (180, 0.274226), (270, 0.280000)):
        assert x[list(values).index(phi)] == pytest.approx(want, abs=1e-6), phi
    phi = np.radians(values)
    np.testing.assert_allclose(x, haug_x(phi), atol=1e-10)
    np.testing.assert_allclose(r.qd[:, r.coordinates.index("slider")], haug_dx(phi) * math.pi / 180, atol=1e-10)
    np.testing.assert_allclose(r.point("pin"), np.stack([0 * phi, 0.1 + 0.08 * np.cos(phi),
                                                         0.12 + 0.08 * np.sin(phi)], -1), atol=1e-12)
    assert_solved(r, model)


# ---------------------------------------------------------------------------------------------
# Linear actuator: a crank driven by a rod whose extension is prescribed
# ---------------------------------------------------------------------------------------------

ACT_R, ACT_D = 0.3, 1.0        # crank radius, ground anchor distance (m)
ACT_L0 = math.hypot(ACT_R, ACT_D)


def actuator(motion=None, length=None):
    """Crank about z at the origin, pin at (0, 0.3, 0) at the design (90 deg);
    actuator rod from the anchor (-1, 0, 0) to the pin; units m and deg."""
    b = ModelBuilder("actuator", units={"length": "m", "angle": "deg"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_point("pin", "crank", [0, ACT_R, 0])
    b.add_point("anchor", "ground", [-ACT_D, 0, 0])
    b.add_rod("act", "anchor", "pin", length=length)
    b.add_driver("stroke", motion or {"type": "sine", "amplitude": 0.15, "frequency": 0.8}, constraint="act")
    return b.build()


def actuator_theta(L):
    """Crank angle (deg) for actuator length L by the law of cosines:
    L^2 = r^2 + D^2 + 2 r D cos(theta) with the anchor at (-D, 0)."""
    return np.degrees(np.arccos((L * L - ACT_R**2 - ACT_D**2) / (2 * ACT_R * ACT_D)))


def actuator_dtheta(L):
    """d theta / dL (deg per m)."""
    th = np.radians(actuator_theta(L))
    return np.degrees(-L / (ACT_R * ACT_D * np.sin(th)))


def test_rod_length_driver_sweep_law_of_cosines():
    """Sweep of the actuator extension e (m): crank coordinate = theta(L0 + e) - 90
    deg by the law of cosines (1e-8 deg: the Newton tolerance 1e-11 m on a 0.3 m
    crank is up to 2e-9 deg), gearing dq/de (deg/m) against its closed form
    (1e-7 deg/m) and against a central difference of the sweep itself (step
    1e-5 m, 1e-5 relative); rod lengths L0 + e from the points."""
    model = actuator()
    e = np.linspace(-0.25, 0.2, 46)
    r = aerolink.sweep(model, "stroke", e)
    q = r.coordinate("crank")
    np.testing.assert_allclose(q, actuator_theta(ACT_L0 + e) - 90.0, atol=1e-8)
    np.testing.assert_allclose(r.qd[:, 0], actuator_dtheta(ACT_L0 + e), rtol=1e-9, atol=1e-7)
    assert_solved(r, model, rod_lengths={"act": ACT_L0 + e})
    h = 1e-5
    mid = np.linspace(-0.2, 0.15, 8)
    rf = aerolink.sweep(model, "stroke", interleaved(mid, h))
    qq, qqd, qqdd, X, V, A = triples(rf, mid)
    assert_derivative(qq, qqd, h, 1e-5, "dq/de")
    assert_derivative(qqd, qqdd, h, 1e-5, "d2q/de2")
    assert_derivative(X, V, h, 1e-5, "dX/de")
    assert_derivative(V, A, h, 1e-5, "d2X/de2")


def test_rod_length_driver_stops_at_dead_centre():
    """The actuator reaches its dead centre when crank and actuator line up,
    L = D + r = 1.3 m (law of cosines), i.e. extension 1.3 - sqrt(1.09) m: a sweep
    beyond stops there with a SolveError naming the actuator rod, .at within
    1e-6 m of the closed form.  (That it should be a ToggleError is
    test_rod_length_driver_dead_centre_is_a_toggle.)"""
    model = actuator()
    with pytest.raises(SolveError) as info:
        aerolink.sweep(model, "stroke", np.linspace(0.0, 0.3, 31))
    assert info.value.constraint == "act"
    assert info.value.at == pytest.approx(ACT_R + ACT_D - ACT_L0, abs=1e-6)


def test_rod_length_driver_dead_centre_is_a_toggle():
    """Same sweep as above: the crank and the actuator in line is the textbook toggle
    position, so the error must be a ToggleError naming the actuator."""
    model = actuator()
    with pytest.raises(SolveError) as info:
        aerolink.sweep(model, "stroke", np.linspace(0.0, 0.3, 31))
    assert isinstance(info.value, ToggleError), f"{type(info.value).__name__}: {info.value}"
    assert info.value.constraint == "act"


def test_rod_driver_extension_is_from_explicit_length():
    """A driven rod with an explicit length 1.0 m (design distance 1.044 m): its
    extension is measured from the length, so a constant extension 0.05 m gives
    L = 1.05 m and the crank angle of the law of cosines at 1.05 m (1e-8 deg)."""
    model = actuator({"type": "constant", "value": 0.05}, length=1.0)
    r = aerolink.simulate(model, [0.0, 0.5])
    np.testing.assert_allclose(r.coordinate("crank"), actuator_theta(1.05) - 90.0, atol=1e-8)
    assert_solved(r, model, rod_lengths={"act": [1.05, 1.05]})


# ---------------------------------------------------------------------------------------------
# A tilted serial chain: revolute -> fixed bracket -> prismatic -> revolute, closed by a rod
# ---------------------------------------------------------------------------------------------

TC_ARM = dict(origin=np.array([0.1, -0.2, 0.05]), axis=unit([1.0, 2.0, 3.0]))
TC_SLIDE = unit([-1.0, 0.5, 2.0])
TC_HAND = dict(origin=np.array([0.4, 0.3, -0.1]), axis=unit([0.3, -1.0, 0.7]))
TC_POINTS = {"Pa": ("arm", [0.5, 0.1, 0.3]), "Pb": ("bracket", [0.3, 0.0, -0.2]),
             "Ps": ("slide", [0.2, -0.3, 0.6]), "Ph": ("hand", [0.7, 0.5, 0.2])}


def tilted_chain():
    """No joint axis along a global axis; 'hand' hangs on 'slide' (prismatic), which
    hangs on a fixed 'bracket' on 'arm' (revolute).  The bodies are listed
    children first.  The hand is closed by a rod to a ground point placed along
    its tangent (transmission angle 90 deg at the design)."""
    ph = np.array(TC_POINTS["Ph"][1])
    tangent = unit(np.cross(TC_HAND["axis"], ph - TC_HAND["origin"]))
    ground_pt = [round(float(x), 4) for x in ph + 0.8 * tangent]
    b = ModelBuilder("tilted chain", units={"length": "m", "angle": "rad"})
    b.add_revolute("hand", list(TC_HAND["origin"]), [0.3, -1.0, 0.7], parent="slide")
    b.add_prismatic("slide", [-1.0, 0.5, 2.0], parent="bracket")
    b.add_fixed("bracket", parent="arm")
    b.add_revolute("arm", list(TC_ARM["origin"]), [1.0, 2.0, 3.0])
    for name, (body, at) in TC_POINTS.items():
        b.add_point(name, body, at)
    b.add_point("Gh", "ground", ground_pt)
    b.add_rod("link", "Ph", "Gh")
    b.add_driver("d_arm", {"type": "sine", "amplitude": 0.3, "frequency": 0.7}, coordinate="arm")
    b.add_driver("d_slide", {"type": "sine", "amplitude": 0.05, "frequency": 1.1, "offset": 0.02},
                 coordinate="slide")
    return b.build()


def tilted_chain_fk(q_arm, q_slide, q_hand):
    """Point positions by forward kinematics composed here: a design point x of the hand
    goes to R1 (R3 (x - o3) + o3 + u2 s - o1) + o1, and so on up the chain."""
    o1, u1, o3, u3 = TC_ARM["origin"], TC_ARM["axis"], TC_HAND["origin"], TC_HAND["axis"]
    R1, R3 = rodrigues(u1, q_arm), rodrigues(u3, q_hand)
    out = {}
    for name, (body, at) in TC_POINTS.items():
        x = np.array(at, float)
        if body == "hand":
            x = R3 @ (x - o3) + o3
        if body in ("hand", "slide"):
            x = x + TC_SLIDE * q_slide
        out[name] = R1 @ (x - o1) + o1
    return out


def test_tilted_chain_forward_kinematics():
    """Positions of points on every body of a chain with tilted axes, a fixed
    bracket and a prismatic joint on a turning body equal forward kinematics
    composed here with Rodrigues' formula from the reported coordinates (1e-12 m);
    the drivers' coordinates follow their laws (sine with offset: the assembly
    starts off the design position)."""
    model = tilted_chain()
    r = aerolink.simulate(model, np.linspace(0.0, 2.0, 21))
    assert set(r.coordinates) == {"arm", "slide", "hand"}
    t = r.values
    np.testing.assert_allclose(r.coordinate("arm"), 0.3 * np.sin(2 * math.pi * 0.7 * t), atol=1e-12)
    np.testing.assert_allclose(r.coordinate("slide"), 0.02 + 0.05 * np.sin(2 * math.pi * 1.1 * t), atol=1e-12)
    for k in range(len(r)):
        fk = tilted_chain_fk(r.coordinate("arm")[k], r.coordinate("slide")[k], r.coordinate("hand")[k])
        for name, x in fk.items():
            np.testing.assert_allclose(r.point(name)[k], x, atol=1e-12, err_msg=name)
    assert_solved(r, model)


def test_sweep_holds_other_drivers_at_their_t0_value():
    """Sweeping d_arm holds d_slide at its value at t = 0 (the sine's offset 0.02 m);
    the sweep's derivatives are w.r.t. the arm angle: d(arm)/d(value) = 1 and the
    slide does not move."""
    model = tilted_chain()
    r = aerolink.sweep(model, "d_arm", np.linspace(-0.3, 0.3, 13))
    np.testing.assert_allclose(r.coordinate("slide"), 0.02, atol=1e-12)
    np.testing.assert_allclose(r.qd[:, r.coordinates.index("slide")], 0.0, atol=1e-12)
    np.testing.assert_allclose(r.qd[:, r.coordinates.index("arm")], 1.0, atol=1e-12)
    np.testing.assert_allclose(r.coordinate("arm"), r.values, atol=1e-12)
    assert_solved(r, model)


# ---------------------------------------------------------------------------------------------
# Bricard linkage (docs/references.md, IFToMM A04): one redundant equation, true mobility 1
# ---------------------------------------------------------------------------------------------


def bricard():
    """Five 1 m links hanging one on another from the ground, joints at (0,0,0),
    (1,0,0), (1,-1,0), (1,-1,1), (0,-1,1) with axes y, z, x, y, z, closed to the
    ground by a revolute closure at (0,0,1) about x; markers 1 m along that axis
    and at the joints."""
    b = ModelBuilder("bricard", units={"length": "m", "angle": "rad"})
    joints = [([0, 0, 0], [0, 1, 0]), ([1, 0, 0], [0, 0, 1]), ([1, -1, 0], [1, 0, 0]),
              ([1, -1, 1], [0, 1, 0]), ([0, -1, 1], [0, 0, 1])]
    parent = None
    for i, (o, u) in enumerate(joints, 1):
        b.add_revolute(f"link{i}", o, u, parent=parent)
        parent = f"link{i}"
    for i, (o, _) in enumerate(joints[1:], 2):      # moving markers at the joints
        b.add_point(f"J{i}", f"link{i}", o)
    b.add_point("P6", "link5", [0, 0, 1])
    b.add_point("P6x", "link5", [1, 0, 1])
    b.add_point("G6", "ground", [0, 0, 1])
    b.add_point("G6x", "ground", [1, 0, 1])
    b.add_revolute_closure("joint6", "P6", "G6", [1, 0, 0])
    b.add_driver("drive", {"type": "sine", "amplitude": 1.0, "frequency": 0.5}, coordinate="link1")
    return b.build()


def test_bricard_set_aside_equation_stays_satisfied():
    """The Bricard linkage's one redundant closure equation is set aside; along the
    motion all five closure equations still hold, checked from the markers: P6 at
    (0,0,1) and P6x at (1,0,1) (1e-10 m).  The threefold symmetry of this
    Bricard gives q1 = q3 = q5 and q2 = q4 (1e-8 rad)."""
    model = bricard()
    r = aerolink.simulate(model, np.linspace(0.0, 1.0, 26))
    np.testing.assert_allclose(r.point("P6"), np.tile([0.0, 0.0, 1.0], (len(r), 1)), atol=1e-10)
    np.testing.assert_allclose(r.point("P6x"), np.tile([1.0, 0.0, 1.0], (len(r), 1)), atol=1e-10)
    q = {c: r.coordinate(c) for c in r.coordinates}
    np.testing.assert_allclose(q["link1"], np.sin(math.pi * r.values), atol=1e-12)
    np.testing.assert_allclose(q["link3"], q["link1"], atol=1e-8)
    np.testing.assert_allclose(q["link5"], q["link1"], atol=1e-8)
    np.testing.assert_allclose(q["link4"], q["link2"], atol=1e-8)
    assert np.max(np.abs(q["link2"])) > 0.3          # it really moves
    assert_solved(r, model)


# ---------------------------------------------------------------------------------------------
# Finite differences: qd, qdd, V, A against differences of q, qd, X, V in time
# ---------------------------------------------------------------------------------------------

FD_CASES = {
    # name: (model factory, midpoints of the difference stencils, s)
    "seed-aileron": (lambda: aerolink.load(SEED), np.linspace(0.05, 1.95, 12)),
    "slider-crank-prismatic": (slider_crank, np.linspace(0.05, 1.6, 10)),
    "tilted-chain": (tilted_chain, np.linspace(0.05, 1.9, 10)),
    "four-bar-hanging-coupler-tilted": (lambda: four_bar("revolute", True), np.linspace(0.02, 0.98, 10)),
    "actuator-rod-driver": (actuator, np.linspace(0.05, 1.2, 8)),
    "haug-rod-body-spherical": (haug_rod_body, np.linspace(0.1, 3.9, 8)),
    # (the Bricard's drive stays in 0..1 rad: at -pi/6 it reaches a singular position)
    "bricard-hanging-chain": (bricard, np.linspace(0.05, 0.95, 8)),
}


@pytest.mark.parametrize("case", list(FD_CASES))
def test_time_derivatives_match_finite_differences(case):
    """Central differences with h = 5e-4 s of the solver's q and X against its
    analytic qd and V, and of qd and V against qdd and A.  Truncation error is
    about (2 pi f h)^2 / 6 < 1e-5 for the motions here and the rounding of the
    Newton solution (residual < 1e-11 x size) contributes < 1e-6; tolerance
    5e-5 relative to each column's largest magnitude."""
    factory, mid = FD_CASES[case]
    model = factory()
    h = 5e-4
    r = aerolink.simulate(model, interleaved(mid, h))
    q, qd, qdd, X, V, A = triples(r, mid)
    assert_derivative(q, qd, h, 5e-5, "qd")
    assert_derivative(qd, qdd, h, 5e-5, "qdd")
    assert_derivative(X, V, h, 5e-5, "V")
    assert_derivative(V, A, h, 5e-5, "A")
    assert_solved(r, model)


def test_seed_sweep_derivatives_match_finite_differences(seed):
    """Sweep derivatives are w.r.t. the driver value (deg): central differences with
    h = 0.01 deg of q and X against qd and V, of qd and V against qdd and A;
    tolerance 1e-5 relative per column."""
    mid = np.linspace(-30.0, 30.0, 9)
    h = 0.01
    r = aerolink.sweep(seed, "roll_input", interleaved(mid, h))
    q, qd, qdd, X, V, A = triples(r, mid)
    assert_derivative(q, qd, h, 1e-5, "dq/ds")
    assert_derivative(qd, qdd, h, 1e-5, "d2q/ds2")
    assert_derivative(X, V, h, 1e-5, "dX/ds")
    assert_derivative(V, A, h, 1e-5, "d2X/ds2")
    assert_solved(r, seed)


# ---------------------------------------------------------------------------------------------
# Assembly
# ---------------------------------------------------------------------------------------------


def test_rod_length_off_design_assembles():
    """A rod with an explicit length 0.262 m (design distance 0.26 m) assembles: the
    rod length is met (1e-10 m) and the slider follows the closed form with
    l = 0.262 from the first sample on (1e-10 m)."""
    model = slider_crank(rod_length=0.262)
    r = aerolink.simulate(model, np.linspace(0.0, 1.0, 11))
    theta = 1.2 * np.sin(2 * math.pi * 0.6 * r.values)
    np.testing.assert_allclose(r.point("sleeve")[:, 0], slider_x(theta, l=0.262), atol=1e-10)
    assert r.coordinate("slider")[0] == pytest.approx(0.002, abs=1e-10)
    np.testing.assert_allclose(np.linalg.norm(r.point("sleeve") - r.point("pin"), axis=-1), 0.262, atol=1e-10)
    assert_solved(r, model)


def _reported_miss(err):
    m = re.search(r"misses by ([0-9.eE+-]+)", str(err))
    assert m, str(err)
    return float(m.group(1))


@pytest.mark.parametrize("excess", [5.0, -5.0], ids=["too-long", "too-short"])
def test_impossible_rod_length_raises_assembly_error(excess):
    """The seed's CD rod set 5 mm longer than the farthest (or shorter than the
    nearest) reach of D from C: the RSSR closed form gives the reach
    sqrt(|c|^2 + |r_perp|^2 +/- sqrt(a^2 + b^2)).  AssemblyError names CD, .at is
    t = 0 and the reported miss is the 5 mm shortfall (2 % relative: the solver's
    best fit may spread some of it over other equations)."""
    lo, hi = rssr_reach(*SEED_JOINT["aileron_r"], SEED_AT["D"], SEED_AT["C"])
    data = copy.deepcopy(SEED_DATA)
    data["constraints"]["CD"]["length"] = float(hi + excess if excess > 0 else lo + excess)
    model = aerolink.model_from_dict(data)
    with pytest.raises(AssemblyError) as info:
        aerolink.simulate(model, [0.0, 0.1])
    err = info.value
    assert err.constraint == "CD"
    assert err.at == 0.0
    assert "CD" in str(err)
    assert _reported_miss(err) == pytest.approx(abs(excess), rel=0.02)


def test_impossible_coupler_rod_raises_assembly_error():
    """Four-bar whose coupler rod is 5 m: the crank pin at the design can reach the
    rocker tip at most |A - G| + 2.2 m away, so the shortfall is
    5 - |A - G| - 2.2 (computed here).  AssemblyError names the rod; miss within 2 %."""
    b = ModelBuilder("long coupler", units={"length": "m", "angle": "rad"})
    A, B = fb_joint_b(FB_THETA1_DESIGN, FB_BRANCH)
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_revolute("rocker", [*FB_G, 0], [0, 0, 1])
    b.add_point("A", "crank", [*A, 0])
    b.add_point("B", "rocker", [*B, 0])
    b.add_rod("coupler", "A", "B", length=5.0)
    b.add_driver("crank_drive", {"type": "constant", "value": 0.0}, coordinate="crank")
    model = b.build()
    shortfall = 5.0 - np.linalg.norm(A - FB_G) - FB_L3
    with pytest.raises(AssemblyError) as info:
        aerolink.simulate(model, [0.0, 1.0])
    assert info.value.constraint == "coupler"
    assert _reported_miss(info.value) == pytest.approx(shortfall, rel=0.02)


# ---------------------------------------------------------------------------------------------
# Bugs found (strict xfail: each passes once the bug is fixed)
# ---------------------------------------------------------------------------------------------


def test_driver_named_like_a_constraint():
    """A crank-rocker (coupler as rod 'coupler') whose crank driver is also called
    'coupler'.  The model validates, and the crank can turn a full revolution (it
    does with any other driver name).  Either the model must be rejected with a
    ModelError, or the sweep must complete."""
    b = ModelBuilder("name clash", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_revolute("rocker", [2, 0.5, 0], [0, 0, 1])
    b.add_point("A", "crank", [1, 0, 0])
    b.add_point("B", "rocker", [2, 2.7, 0])
    b.add_rod("coupler", "A", "B")
    b.add_driver("coupler", {"type": "sine", "amplitude": 1.0, "frequency": 1.0}, coordinate="crank")
    try:
        model = b.build()
    except ModelError:
        return
    r = aerolink.sweep(model, "coupler", np.linspace(0.0, 2 * math.pi, 73))
    assert r.coordinate("crank")[-1] == pytest.approx(2 * math.pi, abs=1e-9)


# ---------------------------------------------------------------------------------------------
# Requests the solver must refuse
# ---------------------------------------------------------------------------------------------


def test_bad_requests_raise_model_or_solve_errors(seed):
    """Times must be strictly increasing, a swept driver must exist, and the
    drivers must fix every freedom without conflicting with the linkage."""
    with pytest.raises(ModelError, match="increasing"):
        aerolink.simulate(seed, [0.0, 0.0, 1.0])
    with pytest.raises(ModelError, match="roll_input"):
        aerolink.sweep(seed, "no_such_driver", [0.0, 1.0])
    with pytest.raises(ModelError):
        aerolink.sweep(seed, "roll_input", [])
    free = copy.deepcopy(SEED_DATA)
    free["drivers"] = {}
    with pytest.raises(SolveError, match="free"):
        aerolink.simulate(aerolink.model_from_dict(free), [0.0, 1.0])
    both = copy.deepcopy(SEED_DATA)
    both["drivers"]["idler_too"] = {"coordinate": "idler", "motion": {"type": "constant", "value": 0.0}}
    with pytest.raises(SolveError, match="conflict"):
        aerolink.simulate(aerolink.model_from_dict(both), [0.0, 1.0])


# ---------------------------------------------------------------------------------------------
# The design position, checked once for every analysis
# ---------------------------------------------------------------------------------------------


def seed_with_cd(length):
    data = copy.deepcopy(SEED_DATA)
    data["constraints"]["CD"]["length"] = float(length)
    return aerolink.model_from_dict(data)


def test_rod_length_the_design_cannot_meet_is_named_when_compiled():
    """CD given 300 mm: its design distance |C - D| (from the file's points) is about 653 mm,
    and the farthest D comes to C by turning the aileron is the RSSR reach `lo` (closed form),
    so no position meets 300 mm: AssemblyError from compile, naming CD, its distance, its
    length, the difference, and the best miss lo - 300 (2 %: a least-squares fit)."""
    distance = float(np.linalg.norm(SEED_AT["C"] - SEED_AT["D"]))
    lo, _ = rssr_reach(*SEED_JOINT["aileron_r"], SEED_AT["D"], SEED_AT["C"])
    model = seed_with_cd(300.0)
    for method in ("auto", "newton"):
        with pytest.raises(AssemblyError) as info:
            aerolink.Kinematics(model, method)
        err = info.value
        assert err.constraint == "CD" and err.at == 0.0
        text = str(err)
        assert f"CD: distance {distance:.5g} mm, length 300 mm (off by {distance - 300:.5g} mm)" in text
        assert _reported_miss(err) == pytest.approx(lo - 300.0, rel=0.02)
    with pytest.raises(AssemblyError, match="CD"):
        aerolink.kinematics.design_check(model)
    from aerolink.dynamics import Dynamics
    from aerolink.statics import loads
    from aerolink.travel import travel

    for run in (lambda: travel(model), lambda: loads(model, "roll_input", [0.0]), lambda: Dynamics(model)):
        with pytest.raises(AssemblyError, match="design position does not satisfy CD"):
            run()


def test_design_check_passes_a_rod_that_can_be_assembled():
    """A CD 2 mm longer than its design distance assembles (the aileron turns a little,
    as rigging would set it); design_check is silent, and so is it for a model whose
    drivers leave a freedom (the check holds that coordinate at zero)."""
    distance = float(np.linalg.norm(SEED_AT["C"] - SEED_AT["D"]))
    model = seed_with_cd(distance + 2.0)
    aerolink.kinematics.design_check(model)
    r = aerolink.simulate(model, [0.0])
    assert np.linalg.norm(r.point("C")[0] - r.point("D")[0]) == pytest.approx(distance + 2.0, abs=1e-8)
    free = copy.deepcopy(SEED_DATA)
    free["drivers"] = {}
    free["constraints"]["CD"]["length"] = distance + 2.0
    aerolink.kinematics.design_check(aerolink.model_from_dict(free))
    free["constraints"]["CD"]["length"] = 300.0
    with pytest.raises(AssemblyError, match="CD"):
        aerolink.kinematics.design_check(aerolink.model_from_dict(free))


# ---------------------------------------------------------------------------------------------
# Numbers from Python callers
# ---------------------------------------------------------------------------------------------

NOT_REAL = {"text": "abc", "complex": 1 + 2j, "numpy-complex": np.complex128(0.5), "nan": float("nan"),
            "inf": math.inf, "bool": True, "complex-array": np.array([0.0, 0.5], dtype=complex),
            "mixed": [0.0, "x"]}


@pytest.mark.parametrize("bad", NOT_REAL.values(), ids=NOT_REAL.keys())
def test_numbers_that_are_not_real_are_model_errors(seed, bad):
    """A string, NaN, a boolean or a complex number (which a float conversion truncates
    silently) as a time, a driver value or a step time is a ModelError naming it."""
    kin = aerolink.Kinematics(seed)
    runs = {"times": [lambda: aerolink.simulate(seed, bad), lambda: kin.simulate(bad), lambda: next(kin.chunks(bad))],
            "values": [lambda: aerolink.sweep(seed, "roll_input", bad), lambda: kin.sweep("roll_input", bad),
                       lambda: next(kin.chunks(bad, "roll_input"))],
            "value": [lambda: kin.variants("roll_input", bad)]}
    if np.ndim(bad) == 0:
        runs["t"] = [lambda: kin.step(bad)]
    for where, calls in runs.items():
        for call in calls:
            with pytest.raises(ModelError) as info:
                call()
            assert info.value.location == where


def test_variant_geometry_must_be_real(seed):
    kin = aerolink.Kinematics(seed)
    for kw, where in (({"lengths": {"CD": 650 + 1j}}, "lengths.CD"), ({"points": {"C": ["a", 0, 0]}}, "points.C"),
                      ({"axes": {"stick": [1, 0, float("nan")]}}, "axes.stick")):
        with pytest.raises(ModelError) as info:
            kin.variants("roll_input", 0.0, **kw)
        assert info.value.location == where


def test_chunk_size_must_be_a_positive_whole_number(seed):
    kin = aerolink.Kinematics(seed)
    for size in (0, -3, 2.5, True):
        with pytest.raises(ModelError, match="size"):
            next(kin.chunks([0.0, 0.1], size=size))


def test_step_takes_real_numbers_as_floats(seed):
    """np.float32 and int times are real numbers: the stick follows its sine, 14.5 sin(pi t)."""
    kin = aerolink.Kinematics(seed)
    amp = SEED_DATA["drivers"]["roll_input"]["motion"]["amplitude"]
    for t in (np.float32(0.25), 1):
        s = kin.step(t)
        assert s.q[0] == pytest.approx(amp * math.sin(math.pi * float(t)), abs=1e-5)


# ---------------------------------------------------------------------------------------------
# Column names
# ---------------------------------------------------------------------------------------------


def test_two_entries_writing_one_column_is_a_model_error():
    """A coordinate 'b.y' and a point 'q:b' would both write 'q:b.y' (the coordinate,
    and the point's y position); the model's names cannot clash so, and this is the net."""
    with pytest.raises(ModelError) as info:
        aerolink.KinematicsResult.column_names("time", ("b.y",), ("q:b",))
    text = str(info.value)
    assert "coordinate b.y and point q:b" in text and "'q:b.y'" in text
    with pytest.raises(ModelError, match="coordinate stick"):
        aerolink.KinematicsResult.column_names("q:stick", ("stick",), ())
    names = aerolink.KinematicsResult.column_names("time", ("stick", "idler"), ("A",))
    assert len(names) == len(set(names)) == 1 + 3 * 2 + 9


@pytest.mark.parametrize("method", ["closed-form", "newton"])
def test_at_puts_every_driver_at_its_value(method):
    # the seed with an actuator in rod CD (a second driver): at() puts the stick at 10 deg
    # and CD 5 mm longer; the same configuration as a sweep of the stick with the
    # actuator's motion held at 5 (another schedule), and the rod closes at its new length
    data = yaml.safe_load(SEED.read_text())
    data["drivers"]["trim"] = {"constraint": "CD", "motion": {"type": "constant", "value": 0}}
    kin = aerolink.Kinematics(aerolink.model_from_dict(data), method=method)
    res = kin.at({"roll_input": 10.0, "trim": 5.0})
    assert len(res) == 1 and res.coordinate("stick")[0] == pytest.approx(10.0, abs=1e-12)
    design = np.linalg.norm(np.subtract(data["points"]["C"]["at"], data["points"]["D"]["at"]))
    assert np.linalg.norm(res.point("C")[0] - res.point("D")[0]) == pytest.approx(design + 5.0, abs=1e-9)
    data["drivers"]["trim"]["motion"]["value"] = 5.0
    other = aerolink.Kinematics(aerolink.model_from_dict(data), method=method).sweep("roll_input", [10.0])
    np.testing.assert_allclose(res.q, other.q, atol=1e-9)
    np.testing.assert_allclose(res.X, other.X, atol=1e-7)
    # a line through the loop's dead centre is refused, not jumped: both routes locate it
    with pytest.raises(ToggleError, match=r"CD: .* trim = 89\.70\d* mm"):
        kin.at({"trim": 400.0})
    with pytest.raises(ModelError, match="drivers.trim"):
        kin.at({"trim": float("nan")})
