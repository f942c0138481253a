"""Motion laws of drivers: values and first and second time derivatives.

Each law is checked against its closed form written out here by hand (sine;
the quintic smooth step 10 s^3 - 15 s^4 + 6 s^5; the clamped two-knot cubic
3 s^2 - 2 s^3) and its derivatives against central finite differences of the
law's own values.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aerolink.motion import Constant, Sine, SmoothRamp, Table

H = 1e-5        # finite-difference step, s


def fd(law, t, h=H):
    """Central differences of value and first derivative: (df/dt, d2f/dt2) estimates."""
    fp, f1p, _ = law.evaluate(t + h)
    fm, f1m, _ = law.evaluate(t - h)
    f0 = law.evaluate(t)[0]
    return (fp - fm) / (2 * h), (fp - 2 * f0 + fm) / h**2, (f1p - f1m) / (2 * h)


def sine(**kw):
    return Sine.model_validate({"type": "sine", **kw})


def ramp(**kw):
    return SmoothRamp.model_validate({"type": "smooth_ramp", **kw})


def table(times, values):
    return Table.model_validate({"type": "table", "times": times, "values": values})


# ---- sine ------------------------------------------------------------------------------

def test_sine_closed_form():
    law = sine(amplitude=15, frequency=0.5, offset=2)
    t = np.linspace(0, 3, 31)
    w = 2 * math.pi * 0.5
    f, f1, f2 = law.evaluate(t)
    np.testing.assert_allclose(f, 2 + 15 * np.sin(w * t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(f1, 15 * w * np.cos(w * t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(f2, -15 * w * w * np.sin(w * t), rtol=0, atol=1e-12)


def test_sine_quarter_period_values():
    law = sine(amplitude=15, frequency=0.5)    # period 2 s: peak at t = 0.5 s
    f, f1, f2 = law.evaluate(0.5)
    assert float(f) == pytest.approx(15.0, abs=1e-12)
    assert float(f1) == pytest.approx(0.0, abs=1e-12)
    assert float(f2) == pytest.approx(-15 * math.pi**2, rel=1e-12)
    assert float(law.evaluate(1.0)[0]) == pytest.approx(0.0, abs=1e-12)


def test_sine_offset_defaults_to_zero():
    assert sine(amplitude=1, frequency=1).offset == 0.0


@settings(max_examples=30, deadline=None)
@given(amp=st.floats(-100, 100), freq=st.floats(0.05, 5), off=st.floats(-50, 50), t=st.floats(0, 10))
def test_sine_derivatives_match_finite_differences(amp, freq, off, t):
    law = sine(amplitude=amp, frequency=freq, offset=off)
    _, f1, f2 = law.evaluate(t)
    d1, d2_from_f, d2_from_f1 = fd(law, t)
    scale = abs(amp) * (2 * math.pi * freq) ** 2 + 1e-9
    roundoff = 1e-15 * (abs(off) + abs(amp) + 1) / H          # of a difference quotient of f
    assert float(f1) == pytest.approx(float(d1), abs=1e-6 * scale + roundoff)
    assert float(f2) == pytest.approx(float(d2_from_f1), abs=1e-6 * scale + roundoff)
    assert float(f2) == pytest.approx(float(d2_from_f), abs=1e-3 * scale + roundoff / H)


# ---- smooth ramp -----------------------------------------------------------------------

def quintic(t, a, b, t0, T):
    """Hand closed form of the smooth step and its derivatives."""
    s = np.clip((t - t0) / T, 0, 1)
    h = b - a
    return (a + h * (10 * s**3 - 15 * s**4 + 6 * s**5),
            h * (30 * s**2 - 60 * s**3 + 30 * s**4) / T,
            h * (60 * s - 180 * s**2 + 120 * s**3) / T**2)


def test_smooth_ramp_closed_form():
    law = ramp(**{"from": -5, "to": 20, "start": 0.5, "duration": 2})
    t = np.linspace(-1, 4, 101)
    for got, want in zip(law.evaluate(t), quintic(t, -5, 20, 0.5, 2)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)


def test_smooth_ramp_end_values_and_midpoint():
    law = ramp(**{"from": 0, "to": 10, "start": 1, "duration": 2})
    f, f1, f2 = law.evaluate(np.array([0.0, 1.0, 2.0, 3.0, 5.0]))
    np.testing.assert_allclose(f, [0, 0, 5, 10, 10], atol=1e-12)
    # peak rate of the quintic step: 30/16 * h / T at mid-way
    assert f1[2] == pytest.approx(30 / 16 * 10 / 2, rel=1e-12)
    assert f2[2] == pytest.approx(0.0, abs=1e-12)


def test_smooth_ramp_is_c2_at_its_ends():
    law = ramp(**{"from": 0, "to": 10, "start": 1, "duration": 2})
    for edge in (1.0, 3.0):
        for eps in (1e-3, 1e-5, 1e-7):
            for t in (edge - eps, edge + eps):
                f, f1, f2 = law.evaluate(t)
                # first derivative ~ s^2, second ~ s: both vanish as the end is approached
                assert abs(float(f1)) <= 30 * 10 / 2 * (eps / 2) ** 2 * 1.01
                assert abs(float(f2)) <= 60 * 10 / 4 * (eps / 2) * 1.01
        f, f1, f2 = law.evaluate(edge)
        assert float(f1) == 0.0 and float(f2) == 0.0


def test_smooth_ramp_start_defaults_to_zero():
    law = ramp(**{"from": 1, "to": 2, "duration": 1})
    assert law.start == 0.0
    assert float(law.evaluate(0.0)[0]) == 1.0


@settings(max_examples=30, deadline=None)
@given(a=st.floats(-100, 100), b=st.floats(-100, 100), t0=st.floats(-2, 2), T=st.floats(0.1, 10),
       u=st.floats(0.001, 0.999))
def test_smooth_ramp_derivatives_match_finite_differences(a, b, t0, T, u):
    law = ramp(**{"from": a, "to": b, "start": t0, "duration": T})
    t = t0 + u * T            # strictly inside the ramp
    _, f1, f2 = law.evaluate(t)
    d1, _, d2 = fd(law, t, h=1e-6 * T)
    scale = abs(b - a) / min(T, 1) ** 2 + 1e-9
    assert float(f1) == pytest.approx(float(d1), abs=1e-5 * scale)
    assert float(f2) == pytest.approx(float(d2), abs=1e-4 * scale)


# ---- table -----------------------------------------------------------------------------

def test_table_interpolates_its_knots():
    times, values = [0.0, 0.5, 1.5, 2.0, 4.0], [0.0, 10.0, -3.0, 2.0, 7.5]
    f, _, _ = table(times, values).evaluate(np.array(times))
    np.testing.assert_allclose(f, values, rtol=0, atol=1e-12)


def test_table_two_knots_is_the_clamped_cubic():
    """Zero end slopes through (0, 1) and (2, 5): f = 1 + 4 (3 s^2 - 2 s^3), s = t / 2."""
    law = table([0, 2], [1, 5])
    t = np.linspace(0, 2, 21)
    s = t / 2
    f, f1, f2 = law.evaluate(t)
    np.testing.assert_allclose(f, 1 + 4 * (3 * s**2 - 2 * s**3), atol=1e-12)
    np.testing.assert_allclose(f1, 4 * (6 * s - 6 * s**2) / 2, atol=1e-12)
    np.testing.assert_allclose(f2, 4 * (6 - 12 * s) / 4, atol=1e-12)


def test_table_holds_its_end_values_outside():
    law = table([1, 2, 3], [4, -1, 6])
    f, f1, f2 = law.evaluate(np.array([-5.0, 0.999, 3.001, 10.0]))
    np.testing.assert_allclose(f, [4, 4, 6, 6], atol=1e-12)
    np.testing.assert_allclose(f1, 0, atol=0)
    np.testing.assert_allclose(f2, 0, atol=0)


def test_table_is_c2_at_interior_knots():
    law = table([0, 1, 2, 3], [0, 5, -2, 1])
    for k in (1.0, 2.0):
        lo, hi = law.evaluate(k - 1e-9), law.evaluate(k + 1e-9)
        for a, b in zip(lo, hi):
            assert float(a) == pytest.approx(float(b), abs=1e-6)


def test_table_zero_end_slopes():
    law = table([0, 1, 2, 3], [0, 5, -2, 1])
    assert float(law.evaluate(0.0)[1]) == pytest.approx(0.0, abs=1e-12)
    assert float(law.evaluate(3.0)[1]) == pytest.approx(0.0, abs=1e-12)


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_table_derivatives_match_finite_differences(data):
    n = data.draw(st.integers(2, 6))
    steps = data.draw(st.lists(st.floats(0.2, 2), min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[0.0], np.cumsum(steps)]).tolist()
    values = data.draw(st.lists(st.floats(-50, 50), min_size=n, max_size=n))
    law = table(times, values)
    u = data.draw(st.floats(0.01, 0.99))
    # a point inside one interval, away from the knots (the spline is C2 but FD across knots is rougher)
    k = data.draw(st.integers(0, n - 2))
    t = times[k] + u * (times[k + 1] - times[k])
    _, f1, f2 = law.evaluate(t)
    d1, _, d2 = fd(law, t, h=1e-6)
    scale = (max(values) - min(values) + 1e-9) / 0.2**2
    assert float(f1) == pytest.approx(float(d1), abs=1e-5 * scale)
    assert float(f2) == pytest.approx(float(d2), abs=1e-4 * scale)


# ---- constant and shapes ----------------------------------------------------------------

def test_constant():
    law = Constant.model_validate({"type": "constant", "value": -7.5})
    f, f1, f2 = law.evaluate(np.linspace(0, 1, 5))
    np.testing.assert_array_equal(f, -7.5)
    np.testing.assert_array_equal(f1, 0.0)
    np.testing.assert_array_equal(f2, 0.0)


@pytest.mark.parametrize("law", [
    sine(amplitude=1, frequency=1),
    ramp(**{"from": 0, "to": 1, "duration": 1}),
    table([0, 1, 2], [0, 1, 0]),
    Constant.model_validate({"type": "constant", "value": 2}),
], ids=["sine", "smooth_ramp", "table", "constant"])
def test_evaluate_keeps_the_shape_of_t(law):
    t = np.linspace(0, 2, 6).reshape(2, 3)
    for arr in law.evaluate(t):
        assert np.shape(arr) == (2, 3)
    for arr in law.evaluate(0.3):
        assert np.ndim(arr) == 0


@pytest.mark.parametrize("law", [sine(amplitude=2.0, frequency=1.0), ramp(**{"from": 0.0, "to": 1.0, "duration": 2.0}),
                                 table([0.0, 1.0, 2.0], [0.0, 1.0, 0.0]), Constant(type="constant", value=3.0)],
                         ids=["sine", "ramp", "table", "constant"])
@pytest.mark.parametrize("t", [1 + 2j, np.array([0.0, 0.5], dtype=complex), "abc", np.array([True])],
                         ids=["complex", "complex-array", "text", "bool"])
def test_times_must_be_real(law, t):
    """A complex time would lose its imaginary part in a float conversion: refused."""
    from aerolink.errors import ModelError

    with pytest.raises(ModelError, match="real numbers"):
        law.evaluate(t)
    assert law.evaluate(np.float32(0.5))[0] == pytest.approx(law.scalar()(0.5)[0], rel=1e-6)
