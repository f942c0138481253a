"""Tree-joint kinds: the one place that lists them and says everything about each.

A body hangs on its parent by one tree joint (``bodies.<b>.joint``, keyed by its
``type``).  Each kind below holds:

- its YAML fields and their validation (a pydantic class);
- its coordinates, named: a joint with one coordinate names it after its body
  (``stick``); a joint with several names each ``<body>.<name>``
  (``column.slide``, ``column.turn``), in columns, drivers and ``initial``;
- its Table 1 symbol and the number of equations it removes from a free body's
  six freedoms;
- what the analyses ask of it, as capabilities rather than by its name: whether it
  is a *hinge* (one rotation about ``axis`` through ``origin``: a surface's hinge, a
  cable circuit's quadrant) or a *slide* (one translation along ``axis``), its
  friction law (``"pin"``, ``"slide"`` or none) and whether its axis can vary in a
  design study (``varies_axis``); ``tests/test_joints.py`` checks each against the
  kind's screws;
- its *screws*: the joint as a chain of elementary revolute, prismatic or fixed
  motions, each with its axis and origin at the design position.  The screws are
  the joint's kernel code: the local transform (Rodrigues' formula about a
  revolute screw, a translation along a prismatic one), its partial velocities
  (the twist ``(u, o x u)`` or ``(0, u)`` per coordinate) and its acceleration
  terms (``omega_parent x twist``) are those of the elementary screws, which every
  kernel (:mod:`aerolink.compiled`, :mod:`aerolink._kernels`) implements once.
  The bodies between the screws of one joint are massless frames without
  points, named after the coordinate they carry.

The rotation matrix that :mod:`aerolink.equations` writes out for a revolute
screw is Rodrigues' about its axis; a prismatic screw adds ``u s`` to the
origin.  The report draws each screw's axis and the bodies as lines from the
joint origin to their points.

Every frame coincides with the global frame at the design position (all
coordinates zero), so axes and origins are global vectors at that position, and
an axis given for the child (``universal``'s second axis) is carried by the
screws before it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal, NamedTuple, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from ._schema import Axis, CrossAxes, Name, Num, Strict, Vec3
from .rotations import perpendiculars, unit as _unit

REVOLUTE, PRISMATIC, FIXED = 0, 1, 2
"""Codes of the elementary screws, the only joint codes a kernel sees."""


class Screw(NamedTuple):
    """One elementary motion of a joint, at the design position (global)."""

    code: int                   # REVOLUTE, PRISMATIC or FIXED
    axis: np.ndarray            # (3,) unit axis (z for FIXED)
    origin: np.ndarray          # (3,) a point on the axis
    coordinate: str | None      # the coordinate's full name; None for FIXED


class Friction(Strict):
    """Coulomb friction of a joint: a torque ``mu pin_radius |R| + preload`` about a revolute's
    axis (force ``mu |R_normal| + preload`` along a slider), R its reaction force, resisting
    the motion; ``pin_radius`` in the length unit (a slider takes none), ``preload`` in force
    x length (force for a slider)."""

    mu: float = Field(ge=0.0)
    pin_radius: float = Field(0.0, ge=0.0)
    preload: float = Field(0.0, ge=0.0)


class _Limits(Strict):
    """Optional stops of a one-coordinate joint: ``min`` and ``max`` of its
    coordinate, and the coefficient of ``restitution`` of an impact on them in
    forward dynamics (0: the joint comes to rest on the stop; 1: elastic;
    default 0.5); its ``friction`` (statics: the friction share of the
    drivers' efforts, and breakout; dynamics); and a revolute's ``free_play``, the
    diametral clearance of its pin (model length): under load the body shifts by half
    of it toward the load, which ``aerolink stiffness`` measures as lost motion at the
    surface (:mod:`aerolink.members`)."""

    min: Num | None = None
    max: Num | None = None
    restitution: float = Field(0.5, ge=0.0, le=1.0)
    friction: Friction | None = None
    free_play: float | None = Field(None, ge=0.0)

    @model_validator(mode="after")
    def _friction(self):
        f = self.friction
        k = KINDS.get(getattr(self, "type", None))
        law = None if k is None else k.friction_law
        if f is not None and law == "pin" and f.mu > 0 and f.pin_radius == 0:
            raise ValueError("a revolute joint's friction needs its 'pin_radius' (the torque is mu pin_radius |R|)")
        if f is not None and law == "slide" and f.pin_radius:
            raise ValueError("a slider's friction takes no 'pin_radius' (its force is mu |R_n| + preload)")
        if self.free_play and k is not None and k.slide:
            raise ValueError("free_play: a slider's play is not taken yet (a revolute's pin clearance is)")
        return self

    @model_validator(mode="after")
    def _ordered(self):
        if self.min is not None and self.max is not None and self.min >= self.max:
            raise ValueError(f"min ({self.min:g}) must be below max ({self.max:g})")
        if (self.min is not None and self.min > 0) or (self.max is not None and self.max < 0):
            raise ValueError("the stops must bracket the design position (coordinate 0)")
        return self


def _o(v) -> np.ndarray:
    return np.zeros(3) if v is None else np.asarray(v, dtype=float)


class RevoluteJoint(_Limits):
    """Rotation about ``axis`` through ``origin``; coordinate in the angle unit."""

    type: Literal["revolute"]
    parent: Name
    origin: Vec3
    axis: Axis


class PrismaticJoint(_Limits):
    """Translation along ``axis``; coordinate in the length unit."""

    type: Literal["prismatic"]
    parent: Name
    axis: Axis
    origin: Vec3 | None = None


class FixedJoint(Strict):
    """Rigid attachment to the parent; no coordinate."""

    type: Literal["fixed"]
    parent: Name


class UniversalJoint(Strict):
    """Hooke (Cardan) joint at ``origin``: a rotation about ``axes[0]``, fixed in
    the parent, then about ``axes[1]``, fixed in the child; the two axes are
    perpendicular at the design position."""

    type: Literal["universal"]
    parent: Name
    origin: Vec3
    axes: CrossAxes


class CylindricalJoint(Strict):
    """A translation along ``axis`` and a rotation about it, through ``origin``."""

    type: Literal["cylindrical"]
    parent: Name
    origin: Vec3
    axis: Axis


class PlanarJoint(Strict):
    """Two translations in the plane through ``origin`` normal to ``normal``
    (along ``axis``, an in-plane direction, then along ``normal x axis``) and
    the rotation about the normal.  ``axis`` defaults to the first unit vector
    normal to ``normal`` (x where possible)."""

    type: Literal["planar"]
    parent: Name
    origin: Vec3
    normal: Axis
    axis: Axis | None = None

    @field_validator("axis")
    @classmethod
    def _in_plane(cls, v, info):
        normal = info.data.get("normal")
        if v is not None and normal is not None and abs(float(_unit(v) @ _unit(normal))) > 1e-9:
            raise ValueError("must lie in the plane (normal to 'normal') at the design position")
        return v


SEQUENCES = ("xyz", "yzx", "zxy", "xzy", "yxz", "zyx")
"""The Cardan (Tait-Bryan) sequences a spherical joint may turn in: about the
parent's first axis, then the second and third as carried by the turns before."""


class _Sequence(Strict):
    sequence: Literal[SEQUENCES] = "xyz"


class SphericalJoint(_Sequence):
    """A ball joint at ``origin``: three turns about the global (parent's) axes in
    the order ``sequence`` (default xyz), the second and third carried by the turns
    before them.  Kinematics keeps that chart, whose only singular orientation is
    the second turn at +-90 deg; forward dynamics changes to whichever of the six
    sequences is farthest from its singularity as the body turns, so a tumbling
    body meets none (see :mod:`aerolink.forward`)."""

    type: Literal["spherical"]
    parent: Name
    origin: Vec3


class FreeJoint(_Sequence):
    """Six freedoms: translations along the global x, y and z (coordinates ``x``,
    ``y``, ``z``), then the three turns of a spherical joint about ``origin``
    (default the global origin), which moves with the translations."""

    type: Literal["free"]
    parent: Name
    origin: Vec3 = (0.0, 0.0, 0.0)


_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}


@dataclass(frozen=True)
class Kind:
    """Everything about one tree-joint kind (see the module docstring)."""

    type: str
    schema: type
    symbol: str                           # Table 1
    equations: int                        # removed from a free body's six freedoms
    names: tuple                          # coordinate names ((): none; ("",): one, named after the body)
    angle: tuple                          # per coordinate: True for an angle, False for a length
    screws: object                        # (joint, body) -> list[Screw], the last one carrying the body
    limits: bool = False                  # takes min/max stops on its coordinate
    turns: int = -1                       # first of three Cardan turns (spherical, free): charts can change
    hinge: bool = False                   # one rotation about its ``axis`` through its ``origin``, nothing else
    slide: bool = False                   # one translation along its ``axis``, nothing else
    friction_law: str | None = None       # its ``friction`` (:class:`Friction`): "pin", a torque about the
                                          # hinge; "slide", a force along the slide; None: takes none

    @property
    def varies_axis(self) -> bool:
        """Its ``axis`` is its one screw's, so a design study may tilt it alone (:mod:`aerolink.study`)."""
        return self.hinge or self.slide

    def coordinates(self, body: str) -> tuple:
        return tuple(body if n == "" else f"{body}.{n}" for n in self.names)


def _revolute(j, body):
    return [Screw(REVOLUTE, _unit(j.axis), _o(j.origin), body)]


def _prismatic(j, body):
    return [Screw(PRISMATIC, _unit(j.axis), _o(j.origin), body)]


def _fixed(j, body):
    return [Screw(FIXED, np.array([0.0, 0.0, 1.0]), np.zeros(3), None)]


def _universal(j, body):
    o = _o(j.origin)
    return [Screw(REVOLUTE, _unit(j.axes[0]), o, f"{body}.turn1"), Screw(REVOLUTE, _unit(j.axes[1]), o, f"{body}.turn2")]


def _cylindrical(j, body):
    u, o = _unit(j.axis), _o(j.origin)
    return [Screw(PRISMATIC, u, o, f"{body}.slide"), Screw(REVOLUTE, u, o, f"{body}.turn")]


def planar_axes(j) -> tuple:
    """The planar joint's in-plane directions e1, e2 and its unit normal n."""
    n = _unit(j.normal)
    e1 = _unit(j.axis) if j.axis is not None else perpendiculars(n)[0]
    return e1, np.cross(n, e1), n


def _planar(j, body):
    e1, e2, n = planar_axes(j)
    o = _o(j.origin)
    return [Screw(PRISMATIC, e1, o, f"{body}.slide1"), Screw(PRISMATIC, e2, o, f"{body}.slide2"),
            Screw(REVOLUTE, n, o, f"{body}.turn")]


def _turns(j, body, o):
    return [Screw(REVOLUTE, _AXES[a], o, f"{body}.turn{i + 1}") for i, a in enumerate(j.sequence)]


def _spherical(j, body):
    return _turns(j, body, _o(j.origin))


def _free(j, body):
    o = _o(j.origin)
    return [Screw(PRISMATIC, _AXES[a], o, f"{body}.{a}") for a in "xyz"] + _turns(j, body, o)


KINDS = {k.type: k for k in (
    Kind("revolute", RevoluteJoint, "R", 5, ("",), (True,), _revolute, limits=True, hinge=True, friction_law="pin"),
    Kind("prismatic", PrismaticJoint, "P", 5, ("",), (False,), _prismatic, limits=True, slide=True,
         friction_law="slide"),
    Kind("fixed", FixedJoint, "F", 6, (), (), _fixed),
    Kind("universal", UniversalJoint, "U", 4, ("turn1", "turn2"), (True, True), _universal),
    Kind("cylindrical", CylindricalJoint, "C", 4, ("slide", "turn"), (False, True), _cylindrical),
    Kind("planar", PlanarJoint, "E", 3, ("slide1", "slide2", "turn"), (False, False, True), _planar),
    Kind("spherical", SphericalJoint, "S", 3, ("turn1", "turn2", "turn3"), (True,) * 3, _spherical, turns=0),
    Kind("free", FreeJoint, "free", 0, ("x", "y", "z", "turn1", "turn2", "turn3"), (False,) * 3 + (True,) * 3, _free,
         turns=3),
)}
"""The tree-joint kinds, keyed by the YAML ``type``: the only list of them."""

Joint = Annotated[Union[tuple(k.schema for k in KINDS.values())], Field(discriminator="type")]


def kind(joint) -> Kind:
    return KINDS[joint.type]


def screws(joint, body: str) -> list:
    """The joint of `body` as its chain of elementary screws (see the module docstring)."""
    return kind(joint).screws(joint, body)


# ---- Cardan charts (spherical and free joints) ------------------------------------------

def cardan_rotation(sequence: str, angles) -> np.ndarray:
    """R = R_a(q1) R_b(q2) R_c(q3) for sequence "abc", angles (..., 3) rad -> (..., 3, 3)."""
    from .rotations import rotation

    angles = np.asarray(angles, dtype=float)
    flat = angles.reshape(-1, 3)
    R = np.broadcast_to(np.eye(3), (len(flat), 3, 3))
    for i, a in enumerate(sequence):
        R = R @ rotation(_AXES[a], flat[:, i])
    return R.reshape(angles.shape[:-1] + (3, 3))


def cardan_angles(sequence: str, R) -> np.ndarray:
    """The angles (..., 3) of rotations R (..., 3, 3) in sequence "abc": the middle one
    in [-90, 90] deg, the others in (-180, 180]."""
    i, j, k = ("xyz".index(a) for a in sequence)
    e = 1.0 if (j - i) % 3 == 1 else -1.0         # +1 for a cyclic sequence (xyz, yzx, zxy)
    R = np.asarray(R, dtype=float)
    q2 = np.arcsin(np.clip(e * R[..., i, k], -1.0, 1.0))
    q1 = np.arctan2(-e * R[..., j, k], R[..., k, k])
    q3 = np.arctan2(-e * R[..., i, j], R[..., i, i])
    return np.stack([q1, q2, q3], -1)


def cardan_axes(sequence: str, angles) -> np.ndarray:
    """The three turn axes (..., 3, 3), rows, in the parent's frame at angles (..., 3)."""
    from .rotations import rotation

    angles = np.asarray(angles, dtype=float)
    flat = angles.reshape(-1, 3)
    R = np.broadcast_to(np.eye(3), (len(flat), 3, 3))
    out = np.empty((len(flat), 3, 3))
    for n, a in enumerate(sequence):
        out[:, n] = R @ _AXES[a]
        R = R @ rotation(_AXES[a], flat[:, n])
    return out.reshape(angles.shape[:-1] + (3, 3))


def best_sequence(R) -> str:
    """The sequence whose middle turn is farthest from +-90 deg at rotation R (3, 3)."""
    R = np.asarray(R, dtype=float)
    return min(SEQUENCES, key=lambda s: abs(np.sin(cardan_angles(s, R)[1])))
