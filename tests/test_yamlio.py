"""Model files in YAML: errors with file and line, duplicate keys, round trips, fuzzing.

Properties: a file read back equals the file written;
a malformed model file ends in ``ModelError`` and never in another exception.
"""
from __future__ import annotations

import copy
import math
import re
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import aerolink
from aerolink import ModelError, dumps, load, loads_text, model_from_dict
from aerolink.yamlio import update_text

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DATA = Path(__file__).resolve().parent / "data"
SEED = EXAMPLES / "aileron.yaml"
SEED_TEXT = SEED.read_text(encoding="utf-8")
SEED_DATA = yaml.safe_load(SEED_TEXT)

FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def line_of(text: str, pattern: str, nth: int = 0) -> int:
    """1-based line of the nth line matching a regex: the expected line, counted from the text."""
    hits = [i + 1 for i, line in enumerate(text.splitlines()) if re.search(pattern, line)]
    return hits[nth]


# ---- reading and errors with file:line ---------------------------------------------------

def test_load_seed():
    m = load(SEED)
    assert m.name == "Aileron control linkage (seed paper, Table 1)"
    assert len(m.bodies) == 6 and len(m.points) == 13 and len(m.constraints) == 5 and len(m.drivers) == 1
    assert set(m.surfaces) == {"right", "left"}


def test_load_accepts_str_and_path():
    assert load(str(SEED)) == load(SEED)


def test_missing_file(tmp_path):
    path = tmp_path / "nothere.yaml"
    with pytest.raises(ModelError) as e:
        load(path)
    assert str(path) in str(e.value)
    assert "\n" not in str(e.value)


def test_directory_instead_of_file(tmp_path):
    with pytest.raises(ModelError) as e:
        load(tmp_path)
    assert str(tmp_path) in str(e.value)


def test_file_not_utf8(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(SEED_TEXT.replace("Aileron", "A\xefleron").encode("latin-1"))
    with pytest.raises(ModelError) as e:
        load(path)
    assert str(path) in str(e.value)


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n", "---\n"], ids=["empty", "blank", "comment", "doc"])
def test_empty_file(tmp_path, text):
    path = tmp_path / "empty.yaml"
    path.write_text(text)
    with pytest.raises(ModelError) as e:
        load(path)
    assert str(path) in str(e.value)


@pytest.mark.parametrize("text, line", [
    ("name: x\nbodies: {a: [1, 2}\n", 2),                       # unclosed flow sequence
    ("name: x\nbodies:\n  a: {joint: {type: fixed\n", 4),      # unclosed flow mapping, found at end of input
    ("name: x\nbodies:\n\t a: 1\n", 3),                         # tab indentation
    ("name: x\n  bodies: 1\n", 2),                               # bad indentation
    ("name: 'unterminated\nbodies: {}\n", 3),
    ("name: x\nbodies: *nowhere\n", 2),                          # undefined alias
])
def test_yaml_syntax_error_has_file_and_line(tmp_path, text, line):
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    with pytest.raises(ModelError) as e:
        load(path)
    msg = str(e.value)
    assert msg.startswith(f"{path}:{line}:"), msg
    assert "\n" not in msg


def test_yaml_syntax_error_in_the_seed_names_its_line(tmp_path):
    broken = SEED_TEXT.replace("origin: [0, 2500, -120]", "origin: [0, 2500, -120")
    path = tmp_path / "aileron.yaml"
    path.write_text(broken)
    with pytest.raises(ModelError) as e:
        load(path)
    assert e.value.source == f"{path}:{line_of(broken, r'^  bellcrank_r:')}"


def test_loads_default_source_name():
    with pytest.raises(ModelError) as e:
        loads_text("bodies: [")
    assert str(e.value).startswith("<string>")


def test_duplicate_body_is_rejected_with_its_line():
    text = SEED_TEXT.replace("  idler:       {joint", "  stick:       {joint")
    with pytest.raises(ModelError) as e:
        loads_text(text, "aileron.yaml")
    first, dup = line_of(text, r"^  stick:", 0), line_of(text, r"^  stick:", 1)
    assert e.value.source == f"aileron.yaml:{dup}"
    assert "duplicate" in e.value.message and "'stick'" in e.value.message
    assert f"line {first}" in e.value.message


def test_duplicate_key_inside_a_flow_mapping():
    text = SEED_TEXT.replace("{body: stick, at: [-80, 0, -120]}", "{body: stick, at: [-80, 0, -120], body: idler}")
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.source == f"f.yaml:{line_of(text, r'^  A:')}"
    assert "'body'" in e.value.message


def test_duplicate_key_in_block_style():
    text = (DATA / "crank_block.yaml").read_text()
    lines = text.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.strip().startswith("axis:"))
    dup = lines[:i + 1] + [lines[i]] + lines[i + 1:]
    with pytest.raises(ModelError) as e:
        loads_text("\n".join(dup) + "\n", "crank.yaml")
    assert e.value.source == f"crank.yaml:{i + 2}"
    assert f"first defined on line {i + 1}" in e.value.message


def test_duplicate_top_level_key():
    text = SEED_TEXT + "name: again\n"
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.source == f"f.yaml:{len(text.splitlines())}"


# model errors carry the line of the offending key; the block-style file has one key per line
BLOCK = (DATA / "crank_block.yaml").read_text()


@pytest.mark.parametrize("old, new, location, key_pattern", [
    ("axis: [0, 0, 1]", "axis: [0, 0, 0]", "bodies.crank.joint.axis", r"^\s+axis: \[0, 0, 0\]"),
    ("axis: [0, 0, 1]", "axis: [0, 0, 1]\n      colour: red", "bodies.crank.joint.colour", r"colour"),
    ("body: crank", "body: rocker", "points.P.body", r"body: rocker"),
    ("length: m", "length: ft", "units.length", r"length: ft"),
    ("frequency: 2", "frequency: 0", "drivers.stroke.motion.frequency", r"frequency: 0"),
    ("amplitude: 0.25", "amplitude: .nan", "drivers.stroke.motion.amplitude", r"amplitude: \.nan"),
    ("between: [P, G]", "between: [P, Q]", "constraints.link.between", r"between: \[P, Q\]"),
    ("type: sine", "type: square", "drivers.stroke.motion.type", r"^      type: square"),
    ("      parent: ground\n", "", "bodies.crank.joint.parent", r"^    joint:"),
])
def test_model_error_has_the_line_of_the_offending_key(old, new, location, key_pattern):
    assert old in BLOCK
    text = BLOCK.replace(old, new, 1)
    with pytest.raises(ModelError) as e:
        loads_text(text, "crank.yaml")
    assert e.value.location == location
    assert e.value.source == f"crank.yaml:{line_of(text, key_pattern)}", str(e.value)
    assert str(e.value).startswith(f"crank.yaml:{line_of(text, key_pattern)}: {location}: ")


def test_model_error_line_in_the_flow_style_seed(tmp_path):
    text = SEED_TEXT.replace("origin: [0, 2500, -120], axis: [0, 0, 1]}", "origin: [0, 2500, -120], axis: [0, 0, 0]}")
    path = tmp_path / "aileron.yaml"
    path.write_text(text)
    with pytest.raises(ModelError) as e:
        load(path)
    line = line_of(text, r"^  bellcrank_r:")
    assert str(e.value) == f"{path}:{line}: bodies.bellcrank_r.joint.axis: must be a non-zero 3-vector"


def test_block_file_is_valid():
    m = loads_text(BLOCK, "crank.yaml")
    assert m.units.length == "m"
    assert m.coordinates() == ("crank",)


# ---- YAML features the reader should not trip over ----------------------------------------

def test_anchors_and_aliases_are_read():
    text = """\
units: {length: m}
bodies:
  a: {joint: {type: revolute, parent: ground, origin: &o [0, 0, 0], axis: &z [0, 0, 1]}}
  b: {joint: {type: revolute, parent: a, origin: [1, 0, 0], axis: *z}}
points:
  P: {body: b, at: [2, 0, 0]}
  G: {body: ground, at: *o}
"""
    m = loads_text(text)
    assert m.bodies["b"].joint.axis == (0.0, 0.0, 1.0)
    assert m.points["G"].at == (0.0, 0.0, 0.0)


def test_merge_keys_are_read():
    merged = """\
units: {length: m}
bodies:
  a: &hinge {joint: {type: revolute, parent: ground, origin: [0, 0, 0], axis: [0, 0, 1]}}
  b: {<<: *hinge}
"""
    expanded = """\
units: {length: m}
bodies:
  a: {joint: {type: revolute, parent: ground, origin: [0, 0, 0], axis: [0, 0, 1]}}
  b: {joint: {type: revolute, parent: ground, origin: [0, 0, 0], axis: [0, 0, 1]}}
"""
    assert yaml.safe_load(merged) == yaml.safe_load(expanded)      # what YAML itself says
    assert loads_text(merged) == loads_text(expanded)


def test_reader_error_is_one_line():
    with pytest.raises(ModelError) as e:
        loads_text("name: \x00\n", "f.yaml")
    assert str(e.value).startswith("f.yaml")
    assert "\n" not in str(e.value)


def test_recursive_alias_is_a_model_error():
    with pytest.raises(ModelError) as e:
        loads_text("name: &a [*a]\nbodies: {}\n", "f.yaml")
    assert e.value.source.startswith("f.yaml")


@pytest.mark.parametrize("text", ["? [a, b]\n: 1\n", "bodies: {[E, F]: 1}\n"], ids=["block", "flow"])
def test_complex_key_is_a_model_error(text):
    with pytest.raises(ModelError):
        loads_text(text, "f.yaml")


def test_huge_integer_literal_is_a_model_error():
    text = re.sub(r"amplitude: [0-9.]+", "amplitude: 1" + "0" * 400, SEED_TEXT)
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.location == "drivers.roll_input.motion.amplitude"


@pytest.mark.parametrize("tagged", ["!!int fifteen", "!!float fifteen", "!!int 0x", "!!bool maybe",
                                    "!!timestamp tomorrow", "!!map [1]"])
def test_bad_explicit_tag_is_a_model_error(tagged):
    text = re.sub(r"amplitude: [0-9.]+", "amplitude: " + tagged, SEED_TEXT)
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.source == f"f.yaml:{line_of(text, 'amplitude')}"


# ---- round trips ---------------------------------------------------------------------------

def test_round_trip_seed():
    m = load(SEED)
    text = dumps(m)
    assert loads_text(text) == m
    assert dumps(loads_text(text)) == text
    assert model_from_dict(yaml.safe_load(text)) == m


def test_round_trip_through_a_file(tmp_path):
    m = load(SEED)
    path = tmp_path / "copy.yaml"
    path.write_text(dumps(m), encoding="utf-8")
    assert load(path) == m


def test_dumps_is_plain_yaml():
    """The written file is readable by any YAML reader (no Python tags)."""
    text = dumps(load(SEED))
    assert "!!python" not in text
    assert yaml.safe_load(text)["constraints"]["CD"] == {"type": "rod", "between": ["C", "D"]}


# names are identifiers (a letter, then letters, digits, '_', '-'); among them words YAML 1.1
# reads unquoted as booleans or null, which the writer must quote.  At most 6 characters, so
# that they never meet the longer names the generator gives rods and drivers.
NAME = st.one_of(
    st.from_regex(r"[A-Za-z][A-Za-z0-9_-]{0,5}", fullmatch=True),
    st.sampled_from(["yes", "no", "on", "off", "null", "Null", "true", "False", "y", "n", "nan", "inf", "e1",
                     "x-1", "E_", "a--b"]),
).filter(lambda s: s not in ("ball", "hinge"))
COORD = st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False)
POS = st.floats(1e-3, 1e4, allow_nan=False, allow_infinity=False)
REAL = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
VEC = st.lists(COORD, min_size=3, max_size=3)
AXIS = st.one_of(st.sampled_from([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, -1, 2]]),
                 st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=3)
                 .filter(lambda v: math.sqrt(sum(x * x for x in v)) > 1e-3))


@st.composite
def motions(draw):
    kind = draw(st.sampled_from(["sine", "smooth_ramp", "table", "constant"]))
    if kind == "sine":
        m = {"type": "sine", "amplitude": draw(REAL), "frequency": draw(POS)}
        if draw(st.booleans()):
            m["offset"] = draw(REAL)
    elif kind == "smooth_ramp":
        m = {"type": "smooth_ramp", "from": draw(REAL), "to": draw(REAL), "duration": draw(POS)}
        if draw(st.booleans()):
            m["start"] = draw(REAL)
    elif kind == "table":
        n = draw(st.integers(2, 5))
        steps = draw(st.lists(st.floats(1e-3, 10), min_size=n - 1, max_size=n - 1))
        t0 = draw(st.floats(-10, 10))
        times = [t0]
        for s in steps:
            times.append(times[-1] + s)
        assume(all(b > a for a, b in zip(times, times[1:])))
        m = {"type": "table", "times": times, "values": draw(st.lists(REAL, min_size=n, max_size=n))}
    else:
        m = {"type": "constant", "value": draw(REAL)}
    return m


@st.composite
def valid_model_dicts(draw):
    """A small random tree of revolute / prismatic / fixed bodies with points, closures and
    drivers, valid by construction (unique names, parents first, rods between bodies, coincident
    points for spherical and revolute closures, one driver per target)."""
    nb = draw(st.integers(1, 4))
    npts = draw(st.integers(0, 5))
    names = draw(st.lists(NAME, min_size=1 + nb + npts + 2, max_size=1 + nb + npts + 2, unique=True))
    ground, bodies, pnames = names[0], names[1:1 + nb], names[1 + nb:1 + nb + npts]
    extra = names[1 + nb + npts:]           # two spare names for closure points
    d: dict = {"name": draw(st.text(max_size=20)), "ground": ground, "bodies": {}, "points": {},
               "constraints": {}, "drivers": {}}
    if draw(st.booleans()):
        d["units"] = {"length": draw(st.sampled_from(["mm", "m", "in"])), "angle": draw(st.sampled_from(["deg", "rad"]))}
    for i, b in enumerate(bodies):
        parent = draw(st.sampled_from([ground] + bodies[:i]))
        kind = draw(st.sampled_from(["revolute", "prismatic", "fixed"]))
        joint = {"type": kind, "parent": parent}
        if kind == "revolute":
            joint |= {"origin": draw(VEC), "axis": draw(AXIS)}
        elif kind == "prismatic":
            joint["axis"] = draw(AXIS)
            if draw(st.booleans()):
                joint["origin"] = draw(VEC)
        d["bodies"][b] = {"joint": joint}
    owners = [ground] + bodies
    for p in pnames:
        d["points"][p] = {"body": draw(st.sampled_from(owners)), "at": draw(VEC)}
    scale = 4 * max([abs(x) for p in d["points"].values() for x in p["at"]]
                    + [abs(x) for b in d["bodies"].values() for x in b["joint"].get("origin", [0])] + [1e4]) + 1
    # rods between points on different bodies
    pairs = [(p, q) for i, p in enumerate(pnames) for q in pnames[i + 1:]
             if d["points"][p]["body"] != d["points"][q]["body"]]
    rods = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=3)) if pairs else []
    for k, (p, q) in enumerate(rods):
        rod = {"type": "rod", "between": [p, q]}
        dist = math.dist(d["points"][p]["at"], d["points"][q]["at"])
        if dist <= 1e-8 * scale or draw(st.booleans()):
            rod["length"] = draw(POS)
        d["constraints"][f"rod_{k:03d}"] = rod
    # one coincident closure between two different bodies
    if nb >= 1 and draw(st.booleans()):
        bi, bj = draw(st.lists(st.sampled_from(owners), min_size=2, max_size=2, unique=True))
        at = draw(VEC)
        d["points"][extra[0]] = {"body": bi, "at": at}
        d["points"][extra[1]] = {"body": bj, "at": list(at)}
        if draw(st.booleans()):
            d["constraints"]["ball"] = {"type": "spherical", "between": [extra[0], extra[1]]}
        else:
            d["constraints"]["hinge"] = {"type": "revolute", "between": [extra[0], extra[1]], "axis": draw(AXIS)}
    movable = [b for b in bodies if d["bodies"][b]["joint"]["type"] != "fixed"]
    for b in draw(st.lists(st.sampled_from(movable), unique=True, max_size=2)) if movable else []:
        d["drivers"][f"drive_{b}"] = {"coordinate": b, "motion": draw(motions())}
    rodnames = [c for c, v in d["constraints"].items() if v["type"] == "rod"]
    for c in draw(st.lists(st.sampled_from(rodnames), unique=True, max_size=2)) if rodnames else []:
        d["drivers"][f"act_{c}"] = {"constraint": c, "motion": draw(motions())}
    for section in ("points", "constraints", "drivers"):
        if not d[section] and draw(st.booleans()):
            del d[section]
    return d


@FUZZ
@given(valid_model_dicts())
def test_round_trip_generated_models(data):
    m = model_from_dict(copy.deepcopy(data))
    text = dumps(m)
    back = loads_text(text)
    assert back == m
    assert dumps(back) == text
    assert model_from_dict(m.to_dict()) == m


# ---- fuzzing: malformed files end in ModelError -------------------------------------------

# any text but lone surrogates (which no file can hold): control characters in a key or a
# name must come out escaped, the message on one line
TEXT = st.text(st.characters(exclude_categories=("Cs",)), max_size=8)

JUNK = st.one_of(
    st.none(), st.booleans(),
    st.integers(-(10**300), 10**300),                          # huge, but inside float range (see xfail above)
    st.floats(allow_nan=True, allow_infinity=True),
    TEXT,
    st.sampled_from(["", "nan", "inf", "1e999", "0x10", "15 deg", "wing", "stick", "C", "rod", "revolute", "[]"]),
    st.lists(st.one_of(st.integers(-5, 5), TEXT, st.none(), st.floats()), max_size=4),
    st.dictionaries(TEXT, st.integers(), max_size=2),
)


def _paths(node, prefix=()):
    """Every (path, container) below node: dict keys and list indices."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


def _mappings(node, prefix=()):
    if isinstance(node, dict):
        yield prefix
        for k, v in node.items():
            yield from _mappings(v, prefix + (k,))


def _get(d, path):
    for k in path:
        d = d[k]
    return d


@st.composite
def mutated_seeds(draw):
    d = copy.deepcopy(SEED_DATA)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "replace", "replace", "add"]))
        if kind == "add":
            where = draw(st.sampled_from(list(_mappings(d))))
            _get(d, where)["zz_" + draw(TEXT)] = draw(JUNK)
            continue
        paths = list(_paths(d))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _get(d, path[:-1])
        if kind == "delete":
            del parent[path[-1]]
        else:
            parent[path[-1]] = draw(JUNK)
    return d


def _outcome(text):
    """Model or ModelError; anything else fails the test."""
    try:
        return loads_text(text, "fuzz.yaml")
    except ModelError as e:
        assert str(e).startswith("fuzz.yaml"), str(e)
        assert "\n" not in str(e), str(e)
        return e


@FUZZ
@given(mutated_seeds())
def test_mutated_seed_gives_model_or_model_error(data):
    text = yaml.safe_dump(data, sort_keys=False)
    _outcome(text)


@FUZZ
@given(st.sampled_from(list(_mappings(SEED_DATA))), TEXT, JUNK)
def test_unknown_key_anywhere_is_a_model_error(where, key, value):
    d = copy.deepcopy(SEED_DATA)
    _get(d, where)["zz_" + key] = value
    with pytest.raises(ModelError) as e:
        loads_text(yaml.safe_dump(d, sort_keys=False), "fuzz.yaml")
    if where in [(), ("units",)] or (len(where) >= 2 and where[0] not in ("units",)):
        # a strict mapping (not a name -> entry table): the unknown key itself is named
        assert e.value.location == ".".join(map(str, where + ("zz_" + key,))), str(e.value)


REQUIRED = [("bodies",), ("bodies", "stick", "joint"), ("bodies", "stick", "joint", "type"),
            ("bodies", "idler", "joint", "parent"), ("bodies", "aileron_r", "joint", "origin"),
            ("bodies", "bellcrank_l", "joint", "axis"), ("points", "C", "body"), ("points", "D1", "at"),
            ("points", "B"), ("bodies", "aileron_l"), ("constraints", "CD", "between"), ("constraints", "EF", "type"),
            ("drivers", "roll_input", "motion"), ("drivers", "roll_input", "coordinate"),
            ("drivers", "roll_input", "motion", "type"), ("drivers", "roll_input", "motion", "frequency"),
            ("ground",)]


@FUZZ
@given(st.lists(st.sampled_from(REQUIRED), min_size=1, max_size=3, unique=True))
def test_deleting_required_keys_is_a_model_error(paths):
    d = copy.deepcopy(SEED_DATA)
    for p in paths:
        try:
            del _get(d, p[:-1])[p[-1]]
        except (KeyError, TypeError):
            pass                     # already gone with its parent
    with pytest.raises(ModelError):
        loads_text(yaml.safe_dump(d, sort_keys=False), "fuzz.yaml")


# text-level mutations of the seed file; explicit '!!int' / '!!float' tags are left out of the
# snippets because they hit a known bug (test_bad_explicit_tag_is_a_model_error)
SNIPPETS = st.sampled_from(["", " ", ":", ": ", "-", "- ", ",", "[", "]", "{", "}", "'", '"', "#", "&a ", "*a", "*b ",
                            "!!str ", "!!binary ", "|", ">", "%", "@", "`", "\t", "\n", "\n  ",
                            "null", "~", "yes", ".nan", "-.inf", "1e999", "0x", "2001-01-01", "a: b", "x: [1, 2]"])


@FUZZ
@given(st.data())
def test_text_mutations_of_the_seed_give_model_or_model_error(data):
    text = SEED_TEXT
    for _ in range(data.draw(st.integers(1, 3))):
        i = data.draw(st.integers(0, len(text)))
        j = min(len(text), i + data.draw(st.integers(0, 6)))
        text = text[:i] + data.draw(SNIPPETS) + text[j:]
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        node = None
    # non-scalar mapping keys hit a known bug (see test_complex_key_is_a_model_error)
    assume(node is None or not _has_collection_key(node))
    _outcome(text)


@FUZZ
@given(st.data())
def test_line_mutations_of_the_seed_give_model_or_model_error(data):
    lines = SEED_TEXT.splitlines()
    for _ in range(data.draw(st.integers(1, 3))):
        k = data.draw(st.integers(0, len(lines) - 1))
        op = data.draw(st.sampled_from(["delete", "duplicate", "dedent", "indent"]))
        if op == "delete":
            del lines[k]
        elif op == "duplicate":
            lines.insert(k, lines[k])
        elif op == "dedent":
            lines[k] = lines[k][2:]
        else:
            lines[k] = "  " + lines[k]
        if not lines:
            break
    _outcome("\n".join(lines) + "\n")


def _has_collection_key(node) -> bool:
    if isinstance(node, yaml.MappingNode):
        return any(not isinstance(k, yaml.ScalarNode) or _has_collection_key(v) for k, v in node.value)
    if isinstance(node, yaml.SequenceNode):
        return any(_has_collection_key(v) for v in node.value)
    return False


def test_fuzz_helpers_are_sound():
    """The mutation machinery reaches the nested entries it is meant to."""
    paths = list(_paths(SEED_DATA))
    assert ("bodies", "bellcrank_r", "joint", "axis", 2) in paths
    assert ("drivers", "roll_input", "motion") in list(_mappings(SEED_DATA))
    assert model_from_dict(copy.deepcopy(SEED_DATA)) == aerolink.load(SEED)


# ---- alias bombs ---------------------------------------------------------------------------

def billion_laughs(levels: int = 9, width: int = 9) -> str:
    """The classic alias bomb: each level a list of `width` aliases to the level below."""
    lines = ["a: &a [" + ", ".join(["x"] * width) + "]"]
    for i in range(1, levels):
        prev, cur = chr(ord("a") + i - 1), chr(ord("a") + i)
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * width) + "]")
    return "\n".join(lines) + "\n"


def test_alias_bomb_is_refused_before_it_expands(tmp_path):
    text = billion_laughs()
    assert len(text.encode()) < 4096          # a small file ...
    assert 9 ** 9 > aerolink.yamlio.MAX_NODES  # ... that expands to 9^9 scalars in its last list
    path = tmp_path / "bomb.yaml"
    path.write_text(text)
    with pytest.raises(ModelError) as e:
        load(path)
    assert f"expand to more than {aerolink.yamlio.MAX_NODES:,} nodes" in e.value.message
    assert e.value.source.startswith(f"{path}:")
    assert "\n" not in str(e.value)


def test_alias_bomb_in_a_model_entry_is_refused():
    """The bomb inside an entry pydantic would walk (and quote in its message)."""
    text = billion_laughs() + SEED_TEXT.replace("axis: [1, 0, 0]}", "axis: *i}", 1)
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert "expand to more than" in e.value.message


def test_alias_bomb_in_a_study_file_is_refused(tmp_path):
    from aerolink.study import load_study

    path = tmp_path / "study.yaml"
    path.write_text(billion_laughs() + "responses: *i\n")
    with pytest.raises(ModelError) as e:
        load_study(path)
    assert "expand to more than" in e.value.message and e.value.source.startswith(str(path))


def test_a_file_of_too_many_nodes_without_aliases_is_refused(monkeypatch):
    monkeypatch.setattr(aerolink.yamlio, "MAX_NODES", 10)
    text = "name: x\nbodies: [1, 2, 3, 4, 5, 6, 7, 8, 9]\n"        # 1 + 2 keys + 1 + 9 + 1 = 14 nodes
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.message == "the file holds more than 10 nodes" and e.value.source == "f.yaml:1"


def test_expanded_size_counts_every_node_of_the_expanded_tree(monkeypatch):
    # by hand: the list 'a' is 1 + 3 nodes; 'b' is 1 + 2 x 4 = 9; the root mapping is
    # 1 + 2 keys + 4 + 9 = 16 nodes, although only 1 + 2 + 4 + 1 = 8 are written
    text = "a: &a [x, x, x]\nb: [*a, *a]\n"
    monkeypatch.setattr(aerolink.yamlio, "MAX_NODES", 16)
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert "expand" not in e.value.message              # read, then refused as a model
    monkeypatch.setattr(aerolink.yamlio, "MAX_NODES", 15)
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.message == "YAML aliases expand to more than 15 nodes"
    assert e.value.source == "f.yaml:1"                  # the root mapping is the first node over


@pytest.mark.parametrize("text, line", [("name: &a [*a]\nbodies: {}\n", 1),
                                        ("name: x\nbodies: &b {a: {joint: *b}}\n", 2),
                                        ("bodies:\n  a: &j\n    joint: [1, *j]\n", 2)])   # the anchor
def test_recursive_alias_names_its_line(text, line):
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.source == f"f.yaml:{line}"
    assert "recursive alias" in e.value.message


def test_too_deep_nesting_is_a_model_error():
    with pytest.raises(ModelError) as e:
        loads_text("name: " + "[" * 5000 + "]" * 5000 + "\n", "f.yaml")
    assert e.value.source == "f.yaml" and "too deep" in e.value.message


# ---- merge keys ------------------------------------------------------------------------------

MERGE_BASE = """\
units: {length: m}
ground: wing
bodies:
  stick: &b {joint: {type: revolute, parent: wing, origin: [0, 0, 0], axis: [1, 0, 0]}}
"""


# (the tab's joint written with a merge key, the same joint written out by hand by the merge
# rules of https://yaml.org/type/merge.html: a key written in the mapping wins over a merged
# one; of a list of merged mappings, the earlier wins)
MERGES = [
    ("{<<: *j, min: -10}",                                   # a key the merge does not supply
     "{type: revolute, parent: wing, origin: [0, 0, 0], axis: [1, 0, 0], min: -10}"),
    ("{<<: *j, axis: [0, 1, 0]}",                            # a key the merge supplies too
     "{type: revolute, parent: wing, origin: [0, 0, 0], axis: [0, 1, 0]}"),
    ("{axis: [0, 1, 0], <<: *j}",                            # wherever the merge key stands
     "{type: revolute, parent: wing, origin: [0, 0, 0], axis: [0, 1, 0]}"),
    ("{<<: [*j, *k], axis: [0, 1, 0]}",                      # j's origin, k's min, the written axis
     "{type: revolute, parent: wing, origin: [0, 0, 0], axis: [0, 1, 0], min: -5}"),
    ("{<<: [*k, *j]}",
     "{type: revolute, parent: wing, origin: [0, 1, 0], axis: [0, 0, 1], min: -5}"),
]


@pytest.mark.parametrize("entry, expanded", MERGES)
def test_merge_key_with_an_override_is_read(entry, expanded):
    text = """\
units: {length: m}
ground: wing
bodies:
  stick: {joint: &j {type: revolute, parent: wing, origin: [0, 0, 0], axis: [1, 0, 0]}}
  idler: {joint: &k {type: revolute, parent: wing, origin: [0, 1, 0], axis: [0, 0, 1], min: -5}}
  tab: {joint: ENTRY}
"""
    m = loads_text(text.replace("ENTRY", entry))
    assert m == loads_text(text.replace("ENTRY", expanded).replace("&j ", "").replace("&k ", ""))


def test_merged_mapping_with_its_own_override_read_after_its_user(tmp_path):
    """PyYAML builds the entries of a list after the mappings beside it, so the merged
    mapping '&a' (which itself overrides a merged key) is flattened first by its user.
    (PyYAML 6.0.4's own safe_load reads later.x as 1.)"""
    from pydantic import BaseModel

    class Doc(BaseModel):
        base: dict
        items: list
        later: dict

    text = "base: &base {x: 1, y: 1}\nitems:\n  - &a {<<: *base, x: 2}\nlater: {<<: *a, y: 3}\n"
    path = tmp_path / "doc.yaml"
    path.write_text(text)
    doc = aerolink.yamlio.load_validated(path, Doc)
    assert doc.model_dump() == {"base": {"x": 1, "y": 1}, "items": [{"x": 2, "y": 1}], "later": {"x": 2, "y": 3}}


@pytest.mark.parametrize("entry", ["{<<: *j, axis: [0, 1, 0], axis: [0, 0, 1]}",
                                   "{axis: [0, 1, 0], <<: *j, axis: [0, 0, 1]}"])
def test_a_key_written_twice_beside_a_merge_is_a_duplicate(entry):
    text = MERGE_BASE.replace("{joint: {", "{joint: &j {") + f"  tab: {{joint: {entry}}}\n"
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert "duplicate key 'axis'" in e.value.message
    assert e.value.source == f"f.yaml:{line_of(text, '^  tab:')}"


def test_error_in_a_merged_entry_names_a_line():
    text = MERGE_BASE + "  tab: {<<: *b, colour: red}\n"
    with pytest.raises(ModelError) as e:
        loads_text(text, "f.yaml")
    assert e.value.location == "bodies.tab.colour"
    assert e.value.source == f"f.yaml:{line_of(text, '^  tab:')}"


# ---- names -----------------------------------------------------------------------------------

@pytest.mark.parametrize("bad", ["q:S", "'a b'", "1st", "_x", "a.b", "'é'"])
def test_bad_point_name_has_the_line_of_its_key(bad):
    text = BLOCK.replace("  G:\n", f"  {bad}:\n")
    with pytest.raises(ModelError) as e:
        loads_text(text, "crank.yaml")
    name = yaml.safe_load(bad)
    assert e.value.location == f"points.{name}"
    assert e.value.source == f"crank.yaml:{line_of(text, '^  ' + re.escape(bad) + ':')}"
    assert "must start with a letter" in e.value.message


def test_location_through_a_key_with_dots_finds_its_line(tmp_path):
    """Study parameters are keyed by dotted paths ('points.C.at'); a problem inside one
    is reported at its own line, not at the line of 'parameters'."""
    from aerolink.study import load_study

    text = """\
samples: 40
travel: {driver: roll_input, from: -10, to: 10, steps: 21}
parameters:
  points.C.at: {tolerance: 0.3}
  points.C:
    tolerance: 0.1
  points.C.at.x:
    tolerance: -1
responses: ["q:aileron_r@10"]
"""
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(ModelError) as e:
        load_study(path)
    assert e.value.location == "parameters.points.C.at.x.tolerance"
    assert e.value.source == f"{path}:{line_of(text, 'tolerance: -1')}"


# ---- study and optimisation files --------------------------------------------------------------

STUDY_TEXT = """\
# a tolerance study of the seed
samples: 40
seed: 3
travel:
  driver: roll_input
  from: -10
  to: 10
  steps: 21
parameters:
  points.C.at: {tolerance: 0.3}
responses: ["q:aileron_r@10"]
"""

OPT_TEXT = """\
driver: roll_input
variables:
  points.C.at.x: {min: -70, max: -30}
  points.C.at.y: {min: 2540, max: 2580}
targets:
  - {response: "q:aileron_r@15", value: -20}
"""


def _loaders():
    from aerolink.optimize import load_opt
    from aerolink.study import load_study

    return {"study": (load_study, STUDY_TEXT), "optimize": (load_opt, OPT_TEXT)}


@pytest.mark.parametrize("kind", ["study", "optimize"])
def test_study_and_optimisation_files_are_read(tmp_path, kind):
    read, text = _loaders()[kind]
    path = tmp_path / "f.yaml"
    path.write_text(text)
    f = read(path)
    if kind == "study":
        assert (f.samples, f.travel.driver, f.travel.from_, f.travel.steps) == (40, "roll_input", -10.0, 21)
    else:
        assert f.variables["points.C.at.y"].max == 2580.0 and f.targets[0].value == -20.0


@pytest.mark.parametrize("kind", ["study", "optimize"])
def test_study_file_not_utf8(tmp_path, kind):
    read, text = _loaders()[kind]
    path = tmp_path / "latin1.yaml"
    raw = text.replace("roll_input", "roll_\xefnput").encode("latin-1")
    path.write_bytes(raw)
    with pytest.raises(ModelError) as e:
        read(path)
    line = raw[:raw.index(b"\xef")].count(b"\n") + 1
    assert e.value.source == f"{path}:{line}"
    assert "cannot read the file" in e.value.message and "UTF-8" in e.value.message


@pytest.mark.parametrize("kind", ["study", "optimize"])
def test_study_file_missing_directory_empty(tmp_path, kind):
    read, _ = _loaders()[kind]
    for path, fragment in [(tmp_path / "nothere.yaml", "no such file"), (tmp_path, "directory"),
                           (tmp_path / "empty.yaml", "empty")]:
        if path.name == "empty.yaml":
            path.write_text("# nothing yet\n")
        with pytest.raises(ModelError) as e:
            read(path)
        assert e.value.source == str(path) and fragment in e.value.message, str(e.value)


@pytest.mark.parametrize("kind, old, new, location, pattern", [
    ("study", "steps: 21", "steps: 1", "travel.steps", r"steps: 1"),
    ("study", "  to: 10\n", "", "travel.to", r"^travel:"),
    ("study", "seed: 3", "seed: 3\ncolour: red", "colour", r"^colour"),
    ("study", "{tolerance: 0.3}", "{tolerance: 0.3, distribution: lognormal}", "parameters.points.C.at",
     r"points\.C\.at:"),
    ("optimize", "{min: 2540, max: 2580}", "{min: 2580, max: 2540}", "variables.points.C.at.y", r"points\.C\.at\.y:"),
    ("optimize", "value: -20}", "value: twenty}", "targets.0.value", r"value: twenty"),
    ("optimize", "driver: roll_input", "driver: 'roll input'", "driver", r"^driver"),
])
def test_study_file_errors_have_file_and_line(tmp_path, kind, old, new, location, pattern):
    read, text = _loaders()[kind]
    assert old in text
    text = text.replace(old, new)
    path = tmp_path / "f.yaml"
    path.write_text(text)
    with pytest.raises(ModelError) as e:
        read(path)
    assert e.value.location == location, str(e.value)
    assert str(e.value).startswith(f"{path}:{line_of(text, pattern)}: {location}: "), str(e.value)


def test_study_file_syntax_error_has_its_line(tmp_path):
    from aerolink.study import load_study

    text = STUDY_TEXT.replace("responses: [", "responses: [[")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(ModelError) as e:
        load_study(path)
    assert e.value.source.startswith(f"{path}:")
    assert "YAML syntax error" in e.value.message


# ---- writing a changed model back into its file ------------------------------------------------

def _comments(text: str) -> list[str]:
    """The comments of a file, as written (a '#' after a space, to the end of the line)."""
    return [m.group(0) for m in re.finditer(r"(?:^|(?<=\s))#.*$", text, flags=re.M)]


def _changed(d: dict, path: tuple, value) -> dict:
    """A deep copy of `d` with the entry at `path` set to `value`."""
    d = copy.deepcopy(d)
    _get(d, path[:-1])[path[-1]] = value
    return d


import difflib  # noqa: E402


def _diff(a: str, b: str) -> list[str]:
    return [ln for ln in difflib.ndiff(a.splitlines(), b.splitlines()) if ln[:1] in "+-"]


# update_text edits the text in place when it can, and otherwise goes through ruamel.yaml's
# round trip; the tests below that do not depend on the route run through both
ROUTES = ["in place", "round trip"]


def rewrite(route: str, text: str, model) -> str:
    old, new = loads_text(text).to_dict(), model.to_dict()
    if route == "in place":
        out = aerolink.yamlio._edit_in_place(text, old, new)
        assert out is not None, "expected an edit in place"
        return out
    return aerolink.yamlio._round_trip(text, old, new)


def test_update_text_of_the_seed_changes_only_the_changed_values():
    m = load(SEED)
    d = m.to_dict()
    d["constraints"]["CD"]["length"] = 655.25                       # a rod the file leaves at its design length
    d["points"]["C"]["at"] = [-50.5, 2561.284, -120.0]
    d["bodies"]["aileron_r"]["joint"]["axis"] = [0.0, 1.0, 0.01]
    new = model_from_dict(d)
    text = update_text(SEED_TEXT, new)
    assert loads_text(text) == new
    old_ar, new_ar = (f"  aileron_r:   {{joint: {{type: revolute, parent: wing, origin: [600, 2580, 0], "
                      f"axis: {axis}, min: -20, max: 15}}," for axis in ("[0, 1, 0]", "[0, 1, 0.01]"))
    assert _diff(SEED_TEXT, text) == [
        "- " + old_ar, "+ " + new_ar,
        "-   C:  {body: bellcrank_r, at: [-51.423, 2561.284, -120]}",
        "+   C:  {body: bellcrank_r, at: [-50.5, 2561.284, -120]}",
        "-   CD:   {type: rod, between: [C, D]}",
        "+   CD:   {type: rod, between: [C, D], length: 655.25}"]


@pytest.mark.parametrize("route", ROUTES)
def test_update_text_keeps_comments_and_leaves_defaults_out(route):
    m = load(SEED)
    d = m.to_dict()
    d["constraints"]["CD"]["length"] = 655.25
    d["points"]["C"]["at"] = [-50.5, 2561.284, -120.0]
    new = model_from_dict(d)
    text = rewrite(route, SEED_TEXT, new)
    assert loads_text(text) == new
    assert _comments(text) == _comments(SEED_TEXT) and len(_comments(SEED_TEXT)) > 10
    assert yaml.safe_load(text)["constraints"]["CD"] == {"type": "rod", "between": ["C", "D"], "length": 655.25}
    assert "restitution" not in text and "offset" not in text


@pytest.mark.parametrize("route", ROUTES)
def test_update_text_changes_only_the_changed_lines(route):
    """In a block-style file every other line is kept byte for byte, by either route."""
    m = loads_text(BLOCK)
    d = m.to_dict()
    d["constraints"]["link"]["length"] = 2.125
    d["points"]["P"]["at"] = [1.0, 0.0, 0.25]
    new = model_from_dict(d)
    text = rewrite(route, BLOCK, new)
    assert loads_text(text) == new
    assert _diff(BLOCK, text) == ["-     at: [1, 0, 0]", "+     at: [1, 0, 0.25]",
                                  "-     length: 2", "+     length: 2.125"]


def test_update_text_adds_and_removes_keys():
    """Keys gone and keys added to block mappings: the round trip."""
    m = loads_text(BLOCK)
    d = m.to_dict()
    del d["constraints"]["link"]["length"]                          # back to the design distance, 2
    d["bodies"]["crank"]["joint"] |= {"min": -30.0, "max": 30.0}     # new keys
    d["points"]["Q"] = {"body": "crank", "at": [0.5, 0.0, 0.0]}        # a new entry
    new = model_from_dict(d)
    assert aerolink.yamlio._edit_in_place(BLOCK, m.to_dict(), d) is None
    text = update_text(BLOCK, new)
    assert loads_text(text) == new
    assert "length: 2\n" not in text and _comments(text) == _comments(BLOCK)


@pytest.mark.parametrize("route", ROUTES)
def test_update_text_adds_keys_to_flow_mappings(route):
    text = SEED_TEXT + "loads: {}   # none yet\n"
    d = load(SEED).to_dict()
    d["bodies"]["stick"]["joint"]["min"] = -40.0                    # a key the file leaves out
    d["loads"]["push"] = {"body": "stick", "point": "grip", "force": [10.0, 0.0, 0.0]}
    d["units"]["force"] = "lbf"
    new = model_from_dict(d)
    out = rewrite(route, text, new)
    assert loads_text(out) == new and "# none yet" in out
    if route == "in place":
        assert _diff(text, out) == [
            "- units: {length: mm, angle: deg, force: N, mass: kg}   # optional; defaults; also m, in, rad, lbf, lb",
            "+ units: {length: mm, angle: deg, force: lbf, mass: kg}   # optional; defaults; also m, in, rad, lbf, lb",
            "-   stick:       {joint: {type: revolute, parent: wing, origin: [0, 0, 0], axis: [1, 0, 0]},",
            "+   stick:       {joint: {type: revolute, parent: wing, origin: [0, 0, 0], axis: [1, 0, 0], min: -40.0},",
            "- loads: {}   # none yet",
            "+ loads: {push: {body: stick, point: grip, force: [10.0, 0.0, 0.0]}}   # none yet"]


@pytest.mark.parametrize("route", ROUTES)
@pytest.mark.parametrize("value", [1e-20, 1e16, -2.5e-300, 0.1 + 0.2])
def test_update_text_writes_floats_yaml_reads_back(route, value):
    """ruamel.yaml writes 1e-20, which YAML 1.1 (PyYAML, the reader) takes for a string."""
    d = loads_text(BLOCK).to_dict()
    d["points"]["P"]["at"] = [1.0, value, 0.0]
    new = model_from_dict(d)
    assert loads_text(rewrite(route, BLOCK, new)).points["P"].at == (1.0, value, 0.0)


@pytest.mark.parametrize("route", ROUTES)
@pytest.mark.parametrize("name", ["yes", "on", "null", "1:30", "x # y", "a: b", "", "tab\there"])
def test_update_text_quotes_strings_yaml_would_misread(route, name):
    d = loads_text(BLOCK).to_dict() | {"name": name}
    new = model_from_dict(d)
    assert loads_text(rewrite(route, BLOCK, new)).name == name


@pytest.mark.parametrize("name", ["yes", "on", "Off", "null", "true", "n"])
def test_update_text_quotes_new_keys_yaml_would_misread(name):
    """A new point named 'yes' is a key YAML 1.1 reads unquoted as a boolean."""
    for text in (BLOCK, SEED_TEXT):                                 # a block and a flow 'points'
        d = loads_text(text).to_dict()
        d["points"][name] = {"body": d["points"]["P" if "P" in d["points"] else "A"]["body"], "at": [0.5, 0.0, 0.0]}
        new = model_from_dict(d)
        assert loads_text(update_text(text, new)) == new


ALIASED = """\
# hinges share an axis and an origin
units: {length: m}
bodies:
  a: &hinge {joint: {type: revolute, parent: ground, origin: &o [0, 0, 0], axis: &z [0, 0, 1]}}  # first
  b: {joint: {type: revolute, parent: a, origin: [1, 0, 0], axis: *z}}
  c: {<<: *hinge}
points:
  P: {body: b, at: [2, 0, 0]}   # tip
  G: {body: ground, at: *o}
"""


@pytest.mark.parametrize("path, value", [
    (("bodies", "a", "joint", "origin"), [0.5, 0.0, 0.0]),      # inside a mapping merged into 'c'
    (("bodies", "b", "joint", "axis"), [0.0, 1.0, 0.0]),         # an alias of a's axis
    (("bodies", "c", "joint", "origin"), [0.0, 0.0, 3.0]),       # inside the merged mapping
    (("points", "G", "at"), [0.0, 0.0, 7.0]),                    # an alias of a's origin
])
def test_update_text_changes_one_use_of_a_shared_value(path, value):
    m = loads_text(ALIASED)
    new = model_from_dict(_changed(m.to_dict(), path, value))
    text = update_text(ALIASED, new)
    assert loads_text(text) == new                                     # the other uses keep their value
    assert "# tip" in text and "# hinges share" in text


def test_update_text_of_an_unchanged_model_is_the_text_itself():
    assert update_text(BLOCK, loads_text(BLOCK)) == BLOCK
    assert loads_text(update_text(SEED_TEXT, load(SEED))) == load(SEED)


def test_update_text_refuses_a_text_that_is_not_a_model():
    with pytest.raises(ModelError):
        update_text("bodies: {}\n", loads_text(BLOCK))


NUM = st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False)


@FUZZ
@given(valid_model_dicts(), st.data())
def test_update_text_round_trips_generated_changes(data, draw):
    """A file with comments, its numbers changed at random: the written text reads back as
    the changed model and keeps every comment."""
    m = model_from_dict(copy.deepcopy(data))
    plain = dumps(m)
    text = "".join(f"# before {ln.split(':')[0]}\n{ln}\n" if not ln.startswith(" ") else ln + "\n"
                   for ln in plain.splitlines())
    assume(yaml.safe_load(text) == yaml.safe_load(plain))
    d = m.to_dict()
    for p in d.get("points", {}).values():
        if draw.draw(st.booleans()):
            p["at"] = draw.draw(st.lists(NUM, min_size=3, max_size=3))
    for c in d.get("constraints", {}).values():
        if c["type"] == "rod" and draw.draw(st.booleans()):
            c["length"] = draw.draw(st.floats(1e-3, 1e4))
    for b in d["bodies"].values():
        if "origin" in b["joint"] and draw.draw(st.booleans()):
            b["joint"]["origin"] = draw.draw(st.lists(NUM, min_size=3, max_size=3))
    try:
        new = model_from_dict(d)
    except ModelError:
        assume(False)
    for out in (update_text(text, new), rewrite("round trip", text, new)):
        assert loads_text(out) == new
        assert _comments(out) == _comments(text)
