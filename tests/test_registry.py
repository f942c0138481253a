"""Every joint and closure kind through every route.

EXAMPLES holds one model per registered kind; a kind added to a registry
without an example here fails `test_every_kind_has_an_example`, and each example
runs through check, kinematics (closed form where it applies, and Newton),
statics, inverse dynamics, forward dynamics (compiled where it applies, and
general), modes, equations, the report, the travel summary, the pilot-force case
and a tiny study with a loads response.  Where two routes compute the same
thing they must agree: closed form and Newton to 1e-9, statics and inverse
dynamics at rest to 1e-9 (relative), compiled and general forward dynamics to
1e-10 (at rtol 1e-12); the travel's ends and transmission angles equal a Newton
sweep's, the pilot case's lock equals the statics' effort less the grip force's
virtual work (a Newton sweep's grip velocity), and the study's effort equals
`loads` of each sample built as a model of its own, to 1e-9.

ROUTES names the kinematics method and forward-dynamics route each kind takes, so
that a kind that loses its closed form or compiled route fails here instead of
falling back unseen; REFUSED names each route a kind cannot take and the one-line
error it is refused with.
"""
import copy

import numpy as np
import pytest

import aerolink as al
from aerolink.constraints import KINDS as CLOSURES
from aerolink.dynamics import Dynamics, inverse
from aerolink.equations import equations
from aerolink.errors import ModelError, SolveError
from aerolink.joints import KINDS as JOINTS
from aerolink.report import report_html
from aerolink.statics import loads, pilot_case
from aerolink.study import StudyFile, run_study
from aerolink.travel import SAMPLES, SEARCH_ANGLE, SEARCH_LENGTH, travel


def _body(joint, com, mass=2.0, inertia=(3e3, 4e3, 5e3, 100.0, -50.0, 20.0)):
    return {"joint": joint, "mass": mass, "com": com, "inertia": list(inertia)}


def _held(coordinate, value):
    return {"coordinate": coordinate, "motion": {"type": "constant", "value": value}}


G = {"units": {"length": "mm", "angle": "deg"}, "gravity": [0.0, -3000.0, -9810.0]}


def _tree(kind, joint, values):
    body = _body(joint | {"parent": "ground"}, [80.0, 30.0, -40.0])
    names = JOINTS[kind].coordinates("b")
    return G | {"bodies": {"b": body}, "points": {"P": {"body": "b", "at": [80.0, 30.0, -40.0]}},
                "drivers": {f"d{k}": _held(c, v) for k, (c, v) in enumerate(zip(names, values))}}


def _two_shafts(closure, second=None, points=None):
    """A crank on a revolute and a second body, closed by `closure` (between points C1, C2)."""
    d = G | {
        "bodies": {"crank": _body({"type": "revolute", "parent": "ground", "origin": [0, 0, 0], "axis": [1, 0, 0]},
                                  [0.0, 20.0, 30.0]),
                   "follower": _body(second, [60.0, 40.0, 0.0])},
        "points": points,
        "constraints": {"k": closure},
        "drivers": {"d0": _held("crank", 12.0)},
    }
    return d


_LINE = {"C1": {"body": "ground", "at": [100.0, 0.0, 0.0]}, "C2": {"body": "follower", "at": [130.0, 0.0, 0.0]},
         "A": {"body": "crank", "at": [0.0, 40.0, 0.0]}, "B": {"body": "follower", "at": [100.0, 50.0, 0.0]}}


def _guided(kind):
    """A crank and a rod pushing a slider on a planar joint, which the closure guides along x."""
    d = _two_shafts({"type": kind, "between": ["C1", "C2"], "axis": [1, 0, 0]},
                    {"type": "planar", "parent": "ground", "origin": [100.0, 50.0, 0.0], "normal": [0, 0, 1]}, _LINE)
    d["bodies"]["crank"]["joint"]["axis"] = [0, 0, 1]
    d["constraints"]["rod"] = {"type": "rod", "between": ["A", "B"]}
    return d


EXAMPLES = {
    ("joint", "revolute"): _tree("revolute", {"type": "revolute", "origin": [0, 0, 0], "axis": [0.2, 1, 0.1]}, [20.0]),
    ("joint", "prismatic"): _tree("prismatic", {"type": "prismatic", "axis": [1, 0, 1]}, [15.0]),
    ("joint", "fixed"): _tree("fixed", {"type": "fixed"}, []) | {"drivers": {}},
    ("joint", "universal"): _tree("universal", {"type": "universal", "origin": [0, 0, 0],
                                                "axes": [[0, 0, 1], [1, 0, 0]]}, [20.0, -30.0]),
    ("joint", "cylindrical"): _tree("cylindrical", {"type": "cylindrical", "origin": [0, 0, 0], "axis": [0.3, 0, 1]},
                                    [10.0, 25.0]),
    ("joint", "planar"): _tree("planar", {"type": "planar", "origin": [0, 0, 0], "normal": [0, 1, 1]}, [5.0, -8.0, 40.0]),
    ("joint", "spherical"): _tree("spherical", {"type": "spherical", "origin": [0, 0, 0], "sequence": "yzx"},
                                  [10.0, -20.0, 30.0]),
    ("joint", "free"): _tree("free", {"type": "free", "origin": [10, 0, 0]}, [5.0, -3.0, 2.0, 10.0, 20.0, -15.0]),
    ("closure", "rod"): _two_shafts({"type": "rod", "between": ["C1", "C2"]},
                                    {"type": "revolute", "parent": "ground", "origin": [0, 100, 0], "axis": [1, 0, 0]},
                                    {"C1": {"body": "crank", "at": [0, 0, 40]}, "C2": {"body": "follower", "at": [0, 100, 45]}}),
    ("closure", "spherical"): _two_shafts(     # RSSR with a link on a universal joint at the crank pin
        {"type": "spherical", "between": ["C1", "C2"]},
        {"type": "universal", "parent": "crank", "origin": [0, 0, 40], "axes": [[1, 0, 0], [0, 0, 1]]},
        {"C1": {"body": "rocker", "at": [0, 100, 45]}, "C2": {"body": "follower", "at": [0, 100, 45]}})
    | {"bodies": {"crank": _body({"type": "revolute", "parent": "ground", "origin": [0, 0, 0], "axis": [1, 0, 0]},
                                 [0.0, 20.0, 30.0]),
                  "follower": _body({"type": "universal", "parent": "crank", "origin": [0, 0, 40],
                                     "axes": [[1, 0, 0], [0, 0, 1]]}, [0.0, 50.0, 42.0]),
                  "rocker": _body({"type": "revolute", "parent": "ground", "origin": [0, 100, 0], "axis": [1, 0, 0]},
                                  [0.0, 100.0, 20.0])}},
    ("closure", "revolute"): _two_shafts(
        {"type": "revolute", "between": ["C1", "C2"], "axis": [1, 0, 0]},
        {"type": "cylindrical", "parent": "ground", "origin": [0, 0, 0], "axis": [1, 0, 0]},
        {"C1": {"body": "crank", "at": [30, 20, 0]}, "C2": {"body": "follower", "at": [30, 20, 0]}}),
    ("closure", "universal"): _two_shafts(
        {"type": "universal", "between": ["C1", "C2"], "axes": [[0, 0, 1], [-0.5, np.sqrt(0.75), 0]]},
        {"type": "revolute", "parent": "ground", "origin": [0, 0, 0], "axis": [np.sqrt(0.75), 0.5, 0]},
        {"C1": {"body": "crank", "at": [0, 0, 0]}, "C2": {"body": "follower", "at": [0, 0, 0]},
         "E": {"body": "follower", "at": [100, 50, 20]}}),
    ("closure", "cylindrical"): _guided("cylindrical"),
    ("closure", "translational"): _guided("translational"),
    ("closure", "coupler"): _two_shafts(
        {"type": "coupler", "between": ["crank", "follower"], "ratio": -0.6},
        {"type": "revolute", "parent": "ground", "origin": [0, 0, 80], "axis": [1, 0, 0]},
        {"E": {"body": "follower", "at": [0, 60, 80]}}),
}


_FAST = ("closed-form", "compiled")
_GENERAL = ("newton", "general")
ROUTES = {key: _FAST for key in EXAMPLES} | {
    ("closure", kind): _GENERAL for kind in ("spherical", "revolute", "cylindrical", "translational")}
"""(Kinematics(model).method, Dynamics(model).route) of each kind's example."""

_NEWTON_STUDY = "studies need the closed-form path, and this linkage is solved by Newton"
REFUSED = {
    (("joint", "fixed"), "travel"): "driver: the model has 0 drivers; name one",
    (("joint", "fixed"), "pilot"): "lock: body 'b' has a fixed joint, which has no coordinate",
    (("joint", "fixed"), "study"): "travel.driver: unknown driver 'd0' (the model has none)",
} | {(key, "study"): _NEWTON_STUDY for key, route in ROUTES.items() if route == _GENERAL}
"""(kind, route): the one-line ModelError the route refuses the kind's example with."""


def _refused(key, route, call):
    """None where `route` takes the example (then `call()`'s result), else assert the
    refusal is REFUSED's one-line error."""
    if (key, route) not in REFUSED:
        return call()
    with pytest.raises(ModelError) as e:
        call()
    assert str(e.value) == REFUSED[key, route] and "\n" not in str(e.value), (key, route, str(e.value))
    return None


def test_every_kind_has_an_example():
    assert set(EXAMPLES) == {("joint", k) for k in JOINTS} | {("closure", k) for k in CLOSURES}
    assert set(ROUTES) == set(EXAMPLES) and {route for _, route in REFUSED} <= {"travel", "pilot", "study"}
    for (section, kind), d in EXAMPLES.items():
        m = al.model_from_dict(d)
        used = ({b.joint.type for b in m.bodies.values()} if section == "joint"
                else {c.type for c in m.constraints.values()})
        assert kind in used


@pytest.fixture(scope="module", params=sorted(EXAMPLES), ids=lambda k: f"{k[0]}-{k[1]}")
def example(request):
    return request.param, al.model_from_dict(copy.deepcopy(EXAMPLES[request.param]))


def test_check_counts_the_kind(example):
    (section, kind), model = example
    st = al.check(model)
    registry = JOINTS if section == "joint" else CLOSURES
    assert any(r["type"] == registry[kind].symbol and r["equations"] == registry[kind].equations for r in st.table)
    assert st.dof_with_drivers == (st.mobility - len(model.drivers)) and st.dof_with_drivers >= 0


def test_kinematics_closed_form_and_newton_agree(example):
    key, model = example
    t = np.array([0.0, 0.5])
    auto, newton = al.Kinematics(model), al.Kinematics(model, "newton")
    assert auto.method == ROUTES[key][0], (key, auto.method)
    a, n = auto.simulate(t), newton.simulate(t)
    assert np.max(np.abs(a.X - n.X), initial=0.0) < 1e-9 * model.size()
    assert np.max(a.residual) < 1e-9 * model.size()


def test_statics_and_inverse_dynamics_agree_at_rest(example):
    _, model = example
    if not model.drivers:
        pytest.skip("nothing to drive: a fixed body carries no effort")
    first = next(iter(model.drivers))
    value = model.drivers[first].motion.value
    st = loads(model, first, np.array([value]))
    inv = inverse(model, np.array([0.0, 0.1]))
    for name in model.drivers:
        np.testing.assert_allclose(inv.effort[name], st.effort[name][0], rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(st.effort[name])) + 1e-12)


def test_forward_dynamics_routes_agree(example):
    key, model = example
    assert Dynamics(model).route == ROUTES[key][1], (key, Dynamics(model).route)
    if not model.drivers:
        pytest.skip("nothing moves")
    t = np.linspace(0.0, 0.2, 5)
    general = Dynamics(model, route="general")
    g = general.run(t, rtol=1e-12)
    e0 = g.kinetic[0] + g.potential[0]
    assert np.max(np.abs(g.kinetic + g.potential - e0)) < 1e-8 * max(1.0, abs(e0), np.max(g.kinetic))
    auto = Dynamics(model)
    if ROUTES[key][1] == "compiled":
        c = auto.run(t, rtol=1e-12)
        assert np.max(np.abs(c.kinematics.X - g.kinematics.X)) < 1e-10 * model.size()


def test_modes_equations_and_report(example):
    (section, kind), model = example
    if model.drivers:
        m = Dynamics(model).modes()
        assert np.all(np.isfinite(m.frequencies))
    text = equations(model).text()
    assert "Rotation matrices" in text
    html = report_html(model, t_end=0.1, dt=0.05)
    assert f"<td>{(JOINTS if section == 'joint' else CLOSURES)[kind].symbol}</td>" in html


def _driver(model):
    return next(iter(model.drivers), "d0")


def test_travel_ends_and_transmission_equal_a_newton_sweep(example):
    """Each end of the travel solves by Newton from 0; an end at the search range lies at
    +-90 deg (0.25 model sizes for a length), a dead centre's end lies within one of the
    travel's steps before where a Newton sweep out to the search range stops; a rod's
    smallest transmission angle is asin |rod . pin velocity| of the Newton sweep."""
    key, model = example
    d = _driver(model)
    tr = _refused(key, "travel", lambda: travel(model, d if model.drivers else None))
    if tr is None:
        return
    newton = al.Kinematics(model, "newton")
    reach = SEARCH_ANGLE if model.driver_is_angle(d) else SEARCH_LENGTH * model.size()
    for side, sign in (("negative", -1.0), ("positive", 1.0)):
        v, stop = tr.ends[side]["value"], tr.ends[side]["stop"]
        assert sign * v > 0
        r = newton.sweep(d, [0.0, v])
        assert r.residual.max() < 1e-9 * model.size()
        if stop == "search range":
            assert v == pytest.approx(sign * reach, rel=1e-12)
        else:
            assert stop.startswith("dead centre of "), (key, side, stop)
            with pytest.raises(SolveError) as e:
                newton.sweep(d, sign * np.linspace(0.0, reach, SAMPLES))
            assert 0.0 < sign * (e.value.at - v) <= reach / (SAMPLES - 1) + 1e-9, (key, side, v, e.value.at)
    values = np.r_[np.linspace(tr.ends["negative"]["value"], 0.0, SAMPLES)[:-1],
                   np.linspace(0.0, tr.ends["positive"]["value"], SAMPLES)]
    if key == ("closure", "rod"):          # the pin C2 on the follower, which the rod turns
        r = newton.sweep(d, values)
        pin, other = r.point_names.index("C2"), r.point_names.index("C1")
        rod, v = r.X[:, pin] - r.X[:, other], r.V[:, pin]
        mu = np.degrees(np.arcsin(np.abs(np.einsum("ni,ni->n", rod, v))
                                  / (np.linalg.norm(rod, axis=1) * np.linalg.norm(v, axis=1))))
        assert set(tr.rods) == {"k"}
        assert abs(tr.rods["k"]["transmission_min"] - mu.min()) < 1e-9
        assert tr.rods["k"]["transmission_min_at"] == values[np.argmin(mu)]
    else:
        assert tr.rods == {}


def test_pilot_case_is_the_statics_less_the_grip_forces_virtual_work(example):
    """The grip force F along the grip's motion, reacted at the driven coordinate: the lock
    holds the statics' effort (gravity) less F |dp/d(input)|, the input in rad for an angle,
    dp/d(input) from a Newton sweep."""
    key, model = example
    d = _driver(model)
    grip = "P" if key[0] == "joint" else ("E" if "E" in model.points else "C2")
    lock = model.drivers[d].coordinate if model.drivers else "b"
    values, force = np.array([0.0, 5.0]), 10.0
    pc = _refused(key, "pilot", lambda: pilot_case(model, d, values, grip, force, lock))
    if pc is None:
        return
    r = al.Kinematics(model, "newton").sweep(d, values)
    per_unit = np.radians(1.0) if model.driver_is_angle(d) else 1.0
    work = force * np.linalg.norm(r.V[:, r.point_names.index(grip)], axis=1) / per_unit
    expected = loads(model, d, values).effort[d] - work
    assert np.max(np.abs(pc.lock - expected)) <= 1e-9 * np.max(np.abs(expected)), (key, pc.lock, expected)


def _sprung(key):
    """The example with a spring from a point S on the driven body to the ground (the study
    varies S, so that the effort depends on it)."""
    d = copy.deepcopy(EXAMPLES[key])
    d["points"] = dict(d["points"] or {}) | {"S": {"body": "b" if key[0] == "joint" else "crank", "at": [30.0, 60.0, 20.0]},
                                             "anchor": {"body": "ground", "at": [0.0, 120.0, 80.0]}}
    d["elements"] = {"s": {"type": "spring", "between": ["S", "anchor"], "stiffness": 2.0, "free_length": 50.0}}
    return d


def test_study_effort_equals_loads_of_each_sample(example):
    """A tiny study (3 samples of the point S, 2 travel steps) of effort:<driver>: each
    sample's effort equals aerolink.statics.loads of that sample built as a model of its own."""
    key, _ = example
    base = _sprung(key)
    model = al.model_from_dict(copy.deepcopy(base))
    d = _driver(model)
    study = StudyFile.model_validate({"samples": 3, "seed": 1, "travel": {"driver": d, "from": 0.0, "to": 5.0, "steps": 2},
                                      "parameters": {"points.S.at": {"tolerance": 3.0}}, "responses": [f"effort:{d}@5"]})
    res = _refused(key, "study", lambda: run_study(model, study))
    if res is None:
        return
    t = res.table
    assert not t["failed"].any()
    got = t[f"effort:{d}@5"]
    for i in range(3):
        sample = copy.deepcopy(base)
        sample["points"]["S"]["at"] = (np.asarray(base["points"]["S"]["at"]) + [t[f"points.S.at.{a}"][i] for a in "xyz"]).tolist()
        ref = loads(al.model_from_dict(sample), d, np.array([0.0, 5.0])).effort[d][1]
        assert abs(got[i] - ref) <= 1e-9 * max(1.0, abs(ref)), (key, i, got[i], ref)
    assert np.ptp(got) > 0            # the samples differ: S matters
