"""Dynamics in the MBS-min coordinates: the reduced equations of motion and inverse dynamics
(forward dynamics: :mod:`aerolink.forward`; natural frequencies: :mod:`aerolink.modes`).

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
  Joint friction (:mod:`aerolink.friction`) joins them, from the reactions
  without it and resisting the motion, and the statics is solved again with it.
- The reduced equations: with the drivers released (a driver with a ``force``
  law applies it), their coordinates (or rod extensions) are the independent
  coordinates z.  The kinematics solves every other coordinate from z, so
  ``q = q(z)``, ``qd = B zd``, ``qdd = B zdd + b``, and
  ``(B^T M B) zdd = B^T (Q - h - M b)``.  Where the closed-form kernel solves
  the linkage, :mod:`aerolink.reduced` evaluates these equations in one
  compiled call (the "compiled" route); otherwise the joint-space terms below
  are reduced with B from the kinematics ("general").  Joint friction (the
  regularised Coulomb law of :mod:`aerolink.friction`, with the reactions at the
  accelerations it gives: a fixed point) is in Q on the general route only: a
  model with friction takes it whatever the route asked.  Coordinates that
  neither the constraints nor the drivers fix (a loop opened by a bushing or
  spring) join z.  Redundant equations are set aside as in the kinematics.
- Natural frequencies (refused with joint friction, which has no linear
  stiffness): ``det(K - w^2 M) = 0`` in the independent coordinates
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

from typing import NamedTuple

import numpy as np

from .elements import (Wrench, check_route, configuration, element_potential, element_wrenches, gravity_potential,
                       gravity_vector, gravity_wrenches, inertia_unit, joint, mass_properties, pair, spring_tensions)
from .errors import ModelError, SolveError, ToggleError
# forward dynamics lives in aerolink.forward; its names stay importable from here
from .forward import ATOL, MAX_IMPACTS, METHODS, RTOL, RTOL_MIN, STICK, DynamicsResult, forward  # noqa: F401
from .kinematics import Kinematics, KinematicsResult, _samples
from .structure import free_coordinates
from .statics import LoadsResult, applied_wrenches, generalized_forces

FRICTION_RTOL = 1e-12
"""The joint friction forces of the reduced equations are iterated (the reactions at the
accelerations they give) until they change by at most FRICTION_RTOL of the largest."""
FRICTION_PASSES = 100
"""At most this many passes of that iteration; no fixed point by then is a SolveError."""
MASS_RTOL = 1e-12
"""A reduced mass matrix is singular where an eigenvalue is at most MASS_RTOL times the
largest, or times the bodies' sum of m size^2 + trace I (length coordinates scaled by
the model's size, so that every entry is a mass x length^2): that combination of the
independent coordinates moves no mass."""


class ReducedEquations(NamedTuple):
    """The reduced equations Mr zdd = Fr at one state, and what goes with them:
    q (n,), B (n, k) = dq/dz, b (n,) = qdd at zdd = 0, the power dissipated (dampers and
    joint friction) and the power of the applied non-conservative forces (hinge moments,
    loads, force laws)."""

    Mr: np.ndarray
    Fr: np.ndarray
    q: np.ndarray
    B: np.ndarray
    b: np.ndarray
    power_dissipated: float
    power_applied: float


class Dynamics:
    """A model compiled for dynamics (see the module docstring)."""

    def __init__(self, model, route: str = "auto", at=None, *, compliant: bool = True):
        """route: "auto" (compiled where the closed form solves the linkage and no joint
        has friction) or "general"; at: coordinates (kernel units) at which to analyse the
        structure and pick the free coordinates, in place of the design position (forward
        dynamics picks them again so; the general route and Newton then);
        compliant: rods with an axial rigidity as EA/L springs (aerolink.members),
        else rigid."""
        from .reduced import Compiled

        if route not in ("auto", "general"):
            raise ModelError("route", f"unknown route {route!r} (expected 'auto' or 'general')")
        from .friction import dynamics_joints, refuse_closure_friction
        from .members import compliant as make_compliant

        if compliant:
            model = make_compliant(model)       # a rod with an axial rigidity is a spring here
        given = set(model.drivers)
        model, self.free = free_coordinates(model, at)
        self.free_drivers = tuple(d for d in model.drivers if d not in given)
        self.model = model
        self.at = at
        self.kin = kin = Kinematics(model) if at is None else Kinematics(model, "newton", at)
        if at is not None:
            route = "general"
        cm = self.cm = kin.cm
        self.unit = inertia_unit(model)
        self.bodies = mass_properties(model, cm)
        self.gravity = gravity_vector(model)
        self.forces = [model.drivers[d].force.scalar() if model.drivers[d].force is not None else None
                       for d in cm.driver_names]
        self.k = len(cm.driver_names)
        refuse_closure_friction(model, "dynamics (forward, inverse, modes)")
        self.friction = dynamics_joints(model, cm)      # the compiled kernel has no friction: general route
        self.compiled = Compiled.build(self) if route == "auto" and not self.friction else None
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

    def friction_forces(self, conf, reaction=None) -> np.ndarray:
        """(N, nf) the regularised Coulomb force of each joint with friction (self.friction) on its
        coordinate (:func:`aerolink.friction.law`) at a Configuration of N samples, with the
        joints' reactions `reaction` ({body: (N, 6)}, needed where mu > 0), model units."""
        from .friction import joint_friction, law

        N = conf.q.shape[0]
        out = np.zeros((N, len(self.friction)))
        for i, fj in enumerate(self.friction):
            R = reaction[fj.body] if fj.mu > 0 else np.zeros((N, 3))
            out[:, i] = law(joint_friction(self.model, fj.body, R), conf.qd[:, fj.coordinate], fj.slip)
        return out

    def friction_wrenches(self, conf, reaction=None) -> list:
        """The joint friction forces (friction_forces) as Wrenches on the bodies and their parents."""
        f = self.friction_forces(conf, reaction)
        return [w for i, fj in enumerate(self.friction) for w in joint(self.cm, conf, fj.coordinate, f[:, i])]

    def _friction(self, q, qd, z, B, b, Mr, Fr):
        """Generalized joint-friction forces (n,) at one state whose reduced equations without
        friction are Mr zdd = Fr, and the power they take (>= 0).  Where a mu needs the
        reactions, they are those at the accelerations of the motion, friction included: a
        fixed point, to FRICTION_RTOL (see :mod:`aerolink.friction`).  At a given state the
        reactions are affine in zdd (the inertia wrenches are), so one statics of k + 1
        samples (zdd = 0 and each unit zdd) gives them for any zdd, and the iteration is on
        k-vectors alone."""
        from .statics import _equilibrium

        cm, k = self.cm, self.k

        def forces(conf, reaction):
            Qf = np.zeros(cm.n)
            for fj, f in zip(self.friction, self.friction_forces(conf, reaction)[0]):
                Qf[fj.coordinate] += f      # a torque pair on the joint: its own coordinate alone
            return Qf

        one = configuration(cm, q[None], qd[None])
        if not any(fj.mu > 0 for fj in self.friction):
            Qf = forces(one, None)
            return Qf, -float(Qf @ qd)
        N = k + 1
        conf = configuration(cm, np.repeat(q[None], N, 0), np.repeat(qd[None], N, 0))
        values = {d: np.full(N, z[i] / cm.driver_scale[i]) for i, d in enumerate(cm.driver_names)}
        passive, _, _ = _applied_and_passive(self, conf, values)
        Qdd = b + np.vstack([np.zeros(k), np.eye(k)]) @ B.T           # (N, n): zdd = 0, e_1, ..., e_k
        R = _equilibrium(self.kin, conf, passive + _inertia(self, conf, Qdd))[2]
        base = {fj.body: R[fj.body][0] for fj in self.friction if fj.mu > 0}
        slope = {body: R[body][1:] - r0 for body, r0 in base.items()}     # (k, 6) per unit zdd
        # least squares: a coordinate that moves no mass is refused by check_mass on these equations
        zdd = np.linalg.lstsq(Mr, Fr, rcond=None)[0]
        Qf = np.zeros(cm.n)
        for _ in range(FRICTION_PASSES):
            new = forces(one, {body: (r0 + zdd @ slope[body])[None] for body, r0 in base.items()})
            zdd = np.linalg.lstsq(Mr, Fr + B.T @ new, rcond=None)[0]
            if np.abs(new - Qf).max() <= FRICTION_RTOL * np.abs(new).max():
                return new, -float(new @ qd)
            Qf = new
        at = ", ".join(f"{d} = {v:.6g}" for d, v in zip(cm.driver_names, z / cm.driver_scale))
        raise SolveError(f"the joint friction's reactions find no fixed point in {FRICTION_PASSES} passes "
                         f"at {at} (mu pin_radius too large for the linkage's levers: it may lock)")

    def potential(self, q) -> float:
        """Gravity and spring energy (force x length): gravity measured from the design
        position, springs from their free length (or neutral, outside the free play)."""
        conf = configuration(self.cm, q[None])
        return float(gravity_potential(self.model, self.bodies, conf)[0] + element_potential(self.model, self.cm, conf)[0])

    # ---- the reduced equations ----------------------------------------------------------
    def reduced(self, t, z, zd, q_guess) -> ReducedEquations:
        """The reduced equations Mr zdd = Fr at (t, z, zd), general route (any linkage; joint
        friction included)."""
        q, qd, B, b = self.state(z, zd, q_guess)
        M, h = self.mass_matrix(q, qd)
        Qa, p_diss, p_app = self.applied(t, q, qd, z)
        Mr = B.T @ M @ B
        Fr = B.T @ (Qa - h - M @ b)
        if self.friction and np.any(qd[[fj.coordinate for fj in self.friction]]):     # (at rest: none)
            Qf, p_f = self._friction(q, qd, z, B, b, Mr, Fr)
            Fr, p_diss = Fr + B.T @ Qf, p_diss + p_f
        return ReducedEquations(Mr, Fr, q, B, b, p_diss, p_app)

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
        from .closedform import block_name

        name = block_name(self.kin.program, self.cm, op)
        what = f"rod {name}" if name in self.cm.rod_names else name
        at = ", ".join(f"{d} = {v:.6g}" for d, v in zip(self.cm.driver_names, np.asarray(z) / self.cm.driver_scale))
        return ToggleError(f"the linkage reaches a dead centre or singular position of {what} (tried {at})", name)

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

    def run(self, times, rtol: float = RTOL, method: str | None = None) -> DynamicsResult:
        """Forward dynamics at the given times (s): see :func:`aerolink.forward.forward`."""
        return forward(self, times, rtol, method)

    def modes(self, at=None, h: float = 1e-6, lock=()):
        """Natural frequencies and mode shapes about z = at: see :func:`aerolink.modes.modes`."""
        from .cables import refuse_pulley_friction
        from .friction import refuse_in_modes
        from .modes import modes

        refuse_in_modes(self.model)
        refuse_pulley_friction(self.model, "modes")
        return modes(self, at, h, lock)


def _applied_and_passive(dyn: Dynamics, conf, values: dict):
    """The wrenches on the bodies at a Configuration of N samples (kernel units): hinge moments
    and loads (the drivers at `values`, {driver: (N,)} model units), gravity and the force
    elements (dampers at the configuration's rates); and the surfaces' deflections and hinge
    moments {surface: (N,)}."""
    kin, cm, model = dyn.kin, dyn.cm, dyn.model
    conv = np.where(cm.is_angle, 1.0 / model.angle_scale(), 1.0)
    wrenches, deflection, moments = applied_wrenches(kin, conf.q * conv, conf.S, values)
    elements, _ = element_wrenches(model, cm, conf)
    return wrenches + gravity_wrenches(model, dyn.bodies, conf) + elements, deflection, moments


def _inertia(dyn: Dynamics, conf, Qdd) -> list:
    """d'Alembert's inertia wrenches (minus mass times acceleration) of the bodies at a
    Configuration of N samples moving with accelerations Qdd (N, n), kernel units."""
    out = []
    for b, m, x, v, a, w, al, Ig in dyn._com_terms(conf.q, conf.qd, Qdd)[1]:
        T = -dyn.unit * (np.einsum("Nij,Nj->Ni", Ig, al) + np.cross(w, np.einsum("Nij,Nj->Ni", Ig, w)))
        out.append(Wrench(b, x, -dyn.unit * m * a, T))
    return out


def _loads(dyn: Dynamics, res: KinematicsResult, values, stops=None) -> LoadsResult:
    """Efforts, rod forces and reactions along a motion, inertia and gravity included
    (d'Alembert), with the drivers at values (N, k), model units.  The efforts are
    what each driver applies, force law or not (in a forward run: its force law,
    or zero where it has none).  stops: (held (N,), force (N,)) of a forward run, the
    coordinate a stop holds at each sample (-1: none) and the stop's generalized force
    along it (a torque or force on the joint, between its body and the parent)."""
    from .statics import solve_with_cables

    kin, cm, model = dyn.kin, dyn.cm, dyn.model
    to_k = np.where(cm.is_angle, model.angle_scale(), 1.0)
    Q, Qd, Qdd = res.q * to_k, res.qd * to_k, res.qdd * to_k
    conf = configuration(cm, Q, Qd)
    check_route(model, "inverse")
    wrenches, deflection, moments = _applied_and_passive(dyn, conf, {d: values[:, k] for k, d in
                                                                    enumerate(cm.driver_names)})
    wrenches += _inertia(dyn, conf, Qdd)
    if stops is not None:
        held, force = stops
        for j in np.unique(held[held >= 0]):
            wrenches += joint(cm, conf, int(j), np.where(held == j, force, 0.0))
    # the efforts are what the drivers apply: a forward run's force laws come out as efforts
    effort, force, reaction, _, cables = solve_with_cables(kin, res, conf, wrenches)
    if dyn.friction:                # joint friction from the frictionless reactions, then with it
        wrenches += dyn.friction_wrenches(conf, reaction)
        effort, force, reaction, _, cables = solve_with_cables(kin, res, conf, wrenches)
    if cables is not None and any(p.friction for p in model.pulleys.values()):
        _add_pulley_friction(dyn, res, cables, effort)
    from .sizing import sized_rods

    return LoadsResult(res, deflection, moments, effort, force, reaction, model.units.model_dump(),
                       element_force=spring_tensions(model, cm, conf), sections=sized_rods(model), cables=cables)


def _add_pulley_friction(dyn: Dynamics, res, cables, effort) -> None:
    """Add the pulleys' capstan friction to the effort of the one moving driver, with the sign of
    its motion (its power, the loss along each cable times the cable's speed, over the driver's
    rate); a ModelError where several drivers, or a rod driver, move."""
    cm, model = dyn.cm, dyn.model
    to_k = np.where(cm.is_angle, model.angle_scale(), 1.0)
    rates = {}
    for k, d in enumerate(cm.driver_names):
        j = cm.driver_coord[k]
        if j < 0:
            raise ModelError(f"drivers.{d}", "the pulleys' friction in inverse dynamics is taken with coordinate "
                             "drivers only")
        rates[d] = res.qd[:, j] * to_k[j]
    moving = [d for d, v in rates.items() if np.any(v != 0.0)]
    if len(moving) > 1:
        raise ModelError("drivers", "the pulleys' friction in inverse dynamics is taken with one moving driver "
                         f"(here {', '.join(moving)} move): set their friction to 0")
    for d in moving:
        v = rates[d]
        power = cables.effort_share(1.0)               # sum of loss x |cable speed| (per s)
        with np.errstate(divide="ignore", invalid="ignore"):
            effort[d] = effort[d] + np.where(v != 0.0, np.sign(v) * power / np.abs(np.where(v != 0.0, v, 1.0)), 0.0)


def inverse(model, times) -> LoadsResult:
    """Inverse dynamics along the drivers' motion at times (N,) s, finite and strictly
    increasing: a LoadsResult whose efforts include inertia and gravity (see the module
    docstring).  A model without mass is allowed: its motion is prescribed, so the
    efforts are the quasi-static ones (those of :func:`aerolink.statics.loads`)."""
    times = _samples(times, "times")
    dyn = Dynamics(model, compliant=False)     # prescribed motion: the rods rigid (forces to first order)
    if dyn.free:
        raise ModelError("drivers", "inverse dynamics needs every freedom driven; the drivers leave "
                         f"{', '.join(dyn.free)} free")
    res = dyn.kin.simulate(times)
    values = dyn.kin._time.sched(res.values)[0] / dyn.cm.driver_scale
    return _loads(dyn, res, values)
