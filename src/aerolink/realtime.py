"""A deterministic fixed-step simulator of forward dynamics, for real time.

``rt = realtime(model, dt)`` integrates the compiled reduced equations of
:mod:`aerolink.reduced` (the closed-form route; a model that needs the general
route is refused) with classical RK4 at the fixed step dt, in a numba loop that
does no Python work per step.  The inputs are held over a step (zero-order
hold): an effort on each released driver, and a scale per surface on its hinge
moment (the dynamic pressure ratio); a driver moved by a position input follows
the parabola of step 0 below.  Dependent coordinates come from the kinematics at
every evaluation, so there is no constraint drift.

One step of size h from the state y = [z, zd, dissipated, applied] (kernel
units: rad, model length; the model's force unit), every derivative evaluation
``f(y) = aerolink._kernels.derivative(..., y, fext, held, out, work, flags)``
with the one buffer ``out``, so that each evaluation's kinematics continues from
the q of the one before (across stages and steps):

0. Each driver moved by position, from where it is (u) to its input T: its rate
   becomes ``(T - u) / h - 0.5 h a`` and its acceleration over the stages ``a =
   1.5 d2 - 0.5 d2'``, where ``d2 = (T - 2 u + u') / h^2`` is the second difference
   of the inputs (u' where it was a step before, d2' the last step's d2): the
   parabola to T with d2 extrapolated to mid-step.  The last evaluation, at the
   new state, takes ``2 a - d2`` (d2 extrapolated to the step's end).
1. ``k1 = f(y)``, ``k2 = f(y + (0.5 h) k1)``, ``k3 = f(y + (0.5 h) k2)``,
   ``k4 = f(y + h k3)`` and ``y' = y + (h / 6) (((k1 + 2 k2) + 2 k3) + k4)``,
   entry by entry in that order.  k1 is the previous step's last evaluation where
   that was of the same state at the same efforts and held stop (the same numbers,
   not computed twice).
2. A dead centre at any evaluation (its status >= 0), or any other status but -1,
   fails the step, and the state stays where it was (position inputs included).
3. The joint stops, in the order of :func:`aerolink.forward._stops`, after
   ``f(y')``: the first stop whose coordinate q_j is beyond its bound (``side
   (q_j - bound) > 0``) and moves further out (``side vn > 0``, ``vn = B_j zd``)
   takes, with ``w = Mr^-1 B_j^T`` over the released coordinates (Gauss
   elimination without pivoting: Mr is positive definite; w is 0 on the driven
   ones, and a stop that only they move fails the step: FAILED_DRIVEN) and
   ``g = B_j w``, ``z += w (bound - q_j) / g`` (one linear
   position correction) and ``zd -= w (1 + e) vn / g`` (a restitution impulse,
   ``vn -> -e vn``); the kinetic energy this takes, ``0.5 zd^T Mr zd`` before
   minus after with the Mr of ``f(y')``, joins the dissipated energy, and
   ``f`` is evaluated again at the corrected state.
4. A spherical or free joint whose middle Cardan turn reaches
   :data:`aerolink.forward.SWITCH` fails the step (forward dynamics changes
   chart there; the fixed-step simulator cannot).

The outputs are those of the last evaluation, at the new state.  Reruns with
the same inputs are bit-identical (no reordering, no fastmath).
"""
from __future__ import annotations

import math
import sys
import types
import functools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numba
import numpy as np

from . import _kernels, _layout as layout
from ._compile import fresh
from ._kernels import SINGULAR, derivative
from ._schema import real_array
from .errors import ModelError, SolveError
from .tables import ColumnTable

if TYPE_CHECKING:
    from .statics import LoadsResult

FAILED_STOP = -3
"""Status of a step whose stop impulse met a reduced mass matrix that is not positive definite."""
FAILED_CHART = -2
"""Status of a step that brought a spherical or free joint's middle Cardan turn to SWITCH."""
FAILED_FINITE = -4
"""Status of a step whose new state is not finite (an effort far too large for the step)."""
FAILED_DRIVEN = -6
"""Status of a step whose position inputs drive a coordinate into a stop that no released
coordinate can keep it off."""
_DRIVEN_W = layout.FLOAT_WIDTH[layout.DRIVEN]
"""The width of a driver's row of the DRIVEN section: (flag, acceleration)."""


@numba.njit(inline="always")
def _twice_kinetic(out, ys, k):
    """zd^T Mr zd with Mr the first k * k entries of out and zd = ys[k:2k], summed row by row."""
    total = 0.0
    for i in range(k):
        acc = 0.0
        for c in range(k):
            acc += out[i * k + c] * ys[k + c]
        total += ys[k + i] * acc
    return total


@numba.njit(cache=True)
def _advance(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO,
             y, fx, h, nsteps, every, stop_j, stop_bound, stop_side, stop_e, stop_stick, held, middles, switch,
             driven, target, start, second, keep, ys, bj, w, M, stages, memo, kfx, out, saved, work, flags, Y, OUT, YD):
    """Advance y by nsteps steps of h (see the module docstring); fx (3, k): the efforts at a
    step's start, middle and end; held (1,): the stop the state rests on (-1: none), carried
    from step to step; every > 0: y, out, and dy/dt with the coordinate a stop held (-1:
    none) after each every-th step into the rows of Y, OUT and YD (2k + 3).
    driven (k,): 1 for a driver moved by its position input target (k,, kernel units): over
    the step, the parabola from where it is to the target, its acceleration the second
    difference of (start, where it is, target) extrapolated to mid-step with the last step's
    (second); start (k,): where it was at the last step's start.  The last evaluation, at
    the step's end, takes the second difference extrapolated to the end (the acceleration
    goes to DF's DRIVEN section).  keep (4, k): workspace (a failed step puts the driven
    rates, start, second and accelerations back from it).
    ys, bj, w, M, stages (4, 2k + 2), work and flags: workspace (nothing is allocated).
    memo (1,): 1 where stages[0] holds f(y) at the efforts kfx (k,) and the held stop, as the
    last step's final evaluation leaves it (a step's first stage is then that evaluation).
    Returns (steps done, status: -1, the op of a dead centre, FAILED_CHART, FAILED_STOP,
    FAILED_FINITE, FAILED_DRIVEN or aerolink._kernels.SINGULAR); out then holds the evaluation of y, saved a
    copy of it."""
    k, n = DI[IO[layout.SIZES]], DI[IO[layout.SIZES] + 1]
    m = 2 * k + 2
    nout = out.shape[0]
    last = nout - 1
    qo = k * k + k + 4
    bo = qo + 2 * n
    half = 0.5 * h
    h6 = h / 6.0
    rec = 0
    k1, k2, k3, k4 = stages[0], stages[1], stages[2], stages[3]
    for step in range(nsteps):
        hs = held[0]
        hj = stop_j[hs] if hs >= 0 else -1
        status = -1
        for i in range(k):                       # position inputs: the parabola that reaches them
            if driven[i] != 0:
                d2 = (target[i] - 2.0 * y[i] + start[i]) / (h * h)     # u'' half a step back
                acc = 1.5 * d2 - 0.5 * second[i]
                rate = (target[i] - y[i]) / h - 0.5 * h * acc
                slot = FO[layout.DRIVEN] + _DRIVEN_W * i + 1
                if rate != y[k + i] or acc != DF[slot]:
                    memo[0] = 0
                keep[0, i], keep[1, i], keep[2, i], keep[3, i] = y[k + i], start[i], second[i], DF[slot]
                y[k + i] = rate
                DF[slot] = acc
                start[i] = y[i]
                second[i] = d2
        for stage in range(5):
            if stage == 0:
                reuse = memo[0] == 1
                for i in range(k):
                    reuse = reuse and fx[0, i] == kfx[i]
                if reuse:                        # k1 = f(y) and out its evaluation already
                    continue
                for i in range(m):
                    ys[i] = y[i]
            elif stage == 1:
                for i in range(m):
                    ys[i] = y[i] + half * k1[i]
            elif stage == 2:
                for i in range(m):
                    ys[i] = y[i] + half * k2[i]
            elif stage == 3:
                for i in range(m):
                    ys[i] = y[i] + h * k3[i]
            else:
                for i in range(k):               # the driven accelerations at the step's end
                    if driven[i] != 0:
                        slot = FO[layout.DRIVEN] + _DRIVEN_W * i + 1
                        DF[slot] = 2.0 * DF[slot] - second[i]       # 2 d2 - (the last step's d2)
                for i in range(m):
                    ys[i] = y[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            row = 0 if stage == 0 else (1 if stage < 3 else 2)
            d = derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO,
                           ys, fx[row], hj, out, work, flags)
            status = int(out[last])
            if status != -1:
                break
            if stage == 0:
                k1[:] = d
            elif stage == 1:
                k2[:] = d
            elif stage == 2:
                k3[:] = d
            elif stage == 3:
                k4[:] = d
            else:
                k1[:] = d                        # the rates at the new state (k1 is free now)
        final = hj                               # the held coordinate of the last evaluation
        for i in range(m):
            if status == -1 and not np.isfinite(ys[i]):
                status = FAILED_FINITE
        if status == -1 and hs >= 0 and stop_side[hs] * out[nout - 2] > 0.0:
            hs = -1                              # the stop would pull: it lets go
        fired = -1
        if status == -1:
            # of the stops passed and moving out, the one passed first (the deepest for its speed)
            best = 0.0
            for s in range(stop_j.shape[0]):
                if s == held[0]:
                    continue
                j, side = stop_j[s], stop_side[s]
                past = side * (out[qo + j] - stop_bound[s])
                if past > 0.0:
                    vn = 0.0
                    for i in range(k):
                        vn += out[bo + i * n + j] * ys[k + i]
                    if side * vn > 0.0 and (fired < 0 or past / (side * vn) > best):
                        fired = s
                        best = past / (side * vn)
            if fired >= 0 and hs >= 0:
                status = FAILED_STOP                 # two stops in contact at once
        if fired >= 0 and status == -1:
            j = stop_j[fired]
            for i in range(k):                   # over the released coordinates (identity rows else)
                bj[i] = out[bo + i * n + j]
                w[i] = bj[i] if driven[i] == 0 else 0.0
                for c in range(k):
                    M[i, c] = out[i * k + c] if driven[i] == 0 and driven[c] == 0 else (1.0 if i == c else 0.0)
            for p in range(k):                   # M w = B_j^T: Gauss elimination, no pivoting
                if not M[p, p] > 0.0:
                    status = FAILED_STOP
                    break
                for r in range(p + 1, k):
                    f = M[r, p] / M[p, p]
                    for c in range(p + 1, k):
                        M[r, c] -= f * M[p, c]
                    w[r] -= f * w[p]
        if fired >= 0 and status == -1:
            for p in range(k - 1, -1, -1):
                acc = w[p]
                for c in range(p + 1, k):
                    acc -= M[p, c] * w[c]
                w[p] = acc / M[p, p]
            g = 0.0
            vn = 0.0
            for i in range(k):
                g += bj[i] * w[i]
                vn += bj[i] * ys[k + i]
            if not g > 1e-300:
                status = FAILED_DRIVEN               # only position inputs move this coordinate
        if fired >= 0 and status == -1:
            before = _twice_kinetic(out, ys, k)
            # no rebound below what a step's acceleration into the stop gives (else it would
            # chatter on it at the step's scale): a_n = B_j zdd + b_j at the new state
            an = out[qo + n + j]
            for i in range(k):
                an += bj[i] * k1[k + i]
            e = stop_e[fired] if stop_e[fired] * abs(vn) > stop_stick[fired] + 2.0 * h * abs(an) else 0.0
            qj = out[qo + j]
            for i in range(k):
                ys[i] += w[i] * (stop_bound[fired] - qj) / g
                ys[k + i] -= w[i] * (1.0 + e) * vn / g
            after = _twice_kinetic(out, ys, k)
            ys[2 * k] += 0.5 * before - 0.5 * after
            if e == 0.0:
                hs = fired                       # too slow to rebound: it rests on the stop
            final = stop_j[hs] if hs >= 0 else -1
            d = derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO,
                           ys, fx[2], final, out, work, flags)
            k1[:] = d
            status = int(out[last])
        if status == -1:
            for c in range(middles.shape[0]):
                if abs(np.sin(out[qo + middles[c]])) >= switch:
                    status = FAILED_CHART
        if status != -1:
            for i in range(nout):                # back to the last good state's evaluation
                out[i] = saved[i]
            for i in range(k):                   # and the position inputs' state before the step
                if driven[i] != 0:
                    y[k + i], start[i], second[i] = keep[0, i], keep[1, i], keep[2, i]
                    DF[FO[layout.DRIVEN] + _DRIVEN_W * i + 1] = keep[3, i]
            memo[0] = 0
            return step, status
        held[0] = hs
        memo[0] = 1 if final == (stop_j[hs] if hs >= 0 else -1) else 0
        for i in range(k):
            kfx[i] = fx[2, i]
        for i in range(m):
            y[i] = ys[i]
        for i in range(nout):
            saved[i] = out[i]
        if every > 0 and (step + 1) % every == 0:
            for i in range(m):
                Y[rec, i] = y[i]
            for i in range(nout):
                OUT[rec, i] = out[i]
            for i in range(m):
                YD[rec, i] = k1[i]
            YD[rec, m] = final                   # the coordinate a stop held in that evaluation
            rec += 1
    return nsteps, -1


fresh([_advance], _kernels, layout, _kernels.joints)             # it compiles the kernel's derivative in


def realtime(model, dt: float = 1e-3, positions=()) -> RealTime:
    """The fixed-step simulator of a model: see :class:`RealTime`."""
    return RealTime(model, dt, positions)


@dataclass(frozen=True, eq=False)
class RealTimeResult(ColumnTable):
    """A fixed-step run: time (N,) s and each output (N,) by its name (see RealTime.outputs),
    and :attr:`loads`: efforts, rod forces and reactions along it, as ``aerolink loads`` gives
    them with d'Alembert's inertia wrenches (computed when first asked for)."""

    time: np.ndarray
    values: dict
    loads_of: Callable = field(default=None, repr=False)

    @functools.cached_property
    def loads(self) -> LoadsResult:
        """Efforts, rod forces and reactions at the run's samples, inertia, gravity, hinge
        moments and elements included (a LoadsResult): the efforts are those each driver
        applies (its effort input, or what its position input takes); a stop that holds a
        coordinate acts on its joint with the force that holds it.  ModelError after a run
        with a hinge-moment scale other than 1."""
        if self.loads_of is None:
            raise ModelError("loads", "this result has no loads")
        return self.loads_of()

    def __len__(self) -> int:
        return len(self.time)

    def columns(self) -> dict:
        return {"time": self.time} | self.values


class RealTime:
    """A model's forward dynamics at a fixed step dt (s), deterministic and compiled.

    Inputs (:meth:`set_input`, held over each step): the effort of each released driver
    (model units: a torque, force x length, on an angle driver; a force on a length or a
    rod) and ``scale:<surface>``, a factor on that surface's hinge moment (default 1).
    A driver with a force law applies it too, at each RK4 stage's time.
    ``positions``: drivers moved by a position input instead, ``position:<driver>`` (model
    units; the model's initial value until set, read as samples of a smooth motion): each
    step takes the driver from where it is to the input on a parabola, its acceleration the
    inputs' second difference extrapolated to mid-step (second order in the step: the
    efforts' error falls 4x when the step halves), and its ``effort:<driver>`` output is
    the effort that motion takes.  A stop that
    only position inputs move is an error when they drive into it; the energy outputs do
    not count the work of position inputs.
    Outputs (:meth:`output`, names in :attr:`outputs`, model units): ``q:<coordinate>``,
    ``qd:<coordinate>``, ``deflection:<surface>``, ``effort:<driver>`` (what it applies:
    its input and force law, or for a driver moved by position what its motion takes),
    ``force:<rod>`` (each rod's axial force, tension positive, by virtual work along its
    length at the state and its accelerations; a driven rod's is its driver's effort)
    and ``energy.kinetic``, ``energy.potential``, ``energy.dissipated`` (dampers and stop
    impacts, accumulated), ``energy.applied`` (work of hinge moments, loads and efforts,
    accumulated).  The step is that of the module docstring.

    Raises ModelError for a bad dt, a model that needs the general route, an initial
    position beyond a stop, a coordinate that moves no mass, or a position input on
    something that is not a released driver or on a driver with a force law.
    """

    def __init__(self, model, dt: float = 1e-3, positions=()):
        from .dynamics import Dynamics
        from .forward import SWITCH, _charts, _stops, _switchable
        from .statics import surface_signs

        try:
            value = real_array(dt, "dt")
        except ModelError:
            value = np.array(np.nan)
        if value.ndim != 0 or not 0.0 < value < np.inf:
            raise ModelError("dt", f"must be one positive finite time step in s, got {dt!r}")
        self.dt = float(value)
        dyn = Dynamics(model)
        if dyn.compiled is None:
            raise ModelError(*_general_reason(dyn))
        check_step(dyn, self.dt)
        self.dyn, c, cm = dyn, dyn.compiled, dyn.cm
        self.k, self.n = dyn.k, cm.n
        self._c = c
        self._DF = c.DF.copy()                  # the hinge-moment scales act on this copy
        self._base = c.DF.copy()
        so, to = c.FO[layout.SURFACES_F], c.FO[layout.TABLE_Y]
        width = c.DI[c.IO[layout.SIZES] + 3]
        self._signs = surface_signs(dyn.kin)
        self._surfaces = {}                     # name: (indices of its hinge-moment parameters in DF)
        for i, name in enumerate(self._signs):
            if c.DI[c.IO[layout.SURFACES_I] + 4 * i + 3] == 1:
                idx = to + width * i + np.arange(c.DI[c.IO[layout.TABLE_LENGTHS] + i])
            else:
                idx = np.array([so + 4 * i + 1, so + 4 * i + 2])
            self._surfaces[name] = idx
        self._drivers = [d for d in cm.driver_names if d not in dyn.free_drivers]
        positions = [positions] if isinstance(positions, str) else list(positions)
        for d in positions:
            if d not in self._drivers:
                raise ModelError(f"positions.{d}", f"is not a driver (expected one of {', '.join(self._drivers)})")
            if dyn.forces[cm.driver_names.index(d)] is not None:
                raise ModelError(f"drivers.{d}.force", "a driver moved by a position input cannot have a force law")
        self._driven = np.array([1 if d in positions else 0 for d in cm.driver_names], dtype=np.int64)
        self._DF[c.FO[layout.DRIVEN]:c.FO[layout.DRIVEN + 1]:_DRIVEN_W] = self._driven     # (flag, acceleration) rows
        self._target = np.zeros(self.k)         # the position inputs, kernel units
        self._before = np.zeros(self.k)         # the driven coordinates at the last step's start
        self._second = np.zeros(self.k)         # and the second difference of their inputs there
        self._keep = np.zeros((4, self.k))      # (the step's workspace for them)
        self._positions = [d for d in cm.driver_names if d in positions]
        stops = _stops(dyn)
        self._stops = stops
        self._stop_j = np.array([s[0] for s in stops], dtype=np.int64)
        self._stop_bound = np.array([s[1] for s in stops], dtype=float)
        self._stop_side = np.array([s[2] for s in stops], dtype=float)
        self._stop_e = np.array([s[3] for s in stops], dtype=float)
        self._stop_stick = stop_sticks(dyn, stops)      # slower into a stop, no rebound: it rests there
        self._held = np.array([-1], dtype=np.int64)
        self._middles = np.array([c_[1] + 1 for c_ in _charts(dyn) if _switchable(dyn, c_)], dtype=np.int64)
        self._switch = float(SWITCH)
        self._laws = any(f is not None for f in dyn.forces)
        self._conv = np.where(cm.is_angle, 1.0 / model.angle_scale(), 1.0)
        k = self.k
        self.y = np.zeros(2 * k + 2)
        self._ys = np.zeros(2 * k + 2)
        self._bj, self._w, self._M = np.zeros(k), np.zeros(k), np.zeros((k, k))
        self._stages = np.zeros((4, 2 * k + 2))
        self._memo, self._kfx = np.zeros(1, dtype=np.int64), np.zeros(k)
        self._saved = np.zeros_like(c.out)
        self._noY, self._noOUT = np.zeros((0, 2 * k + 2)), np.zeros((0, c.out.shape[0]))
        self._noYD = np.zeros((0, 2 * k + 3))
        self._input = np.zeros(k)
        self._fx = np.zeros((3, k))              # the efforts at a step's start, middle and end
        self.outputs = ([f"q:{c_}" for c_ in cm.coordinates] + [f"qd:{c_}" for c_ in cm.coordinates]
                        + [f"deflection:{s}" for s in self._surfaces] + [f"effort:{d}" for d in self._drivers]
                        + [f"force:{r}" for r in c.rods]
                        + ["energy.kinetic", "energy.potential", "energy.dissipated", "energy.applied"])
        """The output names, in order."""
        self.reset()

    # ---- inputs ------------------------------------------------------------------------
    @property
    def inputs(self) -> list:
        """The input names: the released drivers (efforts), position:<driver> for those moved
        by position, then scale:<surface>."""
        return ([d for d in self._drivers if d not in self._positions] + [f"position:{d}" for d in self._positions]
                + [f"scale:{s}" for s in self._surfaces])

    def set_input(self, name: str, value: float) -> None:
        """Hold an input at value from the next step on (see the class docstring)."""
        v = real_array(value, f"inputs.{name}")
        if v.ndim != 0:
            raise ModelError(f"inputs.{name}", "must be one number")
        v = float(v)
        if isinstance(name, str) and name.startswith("scale:") and name[6:] in self._surfaces:
            idx = self._surfaces[name[6:]]
            self._DF[idx] = self._base[idx] * v
            self._memo[0] = 0                    # the last evaluation is not that of the new scale
        elif isinstance(name, str) and name.startswith("position:") and name[9:] in self._positions:
            i = self.dyn.cm.driver_names.index(name[9:])
            self._target[i] = v * self.dyn.cm.driver_scale[i]
        elif name in self._drivers and name not in self._positions:
            self._input[self.dyn.cm.driver_names.index(name)] = v
        else:
            raise ModelError(f"inputs.{name}", f"unknown input (expected one of {', '.join(self.inputs)})")

    # ---- state -------------------------------------------------------------------------
    def reset(self, initial: dict | None = None) -> None:
        """Back to t = 0 at the model's initial state, or at ``{coordinate: (q, qd)}`` (model
        units) for the independent coordinates (the others as in the model's initial state).
        The inputs keep their values, except the position inputs: they start where their
        drivers are, at rest."""
        dyn, cm = self.dyn, self.dyn.cm
        z0, zd0 = dyn.initial()
        if initial is not None:
            keys = {(dyn.model.drivers[d].coordinate or d): i for i, d in enumerate(cm.driver_names)}
            for key, value in initial.items():
                if key not in keys:
                    raise ModelError(f"initial.{key}", "is not an independent coordinate (expected one of "
                                     f"{', '.join(sorted(keys))})")
                v = real_array(value, f"initial.{key}")
                if v.shape != (2,):
                    raise ModelError(f"initial.{key}", "must be (q, qd) in model units")
                z0[keys[key]], zd0[keys[key]] = v * cm.driver_scale[keys[key]]
        c = self._c
        on = self._driven == 1
        self._target[on] = self._before[on] = z0[on]     # the position inputs start where they are, at rest
        self._second[:] = 0.0
        zd0[on] = 0.0
        self._DF[c.FO[layout.DRIVEN] + 1:c.FO[layout.DRIVEN + 1]:_DRIVEN_W] = 0.0
        y = np.concatenate([z0, zd0, [0.0, 0.0]])
        c.out[:] = 0.0                          # the kinematics starts from the design position
        fext = self._input + self.dyn.force_laws(0.0) if self._laws else self._input.copy()
        derivative(*c.kernel_args, c.DI, c.IO, self._DF, c.FO, y, fext, -1, c.out, c.work, c.flags)
        try:
            if c.status >= 0:
                raise dyn._dead_centre(c.status, z0)
            dyn.check_mass(c.Mr)
            if c.status == SINGULAR:
                raise SolveError("the reduced mass matrix is singular at the initial state")
            for j, bound, side, _, where in self._stops:
                if side * (c.q[j] - bound) > 1e-12 * max(1.0, abs(bound)):
                    raise ModelError(where, "the initial position is beyond this stop")
        except (ModelError, SolveError):
            c.out[:] = self._saved              # a refused reset leaves the state as it was
            raise
        self.y[:], self._saved[:] = y, c.out
        self._held[0] = -1
        self._memo[0] = 0
        self.steps = 0

    @property
    def time(self) -> float:
        """s: steps taken since the reset times dt."""
        return self.steps * self.dt

    @property
    def state(self) -> np.ndarray:
        """A copy of y = [z (k), zd (k), dissipated, applied], kernel units."""
        return self.y.copy()

    # ---- stepping ----------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance n steps of dt at the inputs held; SolveError at a dead centre (the state
        stays at the last step done)."""
        if not (isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 0):
            raise ModelError("n", f"must be a whole number of steps >= 0, got {n!r}")
        if not self._laws:
            self._fx[:] = self._input
            self._call(int(n), 0, self._noY, self._noOUT, self._noYD)
            return
        for _ in range(int(n)):                 # the force laws at each step's start, middle and end
            self._efforts()
            self._call(1, 0, self._noY, self._noOUT, self._noYD)

    def run(self, t_end: float, every: int = 1) -> RealTimeResult:
        """From the current state to time t_end (s; rounded to whole steps): the outputs now and
        after every `every`-th step."""
        t_end = float(real_array(t_end, "t_end"))
        if not (isinstance(every, (int, np.integer)) and not isinstance(every, bool) and every >= 1):
            raise ModelError("every", f"must be a whole number of steps >= 1, got {every!r}")
        total = max(0, math.floor(t_end / self.dt + 1e-9) - self.steps)
        N = total // every
        m = 2 * self.k + 2
        Y, OUT, YD = np.zeros((N + 1, m)), np.zeros((N + 1, self._c.out.shape[0])), np.zeros((N + 1, m + 1))
        Y[0], (YD[0], OUT[0]) = self.y, self._rates()
        scaled = [s for s, idx in self._surfaces.items() if not np.array_equal(self._DF[idx], self._base[idx])]
        times = self.time + self.dt * every * np.arange(N + 1)
        if not self._laws:
            self._fx[:] = self._input
            self._call(N * every, every, Y[1:], OUT[1:], YD[1:])
        else:
            for i in range(N * every):
                self._efforts()
                last = (i + 1) % every == 0
                r = (i + 1) // every
                self._call(1, 1 if last else 0, Y[r:r + 1] if last else self._noY,
                           OUT[r:r + 1] if last else self._noOUT, YD[r:r + 1] if last else self._noYD)
        return RealTimeResult(times, self._values(Y, OUT, YD, times),
                              functools.partial(self._loads, times, Y, OUT, YD, scaled))

    def _rates(self) -> tuple[np.ndarray, np.ndarray]:
        """(dy/dt and the coordinate a stop holds (-1: none), the kernel's out) at the current
        state, at the efforts now (the inputs as set) and the driven accelerations of its
        evaluation (the kernels' buffers are left as they were)."""
        hj = self._stop_j[self._held[0]] if self._held[0] >= 0 else -1
        fext = self._input + (self.dyn.force_laws(self.time) if self._laws else 0.0)
        c = self._c
        if self._memo[0] == 1 and np.array_equal(fext, self._kfx):     # the last step's final evaluation
            return np.append(self._stages[0], hj), c.out.copy()
        kept = c.out.copy()
        yd = derivative(*c.kernel_args, c.DI, c.IO, self._DF, c.FO, self.y.copy(), np.asarray(fext, dtype=float),
                        hj, c.out, c.work, c.flags)
        yd, out = np.append(yd, hj), c.out.copy()
        c.out[:] = kept
        return yd, out

    def _loads(self, times, Y, OUT, YD, scaled) -> LoadsResult:
        """The loads of a run's samples (see RealTimeResult.loads)."""
        from .closedform import solve
        from .dynamics import _loads
        from .kinematics import KinematicsResult

        if scaled:
            raise ModelError(f"inputs.scale:{scaled[0]}", "the loads of a run with a hinge-moment scale other than 1 "
                             "are not computed (the statics take the model's hinge moments)")
        k, n, cm = self.k, self.n, self.dyn.cm
        qo = k * k + k + 4
        Z, Zd, Zdd = Y[:, :k], Y[:, k:2 * k], YD[:, k:2 * k]
        held = YD[:, 2 * k + 2].astype(int)      # a stop's force, the multiplier, where one holds
        stops = held, np.where(held >= 0, OUT[:, -2], 0.0)
        Q, Qd, Qdd, X, V, A, *_ = solve(self.dyn.kin.program, cm, Z, Zd, Zdd, OUT[0, qo:qo + n])
        conv = np.where(cm.is_angle, 1.0 / self.dyn.model.angle_scale(), 1.0)
        kres = KinematicsResult("time", times, cm.coordinates, cm.is_angle, Q * conv, Qd * conv, Qdd * conv,
                                cm.point_names, X, V, A, np.zeros(len(times)), self.dyn.model.units.model_dump())
        return _loads(self.dyn, kres, Z / cm.driver_scale, stops)

    def _rod_forces(self, Y, OUT, YD, times) -> np.ndarray:
        """(N, rods) the rods' axial forces at states Y with their evaluations OUT and rates YD:
        each an evaluation of its own, at its efforts, driven accelerations and held stop."""
        c, k, n = self._c, self.k, self.n
        qo = k * k + k + 4
        DF = self._DF.copy()
        acc = slice(c.FO[layout.DRIVEN] + 1, c.FO[layout.DRIVEN + 1], _DRIVEN_W)
        on = self._driven == 1
        F = np.empty((len(Y), len(c.rods)))
        for i in range(len(Y)):
            fext = self._input + self.dyn.force_laws(times[i]) if self._laws else self._input
            DF[acc] = np.where(on, YD[i, k:2 * k], 0.0)
            F[i] = c.rod_forces(Y[i], fext, int(YD[i, 2 * k + 2]), DF, OUT[i, qo:qo + n])
        return F

    def _efforts(self) -> None:
        """The efforts of the next step (the inputs plus the force laws) at its start, middle
        and end, the times of the RK4 stages (its end at the next step's start time, so that
        the next step can take this one's final evaluation as its first)."""
        t = self.time
        for row, at in enumerate((t, t + 0.5 * self.dt, (self.steps + 1) * self.dt)):
            self._fx[row] = self._input + self.dyn.force_laws(at)

    def _call(self, n: int, every: int, Y, OUT, YD) -> None:
        c = self._c
        done, status = _advance(*c.kernel_args, c.DI, c.IO, self._DF, c.FO, self.y, self._fx, self.dt, n, every,
                                self._stop_j, self._stop_bound, self._stop_side, self._stop_e, self._stop_stick,
                                self._held, self._middles,
                                self._switch, self._driven, self._target, self._before, self._second, self._keep,
                                self._ys, self._bj, self._w, self._M, self._stages, self._memo, self._kfx,
                                c.out, self._saved,
                                c.work, c.flags, Y, OUT, YD)
        self.steps += done
        if status == -1:
            return
        at = f"t = {self.time:.6g} s"
        if status == FAILED_CHART:
            raise SolveError(f"fixed-step dynamics stopped at {at}: a spherical or free joint nears its Cardan "
                             "singularity, where forward dynamics changes chart (use aerolink dynamics without "
                             "--fixed-step)", at=self.time)
        if status == FAILED_STOP:
            raise SolveError(f"fixed-step dynamics stopped at {at}: a stop is hit while another holds, or the "
                             "reduced mass matrix is not positive definite at the impact", at=self.time)
        if status == SINGULAR:
            raise SolveError(f"fixed-step dynamics stopped at {at}: the reduced mass matrix is singular",
                             at=self.time)
        if status == FAILED_DRIVEN:
            raise SolveError(f"fixed-step dynamics stopped at {at}: the position inputs drive a coordinate into "
                             "its stop, and no released coordinate can keep it there", at=self.time)
        if status == FAILED_FINITE:
            raise SolveError(f"fixed-step dynamics stopped at {at}: the state is not finite after the step (an "
                             "effort or a stiffness far too large for the step)", at=self.time)
        e = self.dyn._dead_centre(status, self.y[:self.k])
        raise type(e)(f"fixed-step dynamics stopped at {at}: {e}", e.constraint, self.time)

    # ---- outputs -----------------------------------------------------------------------
    def output(self, name: str) -> float:
        """One output at the current state (model units; names in :attr:`outputs`)."""
        if name not in self.outputs:
            raise ModelError(f"outputs.{name}", f"unknown output (expected one of {', '.join(self.outputs)})")
        yd, out = self._rates() if name.startswith("force:") else (None, self._c.out)
        v = self._values(self.y[None], out[None], None if yd is None else yd[None], np.array([self.time]), name)
        return float(v[name][0])

    def _values(self, Y, OUT, YD, times, only=None) -> dict:
        """The outputs {name: (N,)} of states Y (N, 2k + 2) with their evaluations OUT (N, len(out))
        and rates YD (N, 2k + 3; :meth:`_rates`; needed for the rods' forces only)."""
        k, n, cm = self.k, self.n, self.dyn.cm
        qo = k * k + k + 4
        N = len(Y)
        want = (lambda name: True) if only is None else (lambda name: name == only)
        out = {}
        Q = OUT[:, qo:qo + n] * self._conv
        if any(want(f"qd:{c_}") for c_ in cm.coordinates):
            B = OUT[:, qo + 2 * n:qo + 2 * n + k * n].reshape(N, k, n)
            Qd = np.einsum("Nkn,Nk->Nn", B, Y[:, k:2 * k]) * self._conv
        for j, c_ in enumerate(cm.coordinates):
            if want(f"q:{c_}"):
                out[f"q:{c_}"] = Q[:, j]
        for j, c_ in enumerate(cm.coordinates):
            if want(f"qd:{c_}"):
                out[f"qd:{c_}"] = Qd[:, j]
        body = {b: i for i, b in enumerate(cm.body_names)}
        for s in self._surfaces:
            if want(f"deflection:{s}"):
                j = cm.body_coord[body[self.dyn.model.surfaces[s].body]]
                out[f"deflection:{s}"] = self._signs[s] * Q[:, j]
        eo = qo + 2 * n + k * n
        for d in self._drivers:
            if want(f"effort:{d}"):
                i = cm.driver_names.index(d)
                if d in self._positions:         # what the motion takes, from the kernel
                    out[f"effort:{d}"] = OUT[:, eo + i].copy()
                else:                            # what it applies: the input held, and its force law
                    out[f"effort:{d}"] = (np.full(N, self._input[i]) if not self._laws else
                                          np.array([self._input[i] + self.dyn.force_laws(t)[i] for t in times]))
        rods = self._c.rods
        if any(want(f"force:{r}") for r in rods):
            F = self._rod_forces(Y, OUT, YD, times)
            out |= {f"force:{r}": F[:, i] for i, r in enumerate(rods) if want(f"force:{r}")}
        energy = {"energy.kinetic": OUT[:, k * k + k], "energy.potential": OUT[:, k * k + k + 1],
                  "energy.dissipated": Y[:, 2 * k], "energy.applied": Y[:, 2 * k + 1]}
        out |= {key: v.copy() for key, v in energy.items() if want(key)}
        return out


RK4_LIMIT = 2.78
"""omega dt below which classical RK4 is stable for an oscillation (2.83 undamped, 2.785 on the
real axis): the fixed-step simulator refuses a dt above RK4_LIMIT / omega_max."""


def stop_sticks(dyn, stops) -> np.ndarray:
    """Each stop's speed below which an impact does not rebound (forward dynamics' STICK, per
    rad or per model size), kernel units per s."""
    from .forward import STICK

    return np.array([STICK * (1.0 if dyn.cm.is_angle[s[0]] else dyn.model.size()) for s in stops], dtype=float)


def check_step(dyn, dt: float) -> None:
    """A ModelError where RK4 at dt is unstable for the highest natural frequency of the
    model's free coordinates at the design position (its modes with the drivers released)."""
    try:
        f = np.abs(dyn.modes().frequencies)
    except (ModelError, SolveError):
        return                                   # no modes there (e.g. a dead centre): nothing to bound by
    if len(f) and 2.0 * math.pi * f.max() * dt > RK4_LIMIT:
        limit = RK4_LIMIT / (2.0 * math.pi * f.max())
        raise ModelError("dt", f"RK4 at dt = {dt:g} s is unstable for the model's highest mode, {f.max():.4g} Hz: "
                         f"a step of at most {limit:.3g} s is needed (or the adaptive dynamics, e.g. --stiff)")


def _general_reason(dyn) -> tuple[str, str]:
    """(location, message) of why a model takes the general (Newton) route, not the compiled one."""
    from .elements import KINDS

    head = "the fixed-step simulator needs the compiled route; this model needs the general (Newton) route"
    for name, el in dyn.model.elements.items():
        if "compiled" not in KINDS[el.type].routes:
            return f"elements.{name}", f"{head}: a {el.type} element"
    if dyn.friction:
        return f"bodies.{dyn.friction[0].body}", f"{head}: joint friction"
    if dyn.kin.program is None:
        return "constraints", (f"{head}: its kinematics has blocks that are not a driver or a coordinate closed by "
                               "one rod (no closed-form solution)")
    return "", head


class _Module(types.ModuleType):
    """This module, callable as :func:`realtime`: importing ``aerolink.realtime`` (the module)
    puts it at the package's attribute of the same name, where ``aerolink.realtime(model)``
    must still build a simulator."""

    def __call__(self, model, dt: float = 1e-3, positions=()) -> RealTime:
        return realtime(model, dt, positions)


sys.modules[__name__].__class__ = _Module
