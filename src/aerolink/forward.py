"""Forward dynamics: the reduced equations of :class:`aerolink.dynamics.Dynamics`
integrated in time from the model's initial state.

- The drivers are released (a driver with a ``force`` law applies it) and the
  ODE ``(B^T M B) zdd = B^T (Q - h - M b)`` in the independent coordinates z is
  integrated by DOP853.  Coordinate partitioning: only z and zd are integrated,
  and every other coordinate is solved from z by the kinematics, so there is no
  drift off the constraints.
- Integrators: by default, on the compiled route (:mod:`aerolink.reduced`) for a
  model without driver force laws, spherical or free joints that change chart and
  coordinates picked again, the compiled DOP853 of :mod:`aerolink.dop853` (scipy's
  algorithm, its step loop, dense output and event location in numba: the same
  steps as scipy's to rounding); otherwise scipy's solve_ivp, DOP853 (LSODA with
  joint friction).  A ``method`` given by name (or an OdeSolver class) is always
  scipy's.  The events and what follows them (impulses, rest, release, chart and
  partition changes) are the same Python code on both.
- Joint stops are events: impact with the stop's restitution (an impulse
  through the reduced mass), rest on the stop (a Lagrange multiplier) once
  the rebound is negligible, release when the multiplier would pull.  A
  dead centre or singular position reached by the motion stops the run
  (exit 3), located to 1e-9 s.
- Spherical and free joints change Cardan chart where |sin| of the middle turn
  passes SWITCH (an event): the run goes on, from the same state, with the
  joint in the sequence farthest from its singularity, and reports its turns in
  the model's own sequence.  A chart whose turns a driver or a torsion spring
  names keeps its sequence.
- Coordinates that the constraints leave free (a free body held by a rod) are
  picked again where the dependent ones near a singular set (PARTITION), by QR
  with column pivoting at that position.
- Joint friction (:mod:`aerolink.friction`) is a regularised Coulomb law, stiff
  near rest: a model with it is integrated by LSODA (which changes to its stiff
  method where the law is stiff) unless another implicit method (Radau, BDF) or
  an OdeSolver class is given; an explicit one (DOP853, RK45, RK23) is refused,
  since its steps would shrink to the law's time constant.
- Tolerances: relative ``rtol`` (default RTOL, at least RTOL_MIN), absolute
  ``rtol * ATOL`` in kernel units.  Beside z and zd the integrator carries the
  dissipated and the applied energy (the integrals of their powers: dampers and
  joint friction; the impacts' losses are added at each impact).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Callable

import numpy as np

from ._schema import real_array
from .errors import ModelError, SolveError
from .joints import KINDS as JOINT_KINDS
from .kinematics import KinematicsResult, _rod_terms, _samples
from .solver import solve_linear
from .statics import LoadsResult
from .tables import ColumnTable

if TYPE_CHECKING:
    from .dynamics import Dynamics, ReducedEquations

RTOL = 1e-8
"""Default relative tolerance of forward dynamics (absolute: RTOL * ATOL in kernel units).
On the seed benchmark it gives the stick angle to 3e-7 deg over 10 s (1e-6: 3e-5 deg)."""
RTOL_MIN = 100 * np.finfo(float).eps
"""The smallest relative tolerance accepted (2.2e-14): below it the integrator's steps
fall under the spacing of doubles."""
METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
"""scipy.integrate.solve_ivp methods forward dynamics accepts (or an OdeSolver subclass)."""
EXPLICIT = ("DOP853", "RK45", "RK23")
"""The explicit METHODS: refused for a model with joint friction (a stiff law)."""
ATOL = 1e-3
STICK = 1e-4
"""A rebound slower than this (rad/s, or model size per s) ends in rest on the stop."""
MAX_IMPACTS = 100000
SWITCH = 0.95
"""A spherical or free joint changes to another Cardan sequence where |sin| of its
middle turn passes SWITCH (72 deg); in the sequence it takes, |sin| is at most 0.71."""
PARTITION = 0.1
"""The independent coordinates that the constraints leave free (a free body held by a
rod) are picked again where the dependent ones' Jacobian, sigma_min over the closure
rows' sigma_max (lengths scaled by the model size), falls below PARTITION."""


@dataclass(frozen=True, eq=False)
class DynamicsResult(ColumnTable):
    """A forward-dynamics run: the kinematics of every sample, the loads along the
    motion (efforts, rod forces, reactions as in ``aerolink loads``) and the
    energies (force x model length): kinetic, potential (gravity and springs),
    dissipated (by dampers, joint friction and impacts, accumulated) and applied (work
    done on the linkage by hinge moments, loads and force laws, accumulated).  Energy
    balance: kinetic + potential + dissipated - applied is constant."""

    kinematics: KinematicsResult
    kinetic: np.ndarray
    potential: np.ndarray
    dissipated: np.ndarray
    applied: np.ndarray
    loads_of: Callable = field(repr=False)

    @functools.cached_property
    def loads(self) -> LoadsResult:
        """Efforts, rod forces and reactions along the motion (computed when first asked for)."""
        return self.loads_of()

    def __len__(self) -> int:
        return len(self.kinematics)

    def columns(self) -> dict:
        loads = self.loads.columns()
        loads.pop("time")
        return self.kinematics.columns() | loads | {
            "energy.kinetic": self.kinetic, "energy.potential": self.potential,
            "energy.dissipated": self.dissipated, "energy.applied": self.applied}

    def plot(self, path=None):
        """Coordinates and energies against time (matplotlib); see :mod:`aerolink.plotting`."""
        from .plotting import plot_dynamics

        return plot_dynamics(self, path)


def _stops(dyn: Dynamics):
    """(coordinate, bound in kernel units, side +1 for a max / -1 for a min, restitution, name)."""
    out = []
    for name, b in dyn.model.bodies.items():
        jt = b.joint
        if not JOINT_KINDS[jt.type].limits:       # stops belong to one-coordinate joints
            continue
        j = dyn.cm.coordinates.index(name)
        s = dyn.model.angle_scale() if dyn.cm.is_angle[j] else 1.0
        for bound, side in ((jt.max, 1.0), (jt.min, -1.0)):
            if bound is not None:
                out.append((j, bound * s, side, jt.restitution, f"bodies.{name}.joint.{'max' if side > 0 else 'min'}"))
    return out


def forward(dyn: Dynamics, times, rtol: float = RTOL, method: str | None = None) -> DynamicsResult:
    """Forward dynamics at the given times (s, increasing, from the initial state at times[0]).

    Joint stops are events: at a stop the coordinate's rate is reversed and
    scaled by the stop's restitution (an impulse through the linkage's
    reduced mass); once the rebound is slower than ``STICK`` (rad/s, or the
    model size per s) the coordinate rests on the stop, held by a Lagrange
    multiplier, until the multiplier would pull.

    dyn : the model compiled for dynamics, :class:`aerolink.dynamics.Dynamics`.
    times : (N,) s, finite and strictly increasing; one time gives the initial state.
    rtol : relative tolerance, RTOL_MIN (2.2e-14) <= rtol < 1.
    method : one of METHODS (scipy.integrate.solve_ivp's), or a scipy OdeSolver subclass;
        default None: the compiled DOP853 of :mod:`aerolink.dop853` where the route allows
        (the compiled route, no driver force laws, no chart to change, no coordinates to
        pick again), else scipy's DOP853, or LSODA for a model with joint friction (which
        refuses the EXPLICIT methods).

    Raises ModelError for bad arguments and for independent coordinates that move
    no mass (see :meth:`aerolink.dynamics.Dynamics.check_mass`), SolveError where
    the integration stops.
    """
    from scipy.integrate import OdeSolver

    from .cables import refuse_pulley_friction

    refuse_pulley_friction(dyn.model, "forward dynamics")
    times = _samples(times, "times")
    rtol = real_array(rtol, "rtol")
    if rtol.ndim != 0:
        raise ModelError("rtol", "must be one number")
    if not RTOL_MIN <= rtol < 1.0:
        raise ModelError("rtol", f"must be at least {RTOL_MIN:.2g} (100 x machine epsilon) and below 1, "
                         f"got {float(rtol):.3g}")
    rtol = float(rtol)
    friction = dyn.friction
    native = (method is None and not friction and dyn.compiled is not None
              and not any(f is not None for f in dyn.forces))
    if method is None:
        method = "LSODA" if friction else "DOP853"
    if friction and isinstance(method, str) and method in EXPLICIT:
        raise ModelError("method", f"{method} is explicit and the joint friction of {friction[0].body} is a "
                         "stiff law: use LSODA (the default), Radau or BDF (aerolink dynamics --stiff)")
    if not (method in METHODS if isinstance(method, str)
            else isinstance(method, type) and issubclass(method, OdeSolver)):
        raise ModelError("method", f"unknown method {method!r} (expected one of {', '.join(METHODS)})")
    k, cm = dyn.k, dyn.cm
    z0, zd0 = dyn.initial()
    stops = _stops(dyn)
    y = np.concatenate([z0, zd0, [0.0, 0.0]])
    eq0 = dyn.equations(times[0], z0, zd0, np.zeros(cm.n))
    dyn.check_mass(eq0.Mr)
    q0 = eq0.q
    for j, bound, side, _, where in stops:
        if side * (q0[j] - bound) > 1e-12 * max(1.0, abs(bound)):
            raise ModelError(where, "the initial position is beyond this stop")
    original = {body: seq for body, _, seq in _charts(dyn)}
    if len(times) == 1:                         # nothing to integrate: the initial state
        return _result(dyn, [(times, y[:, None], None)], stops, ([], []), original)
    pieces, t, guess = [], times[0], q0
    while True:                                 # one piece per Cardan chart (see _charts)
        first = not pieces
        near = [c for c in _charts(dyn) if abs(np.sin(guess[c[1] + 1])) >= SWITCH and _switchable(dyn, c)]
        if near:                                # at the start, or at a switch: change chart first
            qd = dyn.equations(t, y[:k], y[k:2 * k], guess).B @ y[k:2 * k]
            dyn, y, guess = _rechart(dyn, near[0], y, guess, qd)
            continue
        segments, seen, switch = _integrate(dyn, times, t, y, first, rtol, method, stops, guess, native)
        if sum(len(s[0]) for s in segments):    # (two changes between output samples leave a piece empty)
            pieces.append(_result(dyn, segments, stops, seen, original))
        if switch is None:
            break
        t, y, guess, qd, what = switch
        dyn, y, guess = (_repartition(dyn, y, guess, qd) if what == "partition"
                         else _rechart(dyn, what, y, guess, qd))
    return pieces[0] if len(pieces) == 1 else _concat(pieces)


def _integrate(dyn: Dynamics, times, t, y, first: bool, rtol: float, method, stops, q_guess, native=False):
    """Integrate from (t, y) to times[-1] in one chart: the output samples of times after
    t (and t itself when `first`), as segments between the stops' events; also the
    configurations solved (see _result) and, where a chart nears its singularity,
    switch = (t, y, q, qd, chart) there (else None).  native: by aerolink.dop853 where the
    chart has no switch and no coordinates to pick again (else by solve_ivp's `method`)."""
    from scipy.integrate import solve_ivp

    k, cm = dyn.k, dyn.cm
    guess = [np.asarray(q_guess, dtype=float)]
    last = {}                                   # the equations at the last (t, y) evaluated
    seen = ([], [])                             # every configuration solved, for the output

    def eq_at(t, y):
        if last.get("t") == t and np.array_equal(last["y"], y):
            return last["eq"]
        eq = dyn.equations(t, y[:k], y[k:2 * k], guess[0])
        guess[0] = eq.q
        last.update(t=t, y=y.copy(), eq=eq)
        if dyn.compiled is None:
            seen[0].append(t)
            seen[1].append(eq.q)
        return eq

    charts = [c for c in _charts(dyn) if _switchable(dyn, c)]
    repick = bool(dyn.free)
    native = native and not charts and not repick
    stick = STICK * np.where(cm.is_angle, 1.0, dyn.model.size())
    stuck, segments, impacts = None, [], 0
    trace = [None, None]                        # the last state the segment's integrand evaluated
    while True:
        todo = times[times >= t] if first and not segments else times[times > t]
        failure, trace[:] = [], [None, None]
        rhs, q_of, multiplier = _integrand(dyn, stuck, stops, eq_at, failure, trace)
        events = []
        for i, (j, bound, side, _, _) in enumerate(stops):
            if i != stuck:
                ev = lambda t_, y_, j=j, bound=bound, side=side, q_of=q_of: side * (q_of(t_, y_)[j] - bound)  # noqa: E731
                ev.terminal, ev.direction = True, 1.0
                events.append((i, ev))
        if stuck is not None:
            side = stops[stuck][2]
            ev = lambda t_, y_, side=side, multiplier=multiplier: side * multiplier(t_, y_)  # noqa: E731
            ev.terminal, ev.direction = True, 1.0
            events.append((-1, ev))
        for c in charts:                        # the middle turn of a chart nears +-90 deg
            ev = lambda t_, y_, jm=c[1] + 1, q_of=q_of: abs(np.sin(q_of(t_, y_)[jm])) - SWITCH  # noqa: E731
            ev.terminal, ev.direction = True, 1.0
            events.append((c, ev))
        if repick:                              # the dependent coordinates near a singular set
            ev = lambda t_, y_, q_of=q_of: conditioning(dyn, q_of(t_, y_)) - PARTITION  # noqa: E731
            ev.terminal, ev.direction = True, -1.0
            events.append(("partition", ev))

        if native:                              # the compiled DOP853 (aerolink.dop853), same events
            from . import dop853

            table = [(stops[i][0], stops[i][1], stops[i][2]) if isinstance(i, int) and i >= 0
                     else (-1, 0.0, stops[stuck][2]) for i, _ in events]
            try:
                sol = dop853.solve(dyn.compiled, y, t, times[-1], todo, rtol, rtol * ATOL,
                                   -1 if stuck is None else stops[stuck][0], np.zeros(k), table)
                if sol.status == dop853.SINGULAR_MASS:
                    raise SolveError("the reduced mass matrix is singular: a released coordinate moves no mass")
                if sol.status == dop853.DEAD:
                    raise _dead_centre(dyn, dyn._dead_centre(sol.which, sol.y_fail[:k]), sol.t_event, sol.y_event)
            except SolveError as e:
                raise SolveError(f"forward dynamics stopped: {e}", e.constraint, e.at) from None
            if sol.status == dop853.STALLED:
                raise _stalled(dyn, "Required step size is less than spacing between numbers.",
                               (sol.t_event, sol.y_event), guess[0])
            segments.append((sol.t, sol.y, stuck))
            if sol.status == dop853.DONE:
                return segments, seen, None
            which, t, y = events[sol.which][0], sol.t_event, sol.y_event.copy()
        else:
            try:
                sol = solve_ivp(rhs, (t, times[-1]), y, t_eval=todo, method=method, rtol=rtol,
                                atol=rtol * ATOL, events=[e for _, e in events] or None)
            except SolveError as e:
                raise SolveError(f"forward dynamics stopped: {e}", e.constraint, e.at) from None
            if sol.status < 0:
                raise _stalled(dyn, sol.message, trace, guess[0])
            segments.append((sol.t, np.reshape(sol.y, (len(y), -1)), stuck))
            if sol.status == 0:
                return segments, seen, None
            hit = next(i for i, te in enumerate(sol.t_events) if len(te))
            which, t, y = events[hit][0], sol.t_events[hit][0], sol.y_events[hit][0].copy()
        if isinstance(which, (tuple, str)):     # another chart or partition: the caller goes on in it
            eq = eq_at(t, y)
            return segments, seen, (t, y, eq.q, eq.B @ y[k:2 * k], which)
        if which < 0:                           # the stop lets go
            stuck = None
            continue
        if stuck is not None:                   # resting on one stop and hitting another
            raise SolveError(f"forward dynamics stopped at t = {t:.6g} s: {stops[which][4]} is hit while "
                             f"{stops[stuck][4]} holds; two stops in contact at once are not supported", at=t)
        impacts += 1
        if impacts > MAX_IMPACTS:
            raise SolveError(f"forward dynamics stopped: more than {MAX_IMPACTS} impacts at the stops", at=t)
        eq = eq_at(t, y)
        j, _, _, e, _ = stops[which]
        zd, Bj = y[k:2 * k], eq.B[j]
        Minv_B = solve_linear(eq.Mr, Bj, f"the reduced mass matrix at t = {t:.6g} s")
        vn = Bj @ zd
        rebound = e if e * abs(vn) > stick[j] else 0.0
        zd_new = zd - (1.0 + rebound) * vn / (Bj @ Minv_B) * Minv_B
        y[-2] += 0.5 * (zd @ eq.Mr @ zd - zd_new @ eq.Mr @ zd_new)    # kinetic energy lost in the impact
        y[k:2 * k] = zd_new
        stuck = which if rebound == 0.0 else None


# ---- Cardan charts of spherical and free joints ------------------------------------------

def _charts(dyn: Dynamics) -> list:
    """(body, index of the first of its three turns, sequence) of every spherical or free joint."""
    out = []
    for name in dyn.model.body_order():
        jt = dyn.model.bodies[name].joint
        kind = JOINT_KINDS[jt.type]
        if kind.turns >= 0:
            out.append((name, dyn.cm.coordinates.index(kind.coordinates(name)[kind.turns]), jt.sequence))
    return out


def _switchable(dyn: Dynamics, chart) -> bool:
    """A chart may change unless the model names one of its turns, whose meaning would
    change: a driver of the user's (its force law, a load per its value) or a torsion spring."""
    body, j, _ = chart
    turns = set(dyn.cm.coordinates[j:j + 3])
    named = {d.coordinate for name, d in dyn.model.drivers.items() if name not in dyn.free_drivers}
    named |= {el.coordinate for el in dyn.model.elements.values() if el.type == "torsion_spring"}
    return not (turns & named)


def _rechart(dyn: Dynamics, chart, y, q, qd):
    """The same state in the Cardan sequence farthest from its singularity: a new
    Dynamics, the state y with the joint's turns (and their rates) in it, and the
    configuration in it as the next guess."""
    from .dynamics import Dynamics
    from .joints import best_sequence, cardan_angles, cardan_axes, cardan_rotation
    from .model import model_from_dict

    body, j, seq = chart
    R = cardan_rotation(seq, q[j:j + 3])
    w = cardan_axes(seq, q[j:j + 3]).T @ qd[j:j + 3]       # the body's angular velocity on its parent
    new = best_sequence(R)
    a = cardan_angles(new, R)
    ad = np.linalg.solve(cardan_axes(new, a).T, w)
    y, q = y.copy(), q.copy()
    q[j:j + 3] = a
    d = dyn.model.to_dict()
    d["bodies"][body]["joint"]["sequence"] = new
    moved = Dynamics(model_from_dict(d), route="auto" if dyn.compiled is not None else "general",
                     at=None if dyn.at is None else q)
    moved.free, moved.free_drivers = dyn.free, dyn.free_drivers
    k, cm = dyn.k, dyn.cm
    for i in range(k):
        if j <= cm.driver_coord[i] < j + 3:
            y[i] = a[cm.driver_coord[i] - j]
            y[k + i] = ad[cm.driver_coord[i] - j]
    return moved, y, q


def conditioning(dyn: Dynamics, q) -> float:
    """sigma_min of the closure rows' Jacobian over the dependent coordinates, over
    sigma_max over all (lengths scaled by the model size): 0 where the dependent
    coordinates cannot follow the independent ones."""
    cm = dyn.cm
    rows = [r for r in dyn.kin.newton.rows if cm.rows[r].kind != "driver"]
    if not rows:
        return 1.0
    J = cm.jacobian(np.asarray(q, dtype=float)[None])[0][rows] * np.where(cm.is_angle, 1.0, cm.size)
    dependent = [j for j in range(cm.n) if j not in set(cm.driver_coord.tolist())]
    full = np.linalg.svd(J, compute_uv=False)
    part = np.linalg.svd(J[:, dependent], compute_uv=False)
    return float(part[-1] / full[0]) if full[0] > 0 else 0.0


def _repartition(dyn: Dynamics, y, q, qd):
    """The same state with the coordinates the constraints leave free picked again at q
    (see aerolink.structure.free_coordinates): a new Dynamics, its state y and guess."""
    from .dynamics import Dynamics
    from .model import model_from_dict
    from .structure import free_coordinates

    d = dyn.model.to_dict()
    for name in dyn.free_drivers:
        del d["drivers"][name]
    model, free = free_coordinates(model_from_dict(d), at=q)
    moved = Dynamics(model, route="general", at=q)
    moved.free, moved.free_drivers = free, tuple(n for n in model.drivers if n not in d["drivers"])
    k, old, new = dyn.k, dyn.cm, moved.cm
    out = y.copy()
    for i, name in enumerate(new.driver_names):
        if name in dyn.model.drivers and name not in dyn.free_drivers:
            i0 = old.driver_names.index(name)
            out[i], out[k + i] = y[i0], y[k + i0]
        else:                                   # a free coordinate: its value and rate
            j = new.driver_coord[i]
            out[i], out[k + i] = q[j], qd[j]
    return moved, out, q


def _in_chart(cm, Q, Qd, Qdd, j: int, seq: str, target: str):
    """Turns j..j+2 of the samples, with their rates and accelerations, from sequence
    `seq` into sequence `target` (rad): the same rotation, angular velocity and
    angular acceleration on the parent."""
    from .joints import cardan_angles, cardan_axes, cardan_rotation

    def rates_terms(W, qd):
        """Sum of dW_k/dt qd_k: the second axis turns with the first, the third with both."""
        w1 = W[:, 0] * qd[:, :1]
        w12 = w1 + W[:, 1] * qd[:, 1:2]
        return np.cross(w1, W[:, 1]) * qd[:, 1:2] + np.cross(w12, W[:, 2]) * qd[:, 2:3]

    a, ad, add = Q[:, j:j + 3], Qd[:, j:j + 3], Qdd[:, j:j + 3]
    W = cardan_axes(seq, a)                                  # (N, 3 axes, 3)
    w = np.einsum("Nki,Nk->Ni", W, ad)
    al = np.einsum("Nki,Nk->Ni", W, add) + rates_terms(W, ad)
    b = cardan_angles(target, cardan_rotation(seq, a))
    W2 = np.swapaxes(cardan_axes(target, b), 1, 2)          # columns: the axes
    with np.errstate(all="ignore"):
        bd = np.linalg.solve(W2, w[..., None])[..., 0]
        bdd = np.linalg.solve(W2, (al - rates_terms(np.swapaxes(W2, 1, 2), bd))[..., None])[..., 0]
    Q[:, j:j + 3], Qd[:, j:j + 3], Qdd[:, j:j + 3] = b, bd, bdd


def _concat(pieces) -> DynamicsResult:
    """One result from the pieces of a run in several charts (output in the model's own)."""
    from dataclasses import fields

    kin = KinematicsResult.concat([p.kinematics for p in pieces])
    cat = lambda name: np.concatenate([getattr(p, name) for p in pieces])  # noqa: E731

    def loads():
        parts = [p.loads for p in pieces]
        merged = {}
        for f in fields(LoadsResult):
            v = getattr(parts[0], f.name)
            if f.name == "kinematics":
                merged[f.name] = kin
            elif isinstance(v, dict) and all(isinstance(x, np.ndarray) for x in v.values()):
                # the efforts of the coordinates picked again (see _repartition) are zero where absent
                keys = dict.fromkeys(key for p in parts for key in getattr(p, f.name))
                merged[f.name] = {key: np.concatenate([
                    getattr(p, f.name)[key] if key in getattr(p, f.name)
                    else np.zeros((len(p.kinematics),) + np.shape(next(iter(getattr(p, f.name).values())))[1:])
                    for p in parts]) for key in keys}
            else:
                merged[f.name] = v
        return LoadsResult(**merged)

    return DynamicsResult(kin, cat("kinetic"), cat("potential"), cat("dissipated"), cat("applied"), loads)


def _stalled(dyn: Dynamics, message: str, trace, guess) -> SolveError:
    """The integrator's failure; where the last state it tried moves (almost) no mass
    (an unbounded acceleration, e.g. a massless crank driving a rocker at its
    extreme), that instead."""
    t, y = trace
    if t is not None:
        k = dyn.k
        try:
            Mr = dyn.equations(t, y[:k], y[k:2 * k], guess).Mr
        except SolveError:
            Mr = None
        what = None if Mr is None else dyn._massless(Mr, 1e-6)
        if what:
            at = ", ".join(f"{d} = {v:.6g}" for d, v in zip(dyn.cm.driver_names, y[:k] / dyn.cm.driver_scale))
            return SolveError(f"forward dynamics stopped at t = {t:.6g} s ({at}): {what} there, so its "
                              "acceleration is unbounded; give the bodies it moves a 'mass'", at=float(t))
    return SolveError(f"forward dynamics stopped: {message}")


def _beyond(dyn: Dynamics, e: SolveError, t: float, failure: list) -> np.ndarray:
    """NaN rates for a trial state the linkage cannot take; once the integrator has
    closed in on the dead centre (a good state within 1e-9 s), the error itself."""
    failure[:1] = [e]
    if len(failure) > 1:
        t_ok, y_ok = failure[1]
        if abs(t - t_ok) < 1e-9:
            raise _dead_centre(dyn, e, t_ok, y_ok)
    return np.full(2 * dyn.k + 2, np.nan)


def _dead_centre(dyn: Dynamics, e: SolveError, t_ok: float, y_ok) -> SolveError:
    """The dead centre e (of a failing trial state) reached at the last good state (t_ok, y_ok)."""
    at = ", ".join(f"{d} = {v:.6g}" for d, v in zip(dyn.cm.driver_names, y_ok[:dyn.k] / dyn.cm.driver_scale))
    what = f"rod {e.constraint}" if e.constraint in dyn.cm.rod_names else e.constraint
    return type(e)(f"the linkage reaches a dead centre or singular position of {what} at "
                   f"t = {t_ok:.9g} s ({at})", e.constraint, float(t_ok))


def _accelerations(eq: ReducedEquations, held: int | None):
    """zdd and, with coordinate `held` resting on a stop, the stop's force along it
    (a Lagrange multiplier: Mr zdd = Fr + B_j^T lambda with B_j zdd + b_j = 0)."""
    if held is None:
        return solve_linear(eq.Mr, eq.Fr, "the reduced mass matrix"), 0.0
    k, Bj = len(eq.Fr), eq.B[held]
    K = np.block([[eq.Mr, Bj[:, None]], [Bj[None, :], np.zeros((1, 1))]])
    x = solve_linear(K, np.concatenate([eq.Fr, [-eq.b[held]]]), "the reduced mass matrix with a stop held")
    return x[:k], -x[k]


def _integrand(dyn: Dynamics, stuck, stops, eq_at, failure, last):
    """rhs(t, y), q_of(t, y) and multiplier(t, y) for one segment of the integration:
    the compiled route in one call per evaluation, else the general equations.  A
    state the linkage cannot take (beyond a dead centre) gives NaN rates, so that
    the integrator rejects the step; failure keeps the error and the last good (t, y),
    and last [t, y] the last state evaluated."""
    c, k = dyn.compiled, dyn.k
    held = None if stuck is None else stops[stuck][0]
    if c is None:
        def rhs(t, y):
            try:
                eq = eq_at(t, y)
            except SolveError as e:     # a trial state beyond a dead centre: the step is rejected
                return _beyond(dyn, e, t, failure)
            failure[1:] = [(t, y)]
            last[0], last[1] = t, y
            zdd, _ = _accelerations(eq, held)
            return np.concatenate([y[k:2 * k], zdd, [eq.power_dissipated, eq.power_applied]])

        return rhs, lambda t, y: eq_at(t, y).q, lambda t, y: _accelerations(eq_at(t, y), held)[1]
    laws = any(f is not None for f in dyn.forces)
    zero = np.zeros(k)

    def rhs(t, y):
        yd = c.derivative(y, dyn.force_laws(t) if laws else zero, -1 if held is None else held)
        if c.status >= 0:               # a trial state beyond a dead centre: the step is rejected
            return _beyond(dyn, dyn._dead_centre(c.status, y[:k]), t, failure)
        if failure:
            failure[1:] = [(t, y)]
        last[0], last[1] = t, y
        return yd

    def at(t, y):
        if not (t == last[0] and (y is last[1] or np.array_equal(y, last[1]))):
            rhs(t, y)
        return c

    return rhs, lambda t, y: at(t, y).q, lambda t, y: at(t, y).multiplier


def _result(dyn: Dynamics, segments, stops, seen, original=None) -> DynamicsResult:
    """Kinematics, loads and energies at the output samples of the segments;
    seen: (times, configurations) the integration solved (general route), so
    that sparse output samples start from the branch the integration followed."""
    from .closedform import solve
    from .dynamics import _loads                # here, not above: aerolink.dynamics imports this module

    k, cm = dyn.k, dyn.cm
    T = np.concatenate([s[0] for s in segments])
    Y = np.concatenate([s[1] for s in segments], axis=1)
    N = len(T)
    Z, Zd, Zdd = Y[:k].T.copy(), Y[k:2 * k].T.copy(), np.zeros((N, k))
    Q, Qd, Qdd = np.zeros((N, cm.n)), np.zeros((N, cm.n)), np.zeros((N, cm.n))
    kinetic, potential = np.zeros(N), np.zeros(N)
    held_j, stop_force = np.full(N, -1), np.zeros(N)     # the stop holding each sample, and its force
    guess, i = np.zeros(cm.n), 0
    seen_t = np.asarray(seen[0])
    c = dyn.compiled
    for t_seg, _, stuck in segments:
        held = None if stuck is None else stops[stuck][0]
        for t in t_seg:
            if c is not None:           # one compiled call a sample; the kinematics follow in one batch
                yd = c.derivative(Y[:, i], dyn.force_laws(t), -1 if held is None else held)
                if c.status >= 0:
                    raise dyn._dead_centre(c.status, Z[i])
                Zdd[i] = yd[k:2 * k]
                if held is not None:
                    held_j[i], stop_force[i] = held, c.multiplier
                kinetic[i], potential[i] = c.energies[:2]
                Q[i] = c.q                  # the start of the batch below (whole turns)
                i += 1
                continue
            if len(seen_t):
                guess = seen[1][int(np.argmin(np.abs(seen_t - t)))]
            eq = dyn.equations(t, Z[i], Zd[i], guess)
            Zdd[i], force = _accelerations(eq, held)
            if held is not None:
                held_j[i], stop_force[i] = held, force
            guess = Q[i] = eq.q
            Qd[i], Qdd[i] = eq.B @ Zd[i], eq.B @ Zdd[i] + eq.b
            kinetic[i], potential[i] = dyn.energies(Q[i], Qd[i])
            i += 1
    if c is not None:
        Q, Qd, Qdd, X, V, A, *_ = solve(dyn.kin.program, cm, Z, Zd, Zdd, Q[0])
    else:
        fr = cm.frames(Q)
        X = cm.positions(Q, fr)
        Vb, Ab = cm.twists(fr[2], Qd, Qdd)
        V, A = cm.point_motion(X, Vb, Ab)
    L = _rod_terms(cm, Z, Zd, Zdd)[0]
    res = np.max(np.abs(cm.residual(Q, L, Z)[:, [r for r in range(cm.m) if cm.rows[r].kind != "driver"]]),
                 axis=1, initial=0.0)
    conv = np.where(cm.is_angle, 1.0 / dyn.model.angle_scale(), 1.0)
    kres = KinematicsResult("time", T, cm.coordinates, cm.is_angle, Q * conv, Qd * conv, Qdd * conv,
                            cm.point_names, X, V, A, res, dyn.model.units.model_dump())
    out = kres
    moved = [(j, seq, original[body]) for body, j, seq in _charts(dyn) if original and original[body] != seq]
    if moved:                                   # the coordinates in the model's own sequences
        Q, Qd, Qdd = Q.copy(), Qd.copy(), Qdd.copy()
        for j, seq, target in moved:
            _in_chart(cm, Q, Qd, Qdd, j, seq, target)
        out = replace(kres, q=Q * conv, qd=Qd * conv, qdd=Qdd * conv)
    return DynamicsResult(out, kinetic, potential, Y[-2], Y[-1], lambda: _loads(dyn, kres, Z / cm.driver_scale,
                                                                                   (held_j, stop_force)))
