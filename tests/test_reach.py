"""Dead centres between samples: the exact range check of the moving driver.

References, from outside the code under test:
- the stick angle of rod CD's dead centre on the seed linkage, from the RSSR
  closed form (docs/references.md, "RSSR loop") applied loop by loop (AB, then
  CD) to the coordinates read from examples/aileron.yaml by PyYAML;
- the time the motion reaches it: for a sine, asin(theta* / A) / (2 pi f); for a
  table, the clamped cubic spline (scipy's CubicSpline, the law's definition)
  solved by brentq;
- dense sampling (1000 times finer) as the independent verdict for random motions.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

import aerolink as al
from aerolink.cli import main
from refgeom import rssr_terms, turn

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "examples" / "aileron.yaml"
DATA = yaml.safe_load(SEED.read_text())


def _at(name):
    return np.array(DATA["points"][name]["at"], dtype=float)


def _joint(body):
    j = DATA["bodies"][body]["joint"]
    return np.array(j["origin"], dtype=float), np.array(j["axis"], dtype=float)


def _root(a, b, d, near):
    roots = [math.atan2(b, a) + s * math.acos(max(-1.0, min(1.0, d / math.hypot(a, b)))) for s in (1, -1)]
    return min(roots, key=lambda t: abs(math.remainder(t - near, 2 * math.pi)))


def cd_dead_centre() -> float:
    """Stick angle (deg) at which loop CD's toggle ratio |d| / sqrt(a^2 + b^2) reaches 1."""
    A, B, C, D = _at("A"), _at("B"), _at("C"), _at("D")
    Os, us = _joint("stick")
    O4, u4 = _joint("bellcrank_r")
    O5, u5 = _joint("aileron_r")
    LAB, LCD = np.linalg.norm(A - B), np.linalg.norm(C - D)

    def ratio(t2):
        a, b, base = rssr_terms(O4, u4, B, turn(A, Os, us, t2))      # a cos t + b sin t = L^2 - base
        t4 = _root(a, b, LAB**2 - base, 0.0)
        a, b, base = rssr_terms(O5, u5, D, turn(C, O4, u4, t4))
        return abs(LCD**2 - base) / math.hypot(a, b)

    lo, hi = math.radians(30), math.radians(45)
    assert ratio(lo) < 1 < ratio(hi)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ratio(mid) < 1 else (lo, mid)
    return math.degrees(lo)


THETA = cd_dead_centre()


def seed_with(motion) -> al.Model:
    d = al.load(SEED).to_dict()
    d["drivers"]["roll_input"]["motion"] = motion
    return al.model_from_dict(d)


SINE = {"type": "sine", "amplitude": 45, "frequency": 40}
TABLE = {"type": "table", "times": [0, 0.05, 0.1, 0.2], "values": [0, 45, 0, 0]}
TIMES = np.arange(11) * 0.1


def table_exit() -> float:
    sp = CubicSpline(TABLE["times"], TABLE["values"], bc_type="clamped")
    return brentq(lambda t: sp(t) - THETA, 0.0, 0.05, xtol=1e-14)


def test_the_reference_dead_centre():
    assert THETA == pytest.approx(39.188256, abs=2e-6)


@pytest.mark.parametrize("method", ["closed-form", "newton"])
@pytest.mark.parametrize("motion, exact", [(SINE, math.asin(THETA / 45) / (2 * math.pi * 40)), (TABLE, None)])
def test_a_toggle_between_samples_stops_the_run(method, motion, exact):
    exact = table_exit() if exact is None else exact
    with pytest.raises(al.ToggleError) as e:
        al.simulate(seed_with(motion), TIMES, method=method)
    assert e.value.constraint == "CD"
    assert e.value.at == pytest.approx(exact, abs=1e-9)


@pytest.mark.parametrize("method", ["auto", "newton"])
def test_the_command_line_exits_3_naming_cd(tmp_path, capsys, method):
    p = tmp_path / "fast.yaml"
    p.write_text(al.dumps(seed_with(SINE)))
    out = tmp_path / "out.csv"
    assert main(["simulate", str(p), "--t-end", "1", "--dt", "0.1", "-o", str(out), "--method", method]) == 3
    err = capsys.readouterr().err
    assert "CD" in err and "t = 0.00420539 s" in err
    assert not out.exists()


def test_chunks_and_the_step_api_see_it_too():
    kin = al.Kinematics(seed_with(SINE))
    with pytest.raises(al.ToggleError):
        for _ in kin.chunks(TIMES, size=3):
            pass
    kin.step(0.0)
    with pytest.raises(al.ToggleError) as e:
        kin.step(0.1)
    assert e.value.constraint == "CD"
    assert e.value.at == pytest.approx(math.asin(THETA / 45) / (2 * math.pi * 40), abs=1e-9)


def test_no_false_alarm_below_the_dead_centre():
    """38 deg stays 1.19 deg short of CD's dead centre: every sample solves, and the
    stick at each sample is the sine's value."""
    r = al.simulate(seed_with(SINE | {"amplitude": 38}), TIMES)
    np.testing.assert_allclose(r.coordinate("stick"), 38 * np.sin(2 * np.pi * 40 * TIMES), atol=1e-9)
    kin = al.Kinematics(seed_with(SINE | {"amplitude": 38}))
    for t in TIMES:
        kin.step(float(t))


def test_a_sweep_past_the_dead_centre_and_back_stops():
    """Two values, 0 and 60 deg, then back to 0: the sweep moves linearly through the dead centre."""
    with pytest.raises(al.ToggleError) as e:
        al.sweep(al.load(SEED), "roll_input", [0.0, 60.0, 0.0])
    assert e.value.constraint == "CD"
    # the kernel stops where the rod is within 1e-4 rad of normal to its point's path,
    # 1 - ratio ~ 5e-9 short of the dead centre proper: about 1e-7 deg of stick
    assert e.value.at == pytest.approx(THETA, abs=1e-6)


# ---- random motions against dense sampling --------------------------------------------------

def dense_verdict(model, times) -> float | None:
    """The first dense sample (1000 per interval) that has no closed-form solution, or None."""
    dense = np.linspace(times[0], times[-1], 1000 * (len(times) - 1) + 1)
    try:
        al.simulate(model, dense)
    except al.ToggleError as e:
        return e.at
    return None


motions = st.one_of(
    st.builds(lambda a, f, off: {"type": "sine", "amplitude": a, "frequency": f, "offset": off},
              st.floats(5, 60), st.floats(0.5, 30), st.floats(-5, 5)),
    st.builds(lambda a, b, start, dur: {"type": "smooth_ramp", "from": a, "to": b, "start": start, "duration": dur},
              st.floats(-20, 20), st.floats(-60, 60), st.floats(0, 0.3), st.floats(0.05, 0.5)),
    st.builds(lambda v: {"type": "table", "times": [0, 0.1, 0.25, 0.4, 0.6], "values": [0.0, *v]},
              st.lists(st.floats(-60, 60), min_size=4, max_size=4)),
)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(motion=motions, dt=st.sampled_from([0.05, 0.1, 0.2]))
def test_the_verdict_equals_dense_sampling(motion, dt):
    model = seed_with(motion)
    times = np.arange(0, 0.6 + 1e-9, dt)
    dense = np.linspace(0, times[-1], 1000 * (len(times) - 1) + 1)
    values = np.array(al.model_from_dict(model.to_dict()).drivers["roll_input"].motion.evaluate(dense)[0])
    up, down = THETA, -cd_dead_centre_left()
    assume(np.all(np.abs(values - up) > 0.05) and np.all(np.abs(values - down) > 0.05))
    try:
        al.simulate(model, times)
        coarse = None
    except al.ToggleError as e:
        coarse = e.at
    reference = dense_verdict(model, times)
    assert (coarse is None) == (reference is None)
    if coarse is not None:
        assert coarse - 1e-9 <= reference <= coarse + times[-1] / (len(dense) - 1) + 1e-9


def cd_dead_centre_left() -> float:
    """The stick's dead centre the other way (C1D1, the left wing's mirror of CD): by symmetry
    of the seed about y = 0, the same angle."""
    return THETA


# ---- several moving drivers -------------------------------------------------------------------

def seed_with_a_second_driver(amplitude):
    """The seed with the fast stick sine and, moving too, a tab on its own hinge
    (no loop), so that two drivers move: the check between samples uses the laws'
    rate bounds instead of the reachable interval."""
    d = seed_with(SINE | {"amplitude": amplitude}).to_dict()
    d["bodies"]["tab"] = {"joint": {"type": "revolute", "parent": "wing", "origin": [900, 0, 0], "axis": [0, 1, 0]}}
    d["drivers"]["tab_input"] = {"coordinate": "tab", "motion": {"type": "sine", "amplitude": 3, "frequency": 1}}
    return al.model_from_dict(d)


@pytest.mark.parametrize("method", ["closed-form", "newton"])
def test_several_moving_drivers_see_the_toggle_between_samples(method):
    with pytest.raises(al.ToggleError) as e:
        al.simulate(seed_with_a_second_driver(45), TIMES, method=method)
    assert e.value.constraint == "CD"
    assert e.value.at == pytest.approx(math.asin(THETA / 45) / (2 * math.pi * 40), abs=1e-9)


def test_several_moving_drivers_no_false_alarm():
    r = al.simulate(seed_with_a_second_driver(38), TIMES)
    np.testing.assert_allclose(r.coordinate("tab"), 3 * np.sin(2 * np.pi * TIMES), atol=1e-9)


def test_newton_step_control_shortens_steps_as_a_determinant_falls():
    """The tracking step is refused when a block's |det| falls below half its value at
    the step's start, or below half the smaller end's at the predicted midpoint (here
    the design position, whose |det| are the design values)."""
    kin = al.Kinematics(al.load(SEED), method="newton")
    solver = kin.newton
    design = solver.design_dets
    q0 = np.zeros(kin.cm.n)
    assert not solver._dips(design, 0.9 * design, q0)
    assert solver._dips(design, 0.4 * design, q0)                    # falls by more than half
    assert solver._dips(3 * design, 3 * design, q0)                  # a dip at the midpoint
    assert not solver._dips(1.5 * design, 1.5 * design, q0)


@pytest.mark.parametrize("amplitude", [45, 38])
def test_the_verdict_equals_a_dense_newton_reference(amplitude):
    """The coarse closed-form verdict on [0, 0.1] s against Newton-Raphson sampled 1000
    times finer: both stop at CD's dead centre (the dense one at its first sample past
    it), or both run."""
    model = seed_with(SINE | {"amplitude": amplitude})
    coarse = dense = None
    try:
        al.simulate(model, np.array([0.0, 0.1]))
    except al.ToggleError as e:
        coarse = e
    try:
        al.simulate(model, np.linspace(0.0, 0.1, 1001), method="newton")
    except al.ToggleError as e:
        dense = e
    assert (coarse is None) == (dense is None) == (amplitude < THETA)
    if coarse is not None:
        assert coarse.constraint == dense.constraint == "CD"
        assert abs(coarse.at - dense.at) <= 1e-4
