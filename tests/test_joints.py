"""The tree-joint kinds of aerolink.joints against closed forms.

- Cardan (Hooke) joint as a tree joint: shaft 1 turns about x, shaft 2 hangs on
  it by a universal joint and turns in a bearing (a revolute closure) about an
  axis at beta to x.  With the input yoke's cross arm normal to the plane of the
  shafts at the design position, tan(phi2) = tan(phi1) cos(beta) and
  omega2/omega1 = cos(beta) / (1 - sin^2(beta) sin^2(phi1)) (e.g. Shigley,
  Theory of Machines and Mechanisms, the Hooke joint).
- Cylindrical and planar joints: the body's points follow
  X = o + sum s_k e_k + R(n, theta) (x - o), and their velocities and
  accelerations are its time derivatives, written out here by hand.
- Every kind: its coordinates, Table 1 symbol and equation count, and bad input;
  its capabilities (hinge, slide, friction law, varied axis, angle coordinates)
  against its screws, so the two cannot drift apart.
"""
import numpy as np
import pytest

import aerolink as al
from aerolink.errors import ModelError
from aerolink.joints import FIXED, KINDS, PRISMATIC, REVOLUTE
from aerolink.rotations import rotation


def _cardan(beta_deg: float, amplitude: float = 80.0):
    b = np.radians(beta_deg)
    s2 = [np.cos(b), np.sin(b), 0.0]
    a2 = [-np.sin(b), np.cos(b), 0.0]         # z x s2: the output arm, in the plane of the shafts
    return al.model_from_dict({
        "units": {"length": "mm", "angle": "deg"},
        "bodies": {
            "shaft1": {"joint": {"type": "revolute", "parent": "ground", "origin": [0, 0, 0], "axis": [1, 0, 0]}},
            "shaft2": {"joint": {"type": "universal", "parent": "shaft1", "origin": [0, 0, 0],
                                 "axes": [[0, 0, 1], a2]}},
        },
        "points": {"B2": {"body": "shaft2", "at": [100 * s2[0], 100 * s2[1], 0]},
                   "B0": {"body": "ground", "at": [100 * s2[0], 100 * s2[1], 0]}},
        "constraints": {"bearing": {"type": "revolute", "between": ["B2", "B0"], "axis": s2}},
        "drivers": {"input": {"coordinate": "shaft1", "motion": {"type": "sine", "amplitude": amplitude,
                                                                 "frequency": 0.5}}},
    })


def _output_angle(res, model, beta_deg):
    """phi2 of shaft 2 about its axis from the computed rotations, rad (N,)."""
    b = np.radians(beta_deg)
    s2 = np.array([np.cos(b), np.sin(b), 0.0])
    a2 = np.array([-np.sin(b), np.cos(b), 0.0])
    kin = al.Kinematics(model)
    cm = kin.cm
    q = np.where(cm.is_angle, np.radians(res.q), res.q)
    R, _, _ = cm.frames(q)
    r = R[:, cm.body_names.index("shaft2")] @ a2
    return np.arctan2(r @ np.array([0.0, 0.0, 1.0]), r @ a2), s2


@pytest.mark.parametrize("beta", [20.0, 35.0])
def test_cardan_tree_joint_angle_and_speed_ratio(beta):
    model = _cardan(beta)
    t = np.linspace(0.0, 0.9, 37)                  # phi1 up to 80 deg
    res = al.simulate(model, t)
    phi1 = np.radians(res.coordinate("shaft1"))
    phi2, s2 = _output_angle(res, model, beta)
    cb = np.cos(np.radians(beta))
    assert np.max(np.abs(np.degrees(phi2 - np.arctan(np.tan(phi1) * cb)))) < 1e-9
    # output speed about s2 from the body's angular velocity: the two coordinates' rates along their axes
    kin = al.Kinematics(model)
    cm = kin.cm
    q = np.radians(res.q)
    qd = np.radians(res.qd)
    _, _, S = cm.frames(q)
    V, _ = cm.twists(S, qd)
    w2 = V[:, cm.body_names.index("shaft2"), :3] @ s2
    w1 = qd[:, res.coordinates.index("shaft1")]
    moving = np.abs(w1) > 1e-3
    ratio = w2[moving] / w1[moving]
    sb2 = np.sin(np.radians(beta)) ** 2
    assert np.max(np.abs(ratio - cb / (1 - sb2 * np.sin(phi1[moving]) ** 2))) < 1e-9


def test_cardan_coordinates_are_named_after_the_body_and_the_table_counts_four():
    model = _cardan(30.0)
    assert model.coordinates() == ("shaft1", "shaft2.turn1", "shaft2.turn2")
    st = al.check(model)
    row = next(r for r in st.table if r["name"] == "shaft2")
    assert (row["type"], row["equations"]) == ("U", 4)
    # 2 moving bodies: 12 - (5 + 4 + 5 bearing) = -2 by Grubler; 3 coordinates, the bearing's
    # point coincidence is redundant with the universal joint's centre (3 equations), so M = 1
    assert st.gruebler == 12 - 14
    assert st.mobility == 1 and len(st.redundant) == 3


def _moved_point(o, e, s, n, theta, x):
    """o + sum s_k e_k + R(n, theta)(x - o) and its first two time derivatives
    for s, theta given as (value, rate, acceleration)."""
    R = rotation(n, np.array([theta[0]]))[0]
    K = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    r = R @ (np.asarray(x) - o)
    X = o + sum(sk[0] * ek for sk, ek in zip(s, e)) + r
    V = sum(sk[1] * ek for sk, ek in zip(s, e)) + theta[1] * K @ r
    A = sum(sk[2] * ek for sk, ek in zip(s, e)) + theta[2] * K @ r + theta[1] ** 2 * K @ K @ r
    return X, V, A


def _law(amplitude, frequency, t):
    w = 2 * np.pi * frequency
    return amplitude * np.sin(w * t), amplitude * w * np.cos(w * t), -amplitude * w * w * np.sin(w * t)


def test_cylindrical_joint_on_an_inclined_axis_follows_the_closed_form():
    u = np.array([1.0, 2.0, 2.0]) / 3.0
    o = np.array([10.0, -5.0, 3.0])
    x = np.array([60.0, 20.0, -15.0])
    model = al.model_from_dict({
        "units": {"length": "mm", "angle": "rad"},
        "bodies": {"col": {"joint": {"type": "cylindrical", "parent": "ground", "origin": o.tolist(),
                                     "axis": (3 * u).tolist()}}},
        "points": {"P": {"body": "col", "at": x.tolist()}},
        "drivers": {"slide": {"coordinate": "col.slide", "motion": {"type": "sine", "amplitude": 40, "frequency": 0.7}},
                    "turn": {"coordinate": "col.turn", "motion": {"type": "sine", "amplitude": 1.2, "frequency": 0.3}}},
    })
    assert model.coordinates() == ("col.slide", "col.turn")
    t = np.linspace(0, 2, 9)
    res = al.simulate(model, t)
    for i, ti in enumerate(t):
        X, V, A = _moved_point(o, [u], [_law(40, 0.7, ti)], u, _law(1.2, 0.3, ti), x)
        np.testing.assert_allclose(res.X[i, 0], X, rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.V[i, 0], V, rtol=0, atol=1e-8)
        np.testing.assert_allclose(res.A[i, 0], A, rtol=0, atol=1e-7)
    assert list(res.to_pandas().columns[:3]) == ["time", "q:col.slide", "q:col.turn"]


def test_planar_joint_follows_the_closed_form():
    n = np.array([0.0, 0.6, 0.8])
    e1 = np.array([1.0, 0.0, 0.0])
    e2 = np.cross(n, e1)
    o = np.array([0.0, 1.0, 2.0])
    x = np.array([0.3, -0.2, 0.5])
    laws = {"slide1": (0.4, 0.5), "slide2": (-0.3, 0.8), "turn": (2.0, 0.25)}
    model = al.model_from_dict({
        "units": {"length": "m", "angle": "rad"},
        "bodies": {"puck": {"joint": {"type": "planar", "parent": "ground", "origin": o.tolist(), "normal": n.tolist(),
                                      "axis": e1.tolist()}}},
        "points": {"P": {"body": "puck", "at": x.tolist()}},
        "drivers": {k: {"coordinate": f"puck.{k}", "motion": {"type": "sine", "amplitude": a, "frequency": f}}
                    for k, (a, f) in laws.items()},
    })
    t = np.linspace(0, 3, 7)
    res = al.simulate(model, t)
    for i, ti in enumerate(t):
        s = [_law(*laws["slide1"], ti), _law(*laws["slide2"], ti)]
        X, V, A = _moved_point(o, [e1, e2], s, n, _law(*laws["turn"], ti), x)
        np.testing.assert_allclose(res.X[i, 0], X, rtol=0, atol=1e-12)
        np.testing.assert_allclose(res.V[i, 0], V, rtol=0, atol=1e-11)
        np.testing.assert_allclose(res.A[i, 0], A, rtol=0, atol=1e-10)
    row = al.check(model).table[0]
    assert (row["type"], row["equations"]) == ("E", 3)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_names_its_coordinates_and_counts_its_freedoms(kind):
    k = KINDS[kind]
    assert len(k.names) == len(k.angle) == 6 - k.equations
    assert len(set(k.names)) == len(k.names)
    assert k.coordinates("b") == (("b",) if k.names == ("",) else tuple(f"b.{n}" for n in k.names))


# one joint of each kind, off the global axes and origin (a kind added without one fails here)
_SAMPLES = {
    "revolute": {"origin": [10, -20, 5], "axis": [0.2, 1, 0.1]},
    "prismatic": {"origin": [3, 4, 5], "axis": [1, 0, 1]},
    "fixed": {},
    "universal": {"origin": [1, 2, 3], "axes": [[0, 0, 1], [1, 1, 0]]},
    "cylindrical": {"origin": [1, 2, 3], "axis": [0.3, 0, 1]},
    "planar": {"origin": [1, 2, 3], "normal": [0, 1, 1]},
    "spherical": {"origin": [1, 2, 3], "sequence": "yzx"},
    "free": {"origin": [10, 0, 0]},
}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_states_its_capabilities_as_its_screws_do(kind):
    """hinge, slide, friction_law and varies_axis (what statics, friction, members, cables,
    study and the model check read instead of the joint's type) follow from the screws."""
    k = KINDS[kind]
    assert set(_SAMPLES) == set(KINDS)
    assert isinstance(k.hinge, bool) and isinstance(k.slide, bool) and isinstance(k.varies_axis, bool)
    assert k.friction_law in ("pin", "slide", None)
    j = k.schema.model_validate({"type": kind, "parent": "ground"} | _SAMPLES[kind])
    s = [x for x in k.screws(j, "b") if x.code != FIXED]
    assert [x.code == REVOLUTE for x in s] == list(k.angle)       # an angle coordinate is a turn
    one = s[0] if len(s) == 1 else None
    assert k.hinge == (one is not None and one.code == REVOLUTE)
    assert k.slide == (one is not None and one.code == PRISMATIC)
    assert not (k.hinge and k.slide)
    if k.hinge or k.slide:                  # the axis (and a hinge's origin) the analyses read off the joint
        np.testing.assert_allclose(one.axis, np.asarray(j.axis) / np.linalg.norm(j.axis), rtol=0, atol=1e-15)
        if k.hinge:
            np.testing.assert_allclose(one.origin, j.origin, rtol=0, atol=0)
    assert k.friction_law == ("pin" if k.hinge else "slide" if k.slide else None)
    assert ("friction" in k.schema.model_fields) == (k.friction_law is not None)
    assert k.varies_axis == ("axis" in k.schema.model_fields and one is not None)


def test_bad_joints_are_named():
    base = {"bodies": {"s": {"joint": {"type": "universal", "parent": "ground", "origin": [0, 0, 0],
                                       "axes": [[1, 0, 0], [1, 1, 0]]}}}}
    with pytest.raises(ModelError, match=r"bodies\.s\.joint.*perpendicular.*45 deg"):
        al.model_from_dict(base)
    base["bodies"]["s"]["joint"]["axes"] = [[1, 0, 0]]
    with pytest.raises(ModelError, match=r"bodies\.s\.joint\.axes: must be two axes"):
        al.model_from_dict(base)
    base["bodies"]["s"]["joint"]["axes"] = [[1, 0, 0], [0, 1, 0]]
    base["drivers"] = {"d": {"coordinate": "s", "motion": {"type": "constant", "value": 0}}}
    with pytest.raises(ModelError, match=r"drivers\.d\.coordinate: body 's' has a universal joint, whose "
                                         r"coordinates are s\.turn1, s\.turn2"):
        al.model_from_dict(base)
    base["drivers"]["d"]["coordinate"] = "s.turn3"
    with pytest.raises(ModelError, match=r"drivers\.d\.coordinate: unknown coordinate 's\.turn3'"):
        al.model_from_dict(base)
    with pytest.raises(ModelError, match=r"^bodies\.s\.joint\.max: unknown key for a universal joint: stops \(min, "
                                         r"max, restitution\) belong to revolute and prismatic joints$"):
        al.model_from_dict({"bodies": {"s": {"joint": base["bodies"]["s"]["joint"] | {"max": 10}}}})
    with pytest.raises(ModelError, match=r"bodies\.p\.joint\.axis: must lie in the plane"):
        al.model_from_dict({"bodies": {"p": {"joint": {"type": "planar", "parent": "ground", "origin": [0, 0, 0],
                                                       "normal": [0, 0, 1], "axis": [0, 1, 1]}}}})


def test_cylindrical_joint_dynamics_on_an_inclined_axis():
    """A body with its centre of mass on an inclined cylindrical axis, under gravity: it slides
    with s'' = g . u and turns at a constant rate (gravity acts through the axis, and the
    slide and the turn move no mass together): s = v0 t + (g . u) t^2 / 2, theta = w0 t."""
    from aerolink.dynamics import Dynamics

    u = np.array([2.0, -1.0, 2.0]) / 3.0
    g = np.array([0.0, 0.0, -9810.0])
    o = np.array([10.0, 20.0, 30.0])
    model = al.model_from_dict({
        "units": {"length": "mm", "angle": "rad"}, "gravity": g.tolist(),
        "bodies": {"col": {"joint": {"type": "cylindrical", "parent": "ground", "origin": o.tolist(),
                                     "axis": (3 * u).tolist()},
                           "mass": 1.5, "com": (o + 50 * u).tolist(), "inertia": [900, 1200, 700, 50, -30, 80]}},
        "points": {"C": {"body": "col", "at": (o + 50 * u).tolist()}},
        "initial": {"col.slide": {"qd": 300.0}, "col.turn": {"qd": 4.0}},
    })
    t = np.linspace(0, 0.5, 11)
    for route in ("auto", "general"):
        r = Dynamics(model, route=route).run(t, rtol=1e-11)
        s = 300.0 * t + 0.5 * (g @ u) * t ** 2
        np.testing.assert_allclose(r.kinematics.coordinate("col.slide"), s, rtol=0, atol=1e-7)
        np.testing.assert_allclose(r.kinematics.coordinate("col.turn"), 4.0 * t, rtol=0, atol=1e-9)
        np.testing.assert_allclose(r.kinematics.point("C"), o + 50 * u + s[:, None] * u, rtol=0, atol=1e-7)


def test_the_axis_of_a_joint_of_several_coordinates_cannot_vary_alone():
    """Its screws share the axis, so varying one of them would break the joint: refused by name."""
    from aerolink.study import StudyFile, run_study

    model = al.model_from_dict({
        "units": {"length": "mm", "angle": "deg"},
        "bodies": {"col": {"joint": {"type": "cylindrical", "parent": "ground", "origin": [0, 0, 0],
                                     "axis": [0, 0, 1]}}},
        "points": {"P": {"body": "col", "at": [50, 0, 0]}},
        "drivers": {"s": {"coordinate": "col.slide", "motion": {"type": "constant", "value": 0}},
                    "t": {"coordinate": "col.turn", "motion": {"type": "sine", "amplitude": 30, "frequency": 1}}},
    })
    kin = al.Kinematics(model)
    assert kin.method == "closed-form"
    with pytest.raises(ModelError, match=r"^axes\.col: 'col' is on a cylindrical joint; only the axes"):
        kin.variants("t", 10.0, axes={"col": [0, 0.1, 1]})
    with pytest.raises(ModelError, match=r"unknown name 'col\.slide'"):
        kin.variants("t", 10.0, origins={"col.slide": [0, 0, 1]})
    study = StudyFile.model_validate({"samples": 4, "travel": {"driver": "t", "from": -10, "to": 10, "steps": 3},
                                      "parameters": {"bodies.col.joint.axis": {"tolerance": 0.2}},
                                      "responses": ["q:col.turn@10"]})
    with pytest.raises(ModelError, match=r"^parameters\.bodies\.col\.joint\.axis: not a toleranceable quantity .* of a "
                                         r"revolute or prismatic joint\)$"):
        run_study(model, study)
