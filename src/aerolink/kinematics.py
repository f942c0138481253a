"""Position, velocity and acceleration analysis along a motion: simulate, sweep, step.

:class:`Kinematics` (``Kinematics(model, method)``) compiles a model once and solves it by
one of two paths, with the same results (to 1e-9):

- closed form (:mod:`aerolink.closedform`), when the block-triangular
  decomposition leaves only 1x1 blocks of the common kinds (a driven
  coordinate, a revolute or prismatic coordinate closed by one rod): every
  sample solved directly, about a microsecond each;
- Newton-Raphson (:mod:`aerolink.solver`) otherwise: positions from the
  previous sample by path tracking with step halving, on the design
  position's assembly branch, velocities from ``Phi_q qd = -Phi_t`` and
  accelerations from ``Phi_q qdd = gamma``.

`simulate` follows the drivers' motion laws in time; `sweep` steps one driver
through given values (the others held at their value at t = 0), and its
derivative columns are first and second derivatives with respect to that
driver's value (the gearing).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from . import reach
from .compiled import CompiledModel, compile_model
from ._schema import real_array, real_number
from .errors import AssemblyError, ModelError, SolveError, ToggleError
from .joints import KINDS as JOINT_KINDS
from .model import Model
from .tables import ColumnTable
from .solver import RESIDUAL_TOL, PositionSolver, Stuck, Target, solve_linear, toggle_error
from .structure import analyse


@dataclass(frozen=True, eq=False)
class KinematicsResult(ColumnTable):
    """Samples of a simulation or a sweep, in model units.

    Attributes
    ----------
    variable : "time" (s) or "input" (the swept driver's unit)
    values : (N,) array, time or driver value of each sample
    coordinates : names of the bodies owning a coordinate, (n,)
    is_angle : (n,) bool, revolute coordinates (model angle unit)
    q, qd, qdd : (N, n) arrays: coordinates and their first and second
        derivatives with respect to `variable` (deg, deg/s, deg/s^2 for an
        angle in a deg model and a time variable; model length units otherwise)
    point_names : names of the points, (np,)
    X, V, A : (N, np, 3) arrays: point positions, velocities, accelerations
        in the global frame (length, length per variable unit, ... squared)
    residual : (N,) array, largest constraint residual, model length unit
    units : {"length": ..., "angle": ...}
    driver : the swept driver (sweep only)
    toggle_ratio : {rod: (N,) array} for each rod block solved in closed form:
        |d| / sqrt(a^2 + b^2) of its RSSR loop (or |sin| of the angle between
        rod and slide), 1 at the dead centre (empty on the Newton path)
    failed : (N,) bool, variants that cannot assemble (`Kinematics.variants` only;
        their rows are NaN)
    """

    variable: str
    values: np.ndarray
    coordinates: tuple
    is_angle: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    point_names: tuple
    X: np.ndarray
    V: np.ndarray
    A: np.ndarray
    residual: np.ndarray
    units: dict
    driver: str | None = None
    toggle_ratio: dict | None = None
    failed: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.values)

    def coordinate(self, name: str) -> np.ndarray:
        """q of one coordinate (a body's name, or ``<body>.<name>``), (N,), model units."""
        return self.q[:, self.coordinates.index(name)]

    def point(self, name: str) -> np.ndarray:
        """Position of one point, (N, 3), model length unit."""
        return self.X[:, self.point_names.index(name)]

    @staticmethod
    def column_names(variable: str, coordinates, point_names) -> list[str]:
        """The CSV column names of a run, in order (without computing it).

        Raises ModelError when two entries would write the same column (say a
        coordinate ``b.y`` and a point ``q:b``: both would give ``q:b.y``).
        """
        entries = [(variable, f"the {variable} column")]
        entries += [(f"{p}:{c}", f"coordinate {c}") for p in ("q", "qd", "qdd") for c in coordinates]
        entries += [(f"{p}.{s}{a}", f"point {p}") for p in point_names for s in ("", "v", "a") for a in "xyz"]
        return unique_columns(entries)

    def take(self, index) -> "KinematicsResult":
        """The samples selected by `index` (a slice or index array) as a new result."""
        tr = None if self.toggle_ratio is None else {k: v[index] for k, v in self.toggle_ratio.items()}
        return replace(self, values=self.values[index], q=self.q[index], qd=self.qd[index], qdd=self.qdd[index],
                       X=self.X[index], V=self.V[index], A=self.A[index], residual=self.residual[index],
                       toggle_ratio=tr)

    @staticmethod
    def concat(parts: list) -> "KinematicsResult":
        """One result from consecutive pieces of the same run (e.g. `Kinematics.chunks`)."""
        first = parts[0]
        cat = lambda name: np.concatenate([getattr(p, name) for p in parts])
        tr = None if first.toggle_ratio is None else {
            k: np.concatenate([p.toggle_ratio[k] for p in parts]) for k in first.toggle_ratio}
        return replace(first, values=cat("values"), q=cat("q"), qd=cat("qd"), qdd=cat("qdd"), X=cat("X"),
                       V=cat("V"), A=cat("A"), residual=cat("residual"), toggle_ratio=tr)

    def columns(self) -> dict[str, np.ndarray]:
        """Every output column by its CSV name, in CSV order."""
        arrays = [self.values] + [arr[:, j] for arr in (self.q, self.qd, self.qdd) for j in range(len(self.coordinates))]
        arrays += [arr[:, i, k] for i in range(len(self.point_names)) for arr in (self.X, self.V, self.A) for k in range(3)]
        return dict(zip(self.column_names(self.variable, self.coordinates, self.point_names), arrays))

    def plot(self, path=None):
        """Coordinates against the variable (matplotlib); see :mod:`aerolink.plotting`."""
        from .plotting import plot_kinematics

        return plot_kinematics(self, path)


def unique_columns(entries) -> list[str]:
    """The column names of (column, what writes it) pairs, in order; a ModelError
    naming both entries when two of them would write the same column."""
    seen = {}
    for column, owner in entries:
        if column in seen:
            raise ModelError("columns", f"{seen[column]} and {owner} would both write the column '{column}'; "
                             "rename one of them")
        seen[column] = owner
    return list(seen)


Schedule = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
"""s (N,) -> driver values, first and second derivatives (N, nd), kernel units."""


def _time_schedule(model: Model, cm: CompiledModel) -> Schedule:
    motions = [model.drivers[d].motion for d in cm.driver_names]

    def sched(s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        out = np.zeros((3, s.size, len(motions)))
        for k, m in enumerate(motions):
            out[:, :, k] = np.array(m.evaluate(s)) * cm.driver_scale[k]
        return out[0], out[1], out[2]

    return sched


def _sweep_schedule(model: Model, cm: CompiledModel, driver: str) -> Schedule:
    k = cm.driver_names.index(driver)
    held = _time_schedule(model, cm)(np.zeros(1))[0]

    def sched(s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        c = np.repeat(held, s.size, 0)
        cd = np.zeros_like(c)
        c[:, k] = s * cm.driver_scale[k]
        cd[:, k] = cm.driver_scale[k]
        return c, cd, np.zeros_like(c)

    return sched


def _line_schedule(held, goal) -> Schedule:
    """u from 0 to 1: every driver on a straight line from held (nd,: their t = 0 values) to
    goal (nd,), kernel units."""
    delta = np.asarray(goal, dtype=float) - held

    def sched(s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        c = held + s[:, None] * delta
        return c, np.repeat(delta[None], s.size, 0), np.zeros_like(c)

    return sched


def _rod_terms(cm: CompiledModel, c, cd, cdd):
    """Rod lengths and their derivatives (N, nr) from driver values (N, nd)."""
    L = np.repeat(cm.rod_nominal[None], c.shape[0], 0)
    Ld, Ldd = np.zeros_like(L), np.zeros_like(L)
    on = cm.driver_rod >= 0
    L[:, cm.driver_rod[on]] += c[:, on]
    Ld[:, cm.driver_rod[on]] = cd[:, on]
    Ldd[:, cm.driver_rod[on]] = cdd[:, on]
    return L, Ld, Ldd


LEG_ANGLE = np.radians(10.0)
LEG_LENGTH = 0.05
TOGGLE_BISECTIONS = 48
BETWEEN_CHUNK = 4096
"""Configurations per closed-form call when checking between samples."""
"""Halvings of the sample interval that holds a dead centre found by the closed form."""


@dataclass(frozen=True, eq=False)
class Sample:
    """One configuration from :meth:`Kinematics.step`, in model units.

    q, qd, qdd : (n,) coordinates and their time derivatives;
    X, V, A : (np, 3) point positions, velocities, accelerations; time : s.
    """

    time: float
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    X: np.ndarray
    V: np.ndarray
    A: np.ndarray


class _Path:
    """One way of moving the drivers: in time, one driver through values, or (line = (their
    t = 0 values, goal), kernel units) all of them on a straight line, u from 0 to 1."""

    def __init__(self, kin: "Kinematics", driver: str | None, line=None):
        self.kin, self.driver, self.line = kin, driver, line is not None
        self.variable = "time" if driver is None and not self.line else "input"
        cm, model = kin.cm, kin.model
        step = np.where(cm.driver_angle, reach.STEP_ANGLE, reach.STEP_LENGTH * cm.size)
        self.rate = None
        if self.line:
            self.sched = _line_schedule(*line)
            delta = self.sched(np.ones(1))[1][0]
            # the line is checked between samples as several moving drivers are (see below)
            self.moving, self.motion, self.rate = None, None, float(np.max(np.abs(delta) / step, initial=0.0)) or None
            self._reach = None
            return
        self.sched = _time_schedule(model, cm) if driver is None else _sweep_schedule(model, cm, driver)
        if driver is None:
            moving = [k for k, d in enumerate(cm.driver_names) if model.drivers[d].motion.type != "constant"]
        else:
            moving = [cm.driver_names.index(driver)]
        # the exact range check (module reach) takes one moving driver on a closed-form plan
        self.moving = moving[0] if len(moving) == 1 and kin.plan is not None else None
        self.motion = (None if self.moving is None else
                       model.drivers[cm.driver_names[self.moving]].motion if driver is None else reach.LINEAR)
        self._reach = None
        # several moving drivers: configurations checked between samples, per second, so that no
        # driver moves more than reach.STEP_ANGLE (or STEP_LENGTH x size) from one to the next
        if len(moving) > 1:
            self.rate = max(model.drivers[cm.driver_names[k]].motion.rate_bound() * cm.driver_scale[k] / step[k]
                            for k in moving)

    def target(self, u: float) -> Target:
        c, cd, _ = self.sched(np.array([u]))
        L, Ld, _ = _rod_terms(self.kin.cm, c, cd, np.zeros_like(cd))
        return Target(L[0], c[0], Ld[0], cd[0])

    def where(self, u: float) -> str:
        cm, model = self.kin.cm, self.kin.model
        c = self.sched(np.array([u]))[0][0] / cm.driver_scale
        vals = {name: f"{name} = {c[k]:.6g} {model.driver_unit(name)}" for k, name in enumerate(cm.driver_names)}
        if self.line:
            return ", ".join(vals.values())
        if self.driver is None:
            return f"t = {u:.6g} s ({', '.join(vals.values())})"
        return vals[self.driver]

    # ---- the two solution paths --------------------------------------------------
    def solve(self, s, start=None):
        """Solve samples s (N,) continuing from ``start = (u, q)``, or from the design position.

        Returns (result, (s[-1], q[-1])) with q in kernel units.
        """
        if self.kin.program is not None:
            return self._closed(s, start)
        return self._newton(s, start)

    def _closed(self, s, start):
        from . import closedform

        kin, cm = self.kin, self.kin.cm
        c, cd, cdd = self.sched(s)
        if start is None:
            start = (None, self._from_design(c[0]))
        ranged = self.check_range(s, c[0], start)
        q, qd, qdd, X, V, A, ratio, failed = closedform.solve(kin.program, cm, c, cd, cdd, start[1])
        if failed is not None:
            n, rod = failed
            if n == 0 and start[0] is None:
                # no root at the first sample: the Newton path's assembly from the design
                # names the shortfall, or (a hair from a dead centre) solves it after all
                return self._newton(s, None)
            lo, q_lo = (s[n - 1], q[n - 1]) if n > 0 else start
            raise self._toggle(rod, lo, s[n], q_lo)
        if not ranged:
            self._between(s, q, start)
        L = _rod_terms(cm, c, cd, cdd)[0]
        res = np.zeros(len(s))
        if len(cm.rod_names):
            d = X[:, cm.rod_points[:, 0]] - X[:, cm.rod_points[:, 1]]
            res = np.max(np.abs((np.einsum("Nri,Nri->Nr", d, d) - L**2) / (2 * cm.rod_nominal)), axis=1)
        margins = {name: ratio[:, i] for i, name in enumerate(kin.program.rod_names)}
        return self._result(s, q, qd, qdd, X, V, A, res, margins), (s[-1], q[-1])

    def _from_design(self, c0) -> np.ndarray:
        """The configuration at driver values c0, reached from the design position
        in legs of at most LEG_ANGLE or LEG_LENGTH of driver motion, so that
        whole turns of a coordinate are counted as the Newton path's assembly does."""
        from . import closedform

        cm = self.kin.cm
        legs = int(np.ceil(np.max(np.abs(c0) / np.where(cm.driver_angle, LEG_ANGLE, LEG_LENGTH * cm.size),
                                  initial=0.0)))
        if legs <= 1:
            return np.zeros(cm.n)
        lam = np.linspace(0.0, 1.0, legs + 1)[1:-1, None]
        z = np.zeros((lam.shape[0], c0.size))
        out = closedform.solve(self.kin.program, cm, lam * c0, z, z)
        return np.zeros(cm.n) if out[-1] is not None else out[0][-1]

    def check_range(self, s, c0, start) -> bool:
        """Raise ToggleError at the first time (or value) between samples `s` (and the
        `start` sample before them) at which the moving driver leaves the range its
        branch reaches; False where this check does not apply (several moving
        drivers, no closed-form plan), so that the caller probes instead.

        `c0` (nd,) are the driver values at s[0] and, with no start sample, start[1]
        their solved configuration (kernel units)."""
        if self.moving is None:
            return False
        u = s if start[0] is None else np.r_[start[0], s]
        anchor = (c0, start[1]) if start[0] is None else (self.sched(np.array([start[0]]))[0][0], start[1])
        r = self.reach(anchor, u)
        if self.driver is None and u[-1] < u[0]:         # a step back in time: the same interval
            u = u[::-1]
        t = reach.first_exit(self.motion, float(self.kin.cm.driver_scale[self.moving]), u, r)
        if t is not None:
            value = self.sched(np.array([t]))[0][0, self.moving]
            raise toggle_error([r.rod(value)], self.where(t), t)
        return True

    def reach(self, anchor, u) -> "reach.Reach":
        """The moving driver's reachable interval on the branch of `anchor` = (c, q):
        once over the whole motion for a time path, over the values of `u` for a sweep."""
        cm, k = self.kin.cm, self.moving
        if self.driver is None and self._reach is not None:
            return self._reach
        span = self.motion.span() if self.driver is None else (float(np.min(u)), float(np.max(u)))
        lo, hi = np.asarray(self.motion.ranges(np.asarray(span, dtype=float)), dtype=float).ravel() \
            * cm.driver_scale[k]
        c, q = anchor
        r = reach.reach(self.kin.plan, cm, c, q, k, min(lo, c[k]), max(hi, c[k]))
        if self.driver is None:
            self._reach = r
        return r

    def _between(self, s, q, start) -> None:
        """Several moving drivers: the closed form also between the samples, at times
        close enough (the motion laws' rate bounds, ``self.rate``) that no driver moves
        more than reach.STEP_ANGLE, or STEP_LENGTH of the model size, from one checked
        configuration to the next; a dead centre met there raises ToggleError."""
        from . import closedform

        if self.rate is None:
            return
        u = s if start[0] is None else np.r_[start[0], s]
        qs = q if start[0] is None else np.vstack([start[1][None], q])
        pieces = np.ceil(np.diff(u) * self.rate)
        for i in np.flatnonzero(pieces > 1):
            n, q0, before = int(pieces[i]), qs[i], u[i]
            for j in range(1, n, BETWEEN_CHUNK):
                part = u[i] + (u[i + 1] - u[i]) * np.arange(j, min(n, j + BETWEEN_CHUNK)) / n
                c, cd, cdd = self.sched(part)
                out = closedform.solve(self.kin.program, self.kin.cm, c, cd, cdd, q0)
                if out[-1] is not None:
                    k, rod = out[-1]
                    lo, q_lo = (part[k - 1], out[0][k - 1]) if k > 0 else (before, q0)
                    raise self._toggle(rod, lo, part[k], q_lo)
                q0, before = out[0][-1], part[-1]

    def _toggle(self, rod: str, lo: float, hi: float, q_lo) -> ToggleError:
        """Locate the dead centre between two samples by bisection on the closed form.

        The rod named is the one that fails just past the located point: where
        several loops have no root at `hi`, the first to reach its dead centre.
        """
        from . import closedform

        kin = self.kin
        for _ in range(TOGGLE_BISECTIONS):
            mid = 0.5 * (lo + hi)
            c, cd, cdd = self.sched(np.array([mid]))
            out = closedform.solve(kin.program, kin.cm, c, cd, cdd, q_lo)
            if out[-1] is None:
                lo, q_lo = mid, out[0][0]
            else:
                hi, rod = mid, out[-1][1]
        return toggle_error([rod], self.where(lo), lo)

    def _newton(self, s, start):
        kin, solver = self.kin, self.kin.newton
        if start is None:
            q = self.assemble(float(s[0]))
            u = s[0]
        else:
            u, q = start
        ranged = self.check_range(s, self.sched(s[:1])[0][0], (None, q) if start is None else start)
        Q = np.empty((s.size, kin.cm.n))
        for k in range(s.size):
            if s[k] != u:
                try:
                    for a, b in self.legs(u, s[k], turns=not ranged):
                        q = solver.track(q, a, b, self.target, abs(s[k] - u))
                except Stuck as st:
                    raise solver.diagnose(st, self.where(st.u)) from None
            Q[k], u = q, s[k]
        return self.derivatives(s, Q), (s[-1], Q[-1])

    def legs(self, a: float, b: float, probes: int = 8, turns: bool = True):
        """Split a sample interval into `probes` legs where a driver moves more than
        LEG_ANGLE (rad) or LEG_LENGTH (x model size) or, with `turns`, turns back
        inside it; with several moving drivers, into as many legs as the motion
        laws' rate bound asks (see :meth:`_between`), if that is more.

        The samples alone could hide a motion that goes out past a toggle and
        back between two samples; where the exact range check does not apply,
        tracking through the legs follows the path the drivers really take.
        """
        cm = self.kin.cm
        u = np.linspace(a, b, probes + 1)
        c = self.sched(u)[0] / np.where(cm.driver_angle, LEG_ANGLE, LEG_LENGTH * cm.size)
        step = np.diff(c, axis=0)
        turned = turns and np.any(step[1:] * step[:-1] < 0)
        far = np.abs(c - c[0]).max(initial=0.0) > 1.0
        n = probes if (turned or far) else 1
        if self.rate is not None:          # several moving drivers: the rate bound's legs
            n = max(n, int(np.ceil(abs(b - a) * self.rate)))
        if n == 1:
            return [(a, b)]
        u = np.linspace(a, b, n + 1)
        return list(zip(u[:-1], u[1:]))

    def assemble(self, u0: float) -> np.ndarray:
        """Configuration at the first sample, reached from the design position."""
        cm, solver = self.kin.cm, self.kin.newton
        goal = self.target(u0)
        start = Target(cm.rod_design.copy(), np.zeros_like(goal.c), np.zeros_like(goal.L), np.zeros_like(goal.c))
        dL, dc = goal.L - start.L, goal.c - start.c
        q = np.zeros(cm.n)
        if np.max(np.abs(np.r_[dL, dc * cm.driver_weight]), initial=0.0) < solver.tol:
            return q
        path = lambda lam: Target(start.L + lam * dL, start.c + lam * dc, dL, dc)
        try:
            return solver.track(q, 0.0, 1.0, path, 1.0)
        except Stuck as st:
            raise self._assembly_error(st.q, goal, u0) from None

    def _assembly_error(self, q, goal: Target, u0: float) -> AssemblyError:
        """The error for an assembly stuck at q: the first block that cannot close (see
        :meth:`Kinematics._worst_block`) and its best miss."""
        worst = self.kin._worst_block(q, goal)
        if worst is not None:
            name, miss = worst
            return AssemblyError(f"cannot assemble the linkage at {self.where(u0)}: constraint {name} misses "
                                 f"by {miss:.4g} {self.kin.model.units.length} at best", constraint=name, at=u0)
        return AssemblyError(f"cannot assemble the linkage at {self.where(u0)} from the design position "
                             "(every loop closes on its own, but the path from the design position is blocked)", at=u0)

    def derivatives(self, s, Q) -> KinematicsResult:
        """Velocities, accelerations and point motion for solved positions, all samples at once."""
        cm, rows = self.kin.cm, self.kin.newton.rows
        c, cd, cdd = self.sched(s)
        L, Ld, Ldd = _rod_terms(cm, c, cd, cdd)
        J = cm.jacobian(Q)[:, rows]
        try:
            qd = np.linalg.solve(J, -cm.phi_t(L, Ld, cd)[:, rows, None])[..., 0]
            qdd = np.linalg.solve(J, cm.gamma(Q, qd, L, Ld, Ldd, cdd)[:, rows, None])[..., 0]
        except np.linalg.LinAlgError:
            raise SolveError("the Jacobian is singular at a solved sample: the linkage sits at a dead centre") from None
        fr = cm.frames(Q)
        X = cm.positions(Q, fr)
        V, A = cm.twists(fr[2], qd, qdd)
        v, a = cm.point_motion(X, V, A)
        res = np.max(np.abs(cm.residual(Q, L, c)), axis=1, initial=0.0)
        return self._result(s, Q, qd, qdd, X, v, a, res, {})

    def _result(self, s, q, qd, qdd, X, V, A, res, margins) -> KinematicsResult:
        cm, model = self.kin.cm, self.kin.model
        conv = np.where(cm.is_angle, 1.0 / model.angle_scale(), 1.0)
        return KinematicsResult(self.variable, np.asarray(s, dtype=float), cm.coordinates, cm.is_angle, q * conv,
                                qd * conv, qdd * conv, cm.point_names, X, V, A, res, model.units.model_dump(),
                                self.driver, margins)


def _samples(values, what: str) -> np.ndarray:
    """Sample values as a 1-D array; times must also be strictly increasing."""
    s = real_array(values, what).ravel()
    if s.size == 0:
        raise ModelError(what, "needs at least one value")
    if what == "times" and np.any(np.diff(s) <= 0):
        raise ModelError("times", "must be strictly increasing")
    return s


CHUNK = 1 << 16
"""Samples per chunk when a run is streamed (see :meth:`Kinematics.chunks`)."""


class Kinematics:
    """A model compiled once for kinematics: ``kin = aerolink.Kinematics(model)``.

    Parameters
    ----------
    model : Model
    method : "auto" (closed form where the blocks allow, else Newton),
        "closed-form" (fail if not possible) or "newton"

    Attributes
    ----------
    method : the path actually used, "closed-form" or "newton"
    structure : the model's :class:`~aerolink.structure.Structure`

    Raises
    ------
    SolveError
        When the drivers leave freedoms or conflict with the constraints.
    ModelError
        For an unknown method, or "closed-form" on a model that needs Newton.
    """

    def __init__(self, model: Model, method: str = "auto", at=None):
        from . import closedform

        if method not in ("auto", "closed-form", "newton"):
            raise ModelError("method", f"unknown method {method!r} (expected 'auto', 'closed-form' or 'newton')")
        if at is not None and method != "newton":
            raise ModelError("method", "the structure at a position other than the design's needs 'newton'")
        self.model = model
        self.cm = compile_model(model)
        if at is not None:
            at = real_array(at, "at")
            if at.shape != (self.cm.n,):
                raise ModelError("at", f"must be the {self.cm.n} coordinates (kernel units: rad, model length), "
                                 f"got shape {at.shape}")
        self.structure = analyse(self.cm, model, at)
        self.newton = PositionSolver(self.cm, self.structure)
        self.plan = closedform.plan(self.cm, self.structure)
        """The closed-form program where the blocks allow one, whatever the method
        (the Newton path uses it for the exact range check between samples)."""
        self.program = None if method == "newton" else self.plan
        if method == "closed-form" and self.program is None:
            raise ModelError("method", "this linkage has blocks that are not a driver or a coordinate closed by one "
                             "rod, so it has no closed-form solution; use 'auto' or 'newton'")
        self.method = "newton" if self.program is None else "closed-form"
        self._time = _Path(self, None)
        self._step = None
        if at is None:
            self._check_design()

    def _check_design(self) -> None:
        """Raise AssemblyError when the linkage cannot be assembled at its design
        position: every driver at zero (a driven rod at its nominal length) and the
        rods at their given lengths.

        At the design coordinates q = 0 the closures hold by construction except a
        rod whose ``length`` differs from its design distance (a rigged or toleranced
        rod).  Such a model is assembled from the design distances to the given
        lengths, the drivers held at zero, as the solvers assemble it; where that
        fails, the error names the rods off their design distance and the first loop
        that cannot close, with its best miss.
        """
        cm, solver = self.cm, self.newton
        off = np.flatnonzero(np.abs(cm.rod_nominal - cm.rod_design) > solver.tol)
        if off.size == 0:
            return
        z = np.zeros(len(cm.driver_names))
        dL = cm.rod_nominal - cm.rod_design
        path = lambda lam: Target(cm.rod_design + lam * dL, z, dL, z)
        try:
            solver.track(np.zeros(cm.n), 0.0, 1.0, path, 1.0)
            return
        except Stuck as st:
            worst = self._worst_block(st.q, path(1.0))
        u = self.model.units.length
        misfit = " and ".join(f"{cm.rod_names[k]}: distance {cm.rod_design[k]:.5g} {u}, length "
                              f"{cm.rod_nominal[k]:.5g} {u} (off by {abs(dL[k]):.5g} {u})" for k in off)
        name = worst[0] if worst is not None else cm.rod_names[off[0]]
        how = f": constraint {worst[0]} misses by {worst[1]:.4g} {u} at best" if worst is not None else ""
        raise AssemblyError(f"the design position does not satisfy {misfit}, and no position with the drivers "
                            f"at zero does{how}", constraint=name, at=0.0)

    def _worst_block(self, q, goal: Target):
        """(constraint, miss) of the first block, in solving order, that cannot close
        at `goal` from q, or None when every block closes.

        Each block is fitted by least squares in its own unknowns with the
        earlier blocks' values fixed, so the miss of a rod is the geometric
        shortfall of its loop (how far the rod end stays from reaching), in the
        model length unit.
        """
        from scipy.optimize import least_squares

        cm, solver = self.cm, self.newton
        q = np.array(q, dtype=float)
        for rows, cols in solver.blocks:
            rows = solver.rows[rows]

            def miss(x, rows=rows, cols=cols):
                qq = q.copy()
                qq[cols] = x
                return cm.closure_miss(qq[None], goal.L[None], goal.c[None])[0, rows]

            fit = least_squares(miss, q[cols], method="lm")
            q[cols] = fit.x
            worst = int(np.argmax(np.abs(fit.fun)))
            if abs(fit.fun[worst]) > 1e3 * solver.tol:
                return cm.rows[rows[worst]].owner, float(abs(fit.fun[worst]))
        return None

    def _path(self, driver: str | None) -> _Path:
        if driver is None:
            return self._time
        return _Path(self, self.model.check_driver(driver))

    def simulate(self, times) -> KinematicsResult:
        """Kinematics along the drivers' motion laws at times (N,) s, increasing."""
        t = _samples(times, "times")
        return self._time.solve(t)[0]

    def sweep(self, driver: str, values) -> KinematicsResult:
        """One driver through values (its model unit), the others held at their t = 0 value."""
        path = self._path(driver)
        return path.solve(_samples(values, "values"))[0]

    def at(self, values: dict) -> KinematicsResult:
        """One configuration (a result of one sample, variable "input" = 1): the drivers at
        values ({driver: value}, model units; a driver not named holds its t = 0 value),
        reached from the design position with every driver moving on a straight line, checked
        between for dead centres as a motion of several drivers is (ToggleError)."""
        cm = self.cm
        held = _time_schedule(self.model, cm)(np.zeros(1))[0][0]
        goal = held.copy()
        for name, v in values.items():
            k = cm.driver_names.index(self.model.check_driver(name))
            goal[k] = real_number(v, f"drivers.{name}") * cm.driver_scale[k]
        return _Path(self, None, (held, goal)).solve(np.array([0.0, 1.0]))[0].take(slice(1, 2))

    def chunks(self, values, driver: str | None = None, size: int = CHUNK):
        """Stream a run in pieces: yields a KinematicsResult per `size` samples.

        `values` is a sequence of times (driver None) or of the driver's
        values; each chunk continues from the last sample of the one before,
        so a long run needs memory for one chunk only.
        """
        path = self._path(driver)
        s = _samples(values, "times" if driver is None else "values")
        if isinstance(size, (bool, np.bool_)) or not isinstance(size, (int, np.integer)) or size < 1:
            raise ModelError("size", f"must be a positive whole number of samples, got {size!r}")
        start = None
        for i in range(0, s.size, size):
            res, start = path.solve(s[i:i + size], start)
            yield res

    def variants(self, driver: str, value, points=None, axes=None, origins=None, lengths=None) -> KinematicsResult:
        """N variants of the linkage at once, one per sample (closed-form path only).

        Parameters
        ----------
        driver : the driver whose value is given; the others hold their t = 0 value
        value : float or (N,) array, the driver's value for each variant (its model unit)
        points : {point: (N, 3) or (3,)} hard-point positions at the design position
        axes, origins : {body: (N, 3) or (3,)} tree-joint axes (any length) and origins
        lengths : {rod: (N,) or float} nominal rod lengths (default: the model's;
            a moved point does not change a rod's length)

        Returns
        -------
        KinematicsResult with variable "input"; derivatives are with respect to the
        driver's value.  Variants that cannot assemble are NaN (every value, toggle
        ratios and residual included), flagged in `failed`, an (N,) bool array.
        """
        from . import closedform

        if self.program is None:
            raise ModelError("method", "variants need the closed-form path, and this linkage is solved by Newton")
        path = self._path(driver)
        cm, base = self.cm, self.program.geometry
        given = {"points": points or {}, "axes": axes or {}, "origins": origins or {}, "lengths": lengths or {}}
        value = real_array(value, "value")
        if value.ndim > 1:
            raise ModelError("value", f"must be a number or an (N,) array, got shape {value.shape}")
        for section, entries in given.items():
            if not isinstance(entries, dict):
                raise ModelError(section, f"must be a mapping of names to values, got {type(entries).__name__}")
            given[section] = {name: real_array(v, f"{section}.{name}") for name, v in entries.items()}
        sizes = [np.atleast_1d(value).shape[0]] + [
            (np.atleast_1d(v) if k == "lengths" else np.atleast_2d(v)).shape[0] for k, d in given.items() for v in d.values()]
        N = max(sizes)
        if any(s not in (1, N) for s in sizes):
            raise ModelError("variants", f"the arrays disagree in length ({sorted(set(sizes))})")

        def table(base_arr, section, names):
            """The base geometry repeated N times, with the given entries replaced."""
            out = np.repeat(base_arr, N, 0)
            vector = out.ndim == 3
            for name, v in given[section].items():
                if name in several:
                    raise ModelError(f"{section}.{name}", f"'{name}' is on a {several[name]} joint; only the axes "
                                     "and origins of revolute and prismatic joints can vary")
                if name not in names:
                    raise ModelError(f"{section}.{name}", f"unknown name '{name}'")
                if (vector and v.shape[-1:] != (3,)) or v.ndim > 1 + vector:
                    raise ModelError(f"{section}.{name}", f"must be finite numbers shaped {'(N, 3)' if vector else '(N,)'}")
                out[:, names.index(name)] = v
            return out

        # the geometry is always given per variant (N rows), so that the kernel solves
        # every variant on its own from the design position and flags each one that
        # cannot assemble, also when only the driver's value varies, or N = 1
        several = {b: j.joint.type for b, j in self.model.bodies.items() if len(JOINT_KINDS[j.joint.type].names) > 1}
        frames = [None if cm.virtual[i] or b in several else b for i, b in enumerate(cm.body_names)]
        pat = table(base.point_at[:, :len(cm.point_names)], "points", list(cm.point_names))
        axis = table(base.axis, "axes", frames)
        origin = table(base.origin, "origins", frames)
        L0 = table(base.length, "lengths", list(cm.rod_names))
        if np.any(np.linalg.norm(axis, axis=-1) < 1e-12) or np.any(L0 <= 0):
            raise ModelError("variants", "axes must be non-zero and rod lengths positive")
        G = max(N, 2)              # the kernel reads one geometry row as one linkage along a motion
        pad = lambda a: np.concatenate([a, a[:1]]) if G > N else a
        geom = closedform.geometry(self.program.ops, pad(origin), pad(axis), pad(pat), pad(L0),
                                     closedform.coupler_ratios(cm), cm.dot_vectors)
        s = np.broadcast_to(value, (N,)).copy()
        c, cd, cdd = (pad(x) for x in path.sched(s))
        q, qd, qdd, X, V, A, ratio, failed = (x[:N] for x in closedform.solve(self.program, cm, c, cd, cdd, None, geom))
        L = _rod_terms(cm, c[:N], cd[:N], cdd[:N])[0] - cm.rod_nominal + L0
        d = X[:, cm.rod_points[:, 0]] - X[:, cm.rod_points[:, 1]]
        res = np.max(np.abs((np.einsum("Nri,Nri->Nr", d, d) - L**2) / (2 * L0)), axis=1, initial=0.0)
        # a coincidence the program sets aside (it holds identically in the design geometry)
        # must still hold in each variant's: one that misses cannot assemble
        kept = set(self.structure.kept_rows)
        for (p, r), row in zip(cm.sph_points, cm.sph_row):
            if {row, row + 1, row + 2} - kept:
                miss = np.linalg.norm(X[:, p] - X[:, r], axis=-1)
                res = np.maximum(res, miss)
                failed = failed | (miss > self.newton.tol)
        for x in (q, qd, qdd, X, V, A):
            x[failed] = np.nan
        ratio = np.where(failed[:, None], np.nan, ratio)
        res = np.where(failed, np.nan, res)
        margins = {name: ratio[:, i] for i, name in enumerate(self.program.rod_names)}
        return replace(path._result(s, q, qd, qdd, X, V, A, res, margins), failed=np.array(failed, dtype=bool))

    def _state(self, c, cd, cdd, q_guess):
        """One configuration for driver values c (nd,) and their rates, kernel units:
        (q, qd, qdd) continuing from q_guess.  For the dynamics' independent coordinates."""
        from . import closedform

        cm = self.cm
        c, cd, cdd = (np.asarray(x, dtype=float)[None] for x in (c, cd, cdd))
        if self.program is not None:
            q, qd, qdd, *_, failed = closedform.solve(self.program, cm, c, cd, cdd, q_guess)
            if failed is None:
                return q[0], qd[0], qdd[0]
        L, Ld, Ldd = _rod_terms(cm, c, cd, cdd)
        q, ok, _ = self.newton.newton(np.asarray(q_guess, dtype=float), Target(L[0], c[0], Ld[0], cd[0]))
        if not ok:
            raise SolveError("no configuration for the independent coordinates "
                             + ", ".join(f"{d} = {v:.6g}" for d, v in zip(cm.driver_names, c[0] / cm.driver_scale)))
        rows = self.newton.rows
        J = cm.jacobian(q[None])[0][rows]
        where = "the constraint Jacobian at " + ", ".join(f"{d} = {v:.6g}" for d, v in
                                                            zip(cm.driver_names, c[0] / cm.driver_scale))
        qd = solve_linear(J, -cm.phi_t(L, Ld, cd)[0, rows], where)
        qdd = solve_linear(J, cm.gamma(q[None], qd[None], L, Ld, Ldd, cdd)[0, rows], where)
        return q, qd, qdd

    def step(self, t: float) -> Sample:
        """Advance from the previous step (or the design position) to time t (s).

        The real-time API: on the closed-form path one step costs a few
        microseconds.  Steps may go forwards or backwards; each continues the
        branch and the angle count of the one before.
        """
        t = real_number(t, "t")
        if self._step is None:
            self._step = _Stepper(self)
        return self._step(t)

    def reset(self) -> None:
        """Forget the previous step: the next step starts from the design position."""
        self._step = None


class _Stepper:
    """Scalar motion laws and preallocated buffers for `Kinematics.step`."""

    def __init__(self, kin: Kinematics):
        self.kin = kin
        cm = kin.cm
        self.laws = [kin.model.drivers[d].motion.scalar() for d in cm.driver_names]
        self.scale = [float(x) for x in cm.driver_scale]
        nd, n, npt = len(self.laws), cm.n, len(cm.point_names)
        self.c, self.cd, self.cdd = np.zeros((1, nd)), np.zeros((1, nd)), np.zeros((1, nd))
        self.rate = [0.0] * nd                 # driver rates at the previous step
        self.conv = np.where(cm.is_angle, 1.0 / kin.model.angle_scale(), 1.0)
        self.state = None                      # (t, q) of the previous step, kernel units
        self.value = None                      # the moving driver's value there, kernel units
        if kin.program is not None:
            from . import closedform

            self.kernel = closedform.kernel()[0]
            self.work = closedform.workspace(kin.program, cm)
            self.no_bodies = closedform._NO_BODIES
            self.out = [np.zeros((1, n)) for _ in range(3)] + [np.zeros((1, npt, 3)) for _ in range(3)]
            self.ratio = np.zeros((1, len(kin.program.ops)))
            self.failed = np.zeros(1, dtype=np.bool_)

    def __call__(self, t: float) -> Sample:
        kin, cm = self.kin, self.kin.cm
        if kin.program is None:
            res, self.state = kin._time.solve(np.array([t]), self.state)
            return Sample(t, res.q[0], res.qd[0], res.qdd[0], res.X[0], res.V[0], res.A[0])
        turned = False
        c, cd, cdd, rate = self.c[0], self.cd[0], self.cdd[0], self.rate
        for k, law in enumerate(self.laws):
            f, f1, f2 = law(t)
            sc = self.scale[k]
            c[k], cd[k], cdd[k] = f * sc, f1 * sc, f2 * sc
            turned = turned or f1 * rate[k] < 0.0
            rate[k] = f1
        path = kin._time
        if self.state is None or (turned and path.moving is None):
            # the first step (whole turns from the design) and, with several moving
            # drivers, a driver turning back between steps take the probing path
            res, self.state = path.solve(np.array([t]), self.state)
            return Sample(t, res.q[0], res.qd[0], res.qdd[0], res.X[0], res.V[0], res.A[0])
        if path.moving is not None and t != self.state[0] and not self._inside(path, t, c[path.moving]):
            path.check_range(np.array([t]), None, self.state)    # a dead centre between the steps
        self.value = c[path.moving] if path.moving is not None else None
        q0 = self.state[1]
        p, g = kin.program, kin.program.geometry
        q, qd, qdd, X, V, A = self.out
        n, _ = self.kernel(p.ops, g.sign, cm.body_parent, cm.body_joint, g.origin, g.axis, g.skew,
                           cm.point_body, g.point_at, g.length, cm.driver_rod,
                           self.c, self.cd, self.cdd, q0, q, qd, qdd, X, V, A, self.no_bodies,
                           self.ratio, self.failed, self.work)
        if n >= 0:        # a dead centre or no assembly: the solving path raises the full diagnosis
            kin._time.solve(np.array([t]), self.state)
            raise SolveError(f"no closed-form solution at t = {t:g} s")
        self.state = (t, q[0].copy())
        return Sample(t, q[0] * self.conv, qd[0] * self.conv, qdd[0] * self.conv, X[0].copy(), V[0].copy(), A[0].copy())


    def _inside(self, path, t: float, value: float) -> bool:
        """The quick test of the step from the previous one: both values inside the
        branch's reachable interval and no turn of the motion between them."""
        r = path._reach
        return (r is not None and self.value is not None and r.lo <= value <= r.hi and r.lo <= self.value <= r.hi
                and path.motion.monotone(self.state[0], t))


def design_check(model: Model) -> None:
    """Raise AssemblyError when the model cannot be assembled at its design position
    (the drivers at zero, the rods at their given lengths): the rods off their
    design distance, and the first loop that cannot close with its best miss.

    Every :class:`Kinematics` makes this check when it is built; this function is
    for ``aerolink check``, which also takes models that Kinematics refuses.  A
    model whose drivers leave freedoms is checked with those coordinates held at
    zero, as forward dynamics holds them; a model whose drivers conflict with the
    linkage, or that sits at a dead centre, is not checked here (the structure
    reports it).
    """
    cm = compile_model(model)
    if not np.any(np.abs(cm.rod_nominal - cm.rod_design) > RESIDUAL_TOL * cm.size):
        return
    from .structure import free_coordinates

    try:
        Kinematics(free_coordinates(model)[0], "newton")
    except AssemblyError:
        raise
    except SolveError:
        return


def simulate(model: Model, times, method: str = "auto") -> KinematicsResult:
    """Kinematics along the drivers' motion laws.

    Parameters
    ----------
    model : Model
    times : (N,) array of s, increasing
    method : "auto", "closed-form" or "newton" (see :class:`Kinematics`)

    Raises
    ------
    AssemblyError, ToggleError, SolveError
        When the linkage cannot be assembled at times[0], reaches a dead
        centre, or Newton-Raphson fails; the message names the constraint.
    """
    return Kinematics(model, method).simulate(times)


def sweep(model: Model, driver: str, values, method: str = "auto") -> KinematicsResult:
    """Quasi-static kinematics with one driver stepped through values (its model unit).

    The other drivers hold their value at t = 0.  Derivative columns are
    derivatives with respect to the driver's value.
    """
    return Kinematics(model, method).sweep(model.check_driver(driver), values)
