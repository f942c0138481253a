"""Hard points from CAD: snap a model's points, joint origins and joint axes to the bores
and pins of its bodies' solids (:func:`aerolink.cad.holes`), keeping the file's comments
and layout (:func:`aerolink.yamlio.update_text`).

- A point of a body (or of the ground) moves to the centre of the nearest bore or pin of
  that body's solids (the ground's: ``ground_geometry``), if that centre is within the
  tolerance (model length; default 1 mm).
- A joint origin moves the same way, among the solids of its body and of its parent.
- A joint axis turns to the axis of the bore its origin moved to (a unit vector, its sign
  kept), if the two are within :data:`AXIS_DEG`.
- Anything with no bore in range is reported and left as it is.

Only the numbers of the entries that move (by more than 1e-12 of the model's size) change
in the text, written to that resolution (and a geometry file's relative path, where the
fitted file goes to another folder).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cad import mm_per_length
from .errors import ModelError

AXIS_DEG = 5.0
"""The largest angle (deg) between a joint axis and the bore it is snapped to."""


@dataclass(frozen=True)
class Move:
    """One entry: where (``points.C.at``), how far it moved (model length, or deg for an axis;
    None where nothing was in range), and the bore (solid name or #index, radius)."""

    where: str
    moved: float | None
    bore: str


def _bores(model, owner: str, mm: float, found: dict) -> list:
    """[(centre, axis, radius, label, kind)] of the bores and pins of an owner's solids, model length;
    found: {STEP file path: its holes}, filled here (the owners of one file share them)."""
    from .cad import geometry_path, holes, read

    g = model.ground_geometry if owner == model.ground else model.bodies[owner].geometry
    if g is None:
        return []
    where = "ground_geometry" if owner == model.ground else f"bodies.{owner}.geometry"
    step = read(geometry_path(g), f"{where}.file")
    chosen = {s.index for s in step.select(g.solid, f"{where}.solid")}
    if step.path not in found:
        found[step.path] = holes(step)
    return [(np.array(h.center) / mm, np.array(h.axis), h.radius / mm,
             f"{h.name or '#%d' % h.solid} {h.kind} r {h.radius / mm:g}", h.kind)
            for h in found[step.path] if h.solid in chosen]


def _nearest(x, bores, tol):
    """(distance, bore) of the nearest centre within tol (a bore before a pin at one centre)."""
    best = None
    for b in bores:
        d = float(np.linalg.norm(b[0] - x))
        if d <= tol and (best is None or (d, b[4] != "bore") < (best[0], best[1][4] != "bore")):
            best = (d, b)
    return best


def _resolution(model) -> float:
    """The absolute resolution (model length) a fitted coordinate is written to: 1e-12 of the
    model's size, rounded down to a power of ten (CAD's noise on a zero, 1e-27, becomes 0)."""
    return 10.0 ** (np.floor(np.log10(model.size())) - 12)


def _number(v: float, res: float) -> float:
    """A coordinate as written: to the resolution res, then twelve significant digits."""
    return float(f"{round(v / res) * res:.12g}")


def fit(model, text: str, tolerance: float | None = None, source=None, target=None) -> tuple[str, list]:
    """(the model file's text with the snapped values, [Move]) for the model read from text
    (tolerance: model length, default 1 mm); written to the folder target from the folder
    source (the text's own, default the working folder): a geometry file given relative to
    source is then given relative to target (:func:`aerolink.yamlio.update_text`)."""
    from .model import model_from_dict
    from .yamlio import update_text

    mm = mm_per_length(model)
    tolerance = 1.0 / mm if tolerance is None else tolerance
    if not tolerance > 0:
        raise ModelError("--tolerance", f"must be a positive length, got {tolerance!r}")
    data = model.to_dict()
    res = _resolution(model)
    cache, found = {}, {}

    def bores(owner):
        if owner not in cache:
            cache[owner] = _bores(model, owner, mm, found)
        return cache[owner]

    moves = []

    def put(seq, values, moved):
        if moved > res:                 # an entry already on its bore keeps its text
            seq[:] = [_number(v, res) for v in values]

    for name, p in model.points.items():
        hit = _nearest(np.array(p.at), bores(p.body), tolerance)
        where = f"points.{name}.at"
        if hit is None:
            moves.append(Move(where, None, f"no bore within {tolerance:g}"))
            continue
        put(data["points"][name]["at"], hit[1][0], hit[0])
        moves.append(Move(where, hit[0], hit[1][3]))
    for name, body in model.bodies.items():
        joint = body.joint
        origin = getattr(joint, "origin", None)
        if origin is None:
            continue
        hit = _nearest(np.array(origin), bores(name) + bores(joint.parent), tolerance)
        where = f"bodies.{name}.joint.origin"
        if hit is None:
            moves.append(Move(where, None, f"no bore within {tolerance:g}"))
            continue
        put(data["bodies"][name]["joint"]["origin"], hit[1][0], hit[0])
        moves.append(Move(where, hit[0], hit[1][3]))
        axis = getattr(joint, "axis", None)
        if axis is None:
            continue
        u = np.array(axis, dtype=float) / np.linalg.norm(axis)
        v = hit[1][1] * (1.0 if hit[1][1] @ u >= 0 else -1.0)
        angle = float(np.degrees(np.arccos(np.clip(u @ v, -1.0, 1.0))))
        where = f"bodies.{name}.joint.axis"
        if angle > AXIS_DEG:
            moves.append(Move(where, None, f"the bore's axis is {angle:.3g} deg away (more than {AXIS_DEG:g})"))
            continue
        put(data["bodies"][name]["joint"]["axis"], v, np.radians(angle) * model.size())
        moves.append(Move(where, angle, hit[1][3]))
    return update_text(text, model_from_dict(data), source, target), moves
