"""Statics along a sweep: driver efforts, rod forces and joint reactions.

At each configuration of a sweep, the applied loads (hinge moments of the
surfaces, the model's `loads`, gravity at each body's centre of mass and the
force elements at rest: springs with their preload, torsion springs with
their free play, bushings; see :mod:`aerolink.elements`) give generalized
forces ``Qa`` in the joint coordinates; equilibrium with the constraints is
``Qa + Phi_q^T mu = 0`` (Lagrange multipliers ``mu``, one per kept equation:
closures, actuators, drivers).  A spring or bushing that stands in for a rod
(a coordinate no driver fixes) is refused: statics positions the linkage by
its drivers alone.  From the multipliers:

- a coordinate driver's effort: the torque (revolute) or force (prismatic) it
  applies to its coordinate, positive in the direction of increasing value;
- a rod's axial force, tension positive; an actuator's effort is its axial
  force, pushing (extending) positive; a spring's force, tension positive;
- every tree joint's reaction: the force and moment (about the joint origin)
  the parent applies to the body, global frame, from the equilibrium of the
  body and everything that hangs on it;
- for every rod with a ``section``, its axial stress and its margin of safety
  against yield and Euler buckling (:mod:`aerolink.sizing`), columns
  ``stress:<rod>`` and ``margin:<rod>`` after all the others.

Conventions (docs/references.md): deflection ``delta`` is the
surface's rotation on its hinge, trailing edge down positive (against the
model's ``up``); a positive hinge moment pushes the trailing edge down.
Units: forces in ``units.force``, moments in force x model length.
Redundant equations (set aside by the solver) carry no force here: a
statically indeterminate linkage needs compliance to share its loads.

Every configuration is solved from what it carries (its coordinates, body frames,
joint axes and point positions: :func:`rest_configuration`), never from the model's
design geometry alone, so that one vectorized solve takes the rows of many variants
of a model at once (:func:`variant_loads`, a design study's samples x travel values,
each on its own points and axes); :func:`loads` is the same route with one variant,
the model itself.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .elements import (
    Configuration,
    Wrench,
    check_route,
    configuration,
    element_wrenches,
    gravity_wrenches,
    joint,
    mass_properties,
    spring_tensions,
)
from .errors import ModelError, SolveError
from ._schema import real_array
from .joints import kind as joint_kind
from .kinematics import Kinematics, KinematicsResult, unique_columns
from .sizing import margin, rod_lengths, sized_rods, stress
from .tables import ColumnTable
from .units import FORCE_UNITS


def _force_columns(force: dict, reaction: dict, element_force: dict) -> list:
    """``force:<rod>``, ``force:<spring>`` and ``reaction:<body>.fx ... .mz`` columns as
    (name, owner, array)."""
    cols = [(f"force:{k}", f"rod {k}", v) for k, v in force.items()]
    cols += [(f"force:{k}", f"element {k}", v) for k, v in element_force.items()]
    for body, w in reaction.items():
        for i, c in enumerate(("fx", "fy", "fz", "mx", "my", "mz")):
            cols.append((f"reaction:{body}.{c}", f"body {body}", w[:, i]))
    return cols


def _sizing_columns(result) -> list:
    """``stress:<rod>`` then ``margin:<rod>`` columns of a result's rods with a section,
    as (name, owner, array)."""
    st, ms = result.stress, result.margin
    return ([(f"stress:{k}", f"rod {k}", v) for k, v in st.items()]
            + [(f"margin:{k}", f"rod {k}", v) for k, v in ms.items()])


def _cable_columns(result) -> list:
    if result.cables is None:
        return []
    from .cables import cable_columns

    return cable_columns(result.cables)


class _Sized:
    """Stress and margins of the rods with a section, from ``force`` and the sweep's
    rod lengths (mixin of the results that carry ``kinematics``, ``force``, ``sections``)."""

    @property
    def stress(self) -> dict:
        """{rod: (N,)} axial stress, force / model length^2, tension positive."""
        return {k: stress(sec, self.force[k]) for k, (sec, _) in self.sections.items() if k in self.force}

    @property
    def margin(self) -> dict:
        """{rod: (N,)} margin of safety (+inf at zero force, NaN where not available);
        see :func:`aerolink.sizing.margin`."""
        return {k: margin(sec, rod_lengths(self.kinematics, between), self.force[k])
                for k, (sec, between) in self.sections.items() if k in self.force}


def _columns(entries) -> dict:
    """{name: array} of (name, owner, array) entries; a ModelError naming both owners
    when two entries would write the same column."""
    names = unique_columns((name, owner) for name, owner, _ in entries)
    return dict(zip(names, (a for _, _, a in entries)))


@dataclass(frozen=True, eq=False)
class LoadsResult(_Sized, ColumnTable):
    """Loads along a sweep, in model units.

    Attributes
    ----------
    kinematics : the sweep's KinematicsResult
    deflection, hinge_moment : {surface: (N,)} model angle unit, force x length
    effort : {driver: (N,)} force x length (revolute coordinate) or force
    force : {rod: (N,)} axial force, tension positive (actuators included)
    reaction : {body: (N, 6)} fx, fy, fz, mx, my, mz applied by the parent, global
    units : {"length", "angle", "force"}
    grip_force : {driver: (N,)} force unit: the swept driver's effort as a force at
        the grip point, along the grip's motion for increasing input (the stick
        force); empty without a grip point
    grip : the grip point, or None
    element_force : {spring: (N,)} force unit, tension positive (preload and, in a
        motion, damping included); columns ``force:<spring>`` after the rods'
    sections : {rod: (Section, (P, Q))} the rods with a section (aerolink.sizing.sized_rods);
        they give ``stress`` and ``margin`` {rod: (N,)} and the columns ``stress:<rod>``
        (force / length^2) and ``margin:<rod>`` (+inf at zero force, NaN where not
        available), last
    friction : {driver: (N,)} the friction share of the swept driver's effort
        (:mod:`aerolink.friction`; the effort band is effort -/+ it), when a joint or a
        pulley has friction (a pulley's: the capstan loss along each cable times the
        cable's speed per unit input); column ``friction:<driver>`` after the efforts
    cables : the cables' tensions (:class:`aerolink.cables.CableLoads`), None without
        cables; columns ``tension:<cable>``, ``tension:<cable>.<k>`` and ``margin:<cable>``
        after the element forces
    """

    kinematics: KinematicsResult
    deflection: dict
    hinge_moment: dict
    effort: dict
    force: dict
    reaction: dict
    units: dict
    grip_force: dict = field(default_factory=dict)
    grip: str | None = None
    element_force: dict = field(default_factory=dict)
    sections: dict = field(default_factory=dict)
    friction: dict = field(default_factory=dict)
    cables: object = None

    def __len__(self) -> int:
        return len(self.kinematics)

    def columns(self) -> dict[str, np.ndarray]:
        """The columns of ``aerolink loads``, in order."""
        k = self.kinematics
        cols = [(k.variable, f"the {k.variable} column", k.values)]
        cols += [(f"deflection:{s}", f"surface {s}", v) for s, v in self.deflection.items()]
        cols += [(f"hinge_moment:{s}", f"surface {s}", v) for s, v in self.hinge_moment.items()]
        cols += [(f"effort:{d}", f"driver {d}", v) for d, v in self.effort.items()]
        cols += [(f"friction:{d}", f"driver {d}", v) for d, v in self.friction.items()]
        cols += [(f"grip_force:{d}", f"driver {d}", v) for d, v in self.grip_force.items()]
        return _columns(cols + _force_columns(self.force, self.reaction, self.element_force)
                        + _cable_columns(self) + _sizing_columns(self))

    def plot(self, path=None):
        """Efforts and rod forces against the input (matplotlib); see :mod:`aerolink.plotting`."""
        from .plotting import plot_loads

        return plot_loads(self, path)


def hinge_moment(model, surface: str, delta):
    """Hinge moment (force x length) of a surface at deflections delta (model angle unit)."""
    hm = model.surfaces[surface].hinge_moment
    delta = np.asarray(delta, dtype=float)
    if hm.constant is not None:
        return np.full_like(delta, hm.constant)
    if hm.table is not None:
        return np.interp(delta, hm.table.deflection, hm.table.moment)
    k = model.angle_scale()
    ch = (hm.ch0 or 0.0) + (hm.ch_alpha or 0.0) * hm.alpha * k + hm.ch_delta * delta * k
    return hm.q * hm.S * hm.c * ch


def surface_signs(kin: Kinematics, design: "Design | None" = None) -> dict:
    """+1 or -1 per surface: the sign of its coordinate that moves the trailing edge down;
    with a `design` that moves its trailing edge or tilts its hinge, an (N,) array of
    them, one per row's own linkage."""
    m, cm = kin.model, kin.cm
    up = np.asarray(m.up) / np.linalg.norm(m.up)
    out = {}
    for name, s in m.surfaces.items():
        b = cm.body_names.index(s.body)
        u, o = cm.joint_axis[b], cm.joint_origin[b]
        at = np.asarray(m.points[s.trailing_edge].at)
        if design is not None:
            u, at = design.axes.get(b, u), design.points.get(cm.point_names.index(s.trailing_edge), at)
        lever = np.cross(u, at - o)
        sign = np.where(lever @ up < 0, 1.0, -1.0)
        out[name] = float(sign) if sign.ndim == 0 else sign
    return out


@dataclass(frozen=True, eq=False)
class Design:
    """The design geometry of each row's own linkage, for the statics of many variants
    of one model at once (a design study): the rows share the model's topology, masses,
    elements, surfaces and loads, and differ in their hard points and joint axes (their
    rod lengths only move the configuration, which the rows' kinematics carries).

    points : {point index: (N, 3)} design positions that differ from the model's,
        model length (CompiledModel.point_names)
    axes : {body index: (N, 3)} unit tree-joint axes that differ from the model's
        (CompiledModel.body_names); the joints' origins stay the model's
    """

    points: dict
    axes: dict


def variants_refusal(model, points=(), axes=()) -> str | None:
    """Why :func:`variant_loads` cannot take variants of `model` whose points `points`
    and joint axes of bodies `axes` vary (one sentence), or None when it can: what the
    statics reads of the model's own design geometry rather than of each row's
    configuration (cables and pulleys, closure friction, a slider's friction about a
    varied axis, a spring's default free length or a rod's lumped mass at a varied point)."""
    from .friction import closures_with_friction

    points, axes = set(points), set(axes)
    if model.pulleys or any(el.type == "cable" for el in model.elements.values()):
        return "the cables' routes and pulleys are read from the model's design geometry"
    if closures_with_friction(model):
        return "a closure's friction is solved on the model's design geometry"
    for b in axes:
        jt = model.bodies[b].joint
        if getattr(jt, "friction", None) is not None and joint_kind(jt).friction_law != "pin":
            return f"the friction of {b}'s slide is taken along its design axis"
    for name, el in model.elements.items():
        if el.type == "spring" and el.free_length is None and set(el.between) & points:
            return f"spring {name}'s free length is its design length, which a moved point changes"
    for name, c in model.constraints.items():
        if c.type == "rod" and c.mass is not None and set(c.between) & points:
            return f"rod {name}'s mass is lumped at its design end points, which move"
    return None


def variant_loads(kin: Kinematics, driver: str, r: KinematicsResult, design: Design,
                  grip: str | None = None) -> LoadsResult:
    """The loads of :func:`loads` at N configurations, each of a linkage of its own
    geometry: a design study's samples x travel values in one vectorized solve.

    Parameters
    ----------
    kin : Kinematics of the nominal model (closed-form path)
    driver : the swept driver
    r : (N rows) KinematicsResult of ``kin.variants(driver, ...)`` with no failed row
    design : each row's points and axes (those given to ``kin.variants``)
    grip : as in :func:`loads`

    The model must pass :func:`variants_refusal` for the varied points and axes; the
    equations kept are the nominal model's.  Each row equals :func:`loads` of that
    row's linkage built as a model of its own (the same code, one variant at a time),
    to rounding.
    """
    return _loads(kin, driver, r, design, grip)


GRIP = "grip"
"""The point taken as the pilot's grip when `loads` is given none (the examples' name)."""


def loads(model, driver: str, values, kin: Kinematics | None = None, grip: str | None = None) -> LoadsResult:
    """Driver efforts, rod forces and joint reactions along a sweep of `driver`.

    Parameters
    ----------
    model : Model
    driver : the swept driver; values : (N,) its values (model unit)
    kin : an already compiled Kinematics of the model (optional)
    grip : the point the pilot holds, for the stick force ``grip_force:<driver>``;
        default: the model's point named ``grip``, where it moves with the driver

    Notes
    -----
    The stick force follows from virtual work: the effort E moving the input by
    d(input) does the work of a force F at the grip moving it by |dp|, so
    ``F = E / |dp/d(input)|`` with the input in kernel units (rad for an angle:
    a torque E in force x length gives a force).  Positive F pushes the grip the
    way it moves for increasing input.

    Gravity and every force element act at rest (no damping); an element the
    statics cannot take is a ModelError at ``elements.<name>``.
    """
    _check_grip(model, grip)                              # (before the sweep: bad input first)
    kin = _kinematics(model) if kin is None else kin
    return _loads(kin, driver, kin.sweep(model.check_driver(driver), values), None, grip)


def _check_grip(model, grip: str | None) -> None:
    if grip is not None and grip not in model.points:
        raise ModelError("grip", f"unknown point '{grip}'")


def _loads(kin: Kinematics, driver: str, r: KinematicsResult, design: Design | None, grip: str | None) -> LoadsResult:
    """`loads` along the configurations `r` of `driver`'s sweep, or of variants of the
    model with their own `design` (None: the model's)."""
    model = kin.model
    _check_grip(model, grip)
    st = rest_configuration(kin, r, design)
    held = {d: np.full(len(r), _held_value(model, d)) for d in model.drivers if d != driver}
    wrenches, deflection, moments = applied_wrenches(kin, r.q, st.S, held | {driver: r.values},
                                                     surface_signs(kin, design))
    passive, tension = _passive(kin, st)
    carried = {}
    effort, force, reaction, _, cables = solve_with_cables(kin, r, st, wrenches + passive, carried=carried)
    point = grip if grip is not None else (GRIP if GRIP in model.points else None)
    grip_force = {}
    if point is not None:
        cm = kin.cm
        rate = np.linalg.norm(r.V[:, cm.point_names.index(point)], axis=1)       # |dp/d(input)|, model units
        rate = rate / cm.driver_scale[cm.driver_names.index(driver)]             # per kernel unit of input
        if np.all(rate > 1e-12):
            grip_force[driver] = effort[driver] / rate
        elif grip is not None:
            raise ModelError("grip", f"point '{grip}' does not move with {driver} at every sample")
        else:
            point = None
    from .friction import closure_friction_effort, closures_with_friction, friction_effort, joints_with_friction

    friction = {driver: friction_effort(model, r, reaction, driver)} if joints_with_friction(model) else {}
    if closures_with_friction(model):
        share = closure_friction_effort(model, kin.cm, st, r, carried, driver)
        friction[driver] = friction.get(driver, 0.0) + share
    if cables is not None and any(p.friction for p in model.pulleys.values()):
        share = cables.effort_share(1.0 / model.driver_scale(driver))
        friction[driver] = friction.get(driver, 0.0) + share
    return LoadsResult(r, deflection, moments, effort, force, reaction, model.units.model_dump(), grip_force, point,
                       tension, sized_rods(model), friction, cables)


def rest_configuration(kin: Kinematics, r: KinematicsResult, design: Design | None = None) -> Configuration:
    """The Configuration at rest (kernel units) of the rows of `r`: body frames from its
    coordinates on the model's joint axes (or, with a `design`, each row's own), and its
    point positions."""
    cm = kin.cm
    q = r.q * np.where(cm.is_angle, kin.model.angle_scale(), 1.0)
    R, t, S = _frames(cm, q, {} if design is None else design.axes)
    X = np.asarray(r.X, dtype=float)
    return Configuration(q, np.zeros_like(q), R, t, S, X, np.zeros_like(X), np.zeros((len(q), len(cm.body_names) + 1, 6)))


def _frames(cm, q, axes: dict):
    """CompiledModel.frames (R, t, S) of coordinates q (N, n), with the unit joint axes
    `axes` {body index: (N, 3)} in place of the design's: the same tree walk laid out
    with the rows last, so that each operation runs along all N rows at once (a few
    times faster for the many rows of a study); equal to CompiledModel.frames on the
    design axes to rounding."""
    from .joints import PRISMATIC, REVOLUTE
    from .rotations import skew

    N, nb = q.shape[0], len(cm.body_names)
    qT = np.ascontiguousarray(np.transpose(q))                  # (n, N)
    R, t, S = np.empty((nb + 1, 3, 3, N)), np.empty((nb + 1, 3, N)), np.zeros((cm.n, 6, N))
    R[-1], t[-1] = np.eye(3)[..., None], 0.0
    mv = lambda A, x: np.einsum("ijN,jN->iN", A, x) if x.shape[-1] == N else (A * x[None, :, 0, None]).sum(1)
    for b in range(nb):
        p, j, kind = cm.body_parent[b], cm.body_coord[b], cm.body_joint[b]
        o = cm.joint_origin[b][:, None]
        u = np.transpose(axes[b]) if b in axes else cm.joint_axis[b][:, None]       # (3, N) or (3, 1)
        ug = u if p < 0 else mv(R[p], u)
        if kind == REVOLUTE:
            k = np.moveaxis(skew(np.transpose(u)), 0, -1)                             # (3, 3, N or 1)
            rot = np.eye(3)[..., None] + np.sin(qT[j]) * k + (1.0 - np.cos(qT[j])) * np.einsum("ijN,jkN->ikN", k, k)
            shift = o - mv(rot, o)                                                    # o - rot o
            R[b] = rot if p < 0 else np.einsum("ijN,jkN->ikN", R[p], rot)
            t[b] = shift if p < 0 else t[p] + mv(R[p], shift)
            og = o if p < 0 else mv(R[p], np.broadcast_to(o, (3, N))) + t[p]
            S[j, :3] = ug
            S[j, 3:] = np.cross(og, ug, axis=0)
        elif kind == PRISMATIC:
            R[b], t[b] = R[p], t[p] + ug * qT[j]
            S[j, 3:] = ug
        else:
            R[b], t[b] = R[p], t[p]
    return np.moveaxis(R, -1, 0), np.moveaxis(t, -1, 0), np.moveaxis(S, -1, 0)


def solve_with_cables(kin: Kinematics, r: KinematicsResult, st: Configuration, wrenches, lock=None, carried=None):
    """`_equilibrium` (effort, force, reaction, lock effort) and the cables' tensions
    (aerolink.cables.CableLoads, None without cables) along a sweep `r` (its rates give the
    cables' direction of motion).  Where a circuit's coupler carries a load, its runs' share
    of it (the tension changes) is applied as their wrenches and the equilibrium solved again,
    so that the reactions see the runs' forces (the coupler then carries nothing, to rounding).
    `carried`, if given, is filled as `_equilibrium`'s ``couplers`` (of the final solve)."""
    model, cm = kin.model, kin.cm
    carried = {} if carried is None else carried
    effort, force, reaction, held = _equilibrium(kin, st, wrenches, lock, carried)
    if not any(el.type == "cable" for el in model.elements.values()):
        return effort, force, reaction, held, None
    from .cables import cable_loads, check_independent, wrenches as cable_wrenches

    check_independent(model, kin.newton.rows, cm)
    moving = configuration(cm, st.q, r.qd * np.where(cm.is_angle, model.angle_scale(), 1.0))
    cables = cable_loads(model, cm, st, moving, carried)
    if cables.share:
        extra = [w for c, dT in cables.share.items() for w in cable_wrenches(model, cm, c, st, dT)]
        effort, force, reaction, held = _equilibrium(kin, st, list(wrenches) + extra, lock, carried)
    return effort, force, reaction, held, cables


def _passive(kin: Kinematics, st: Configuration):
    """Gravity and the force elements at rest, as wrenches, and the springs' tensions."""
    model, cm = kin.model, kin.cm
    check_route(model, "statics")
    elements, _ = element_wrenches(model, cm, st)
    return gravity_wrenches(model, mass_properties(model, cm), st) + elements, spring_tensions(model, cm, st)


def applied_wrenches(kin: Kinematics, q, S, driver_values: dict, signs: dict | None = None):
    """The model's hinge moments and loads as wrenches on bodies.

    Parameters
    ----------
    q : (N, n) coordinates, model units; S : (N, n, 6) joint axes (CompiledModel.frames)
    driver_values : {driver: (N,)} model units, for the per_input parts of loads
    signs : the surfaces' signs (`surface_signs`; default the model's)

    Returns
    -------
    wrenches : list of Wrench (point None for a torque)
    deflection, moments : {surface: (N,)}
    """
    model, cm = kin.model, kin.cm
    N = q.shape[0]
    point = {p: i for i, p in enumerate(cm.point_names)}
    body = {b: i for i, b in enumerate(cm.body_names)} | {model.ground: -1}
    wrenches, deflection, moments = [], {}, {}
    for name, sign in (surface_signs(kin) if signs is None else signs).items():
        b = body[model.surfaces[name].body]
        j = cm.body_coord[b]
        delta = sign * q[:, j]
        H = hinge_moment(model, name, delta)
        deflection[name], moments[name] = delta, H
        wrenches.append(Wrench(b, None, np.zeros((N, 3)), (sign * H)[:, None] * S[:, j, :3]))
    for name, ld in model.loads.items():
        F = np.zeros((N, 3)) + (np.asarray(ld.force) if ld.force is not None else 0.0)
        T = np.zeros((N, 3)) + (np.asarray(ld.torque) if ld.torque is not None else 0.0)
        if ld.per_input is not None:
            v = np.asarray(driver_values[ld.per_input.driver], dtype=float)
            if ld.per_input.force is not None:
                F = F + v[:, None] * np.asarray(ld.per_input.force)
            if ld.per_input.torque is not None:
                T = T + v[:, None] * np.asarray(ld.per_input.torque)
        wrenches.append(Wrench(body[ld.body], point[ld.point] if ld.point is not None else None, F, T))
    return wrenches, deflection, moments


def generalized_forces(cm, X, S, wrenches) -> np.ndarray:
    """Generalized forces (N, n) of Wrenches (a point index, an (N, 3) position, or
    None for a pure torque) at positions X (N, np, 3), axes S (N, n, 6)."""
    return _generalized(cm, S, _sums(len(cm.body_names), _stack(X, wrenches, S.shape[0])))


class _Stack(NamedTuple):
    """W wrenches as arrays, none on the ground: body (W,) indices, F (N, W, 3) forces,
    M (N, W, 3) moments about the global origin (T + x x F for a force at x, T alone
    for a wrench without a point) and located (W,) bool, the force has a point (one
    without is a torque, or a force through its body's joint origin that only the
    reactions read, as in :class:`aerolink.elements.Wrench`)."""

    body: np.ndarray
    F: np.ndarray
    M: np.ndarray
    located: np.ndarray


def _cross(a, b):
    """np.cross of (..., 3) arrays, written out (a few times faster on many short rows)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _stack(X, wrenches, N: int) -> _Stack:
    """The _Stack of a list of Wrenches at positions X (N, np, 3)."""
    body, F, T, at, located = [], [], [], [], []
    zero = np.zeros((N, 3))
    for b, p, f, tq in wrenches:
        if b < 0:
            continue
        body.append(b)
        F.append(np.broadcast_to(f, (N, 3)))
        T.append(np.broadcast_to(tq, (N, 3)))
        located.append(p is not None)
        at.append(zero if p is None else X[:, p] if isinstance(p, (int, np.integer)) else np.broadcast_to(p, (N, 3)))
    if not body:
        return _Stack(np.zeros(0, dtype=int), np.zeros((N, 0, 3)), np.zeros((N, 0, 3)), np.zeros(0, dtype=bool))
    F = np.stack(F, 1)
    return _Stack(np.array(body), F, np.stack(T, 1) + _cross(np.stack(at, 1), F), np.array(located))


class _Sums(NamedTuple):
    """Wrenches summed on each body, (N, 3, nb) each: their forces F, those of them with a
    point Fl, and their moments M about the global origin."""

    F: np.ndarray
    Fl: np.ndarray
    M: np.ndarray

    def __add__(self, other):
        return _Sums(self.F + other.F, self.Fl + other.Fl, self.M + other.M)


def _onehot(body, nb: int) -> np.ndarray:
    """(k, nb) 1 where row i is on body[i]; a row of zeros for the ground (-1)."""
    out = np.zeros((len(body), nb + 1))
    out[np.arange(len(body)), body] = 1.0
    return out[:, :nb]


def _sums(nb: int, w: _Stack) -> _Sums:
    """The _Sums of a _Stack."""
    on = _onehot(w.body, nb)
    F = np.swapaxes(w.F, 1, 2) @ on
    Fl = F if w.located.all() else np.swapaxes(w.F * w.located[None, :, None], 1, 2) @ on
    return _Sums(F, Fl, np.swapaxes(w.M, 1, 2) @ on)


def _pair_sums(nb: int, bp, Xp, bq, Xq, F) -> _Sums:
    """The _Sums of forces F (N, k, 3) at Xp (N, k, 3) on bodies bp (k,) and of -F at Xq
    on bodies bq (a rod's, a coincidence's or a line's pair of forces)."""
    op, oq = _onehot(bp, nb), _onehot(bq, nb)
    Fs = np.swapaxes(F, 1, 2) @ (op - oq)
    return _Sums(Fs, Fs, np.swapaxes(_cross(Xp, F), 1, 2) @ op - np.swapaxes(_cross(Xq, F), 1, 2) @ oq)


def _generalized(cm, S, P: _Sums) -> np.ndarray:
    """Generalized forces (N, n) of the wrenches summed per body P at joint axes S
    (N, n, 6): each body's located forces and moments on the joints that move it,
    Q_j = v_j . F + w_j . M."""
    A = cm.ancestors[:-1].astype(float)                                          # (nb, n)
    return ((P.Fl @ A) * np.swapaxes(S[..., 3:], 1, 2)).sum(1) + ((P.M @ A) * np.swapaxes(S[..., :3], 1, 2)).sum(1)


PILOT_FORCES = {
    # limit pilot forces, lbf (14 CFR 23.397(b) and 25.397(c), maximum values; docs/references.md)
    "far23-aileron-stick": 67.0, "far23-elevator-stick": 167.0, "far23-elevator-wheel": 200.0,
    "far23-rudder": 200.0, "far25-aileron-stick": 100.0, "far25-elevator-stick": 250.0, "far25-rudder": 300.0,
}
"""Preset grip forces in lbf, converted to the model's force unit when used."""


@dataclass(frozen=True, eq=False)
class PilotResult(_Sized, ColumnTable):
    """A pilot-force case along a sweep: the grip force reacted at a locked body.

    grip_force : (N, 3) force at the grip, model force unit, global
    lock : (N,) torque (revolute) or force (prismatic) the locked coordinate holds
    force : {rod: (N,)} tension positive; reaction : {body: (N, 6)}
    element_force : {spring: (N,)} tension positive
    sections : the rods with a section; ``stress``, ``margin`` and their columns as in
        LoadsResult
    cables : the cables' tensions as in LoadsResult
    pilot_force : the magnitude applied, model force unit (a preset converted from
        lbf; negative when given negative, pushing against the grip's motion)
    preset : the preset name, or None
    """

    kinematics: KinematicsResult
    locked: str
    grip_force: np.ndarray
    lock: np.ndarray
    force: dict
    reaction: dict
    units: dict
    pilot_force: float | None = None
    preset: str | None = None
    element_force: dict = field(default_factory=dict)
    sections: dict = field(default_factory=dict)
    cables: object = None

    def columns(self) -> dict[str, np.ndarray]:
        cols = [("input", "the input column", self.kinematics.values)]
        cols += [(f"grip_force.{a}", "the grip force", self.grip_force[:, i]) for i, a in enumerate("xyz")]
        cols.append((f"lock:{self.locked}", f"lock {self.locked}", self.lock))
        return _columns(cols + _force_columns(self.force, self.reaction, self.element_force)
                        + _cable_columns(self) + _sizing_columns(self))


def pilot_case(model, driver: str, values, grip: str, force, lock: str, kin: Kinematics | None = None) -> PilotResult:
    """Rod loads along the load path from a force at the grip, reacted at a locked body
    (and, for the rods with a section, their stresses and margins: a limit pilot-force
    case of 14 CFR 23.397(b) / 25.397(c) with a preset).

    Parameters
    ----------
    driver : the coordinate driver that positions the stick; values : its values
    grip : the point the pilot's force acts at (on the driven body or one it carries)
    force : magnitude in the model's force unit, along the grip's direction of
        motion for increasing input (negative pushes the other way); or a preset
        name of PILOT_FORCES (lbf, converted); or a global 3-vector
    lock : the tree-joint coordinate held (a surface's hinge, a stop): a body's name,
        or ``<body>.<name>`` on a joint of several coordinates

    Gravity and the force elements act as in :func:`loads`; the surfaces' hinge
    moments and the model's loads do not (the case is the pilot's force alone).
    """
    preset = None
    if isinstance(force, str):
        if force not in PILOT_FORCES:
            raise ModelError("pilot force", f"unknown preset '{force}' (known: {', '.join(PILOT_FORCES)})")
        preset, force = force, PILOT_FORCES[force] * FORCE_UNITS["lbf"] / FORCE_UNITS[model.units.force]
    f = real_array(force, "pilot force")
    if f.shape not in ((), (3,)):
        raise ModelError("pilot force", f"must be a magnitude or a 3-vector, got shape {f.shape}")
    if grip not in model.points:
        raise ModelError("grip", f"unknown point '{grip}'")
    if not isinstance(lock, str):
        raise ModelError("lock", f"must be a coordinate name, got {lock!r}")
    model.check_coordinate(lock, "lock")
    if driver in model.drivers and model.drivers[driver].coordinate is None:
        raise ModelError("driver", f"'{driver}' drives a rod; the pilot case needs a coordinate driver")
    kin, r, st = _configurations(model, driver, values, kin)
    cm = kin.cm
    p = cm.point_names.index(grip)
    if f.ndim == 0:
        rate = r.V[:, p]                                   # d(grip)/d(input)
        norm = np.linalg.norm(rate, axis=1, keepdims=True)
        if np.any(norm < 1e-12):
            raise ModelError("grip", f"point '{grip}' does not move with {driver}")
        F = float(f) * rate / norm
    else:
        F = np.broadcast_to(f, (len(r), 3)).astype(float)
    j = cm.coordinates.index(lock)
    passive, tension = _passive(kin, st)
    try:
        _, rods, reaction, held, cables = solve_with_cables(
            kin, r, st, [Wrench(int(cm.point_body[p]), p, F, np.zeros_like(F))] + passive, (driver, j))
    except ModelError:
        raise ModelError("lock", f"locking '{lock}' does not hold the grip: the linkage can still move "
                         "(or sits at a dead centre)") from None
    magnitude = float(f) if f.ndim == 0 else float(np.linalg.norm(f))
    return PilotResult(r, lock, F, held, rods, reaction, model.units.model_dump(), magnitude, preset, tension,
                       sized_rods(model), cables)


def _configurations(model, driver, values, kin):
    """Kinematics, the sweep's result and its Configuration (kernel units, at rest)."""
    kin = _kinematics(model) if kin is None else kin
    r = kin.sweep(model.check_driver(driver), values)
    return kin, r, rest_configuration(kin, r)


def _kinematics(model) -> Kinematics:
    """Kinematics(model); where it fails because a spring or bushing stands in for a rod
    or joint (a coordinate no driver fixes), a ModelError naming that element."""
    try:
        return Kinematics(model)
    except SolveError:
        name, free = _freeing_element(model)
        if name is None:
            raise
        el = model.elements[name]
        raise ModelError(f"elements.{name}", f"the statics route cannot take a {el.type} that leaves "
                         f"{', '.join(free)} free (no driver or rod fixes it): statics positions the linkage by its "
                         "drivers alone; drive that coordinate, keep a rod beside the element, or use dynamics") from None


def _freeing_element(model):
    """(name, free coordinates) of a spring or bushing that opens a loop, preferring one
    that touches a free coordinate's body; (None, ()) when no element is to blame."""
    from .structure import free_coordinates

    compliant = [n for n, el in model.elements.items() if el.type in ("spring", "bushing")]
    if not compliant:
        return None, ()
    try:
        free = free_coordinates(model)[1]
    except (ModelError, SolveError):
        return None, ()
    if not free:
        return None, ()

    def bodies(el):
        return set(el.bodies) if el.type == "bushing" else {model.points[p].body for p in el.between}

    table = model.coordinate_table()
    freed = {table[c][0] for c in free}
    touching = [n for n in compliant if bodies(model.elements[n]) & freed]
    return (touching or compliant)[0], free


def _equilibrium(kin: Kinematics, st: Configuration, wrenches, lock: tuple | None = None,
                 couplers: dict | None = None):
    """Multipliers and what follows from them, for applied Wrenches.

    lock : (driver, coordinate) -- release that coordinate driver and hold
        the coordinate instead (a locked surface or a stop); its holding
        effort is returned last.
    couplers : a dict filled with {coupler: (N,)} the effort each coupler applies to
        its second coordinate (a torque, or a force on a slider), if given; and with
        {closure: (N, 3)} the force of each point-coincidence closure (on its first point's
        body), if given.
    """
    cm, model = kin.cm, kin.model
    rows = list(kin.newton.rows)
    Q, R, t, S, X = st.q, st.R, st.t, st.S, st.X
    N, nb = Q.shape[0], len(cm.body_names)
    P = _sums(nb, _stack(X, wrenches, N))          # the applied wrenches' sums on each body
    Qa = _generalized(cm, S, P)

    J = cm.jacobian_at(Q, R, X, S)[:, rows]      # of each row's own geometry (a variant's)
    held = None
    if lock is not None:
        k = cm.driver_names.index(lock[0])
        at = rows.index(int(cm.driver_row[k]))
        held = (k, at, lock[1], model.size() if cm.is_angle[lock[1]] else 1.0)
        J[:, at] = 0.0
        J[:, at, lock[1]] = held[3]
    try:
        mu = np.linalg.solve(np.swapaxes(J, 1, 2), -Qa[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise ModelError("driver", "the Jacobian is singular at a sample: a dead centre carries no defined load") from None
    full = np.zeros((N, cm.m))
    full[:, rows] = mu
    lock_effort = None
    if held is not None:
        full[:, cm.driver_row[held[0]]] = 0.0            # the released driver carries nothing
        lock_effort = held[3] * mu[:, held[1]]

    # rod forces and actuator efforts
    force, effort = {}, {}
    rp, rq = cm.rod_points[:, 0], cm.rod_points[:, 1]
    d = X[:, rp] - X[:, rq]
    dn = np.linalg.norm(d, axis=-1)
    for k, rod in enumerate(cm.rod_names):
        force[rod] = -full[:, cm.rod_row[k]] * dn[:, k] / cm.rod_nominal[k]
    for k, name in enumerate(cm.driver_names):
        if cm.driver_rod[k] >= 0:
            effort[name] = -force[cm.rod_names[cm.driver_rod[k]]]
        elif held is None or k != held[0]:
            effort[name] = cm.driver_weight[k] * full[:, cm.driver_row[k]]

    # constraint wrenches on bodies: rods and coincidences act at points, axis rows as torques
    Fp = (full[:, cm.rod_row] / cm.rod_nominal)[..., None] * d
    body = cm.point_body
    P = P + _pair_sums(nb, body[rp], X[:, rp], body[rq], X[:, rq], Fp)
    if len(cm.sph_row):
        sp, sq = cm.sph_points[:, 0], cm.sph_points[:, 1]
        Fs = full[:, cm.sph_row[:, None] + np.arange(3)]                     # (N, ns, 3)
        P = P + _pair_sums(nb, body[sp], X[:, sp], body[sq], X[:, sq], Fs)
        if couplers is not None:
            couplers |= {cm.rows[row].owner: Fs[:, k] for k, row in enumerate(cm.sph_row)}
    cwrench = []
    if len(cm.line_row):           # a force along e at Q, on Q's body and (reversed) on P's
        _, e = cm._line_vectors(R, X)
        lp, lq = cm.line_points[:, 0], cm.line_points[:, 1]
        P = P + _pair_sums(nb, body[lq], X[:, lq], body[lp], X[:, lq], full[:, cm.line_row, None] * e)
    if len(cm.dot_row):            # a torque about a x b on body i, reversed on body j
        a, b = cm._dot_vectors(R)
        for v, ((i, j), row) in enumerate(zip(cm.dot_bodies, cm.dot_row)):
            Ti = cm.size * full[:, row, None] * np.cross(a[:, v], b[:, v])
            cwrench += [Wrench(i, None, 0.0, Ti), Wrench(j, None, 0.0, -Ti)]
    if len(cm.cpl_row):            # efforts on the two coordinates
        _, f1, _ = cm._coupler(Q)
        for k, ((ja, jb), row) in enumerate(zip(cm.cpl_coords, cm.cpl_row)):
            lam = cm.cpl_weight[k] * full[:, row]
            cwrench += joint(cm, st, ja, -f1[:, k] * lam) + joint(cm, st, jb, lam)
            if couplers is not None:
                couplers[cm.rows[row].owner] = lam
    for k, name in enumerate(cm.driver_names):     # a torque about the joint axis, a force along a slide
        if cm.driver_coord[k] >= 0:
            cwrench += joint(cm, st, cm.driver_coord[k], cm.driver_weight[k] * full[:, cm.driver_row[k]])
    if held is not None:           # the lock acts on its coordinate as a driver would
        cwrench += joint(cm, st, held[2], lock_effort)

    # reactions from the equilibrium of each body with what hangs on it: the sums of the
    # forces and of their moments about the global origin over the subtree, the moment
    # then taken about the joint origin (a force without a point passes through it)
    inside = np.zeros((nb + 1, nb))        # inside[c, b]: body c is in the subtree of b
    for c in range(nb):
        k = c
        while k >= 0:
            inside[c, k] = 1.0
            k = cm.body_parent[k]
    P = P + _sums(nb, _stack(X, cwrench, N))
    sub = [np.swapaxes(x @ inside[:-1], 1, 2) for x in P]                   # (N, nb, 3) each, over each subtree
    origin = (R[:, cm.body_parent] @ cm.joint_origin[..., None])[..., 0] + t[:, cm.body_parent]
    Ms = sub[2] - _cross(origin, sub[1])
    reaction = {name: -np.concatenate([sub[0][:, b], Ms[:, b]], axis=1)
                for b, name in enumerate(cm.body_names) if not cm.virtual[b]}   # a frame passes it on unchanged
    return effort, force, reaction, lock_effort


def _held_value(model, driver: str) -> float:
    """A driver's value at t = 0 (model unit): the value it holds during another's sweep."""
    return float(model.drivers[driver].motion.evaluate(0.0)[0])

