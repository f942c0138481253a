"""Joint friction: the friction share of a driver's effort in statics (and breakout), and
the regularised Coulomb law (stick-slip) of dynamics.

A joint's ``friction`` (:class:`aerolink.joints.Friction`) resists its motion with a
torque T = mu r |R| + preload about a revolute's axis (a force mu |R_n| + preload
along a slider, R_n the reaction across it), R the joint's reaction force.

Statics.  Moving the input u by du turns joint j by (dq_j/du) du, so by virtual
work the friction adds

    F(u) = sum over joints of T_j |dq_j / du|

to the effort the driver needs (a revolute or spherical closure with friction adds
T |omega_rel . a| or T |omega_rel| per unit input, omega_rel its bodies' relative
angular velocity, R the closure's force: :func:`closure_friction_effort`), whichever
way it moves: the effort band is
effort -/+ F, and the breakout (the effort that starts the motion from rest) is
effort + F one way and effort - F the other.  The reactions are those of the
frictionless linkage (the usual first-order estimate: friction changes the
reactions it is computed from by a fraction mu r of them).

Dynamics (:class:`aerolink.dynamics.Dynamics`, general route: forward and
inverse dynamics).  Each joint with friction applies, on its coordinate (on the
body, reversed on its parent),

    f_j = -T_j tanh(qd_j / v_s),

Coulomb's law regularised over the slip velocity v_s = SLIP = 1e-4 rad/s for a
revolute, 1e-4 model size per s for a slider (the band of
:data:`aerolink.forward.STICK`):

- Sliding: above a few v_s, f_j is -T_j sign(qd_j) to within
  2 exp(-2 |qd_j| / v_s) of T_j.  Sticking: a body held by a load below T_j
  comes to rest inside the band and then creeps at v_s atanh(|load| / T_j)
  (0.55 v_s at half the capacity), the regularisation's only error at rest.
- Energy: the power it takes, T_j tanh(qd_j / v_s) qd_j >= 0, is in the run's
  dissipated energy.
- Stiffness: its slope T_j / v_s against the inertia makes the equations stiff,
  so forward dynamics integrates a model with friction by an implicit method
  (LSODA by default; an explicit one is refused in one line).
- The reaction: T_j is taken at the current state with R the joint's reaction
  at the accelerations of the motion, friction included: a fixed point, from
  the reactions at the frictionless accelerations, iterated until the friction
  forces change by at most :data:`aerolink.dynamics.FRICTION_RTOL` (1e-12) of
  the largest (none: a SolveError, a linkage that friction may lock).  R is
  that of the d'Alembert statics at those accelerations without the friction
  torques, which the drivers of the independent coordinates take up instead: a
  coordinate driver's torque changes no reaction force, so R is exact there
  (and the loads of a forward run give its force laws back as efforts); a rod
  driver (an actuator) takes them as an axial force, a first-order error in R.
  The stops' holding forces are not in R.  With mu = 0 no reaction is needed.
- Inverse dynamics adds f_j at the prescribed motion to the loads, R the
  reaction along it (the motion is given: no iteration), so the efforts include
  the friction with the sign of the motion.
- A closure's friction is refused by the dynamics (forward, inverse, modes) in one line.
- Modes refuse friction: it has no linear stiffness (about a position at rest
  its law is a damping T_j / v_s, which undamped frequencies leave out).
- The compiled route does not evaluate friction: a model with friction takes
  the general route whatever the route asked.

Units: kernel units of the coordinates (rad, model length), the model's force and
length; the friction torque in force x length (force for a slider).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .errors import ModelError
from .joints import kind as joint_kind

SLIP = 1e-4
"""Slip velocity v_s of the regularised Coulomb law f = -T tanh(qd / v_s): rad/s for a
revolute, model size (:meth:`aerolink.model.Model.size`) per s for a slider."""


def joints_with_friction(model) -> list[str]:
    """The bodies whose tree joint has friction, in body order."""
    return [b for b in model.body_order() if getattr(model.bodies[b].joint, "friction", None) is not None]


def _check_slider(model, b) -> None:
    jt = model.bodies[b].joint
    if joint_kind(jt).friction_law != "pin" and jt.parent != model.ground:
        raise ModelError(f"bodies.{b}.joint.friction", "friction of a slider on a moving parent is not "
                         "taken yet (only on the ground)")


def joint_friction(model, b: str, reaction) -> np.ndarray:
    """(N,) the friction torque T = mu r |R| + preload (a slider's force mu |R_n| + preload) of
    body `b`'s joint, with R its reaction force `reaction` (N, 3+) applied by the parent, global."""
    _check_slider(model, b)
    jt = model.bodies[b].joint
    f = jt.friction
    F = np.asarray(reaction, dtype=float)[:, :3]
    if joint_kind(jt).friction_law == "pin":
        return f.mu * f.pin_radius * np.linalg.norm(F, axis=1) + f.preload
    a = np.asarray(jt.axis, dtype=float) / np.linalg.norm(jt.axis)
    return f.mu * np.linalg.norm(F - np.outer(F @ a, a), axis=1) + f.preload


def friction_effort(model, res, reaction: dict, driver: str) -> np.ndarray:
    """(N,) the friction share F of `driver`'s effort along `res` (a sweep of `driver`, model
    units, its qd the derivatives by the driver's value) with the joints' reaction forces
    `reaction` ({body: (N, 6) fx..mz applied by the parent, global}, as `loads` gives)."""
    out = np.zeros(len(res.values))
    per_u = 1.0 / model.driver_scale(driver)          # model units of the driver per kernel unit
    k = model.angle_scale()
    for b in joints_with_friction(model):
        rate = np.abs(res.qd[:, res.coordinates.index(b)]) * per_u
        T = joint_friction(model, b, reaction[b])
        out += T * rate * (k if joint_kind(model.bodies[b].joint).angle[0] else 1.0)
    return out


def closures_with_friction(model) -> list[str]:
    """The closures (revolute, spherical) with friction, in file order."""
    return [n for n, c in model.constraints.items() if getattr(c, "friction", None) is not None]


def closure_friction_effort(model, cm, conf, res, forces: dict, driver: str) -> np.ndarray:
    """(N,) the friction share of `driver`'s effort from the closures with friction along the
    sweep `res` at Configuration `conf`: T |relative rate| by virtual work, T = mu r |R| +
    preload with R the closure's force (`forces`, {closure: (N, 3)} as the statics gives), the
    relative rate the bodies' relative angular velocity per unit input (a revolute closure's:
    about its axis, turned with its first point's body; a spherical's: its magnitude)."""
    from .elements import configuration

    to_k = np.where(cm.is_angle, model.angle_scale(), 1.0)
    V = configuration(cm, conf.q, res.qd * to_k).V          # per model unit of the input
    index = {b: i for i, b in enumerate(cm.body_names)} | {model.ground: -1}
    out = np.zeros(conf.q.shape[0])
    for name in closures_with_friction(model):
        c = model.constraints[name]
        f = c.friction
        i, j = (index[model.points[p].body] for p in c.between)
        w = V[:, i, :3] - V[:, j, :3]
        if c.type == "revolute":
            a = np.asarray(c.axis, dtype=float) / np.linalg.norm(c.axis)
            rate = np.abs(np.einsum("Nij,j,Ni->N", conf.R[:, i], a, w))
        else:
            rate = np.linalg.norm(w, axis=1)
        T = f.mu * f.pin_radius * np.linalg.norm(forces[name], axis=1) + f.preload
        out += T * rate / model.driver_scale(driver)
    return out


def refuse_closure_friction(model, analysis: str) -> None:
    """A ModelError at the first closure with friction: `analysis` does not take it."""
    for name in closures_with_friction(model):
        raise ModelError(f"constraints.{name}.friction", f"{analysis} does not take a closure's friction (loads "
                         "does: the effort band); remove it for this analysis")


class Joint(NamedTuple):
    """One joint with friction, for the dynamics: its body, coordinate index (kernel), mu (T
    needs the reaction where mu > 0) and slip velocity v_s (kernel units per s)."""

    body: str
    coordinate: int
    mu: float
    slip: float


def dynamics_joints(model, cm) -> tuple:
    """The joints with friction of a model compiled as `cm` (aerolink.compiled.CompiledModel), as Joint."""
    out = []
    for b in joints_with_friction(model):
        _check_slider(model, b)
        f = model.bodies[b].joint.friction
        slip = SLIP if joint_kind(model.bodies[b].joint).angle[0] else SLIP * model.size()
        out.append(Joint(b, cm.coordinates.index(b), f.mu, slip))
    return tuple(out)


def law(T, qd, slip: float) -> np.ndarray:
    """The regularised Coulomb force -T tanh(qd / slip) on a coordinate: T (...,) the friction
    torque (or force), qd (...,) the coordinate's rate, slip its v_s, kernel units."""
    return -np.asarray(T, dtype=float) * np.tanh(np.asarray(qd, dtype=float) / slip)


def refuse_in_modes(model) -> None:
    """Modes do not take joint friction: a ModelError naming the first joint that has it."""
    bodies = joints_with_friction(model)
    if bodies:
        raise ModelError(f"bodies.{bodies[0]}.joint.friction", "modes do not take joint friction: it has no "
                         "linear stiffness (remove it for the natural frequencies)")
