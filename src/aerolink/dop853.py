"""Dormand-Prince 8(5,3) in numba: the adaptive integrator of forward dynamics on the
compiled route (:mod:`aerolink.forward`), the algorithm of scipy's ``DOP853`` in one
compiled loop around the kernel :func:`aerolink._kernels.derivative`.

The same algorithm as scipy.integrate's ``DOP853`` (and Hairer's code), step for step:

- the coefficients of ``scipy.integrate._ivp.dop853_coefficients`` (data, read at import);
- the first step of ``select_initial_step`` (error estimator order 7);
- per step 12 stages (11 new evaluations and the one at the step's end, which is the next
  step's first), the error norm combining the 5th and 3rd order estimators
  ``|h| |e5|^2 / sqrt((|e5|^2 + 0.01 |e3|^2) m)`` with the scale
  ``atol + rtol max(|y|, |y_new|)``, the step accepted below 1 and the next step scaled by
  ``0.9 err^(-1/8)`` within [0.2, 10] (at most 1 right after a rejection);
- the 7th order dense output (three more stages) only in steps that hold an output time or
  an event, evaluated as scipy's ``Dop853DenseOutput``;
- events as solve_ivp's: each event function at every step's end, an event where it goes
  from <= 0 to >= 0, its time by Brent's method (scipy's brentq, xtol = rtol = 4 eps) on
  the dense output, the earliest of a step's events ending the run.

The events are those of forward dynamics: joint stops ``side (q_j - bound)`` (q_j from the
kinematics: one kernel call per evaluation) and, with a coordinate held on a stop, the
stop's multiplier ``side lambda``.  A dead centre at an evaluation rejects the trial step
(as scipy's route does with NaN rates, see aerolink.forward._beyond); once a failing
evaluation is within 1e-9 s of the last good one after the first failure, the run stops
there (DEAD).  Nothing is allocated in the step loop (the stage arrays are allocated once
per call).
"""
from __future__ import annotations

import numba
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _coef

from . import _kernels
from ._compile import fresh
from ._kernels import SINGULAR, derivative

DONE = -1
"""Status: the integration reached t_end."""
EVENT = -2
"""Status: an event ended it (which: the event index)."""
DEAD = -3
"""Status: a dead centre stopped it (which: the op index; the event state is the last good one)."""
STALLED = -4
"""Status: the step size fell under the spacing of doubles (the event state: the last evaluated)."""
SINGULAR_MASS = -5
"""Status: the reduced mass matrix was singular at an evaluation (the event state: that one)."""

N_STAGES = _coef.N_STAGES                       # 12
N_EXTENDED = _coef.N_STAGES_EXTENDED            # 16
_A = np.ascontiguousarray(_coef.A, dtype=np.float64)
_B = np.ascontiguousarray(_coef.B, dtype=np.float64)
_C = np.ascontiguousarray(_coef.C, dtype=np.float64)
_E3 = np.ascontiguousarray(_coef.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_coef.E5, dtype=np.float64)
_D = np.ascontiguousarray(_coef.D, dtype=np.float64)
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
EPS = np.finfo(float).eps
DEAD_GAP = 1e-9
"""s: a failing evaluation this close to the last good one is the dead centre (as _beyond)."""


@numba.njit(cache=True)
def _dense(F, y_old, t_old, h, t, dst):
    """scipy's Dop853DenseOutput at t into dst."""
    x = (t - t_old) / h
    m = dst.shape[0]
    p = F.shape[0]
    for i in range(m):
        acc = 0.0
        for r in range(p):
            acc += F[p - 1 - r, i]
            if r % 2 == 0:
                acc *= x
            else:
                acc *= 1.0 - x
        dst[i] = acc + y_old[i]


@numba.njit(cache=True)
def _norm(v):
    s = 0.0
    for i in range(v.shape[0]):
        s += v[i] * v[i]
    return np.sqrt(s / v.shape[0])


@numba.njit(cache=True)
def integrate(ka, DI, IO, DF, FO, y0, t0, t_end, tout, rtol, atol, held, fext,
              ev_j, ev_bound, ev_side, out, work, flags, Y, y_event, y_fail, counts):
    """Integrate y' = derivative(y) from (t0, y0) to t_end, or to the first event.

    ka: the kernel arguments (reduced.Compiled.kernel_args), DI, IO, DF, FO its packed
    parameters, out, work, flags its buffers; held: the coordinate held on a stop (-1: none)
    with fext (k,) the constant efforts.  Events i (all terminal, direction +1): with
    ev_j[i] >= 0, ``ev_side[i] (q[ev_j[i]] - ev_bound[i])``; with ev_j[i] == -1, the held
    stop's ``ev_side[i] multiplier``.  tout: sorted output times in [t0, t_end]; Y (m, len(tout))
    gets y at those up to the end (or the event).  counts (4,) int64: evaluations, steps
    accepted, steps rejected, outputs written.

    Returns (status, which, t): DONE; EVENT with the event index and its time (y_event its
    state); DEAD with the op of the dead centre, t and y_event the last good evaluation,
    y_fail the state that failed; STALLED or SINGULAR_MASS with t, y_event the last state
    evaluated."""
    ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod = ka
    m = y0.shape[0]
    last = out.shape[0] - 1
    qo = (m // 2 - 1) ** 2 + (m // 2 - 1) + 4      # k = m / 2 - 1: q at out[k*k + k + 4:]
    ne = ev_j.shape[0]
    nt = tout.shape[0]
    K = np.zeros((N_EXTENDED, m))
    F = np.zeros((7, m))
    y = y0.copy()
    y_old = np.zeros(m)
    y_new = np.zeros(m)
    ys = np.zeros(m)
    scale = np.zeros(m)
    e5 = np.zeros(m)
    e3 = np.zeros(m)
    g = np.zeros(ne)
    g_new = np.zeros(ne)
    good = np.zeros(m)
    t_good = np.nan
    failed = False
    for i in range(4):
        counts[i] = 0
    io = 0                                      # the next output
    t_last = t0                                 # the time of the last evaluation

    # f0 = f(t0, y0) and the events there
    d = derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO,
                   y, fext, held, out, work, flags)
    counts[0] += 1
    st = int(out[last])
    if st != -1:
        for i in range(m):
            y_event[i] = y[i]
            y_fail[i] = y[i]
        if st == SINGULAR:
            return SINGULAR_MASS, -1, t0
        return DEAD, st, t0
    for i in range(m):
        K[0, i] = d[i]
    for e in range(ne):
        if ev_j[e] >= 0:
            g[e] = ev_side[e] * (out[qo + ev_j[e]] - ev_bound[e])
        else:
            g[e] = ev_side[e] * out[last - 1]

    # ---- select_initial_step (order 7) -------------------------------------------------------
    interval = abs(t_end - t0)
    if interval == 0.0:
        h_abs = 0.0
    else:
        for i in range(m):
            scale[i] = atol + abs(y[i]) * rtol
            e5[i] = y[i] / scale[i]
            e3[i] = K[0, i] / scale[i]
        d0, d1 = _norm(e5), _norm(e3)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, interval)
        for i in range(m):
            ys[i] = y[i] + h0 * K[0, i]
        d = derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO,
                       ys, fext, held, out, work, flags)
        counts[0] += 1
        st = int(out[last])
        if st == SINGULAR:
            for i in range(m):
                y_event[i] = ys[i]
            return SINGULAR_MASS, -1, t0 + h0
        if st != -1:                            # NaN rates in scipy's route: d2 NaN, h1 NaN
            failed = True
            d2 = np.nan
        else:
            for i in range(m):
                e5[i] = (d[i] - K[0, i]) / scale[i]
            d2 = _norm(e5) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:                                   # max(d1, d2) as Python's: a NaN d2 gives d1
            h1 = (0.01 / (d2 if d2 > d1 else d1)) ** (1.0 / 8.0)
        h_abs = min(100.0 * h0, h1, interval)

    t = t0
    exponent = -1.0 / 8.0
    while True:
        if t == t_end:                          # (OdeSolver.step: t at the bound is finished)
            return DONE, -1, t
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        while True:                             # one step (scipy's RungeKutta._step_impl)
            if h_abs < min_step:
                for i in range(m):
                    y_event[i] = ys[i]
                return STALLED, -1, t_last
            h = h_abs
            t_new = t + h
            if t_new - t_end > 0:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            dead = -1
            for s in range(1, N_STAGES + 1):    # stages 1..11, then f(t_new, y_new) as K[12]
                if s < N_STAGES:
                    for i in range(m):
                        acc = 0.0
                        for j in range(s):
                            acc += K[j, i] * _A[s, j]
                        ys[i] = y[i] + acc * h
                    ts = t + _C[s] * h
                else:
                    for i in range(m):
                        acc = 0.0
                        for j in range(N_STAGES):
                            acc += K[j, i] * _B[j]
                        y_new[i] = y[i] + h * acc
                        ys[i] = y_new[i]
                    ts = t_new
                d = derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF,
                               FO, ys, fext, held, out, work, flags)
                counts[0] += 1
                t_last = ts
                st = int(out[last])
                if st == SINGULAR:
                    for i in range(m):
                        y_event[i] = ys[i]
                    return SINGULAR_MASS, -1, ts
                if st != -1:                    # beyond a dead centre: the step is rejected
                    if failed and abs(ts - t_good) < DEAD_GAP:
                        for i in range(m):
                            y_event[i] = good[i]
                            y_fail[i] = ys[i]
                        return DEAD, st, t_good
                    failed = True
                    dead = st
                    break
                if failed:
                    t_good = ts
                    for i in range(m):
                        good[i] = ys[i]
                for i in range(m):
                    K[s, i] = d[i]
            if dead >= 0:
                err = np.nan
            else:
                s5, s3 = 0.0, 0.0
                for i in range(m):
                    sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    a5, a3 = 0.0, 0.0
                    for j in range(N_STAGES + 1):
                        a5 += K[j, i] * _E5[j]
                        a3 += K[j, i] * _E3[j]
                    a5 /= sc
                    a3 /= sc
                    s5 += a5 * a5
                    s3 += a3 * a3
                if s5 == 0.0 and s3 == 0.0:
                    err = 0.0
                else:
                    err = abs(h) * s5 / np.sqrt((s5 + 0.01 * s3) * m)
            if err < 1.0:
                if err == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * err ** exponent)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            f = SAFETY * err ** exponent
            h_abs *= f if f > MIN_FACTOR else MIN_FACTOR          # (NaN: MIN_FACTOR, as Python's max)
            rejected = True
            counts[2] += 1
        counts[1] += 1
        t_old = t
        for i in range(m):
            y_old[i] = y[i]
            y[i] = y_new[i]
        t = t_new
        finished = t - t_end >= 0
        # ---- events at the step's end (out holds the evaluation of y_new) ------------------
        first, t_first = -1, 0.0
        dense = io < nt and tout[io] <= t        # an output in the step, or an event: the dense output
        for e in range(ne):
            if ev_j[e] >= 0:
                g_new[e] = ev_side[e] * (out[qo + ev_j[e]] - ev_bound[e])
            else:
                g_new[e] = ev_side[e] * out[last - 1]
            dense = dense or (g[e] <= 0.0 and g_new[e] >= 0.0)
        if dense:
            st = _extra_stages(ka, DI, IO,
                               DF, FO, K, F, y_old, y, t_old, h, fext, held, out, work, flags, ys, counts)
            if st != -1:
                for i in range(m):
                    y_event[i] = y_old[i]
                    y_fail[i] = ys[i]
                return (SINGULAR_MASS if st == SINGULAR else DEAD), st, t_old
        for e in range(ne):
            if not (g[e] <= 0.0 and g_new[e] >= 0.0):
                continue
            root, st = _brent(ka, DI, IO, DF,
                              FO, F, y_old, t_old, h, t, ev_j[e], ev_bound[e], ev_side[e], fext, held, out, work,
                              flags, ys, qo, counts)
            if st != -1:
                for i in range(m):
                    y_event[i] = y_old[i]
                    y_fail[i] = ys[i]
                return (SINGULAR_MASS if st == SINGULAR else DEAD), st, t_old
            if first < 0 or root < t_first:
                first, t_first = e, root
        t_stop = t_first if first >= 0 else t
        # ---- outputs up to the step's end (or the event) -------------------------------------
        while io < nt and tout[io] <= t_stop:
            _dense(F, y_old, t_old, h, tout[io], ys)
            for i in range(m):
                Y[i, io] = ys[i]
            io += 1
            counts[3] = io
        if first >= 0:
            _dense(F, y_old, t_old, h, t_first, y_event)
            return EVENT, first, t_first
        for e in range(ne):
            g[e] = g_new[e]
        for i in range(m):
            K[0, i] = K[N_STAGES, i]            # f(t_new, y_new): the next step's first stage
        if finished:
            return DONE, -1, t


@numba.njit(inline="always")       # (inlined: only integrate links the kernel, compiled once)
def _extra_stages(ka, DI, IO, DF, FO,
                  K, F, y_old, y, t_old, h, fext, held, out, work, flags, ys, counts):
    """Stages 13..15 and the dense output's F (7, m) of the step from (t_old, y_old) to y
    (scipy's DOP853._dense_output_impl); returns -1, or the failing evaluation's status."""
    ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod = ka
    m = y.shape[0]
    last = out.shape[0] - 1
    for s in range(N_STAGES + 1, N_EXTENDED):
        for i in range(m):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            ys[i] = y_old[i] + acc * h
        d = derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO,
                       ys, fext, held, out, work, flags)
        counts[0] += 1
        st = int(out[last])
        if st != -1:
            return st
        for i in range(m):
            K[s, i] = d[i]
    for i in range(m):
        dy = y[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for j in range(N_EXTENDED):
                acc += _D[r, j] * K[j, i]
            F[3 + r, i] = h * acc
    return -1


@numba.njit(inline="always")       # (inlined: only integrate links the kernel, compiled once)
def _event_at(ka, DI, IO, DF, FO,
              F, y_old, t_old, h, t, j, bound, side, fext, held, out, work, flags, ys, qo, counts):
    """The event function at the dense output's state at t: (value, status)."""
    ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod = ka
    _dense(F, y_old, t_old, h, t, ys)
    derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO,
               ys, fext, held, out, work, flags)
    counts[0] += 1
    last = out.shape[0] - 1
    st = int(out[last])
    if j >= 0:
        return side * (out[qo + j] - bound), st
    return side * out[last - 1], st


@numba.njit(inline="always")       # (inlined: only integrate links the kernel, compiled once)
def _brent(ka, DI, IO, DF, FO,
           F, y_old, t_old, h, t_new, j, bound, side, fext, held, out, work, flags, ys, qo, counts):
    """The event's root in [t_old, t_new] on the dense output: scipy's brentq (its C code)
    with xtol = rtol = 4 eps, 100 iterations; (root, status of the evaluations)."""
    xtol = 4.0 * EPS
    rtol = 4.0 * EPS
    xpre, xcur = t_old, t_new
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre, st = _event_at(ka, DI, IO, DF, FO,
                         F, y_old, t_old, h, xpre, j, bound, side, fext, held, out, work, flags, ys, qo, counts)
    if st != -1:
        return xpre, st
    fcur, st = _event_at(ka, DI, IO, DF, FO,
                         F, y_old, t_old, h, xcur, j, bound, side, fext, held, out, work, flags, ys, qo, counts)
    if st != -1:
        return xcur, st
    if fpre == 0.0:
        return xpre, -1
    if fcur == 0.0:
        return xcur, -1
    if (fpre < 0.0) == (fcur < 0.0):            # (re-evaluated ends of one sign: the nearer one)
        return (xpre if abs(fpre) < abs(fcur) else xcur), -1
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and ((fpre < 0.0) != (fcur < 0.0)):
            xblk = xpre
            fblk = fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre = xcur
            xcur = xblk
            xblk = xpre
            fpre = fcur
            fcur = fblk
            fblk = fpre
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur, -1
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:                    # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:                               # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre = scur
                scur = stry
            else:
                spre = sbis
                scur = sbis
        else:
            spre = sbis
            scur = sbis
        xpre = xcur
        fpre = fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur, st = _event_at(ka, DI, IO, DF, FO,
                             F, y_old, t_old, h, xcur, j, bound, side, fext, held, out, work, flags, ys, qo, counts)
        if st != -1:
            return xcur, st
    return xcur, -1


class Solution:
    """One call of :func:`solve`: t (N,) and y (m, N) at the output times reached, status
    (DONE, EVENT, DEAD, STALLED, SINGULAR_MASS), which (the event index or the dead centre's
    op), t_event and y_event (see :func:`integrate`), y_fail, nfev (kernel evaluations),
    nsteps (accepted) and nrejected."""

    def __init__(self, t, y, status, which, t_event, y_event, y_fail, counts):
        self.t, self.y, self.status, self.which = t, y, status, which
        self.t_event, self.y_event, self.y_fail = t_event, y_event, y_fail
        self.nfev, self.nsteps, self.nrejected = int(counts[0]), int(counts[1]), int(counts[2])


def solve(c, y0, t0: float, t_end: float, tout, rtol: float, atol: float, held: int = -1, fext=None,
          events=()) -> Solution:
    """DOP853 on the compiled reduced equations c (a :class:`aerolink.reduced.Compiled`) from
    (t0, y0) to t_end, outputs at tout (sorted, within [t0, t_end]); events: (j, bound, side)
    per event, j = -1 for the held stop's multiplier (see :func:`integrate`)."""
    y0 = np.ascontiguousarray(y0, dtype=float)
    m = len(y0)
    k = m // 2 - 1
    tout = np.ascontiguousarray(tout, dtype=float)
    fext = np.zeros(k) if fext is None else np.ascontiguousarray(fext, dtype=float)
    ev_j = np.array([e[0] for e in events], dtype=np.int64)
    ev_bound = np.array([e[1] for e in events], dtype=float)
    ev_side = np.array([e[2] for e in events], dtype=float)
    Y = np.zeros((m, len(tout)))
    y_event, y_fail = np.zeros(m), np.zeros(m)
    counts = np.zeros(4, dtype=np.int64)
    status, which, t = integrate(c.kernel_args, c.DI, c.IO, c.DF, c.FO, y0, float(t0), float(t_end), tout,
                                 float(rtol), float(atol), int(held), fext, ev_j, ev_bound, ev_side, c.out, c.work,
                                 c.flags, Y, y_event, y_fail, counts)
    n = int(counts[3])
    return Solution(tout[:n], Y[:, :n], int(status), int(which), float(t), y_event, y_fail, counts)


fresh([integrate], _kernels, _kernels.layout, _kernels.joints)      # it compiles the kernel's derivative in
