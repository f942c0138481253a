"""The linkage model: immutable, validated data.

A model is a tree of bodies, each hanging on its parent (the ground or another
body) by one tree joint, of a kind of :mod:`aerolink.joints` (revolute,
prismatic, fixed, universal, cylindrical, planar, spherical, free); hard points
on bodies; loop closures of :mod:`aerolink.constraints` between points (or, a
coupler, between two coordinates); and drivers that prescribe a coordinate or a
rod's length.  This is the MBS-min
description of the seed paper: every body that turns about a fixed axis has
one angle, a rod with ball joints at both ends is one distance equation.

Conventions
-----------
- Coordinates are zero at the design position, where every body frame
  coincides with the global frame (the paper's GRF and BRF), so points, joint
  origins and axes are all given in global coordinates at the design position.
- Lengths are in ``units.length`` (mm, m, in), angles in ``units.angle``
  (deg, rad), times in s, frequencies in Hz.
- Names (bodies and the ground, points, constraints, drivers, surfaces, loads,
  elements) are identifiers: a letter, then letters, digits, ``_`` and ``-``,
  so that they read the same in a dotted location, a response column and a
  YAML file.
- A rod driver's value is the rod's extension from its nominal length (its
  ``length``, or the design distance), so every driver is zero at the design
  position.

Build a model with :func:`model_from_dict`, :class:`ModelBuilder`, or
:func:`aerolink.load` from a YAML file.  Every mistake raises
:class:`~aerolink.errors.ModelError` naming its location.
"""
from __future__ import annotations

import math

from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import Field, PrivateAttr, ValidationError, field_validator, model_validator

from ._schema import Axis, CoordinateName, FrozenDict, Name, Num, PosNum, Strict, Vec3, check_table, show
from .constraints import KINDS as CONSTRAINT_KINDS, Constraint, Rod
from .elements import KINDS as ELEMENT_KINDS, check_elements
# the element kinds' schemas, where they were defined before aerolink.elements held them
from .elements import (Bushing as Bushing, Cable as Cable, CouplerSpring as CouplerSpring, Matrix6 as Matrix6,
                       Spring as Spring, Thermal as Thermal, TorsionSpring as TorsionSpring)
from .errors import ModelError
from .joints import KINDS as JOINT_KINDS, Joint
from .motion import Motion
from .shapes import KINDS as SHAPE_KINDS, Shape, check_shapes
from .units import ANGLE_UNITS


class Units(Strict):
    length: Literal["mm", "m", "in"] = "mm"
    angle: Literal["deg", "rad"] = "deg"
    force: Literal["N", "lbf"] = "N"
    mass: Literal["kg", "lb"] = "kg"


class Geometry(Strict):
    """Solids of a STEP file (:mod:`aerolink.cad`): ``file`` relative to the model file,
    ``solid`` a product name, a 1-based index in file order, or a list of them (default:
    every solid of the file), and ``density`` (model mass per model length^3) for the
    mass properties of a body that gives no ``mass``."""

    file: str = Field(min_length=1)
    solid: Union[Name, Annotated[int, Field(ge=1)], list[Union[Name, Annotated[int, Field(ge=1)]]], None] = None
    density: PosNum | None = None


class Body(Strict):
    """A body on its tree joint, with optional mass properties: ``mass``, centre of
    mass ``com`` (global, design position) and ``inertia`` about the centre of
    mass, global axes at the design position, ``[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]``
    (mass x length^2; the tensor's entries, ``Ixy = -integral x y dm``).  A body
    without a mass is massless, unless its ``geometry`` gives a density: then the
    mass properties are those of its solids."""

    joint: Joint
    mass: PosNum | None = None
    com: Vec3 | None = None
    inertia: tuple[Num, Num, Num, Num, Num, Num] | None = None
    geometry: Geometry | None = None

    @field_validator("inertia", mode="before")
    @classmethod
    def _six(cls, v):
        if v is not None and (not isinstance(v, (list, tuple)) or len(v) != 6):
            raise ValueError(f"must be [Ixx, Iyy, Izz, Ixy, Ixz, Iyz], got {show(v)}")
        return tuple(v) if v is not None else v

    @model_validator(mode="after")
    def _mass_properties(self):
        if self.mass is None and (self.com is not None or self.inertia is not None):
            raise ValueError("'com' and 'inertia' need a 'mass'")
        if self.mass is not None and self.com is None:
            raise ValueError("a body with a 'mass' needs its centre of mass 'com'")
        if self.inertia is not None:
            I = np.array([[self.inertia[0], self.inertia[3], self.inertia[4]],
                          [self.inertia[3], self.inertia[1], self.inertia[5]],
                          [self.inertia[4], self.inertia[5], self.inertia[2]]])
            if np.linalg.eigvalsh(I).min() < -1e-12 * max(abs(I).max(), 1e-300):
                raise ValueError("the inertia tensor must be positive semi-definite")
        return self


class Point(Strict):
    """A hard point fixed to ``body`` (or to the ground), global position ``at``."""

    body: Name
    at: Vec3


class HingeTable(Strict):
    """Hinge moment against deflection (model angle unit), linearly interpolated."""

    deflection: tuple[Num, ...] = Field(min_length=2)
    moment: tuple[Num, ...] = Field(min_length=2)

    @model_validator(mode="after")
    def _check(self):
        check_table(self.deflection, self.moment, "deflection", "moment")
        return self


class HingeMoment(Strict):
    """A surface's hinge moment, positive pushing the trailing edge down, in
    force x model length.  Exactly one form:

    - ``constant: H``;
    - ``table: {deflection: [...], moment: [...]}``;
    - coefficients per radian: ``H = q S c (ch0 + ch_alpha alpha + ch_delta delta)``
      with dynamic pressure ``q`` (force per model length squared), area ``S``,
      chord ``c`` and angle of attack ``alpha`` (model angle unit).
    """

    constant: Num | None = None
    table: HingeTable | None = None
    ch0: Num | None = None
    ch_alpha: Num | None = None
    ch_delta: Num | None = None
    q: PosNum | None = None
    S: PosNum | None = None
    c: PosNum | None = None
    alpha: Num = 0.0

    @model_validator(mode="after")
    def _one_form(self):
        coeffs = [self.ch0, self.ch_alpha, self.ch_delta, self.q, self.S, self.c]
        forms = [self.constant is not None, self.table is not None, any(x is not None for x in coeffs)]
        if sum(forms) != 1:
            raise ValueError("needs exactly one of 'constant', 'table', or the coefficients ch0, ch_alpha, "
                             "ch_delta with q, S, c")
        if forms[2] and (self.q is None or self.S is None or self.c is None or self.ch_delta is None):
            raise ValueError("the coefficient form needs ch_delta, q, S and c (ch0, ch_alpha, alpha default to 0)")
        return self


class Pulley(Strict):
    """A pulley, quadrant, sector or drum that cables wrap: a circle of ``radius`` about
    ``axis`` through ``center`` (global, design position), fixed to ``body`` (the ground
    or a moving body, which it turns with); ``friction`` is the coefficient mu of the
    capstan law T_tight / T_slack = exp(mu wrap) for a cable sliding over it."""

    body: Name
    center: Vec3
    axis: Axis
    radius: PosNum
    friction: float = Field(0.0, ge=0.0)


Element = Annotated[Union[tuple(k.schema for k in ELEMENT_KINDS.values())], Field(discriminator="type")]
"""An ``elements:`` entry: one of the kinds of :data:`aerolink.elements.KINDS`, by its ``type``."""


class Initial(Strict):
    """Initial value and rate of an independent coordinate, model units."""

    q: Num = 0.0
    qd: Num = 0.0


class Surface(Strict):
    """A control surface: its body, trailing-edge point and hinge moment."""

    body: Name
    trailing_edge: Name
    hinge_moment: HingeMoment


class PerInput(Strict):
    """Part of a load proportional to a driver's value (per model unit of it)."""

    driver: Name
    force: Vec3 | None = None
    torque: Vec3 | None = None


class Load(Strict):
    """A force (at ``point``) and/or torque on ``body``, global components, plus
    an optional part per unit of a driver's value (e.g. a trim spring)."""

    body: Name
    point: Name | None = None
    force: Vec3 | None = None
    torque: Vec3 | None = None
    per_input: PerInput | None = None

    @model_validator(mode="after")
    def _something(self):
        parts = [self.force, self.torque] + ([self.per_input.force, self.per_input.torque] if self.per_input else [])
        if all(p is None for p in parts):
            raise ValueError("needs a 'force' or a 'torque' (or a per_input one)")
        has_force = self.force is not None or (self.per_input is not None and self.per_input.force is not None)
        if has_force and self.point is None:
            raise ValueError("a force needs the 'point' it acts at")
        return self


class Driver(Strict):
    """Prescribes a tree-joint coordinate (``coordinate: <body>``) or a rod's
    extension (``constraint: <rod>``, a linear actuator) by a motion law."""

    coordinate: CoordinateName | None = None
    constraint: Name | None = None
    motion: Motion
    force: Motion | None = None
    """Effort law for forward dynamics (torque or pushing force against time); a
    driver without one leaves its coordinate free in forward dynamics."""

    @model_validator(mode="after")
    def _one_target(self):
        if (self.coordinate is None) == (self.constraint is None):
            raise ValueError("needs exactly one of 'coordinate: <body>' or 'constraint: <rod>'")
        return self

    @property
    def target(self) -> str:
        return self.coordinate if self.coordinate is not None else self.constraint  # type: ignore[return-value]


class Model(Strict):
    """A validated, immutable linkage model.  See the module docstring."""

    name: str = ""
    units: Units = Units()
    ground: Name = "ground"
    bodies: dict[Name, Body]
    points: dict[Name, Point] = Field(default_factory=FrozenDict)
    constraints: dict[Name, Constraint] = Field(default_factory=FrozenDict)
    drivers: dict[Name, Driver] = Field(default_factory=FrozenDict)
    up: Axis = (0.0, 0.0, 1.0)
    surfaces: dict[Name, Surface] = Field(default_factory=FrozenDict)
    loads: dict[Name, Load] = Field(default_factory=FrozenDict)
    gravity: Vec3 | None = None
    elements: dict[Name, Element] = Field(default_factory=FrozenDict)
    pulleys: dict[Name, Pulley] = Field(default_factory=FrozenDict)
    initial: dict[CoordinateName, Initial] = Field(default_factory=FrozenDict)
    shapes: dict[Name, Shape] = Field(default_factory=FrozenDict)
    """Visual shapes (:mod:`aerolink.shapes`): drawn in the report, read by no analysis."""
    ground_geometry: Geometry | None = None
    """The structure's solids (:mod:`aerolink.cad`), fixed to the ground."""
    _cables: dict = PrivateAttr(default_factory=dict)
    """{cable: aerolink.cables.Placed}, filled once by the validation."""
    _mass_sources: dict = PrivateAttr(default_factory=dict)
    """{body: where its mass properties came from}, where a body has geometry (aerolink.cad.resolve)."""

    @model_validator(mode="after")
    def _cross_check(self):
        _check_references(self)
        check_shapes(self)
        from .cables import check_cables

        object.__setattr__(self, "constraints", check_cables(self))
        object.__setattr__(self, "drivers", _expressions_in_radians(self))
        for field in ("bodies", "points", "constraints", "drivers", "surfaces", "loads", "elements", "initial",
                      "shapes", "pulleys"):
            object.__setattr__(self, field, FrozenDict(getattr(self, field)))
        return self

    # ---- lookups -------------------------------------------------------------
    def body_order(self) -> tuple[str, ...]:
        """Body names with every parent before its children (file order otherwise)."""
        order: list[str] = []
        placed = {self.ground}
        pending = list(self.bodies)
        while pending:
            for name in pending:
                if self.bodies[name].joint.parent in placed:
                    order.append(name)
                    placed.add(name)
                    pending.remove(name)
                    break
        return tuple(order)

    def coordinate_table(self) -> dict[str, tuple[str, bool]]:
        """{coordinate: (its body, True for an angle)}, in body order.  A joint with
        one coordinate names it after its body; one with several, ``<body>.<name>``
        (see :mod:`aerolink.joints`)."""
        out = {}
        for b in self.body_order():
            k = JOINT_KINDS[self.bodies[b].joint.type]
            out |= {c: (b, a) for c, a in zip(k.coordinates(b), k.angle)}
        return out

    def coordinates(self) -> tuple[str, ...]:
        """Names of the tree-joint coordinates, in body order."""
        return tuple(self.coordinate_table())

    def coordinate_is_angle(self, coordinate: str) -> bool:
        return self.coordinate_table()[coordinate][1]

    def check_coordinate(self, name, location: str) -> str:
        """`name` if it is a coordinate of the model; otherwise ModelError at `location`."""
        table = self.coordinate_table()
        if name not in table:
            if name in self.bodies:
                k = JOINT_KINDS[self.bodies[name].joint.type]
                what = ("has a fixed joint, which has no coordinate" if not k.names else
                        f"has a {k.type} joint, whose coordinates are {', '.join(k.coordinates(name))}")
                raise ModelError(location, f"body '{name}' {what}")
            raise ModelError(location, f"unknown coordinate '{name}' (the model has {', '.join(table) or 'none'})")
        return name

    def check_coupled(self, bodies, location: str) -> None:
        """The bodies of a coupler (a closure or a coupler spring): each on a joint of one
        coordinate, two different ones; otherwise ModelError at `location`."""
        for b in bodies:
            if b not in self.bodies:
                raise ModelError(location, f"unknown body '{b}'" +
                                 (" (the ground has no coordinate)" if b == self.ground else ""))
            k = JOINT_KINDS[self.bodies[b].joint.type]
            if len(k.names) != 1:
                raise ModelError(location, f"'{b}' is on a {k.type} joint; a coupler joins two joints of one "
                                 "coordinate each")
        if len(bodies) == 2 and bodies[0] == bodies[1]:
            raise ModelError(location, "couples a body to itself")

    def rod_length(self, name: str) -> float:
        """Nominal length of a rod: its ``length`` or the design distance."""
        rod = self.constraints[name]
        if not isinstance(rod, Rod):
            raise ModelError(f"constraints.{name}", "is not a rod")
        return rod.length if rod.length is not None else self.design_distance(*rod.between)

    def design_distance(self, p: str, q: str) -> float:
        return float(np.linalg.norm(np.subtract(self.points[p].at, self.points[q].at)))

    def size(self) -> float:
        """Characteristic size: diagonal of the box around every point and joint origin
        (where they all coincide: their distance from the global origin, else 1)."""
        pts = [p.at for p in self.points.values()]
        pts += [b.joint.origin for b in self.bodies.values() if getattr(b.joint, "origin", None) is not None]
        if not pts:
            return 1.0
        a = np.asarray(pts)
        with np.errstate(over="ignore", invalid="ignore"):          # inf for absurd coordinates
            box = float(np.linalg.norm(a.max(axis=0) - a.min(axis=0)))
            far = float(np.abs(a).max())
        # one point (or all in one place): its distance from the origin, else one model unit
        return box if box > 1e-9 * far else (far if far > 0 else 1.0)

    def angle_scale(self) -> float:
        """Radians per model angle unit."""
        return ANGLE_UNITS[self.units.angle]

    def driver_is_angle(self, name: str) -> bool:
        d = self.drivers[name]
        return d.coordinate is not None and self.coordinate_is_angle(d.coordinate)

    def check_driver(self, name, location: str = "driver") -> str:
        """`name` if the model has that driver; otherwise ModelError at `location`,
        listing the drivers it has."""
        if name not in self.drivers:
            raise ModelError(location, f"unknown driver '{name}' (the model has {', '.join(self.drivers) or 'none'})")
        return name

    def driver_unit(self, name: str) -> str:
        """Unit of a driver's value: the angle unit for a revolute coordinate, else the length unit."""
        return self.units.angle if self.driver_is_angle(name) else self.units.length

    def driver_scale(self, name: str) -> float:
        """Kernel units (rad or length) per model unit of a driver's value."""
        return self.angle_scale() if self.driver_is_angle(name) else 1.0

    def mass_report(self) -> dict:
        """{body: {mass, com, inertia, source}} for every body: model units, the inertia
        [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass (global axes, design
        position; None where not given), and where they came from: ``explicit`` (the model
        file), the solids of a STEP file (aerolink.cad) or ``none (massless)``."""
        out = {}
        for name, b in self.bodies.items():
            source = self._mass_sources.get(name) or ("explicit" if b.mass is not None else "none (massless)")
            out[name] = {"mass": b.mass or 0.0, "com": list(b.com) if b.com is not None else None,
                         "inertia": list(b.inertia) if b.inertia is not None else None, "source": source}
        return out

    @property
    def has_geometry(self) -> bool:
        """Whether a body, or the ground, has CAD geometry (aerolink.cad)."""
        return self.ground_geometry is not None or any(b.geometry is not None for b in self.bodies.values())

    def mass_from_solids(self, body: str) -> bool:
        """True where the body's mass properties came from its solids (aerolink.cad), not the file."""
        return self._mass_sources.get(body, "").startswith("solids ")

    def to_dict(self) -> dict[str, Any]:
        """Plain data, as in a model file (round-trips through :func:`model_from_dict`): without
        the mass properties a body's solids gave (its geometry's density gives them again)."""
        data = _plain(self.model_dump(by_alias=True, exclude_none=True))
        for b in self._mass_sources:
            if self.mass_from_solids(b):
                for key in ("mass", "com", "inertia"):
                    data["bodies"][b].pop(key, None)
        return data


def _plain(v):
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _expressions_in_radians(m: Model) -> dict:
    """The drivers, an expression motion of an angle read in radians (``D`` for degrees, as in
    ADAMS) whatever the model's angle unit: the law scaled to the model unit."""
    out = dict(m.drivers)
    k = m.angle_scale()
    for name, d in m.drivers.items():
        # once: a model validated again from these drivers keeps them (their law is scaled already)
        if d.motion.type == "expression" and k != 1.0 and m.driver_is_angle(name) and d.motion._factor == 1.0:
            out[name] = d.model_copy(update={"motion": d.motion.scaled(1.0 / k)})
    return out


def _check_references(m: Model) -> None:
    size = m.size()
    if not math.isfinite(size):
        raise ModelError("points", "the coordinates are too large: the size of the model overflows floating point")
    if not m.bodies:
        raise ModelError("bodies", "the model needs at least one moving body")
    if m.ground in m.bodies:
        raise ModelError(f"bodies.{m.ground}", f"redefines the ground '{m.ground}'")
    for name, body in m.bodies.items():
        parent = body.joint.parent
        if parent != m.ground and parent not in m.bodies:
            raise ModelError(f"bodies.{name}.joint.parent", f"unknown body '{parent}'")
        if parent == name:
            raise ModelError(f"bodies.{name}.joint.parent", "a body cannot be its own parent")
    for name in m.bodies:  # walk up: a cycle never reaches the ground
        seen = [name]
        cur = m.bodies[name].joint.parent
        while cur != m.ground:
            if cur in seen:
                raise ModelError(f"bodies.{name}.joint.parent", "the body tree has a cycle: " + " -> ".join(seen + [cur]))
            seen.append(cur)
            cur = m.bodies[cur].joint.parent
    owner: dict[str, str] = {m.ground: "the ground"} | {b: "a body" for b in m.bodies}
    for section in ("points", "constraints", "drivers", "surfaces", "loads", "elements", "pulleys"):
        for name in getattr(m, section):
            if name in owner:
                raise ModelError(f"{section}.{name}", f"the name is already used by {owner[name]}; names must be unique in a model")
            owner[name] = f"a {section[:-1]}"
    for name, pt in m.points.items():
        if pt.body != m.ground and pt.body not in m.bodies:
            raise ModelError(f"points.{name}.body", f"unknown body '{pt.body}'")
    for name, c in m.constraints.items():
        _check_constraint(m, name, c, size)
    targets: dict[str, str] = {}
    for name, d in m.drivers.items():
        if d.coordinate is not None:
            loc = f"drivers.{name}.coordinate"
            m.check_coordinate(d.coordinate, loc)
        else:
            loc = f"drivers.{name}.constraint"
            if d.constraint not in m.constraints:
                raise ModelError(loc, f"unknown constraint '{d.constraint}'")
            if m.constraints[d.constraint].type != "rod":
                raise ModelError(loc, f"'{d.constraint}' is a {m.constraints[d.constraint].type} constraint; only a rod's length can be driven")
        if d.target in targets:
            raise ModelError(loc, f"'{d.target}' is already driven by '{targets[d.target]}'")
        targets[d.target] = name
    for name, s in m.surfaces.items():
        loc = f"surfaces.{name}"
        if s.body not in m.bodies:
            raise ModelError(f"{loc}.body", f"unknown body '{s.body}'")
        if not JOINT_KINDS[m.bodies[s.body].joint.type].hinge:
            raise ModelError(f"{loc}.body", f"'{s.body}' must turn on a revolute tree joint (its hinge)")
        if s.trailing_edge not in m.points:
            raise ModelError(f"{loc}.trailing_edge", f"unknown point '{s.trailing_edge}'")
        if m.points[s.trailing_edge].body != s.body:
            raise ModelError(f"{loc}.trailing_edge", f"point '{s.trailing_edge}' is not on '{s.body}'")
        j = m.bodies[s.body].joint
        u = np.asarray(j.axis) / np.linalg.norm(j.axis)
        r = np.subtract(m.points[s.trailing_edge].at, j.origin)
        lever = np.cross(u, r)
        if np.linalg.norm(lever) <= 1e-9 * size:
            raise ModelError(f"{loc}.trailing_edge", "lies on the hinge axis")
        up = np.asarray(m.up) / np.linalg.norm(m.up)
        if abs(lever @ up) < 1e-6 * np.linalg.norm(lever):
            raise ModelError(f"{loc}.trailing_edge", "moves horizontally (normal to 'up') as the surface turns, "
                             "so up and down cannot be told apart; check 'up' and the hinge axis")
    check_elements(m)
    for name in m.initial:
        rod_driver = name in m.drivers and m.drivers[name].constraint is not None
        if not rod_driver:
            m.check_coordinate(name, f"initial.{name}")
    for name, ld in m.loads.items():
        loc = f"loads.{name}"
        if ld.body != m.ground and ld.body not in m.bodies:
            raise ModelError(f"{loc}.body", f"unknown body '{ld.body}'")
        if ld.point is not None:
            if ld.point not in m.points:
                raise ModelError(f"{loc}.point", f"unknown point '{ld.point}'")
            if m.points[ld.point].body != ld.body:
                raise ModelError(f"{loc}.point", f"point '{ld.point}' is not on '{ld.body}'")
        if ld.per_input is not None:
            m.check_driver(ld.per_input.driver, f"{loc}.per_input.driver")


def _check_constraint(m: Model, name: str, c, size: float) -> None:
    loc = f"constraints.{name}.between"
    if c.type == "coupler":
        m.check_coupled(c.between or (), loc)   # a circuit's bodies are checked with its cables (aerolink.cables)
        return
    p, q = c.between
    for x in (p, q):
        if x not in m.points:
            raise ModelError(loc, f"unknown point '{x}'")
    if p == q:
        raise ModelError(loc, "needs two different points")
    if m.points[p].body == m.points[q].body:
        raise ModelError(loc, f"both points are on '{m.points[p].body}', so the constraint removes nothing")
    d = np.subtract(m.points[q].at, m.points[p].at)
    dist = float(np.linalg.norm(d))
    if c.type == "rod":
        if c.length is None and dist <= 1e-9 * size:
            raise ModelError(loc, f"points {p} and {q} coincide, so the rod has no length; give 'length'")
    elif c.type in ("cylindrical", "translational"):
        u = np.asarray(c.axis, float) / np.linalg.norm(c.axis)
        off = float(np.linalg.norm(d - (d @ u) * u))
        if off > 1e-9 * size:
            raise ModelError(loc, f"point {q} must lie on the axis through {p} at the design position; it is "
                             f"{off:.6g} {m.units.length} off it")
    elif dist > 1e-9 * size:
        raise ModelError(loc, f"points {p} and {q} must coincide at the design position; they are {dist:.6g} {m.units.length} apart")


# ---- building models ---------------------------------------------------------------
_TAGS = set(JOINT_KINDS) | set(CONSTRAINT_KINDS) | set(SHAPE_KINDS) | set(ELEMENT_KINDS) | {
    "sine", "smooth_ramp", "table", "constant", "expression"}


def _location(loc: tuple) -> str:
    """Dotted path of a pydantic error location, without union tags."""
    parts = []
    for i, p in enumerate(loc):
        prev = loc[i - 1] if i else None
        tagged = prev in ("joint", "motion", "force") or (i == 2 and loc[0] in ("constraints", "elements", "shapes"))
        if tagged and p in _TAGS:
            continue
        if p == "[key]":   # a bad mapping key: the location ends with the key itself
            break
        parts.append(str(p))
    return ".".join(parts)


def _message(err: dict) -> str:
    kind = err["type"]
    if kind == "extra_forbidden":
        loc = err["loc"]
        if len(loc) >= 4 and loc[2] == "joint" and loc[-1] in ("min", "max", "restitution"):
            return f"unknown key for a {loc[3]} joint: stops (min, max, restitution) belong to revolute and prismatic joints"
        return "unknown key"
    if kind == "missing":
        return "missing required key"
    if kind == "union_tag_invalid":
        ctx = err.get("ctx", {})
        return f"unknown type {show(ctx.get('tag'))} (expected one of {ctx.get('expected_tags')})"
    if kind == "union_tag_not_found":
        return "missing required key 'type'"
    if kind == "literal_error":
        return f"{show(err['input'])} is not one of {err['ctx']['expected']}"
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return f"must be a mapping, got {type(err['input']).__name__}"
    if kind == "string_type":
        return f"must be a string, got {show(err['input'])}"
    if kind == "too_short":
        return f"needs at least {err['ctx']['min_length']} items"
    msg = err["msg"]
    return msg[len("Value error, "):] if msg.startswith("Value error, ") else msg


def error_from_validation(exc: ValidationError) -> ModelError:
    """The first error of a pydantic ValidationError, as a located ModelError."""
    # an unknown key is usually a misspelt one: report it before the key it then lacks
    err = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")[0]
    cause = err.get("ctx", {}).get("error")
    if isinstance(cause, ModelError):
        return cause
    extra = len(exc.errors()) - 1
    msg = _message(err) + (f" (and {extra} more error{'s' if extra > 1 else ''})" if extra else "")
    loc = _location(tuple(err["loc"]))
    if err["type"] in ("union_tag_invalid", "union_tag_not_found"):
        loc += ".type"
    return ModelError(loc, msg)


def model_from_dict(data: Any, base=None) -> Model:
    """Validate plain data (as read from a model file) into a :class:`Model`.  Geometry files
    are relative to base (default the working folder); bodies with geometry and a density get
    their mass properties from its solids (:func:`aerolink.cad.resolve`).

    Raises
    ------
    ModelError
        At the first problem, with its location.
    """
    model = validated(data)
    if not model.has_geometry:
        return model
    from .cad import resolve

    return resolve(model, base)


def validated(data: Any) -> Model:
    """The Model of plain data, validated (its geometry files are not read)."""
    if not isinstance(data, dict):
        raise ModelError("", f"a model must be a mapping at the top level, got {type(data).__name__}")
    try:
        return Model.model_validate(data)
    except ValidationError as exc:
        raise error_from_validation(exc) from None


class ModelBuilder:
    """Build a model in code, then :meth:`build` it (validated, immutable).

    Examples
    --------
    >>> b = ModelBuilder("crank", units={"length": "m"})
    >>> b.add_revolute("crank", origin=[0, 0, 0], axis=[0, 0, 1])
    >>> b.add_point("P", "crank", [1, 0, 0])
    """

    def __init__(self, name: str = "", units: dict | None = None, ground: str = "ground"):
        self._d: dict[str, Any] = {"name": name, "units": dict(units or {}), "ground": ground,
                                   "bodies": {}, "points": {}, "constraints": {}, "drivers": {},
                                   "surfaces": {}, "loads": {}}

    def _add(self, section: str, name: str, entry: dict) -> "ModelBuilder":
        if name in self._d[section]:
            raise ModelError(f"{section}.{name}", "is defined twice")
        self._d[section][name] = entry
        return self

    def add_revolute(self, body: str, origin, axis, parent: str | None = None, min=None, max=None):
        j = {"type": "revolute", "parent": parent or self._d["ground"], "origin": list(origin), "axis": list(axis)}
        return self._add("bodies", body, {"joint": j | _stops(min, max)})

    def add_prismatic(self, body: str, axis, parent: str | None = None, origin=None, min=None, max=None):
        j = {"type": "prismatic", "parent": parent or self._d["ground"], "axis": list(axis)}
        if origin is not None:
            j["origin"] = list(origin)
        return self._add("bodies", body, {"joint": j | _stops(min, max)})

    def add_fixed(self, body: str, parent: str | None = None):
        return self._add("bodies", body, {"joint": {"type": "fixed", "parent": parent or self._d["ground"]}})

    def add_point(self, name: str, body: str, at):
        return self._add("points", name, {"body": body, "at": list(at)})

    def add_rod(self, name: str, p: str, q: str, length: float | None = None):
        c = {"type": "rod", "between": [p, q]}
        if length is not None:
            c["length"] = length
        return self._add("constraints", name, c)

    def add_spherical(self, name: str, p: str, q: str):
        return self._add("constraints", name, {"type": "spherical", "between": [p, q]})

    def add_revolute_closure(self, name: str, p: str, q: str, axis):
        return self._add("constraints", name, {"type": "revolute", "between": [p, q], "axis": list(axis)})

    def add_driver(self, name: str, motion: dict, coordinate: str | None = None, constraint: str | None = None):
        d: dict[str, Any] = {"motion": dict(motion)}
        if coordinate is not None:
            d["coordinate"] = coordinate
        if constraint is not None:
            d["constraint"] = constraint
        return self._add("drivers", name, d)

    def add_surface(self, name: str, body: str, trailing_edge: str, hinge_moment: dict):
        return self._add("surfaces", name, {"body": body, "trailing_edge": trailing_edge,
                                            "hinge_moment": dict(hinge_moment)})

    def add_load(self, name: str, body: str, point: str | None = None, force=None, torque=None,
                 per_input: dict | None = None):
        ld: dict[str, Any] = {"body": body}
        for key, v in (("point", point), ("force", force), ("torque", torque), ("per_input", per_input)):
            if v is not None:
                ld[key] = v if key in ("point", "per_input") else list(v)
        return self._add("loads", name, ld)

    def set_up(self, up):
        """The aircraft's up direction in the model frame (default [0, 0, 1])."""
        self._d["up"] = list(up)
        return self

    def build(self) -> Model:
        return model_from_dict(self._d)


def _stops(lo, hi) -> dict:
    return {k: v for k, v in (("min", lo), ("max", hi)) if v is not None}
