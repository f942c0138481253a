"""Model files in YAML: errors with file and line, duplicate keys, round trips, fuzzing.

Properties (issue 2, sec. 1 and 5): a file read back equals the file written;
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
from aerolink import ModelError, dumps, load, loads, model_from_dict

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
        loads("bodies: [")
    assert str(e.value).startswith("<string>")


def test_duplicate_body_is_rejected_with_its_line():
    text = SEED_TEXT.replace("  idler:       {joint", "  stick:       {joint")
    with pytest.raises(ModelError) as e:
        loads(text, "aileron.yaml")
    first, dup = line_of(text, r"^  stick:", 0), line_of(text, r"^  stick:", 1)
    assert e.value.source == f"aileron.yaml:{dup}"
    assert "duplicate" in e.value.message and "'stick'" in e.value.message
    assert f"line {first}" in e.value.message


def test_duplicate_key_inside_a_flow_mapping():
    text = SEED_TEXT.replace("{body: stick, at: [-80, 0, -120]}", "{body: stick, at: [-80, 0, -120], body: idler}")
    with pytest.raises(ModelError) as e:
        loads(text, "f.yaml")
    assert e.value.source == f"f.yaml:{line_of(text, r'^  A:')}"
    assert "'body'" in e.value.message


def test_duplicate_key_in_block_style():
    text = (DATA / "crank_block.yaml").read_text()
    lines = text.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.strip().startswith("axis:"))
    dup = lines[:i + 1] + [lines[i]] + lines[i + 1:]
    with pytest.raises(ModelError) as e:
        loads("\n".join(dup) + "\n", "crank.yaml")
    assert e.value.source == f"crank.yaml:{i + 2}"
    assert f"first defined on line {i + 1}" in e.value.message


def test_duplicate_top_level_key():
    text = SEED_TEXT + "name: again\n"
    with pytest.raises(ModelError) as e:
        loads(text, "f.yaml")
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
        loads(text, "crank.yaml")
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
    m = loads(BLOCK, "crank.yaml")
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
    m = loads(text)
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
    assert loads(merged) == loads(expanded)


def test_reader_error_is_one_line():
    with pytest.raises(ModelError) as e:
        loads("name: \x00\n", "f.yaml")
    assert str(e.value).startswith("f.yaml")
    assert "\n" not in str(e.value)


def test_recursive_alias_is_a_model_error():
    with pytest.raises(ModelError) as e:
        loads("name: &a [*a]\nbodies: {}\n", "f.yaml")
    assert e.value.source.startswith("f.yaml")


@pytest.mark.parametrize("text", ["? [a, b]\n: 1\n", "bodies: {[E, F]: 1}\n"], ids=["block", "flow"])
def test_complex_key_is_a_model_error(text):
    with pytest.raises(ModelError):
        loads(text, "f.yaml")


def test_huge_integer_literal_is_a_model_error():
    text = re.sub(r"amplitude: [0-9.]+", "amplitude: 1" + "0" * 400, SEED_TEXT)
    with pytest.raises(ModelError) as e:
        loads(text, "f.yaml")
    assert e.value.location == "drivers.roll_input.motion.amplitude"


@pytest.mark.parametrize("tagged", ["!!int fifteen", "!!float fifteen", "!!int 0x", "!!bool maybe",
                                    "!!timestamp tomorrow", "!!map [1]"])
def test_bad_explicit_tag_is_a_model_error(tagged):
    text = re.sub(r"amplitude: [0-9.]+", "amplitude: " + tagged, SEED_TEXT)
    with pytest.raises(ModelError) as e:
        loads(text, "f.yaml")
    assert e.value.source == f"f.yaml:{line_of(text, 'amplitude')}"


# ---- round trips ---------------------------------------------------------------------------

def test_round_trip_seed():
    m = load(SEED)
    text = dumps(m)
    assert loads(text) == m
    assert dumps(loads(text)) == text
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
    back = loads(text)
    assert back == m
    assert dumps(back) == text
    assert model_from_dict(m.to_dict()) == m


# ---- fuzzing: malformed files end in ModelError -------------------------------------------

# printable text only: a control character in a key or a name is echoed raw into the message
# (a multi-line error); that corner is noted in the report, not fuzzed
TEXT = st.text(st.characters(exclude_categories=("Cc", "Cs")), max_size=8)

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
        return loads(text, "fuzz.yaml")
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
        loads(yaml.safe_dump(d, sort_keys=False), "fuzz.yaml")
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
        loads(yaml.safe_dump(d, sort_keys=False), "fuzz.yaml")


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
