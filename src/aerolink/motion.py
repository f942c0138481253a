"""Motion laws of drivers: value and first and second time derivatives.

Every law is a small frozen value object with ``evaluate(t)`` returning
``(f, df/dt, d2f/dt2)`` as arrays of the shape of ``t`` (s), and
``scalar()`` returning the same as a plain-float function of one time, for
the real-time stepping API (no numpy overhead per call).  Values are in the
model's units of the driven quantity: the model angle unit for a revolute
coordinate, the model length unit for a prismatic coordinate or a rod's
extension.  Conversion to radians happens in the compiled model, not here.
"""
from __future__ import annotations

import math
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Field, model_validator

from ._schema import Num, PosNum, Strict
from .errors import ModelError


def _times(t) -> np.ndarray:
    """Times (s) as a float array; anything but real numbers (a complex time, which a
    float conversion would truncate, text, booleans) is a ModelError."""
    a = np.asarray(t)
    if a.dtype.kind not in "iuf":
        raise ModelError("t", f"times must be real numbers, got {a.dtype} values")
    return a.astype(float, copy=False)


class Sine(Strict):
    """``offset + amplitude * sin(2 pi frequency t)``; frequency in Hz."""

    type: Literal["sine"]
    amplitude: Num
    frequency: PosNum
    offset: Num = 0.0

    def evaluate(self, t):
        t = _times(t)
        w = 2.0 * math.pi * self.frequency
        s, c = np.sin(w * t), np.cos(w * t)
        return self.offset + self.amplitude * s, self.amplitude * w * c, -self.amplitude * w * w * s

    def scalar(self):
        a, w, off = self.amplitude, 2.0 * math.pi * self.frequency, self.offset

        def f(t):
            s, c = math.sin(w * t), math.cos(w * t)
            return off + a * s, a * w * c, -a * w * w * s

        return f


class SmoothRamp(Strict):
    """From ``from`` to ``to`` between ``start`` and ``start + duration`` (s).

    The quintic smooth step 10 s^3 - 15 s^4 + 6 s^5 has zero first and second
    derivatives at both ends, so the motion is twice continuously differentiable.
    """

    type: Literal["smooth_ramp"]
    from_: Num = Field(alias="from")
    to: Num
    start: Num = 0.0
    duration: PosNum

    def evaluate(self, t):
        t = _times(t)
        s = np.clip((t - self.start) / self.duration, 0.0, 1.0)
        h = self.to - self.from_
        f = self.from_ + h * s**3 * (10.0 - 15.0 * s + 6.0 * s * s)
        f1 = h * 30.0 * s * s * (1.0 - s) ** 2 / self.duration
        f2 = h * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / self.duration**2
        return f, f1, f2

    def scalar(self):
        return lambda t: tuple(float(x) for x in self.evaluate(t))


class Table(Strict):
    """Cubic spline through ``(times, values)`` with zero end slopes.

    Twice continuously differentiable inside the table; before the first and
    after the last time the value is held (the second derivative may jump
    there).
    """

    type: Literal["table"]
    times: tuple[Num, ...] = Field(min_length=2)
    values: tuple[Num, ...] = Field(min_length=2)

    @model_validator(mode="after")
    def _check(self):
        if len(self.times) != len(self.values):
            raise ValueError(f"times and values must have the same length ({len(self.times)} != {len(self.values)})")
        if any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise ValueError("times must be strictly increasing")
        return self

    def spline(self):
        from scipy.interpolate import CubicSpline

        return CubicSpline(self.times, self.values, bc_type="clamped")

    def scalar(self):
        import bisect

        sp = self.spline()
        x, coef = [float(v) for v in sp.x], sp.c.T.tolist()     # per interval: c3, c2, c1, c0
        lo, hi = x[0], x[-1]

        def f(t):
            if t <= lo or t >= hi:
                return float(self.values[0] if t <= lo else self.values[-1]), 0.0, 0.0
            i = min(bisect.bisect_right(x, t) - 1, len(coef) - 1)
            c3, c2, c1, c0 = coef[i]
            h = t - x[i]
            return ((c3 * h + c2) * h + c1) * h + c0, (3 * c3 * h + 2 * c2) * h + c1, 6 * c3 * h + 2 * c2

        return f

    def evaluate(self, t):
        t = _times(t)
        spline = self.spline()
        tc = np.clip(t, self.times[0], self.times[-1])
        inside = (t >= self.times[0]) & (t <= self.times[-1])
        return spline(tc), np.where(inside, spline(tc, 1), 0.0), np.where(inside, spline(tc, 2), 0.0)


class Constant(Strict):
    """A constant value."""

    type: Literal["constant"]
    value: Num

    def evaluate(self, t):
        t = _times(t)
        z = np.zeros_like(t)
        return z + self.value, z, z

    def scalar(self):
        v = self.value
        return lambda t: (v, 0.0, 0.0)


Motion = Annotated[Union[Sine, SmoothRamp, Table, Constant], Field(discriminator="type")]
"""A driver's motion law, chosen by its ``type`` key."""
