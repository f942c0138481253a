"""Structural analysis: Table 1, Grubler-Kutzbach, true mobility, redundant equations.

Reference values:
- seed model: the paper's Table 1 (docs/references.md "Mobility checks"):
  6 revolutes x 5 + 5 SS rods x 1 = 35 equations, M = 6 (7 - 1) - 35 = 1;
- planar four-bar of four revolutes built in 3-D: Grubler 6*3 - 4*5 = -2, mobility 1,
  three redundant equations (docs/references.md);
- Bricard linkage (IFToMM A04, EXUDYN bricardMechanism.py geometry, docs/references.md):
  Grubler 0, mobility 1, one redundant equation;
- hand counts for the small actuator and driver cases below.
"""
from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings

import aerolink
from aerolink import ModelBuilder, check, model_from_dict
from aerolink.structure import block_order

from test_yamlio import valid_model_dicts

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "examples" / "aileron.yaml"
DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="module")
def seed():
    return aerolink.load(SEED)


@pytest.fixture(scope="module")
def seed_data():
    return yaml.safe_load(SEED.read_text())


# ---- the seed linkage: the paper's Table 1 ----------------------------------------------

# (i, j, type, equations, name): bodies numbered as in Table 1, wing = 1, stick = 2, ...
TABLE_1 = [
    (1, 2, "R", 5, "stick"), (1, 3, "R", 5, "idler"), (1, 4, "R", 5, "bellcrank_r"),
    (1, 5, "R", 5, "aileron_r"), (1, 6, "R", 5, "bellcrank_l"), (1, 7, "R", 5, "aileron_l"),
    (2, 3, "SS", 1, "EF"), (2, 4, "SS", 1, "AB"), (3, 6, "SS", 1, "A1B1"),
    (4, 5, "SS", 1, "CD"), (6, 7, "SS", 1, "C1D1"),
]


def test_seed_summary(seed):
    st = check(seed).to_dict()
    assert st["constraint_count"] == 35
    assert st["gruebler"] == 6 * (7 - 1) - 35 == 1
    assert st["mobility"] == 1
    assert st["redundant"] == []
    assert st["dof_with_drivers"] == 0
    assert st["conflicting_drivers"] == []


def test_seed_to_dict_keys_and_json(seed):
    d = check(seed).to_dict()
    for key in ("table", "constraint_count", "gruebler", "mobility", "redundant", "dof_with_drivers", "blocks"):
        assert key in d
    assert json.loads(json.dumps(d)) == d


def test_seed_table_matches_table_1(seed):
    table = check(seed).to_dict()["table"]
    assert len(table) == 11
    got = sorted((r["i"], r["j"], r["type"], r["equations"]) for r in table)
    assert got == sorted((i, j, t, e) for i, j, t, e, _ in TABLE_1)
    assert sum(r["equations"] for r in table) == 35
    by_name = {r["name"]: r for r in table}
    for i, j, t, e, name in TABLE_1:
        assert (by_name[name]["i"], by_name[name]["j"]) == (i, j)


def test_seed_table_locations(seed):
    rows = {r["name"]: r for r in check(seed).to_dict()["table"]}
    for rod, (p, q) in {"EF": ("E", "F"), "AB": ("A", "B"), "CD": ("C", "D"), "A1B1": ("A1", "B1"),
                        "C1D1": ("C1", "D1")}.items():
        assert p in rows[rod]["location"] and q in rows[rod]["location"]
    # the revolute rows give the joint origin
    assert "2500" in rows["bellcrank_r"]["location"] and "-120" in rows["bellcrank_r"]["location"]
    assert rows["stick"]["body_i"] == "wing" and rows["CD"]["body_j"] == "aileron_r"


def test_seed_blocks_are_five_closures_and_the_driver(seed):
    blocks = check(seed).to_dict()["blocks"]
    assert len(blocks) == 6
    assert all(len(b["equations"]) == 1 and len(b["unknowns"]) == 1 for b in blocks)
    solves = {b["equations"][0]: b["unknowns"][0] for b in blocks}
    # docs/references.md: EF: 2->3, AB: 2->4, CD: 4->5, A1B1: 3->6, C1D1: 6->7
    assert solves == {"roll_input": "stick", "EF": "idler", "AB": "bellcrank_r", "CD": "aileron_r",
                      "A1B1": "bellcrank_l", "C1D1": "aileron_l"}
    order = [b["equations"][0] for b in blocks]
    assert order[0] == "roll_input"
    assert order.index("EF") < order.index("A1B1") < order.index("C1D1")
    assert order.index("AB") < order.index("CD")


def test_seed_text_and_pandas(seed):
    st = check(seed)
    text = str(st)
    assert "35" in text and "= 1" in text
    assert len(st.to_pandas()) == 11


def test_seed_without_drivers_has_one_free_dof(seed_data):
    d = copy.deepcopy(seed_data)
    del d["drivers"]
    st = check(model_from_dict(d)).to_dict()
    assert st["mobility"] == 1
    assert st["dof_with_drivers"] == st["mobility"] == 1
    assert st["conflicting_drivers"] == []


def test_driver_on_a_determined_coordinate_conflicts(seed_data):
    """The idler follows the stick through EF, so driving it as well over-determines it."""
    d = copy.deepcopy(seed_data)
    d["drivers"]["idler_drive"] = {"coordinate": "idler", "motion": {"type": "constant", "value": 0}}
    st = check(model_from_dict(d)).to_dict()
    assert st["conflicting_drivers"] == ["idler_drive"]
    assert st["mobility"] == 1
    assert st["dof_with_drivers"] == 0


def test_rod_actuator_in_the_seed(seed_data):
    """EF driven instead of the stick: stick and idler come apart (each drives one wing), so
    M = 2 with EF free (34 equations), and the actuator fixes one of them."""
    d = copy.deepcopy(seed_data)
    d["drivers"] = {"act": {"constraint": "EF", "motion": {"type": "sine", "amplitude": 2, "frequency": 1}}}
    st = check(model_from_dict(d)).to_dict()
    row = next(r for r in st["table"] if r["name"] == "EF")
    assert row["equations"] == 0
    assert st["constraint_count"] == 34
    assert st["gruebler"] == 2
    assert st["mobility"] == 2
    assert st["dof_with_drivers"] == 1


# ---- a crank swung by a linear actuator (hand count) ------------------------------------

def actuated_crank(driven: bool):
    b = ModelBuilder("actuated crank", units={"length": "m"})
    b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 0, 1])
    b.add_point("P", "crank", [1, 0, 0])
    b.add_point("G", "ground", [1, 2, 0])
    b.add_rod("jack", "P", "G")
    if driven:
        b.add_driver("stroke", {"type": "sine", "amplitude": 0.1, "frequency": 1}, constraint="jack")
    return b.build()


def test_actuator_counts_as_free():
    st = check(actuated_crank(True)).to_dict()
    row = next(r for r in st["table"] if r["name"] == "jack")
    assert row["equations"] == 0
    assert st["constraint_count"] == 5
    assert st["gruebler"] == 6 * 1 - 5 == 1
    assert st["mobility"] == 1            # the rod's length is free until the driver acts
    assert st["dof_with_drivers"] == 0
    assert st["redundant"] == [] and st["conflicting_drivers"] == []


def test_same_rod_without_actuator_locks_the_crank():
    st = check(actuated_crank(False)).to_dict()
    row = next(r for r in st["table"] if r["name"] == "jack")
    assert (row["type"], row["equations"]) == ("SS", 1)
    assert st["constraint_count"] == 6
    assert st["gruebler"] == 0
    assert st["mobility"] == 0
    assert st["dof_with_drivers"] == 0


# ---- planar four-bar of revolute joints built in 3-D ------------------------------------

B_POINT = (2.512376, 2.639502, 0.0)       # data/four_bar.yaml: the published case at theta1 = pi/2


def four_bar(driver: bool = True, second_driver: bool = False):
    b = ModelBuilder("planar four-bar in 3-D", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 0, 1])
    b.add_revolute("coupler", origin=[0, 1, 0], axis=[0, 0, 1], parent="crank")
    b.add_revolute("rocker", origin=[2, 0.5, 0], axis=[0, 0, 1])
    b.add_point("B_coupler", "coupler", B_POINT)
    b.add_point("B_rocker", "rocker", B_POINT)
    b.add_revolute_closure("B", "B_coupler", "B_rocker", axis=[0, 0, 1])
    if driver:
        b.add_driver("crank_input", {"type": "sine", "amplitude": 0.2, "frequency": 1}, coordinate="crank")
    if second_driver:
        b.add_driver("rocker_input", {"type": "constant", "value": 0}, coordinate="rocker")
    return b.build()


def test_four_bar_file_is_the_built_model():
    assert aerolink.load(DATA / "four_bar.yaml") == four_bar()


def test_four_bar_geometry_is_the_published_case():
    """Link lengths of the drawn position: crank 1, coupler 3, rocker 2.2 (docs/references.md)."""
    assert math.dist((0, 1, 0), B_POINT) == pytest.approx(3.0, abs=2e-6)
    assert math.dist((2, 0.5, 0), B_POINT) == pytest.approx(2.2, abs=2e-6)


def test_four_bar_mobility_and_redundancy():
    st = check(four_bar()).to_dict()
    assert st["constraint_count"] == 4 * 5
    assert st["gruebler"] == 6 * 3 - 20 == -2
    assert st["mobility"] == 1
    assert len(st["redundant"]) == 3
    assert {r["constraint"] for r in st["redundant"]} == {"B"}
    assert st["dof_with_drivers"] == 0
    assert sorted(r["type"] for r in st["table"]) == ["R"] * 4


def test_four_bar_without_driver():
    st = check(four_bar(driver=False)).to_dict()
    assert st["mobility"] == 1
    assert st["dof_with_drivers"] == st["mobility"]


def test_four_bar_two_drivers_conflict():
    st = check(four_bar(second_driver=True)).to_dict()
    assert st["conflicting_drivers"] == ["rocker_input"]
    assert st["dof_with_drivers"] == 0


# ---- Bricard linkage ---------------------------------------------------------------------

L = 1.0
BRICARD_JOINTS = [((0, 0, 0), (0, 1, 0)), ((L, 0, 0), (0, 0, 1)), ((L, -L, 0), (1, 0, 0)),
                  ((L, -L, L), (0, 1, 0)), ((0, -L, L), (0, 0, 1)), ((0, 0, L), (1, 0, 0))]


def bricard(driver: bool = False):
    b = ModelBuilder("Bricard linkage", units={"length": "m"})
    parent = None
    for k, (origin, axis) in enumerate(BRICARD_JOINTS[:5]):
        b.add_revolute(f"link{k + 1}", origin=origin, axis=axis, parent=parent)
        parent = f"link{k + 1}"
    origin, axis = BRICARD_JOINTS[5]
    b.add_point("J6_link5", "link5", origin)
    b.add_point("J6_ground", "ground", origin)
    b.add_revolute_closure("J6", "J6_link5", "J6_ground", axis=axis)
    if driver:
        b.add_driver("input", {"type": "smooth_ramp", "from": 0, "to": 30, "duration": 1}, coordinate="link1")
    return b.build()


def test_bricard_links_are_one_metre():
    pts = [j[0] for j in BRICARD_JOINTS]
    for a, b in zip(pts, pts[1:] + pts[:1]):
        assert math.dist(a, b) == pytest.approx(L)


def test_bricard_mobility_and_redundancy():
    st = check(bricard()).to_dict()
    assert st["constraint_count"] == 6 * 5
    assert st["gruebler"] == 6 * 5 - 30 == 0
    assert st["mobility"] == 1
    assert len(st["redundant"]) == 1
    assert st["redundant"][0]["constraint"] == "J6"
    assert st["dof_with_drivers"] == st["mobility"] == 1


def test_bricard_with_a_driver():
    st = check(bricard(driver=True)).to_dict()
    assert st["dof_with_drivers"] == 0
    assert st["conflicting_drivers"] == []


# ---- table types and counts for the other joints -----------------------------------------

def test_prismatic_fixed_and_spherical_rows():
    b = ModelBuilder("mixed", units={"length": "m"})
    b.add_prismatic("slider", axis=[1, 0, 0])
    b.add_fixed("bracket", parent="slider")
    b.add_revolute("arm", origin=[0, 0, 0], axis=[0, 0, 1], parent="bracket")
    b.add_point("P", "arm", [1, 0, 0])
    b.add_point("G", "ground", [1, 0, 0])
    b.add_spherical("ball", "P", "G")
    st = check(b.build()).to_dict()
    rows = {r["name"]: r for r in st["table"]}
    assert (rows["slider"]["type"], rows["slider"]["equations"]) == ("P", 5)
    assert rows["bracket"]["equations"] == 6
    assert (rows["arm"]["type"], rows["arm"]["equations"]) == ("R", 5)
    assert (rows["ball"]["type"], rows["ball"]["equations"]) == ("S", 3)
    assert st["constraint_count"] == 5 + 6 + 5 + 3
    assert st["gruebler"] == 6 * 3 - 19 == -1
    # slider x and arm angle against a point fixed in x, y, z: the ball fixes both
    # (the z row is redundant: nothing moves P out of the plane)
    assert st["mobility"] == 0
    assert len(st["redundant"]) == 1 and st["redundant"][0]["constraint"] == "ball"


# ---- invariants on generated models -------------------------------------------------------

CLOSURE_EQUATIONS = {"rod": 1, "spherical": 3, "revolute": 5}
TREE_EQUATIONS = {"revolute": 5, "prismatic": 5, "fixed": 6}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_model_dicts())
def test_counts_on_generated_models(data):
    m = model_from_dict(data)
    st = check(m).to_dict()
    actuated = {d["constraint"] for d in data.get("drivers", {}).values() if "constraint" in d}
    closure = sum(0 if name in actuated else CLOSURE_EQUATIONS[c["type"]]
                  for name, c in data.get("constraints", {}).items())
    tree = sum(TREE_EQUATIONS[b["joint"]["type"]] for b in data["bodies"].values())
    n = sum(b["joint"]["type"] != "fixed" for b in data["bodies"].values())
    nb = len(data["bodies"]) + 1
    assert len(st["table"]) == len(data["bodies"]) + len(data.get("constraints", {}))
    assert st["constraint_count"] == tree + closure
    assert st["gruebler"] == 6 * (nb - 1) - (tree + closure)
    assert 0 <= st["mobility"] <= n
    # rank = independent closure equations, so M - Grubler = number of redundant equations
    assert st["mobility"] - st["gruebler"] == len(st["redundant"])
    drivers = data.get("drivers", {})
    assert st["dof_with_drivers"] == st["mobility"] - (len(drivers) - len(st["conflicting_drivers"]))
    assert len(st["conflicting_drivers"]) <= len(drivers)    # names: see test_conflicting_actuator_is_named




# ---- known defects -------------------------------------------------------------------------

def test_conflicting_actuator_is_named():
    """A jack from a ground point to a point on the crank's own axis cannot change length, so its
    actuator conflicts with the linkage (hand geometry: both points on the z axis)."""
    b = ModelBuilder("jack on the axis", units={"length": "m"})
    b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 0, 1])
    b.add_point("P", "crank", [0, 0, 0.5])
    b.add_point("G", "ground", [0, 0, 1])
    b.add_rod("jack", "P", "G")
    b.add_driver("stroke", {"type": "sine", "amplitude": 0.1, "frequency": 1}, constraint="jack")
    b.add_driver("spin", {"type": "sine", "amplitude": 10, "frequency": 1}, coordinate="crank")
    st = check(b.build()).to_dict()
    assert st["conflicting_drivers"] == ["stroke"]


def test_driver_named_like_a_constraint(seed_data):
    d = copy.deepcopy(seed_data)
    d["drivers"] = {"EF": d["drivers"]["roll_input"]}
    try:
        m = model_from_dict(d)
    except aerolink.ModelError:
        return                                   # rejecting the name clash is fine too
    labels = [e for b in check(m).to_dict()["blocks"] for e in b["equations"]]
    assert len(labels) == len(set(labels)), labels


# ---- a linkage drawn at a dead centre ------------------------------------------------------------

def four_bar_at(B, driven="rocker"):
    """Crank of radius 1 about z at the origin (pin A at (1, 0)), rocker about z at (3, -2)
    with its tip B, coupler rod A-B; one of the two driven."""
    b = ModelBuilder("dead-centre four-bar", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_revolute("rocker", [3, -2, 0], [0, 0, 1])
    b.add_point("A", "crank", [1, 0, 0])
    b.add_point("B", "rocker", list(B))
    b.add_rod("coupler", "A", "B")
    b.add_driver("drive", {"type": "sine", "amplitude": 0.1, "frequency": 1}, coordinate=driven)
    return b.build()


def test_rod_at_a_dead_centre_at_the_design_is_named():
    """B = (3, 0): the coupler lies along the crank, normal to the path of A (the crank's
    extended dead centre).  By hand, the RSSR loop of the crank (refgeom.rssr_terms) has
    |d| / sqrt(a^2 + b^2) = 1 there, and driving the rocker leaves the crank undetermined:
    check names the rod, its point and body, transmission angle 0; the solvers raise a
    ToggleError naming the rod instead of calling the driver a conflict."""
    from refgeom import rssr_terms

    from aerolink.errors import ToggleError

    a, b, base = rssr_terms([0, 0, 0], [0, 0, 1], [1, 0, 0], [3, 0, 0])
    assert abs(2.0**2 - base) / math.hypot(a, b) == pytest.approx(1.0, abs=1e-12)
    m = four_bar_at([3, 0, 0])
    st = check(m)
    assert len(st.dead_centres) == 1
    dc = st.dead_centres[0]
    assert (dc["rod"], dc["point"], dc["body"], dc["unknowns"]) == ("coupler", "A", "crank", ["crank"])
    assert dc["transmission_angle"] == pytest.approx(0.0, abs=1e-9)
    assert "rod coupler is at a dead centre at the design position" in str(st)
    assert st.to_dict()["dead_centres"] == st.dead_centres
    with pytest.raises(ToggleError, match="rod coupler is at a dead centre at the design position") as info:
        aerolink.simulate(m, [0.0, 0.1])
    assert info.value.constraint == "coupler"
    assert "conflict" not in str(info.value)


def test_no_dead_centre_off_it_or_at_the_input():
    """The same linkage drawn off the dead centre (B = (2.9, 0.3); the rod takes the design
    distance), and the crank-driven one at the dead centre of its input (the rocker is
    still determined: no loss of rank) report none; a driver on a coordinate the linkage
    already fixes is a conflict, not a dead centre."""
    assert check(four_bar_at([2.9, 0.3, 0])).dead_centres == []
    at_input = four_bar_at([3, 0, 0], driven="crank")
    st = check(at_input)
    assert st.dead_centres == [] and st.conflicting_drivers == []
    r = aerolink.simulate(at_input, [0.0, 0.1])
    assert np.isfinite(r.q).all()
    assert check(four_bar(second_driver=True)).dead_centres == []


# ---- block order: the pure-Python route against scipy.sparse.csgraph ----------------------------

def scipy_block_order(sparsity):
    """The block order by scipy.sparse.csgraph (maximum_bipartite_matching, then strongly
    connected components and graphlib's sorter), as structure.block_order computed it
    before it went pure Python: the independent route the tests compare with."""
    from graphlib import TopologicalSorter

    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components, maximum_bipartite_matching

    k = sparsity.shape[0]
    if k == 0:
        return []
    match = maximum_bipartite_matching(csr_matrix(sparsity.astype(np.int8)), perm_type="column")
    if np.any(match < 0):
        return None
    col_row = np.empty(k, dtype=int)
    col_row[match] = np.arange(k)
    dep = np.zeros((k, k), dtype=bool)
    for r in range(k):
        for c in np.flatnonzero(sparsity[r]):
            dep[r, col_row[c]] = True
    ncomp, label = connected_components(csr_matrix(dep.astype(np.int8)), directed=True, connection="strong")
    ts = TopologicalSorter({i: set() for i in range(ncomp)})
    for r in range(k):
        for s in np.flatnonzero(dep[r]):
            if label[s] != label[r]:
                ts.add(label[r], label[s])
    out = []
    for comp in ts.static_order():
        rows = [r for r in range(k) if label[r] == comp]
        out.append((rows, [int(match[r]) for r in rows]))
    return out


def scipy_numbers_components_as_1_17():
    """scipy 1.18 finds strong components with a new Tarjan search that numbers them in
    another order (the probe: 0 -> 1, 0 -> 2; scipy 1.17 completes 2 first), so its block
    order may then list independent blocks otherwise; the blocks themselves stay."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    probe = np.zeros((3, 3), dtype=np.int8)
    probe[0, 1] = probe[0, 2] = 1
    return connected_components(csr_matrix(probe), directed=True, connection="strong")[1].tolist() == [2, 1, 0]


def assert_scipy_order(sparsity):
    got, want = block_order(sparsity), scipy_block_order(sparsity)
    if want is None or scipy_numbers_components_as_1_17():
        assert got == want
    else:
        assert got is not None and sorted(got) == sorted(want)
    return got


def assert_block_triangular(sparsity, order):
    """Checks of an order that need neither scipy nor the code under test: the blocks
    partition rows and unknowns, each row is paired with an unknown it uses, no row uses
    an unknown of a later block, and each block is one strongly connected piece (every
    row of it reaches every other through the unknowns the block's rows solve)."""
    k = sparsity.shape[0]
    rows = [r for b, _ in order for r in b]
    cols = [c for _, b in order for c in b]
    assert sorted(rows) == sorted(cols) == list(range(k))
    block_of = {c: i for i, (_, b) in enumerate(order) for c in b}
    solver = {c: r for b, bc in order for r, c in zip(b, bc)}
    for i, (b, bc) in enumerate(order):
        assert len(b) == len(bc) and all(sparsity[r, c] for r, c in zip(b, bc))
        assert all(block_of[c] <= i for r in b for c in np.flatnonzero(sparsity[r]))
        for start in b:
            seen, todo = {start}, [start]
            while todo:
                r = todo.pop()
                for c in np.flatnonzero(sparsity[r]):
                    s = solver[int(c)]
                    if block_of[int(c)] == i and s not in seen:
                        seen.add(s)
                        todo.append(s)
            assert seen == set(b)


def structurally_non_singular(sparsity, rng):
    """Generic rank: random values on the pattern are of full rank (with probability one)
    exactly when a complete matching exists."""
    k = sparsity.shape[0]
    return np.linalg.matrix_rank(np.where(sparsity, rng.uniform(1.0, 2.0, sparsity.shape), 0.0)) == k


def example_models():
    files = sorted((ROOT / "examples").glob("*.yaml")) + sorted((ROOT / "examples" / "iftomm").glob("*.yaml"))
    assert len(files) >= 10
    return [aerolink.load(f) for f in files] + [four_bar(), bricard(driver=True), actuated_crank(True),
                                                four_bar_at([3, 0, 0]), four_bar_at([3, 0, 0], driven="crank")]


def test_block_order_is_scipys_on_the_example_models(monkeypatch):
    """Every pattern that check() orders for the examples (examples/*.yaml,
    examples/iftomm/*.yaml) and the models above: the same blocks, unknowns and order as
    by scipy.sparse.csgraph."""
    import aerolink.structure as structure

    seen = []
    real = structure.block_order
    monkeypatch.setattr(structure, "block_order", lambda s: seen.append(s.copy()) or real(s))
    ordered = [m.name for m in example_models() if check(m).blocks is not None]
    assert len(ordered) >= 13 and len(seen) >= len(ordered)      # not: the compliant four-bar, the dead centre
    for s in seen:
        order = assert_scipy_order(s)
        assert order is not None
        assert_block_triangular(s, order)


def test_seed_blocks_come_from_the_scipy_order(seed):
    """The printed solution order of the seed follows the scipy route's blocks."""
    from aerolink.compiled import compile_model

    cm = compile_model(seed)
    st = check(seed)
    rows = sorted(st.kept_rows)
    want = [([rows[r] for r in b], c) for b, c in scipy_block_order(cm.structure()[rows])]
    if scipy_numbers_components_as_1_17():
        assert st.block_index == want
    else:
        assert sorted(st.block_index) == sorted(want)


def random_patterns():
    rng = np.random.default_rng(20261224)
    for trial in range(400):
        k = int(rng.integers(1, 36))
        S = rng.random((k, k)) < rng.uniform(0.03, 0.5)
        if trial % 2:                      # a complete matching planted: non-singular
            S[np.arange(k), rng.permutation(k)] = True
        if trial % 5 == 0:                 # chains and loops as a linkage's: rows use their neighbours
            S |= np.eye(k, k, 1, dtype=bool) if trial % 10 else np.eye(k, k, -1, dtype=bool)
        if trial % 7 == 0:
            S[:, rng.permutation(k)[: rng.integers(0, k) // 3]] = False     # unknowns nothing fixes
        yield S, rng


def test_block_order_is_scipys_on_random_patterns():
    """400 square patterns (1 to 35 rows), half with a planted complete matching, some
    with no entry in a third of the columns: the same order as scipy, None on the same
    patterns, and None exactly where the generic rank is short."""
    singular = 0
    for S, rng in random_patterns():
        order = assert_scipy_order(S)
        assert (order is not None) == structurally_non_singular(S, rng)
        if order is None:
            singular += 1
        else:
            assert_block_triangular(S, order)
    assert 50 < singular < 350                      # both kinds are drawn


def test_block_order_of_deep_patterns():
    """3000 rows, well past Python's recursion limit: a chain whose matching needs one
    augmenting path through every row (row i uses unknowns i and i + 1, the last row only
    unknown 0: 3000 blocks of one), and a loop of all rows (row i uses i and i + 1, the
    last row 2999 and 0: one block)."""
    k = 3000
    chain = np.eye(k, dtype=bool) | np.eye(k, k, 1, dtype=bool)
    chain[k - 1] = False
    chain[k - 1, 0] = True
    order = assert_scipy_order(chain)
    assert [b for b, _ in order] == [[k - 1]] + [[r] for r in range(k - 1)]
    assert [c for _, c in order] == [[0]] + [[r + 1] for r in range(k - 1)]
    loop = chain.copy()
    loop[k - 1, k - 1] = True
    order = assert_scipy_order(loop)
    assert len(order) == 1 and order[0][0] == list(range(k))


def test_block_order_edge_cases():
    assert block_order(np.zeros((0, 0), dtype=bool)) == []
    assert block_order(np.zeros((1, 1), dtype=bool)) is None
    assert block_order(np.ones((1, 1), dtype=bool)) == [([0], [0])]
    # two rows on one unknown: singular whatever the other column holds
    assert block_order(np.array([[True, False], [True, False]])) is None
