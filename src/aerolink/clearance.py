"""Clearance over a sweep: the least distance between every pair of bodies with CAD
geometry (the structure's ``ground_geometry`` included) as one driver moves.

Each owner of solids (a body, or the ground) is tessellated once at the design position
(OpenCASCADE's mesh, each solid at a chordal deflection of :data:`DEFLECTION` of its own
size: the mesh is within that of the B-rep) and each sample's pose comes from the
kinematics (``X = R x + t``).  For every pair and sample the distance of the meshes' convex
hulls comes from coal (the Flexible Collision Library's successor, GJK: microseconds a
query), a lower bound; the meshes' own distance (coal's bounding-volume trees), within
``slack`` (the two owners' largest deflections) of the B-reps', where the hulls come within
the slack.  Then the samples are measured exactly in the order of their hulls' distance
(OpenCASCADE's BRepExtrema on the placed B-reps, exact for analytic faces), those whose
meshes' distance may still beat the least exact distance found, until the next hull
distance, less the slack, is no less than that least distance less twice the slack: no
sample is closer than the one reported by more than twice the slack.  Where that sample is not an
end of the sweep, a bounded Brent search on the driver's value between its neighbours, on
the exact distance, refines it.

OpenCASCADE's answers are checked (its two points on their shapes, their distance the
value): OCCT 7.8 can report 0 between faces far apart.  Where the check fails the distance
is that of the meshes' vertices to the other shape, within the meshes' deflection.

Interference: an exact distance of 0 (touching or overlapping), looked for at every sample
whose meshes come within the slack, or a solid inside the other (a point of it classified
inside, at every sample whose hulls come within the slack); the ranges of input where it holds
are given at the sweep's resolution.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .cad import mm_per_length
from .errors import ModelError

DEFLECTION = 2e-4
"""The meshes' chordal deflection, relative to each solid's bounding-box diagonal."""


@dataclass(frozen=True)
class Pair:
    """The least distance between a and b over the sweep (model length), the driver's value
    where it occurs, the two closest points there (global, model length), whether they touch
    or overlap anywhere, and the ranges of input where they do ([[from, to], ...])."""

    a: str
    b: str
    min_distance: float
    at: float
    points: tuple
    interference: bool
    overlap: tuple

    def to_dict(self) -> dict:
        return {"a": self.a, "b": self.b, "min_distance": self.min_distance, "at": self.at,
                "points": [list(p) for p in self.points], "interference": self.interference,
                "overlap": [list(r) for r in self.overlap]}


@dataclass(frozen=True)
class ClearanceResult:
    """The pairs of owners of solids, in model length units; driver and its values."""

    driver: str
    values: np.ndarray
    pairs: tuple
    unit: str

    def to_dict(self) -> dict:
        return {"driver": self.driver, "unit": self.unit, "pairs": [p.to_dict() for p in self.pairs]}

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame([{k: v for k, v in p.to_dict().items() if k not in ("points", "overlap")}
                             for p in self.pairs])


class _Owner:
    """The solids of one body (or the ground, index -1) as one compound and as a coal mesh
    (mm, design position)."""

    def __init__(self, name, index, solids):
        from OCP.BRepBndLib import BRepBndLib
        from OCP.Bnd import Bnd_Box

        from .cad import compound

        self.name, self.index = name, index
        self.shape = compound([s.shape for s in solids])
        box = Bnd_Box()
        BRepBndLib.Add_s(self.shape, box)
        lo, hi = np.array(box.CornerMin().Coord()), np.array(box.CornerMax().Coord())
        self.size = float(np.linalg.norm(hi - lo))
        import coal

        from .cad import tessellate

        self.solids = [s.shape for s in solids]
        verts, faces, n, slack = [], [], 0, 0.0
        self.boxes = []                     # each solid's bounding box (mm, design position)
        for s in solids:
            bs = Bnd_Box()
            BRepBndLib.Add_s(s.shape, bs)
            self.boxes.append((np.array(bs.CornerMin().Coord()), np.array(bs.CornerMax().Coord())))
            size = float(np.linalg.norm(np.array(bs.CornerMax().Coord()) - bs.CornerMin().Coord())) or 1.0
            V, F = tessellate([s.shape], DEFLECTION * size)
            verts.append(V)
            faces.append(F + n)
            n += len(V)
            slack = max(slack, DEFLECTION * size)
        self.probes = [v[0] for v in verts]  # a point on each solid (mm, design position)
        V, F = np.concatenate(verts), np.concatenate(faces)
        if not len(F):
            raise ModelError(name, "its solids give no surface mesh")
        self.bvh = coal.BVHModelOBBRSS()
        self.bvh.beginModel(len(F), len(V))
        self.bvh.addVertices(np.ascontiguousarray(V, dtype=float))
        self.bvh.addTriangles(np.ascontiguousarray(F, dtype=np.int64))
        self.bvh.endModel()
        self.bvh.buildConvexHull(False, "Qt")        # (qhull: the true hull, so that its distance is a lower bound)
        self.hull = self.bvh.convex         # the mesh's convex hull: a first, cheap bound
        self.slack = slack                  # the mesh is within this of the B-rep (mm)


def _within(a, b, Ra, ta, Rb, tb):
    """A point (global, mm) of a solid of one owner that lies inside a solid of the other, or
    None.  Where the two surfaces do not meet, a solid is either wholly inside the other or
    wholly outside it, so one point of each solid tells (OpenCASCADE's classifier, the point
    taken into the other's design position)."""
    from OCP.BRepClass3d import BRepClass3d_SolidClassifier
    from OCP.gp import gp_Pnt
    from OCP.TopAbs import TopAbs_IN

    for one, other, R1, t1, R2, t2 in ((a, b, Ra, ta, Rb, tb), (b, a, Rb, tb, Ra, ta)):
        for v in one.probes:
            x = R1 @ v + t1
            local = R2.T @ (x - t2)
            for solid, (lo, hi) in zip(other.solids, other.boxes):
                if (np.all(local >= lo) and np.all(local <= hi)          # (the box first: cheap)
                        and BRepClass3d_SolidClassifier(solid, gp_Pnt(*map(float, local)), 1e-9).State() == TopAbs_IN):
                    return x
    return None


def _placed(shape, R, t_mm):
    """shape moved by X = R x + t (t in mm), by its location."""
    from OCP.TopLoc import TopLoc_Location

    from .cad import transform

    return shape.Moved(TopLoc_Location(transform(R, t_mm)))


def _on(point, shape, tol: float) -> bool:
    """Whether a point (gp_Pnt) lies on a shape, within tol (mm)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape

    d = BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(point).Vertex(), shape)
    return d.IsDone() and d.Value() <= tol


def _sampled(a, b, size: float):
    """(distance, point on a, point on b) from the vertices of each shape's mesh (deflection
    DEFLECTION of size) to the other shape: an upper bound of the distance, within the
    deflection of it."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    from OCP.gp import gp_Pnt

    from .cad import compound, tessellate

    best = (np.inf, None, None)
    for first, other, swap in ((a, b, False), (b, a, True)):
        V, _ = tessellate([first], DEFLECTION * size)
        cloud = compound([BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, v))).Vertex() for v in V])
        d = BRepExtrema_DistShapeShape(cloud, other)
        if d.IsDone() and d.Value() < best[0]:
            p, q = np.array(d.PointOnShape1(1).Coord()), np.array(d.PointOnShape2(1).Coord())
            best = (float(d.Value()), q, p) if swap else (float(d.Value()), p, q)
    return best


def _exact(a, b, size: float = 1.0):
    """(distance, point on a, point on b) of two placed shapes (mm), 0 when one is inside the
    other.  OpenCASCADE's answer is checked (its points on their shapes, their distance the
    value); where it fails the check (it can report 0 for faces far apart), the distance comes
    from the meshes' vertices (:func:`_sampled`), within their deflection."""
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape

    d = BRepExtrema_DistShapeShape(a, b)
    if not d.IsDone():
        raise ModelError("clearance", "OpenCASCADE could not measure a distance")
    pa, pb = d.PointOnShape1(1), d.PointOnShape2(1)
    value = 0.0 if d.InnerSolution() else float(d.Value())
    tol = 1e-7 * max(size, 1.0)
    if (d.InnerSolution() or abs(pa.Distance(pb) - value) <= tol) and _on(pa, a, tol) and _on(pb, b, tol):
        return value, np.array(pa.Coord()), np.array(pb.Coord())
    return _sampled(a, b, size)


def clearance(model, driver: str, values) -> ClearanceResult:
    """The least distance of every pair of owners of solids over the driver's values
    (its model unit; the other drivers at their t = 0 values): see the module docstring."""
    from scipy.optimize import minimize_scalar

    from .cad import INSTALL, _occ, geometries, solids_of
    from .compiled import compile_model
    from .kinematics import Kinematics

    _occ("clearance")
    try:
        import coal
    except ImportError:
        raise ModelError("clearance", f"needs the CAD extra's coal (distances of meshes): {INSTALL}") from None
    driver = model.check_driver(driver, "--driver")
    values = np.asarray(values, dtype=float)
    cm = compile_model(model)
    owners = [_Owner(o, cm.body_names.index(o) if o != model.ground else -1, solids_of(g, where))
              for o, g, where in geometries(model)]
    if len(owners) < 2:
        raise ModelError("geometry", "clearance needs two or more bodies with geometry (ground_geometry "
                                     f"counts as one); this model has {len(owners)}")
    kin = Kinematics(model)
    to_k = np.where(cm.is_angle, model.angle_scale(), 1.0)
    mm = mm_per_length(model)

    def poses(vals):
        res = kin.sweep(driver, np.asarray(vals, dtype=float))
        R, t = cm.frames(res.q * to_k)[:2]
        return R, t * mm

    R, t = poses(values)
    N = len(values)
    request, result = coal.DistanceRequest(), coal.DistanceResult()

    def meshes(a, b, Ra, ta, Rb, tb, hull=False):
        result.clear()
        ga, gb = (a.hull, b.hull) if hull else (a.bvh, b.bvh)
        return max(coal.distance(ga, coal.Transform3s(Ra, ta), gb, coal.Transform3s(Rb, tb), request, result), 0.0)

    pairs = []
    for i, a in enumerate(owners):
        for b in owners[i + 1:]:
            Ra, ta, Rb, tb = R[:, a.index], t[:, a.index], R[:, b.index], t[:, b.index]
            size = max(a.size, b.size, 1.0)
            zero = 1e-9 * size
            slack = a.slack + b.slack
            # the hulls' distance (a lower bound of the meshes') at every sample; the meshes' where that
            # does not rule a sample out
            dh = np.array([meshes(a, b, Ra[s], ta[s], Rb[s], tb[s], hull=True) for s in range(N)])
            dm = {}

            def mesh(s):
                if s not in dm:
                    dm[s] = meshes(a, b, Ra[s], ta[s], Rb[s], tb[s])
                return dm[s]

            d = {}

            def measure(s):
                if s not in d:
                    d[s] = _exact(_placed(a.shape, Ra[s], ta[s]), _placed(b.shape, Rb[s], tb[s]), size)
                return d[s][0]

            best = math.inf
            for s in np.argsort(dh, kind="stable"):
                s = int(s)
                if dh[s] - slack >= best - 2.0 * slack:    # no sample left closer by more than 2 slack
                    break
                if mesh(s) - slack < best - 2.0 * slack:
                    best = min(best, measure(s))
            for s in np.flatnonzero(dh <= slack):           # where they may touch, or one holds the other
                s = int(s)
                if mesh(s) <= slack:
                    measure(s)
                if s not in d or d[s][0] > zero:
                    x = _within(a, b, Ra[s], ta[s], Rb[s], tb[s])
                    if x is not None:
                        d[s] = (0.0, x, x)
            best = min(d, key=lambda s: d[s][0])
            dist, pa, pb = d[best]
            at = float(values[best])
            if dist > zero and 0 < best < N - 1:            # between the best sample's neighbours
                lo, hi = sorted((values[best - 1], values[best + 1]))

                def exact_at(v):
                    Rv, tv = poses([v])
                    return _exact(_placed(a.shape, Rv[0, a.index], tv[0, a.index]),
                                  _placed(b.shape, Rv[0, b.index], tv[0, b.index]), size)

                r = minimize_scalar(lambda v: exact_at(v)[0], bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-9 * abs(values[1] - values[0])})
                if r.fun < dist:
                    (dist, pa, pb), at = exact_at(r.x), float(r.x)
            inside = sorted(s for s, e in d.items() if e[0] <= zero)
            ranges, start = [], None
            for k, s in enumerate(inside):
                if start is None:
                    start = s
                if k + 1 == len(inside) or inside[k + 1] != s + 1:
                    ranges.append((float(values[start]), float(values[s])))
                    start = None
            pairs.append(Pair(a.name, b.name, dist / mm, at, (tuple(float(v) for v in pa / mm),
                                                              tuple(float(v) for v in pb / mm)),
                              bool(ranges), tuple(ranges)))
    if not math.isfinite(min(p.min_distance for p in pairs)):
        raise ModelError("clearance", "a distance is not finite")
    return ClearanceResult(driver, values, tuple(pairs), model.units.length)
