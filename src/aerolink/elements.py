"""Force elements and gravity: the wrenches they apply at a configuration, their
potential and the power their dampers dissipate.

One home for the physics that statics (:func:`aerolink.statics.loads`,
:func:`aerolink.statics.pilot_case`) and the general route of dynamics
(:class:`aerolink.dynamics.Dynamics`, :func:`aerolink.dynamics.inverse`)
share; the compiled route (:mod:`aerolink.reduced`) packs the same laws into
its kernel.

- spring between two points: tension T = stiffness (l - free_length) +
  damping dl/dt + preload, pulling the points together when positive;
  potential 1/2 stiffness (l - free_length)^2 + preload (l - design length);
- torsion spring on a tree-joint coordinate: moment (or force, prismatic)
  -stiffness x - damping dq/dt, with x = q - neutral less half the free play
  each way; potential 1/2 stiffness x^2;
- bushing between two bodies: force and moment -(K x + C dx/dt) with x the
  deflection (u, theta) in A's axes (see :class:`Bushing`);
  potential 1/2 x^T K x;
- cable over pulleys (:mod:`aerolink.cables`): tension-only N = pretension +
  ea (L - L_rig) / L_rig (+ the thermal term) along its route, as -N dL/dx on
  its ends and pulleys; potential N^2 / 2 (ea / L_rig);
- coupler spring on the twist x = q_b - ratio q_a of two coordinates: moment
  -stiffness x - damping dx/dt on b, -ratio times it on a; potential
  1/2 stiffness x^2;
- gravity at each body's centre of mass (a rod's mass lumped half at each end),
  potential measured from the design position.

`KINDS` is the one table of element kinds: each kind's schema (its entry in
a model file's ``elements:``, from which :mod:`aerolink.model` builds its
``Element`` union), the cross-check of its references against the model, its
laws, and the routes that take it; every analysis calls :func:`check_route`,
so a kind a route cannot take is refused (one line naming the element and the
route), never dropped.

Units: kernel units (rad, model length) for coordinates, the model's force
unit for forces, force x model length for moments and energies.  Arrays carry
a leading batch dimension N.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal, NamedTuple

import numpy as np
from pydantic import BeforeValidator, Field, field_validator, model_validator

from . import _layout as layout
from ._schema import CoordinateName, Name, Num, PosNum, Strict, Vec3, _real, pair as _name_pair
from .constraints import _Between
from .errors import ModelError, SolveError
from .units import FORCE_UNITS, LENGTH_UNITS, MASS_UNITS

ROUTES = ("statics", "inverse", "general", "compiled")
"""The analyses that apply force elements: statics (loads, pilot case), inverse
dynamics, and forward dynamics / modes by the general or the compiled route."""


class Wrench(NamedTuple):
    """A force and a torque on one body.

    body : body index (CompiledModel.body_names), -1 for the ground (carries nothing)
    point : where the force acts: a point index (CompiledModel.point_names), an
        (N, 3) position, or None for a torque (the statics' constraint wrenches
        also use None for a force through the body's joint origin, which only the
        reactions read; generalized forces take the torque of such a wrench alone)
    force, torque : (N, 3) global, force unit and force x length (or broadcastable)
    """

    body: int
    point: int | np.ndarray | None
    force: np.ndarray | float
    torque: np.ndarray | float


@dataclass(frozen=True, eq=False)
class Configuration:
    """What the force laws read of N configurations, kernel units.

    q, qd : (N, n); R : (N, nb + 1, 3, 3) and t : (N, nb + 1, 3) body frames
    (index -1 the ground); S : (N, n, 6) joint axes; X, vel : (N, np, 3) point
    positions and velocities; V : (N, nb + 1, 6) body twists.
    """

    q: np.ndarray
    qd: np.ndarray
    R: np.ndarray
    t: np.ndarray
    S: np.ndarray
    X: np.ndarray
    vel: np.ndarray
    V: np.ndarray


def configuration(cm, q, qd=None) -> Configuration:
    """The Configuration of coordinates q (N, n) and rates qd (N, n; default at rest)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    qd = np.zeros_like(q) if qd is None else np.atleast_2d(np.asarray(qd, dtype=float))
    R, t, S = fr = cm.frames(q)
    X = cm.positions(q, fr)
    V, _ = cm.twists(S, qd)
    vel, _ = cm.point_motion(X, V, np.zeros_like(V))
    return Configuration(q, qd, R, t, S, X, vel, V)


# ---- wrench helpers -------------------------------------------------------------------

def pair(cm, conf: Configuration, p: int, r: int, T) -> list:
    """Wrenches of a tension T (N,) between points p and r: pulls them together."""
    d = conf.X[:, p] - conf.X[:, r]
    n_ = d / np.linalg.norm(d, axis=1)[:, None]
    z3 = np.zeros_like(d)
    return [Wrench(int(cm.point_body[p]), int(p), -T[:, None] * n_, z3),
            Wrench(int(cm.point_body[r]), int(r), T[:, None] * n_, z3)]


def joint(cm, conf: Configuration, j: int, tau) -> list:
    """Wrenches of a torque (revolute) or force (prismatic) tau (N,) on coordinate j:
    on the body, and reversed on its parent."""
    S = conf.S
    z3 = np.zeros((S.shape[0], 3))
    b = int(np.flatnonzero(cm.body_coord == j)[0])
    parent = int(cm.body_parent[b])
    if cm.is_angle[j]:
        w = tau[:, None] * S[:, j, :3]
        return [Wrench(b, None, z3, w), Wrench(parent, None, z3, -w)]
    f = tau[:, None] * S[:, j, 3:]        # equal and opposite at one place (the global origin)
    return [Wrench(b, z3, f, z3), Wrench(parent, z3, -f, z3)]


# ---- the schemas and their cross-checks ----------------------------------------------
#
# Each kind's entry of a model file's ``elements:`` and the check of what it names
# against the rest of the model (``check(model, name, el)``, called by the model's
# validation once its bodies, points and coordinates are known; a ModelError at
# ``elements.<name>...``).

class Spring(_Between):
    """A spring-damper between two points: tension = stiffness (l - free_length)
    + damping dl/dt + preload (force, force/length, force s/length)."""

    type: Literal["spring"]
    stiffness: Num
    damping: Num = 0.0
    free_length: PosNum | None = None
    preload: Num = 0.0


def _check_spring(model, name, el) -> None:
    loc = f"elements.{name}.between"
    for x in el.between:
        if x not in model.points:
            raise ModelError(loc, f"unknown point '{x}'")
    if el.free_length is None and model.design_distance(*el.between) <= 1e-9 * model.size():
        raise ModelError(loc, "the points coincide; give 'free_length'")


class TorsionSpring(Strict):
    """A torsion spring-damper on a tree-joint coordinate: moment = -stiffness
    (q - neutral, less half the free_play each way) - damping dq/dt; stiffness
    per radian (or per length for a prismatic joint); neutral and free_play in
    the coordinate's model unit."""

    type: Literal["torsion_spring"]
    coordinate: CoordinateName
    stiffness: Num
    damping: Num = 0.0
    neutral: Num = 0.0
    free_play: Num = 0.0


def _check_torsion(model, name, el) -> None:
    model.check_coordinate(el.coordinate, f"elements.{name}.coordinate")
    if el.free_play < 0:
        raise ModelError(f"elements.{name}.free_play", "must be zero or positive")


class CouplerSpring(Strict):
    """A torsion spring-damper on the twist x = q_b - ratio q_a between two one-coordinate
    tree joints (``between: [body_a, body_b]``): moment -stiffness x - damping dx/dt on b,
    and -ratio times it on a; stiffness per radian (per length for a slider) of x, in b's
    coordinate.  A compliant coupler (a torque tube with its G J / length) is one in the
    stiffness analysis and in dynamics."""

    type: Literal["coupler_spring"]
    between: tuple[Name, Name]
    ratio: Num
    stiffness: Num
    damping: Num = 0.0

    @field_validator("between", mode="before")
    @classmethod
    def _pair(cls, v):
        return _name_pair(v, "a pair of body names [body_a, body_b]")


def _check_coupler_spring(model, name, el) -> None:
    model.check_coupled(el.between, f"elements.{name}.between")


def _six_by_six(v):
    """Six numbers (a diagonal) or six rows of six, as a 6x6 tuple of tuples."""
    if isinstance(v, (list, tuple)) and len(v) == 6:
        if all(isinstance(r, (list, tuple)) and len(r) == 6 for r in v):
            return tuple(tuple(_real(x) for x in r) for r in v)
        if not any(isinstance(r, (list, tuple)) for r in v):
            d = [_real(x) for x in v]
            return tuple(tuple(d[i] if i == j else 0.0 for j in range(6)) for i in range(6))
    raise ValueError("must be 6 numbers (a diagonal) or 6 rows of 6 numbers")


Matrix6 = Annotated[tuple[tuple[float, ...], ...], BeforeValidator(_six_by_six)]


class Bushing(Strict):
    """A compliant connection (the seed's "compliant joint"): body B on body A
    (``bodies: [A, B]``, either may be the ground) at ``at`` (global, design
    position), with deflection x = (u, theta): u the displacement of B's point
    from A's, theta the rotation vector of B relative to A, both in A's axes
    (global axes at the design position).  Force and moment -(stiffness x +
    damping dx/dt); ``stiffness`` and ``damping`` are 6 numbers (diagonal) or
    6x6, in force per length, moment per rad (and force per rad, moment per
    length off the diagonal blocks), times s for damping.  The stiffness must
    be symmetric (elastic); its energy is 1/2 x^T K x.  In place of a loop
    closure it opens the loop: forward dynamics then takes the freed
    coordinates as independent ones."""

    type: Literal["bushing"]
    bodies: tuple[Name, Name]
    at: Vec3
    stiffness: Matrix6
    damping: Matrix6 = tuple(tuple(0.0 for _ in range(6)) for _ in range(6))

    @field_validator("bodies", mode="before")
    @classmethod
    def _pair(cls, v):
        return _name_pair(v, "two bodies [A, B]")

    @model_validator(mode="after")
    def _symmetric(self):
        K = np.asarray(self.stiffness)
        if not np.allclose(K, K.T, rtol=0.0, atol=1e-9 * max(abs(K).max(), 1e-300)):
            raise ValueError("the stiffness must be symmetric")
        if self.bodies[0] == self.bodies[1]:
            raise ValueError("connects a body to itself")
        return self


def _check_bushing(model, name, el) -> None:
    for x in el.bodies:
        if x != model.ground and x not in model.bodies:
            raise ModelError(f"elements.{name}.bodies", f"unknown body '{x}'")


class Thermal(Strict):
    """Thermal expansion of a cable run (per degree) and of the structure that holds its
    pulleys, the rig ``reference`` temperature, and the ``temperature`` the analyses take
    (default the reference; ``aerolink loads --temperature`` sets it)."""

    cable: Num
    structure: Num
    reference: Num
    temperature: Num | None = None


class Cable(Strict):
    """A cable run (:mod:`aerolink.cables`): ``route`` [start point, pulley, ..., end point];
    an end point on the circle of the next pulley and on its body is anchored there (a
    quadrant, sector or drum end).  ``ea`` is the axial rigidity (force), ``pretension``
    the rig tension at the design position and reference temperature (force),
    ``strength`` the breaking strength (force, for the margin), ``senses`` the wrap
    sense (+1 or -1 about the pulley's axis, running from start to end) of a pulley
    whose side the route's shape does not tell.  Tension-only: N = pretension + ea (L -
    L_rig) / L_rig + ea (alpha_s - alpha_c) (theta - theta0), 0 where that is negative."""

    type: Literal["cable"]
    route: tuple[Name, ...] = Field(min_length=2)
    ea: PosNum
    pretension: float = Field(ge=0.0)
    thermal: Thermal | None = None
    strength: PosNum | None = None
    senses: dict[Name, Literal[1, -1]] = Field(default_factory=dict)


def _check_cable(model, name, el) -> None:
    """Nothing here: :func:`aerolink.cables.check_cables` checks a cable's route (its
    points and the model's pulleys) and places it, once the other references are known."""



# ---- the kinds ------------------------------------------------------------------------

def _points(cm, el):
    return cm.point_names.index(el.between[0]), cm.point_names.index(el.between[1])


def spring_state(model, cm, name, el, conf: Configuration):
    """Length l (N,), its rate (N,) and free length of a spring; SolveError where its
    points coincide (no line of action)."""
    p, r = _points(cm, el)
    d = conf.X[:, p] - conf.X[:, r]
    L = np.linalg.norm(d, axis=1)
    if np.any(L <= 1e-12 * model.size()):
        raise SolveError(f"elements.{name}: the spring's points {el.between[0]} and {el.between[1]} coincide "
                         "at a sample, so its force has no line of action", name)
    Ld = np.einsum("Ni,Ni->N", d, conf.vel[:, p] - conf.vel[:, r]) / L
    L0 = el.free_length if el.free_length is not None else model.design_distance(*el.between)
    return L, Ld, L0


def spring_tension(model, cm, name, el, conf: Configuration) -> np.ndarray:
    """Tension (N,) of a spring, force unit, tension positive."""
    L, Ld, L0 = spring_state(model, cm, name, el, conf)
    return el.stiffness * (L - L0) + el.damping * Ld + el.preload


def _spring(model, cm, name, el, conf):
    L, Ld, L0 = spring_state(model, cm, name, el, conf)
    p, r = _points(cm, el)
    return pair(cm, conf, p, r, el.stiffness * (L - L0) + el.damping * Ld + el.preload), el.damping * Ld * Ld


def _spring_energy(model, cm, name, el, conf):
    L, _, L0 = spring_state(model, cm, name, el, conf)
    return 0.5 * el.stiffness * (L - L0) ** 2 + el.preload * (L - model.design_distance(*el.between))


def torsion_deflection(model, cm, el, q) -> np.ndarray:
    """x (N,) of a torsion spring, kernel units: q - neutral less half the free play each way."""
    j = cm.coordinates.index(el.coordinate)
    s = model.angle_scale() if cm.is_angle[j] else 1.0
    x = q[:, j] - el.neutral * s
    return np.sign(x) * np.maximum(np.abs(x) - 0.5 * el.free_play * s, 0.0)


def _torsion(model, cm, name, el, conf):
    j = cm.coordinates.index(el.coordinate)
    x = torsion_deflection(model, cm, el, conf.q)
    qd = conf.qd[:, j]
    return joint(cm, conf, j, -el.stiffness * x - el.damping * qd), el.damping * qd ** 2


def _torsion_energy(model, cm, name, el, conf):
    return 0.5 * el.stiffness * torsion_deflection(model, cm, el, conf.q) ** 2


def _jl_inv(th):
    """Inverse of the left Jacobian of SO(3) at rotation vectors th (N, 3): (N, 3, 3),
    d theta = J^-1 d phi for a small rotation d phi applied on the left."""
    a = np.linalg.norm(th, axis=1)
    K = np.zeros((len(th), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -th[:, 2], th[:, 1], -th[:, 0]
    K -= np.transpose(K, (0, 2, 1))
    small = a < 1e-4
    safe = np.where(small, 1.0, a)
    c = np.where(small, 1.0 / 12.0 + a * a / 720.0,
                 1.0 / safe ** 2 - (1.0 + np.cos(safe)) / (2.0 * safe * np.sin(safe)))
    return np.eye(3) - 0.5 * K + c[:, None, None] * K @ K


def bushing_state(cm, model, el, R, t, V):
    """A bushing's state at N configurations: body indices (A, B; -1 for the ground),
    B's point (N, 3), deflection x = (u, theta) (N, 6) and its rate (N, 6) in A's
    axes, A's rotation (N, 3, 3) and J_l^-1(theta) (N, 3, 3)."""
    from scipy.spatial.transform import Rotation

    N = R.shape[0]
    index = {b: i for i, b in enumerate(cm.body_names)} | {model.ground: -1}
    ia, ib = index[el.bodies[0]], index[el.bodies[1]]

    def frame(i):
        if i < 0:
            return np.broadcast_to(np.eye(3), (N, 3, 3)), np.zeros((N, 3)), np.zeros((N, 3)), np.zeros((N, 3))
        return R[:, i], t[:, i], V[:, i, :3], V[:, i, 3:]

    (Ra, ta, wa, va), (Rb, tb, wb, vb) = frame(ia), frame(ib)
    P = np.asarray(el.at, dtype=float)
    xa, xb = Ra @ P + ta, Rb @ P + tb
    u = np.einsum("Nji,Nj->Ni", Ra, xb - xa)
    th = Rotation.from_matrix(np.einsum("Nji,Njk->Nik", Ra, Rb)).as_rotvec()
    Jinv = _jl_inv(th)
    ud = np.einsum("Nji,Nj->Ni", Ra, (vb + np.cross(wb, xb)) - (va + np.cross(wa, xb)))
    thd = np.einsum("Nij,Nkj,Nk->Ni", Jinv, Ra, wb - wa)
    return ia, ib, xb, np.hstack([u, th]), np.hstack([ud, thd]), Ra, Jinv


def _bushing(model, cm, name, el, conf):
    ia, ib, xb, x, xd, Ra, Jinv = bushing_state(cm, model, el, conf.R, conf.t, conf.V)
    C = np.asarray(el.damping)
    f = x @ np.asarray(el.stiffness).T + xd @ C.T
    F = np.einsum("Nij,Nj->Ni", Ra, f[:, :3])
    M = np.einsum("Nij,Nkj,Nk->Ni", Ra, Jinv, f[:, 3:])
    return [Wrench(ib, xb, -F, -M), Wrench(ia, xb, F, M)], np.einsum("Ni,ij,Nj->N", xd, C, xd)


def _bushing_energy(model, cm, name, el, conf):
    x = bushing_state(cm, model, el, conf.R, conf.t, np.zeros_like(conf.V))[3]
    return 0.5 * np.einsum("Ni,ij,Nj->N", x, np.asarray(el.stiffness), x)


def _spring_kernel(model, cm, el):
    p, r = _points(cm, el)
    Ldes = model.design_distance(*el.between)
    free = el.free_length if el.free_length is not None else Ldes
    return layout.SPRINGS_I, [p, r], layout.SPRINGS_F, [el.stiffness, el.damping, free, el.preload, Ldes]


def _torsion_kernel(model, cm, el):
    j = cm.coordinates.index(el.coordinate)
    s = model.angle_scale() if cm.is_angle[j] else 1.0
    return layout.TORSIONS_I, [j], layout.TORSIONS_F, [el.stiffness, el.damping, el.neutral * s, 0.5 * el.free_play * s]


def _bushing_kernel(model, cm, el):
    index = {b: i for i, b in enumerate(cm.body_names)}
    return (layout.BUSHINGS_I, [index.get(x, -1) for x in el.bodies], layout.BUSHINGS_F,
            list(el.at) + list(np.ravel(el.stiffness)) + list(np.ravel(el.damping)))


def coupler_twist(model, cm, el, q):
    """(x, ratio, ja, jb) of a coupler spring at coordinates q (N, n), kernel units: the twist
    x = q_b - ratio q_a (N,) and the ratio in kernel units."""
    ja, jb = (cm.coordinates.index(b) for b in el.between)
    sa, sb = (model.angle_scale() if cm.is_angle[j] else 1.0 for j in (ja, jb))
    r = el.ratio * sb / sa
    return q[:, jb] - r * q[:, ja], r, ja, jb


def _coupler_spring(model, cm, name, el, conf):
    x, r, ja, jb = coupler_twist(model, cm, el, conf.q)
    xd = conf.qd[:, jb] - r * conf.qd[:, ja]
    tau = -el.stiffness * x - el.damping * xd
    return joint(cm, conf, jb, tau) + joint(cm, conf, ja, -r * tau), el.damping * xd * xd


def _coupler_spring_energy(model, cm, name, el, conf):
    return 0.5 * el.stiffness * coupler_twist(model, cm, el, conf.q)[0] ** 2


def _cable(model, cm, name, el, conf):
    from . import cables

    return cables.wrenches(model, cm, name, conf), np.zeros(conf.q.shape[0])


def _cable_energy(model, cm, name, el, conf):
    from . import cables

    return cables.energy(model, cm, name, conf)


@dataclass(frozen=True)
class Kind:
    """One kind of force element: its ``schema`` (the pydantic class of its
    ``elements:`` entry), the ``check(model, name, el)`` of its references against
    the model (ModelError at ``elements.<name>...``), its wrenches and dissipated
    power ``wrenches(model, cm, name, el, conf) -> (list of Wrench, (N,))``, its
    potential ``energy(model, cm, name, el, conf) -> (N,)``, its parameters for the
    compiled reduced equations ``kernel(model, cm, el) -> (integer section, its row,
    float section, its row)`` (the sections of :mod:`aerolink._layout`, whose laws
    :func:`aerolink._kernels.equations` evaluates), and the routes that take it."""

    schema: type
    check: object
    wrenches: object
    energy: object
    kernel: object
    routes: frozenset = frozenset(ROUTES)


KINDS = {
    "spring": Kind(Spring, _check_spring, _spring, _spring_energy, _spring_kernel),
    "torsion_spring": Kind(TorsionSpring, _check_torsion, _torsion, _torsion_energy, _torsion_kernel),
    "bushing": Kind(Bushing, _check_bushing, _bushing, _bushing_energy, _bushing_kernel),
    "cable": Kind(Cable, _check_cable, _cable, _cable_energy, None, frozenset({"statics", "inverse", "general"})),
    "coupler_spring": Kind(CouplerSpring, _check_coupler_spring, _coupler_spring, _coupler_spring_energy, None,
                           frozenset({"statics", "inverse", "general"})),
}
"""The element kinds (``type`` of an ``elements:`` entry): the only list of them."""


def check_elements(model) -> None:
    """Each element's cross-check, in file order (the model's validation calls it)."""
    for name, el in model.elements.items():
        KINDS[el.type].check(model, name, el)


def check_route(model, route: str) -> None:
    """ModelError at ``elements.<name>`` for the first element the route cannot take."""
    for name, el in model.elements.items():
        kind = KINDS.get(el.type)
        if kind is None or route not in kind.routes:
            raise ModelError(f"elements.{name}", f"a {el.type} is not supported by the {route} route")


def element_wrenches(model, cm, conf: Configuration):
    """Every element's wrenches at N configurations, and the total damping power (N,)."""
    out, power = [], np.zeros(conf.q.shape[0])
    for name, el in model.elements.items():
        w, p = KINDS[el.type].wrenches(model, cm, name, el, conf)
        out += w
        power = power + p
    return out, power


def element_potential(model, cm, conf: Configuration) -> np.ndarray:
    """Sum of the elements' potentials (N,), force x length."""
    E = np.zeros(conf.q.shape[0])
    for name, el in model.elements.items():
        E = E + KINDS[el.type].energy(model, cm, name, el, conf)
    return E


def spring_tensions(model, cm, conf: Configuration) -> dict:
    """{spring: (N,)} tension positive, force unit (dampers included at the rates)."""
    return {name: spring_tension(model, cm, name, el, conf)
            for name, el in model.elements.items() if el.type == "spring"}


# ---- gravity --------------------------------------------------------------------------

def inertia_unit(model) -> float:
    """Mass x length / s^2 in the model's units, in its force unit."""
    u = model.units
    return MASS_UNITS[u.mass] * LENGTH_UNITS[u.length] / FORCE_UNITS[u.force]


def gravity_vector(model) -> np.ndarray:
    """The model's gravity (3,), model length per s^2 (zero without one)."""
    return np.zeros(3) if model.gravity is None else np.asarray(model.gravity, dtype=float)


def mass_properties(model, cm) -> list:
    """(body index, mass, centre of mass, inertia about it (3, 3)) of every body with
    mass, a rod's mass lumped half at each end (parallel-axis theorem)."""
    index = {b: i for i, b in enumerate(cm.body_names)}
    props = {}
    for name, b in model.bodies.items():
        if b.mass is not None:
            I = np.zeros((3, 3)) if b.inertia is None else np.array(
                [[b.inertia[0], b.inertia[3], b.inertia[4]], [b.inertia[3], b.inertia[1], b.inertia[5]],
                 [b.inertia[4], b.inertia[5], b.inertia[2]]])
            props[name] = (b.mass, np.asarray(b.com, dtype=float), I)
    for rod in model.constraints.values():
        if rod.type != "rod" or rod.mass is None:
            continue
        for p in rod.between:
            body = model.points[p].body
            if body == model.ground:
                continue
            x = np.asarray(model.points[p].at, dtype=float)
            props[body] = with_point_mass(*props.get(body, (0.0, x, np.zeros((3, 3)))), 0.5 * rod.mass, x)
    return [(index[b], m, c, I) for b, (m, c, I) in props.items()]


def with_point_mass(mass, com, inertia, m, x):
    """(mass, centre of mass, inertia about it in global axes) of a body (`com` None for a
    massless one) with a point mass m added at x (parallel-axis theorem)."""
    x = np.asarray(x, dtype=float)
    c0 = x if com is None else np.asarray(com, dtype=float)
    total = mass + m
    c = (mass * c0 + m * x) / total

    def shift(mass, r):
        return mass * (r @ r * np.eye(3) - np.outer(r, r))

    return total, c, np.asarray(inertia, dtype=float) + shift(mass, c0 - c) + shift(m, x - c)


def centres_of_mass(bodies, conf: Configuration) -> list:
    """(N, 3) centre of mass of each entry of `bodies` (mass_properties)."""
    return [np.einsum("Nij,j->Ni", conf.R[:, b], c) + conf.t[:, b] for b, _, c, _ in bodies]


def gravity_wrenches(model, bodies, conf: Configuration) -> list:
    """Weight of each body with mass at its centre of mass, force unit."""
    g = inertia_unit(model) * gravity_vector(model)
    N = conf.q.shape[0]
    return [Wrench(b, x, np.broadcast_to(m * g, (N, 3)), np.zeros((N, 3)))
            for (b, m, _, _), x in zip(bodies, centres_of_mass(bodies, conf))]


def gravity_potential(model, bodies, conf: Configuration) -> np.ndarray:
    """Gravity's potential (N,), force x length, from the design position."""
    g = inertia_unit(model) * gravity_vector(model)
    E = np.zeros(conf.q.shape[0])
    for (_, m, c, _), x in zip(bodies, centres_of_mass(bodies, conf)):
        E = E - m * (x - c) @ g
    return E
