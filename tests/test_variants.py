"""Batched geometry: N variants of a linkage in one closed-form call.

Each variant is checked against the same linkage built as its own model and
solved by the Newton path (an independent route), to 1e-9 in model units.
"""
import numpy as np
import pytest

import aerolink as al
from aerolink import ModelError

SEED = "examples/aileron.yaml"


@pytest.fixture(scope="module")
def seed():
    return al.load(SEED)


def _variant_model(m, points=None, axes=None, origins=None, lengths=None):
    """The seed with changed geometry; rods keep their nominal lengths unless given."""
    d = m.to_dict()
    for rod in d["constraints"]:
        d["constraints"][rod]["length"] = m.rod_length(rod)
    for name, at in (points or {}).items():
        d["points"][name]["at"] = list(map(float, at))
    for body, u in (axes or {}).items():
        d["bodies"][body]["joint"]["axis"] = list(map(float, u))
    for body, o in (origins or {}).items():
        d["bodies"][body]["joint"]["origin"] = list(map(float, o))
    for rod, L in (lengths or {}).items():
        d["constraints"][rod]["length"] = float(L)
    return al.model_from_dict(d)


def test_variants_equal_separate_models(seed):
    rng = np.random.default_rng(3)
    N = 6
    C = np.array(seed.points["C"].at) + rng.normal(scale=0.5, size=(N, 3))
    D1 = np.array(seed.points["D1"].at) + rng.normal(scale=0.5, size=(N, 3))
    axis = np.array([0, 1, 0]) + rng.normal(scale=0.01, size=(N, 3))
    origin = np.array(seed.bodies["bellcrank_l"].joint.origin) + rng.normal(scale=0.3, size=(N, 3))
    L = seed.rod_length("AB") + rng.normal(scale=0.2, size=N)
    stick = rng.uniform(-15, 15, size=N)
    kin = al.Kinematics(seed)
    r = kin.variants("roll_input", stick, points={"C": C, "D1": D1}, axes={"aileron_r": axis},
                     origins={"bellcrank_l": origin}, lengths={"AB": L})
    assert not r.failed.any()
    for i in range(N):
        mi = _variant_model(seed, points={"C": C[i], "D1": D1[i]}, axes={"aileron_r": axis[i]},
                            origins={"bellcrank_l": origin[i]}, lengths={"AB": L[i]})
        ref = al.sweep(mi, "roll_input", [stick[i]], method="newton")
        assert np.allclose(r.q[i], ref.q[0], atol=1e-9, rtol=0)
        assert np.allclose(r.qd[i], ref.qd[0], atol=1e-9, rtol=0)
        assert np.allclose(r.qdd[i], ref.qdd[0], atol=1e-8, rtol=0)
        assert np.allclose(r.X[i], ref.X[0], atol=1e-9, rtol=0)
    assert r.residual.max() < 1e-10 * seed.size()


def test_variants_that_cannot_assemble_are_flagged_not_dropped(seed):
    kin = al.Kinematics(seed)
    L = np.array([seed.rod_length("CD"), 10.0, seed.rod_length("CD")])   # 10 mm cannot reach
    r = kin.variants("roll_input", 0.0, lengths={"CD": L})
    assert r.failed.tolist() == [False, True, False]
    assert np.isnan(r.q[1]).all() and np.isfinite(r.q[[0, 2]]).all()
    assert len(r) == 3


def test_variants_keep_nominal_rod_lengths(seed):
    """Moving a hole does not change the rod: with C moved, CD keeps its nominal length."""
    kin = al.Kinematics(seed)
    C = np.array(seed.points["C"].at) + [0.0, 0.0, 1.0]
    r = kin.variants("roll_input", 0.0, points={"C": C[None]})
    p, q = r.point_names.index("C"), r.point_names.index("D")
    assert np.isclose(np.linalg.norm(r.X[0, p] - r.X[0, q]), seed.rod_length("CD"), rtol=0, atol=1e-9)


@pytest.mark.parametrize("kwargs, location", [
    ({"points": {"Z": [0, 0, 0]}}, "points.Z"),
    ({"axes": {"nobody": [0, 0, 1]}}, "axes.nobody"),
    ({"lengths": {"XY": 1.0}}, "lengths.XY"),
    ({"points": {"C": [0, np.nan, 0]}}, "points.C"),
])
def test_variants_bad_input(seed, kwargs, location):
    with pytest.raises(ModelError) as e:
        al.Kinematics(seed).variants("roll_input", 0.0, **kwargs)
    assert e.value.location == location


def test_variants_need_the_closed_form():
    b = al.ModelBuilder("four-bar", units={"length": "m", "angle": "rad"})
    b.add_revolute("crank", [0, 0, 0], [0, 0, 1])
    b.add_revolute("coupler", [1, 0, 0], [0, 0, 1], parent="crank")
    b.add_revolute("rocker", [2, 0.5, 0], [0, 0, 1])
    b.add_point("K", "coupler", [2, 2.7, 0])
    b.add_point("L", "rocker", [2, 2.7, 0])
    b.add_revolute_closure("joint", "K", "L", [0, 0, 1])
    b.add_driver("turn", {"type": "constant", "value": 0}, coordinate="crank")
    kin = al.Kinematics(b.build())
    assert kin.method == "newton"
    with pytest.raises(ModelError):
        kin.variants("turn", 0.0)


def _assert_failed_rows_are_nan(r, failed):
    assert isinstance(r.failed, np.ndarray) and r.failed.dtype == bool and r.failed.shape == (len(r),)
    assert r.failed.tolist() == failed
    bad = np.array(failed)
    for arr in (r.q, r.qd, r.qdd, r.X, r.V, r.A, r.residual, *r.toggle_ratio.values()):
        assert np.isnan(arr[bad]).all() and np.isfinite(arr[~bad]).all()


def test_one_failing_variant_is_a_bool_array_of_nan_rows(seed):
    """A single variant whose CD (10 mm) cannot reach: failed is a bool array [True], as for
    several variants, and every value of the variant is NaN."""
    kin = al.Kinematics(seed)
    _assert_failed_rows_are_nan(kin.variants("roll_input", 0.0, lengths={"CD": 10.0}), [True])
    _assert_failed_rows_are_nan(kin.variants("roll_input", 0.0, lengths={"CD": [10.0, 20.0]}), [True, True])
    _assert_failed_rows_are_nan(kin.variants("roll_input", 0.0), [False])


def test_variants_of_the_driver_value_alone_are_each_solved_from_the_design(seed):
    """Only the stick's value varies: each variant is solved on its own.  Past the CD loop's
    dead centre (about 39.2 deg of stick) a variant fails; the others equal a Newton sweep
    of the model (1e-9 deg), whatever their order."""
    kin = al.Kinematics(seed)
    values = np.array([10.0, 45.0, -5.0, 0.0])
    r = kin.variants("roll_input", values)
    _assert_failed_rows_are_nan(r, [False, True, False, False])
    for i in (0, 2, 3):
        ref = al.sweep(seed, "roll_input", [0.0, values[i]], method="newton")
        assert np.allclose(r.q[i], ref.q[-1], atol=1e-9, rtol=0)
