"""The model: building it in code and from a file, immutability, and validation.

Every mistake in a model ("bad input names the place") must raise
``aerolink.ModelError`` whose ``.location`` is the dotted path of the offending
entry.  Expected locations and values come from the README and from the
seed file ``examples/aileron.yaml`` (the paper's Table 1), not from the code.
"""
from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml

import aerolink
from aerolink import Model, ModelBuilder, ModelError, model_from_dict

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SEED = EXAMPLES / "aileron.yaml"


@pytest.fixture(scope="module")
def seed_data() -> dict:
    """The seed model file as plain data (PyYAML, not the code under test)."""
    return yaml.safe_load(SEED.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def seed() -> Model:
    return aerolink.load(SEED)


def aileron_builder() -> ModelBuilder:
    """The seed's aileron linkage written out by hand through the Python API."""
    b = ModelBuilder("Aileron control linkage (seed paper, Table 1)",
                     units={"length": "mm", "angle": "deg", "force": "N", "mass": "kg"}, ground="wing")
    b.add_revolute("stick", origin=[0, 0, 0], axis=[1, 0, 0])
    b.add_revolute("idler", origin=[0, -600, 0], axis=[1, 0, 0])
    b.add_revolute("bellcrank_r", origin=[0, 2500, -120], axis=[0, 0, 1])
    b.add_revolute("aileron_r", origin=[600, 2580, 0], axis=[0, 1, 0], parent="wing", min=-20, max=15)
    b.add_revolute("bellcrank_l", origin=[0, -2500, -120], axis=[0, 0, 1])
    b.add_revolute("aileron_l", origin=[600, -2580, 0], axis=[0, 1, 0], min=-20, max=15)
    for name, body, at in [("A", "stick", [-80, 0, -120]), ("F", "stick", [80, 0, 100]),
                           ("E", "idler", [80, -600, 100]), ("A1", "idler", [-80, -600, -120]),
                           ("B", "bellcrank_r", [-80, 2500, -120]), ("C", "bellcrank_r", [-51.423, 2561.284, -120]),
                           ("D", "aileron_r", [600, 2580, -80]), ("B1", "bellcrank_l", [-80, -2500, -120]),
                           ("C1", "bellcrank_l", [-51.423, -2561.284, -120]), ("D1", "aileron_l", [600, -2580, -80]),
                           ("TE_r", "aileron_r", [850, 2580, 0]), ("TE_l", "aileron_l", [850, -2580, 0]),
                           ("grip", "stick", [0, 0, 600])]:
        b.add_point(name, body, at)
    for name, p, q in [("EF", "E", "F"), ("AB", "A", "B"), ("CD", "C", "D"), ("A1B1", "A1", "B1"), ("C1D1", "C1", "D1")]:
        b.add_rod(name, p, q)
    b.add_driver("roll_input", {"type": "sine", "amplitude": 14.5, "frequency": 0.5}, coordinate="stick")
    # thin-aerofoil hinge moments of a 25% chord aileron (docs/references.md, E = 0.25)
    hm = {"ch0": 0, "ch_alpha": -0.565, "ch_delta": -0.944, "q": 0.001313, "S": 375000, "c": 250, "alpha": 2}
    b.add_surface("right", "aileron_r", "TE_r", hm)
    b.add_surface("left", "aileron_l", "TE_l", hm)
    # mass properties (kg, mm, kg mm^2) and gravity (mm/s^2)
    for body, mass, com, inertia in [
            ("stick", 1.2, [0, 0, 250], [36000, 36000, 100, 0, 0, 0]),
            ("idler", 0.3, [0, -600, 0], [200, 300, 300, 0, 0, 0]),
            ("bellcrank_r", 0.4, [0, 2500, -120], [400, 400, 700, 0, 0, 0]),
            ("aileron_r", 4.0, [660, 2580, 0], [750000, 20833, 770833, 0, 0, 0]),
            ("bellcrank_l", 0.4, [0, -2500, -120], [400, 400, 700, 0, 0, 0]),
            ("aileron_l", 4.0, [660, -2580, 0], [750000, 20833, 770833, 0, 0, 0])]:
        b._d["bodies"][body] |= {"mass": mass, "com": com, "inertia": inertia}
    b._d["gravity"] = [0, 0, -9810]
    b._d["initial"] = {"stick": {"q": 5, "qd": 0}}        # forward dynamics: released from 5 deg
    return b


# ---- building -------------------------------------------------------------------------

def test_builder_builds_the_seed_model(seed):
    built = aileron_builder().build()
    assert isinstance(built, Model)
    assert built == seed
    assert built.to_dict() == seed.to_dict()


def test_seed_model_content_matches_the_file(seed, seed_data):
    """Spot checks against the file as PyYAML reads it."""
    assert seed.ground == "wing"
    assert list(seed.bodies) == ["stick", "idler", "bellcrank_r", "aileron_r", "bellcrank_l", "aileron_l"]
    assert seed.bodies["bellcrank_r"].joint.type == "revolute"
    assert tuple(seed.bodies["bellcrank_r"].joint.axis) == (0.0, 0.0, 1.0)
    assert tuple(seed.points["C"].at) == (-51.423, 2561.284, -120.0)
    assert set(seed.constraints) == set(seed_data["constraints"])
    assert seed.drivers["roll_input"].coordinate == "stick"
    assert seed.drivers["roll_input"].motion.amplitude == 14.5
    assert (seed.units.length, seed.units.angle) == ("mm", "deg")


def test_model_from_dict_equals_load(seed, seed_data):
    assert model_from_dict(copy.deepcopy(seed_data)) == seed
    assert model_from_dict(seed.to_dict()) == seed


def test_default_units_are_mm_and_deg(seed_data):
    d = copy.deepcopy(seed_data)
    del d["units"]
    m = model_from_dict(d)
    assert (m.units.length, m.units.angle) == ("mm", "deg")


def test_rod_length_defaults_to_the_design_distance(seed):
    # |C - D| at the design position, by hand from the file's coordinates
    expected = math.dist((-51.423, 2561.284, -120), (600, 2580, -80))
    assert seed.rod_length("CD") == pytest.approx(expected, rel=1e-14)


def test_builder_prismatic_and_fixed_and_closures():
    b = ModelBuilder("slider", units={"length": "m"})
    b.add_prismatic("slider", axis=[1, 0, 0])
    b.add_fixed("bracket", parent="slider")
    b.add_revolute("arm", origin=[0, 0, 0], axis=[0, 0, 1], parent="bracket")
    b.add_point("P", "arm", [1, 0, 0])
    b.add_point("G", "ground", [1, 0, 0])
    b.add_spherical("ball", "P", "G")
    m = b.build()
    assert m.bodies["slider"].joint.type == "prismatic"
    assert m.bodies["slider"].joint.origin is None
    assert m.bodies["bracket"].joint.parent == "slider"
    assert m.coordinates() == ("slider", "arm")
    assert m.constraints["ball"].type == "spherical"
    assert model_from_dict(m.to_dict()) == m


def test_builder_rejects_a_name_defined_twice():
    b = ModelBuilder()
    b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 0, 1])
    with pytest.raises(ModelError) as e:
        b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 0, 1])
    assert e.value.location == "bodies.crank"


def test_builder_errors_carry_the_location():
    b = aileron_builder()
    b._d["bodies"]["bellcrank_r"]["joint"]["axis"] = [0, 0, 0]   # the README's example
    with pytest.raises(ModelError) as e:
        b.build()
    assert e.value.location == "bodies.bellcrank_r.joint.axis"
    assert "non-zero 3-vector" in e.value.message
    assert str(e.value) == "bodies.bellcrank_r.joint.axis: must be a non-zero 3-vector"


def test_model_error_is_a_value_error():
    assert issubclass(ModelError, ValueError)


# ---- immutability ---------------------------------------------------------------------

def test_model_attributes_cannot_be_assigned(seed):
    with pytest.raises((TypeError, ValueError, AttributeError)):
        seed.name = "changed"
    with pytest.raises((TypeError, ValueError, AttributeError)):
        seed.ground = "fuselage"
    with pytest.raises((TypeError, ValueError, AttributeError)):
        seed.bodies["stick"].joint.axis = (0.0, 0.0, 1.0)
    with pytest.raises((TypeError, ValueError, AttributeError)):
        seed.points["A"].at = (0.0, 0.0, 0.0)
    with pytest.raises((TypeError, ValueError, AttributeError)):
        seed.drivers["roll_input"].motion.amplitude = 30.0
    assert seed == aerolink.load(SEED)


@pytest.mark.parametrize("section", ["bodies", "points", "constraints", "drivers"])
def test_model_dicts_cannot_be_changed(seed, section):
    d = getattr(seed, section)
    key = next(iter(d))
    with pytest.raises(TypeError):
        d["new"] = d[key]
    with pytest.raises(TypeError):
        d[key] = d[key]
    with pytest.raises(TypeError):
        del d[key]
    for op in (lambda: d.pop(key), lambda: d.popitem(), lambda: d.clear(), lambda: d.update({}),
               lambda: d.setdefault("new", None)):
        with pytest.raises(TypeError):
            op()
    assert seed == aerolink.load(SEED)


def test_vectors_are_tuples(seed):
    assert isinstance(seed.bodies["stick"].joint.origin, tuple)
    assert isinstance(seed.points["A"].at, tuple)
    assert isinstance(seed.constraints["CD"].between, tuple)


def _table_model(seed_data):
    d = copy.deepcopy(seed_data)
    d["drivers"]["roll_input"]["motion"] = {"type": "table", "times": [0, 1, 2], "values": [0, 10, 0]}
    return model_from_dict(d)


def test_table_motion_cannot_be_changed_in_place(seed_data):
    m = _table_model(seed_data)
    times = m.drivers["roll_input"].motion.times
    with pytest.raises((TypeError, AttributeError)):
        times[1] = 5.0        # would make the times non-increasing: an invalid model
    assert list(m.drivers["roll_input"].motion.times) == [0.0, 1.0, 2.0]


def test_model_with_table_motion_is_hashable(seed_data):
    m = _table_model(seed_data)
    assert hash(m) == hash(model_from_dict(m.to_dict()))


# ---- validation: every mistake names its place ----------------------------------------

def _set(path, value):
    def f(d):
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value
    return f


def _del(path):
    def f(d):
        for k in path[:-1]:
            d = d[k]
        del d[path[-1]]
    return f


def _add_body(name, joint):
    return lambda d: d["bodies"].update({name: {"joint": joint}})


def _add_constraint(name, c):
    return lambda d: d["constraints"].update({name: c})


def _add_driver(name, drv):
    return lambda d: d["drivers"].update({name: drv})


def _both(*fs):
    def f(d):
        for g in fs:
            g(d)
    return f


NAN, INF = float("nan"), float("inf")
SINE = {"type": "sine", "amplitude": 5, "frequency": 1}

# (id, mutation of the seed data, expected location, a fragment of the expected message or None)
CASES = [
    # unknown keys
    ("unknown-top-key", _set(["colour"], "red"), "colour", "unknown key"),
    ("unknown-units-key", _set(["units", "time"], "s"), "units.time", "unknown key"),
    ("unknown-body-key", _set(["bodies", "stick", "colour"], 2.0), "bodies.stick.colour", "unknown key"),
    ("unknown-joint-key", _set(["bodies", "stick", "joint", "angle"], 0), "bodies.stick.joint.angle", "unknown key"),
    ("unknown-point-key", _set(["points", "A", "mass"], 1), "points.A.mass", "unknown key"),
    ("unknown-constraint-key", _set(["constraints", "CD", "stiffness"], 1), "constraints.CD.stiffness", "unknown key"),
    ("unknown-driver-key", _set(["drivers", "roll_input", "gain"], 1), "drivers.roll_input.gain", "unknown key"),
    ("unknown-motion-key", _set(["drivers", "roll_input", "motion", "phase"], 1),
     "drivers.roll_input.motion.phase", "unknown key"),
    ("origin-on-fixed-joint", _add_body("tab", {"type": "fixed", "parent": "aileron_r", "origin": [0, 0, 0]}),
     "bodies.tab.joint.origin", "unknown key"),
    # missing keys
    ("missing-bodies", _del(["bodies"]), "bodies", "missing"),
    ("missing-joint", _del(["bodies", "stick", "joint"]), "bodies.stick.joint", "missing"),
    ("missing-joint-axis", _del(["bodies", "stick", "joint", "axis"]), "bodies.stick.joint.axis", "missing"),
    ("missing-joint-origin", _del(["bodies", "stick", "joint", "origin"]), "bodies.stick.joint.origin", "missing"),
    ("missing-joint-parent", _del(["bodies", "stick", "joint", "parent"]), "bodies.stick.joint.parent", "missing"),
    ("missing-joint-type", _del(["bodies", "stick", "joint", "type"]), "bodies.stick.joint", "type"),
    ("missing-point-at", _del(["points", "A", "at"]), "points.A.at", "missing"),
    ("missing-point-body", _del(["points", "A", "body"]), "points.A.body", "missing"),
    ("missing-between", _del(["constraints", "CD", "between"]), "constraints.CD.between", "missing"),
    ("missing-constraint-type", _del(["constraints", "CD", "type"]), "constraints.CD", "type"),
    ("missing-motion", _del(["drivers", "roll_input", "motion"]), "drivers.roll_input.motion", "missing"),
    ("missing-motion-type", _del(["drivers", "roll_input", "motion", "type"]), "drivers.roll_input.motion", "type"),
    ("missing-amplitude", _del(["drivers", "roll_input", "motion", "amplitude"]),
     "drivers.roll_input.motion.amplitude", "missing"),
    ("missing-frequency", _del(["drivers", "roll_input", "motion", "frequency"]),
     "drivers.roll_input.motion.frequency", "missing"),
    ("missing-driver-target", _del(["drivers", "roll_input", "coordinate"]), "drivers.roll_input", "coordinate"),
    ("missing-table-values", _set(["drivers", "roll_input", "motion"], {"type": "table", "times": [0, 1]}),
     "drivers.roll_input.motion.values", "missing"),
    ("missing-ramp-to", _set(["drivers", "roll_input", "motion"], {"type": "smooth_ramp", "from": 0, "duration": 1}),
     "drivers.roll_input.motion.to", "missing"),
    ("missing-constant-value", _set(["drivers", "roll_input", "motion"], {"type": "constant"}),
     "drivers.roll_input.motion.value", "missing"),
    ("missing-closure-axis", _add_constraint("K", {"type": "revolute", "between": ["D", "C"]}),
     "constraints.K.axis", "missing"),
    # unknown references
    ("unknown-parent", _set(["bodies", "stick", "joint", "parent"], "fuselage"), "bodies.stick.joint.parent",
     "fuselage"),
    ("unknown-point-body", _set(["points", "A", "body"], "fuselage"), "points.A.body", "fuselage"),
    ("unknown-constraint-point", _set(["constraints", "CD", "between"], ["C", "Z"]), "constraints.CD.between", "Z"),
    ("unknown-driver-coordinate", _set(["drivers", "roll_input", "coordinate"], "rudder"),
     "drivers.roll_input.coordinate", "rudder"),
    ("unknown-driver-constraint", _both(_del(["drivers", "roll_input", "coordinate"]),
                                        _set(["drivers", "roll_input", "constraint"], "XY")),
     "drivers.roll_input.constraint", "XY"),
    # axes and vectors
    ("zero-axis", _set(["bodies", "bellcrank_r", "joint", "axis"], [0, 0, 0]), "bodies.bellcrank_r.joint.axis",
     "non-zero 3-vector"),
    ("two-component-axis", _set(["bodies", "bellcrank_r", "joint", "axis"], [0, 1]), "bodies.bellcrank_r.joint.axis",
     "3-vector"),
    ("four-component-axis", _set(["bodies", "bellcrank_r", "joint", "axis"], [0, 0, 1, 0]),
     "bodies.bellcrank_r.joint.axis", "3-vector"),
    ("string-axis", _set(["bodies", "bellcrank_r", "joint", "axis"], "z"), "bodies.bellcrank_r.joint.axis",
     "3-vector"),
    ("scalar-axis", _set(["bodies", "bellcrank_r", "joint", "axis"], 1), "bodies.bellcrank_r.joint.axis", "3-vector"),
    ("nested-axis", _set(["bodies", "bellcrank_r", "joint", "axis"], [[0], [0], [1]]),
     "bodies.bellcrank_r.joint.axis", "3-vector"),
    ("zero-closure-axis", _add_constraint("K", {"type": "revolute", "between": ["D", "C"], "axis": [0, 0, 0]}),
     "constraints.K.axis", "non-zero 3-vector"),
    ("zero-prismatic-axis", _add_body("slide", {"type": "prismatic", "parent": "wing", "axis": [0, 0, 0]}),
     "bodies.slide.joint.axis", "non-zero 3-vector"),
    ("point-two-components", _set(["points", "A", "at"], [1, 2]), "points.A.at", "3-vector"),
    ("between-three-points", _set(["constraints", "CD", "between"], ["C", "D", "A"]), "constraints.CD.between",
     "pair"),
    ("between-a-string", _set(["constraints", "CD", "between"], "C D"), "constraints.CD.between", "pair"),
    # non-finite numbers
    ("nan-axis", _set(["bodies", "bellcrank_r", "joint", "axis"], [0, NAN, 1]), "bodies.bellcrank_r.joint.axis",
     "finite"),
    ("inf-origin", _set(["bodies", "stick", "joint", "origin"], [0, INF, 0]), "bodies.stick.joint.origin", "finite"),
    ("nan-point", _set(["points", "D", "at"], [NAN, 2580, -80]), "points.D.at", "finite"),
    ("inf-amplitude", _set(["drivers", "roll_input", "motion", "amplitude"], -INF),
     "drivers.roll_input.motion.amplitude", "finite"),
    ("nan-frequency", _set(["drivers", "roll_input", "motion", "frequency"], NAN),
     "drivers.roll_input.motion.frequency", "finite"),
    ("nan-length", _set(["constraints", "CD", "length"], NAN), "constraints.CD.length", "finite"),
    ("nan-table-time", _set(["drivers", "roll_input", "motion"], {"type": "table", "times": [0, NAN], "values": [0, 1]}),
     "drivers.roll_input.motion.times", "finite"),
    # non-positive lengths, durations and frequencies
    ("zero-length", _set(["constraints", "CD", "length"], 0), "constraints.CD.length", "positive"),
    ("negative-length", _set(["constraints", "CD", "length"], -5), "constraints.CD.length", "positive"),
    ("zero-frequency", _set(["drivers", "roll_input", "motion", "frequency"], 0),
     "drivers.roll_input.motion.frequency", "positive"),
    ("negative-frequency", _set(["drivers", "roll_input", "motion", "frequency"], -0.5),
     "drivers.roll_input.motion.frequency", "positive"),
    ("zero-ramp-duration", _set(["drivers", "roll_input", "motion"],
                                {"type": "smooth_ramp", "from": 0, "to": 10, "duration": 0}),
     "drivers.roll_input.motion.duration", "positive"),
    # tree structure and names
    ("tree-cycle", _both(_set(["bodies", "stick", "joint", "parent"], "idler"),
                         _set(["bodies", "idler", "joint", "parent"], "stick")), "bodies.stick.joint.parent", "cycle"),
    ("three-body-cycle", _both(_set(["bodies", "stick", "joint", "parent"], "idler"),
                               _set(["bodies", "idler", "joint", "parent"], "aileron_l"),
                               _set(["bodies", "aileron_l", "joint", "parent"], "stick")), None, "cycle"),
    ("own-parent", _set(["bodies", "stick", "joint", "parent"], "stick"), "bodies.stick.joint.parent", None),
    ("redefined-ground", _add_body("wing", {"type": "fixed", "parent": "stick"}), "bodies.wing", "ground"),
    ("point-named-like-a-body", _set(["points", "stick"], {"body": "stick", "at": [0, 0, 0]}), "points.stick", None),
    ("point-named-like-the-ground", _set(["points", "wing"], {"body": "wing", "at": [0, 0, 0]}), "points.wing", None),
    ("no-bodies", _set(["bodies"], {}), "bodies", None),
    ("empty-name", _set(["ground"], ""), "ground", "name"),
    ("body-name-not-a-string", lambda d: d["bodies"].update({1: {"joint": {"type": "fixed", "parent": "wing"}}}),
     "bodies", None),
    # units and types
    ("unknown-length-unit", _set(["units", "length"], "ft"), "units.length", "ft"),
    ("unknown-angle-unit", _set(["units", "angle"], "grad"), "units.angle", "grad"),
    ("unknown-joint-type", _set(["bodies", "stick", "joint", "type"], "helical"), "bodies.stick.joint", "helical"),
    ("unknown-constraint-type", _set(["constraints", "CD", "type"], "weld"), "constraints.CD", "weld"),
    ("unknown-motion-type", _set(["drivers", "roll_input", "motion", "type"], "square"),
     "drivers.roll_input.motion", "square"),
    # drivers
    ("driver-on-fixed-joint", _both(_add_body("tab", {"type": "fixed", "parent": "aileron_r"}),
                                    _set(["drivers", "roll_input", "coordinate"], "tab")),
     "drivers.roll_input.coordinate", "fixed"),
    ("driver-on-spherical", _both(_set(["points", "G"], {"body": "wing", "at": [600, 2580, -80]}),
                                  _add_constraint("ball", {"type": "spherical", "between": ["D", "G"]}),
                                  _add_driver("push", {"constraint": "ball", "motion": SINE})),
     "drivers.push.constraint", "rod"),
    ("driver-on-revolute-closure", _both(_set(["points", "G"], {"body": "wing", "at": [600, 2580, -80]}),
                                         _add_constraint("hinge", {"type": "revolute", "between": ["D", "G"],
                                                                   "axis": [0, 1, 0]}),
                                         _add_driver("push", {"constraint": "hinge", "motion": SINE})),
     "drivers.push.constraint", "rod"),
    ("two-drivers-on-a-coordinate", _add_driver("second", {"coordinate": "stick", "motion": SINE}),
     "drivers.second.coordinate", "roll_input"),
    ("two-drivers-on-a-rod", _both(_add_driver("act1", {"constraint": "CD", "motion": SINE}),
                                   _add_driver("act2", {"constraint": "CD", "motion": SINE})),
     "drivers.act2.constraint", "act1"),
    ("driver-with-two-targets", _set(["drivers", "roll_input", "constraint"], "CD"), "drivers.roll_input", None),
    # closures whose points do not coincide
    ("spherical-apart", _add_constraint("ball", {"type": "spherical", "between": ["C", "D"]}),
     "constraints.ball.between", "coincide"),
    ("revolute-closure-apart", _add_constraint("hinge", {"type": "revolute", "between": ["C", "D"], "axis": [0, 0, 1]}),
     "constraints.hinge.between", "coincide"),
    ("rod-on-one-body", _add_constraint("AF", {"type": "rod", "between": ["A", "F"]}), "constraints.AF.between", None),
    ("rod-to-itself", _add_constraint("AA", {"type": "rod", "between": ["A", "A"]}), "constraints.AA.between", None),
    # table motions
    ("table-equal-times", _set(["drivers", "roll_input", "motion"], {"type": "table", "times": [0, 1, 1],
                                                                      "values": [0, 1, 2]}),
     "drivers.roll_input.motion", "increasing"),
    ("table-decreasing-times", _set(["drivers", "roll_input", "motion"], {"type": "table", "times": [0, 2, 1],
                                                                           "values": [0, 1, 2]}),
     "drivers.roll_input.motion", "increasing"),
    ("table-length-mismatch", _set(["drivers", "roll_input", "motion"], {"type": "table", "times": [0, 1, 2],
                                                                          "values": [0, 1]}),
     "drivers.roll_input.motion", "same length"),
    ("table-one-knot", _set(["drivers", "roll_input", "motion"], {"type": "table", "times": [0], "values": [0]}),
     "drivers.roll_input.motion", None),
    # strings and booleans where numbers are expected
    ("string-amplitude", _set(["drivers", "roll_input", "motion", "amplitude"], "15"),
     "drivers.roll_input.motion.amplitude", "number"),
    ("string-frequency", _set(["drivers", "roll_input", "motion", "frequency"], "0.5 Hz"),
     "drivers.roll_input.motion.frequency", "number"),
    ("string-length", _set(["constraints", "CD", "length"], "650"), "constraints.CD.length", "number"),
    ("string-coordinate", _set(["points", "A", "at"], [-80, "0", -120]), "points.A.at", "number"),
    ("bool-amplitude", _set(["drivers", "roll_input", "motion", "amplitude"], True),
     "drivers.roll_input.motion.amplitude", "number"),
    ("bool-length", _set(["constraints", "CD", "length"], False), "constraints.CD.length", "number"),
    ("bool-axis-component", _set(["bodies", "stick", "joint", "axis"], [True, 0, 0]), "bodies.stick.joint.axis",
     "number"),
    ("bool-table-value", _set(["drivers", "roll_input", "motion"], {"type": "table", "times": [0, 1],
                                                                     "values": [0, True]}),
     "drivers.roll_input.motion.values", "number"),
    ("none-amplitude", _set(["drivers", "roll_input", "motion", "amplitude"], None),
     "drivers.roll_input.motion.amplitude", None),
    # wrong shapes
    ("bodies-a-list", _set(["bodies"], ["stick"]), "bodies", "mapping"),
    ("joint-a-string", _set(["bodies", "stick", "joint"], "revolute"), "bodies.stick.joint", None),
    ("units-a-string", _set(["units"], "mm"), "units", "mapping"),
    ("points-null", _set(["points"], None), "points", None),
]


@pytest.mark.parametrize("mutate, location, fragment", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_validation_error_names_the_place(seed_data, mutate, location, fragment):
    d = copy.deepcopy(seed_data)
    mutate(d)
    with pytest.raises(ModelError) as e:
        model_from_dict(d)
    err = e.value
    if location is not None:
        assert err.location == location or err.location.startswith(location + "."), str(err)
    else:
        assert err.location, str(err)
    if fragment is not None:
        assert fragment.lower() in err.message.lower(), str(err)
    # one line, the location first
    assert "\n" not in str(err)
    assert str(err).startswith(err.location)


def test_zero_axis_message_is_the_readmes_example(seed_data):
    d = copy.deepcopy(seed_data)
    d["bodies"]["bellcrank_r"]["joint"]["axis"] = [0, 0, 0]
    with pytest.raises(ModelError) as e:
        model_from_dict(d)
    assert str(e.value) == "bodies.bellcrank_r.joint.axis: must be a non-zero 3-vector"


def test_cycle_message_lists_the_cycle(seed_data):
    d = copy.deepcopy(seed_data)
    d["bodies"]["stick"]["joint"]["parent"] = "idler"
    d["bodies"]["idler"]["joint"]["parent"] = "stick"
    with pytest.raises(ModelError) as e:
        model_from_dict(d)
    assert "stick" in e.value.message and "idler" in e.value.message


def test_top_level_must_be_a_mapping():
    for data in ([], "model", 3, None):
        with pytest.raises(ModelError):
            model_from_dict(data)


@pytest.mark.parametrize("huge", [10**400, -(10**400)], ids=["1e400", "-1e400"])
def test_integer_beyond_float_range_is_a_model_error(seed_data, huge):
    d = copy.deepcopy(seed_data)
    d["points"]["A"]["at"] = [huge, 0, -120]
    with pytest.raises(ModelError) as e:
        model_from_dict(d)
    assert e.value.location == "points.A.at"


def test_smooth_ramp_rejects_python_field_name(seed_data):
    d = copy.deepcopy(seed_data)
    d["drivers"]["roll_input"]["motion"] = {"type": "smooth_ramp", "from_": 0, "to": 10, "duration": 1}
    with pytest.raises(ModelError) as e:
        model_from_dict(d)
    assert e.value.location == "drivers.roll_input.motion.from_"


# ---- valid variations that must be accepted --------------------------------------------

def test_points_on_the_ground_and_bodies_on_bodies(seed_data):
    d = copy.deepcopy(seed_data)
    d["bodies"]["tab"] = {"joint": {"type": "revolute", "parent": "aileron_r", "origin": [700, 2580, 0],
                                    "axis": [0, 1, 0]}}
    d["points"]["T"] = {"body": "tab", "at": [750, 2580, -20]}
    d["points"]["W"] = {"body": "wing", "at": [700, 2580, -80]}
    d["constraints"]["TW"] = {"type": "rod", "between": ["T", "W"], "length": 60}
    m = model_from_dict(d)
    assert m.bodies["tab"].joint.parent == "aileron_r"
    assert m.rod_length("TW") == 60.0
    # parents come before children whatever the file order
    d2 = copy.deepcopy(d)
    d2["bodies"] = {"tab": d["bodies"]["tab"], **seed_data["bodies"]}
    order = model_from_dict(d2).body_order()
    assert order.index("aileron_r") < order.index("tab")


def test_coincident_closures_are_accepted(seed_data):
    d = copy.deepcopy(seed_data)
    d["points"]["G"] = {"body": "wing", "at": [600, 2580, -80]}            # where D sits
    d["constraints"]["ball"] = {"type": "spherical", "between": ["D", "G"]}
    d["constraints"]["hinge"] = {"type": "revolute", "between": ["G", "D"], "axis": [0, 1, 0]}
    m = model_from_dict(d)
    assert m.constraints["ball"].type == "spherical"
    assert m.constraints["hinge"].type == "revolute"


def test_rod_driver_and_every_motion_type(seed_data):
    d = copy.deepcopy(seed_data)
    d["drivers"] = {
        "roll_input": {"coordinate": "stick", "motion": {"type": "smooth_ramp", "from": 0, "to": 10, "duration": 2}},
        "act": {"constraint": "CD", "motion": {"type": "table", "times": [0, 1, 2], "values": [0, 1, 0]}},
    }
    m = model_from_dict(d)
    assert m.drivers["act"].target == "CD"
    assert m.drivers["roll_input"].motion.from_ == 0.0
    assert m.driver_unit("roll_input") == "deg" and m.driver_unit("act") == "mm"
    d["drivers"] = {"hold": {"coordinate": "stick", "motion": {"type": "constant", "value": 3}}}
    assert model_from_dict(d).drivers["hold"].motion.value == 3.0


# ---- messages stay short ---------------------------------------------------------------

@pytest.mark.parametrize("path, value, fragment", [
    (["points", "A", "at"], list(range(1000)), "3-vector"),
    (["points", "A", "body"], "x " * 2500, "name"),
    (["units", "length"], "m" * 5000, "is not one of"),
    (["bodies", "stick", "joint", "type"], "h" * 5000, "unknown type"),
    (["drivers", "roll_input", "motion", "amplitude"], [[[[[1]]]]] * 100, "number"),
])
def test_a_huge_value_is_quoted_short(seed_data, path, value, fragment):
    """A value quoted in a message is cut to a few dozen characters, whatever its size."""
    d = copy.deepcopy(seed_data)
    _set(path, value)(d)
    with pytest.raises(ModelError) as e:
        model_from_dict(d)
    assert fragment in e.value.message
    assert len(e.value.message) < 300, e.value.message


@pytest.mark.parametrize("kind", ["prismatic", "cylindrical"])
def test_a_surface_must_turn_on_a_hinge(seed_data, kind):
    # a control surface's hinge moment acts about one fixed axis: a revolute joint only
    d = copy.deepcopy(seed_data)
    joint = d["bodies"]["aileron_r"]["joint"]
    d["bodies"]["aileron_r"]["joint"] = {"type": kind, "parent": joint.get("parent", "ground"), "axis": joint["axis"],
                                         "origin": joint["origin"]}
    with pytest.raises(ModelError, match="surfaces.right.body.*must turn on a revolute tree joint"):
        model_from_dict(d)
