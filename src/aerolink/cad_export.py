"""The linkage as a STEP assembly, for packaging in other CAD tools: one solid (or one
compound of solids) per body, placed at the design position or with one driver at a value.

- A body with ``geometry`` exports its CAD solids, moved to the pose (``X = R x + t``).
- A body without: simple solids at its pose, a pin along its joint axis (a cylinder of
  radius ``r`` and length ``8 r`` centred on the joint origin; a ball for a joint with no
  axis) and a bar (a cylinder of radius ``r``) from the joint origin to each of its points.
- Each rod: a tube (a cylinder of radius ``r``) between its two end points.
- ``ground_geometry``: the structure's solids, as they are.

``r`` is :data:`RADIUS` of the model's size.  The file is written in millimetres; the
products are named after the bodies and rods (a product per body, ``ground`` for the
structure).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .cad import mm_per_length
from .errors import ModelError

RADIUS = 0.002
"""The simple solids' radius, relative to the model's size."""


def _cylinder(a, b, r):
    """A solid cylinder of radius r from a to b (mm), None where a = b."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    d = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    length = float(np.linalg.norm(d))
    if not length > 1e-9 * max(r, 1.0):
        return None
    axis = gp_Ax2(gp_Pnt(*map(float, a)), gp_Dir(*map(float, d / length)))
    return BRepPrimAPI_MakeCylinder(axis, r, length).Shape()


def _ball(c, r):
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeSphere
    from OCP.gp import gp_Pnt

    return BRepPrimAPI_MakeSphere(gp_Pnt(*map(float, c)), r).Shape()


def _moved(shapes, R, t_mm):
    """One shape (a compound of several) moved by X = R x + t, the motion applied to its
    geometry (no location left on it: each body is one plain product in the file)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.TopLoc import TopLoc_Location

    from .cad import compound, transform

    T = transform(R, t_mm)
    moved = [BRepBuilderAPI_Transform(s.Located(TopLoc_Location()), T.Multiplied(s.Location().Transformation()),
                                      True).Shape() for s in shapes]     # (a solid's own placement folded in)
    return moved[0] if len(moved) == 1 else compound(moved)


def solids(model, driver: str | None = None, at: float | None = None) -> list:
    """[(name, shape in mm)] of the linkage at the design position, or with driver at `at`."""
    from .cad import _occ, compound, solids_of
    from .compiled import compile_model
    from .kinematics import Kinematics

    _occ("cad export")
    cm = compile_model(model)
    mm = mm_per_length(model)
    nb = len(cm.body_names)
    if driver is None:
        R, t = np.tile(np.eye(3), (nb + 1, 1, 1)), np.zeros((nb + 1, 3))
        X = np.array([model.points[p].at for p in cm.point_names], dtype=float).reshape(-1, 3)
    else:
        driver = model.check_driver(driver, "--driver")
        res = Kinematics(model).sweep(driver, np.array([float(at)]))
        to_k = np.where(cm.is_angle, model.angle_scale(), 1.0)
        R, t = (a[0] for a in cm.frames(res.q * to_k)[:2])
        X = res.X[0]
    r = RADIUS * model.size() * mm
    out = []
    for i, name in enumerate(cm.body_names):
        body = model.bodies[name]
        if body.geometry is not None:
            out.append((name, _moved([s.shape for s in solids_of(body.geometry, f"bodies.{name}.geometry")],
                                     R[i], t[i] * mm)))
            continue
        origin = getattr(body.joint, "origin", None)
        origin = np.zeros(3) if origin is None else np.asarray(origin, dtype=float)
        o = (R[i] @ origin + t[i]) * mm
        parts = []
        axis = getattr(body.joint, "axis", None)
        if axis is not None:
            u = R[i] @ (np.asarray(axis, dtype=float) / np.linalg.norm(axis))
            parts.append(_cylinder(o - 4 * r * u, o + 4 * r * u, r))
        else:
            parts.append(_ball(o, 2 * r))
        for k, p in enumerate(cm.point_names):
            if model.points[p].body == name:
                parts.append(_cylinder(o, X[k] * mm, r))
        parts = [s for s in parts if s is not None]
        out.append((name, parts[0] if len(parts) == 1 else compound(parts)))
    index = {p: k for k, p in enumerate(cm.point_names)}
    for name, c in model.constraints.items():
        if c.type == "rod":
            tube = _cylinder(X[index[c.between[0]]] * mm, X[index[c.between[1]]] * mm, r)
            if tube is not None:
                out.append((name, tube))
    if model.ground_geometry is not None:
        out.append((model.ground, _moved([s.shape for s in solids_of(model.ground_geometry, "ground_geometry")],
                                         np.eye(3), np.zeros(3))))
    return out


def export(model, path, driver: str | None = None, at: float | None = None) -> Path:
    """Write the STEP assembly of :func:`solids` to path (AP214, mm)."""
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPCAFControl import STEPCAFControl_Writer
    from OCP.STEPControl import STEPControl_StepModelType
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.TDataStd import TDataStd_Name
    from OCP.TDocStd import TDocStd_Document
    from OCP.XCAFDoc import XCAFDoc_DocumentTool

    parts = solids(model, driver, at)
    doc = TDocStd_Document(TCollection_ExtendedString("aerolink"))
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    for name, shape in parts:
        label = tool.AddShape(shape, False)
        TDataStd_Name.Set_s(label, TCollection_ExtendedString(name))
    writer = STEPCAFControl_Writer()
    writer.SetNameMode(True)
    if not writer.Transfer(doc, STEPControl_StepModelType.STEPControl_AsIs):
        raise ModelError("cad export", "OpenCASCADE could not transfer the solids to STEP")
    if writer.Write(str(path)) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise ModelError("--output", f"OpenCASCADE could not write {Path(path).name}")
    return Path(path)
