"""Force elements and gravity in statics and inverse dynamics.

Every expected value comes from outside ``aerolink.elements``:

- a potential written here from the model data: gravity -W . X_com with the weight
  W = m g (kg x m/s^2 / N per force unit) at each body's centre of mass (a point added
  to the model at ``com``, so that the sweep carries it), 1/2 k (l - l0)^2 + P l of each
  spring (l from the sweep's point positions), 1/2 k x^2 of each torsion spring (x the
  coordinate from neutral less half the free play, rad), and a bushing's
  1/2 (k_y u_y^2 + k_z u_z^2 + c theta^2) on the stick (a rotation about x through the
  origin: u = R_x(q) P - P, theta = q); the effort is dV/d(input) by fourth-order
  central differences along the sweep (step 1e-3 deg: truncation ~1e-13, round-off
  ~1e-12; tolerance 1e-8 relative);
- virtual power: effort + sum W . dX/ds - sum T dl/ds + sum tau dq/ds = 0, with the
  springs' tensions T = k (l - l0) + P from the point positions;
- a torsion spring k on the driven coordinate at q adds exactly k q to its effort;
- statics and inverse dynamics at rest: an inverse run of a driver held at a value
  gives the efforts, rod and spring forces of the statics at that value (1e-9).
"""
from __future__ import annotations

import dataclasses
import math
import typing
from pathlib import Path

import numpy as np
import pytest

import aerolink
from aerolink import elements
from aerolink.dynamics import inverse
from aerolink.errors import ModelError, SolveError
from aerolink.model import Element, model_from_dict
from aerolink.statics import loads, pilot_case
from test_statics import fd, stencil_values        # fourth-order central differences, h = 1e-3 deg

SEED = Path(__file__).resolve().parents[1] / "examples" / "aileron.yaml"
DEG = math.pi / 180.0

SPRINGS = {   # name: (between, stiffness N/mm, free length mm or None (design distance), preload N)
    "down_spring": (("S1", "G1"), 0.8, 150.0, 12.0),
    "bungee": (("A1", "G2"), 1.5, None, -4.0),
}
BUSHING = {"P": (0.0, 0.0, 100.0), "k": (0.0, 30.0, 45.0, 2500.0, 0.0, 0.0)}




def seed_with_elements(surfaces=False, bushing=True, torsion=True, damping=0.0) -> dict:
    """The seed (gravity, masses) with two springs (one with a free length, one at its
    design length, both preloaded), a torsion spring with free play on the stick, one on
    the right aileron, and a bushing from the ground to the stick; points com_<body> at
    the centres of mass.  Without its surfaces unless asked (a conservative model)."""
    d = aerolink.load(SEED).to_dict()
    if not surfaces:
        del d["surfaces"]
    d["points"] |= {"S1": {"body": "stick", "at": [0, 40, 300]}, "G1": {"body": "wing", "at": [0, 180, 250]},
                    "G2": {"body": "wing", "at": [-200, -700, -300]}}
    for name, b in d["bodies"].items():
        d["points"][f"com_{name}"] = {"body": name, "at": list(b["com"])}
    els = {}
    for name, (between, k, L0, P) in SPRINGS.items():
        els[name] = {"type": "spring", "between": list(between), "stiffness": k, "preload": P, "damping": damping}
        if L0 is not None:
            els[name]["free_length"] = L0
    if torsion:
        els["centring"] = {"type": "torsion_spring", "coordinate": "stick", "stiffness": 9000.0, "neutral": 2.0,
                           "free_play": 3.0, "damping": damping}
        els["tab_spring"] = {"type": "torsion_spring", "coordinate": "aileron_r", "stiffness": 4000.0,
                             "neutral": -1.0}
    if bushing:
        els["mount"] = {"type": "bushing", "bodies": ["wing", "stick"], "at": list(BUSHING["P"]),
                        "stiffness": list(BUSHING["k"])}
    d["elements"] = els
    return d


def potential(d, res):
    """The potential (N mm) at the sweep's samples, from the model dict and the sweep's
    points and coordinates."""
    X = res.kinematics.point
    V = np.zeros(len(res.kinematics))
    g = np.asarray(d["gravity"], dtype=float) * 1e-3               # mm/s^2 -> m/s^2
    for name, b in d["bodies"].items():
        V -= (b["mass"] * g) @ X(f"com_{name}").T                     # kg m/s^2 = N, times mm
    for name, el in d["elements"].items():
        if el["type"] == "spring":
            p, r = el["between"]
            L = np.linalg.norm(X(p) - X(r), axis=1)
            L0 = el.get("free_length") or np.linalg.norm(np.subtract(d["points"][p]["at"], d["points"][r]["at"]))
            V += 0.5 * el["stiffness"] * (L - L0) ** 2 + el["preload"] * L
        elif el["type"] == "torsion_spring":
            q = res.kinematics.coordinate(el["coordinate"]) - el.get("neutral", 0.0)
            x = np.sign(q) * np.maximum(np.abs(q) - 0.5 * el.get("free_play", 0.0), 0.0) * DEG
            V += 0.5 * el["stiffness"] * x * x
        else:
            q = res.kinematics.coordinate("stick") * DEG
            _, y, z = BUSHING["P"]
            uy = y * np.cos(q) - z * np.sin(q) - y
            uz = y * np.sin(q) + z * np.cos(q) - z
            k = BUSHING["k"]
            V += 0.5 * (k[1] * uy * uy + k[2] * uz * uz + k[3] * q * q)
    return V


def test_effort_is_the_derivative_of_an_independent_potential():
    d = seed_with_elements()
    s = np.linspace(-12.0, 13.0, 6)            # 3 deg: inside the stick spring's free play
    n = len(s)
    res = loads(model_from_dict(d), "roll_input", stencil_values(s))
    dV = fd(potential(d, res), n) / DEG                              # N mm per rad of stick
    E = res.effort["roll_input"][:n]
    np.testing.assert_allclose(E, dV, rtol=1e-8, atol=1e-8 * np.abs(dV).max())
    # the potential is not gravity's alone: every element moves the effort
    bare = seed_with_elements(bushing=False, torsion=False)
    bare["elements"] = {}
    E0 = loads(model_from_dict(bare), "roll_input", s).effort["roll_input"]
    assert np.all(np.abs(E - E0) > 100.0)


def test_virtual_power_with_springs_and_their_tensions():
    d = seed_with_elements(bushing=False)
    s = np.linspace(-14.0, 14.0, 5)
    n = len(s)
    res = loads(model_from_dict(d), "roll_input", stencil_values(s))
    X = res.kinematics.point
    power = res.effort["roll_input"][:n] * DEG                        # N mm per deg of stick
    for name, b in d["bodies"].items():
        W = b["mass"] * np.asarray(d["gravity"]) * 1e-3                      # kg x m/s^2 = N
        power += fd(X(f"com_{name}"), n) @ W
    for name, (between, k, L0, P) in SPRINGS.items():
        L = np.linalg.norm(X(between[0]) - X(between[1]), axis=1)
        L0 = L0 if L0 is not None else np.linalg.norm(np.subtract(d["points"][between[0]]["at"],
                                                                  d["points"][between[1]]["at"]))
        T = k * (L - L0) + P
        np.testing.assert_allclose(res.element_force[name], T, rtol=1e-12, atol=1e-12 * np.abs(T).max())
        power -= T[:n] * fd(L, n)
        cols = res.columns()
        np.testing.assert_array_equal(cols[f"force:{name}"], res.element_force[name])
    for name in ("centring", "tab_spring"):
        el = d["elements"][name]
        q = res.kinematics.coordinate(el["coordinate"]) - el.get("neutral", 0.0)
        x = np.sign(q) * np.maximum(np.abs(q) - 0.5 * el.get("free_play", 0.0), 0.0) * DEG
        power -= el["stiffness"] * x[:n] * fd(q, n) * DEG
    scale = np.abs(res.effort["roll_input"][:n] * DEG).max()
    np.testing.assert_allclose(power, 0.0, atol=1e-8 * scale)


def test_force_columns_of_springs_sit_after_the_rods():
    res = loads(model_from_dict(seed_with_elements()), "roll_input", [0.0, 5.0])
    names = list(res.columns())
    rods = [names.index(f"force:{r}") for r in ("EF", "AB", "CD", "A1B1", "C1D1")]
    springs = [names.index(f"force:{s}") for s in SPRINGS]
    assert max(rods) < min(springs) < max(springs) < names.index("reaction:stick.fx")


@pytest.mark.parametrize("k", [20000.0, -3500.0])
def test_torsion_spring_on_the_driven_coordinate_adds_k_q(k):
    d = aerolink.load(SEED).to_dict()
    m0 = model_from_dict(d)
    d["elements"] = {"down": {"type": "torsion_spring", "coordinate": "stick", "stiffness": k}}
    m1 = model_from_dict(d)
    s = np.array([10.0, -7.0])
    E0, E1 = loads(m0, "roll_input", s).effort["roll_input"], loads(m1, "roll_input", s).effort["roll_input"]
    np.testing.assert_allclose(E1 - E0, k * s * DEG, rtol=1e-9)
    if k == 20000.0:
        assert abs((E1 - E0)[0] - 3490.6585) < 1e-4              # 20000 x 10 pi / 180 N mm


@pytest.mark.parametrize("at", [-9.0, 3.0, 11.5])
def test_statics_and_inverse_dynamics_agree_at_rest(at):
    """A driver held at a constant value: inverse dynamics at zero speed and acceleration
    against the statics of a sweep through that value (hinge moments, gravity, springs,
    torsion springs, the bushing; dampers that see no speed)."""
    d = seed_with_elements(surfaces=True, damping=3.0)
    sweep = loads(model_from_dict(d), "roll_input", [at - 5.0, at, at + 4.0])
    d["drivers"]["roll_input"]["motion"] = {"type": "constant", "value": at}
    inv = inverse(model_from_dict(d), [0.0, 0.5, 1.0])
    scale = np.abs(sweep.effort["roll_input"]).max()
    np.testing.assert_allclose(inv.effort["roll_input"], sweep.effort["roll_input"][1], rtol=1e-9, atol=1e-12 * scale)
    for rod, f in sweep.force.items():
        np.testing.assert_allclose(inv.force[rod], f[1], rtol=1e-9, atol=1e-9 * np.abs(f).max())
    for name, T in sweep.element_force.items():
        np.testing.assert_allclose(inv.element_force[name], T[1], rtol=1e-9)
    for body, w in sweep.reaction.items():
        np.testing.assert_allclose(inv.reaction[body], np.tile(w[1], (3, 1)), rtol=1e-9, atol=1e-9 * np.abs(w).max())


def test_pilot_case_carries_gravity_and_the_elements():
    """A grip force F along the grip's motion, the stick itself locked: the lock holds
    dV/dq - F |d grip / dq| (virtual work with the independent potential)."""
    d = seed_with_elements()
    d["points"]["grip"] = {"body": "stick", "at": [0, 0, 600]}
    s = np.linspace(-10.0, 12.0, 4)
    n = len(s)
    res = pilot_case(model_from_dict(d), "roll_input", stencil_values(s), "grip", 25.0, "stick")
    rate = np.linalg.norm(fd(res.kinematics.point("grip"), n), axis=1) / DEG     # mm per rad
    expected = fd(potential(d, res), n) / DEG - 25.0 * rate
    np.testing.assert_allclose(res.lock[:n], expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())
    assert set(res.element_force) == set(SPRINGS)


# ---- the table of kinds ------------------------------------------------------------------

EXAMPLES = {     # one element of each kind on the seed, and a coordinate it moves the effort of
    "spring": {"type": "spring", "between": ["S1", "G1"], "stiffness": 0.8, "free_length": 150.0},
    "torsion_spring": {"type": "torsion_spring", "coordinate": "aileron_l", "stiffness": 4000.0},
    "bushing": {"type": "bushing", "bodies": ["wing", "stick"], "at": [0, 0, 100], "stiffness": [0, 30, 45, 0, 0, 0]},
    "cable": {"type": "cable", "route": ["S1", "G1"], "ea": 5.0e5, "pretension": 20.0},
    "coupler_spring": {"type": "coupler_spring", "between": ["stick", "aileron_l"], "ratio": 2.0, "stiffness": 4000.0},
}


def test_the_table_lists_every_element_kind_of_the_model():
    kinds = {typing.get_args(c.model_fields["type"].annotation)[0] for c in typing.get_args(typing.get_args(Element)[0])}
    assert set(elements.KINDS) == kinds == set(EXAMPLES)


@pytest.mark.parametrize("kind", list(elements.KINDS))
def test_each_kind_carries_its_own_schema(kind):
    schema = elements.KINDS[kind].schema
    assert typing.get_args(schema.model_fields["type"].annotation) == (kind,)
    d = aerolink.load(SEED).to_dict()
    d["points"] |= {"S1": {"body": "stick", "at": [0, 40, 300]}, "G1": {"body": "wing", "at": [0, 180, 250]}}
    d["elements"] = {"el": EXAMPLES[kind]}
    assert type(model_from_dict(d).elements["el"]) is schema


CROSS_CHECKS = [   # (element, location, message): what each kind's check refuses
    ({"type": "spring", "between": ["S1", "nope"], "stiffness": 1}, "elements.el.between", "unknown point 'nope'"),
    ({"type": "spring", "between": ["S1", "S1"], "stiffness": 1}, "elements.el.between",
     "the points coincide; give 'free_length'"),
    ({"type": "torsion_spring", "coordinate": "nope", "stiffness": 1}, "elements.el.coordinate",
     "unknown coordinate 'nope' (the model has stick, idler, bellcrank_r, aileron_r, bellcrank_l, aileron_l)"),
    ({"type": "torsion_spring", "coordinate": "stick", "stiffness": 1, "free_play": -1}, "elements.el.free_play",
     "must be zero or positive"),
    ({"type": "bushing", "bodies": ["wing", "nope"], "at": [0, 0, 0], "stiffness": [1] * 6}, "elements.el.bodies",
     "unknown body 'nope'"),
    ({"type": "coupler_spring", "between": ["stick", "nope"], "ratio": 1, "stiffness": 1}, "elements.el.between",
     "unknown body 'nope'"),
    ({"type": "coupler_spring", "between": ["stick", "stick"], "ratio": 1, "stiffness": 1}, "elements.el.between",
     "couples a body to itself"),
    ({"type": "coupler_spring", "between": ["stick", "wing"], "ratio": 1, "stiffness": 1}, "elements.el.between",
     "unknown body 'wing' (the ground has no coordinate)"),
    ({"type": "cable", "route": ["S1", "nope"], "ea": 1, "pretension": 1}, "elements.el.route.2",
     "unknown point 'nope'"),
]


@pytest.mark.parametrize("el, location, message", CROSS_CHECKS, ids=[c[0]["type"] for c in CROSS_CHECKS])
def test_each_kind_checks_what_it_names(el, location, message):
    d = aerolink.load(SEED).to_dict()
    d["points"] |= {"S1": {"body": "stick", "at": [0, 40, 300]}, "G1": {"body": "wing", "at": [0, 180, 250]}}
    d["elements"] = {"el": el}
    with pytest.raises(ModelError) as exc:
        model_from_dict(d)
    assert (exc.value.location, str(exc.value)) == (location, f"{location}: {message}")


def test_the_model_runs_the_check_of_each_kind_from_the_table(monkeypatch):
    def refuse(model, name, el):
        raise ModelError(f"elements.{name}", "refused by the table's check")

    monkeypatch.setitem(elements.KINDS, "spring", dataclasses.replace(elements.KINDS["spring"], check=refuse))
    with pytest.raises(ModelError, match=r"^elements\.down_spring: refused by the table's check$"):
        model_from_dict(seed_with_elements())


@pytest.mark.parametrize("kind", list(elements.KINDS))
def test_every_kind_acts_in_statics_and_inverse_dynamics(kind):
    assert {"statics", "inverse", "general"} <= set(elements.KINDS[kind].routes) <= set(elements.ROUTES)
    d = aerolink.load(SEED).to_dict()
    d["points"] |= {"S1": {"body": "stick", "at": [0, 40, 300]}, "G1": {"body": "wing", "at": [0, 180, 250]}}
    d["drivers"]["roll_input"]["motion"] = {"type": "constant", "value": 8.0}
    base = loads(model_from_dict(d), "roll_input", [8.0]).effort["roll_input"][0]
    d["elements"] = {"el": EXAMPLES[kind]}
    m = model_from_dict(d)
    E = loads(m, "roll_input", [8.0]).effort["roll_input"][0]
    assert abs(E - base) > 10.0                                      # N mm: the element counts
    assert np.isclose(inverse(m, [0.0]).effort["roll_input"][0], E, rtol=1e-9)


@pytest.mark.parametrize("kind", [k for k, v in elements.KINDS.items() if "compiled" not in v.routes])
def test_forward_dynamics_takes_the_general_route_for_a_kind_the_kernel_lacks(kind):
    from aerolink.dynamics import Dynamics

    d = aerolink.load(SEED).to_dict()
    d["points"] |= {"S1": {"body": "stick", "at": [0, 40, 300]}, "G1": {"body": "wing", "at": [0, 180, 250]}}
    d["elements"] = {"el": EXAMPLES[kind]}
    assert Dynamics(model_from_dict(d)).route == "general"


def test_a_kind_a_route_cannot_take_is_refused_by_name(monkeypatch):
    monkeypatch.setitem(elements.KINDS, "spring",
                        dataclasses.replace(elements.KINDS["spring"], routes=frozenset({"general", "compiled"})))
    m = model_from_dict(seed_with_elements())
    with pytest.raises(ModelError, match=r"^elements\.down_spring: a spring is not supported by the statics route$"):
        loads(m, "roll_input", [0.0])
    with pytest.raises(ModelError, match=r"^elements\.down_spring: .* statics route"):
        pilot_case(m, "roll_input", [0.0], "S1", 10.0, "stick")


def test_a_bushing_in_place_of_a_rod_is_refused_by_the_statics():
    d = aerolink.load(SEED).to_dict()
    del d["constraints"]["CD"]
    d["elements"] = {"mount": {"type": "bushing", "bodies": ["bellcrank_r", "aileron_r"], "at": [600, 2580, -80],
                               "stiffness": [100, 100, 100, 1e4, 1e4, 1e4]}}
    with pytest.raises(ModelError, match=r"^elements\.mount: the statics route cannot take a bushing that leaves "
                                         r"aileron_r free"):
        loads(model_from_dict(d), "roll_input", [0.0, 5.0])


def test_a_spring_whose_points_meet_is_a_solve_error():
    d = aerolink.load(SEED).to_dict()
    d["points"] |= {"S1": {"body": "stick", "at": [0, 0, 300]}, "G1": {"body": "wing", "at": [0, 0, 300]}}
    d["elements"] = {"slack": {"type": "spring", "between": ["S1", "G1"], "stiffness": 1.0, "free_length": 10.0}}
    with pytest.raises(SolveError, match=r"^elements\.slack: the spring's points S1 and G1 coincide"):
        loads(model_from_dict(d), "roll_input", [0.0])


def test_cli_loads_with_springs_and_a_refused_bushing(tmp_path, capsys):
    """``aerolink loads`` writes the springs' force columns; a bushing in place of a rod
    exits 2 with one line naming it."""
    from aerolink.cli import main

    good = tmp_path / "springs.yaml"
    good.write_text(aerolink.dumps(model_from_dict(seed_with_elements())))
    out = tmp_path / "loads.csv"
    assert main(["loads", str(good), "--driver", "roll_input", "--from", "-5", "--to", "5", "--steps", "3",
                 "-o", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert {f"force:{s}" for s in SPRINGS} <= set(header)
    capsys.readouterr()
    d = aerolink.load(SEED).to_dict()
    del d["constraints"]["CD"]
    d["elements"] = {"mount": {"type": "bushing", "bodies": ["bellcrank_r", "aileron_r"], "at": [600, 2580, -80],
                               "stiffness": [100, 100, 100, 1e4, 1e4, 1e4]}}
    bad = tmp_path / "bushing.yaml"
    bad.write_text(aerolink.dumps(model_from_dict(d)))
    assert main(["loads", str(bad), "--driver", "roll_input", "--from", "0", "--to", "5", "--steps", "2",
                 "-o", str(tmp_path / "bad.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "elements.mount" in err[0] and "statics route" in err[0]


@pytest.mark.parametrize("kind", list(EXAMPLES))
def test_every_kind_is_minus_the_gradient_of_its_potential(kind):
    """Generalized forces of the wrenches at rest against central differences of the potential."""
    from aerolink.compiled import compile_model
    from aerolink.statics import generalized_forces

    d = aerolink.load(SEED).to_dict()
    d["points"] |= {"S1": {"body": "stick", "at": [0, 40, 300]}, "G1": {"body": "wing", "at": [0, 180, 250]}}
    d["elements"] = {"el": EXAMPLES[kind]}
    m = model_from_dict(d)
    cm = compile_model(m)
    q = np.random.default_rng(7).uniform(-0.1, 0.1, (1, cm.n))
    w, _ = elements.element_wrenches(m, cm, elements.configuration(cm, q))
    conf = elements.configuration(cm, q)
    Q = generalized_forces(cm, conf.X, conf.S, w)[0]
    h = 1e-6
    for j in range(cm.n):
        e = np.zeros_like(q)
        e[0, j] = h
        dE = (elements.element_potential(m, cm, elements.configuration(cm, q + e))
              - elements.element_potential(m, cm, elements.configuration(cm, q - e)))[0] / (2 * h)
        assert Q[j] == pytest.approx(-dE, rel=1e-6, abs=1e-6 * np.abs(Q).max())
