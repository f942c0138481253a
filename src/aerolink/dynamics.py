"""Dynamics in the MBS-min coordinates: inverse and forward dynamics (natural frequencies: :mod:`aerolink.modes`).

Mass matrix and velocity terms from the bodies' mass properties:
``M = sum_b m J_c^T J_c + J_w^T I J_w`` and ``h = sum_b J_c^T m a_c0 +
J_w^T (I alpha_0 + w x I w)`` (a_c0, alpha_0: the accelerations at qdd = 0),
with J_c, J_w the Jacobians of the centre-of-mass velocity and angular
velocity in the joint coordinates.

- Inverse dynamics: along the drivers' motion, d'Alembert's inertia wrenches
  join what the statics applies (hinge moments, loads, gravity and the force
  elements of :mod:`aerolink.elements`, dampers now at the motion's rates), and
  the statics of :mod:`aerolink.statics` gives the efforts, rod forces, spring
  forces and joint reactions; at rest they are those of ``aerolink loads``.
- Forward dynamics: the drivers are released (a driver with a ``force`` law
  applies it); their coordinates (or rod extensions) are the independent
  coordinates z.  The kinematics solves every other coordinate from z, so
  ``q = q(z)``, ``qd = B zd``, ``qdd = B zdd + b``, and the ODE
  ``(B^T M B) zdd = B^T (Q - h - M b)`` is integrated with scipy's solve_ivp
  (coordinate partitioning: no drift off the constraints).  Where the
  closed-form kernel solves the linkage, :mod:`aerolink.reduced` evaluates
  these equations in one compiled call (the "compiled" route); otherwise the
  joint-space terms below are reduced with B from the kinematics ("general").
  Coordinates that neither the constraints nor the drivers fix (a loop opened
  by a bushing or spring) join z.  Redundant equations are set aside as in
  the kinematics.
- Joint stops are events: impact with the stop's restitution (an impulse
  through the reduced mass), rest on the stop (a Lagrange multiplier) once
  the rebound is negligible, release when the multiplier would pull.  A
  dead centre or singular position reached by the motion stops the run
  (exit 3), located to 1e-9 s.
- Natural frequencies: ``det(K - w^2 M) = 0`` in the independent coordinates
  about a position, with ``K = -dQ_r/dz`` by central differences of the
  reduced generalized force (step 1e-6 of the coordinate's unit in rad or
  model length): the tangent stiffness, so a torsion spring inside its free
  play adds none (the result warns of it).
- The reduced mass matrix must be positive definite at the start of a run
  and at the position of the modes (:meth:`Dynamics.check_mass`): a
  coordinate that moves no mass is bad input, named.  Inverse dynamics needs
  no mass (the motion is prescribed).

Units: masses in ``units.mass``, lengths in the model unit, gravity in model
length per s^2, forces in ``units.force``: inertia terms are converted to the
model's force unit by ``mass_kg * length_m / force_N``.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

import numpy as np

from .elements import (Wrench, check_route, configuration, element_potential, element_wrenches, gravity_potential,
                       gravity_vector, gravity_wrenches, inertia_unit, joint, mass_properties, pair, spring_tensions)
from .errors import ModelError, SolveError, ToggleError
from ._schema import real_array
from .kinematics import Kinematics, KinematicsResult, _rod_terms, _samples
from .structure import free_coordinates
from .statics import LoadsResult, applied_wrenches, generalized_forces
from .solver import solve_linear
from .tables import ColumnTable

RTOL = 1e-8
"""Default relative tolerance of forward dynamics (absolute: RTOL * ATOL in kernel units).
On the seed benchmark it gives the stick angle to 3e-7 deg over 10 s (1e-6: 3e-5 deg)."""
RTOL_MIN = 100 * np.finfo(float).eps
"""The smallest relative tolerance accepted (2.2e-14): below it the integrator's steps
fall under the spacing of doubles."""
METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
"""scipy.integrate.solve_ivp methods forward dynamics accepts (or an OdeSolver subclass)."""
MASS_RTOL = 1e-12
"""A reduced mass matrix is singular where an eigenvalue is at most MASS_RTOL times the
largest, or times the bodies' sum of m size^2 + trace I (length coordinates scaled by
the model's size, so that every entry is a mass x length^2): that combination of the
independent coordinates moves no mass."""
ATOL = 1e-3
STICK = 1e-4
"""A rebound slower than this (rad/s, or model size per s) ends in rest on the stop."""
MAX_IMPACTS = 100000


class ReducedEquations(NamedTuple):
    """The reduced equations Mr zdd = Fr at one state, and what goes with them:
    q (n,), B (n, k) = dq/dz, b (n,) = qdd at zdd = 0, the damping power and the
    power of the applied non-conservative forces (hinge moments, loads, force laws)."""

    Mr: np.ndarray
    Fr: np.ndarray
    q: np.ndarray
    B: np.ndarray
    b: np.ndarray
    power_dissipated: float
    power_applied: float


@dataclass(frozen=True, eq=False)
class DynamicsResult(ColumnTable):
    """A forward-dynamics run: the kinematics of every sample, the loads along the
    motion (efforts, rod forces, reactions as in ``aerolink loads``) and the
    energies (force x model length): kinetic, potential (gravity and springs),
    dissipated (by dampers and impacts, accumulated) and applied (work done on
    the linkage by hinge moments, loads and force laws, accumulated).  Energy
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


class Dynamics:
    """A model compiled for dynamics (see the module docstring)."""

    def __init__(self, model, route: str = "auto"):
        from .reduced import Compiled

        if route not in ("auto", "general"):
            raise ModelError("route", f"unknown route {route!r} (expected 'auto' or 'general')")
        model, self.free = free_coordinates(model)
        self.model = model
        self.kin = kin = Kinematics(model)
        cm = self.cm = kin.cm
        self.unit = inertia_unit(model)
        self.bodies = mass_properties(model, cm)
        self.gravity = gravity_vector(model)
        self.forces = [model.drivers[d].force.scalar() if model.drivers[d].force is not None else None
                       for d in cm.driver_names]
        self.k = len(cm.driver_names)
        self.compiled = Compiled.build(self) if route == "auto" else None
        self.route = "compiled" if self.compiled is not None else "general"
        check_route(model, self.route)

    # ---- kinematics of the independent coordinates --------------------------------
    def state(self, z, zd, q_guess):
        """q, qd, B (n, k) and b (n,) for independent coordinates z, zd (kernel units)."""
        kin = self.kin
        zero = np.zeros(self.k)
        q, qd, b = kin._state(z, zd, zero, q_guess)
        B = np.column_stack([kin._state(z, e, zero, q)[1] for e in np.eye(self.k)]) if self.k else np.zeros((len(q), 0))
        return q, qd, B, b

    # ---- inertia -------------------------------------------------------------------
    def _com_terms(self, Q, Qd, Qdd=None):
        """Per massive body: centre of mass, its velocity and acceleration, angular
        velocity and acceleration, global inertia; plus the axes S.  Arrays (N, ...)."""
        cm = self.cm
        R, t, S = cm.frames(Q)
        V, A = cm.twists(S, Qd, Qdd)
        out = []
        for b, m, c, I in self.bodies:
            x = np.einsum("Nij,j->Ni", R[:, b], c) + t[:, b]
            w, v0, al, a0 = V[:, b, :3], V[:, b, 3:], A[:, b, :3], A[:, b, 3:]
            v = v0 + np.cross(w, x)
            a = a0 + np.cross(al, x) + np.cross(w, v)
            Ig = np.einsum("Nij,jk,Nlk->Nil", R[:, b], I, R[:, b])
            out.append((b, m, x, v, a, w, al, Ig))
        return S, out

    def mass_matrix(self, q, qd):
        """M (n, n) and h (n,) at one configuration, model force (x length) units."""
        S, bodies = self._com_terms(q[None], qd[None])
        cm = self.cm
        M, h = np.zeros((cm.n, cm.n)), np.zeros(cm.n)
        for b, m, x, v, a, w, al, Ig in bodies:
            anc = cm.ancestors[b]
            Jc = ((np.cross(S[0, :, :3], x[0]) + S[0, :, 3:]) * anc[:, None])       # (n, 3)
            Jw = S[0, :, :3] * anc[:, None]
            M += m * Jc @ Jc.T + Jw @ Ig[0] @ Jw.T
            h += Jc @ (m * a[0]) + Jw @ (Ig[0] @ al[0] + np.cross(w[0], Ig[0] @ w[0]))
        return self.unit * M, self.unit * h

    # ---- applied forces --------------------------------------------------------------
    def law_wrenches(self, t, conf) -> list:
        """The drivers' force laws at times t (N,) s as Wrenches, at a Configuration of N
        samples: a coordinate driver's on its joint (reversed on the parent), an
        actuator's pushing along its rod."""
        cm = self.cm
        N = conf.q.shape[0]
        F = np.array([self.force_laws(ti) for ti in np.atleast_1d(t)]).reshape(N, self.k)
        laws = []
        for k in range(self.k):
            if self.forces[k] is None:
                continue
            if cm.driver_coord[k] >= 0:
                laws += joint(cm, conf, cm.driver_coord[k], F[:, k])
            else:
                p, r = cm.rod_points[cm.driver_rod[k]]
                laws += pair(cm, conf, p, r, -F[:, k])
        return laws

    def force_laws(self, t) -> np.ndarray:
        """The drivers' force-law efforts at time t (0 for a driver without one), model units."""
        return np.array([law(t)[0] if law is not None else 0.0 for law in self.forces])

    def applied(self, t, q, qd, z):
        """Generalized applied forces (n,), the damping power and the power of the
        non-conservative applied forces (hinge moments, loads, force laws), model units."""
        cm, model = self.cm, self.model
        conf = configuration(cm, q[None], qd[None])
        X, S = conf.X, conf.S
        conv = np.where(cm.is_angle, 1.0 / model.angle_scale(), 1.0)
        values = {d: np.array([z[k] / cm.driver_scale[k]]) for k, d in enumerate(cm.driver_names)}
        work, _, _ = applied_wrenches(self.kin, conf.q * conv, S, values)
        elements, power = element_wrenches(model, cm, conf)
        Qw = generalized_forces(cm, X, S, work + self.law_wrenches(np.array([t]), conf))[0]
        passive = gravity_wrenches(model, self.bodies, conf) + elements
        return Qw + generalized_forces(cm, X, S, passive)[0], float(power[0]), float(Qw @ qd)

    def potential(self, q) -> float:
        """Gravity and spring energy (force x length): gravity measured from the design
        position, springs from their free length (or neutral, outside the free play)."""
        conf = configuration(self.cm, q[None])
        return float(gravity_potential(self.model, self.bodies, conf)[0] + element_potential(self.model, self.cm, conf)[0])

    # ---- the reduced equations ----------------------------------------------------------
    def reduced(self, t, z, zd, q_guess) -> ReducedEquations:
        """The reduced equations Mr zdd = Fr at (t, z, zd), general route (any linkage)."""
        q, qd, B, b = self.state(z, zd, q_guess)
        M, h = self.mass_matrix(q, qd)
        Qa, p_diss, p_app = self.applied(t, q, qd, z)
        Mr = B.T @ M @ B
        return ReducedEquations(Mr, B.T @ (Qa - h - M @ b), q, B, b, p_diss, p_app)

    def equations(self, t, z, zd, q_guess) -> ReducedEquations:
        """The reduced equations, by the compiled route where the linkage has one."""
        c = self.compiled
        if c is None:
            return self.reduced(t, z, zd, q_guess)
        c.q[:] = q_guess
        status = c(np.asarray(z, dtype=float), np.asarray(zd, dtype=float), self.force_laws(t))
        if status >= 0:
            raise self._dead_centre(status, z)
        _, _, p_diss, p_app = c.energies
        return ReducedEquations(c.Mr.copy(), c.Fr.copy(), c.q.copy(), c.B.copy(), c.b.copy(), p_diss, p_app)

    def _label(self, i: int) -> str:
        """Independent coordinate i as the user knows it: its driver, or the body it frees."""
        d = self.cm.driver_names[i]
        body = self.model.drivers[d].coordinate
        return f"{body} (left free by the drivers)" if body in self.free else d

    def check_mass(self, Mr, which=None) -> None:
        """ModelError unless the reduced mass matrix Mr (k, k) is positive definite on the
        independent coordinates `which` (indices; default all): a coordinate, or a
        combination of them, that moves no mass has no acceleration defined by the
        forces.  Singular: see MASS_RTOL."""
        if not self.k or (which is not None and not len(which)):
            return
        if not self.bodies:
            raise ModelError("bodies", "the model has no mass: give the moving bodies a 'mass' (with 'com' and "
                             "'inertia') for forward dynamics and modes")
        what = self._massless(Mr, MASS_RTOL, which)
        if what:
            raise ModelError("bodies", f"{what}; its acceleration is undefined (singular reduced mass matrix, "
                             f"relative tolerance {MASS_RTOL:g}): give the bodies it moves a 'mass' (and 'inertia')")

    def _massless(self, Mr, rtol: float, which=None) -> str | None:
        """What moves no mass in Mr (k, k) on the coordinates `which` (default all): an
        eigenvalue at most rtol times the largest, or than the bodies' sum of m size^2
        + trace I (length coordinates scaled by the model's size, so that every entry
        is a mass x length^2), named by the coordinates taking part; None if none does."""
        idx = list(range(self.k)) if which is None else list(which)
        size = self.model.size()
        s = np.array([1.0 if self.model.driver_is_angle(self.cm.driver_names[i]) else size for i in idx])
        A = Mr[np.ix_(idx, idx)] * np.outer(s, s)
        lam, vec = np.linalg.eigh(0.5 * (A + A.T))
        top = max(lam[-1], 0.0)
        # against the largest, and the model's own scale for one coordinate
        scale = self.unit * sum(m * size * size + np.trace(I) for _, m, _, I in self.bodies)
        small = lam <= rtol * max(top, scale)
        if not small.any():
            return None
        # a coordinate takes part where its unit vector reaches into the null space
        part = np.linalg.norm(vec[:, small], axis=1) > 1e-3
        who = ", ".join(self._label(idx[i]) for i in np.flatnonzero(part))
        if top == 0.0:
            return f"the independent coordinate(s) {who} move no mass"
        ref = f"(reduced mass {lam[0]:.3g} against {max(top, scale):.3g})"
        if part.sum() == 1:
            return f"the independent coordinate {who} moves no mass {ref}"
        return f"a combination of the independent coordinates {who} moves no mass {ref}"

    def _dead_centre(self, op, z) -> ToggleError:
        rod = self.cm.rod_names[self.kin.program.ops[op, 3]]
        at = ", ".join(f"{d} = {v:.6g}" for d, v in zip(self.cm.driver_names, np.asarray(z) / self.cm.driver_scale))
        return ToggleError(f"the linkage reaches a dead centre or singular position of rod {rod} (tried {at})", rod)

    def energies(self, q, qd) -> tuple[float, float]:
        """Kinetic and potential energy (force x length) at one configuration."""
        M, _ = self.mass_matrix(q, qd)
        return 0.5 * qd @ M @ qd, self.potential(q)

    def initial(self):
        """z0, zd0 (kernel units) from the model's `initial` (default: design, at rest)."""
        cm, model = self.cm, self.model
        z0, zd0 = np.zeros(self.k), np.zeros(self.k)
        for k, d in enumerate(cm.driver_names):
            drv = model.drivers[d]
            key = drv.coordinate if drv.coordinate is not None else d
            if key in model.initial:
                z0[k] = model.initial[key].q * cm.driver_scale[k]
                zd0[k] = model.initial[key].qd * cm.driver_scale[k]
        independent = {model.drivers[d].coordinate or d for d in cm.driver_names}
        for key in model.initial:
            if key not in independent:
                raise ModelError(f"initial.{key}", "is not an independent coordinate (the driven coordinates are: "
                                 f"{', '.join(sorted(independent))}); dependent ones are assembled")
        return z0, zd0

    # ---- forward dynamics ---------------------------------------------------------------
    def _stops(self):
        """(coordinate, bound in kernel units, side +1 for a max / -1 for a min, restitution, name)."""
        out = []
        for name, b in self.model.bodies.items():
            jt = b.joint
            if jt.type == "fixed":
                continue
            j = self.cm.coordinates.index(name)
            s = self.model.angle_scale() if self.cm.is_angle[j] else 1.0
            for bound, side in ((jt.max, 1.0), (jt.min, -1.0)):
                if bound is not None:
                    out.append((j, bound * s, side, jt.restitution, f"bodies.{name}.joint.{'max' if side > 0 else 'min'}"))
        return out

    def run(self, times, rtol: float = RTOL, method: str = "DOP853") -> DynamicsResult:
        """Forward dynamics at the given times (s, increasing, from the initial state at times[0]).

        Joint stops are events: at a stop the coordinate's rate is reversed and
        scaled by the stop's restitution (an impulse through the linkage's
        reduced mass); once the rebound is slower than ``STICK`` (rad/s, or the
        model size per s) the coordinate rests on the stop, held by a Lagrange
        multiplier, until the multiplier would pull.

        times : (N,) s, finite and strictly increasing; one time gives the initial state.
        rtol : relative tolerance, RTOL_MIN (2.2e-14) <= rtol < 1.
        method : one of METHODS, or a scipy OdeSolver subclass.

        Raises ModelError for bad arguments and for independent coordinates that move
        no mass (see :meth:`check_mass`), SolveError where the integration stops.
        """
        from scipy.integrate import OdeSolver, solve_ivp

        times = _samples(times, "times")
        rtol = real_array(rtol, "rtol")
        if rtol.ndim != 0:
            raise ModelError("rtol", "must be one number")
        if not RTOL_MIN <= rtol < 1.0:
            raise ModelError("rtol", f"must be at least {RTOL_MIN:.2g} (100 x machine epsilon) and below 1, "
                             f"got {float(rtol):.3g}")
        rtol = float(rtol)
        if not (method in METHODS if isinstance(method, str)
                else isinstance(method, type) and issubclass(method, OdeSolver)):
            raise ModelError("method", f"unknown method {method!r} (expected one of {', '.join(METHODS)})")
        k, cm = self.k, self.cm
        z0, zd0 = self.initial()
        stops = self._stops()
        guess = [np.zeros(cm.n)]
        last = {}                                   # the equations at the last (t, y) evaluated
        seen = ([], [])                             # every configuration solved, for the output

        def eq_at(t, y):
            if last.get("t") == t and np.array_equal(last["y"], y):
                return last["eq"]
            eq = self.equations(t, y[:k], y[k:2 * k], guess[0])
            guess[0] = eq.q
            last.update(t=t, y=y.copy(), eq=eq)
            if self.compiled is None:
                seen[0].append(t)
                seen[1].append(eq.q)
            return eq

        y = np.concatenate([z0, zd0, [0.0, 0.0]])
        eq0 = self.equations(times[0], z0, zd0, guess[0])
        self.check_mass(eq0.Mr)
        q0 = eq0.q
        for j, bound, side, _, where in stops:
            if side * (q0[j] - bound) > 1e-12 * max(1.0, abs(bound)):
                raise ModelError(where, "the initial position is beyond this stop")
        if len(times) == 1:                         # nothing to integrate: the initial state
            return self._result([(times, y[:, None], None)], stops, ([], []))
        stick = STICK * np.where(cm.is_angle, 1.0, self.model.size())
        t, stuck, segments, impacts = times[0], None, [], 0
        trace = [None, None]                        # the last state the segment's integrand evaluated
        while True:
            todo = times[times > t] if segments else times[times >= t]
            failure, trace[:] = [], [None, None]
            rhs, q_of, multiplier = self._integrand(stuck, stops, eq_at, failure, trace)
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

            try:
                sol = solve_ivp(rhs, (t, times[-1]), y, t_eval=todo, method=method, rtol=rtol,
                                atol=rtol * ATOL, events=[e for _, e in events] or None)
            except SolveError as e:
                raise SolveError(f"forward dynamics stopped: {e}", e.constraint, e.at) from None
            if sol.status < 0:
                raise self._stalled(sol.message, trace, guess[0])
            segments.append((sol.t, np.reshape(sol.y, (len(y), -1)), stuck))
            if sol.status == 0:
                break
            hit = next(i for i, te in enumerate(sol.t_events) if len(te))
            which, t, y = events[hit][0], sol.t_events[hit][0], sol.y_events[hit][0].copy()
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
        return self._result(segments, stops, seen)

    def _stalled(self, message: str, trace, guess) -> SolveError:
        """The integrator's failure; where the last state it tried moves (almost) no mass
        (an unbounded acceleration, e.g. a massless crank driving a rocker at its
        extreme), that instead."""
        t, y = trace
        if t is not None:
            k = self.k
            try:
                Mr = self.equations(t, y[:k], y[k:2 * k], guess).Mr
            except SolveError:
                Mr = None
            what = None if Mr is None else self._massless(Mr, 1e-6)
            if what:
                at = ", ".join(f"{d} = {v:.6g}" for d, v in zip(self.cm.driver_names, y[:k] / self.cm.driver_scale))
                return SolveError(f"forward dynamics stopped at t = {t:.6g} s ({at}): {what} there, so its "
                                  "acceleration is unbounded; give the bodies it moves a 'mass'", at=float(t))
        return SolveError(f"forward dynamics stopped: {message}")

    def _beyond(self, e: SolveError, t: float, failure: list) -> np.ndarray:
        """NaN rates for a trial state the linkage cannot take; once the integrator has
        closed in on the dead centre (a good state within 1e-9 s), the error itself."""
        failure[:1] = [e]
        if len(failure) > 1:
            t_ok, y_ok = failure[1]
            if abs(t - t_ok) < 1e-9:
                at = ", ".join(f"{d} = {v:.6g}" for d, v in zip(self.cm.driver_names, y_ok[:self.k] / self.cm.driver_scale))
                raise type(e)(f"the linkage reaches a dead centre or singular position of rod {e.constraint} at "
                              f"t = {t_ok:.9g} s ({at})", e.constraint, float(t_ok))
        return np.full(2 * self.k + 2, np.nan)

    @staticmethod
    def _accelerations(eq: ReducedEquations, held: int | None):
        """zdd and, with coordinate `held` resting on a stop, the stop's force along it
        (a Lagrange multiplier: Mr zdd = Fr + B_j^T lambda with B_j zdd + b_j = 0)."""
        if held is None:
            return solve_linear(eq.Mr, eq.Fr, "the reduced mass matrix"), 0.0
        k, Bj = len(eq.Fr), eq.B[held]
        K = np.block([[eq.Mr, Bj[:, None]], [Bj[None, :], np.zeros((1, 1))]])
        x = solve_linear(K, np.concatenate([eq.Fr, [-eq.b[held]]]), "the reduced mass matrix with a stop held")
        return x[:k], -x[k]

    def _integrand(self, stuck, stops, eq_at, failure, last):
        """rhs(t, y), q_of(t, y) and multiplier(t, y) for one segment of the integration:
        the compiled route in one call per evaluation, else the general equations.  A
        state the linkage cannot take (beyond a dead centre) gives NaN rates, so that
        the integrator rejects the step; failure keeps the error and the last good (t, y),
        and last [t, y] the last state evaluated."""
        c, k = self.compiled, self.k
        held = None if stuck is None else stops[stuck][0]
        if c is None:
            def rhs(t, y):
                try:
                    eq = eq_at(t, y)
                except SolveError as e:     # a trial state beyond a dead centre: the step is rejected
                    return self._beyond(e, t, failure)
                failure[1:] = [(t, y)]
                last[0], last[1] = t, y
                zdd, _ = self._accelerations(eq, held)
                return np.concatenate([y[k:2 * k], zdd, [eq.power_dissipated, eq.power_applied]])

            return rhs, lambda t, y: eq_at(t, y).q, lambda t, y: self._accelerations(eq_at(t, y), held)[1]
        laws = any(f is not None for f in self.forces)
        zero = np.zeros(k)

        def rhs(t, y):
            yd = c.derivative(y, self.force_laws(t) if laws else zero, -1 if held is None else held)
            if c.status >= 0:               # a trial state beyond a dead centre: the step is rejected
                return self._beyond(self._dead_centre(c.status, y[:k]), t, failure)
            if failure:
                failure[1:] = [(t, y)]
            last[0], last[1] = t, y
            return yd

        def at(t, y):
            if not (t == last[0] and (y is last[1] or np.array_equal(y, last[1]))):
                rhs(t, y)
            return c

        return rhs, lambda t, y: at(t, y).q, lambda t, y: at(t, y).multiplier

    def _result(self, segments, stops, seen) -> DynamicsResult:
        """Kinematics, loads and energies at the output samples of the segments;
        seen: (times, configurations) the integration solved (general route), so
        that sparse output samples start from the branch the integration followed."""
        from .closedform import solve

        k, cm = self.k, self.cm
        T = np.concatenate([s[0] for s in segments])
        Y = np.concatenate([s[1] for s in segments], axis=1)
        N = len(T)
        Z, Zd, Zdd = Y[:k].T.copy(), Y[k:2 * k].T.copy(), np.zeros((N, k))
        Q, Qd, Qdd = np.zeros((N, cm.n)), np.zeros((N, cm.n)), np.zeros((N, cm.n))
        kinetic, potential = np.zeros(N), np.zeros(N)
        guess, i = np.zeros(cm.n), 0
        seen_t = np.asarray(seen[0])
        c = self.compiled
        for t_seg, _, stuck in segments:
            held = None if stuck is None else stops[stuck][0]
            for t in t_seg:
                if c is not None:           # one compiled call a sample; the kinematics follow in one batch
                    yd = c.derivative(Y[:, i], self.force_laws(t), -1 if held is None else held)
                    if c.status >= 0:
                        raise self._dead_centre(c.status, Z[i])
                    Zdd[i] = yd[k:2 * k]
                    kinetic[i], potential[i] = c.energies[:2]
                    Q[i] = c.q                  # the start of the batch below (whole turns)
                    i += 1
                    continue
                if len(seen_t):
                    guess = seen[1][int(np.argmin(np.abs(seen_t - t)))]
                eq = self.equations(t, Z[i], Zd[i], guess)
                Zdd[i] = self._accelerations(eq, held)[0]
                guess = Q[i] = eq.q
                Qd[i], Qdd[i] = eq.B @ Zd[i], eq.B @ Zdd[i] + eq.b
                kinetic[i], potential[i] = self.energies(Q[i], Qd[i])
                i += 1
        if c is not None:
            Q, Qd, Qdd, X, V, A, *_ = solve(self.kin.program, cm, Z, Zd, Zdd, Q[0])
        else:
            fr = cm.frames(Q)
            X = cm.positions(Q, fr)
            Vb, Ab = cm.twists(fr[2], Qd, Qdd)
            V, A = cm.point_motion(X, Vb, Ab)
        L = _rod_terms(cm, Z, Zd, Zdd)[0]
        res = np.max(np.abs(cm.residual(Q, L, Z)[:, [r for r in range(cm.m) if cm.rows[r].kind != "driver"]]),
                     axis=1, initial=0.0)
        conv = np.where(cm.is_angle, 1.0 / self.model.angle_scale(), 1.0)
        kres = KinematicsResult("time", T, cm.coordinates, cm.is_angle, Q * conv, Qd * conv, Qdd * conv,
                                cm.point_names, X, V, A, res, self.model.units.model_dump())
        return DynamicsResult(kres, kinetic, potential, Y[-2], Y[-1], lambda: _loads(self, kres, Z / cm.driver_scale))

    def modes(self, at=None, h: float = 1e-6, lock=()):
        """Natural frequencies and mode shapes about z = at: see :func:`aerolink.modes.modes`."""
        from .modes import modes

        return modes(self, at, h, lock)


def _loads(dyn: Dynamics, res: KinematicsResult, values) -> LoadsResult:
    """Efforts, rod forces and reactions along a motion, inertia and gravity included
    (d'Alembert), with the drivers at values (N, k), model units.  The efforts are
    what each driver applies, force law or not (in a forward run: its force law,
    or zero where it has none)."""
    from .statics import _equilibrium

    kin, cm, model = dyn.kin, dyn.cm, dyn.model
    to_k = np.where(cm.is_angle, model.angle_scale(), 1.0)
    Q, Qd, Qdd = res.q * to_k, res.qd * to_k, res.qdd * to_k
    conf = configuration(cm, Q, Qd)
    check_route(model, "inverse")
    wrenches, deflection, moments = applied_wrenches(kin, res.q, conf.S, {d: values[:, k] for k, d in
                                                                          enumerate(cm.driver_names)})
    _, bodies = dyn._com_terms(Q, Qd, Qdd)
    for b, m, x, v, a, w, al, Ig in bodies:        # d'Alembert: minus mass times acceleration
        T = -dyn.unit * (np.einsum("Nij,Nj->Ni", Ig, al) + np.cross(w, np.einsum("Nij,Nj->Ni", Ig, w)))
        wrenches.append(Wrench(b, x, -dyn.unit * m * a, T))
    elements, _ = element_wrenches(model, cm, conf)
    wrenches += gravity_wrenches(model, dyn.bodies, conf) + elements
    # the efforts are what the drivers apply: a forward run's force laws come out as efforts
    effort, force, reaction, _ = _equilibrium(kin, conf, wrenches)
    return LoadsResult(res, deflection, moments, effort, force, reaction, model.units.model_dump(),
                       element_force=spring_tensions(model, cm, conf))


def inverse(model, times) -> LoadsResult:
    """Inverse dynamics along the drivers' motion at times (N,) s, finite and strictly
    increasing: a LoadsResult whose efforts include inertia and gravity (see the module
    docstring).  A model without mass is allowed: its motion is prescribed, so the
    efforts are the quasi-static ones (those of :func:`aerolink.statics.loads`)."""
    times = _samples(times, "times")
    dyn = Dynamics(model)
    if dyn.free:
        raise ModelError("drivers", "inverse dynamics needs every freedom driven; the drivers leave "
                         f"{', '.join(dyn.free)} free")
    res = dyn.kin.simulate(times)
    values = dyn.kin._time.sched(res.values)[0] / dyn.cm.driver_scale
    return _loads(dyn, res, values)
