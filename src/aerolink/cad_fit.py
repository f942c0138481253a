"""Hard points from CAD: snap a model's points, joint origins and joint axes to the bores
and pins of its bodies' solids (:func:`aerolink.cad.holes`), keeping the file's comments
and layout (ruamel.yaml's round trip).

- A point of a body (or of the ground) moves to the centre of the nearest bore or pin of
  that body's solids (the ground's: ``ground_geometry``), if that centre is within the
  tolerance (model length).
- A joint origin moves the same way, among the solids of its body and of its parent.
- A joint axis turns to the axis of the bore its origin moved to (a unit vector, its sign
  kept), if the two are within :data:`AXIS_DEG`.
- Anything with no bore in range is reported and left as it is.

Only the numbers of the entries that move change in the text (and a geometry file's
relative path, where the fitted file goes to another folder).
"""
from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ModelError
from .units import LENGTH_UNITS

AXIS_DEG = 5.0
"""The largest angle (deg) between a joint axis and the bore it is snapped to."""


@dataclass(frozen=True)
class Move:
    """One entry: where (``points.C.at``), how far it moved (model length, or deg for an axis;
    None where nothing was in range), and the bore (solid name or #index, radius)."""

    where: str
    moved: float | None
    bore: str


def _bores(model, owner: str, mm: float) -> list:
    """[(centre, axis, radius, label, kind)] of the bores and pins of an owner's solids, model length."""
    from .cad import geometry_path, holes, read

    g = model.ground_geometry if owner == model.ground else model.bodies[owner].geometry
    if g is None:
        return []
    where = "ground_geometry" if owner == model.ground else f"bodies.{owner}.geometry"
    step = read(geometry_path(g), f"{where}.file")
    chosen = {s.index for s in step.select(g.solid, f"{where}.solid")}
    return [(np.array(h.center) / mm, np.array(h.axis), h.radius / mm,
             f"{h.name or '#%d' % h.solid} {h.kind} r {h.radius / mm:g}", h.kind)
            for h in holes(step) if h.solid in chosen]


def _nearest(x, bores, tol):
    """(distance, bore) of the nearest centre within tol (a bore before a pin at one centre)."""
    best = None
    for b in bores:
        d = float(np.linalg.norm(b[0] - x))
        if d <= tol and (best is None or (d, b[4] != "bore") < (best[0], best[1][4] != "bore")):
            best = (d, b)
    return best


def _number(v: float) -> float:
    """A coordinate as written: ten significant digits (CAD's last digits are noise)."""
    return float(f"{v:.10g}")


def fit(model, text: str, tolerance: float = 1.0, source=None, target=None) -> tuple[str, list]:
    """(the model file's text with the snapped values, [Move]) for the model read from text;
    written to the folder target from the folder source, a geometry file given relative to
    source is given relative to target."""
    from ruamel.yaml import YAML

    if not tolerance > 0:
        raise ModelError("--tolerance", f"must be a positive length, got {tolerance!r}")
    yaml = YAML(typ="rt")
    yaml.preserve_quotes = True
    yaml.width = 4096
    data = yaml.load(text)
    mm = LENGTH_UNITS[model.units.length] * 1e3
    cache = {}

    def bores(owner):
        if owner not in cache:
            cache[owner] = _bores(model, owner, mm)
        return cache[owner]

    moves = []

    def put(seq, values):
        for i, v in enumerate(values):
            seq[i] = _number(v)

    for name, p in model.points.items():
        hit = _nearest(np.array(p.at), bores(p.body), tolerance)
        where = f"points.{name}.at"
        if hit is None:
            moves.append(Move(where, None, f"no bore within {tolerance:g}"))
            continue
        put(data["points"][name]["at"], hit[1][0])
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
        put(data["bodies"][name]["joint"]["origin"], hit[1][0])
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
        if angle > 0.0:
            put(data["bodies"][name]["joint"]["axis"], v)
        moves.append(Move(where, angle, hit[1][3]))
    if source is not None and target is not None and Path(source).resolve() != Path(target).resolve():
        entries = [(data["bodies"][b], "geometry") for b in model.bodies if model.bodies[b].geometry is not None]
        entries += [(data, "ground_geometry")] if model.ground_geometry is not None else []
        for holder, key in entries:
            file = holder[key]["file"]
            if not Path(file).is_absolute():
                holder[key]["file"] = os.path.relpath(Path(source, file).resolve(), Path(target).resolve())
    out = io.StringIO()
    yaml.dump(data, out)
    return out.getvalue(), moves
