"""CAD geometry from STEP files: the solids of a file, their bores and pins, and the mass
properties of a body made of some of them.

OpenCASCADE does the geometry, through the cadquery-ocp wheel (the optional extra
``pip install -e '.[cad]'``); without it, anything that needs a STEP file is a
ModelError naming that command.

- :func:`read` reads a STEP file (AP203/AP214/AP242) once: every solid of the
  file in file order (assemblies walked, each placed by its instance's location),
  1-based, with the name of its product (many CAD writers name nothing; then the
  index selects it).  The file's own length unit is read and every length is
  converted to millimetres (OpenCASCADE's transfer does it); the model's length unit
  is applied by the callers.  A file is refused before it is parsed when it is larger
  than :data:`MAX_BYTES` or does not begin as an ISO 10303-21 exchange file.
- :func:`holes`: the cylindrical faces of each solid, the faces of one cylinder
  (same axis line and radius, adjacent or overlapping) merged, kept where they go
  all the way round (a fillet is not a bore): centre (the midpoint of the cylinder's
  extent on its axis), unit axis, radius, length, and ``bore`` (material outside:
  a hole) or ``pin`` (material inside).
- :func:`mass_properties`: mass, centre of mass and inertia about the centre of
  mass (global axes, as placed in the file: the model's design position) of a set
  of solids of one density, from OpenCASCADE's volume integrals over the B-rep
  (exact for planes, cylinders and the other analytic faces; not a mesh).  The
  inertia follows the model's convention: the tensor ``[Ixx, Iyy, Izz, Ixy, Ixz,
  Iyz]`` with products ``Ixy = -integral x y dm``.
- :func:`resolve`: a model whose bodies name ``geometry`` with a ``density`` and no
  ``mass`` gets its mass properties from those solids (an explicit ``mass`` wins),
  and records where each body's mass properties came from.
"""
from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ModelError
from .units import LENGTH_UNITS

INSTALL = "pip install -e '.[cad]'"
"""The install command of the CAD extra (cadquery-ocp)."""
MAX_BYTES = 64 * 2**20
"""The largest STEP file read (bytes): a larger one is refused before it is parsed."""
_MAGIC = b"ISO-10303-21;"


def _occ(where: str):
    """The OCP modules this module uses; ModelError naming the install command without them."""
    try:
        from OCP import BRepAdaptor, BRepGProp, BRepTools, GProp, IFSelect, Message, STEPCAFControl, TCollection
        from OCP import TDataStd, TDF, TDocStd, TopAbs, TopExp, TopoDS, XCAFDoc, collections
    except ImportError:
        raise ModelError(where, f"reading STEP files needs the CAD extra (cadquery-ocp): {INSTALL}") from None
    messenger = Message.Message.DefaultMessenger_s()      # OpenCASCADE's own printing off
    while messenger.Printers().Size():
        messenger.RemovePrinter(messenger.Printers().First())
    return dict(BRepAdaptor=BRepAdaptor, BRepGProp=BRepGProp, BRepTools=BRepTools, GProp=GProp, IFSelect=IFSelect,
                STEPCAFControl=STEPCAFControl, TCollection=TCollection, TDataStd=TDataStd, TDF=TDF, TDocStd=TDocStd,
                TopAbs=TopAbs, TopExp=TopExp, TopoDS=TopoDS, XCAFDoc=XCAFDoc, collections=collections)


@dataclass(frozen=True)
class Solid:
    """One solid of a STEP file: its 1-based index in file order, its product's name ('' for
    none) and the OpenCASCADE shape (placed; lengths in mm)."""

    index: int
    name: str
    shape: object = field(repr=False, compare=False)

    @functools.cached_property
    def volume_integrals(self) -> tuple:
        """(volume mm^3, centroid mm (3,), the volume's inertia tensor about it mm^5 (3, 3)):
        OpenCASCADE's integrals over the B-rep, once per solid."""
        occ = _occ("geometry")
        props = occ["GProp"].GProp_GProps()
        occ["BRepGProp"].BRepGProp.VolumeProperties_s(self.shape, props)
        M = props.MatrixOfInertia()
        return (props.Mass(), np.array(props.CentreOfMass().Coord()),
                np.array([[M.Value(i, j) for j in (1, 2, 3)] for i in (1, 2, 3)]))


@dataclass(frozen=True)
class StepFile:
    """The solids of one STEP file (lengths in mm)."""

    path: Path
    solids: tuple

    def select(self, which, where: str) -> list:
        """The solids named or numbered by which: a product name, a 1-based index, a list of
        them, or None for every solid."""
        if which is None:
            return list(self.solids)
        picked = []
        for w in which if isinstance(which, (list, tuple)) else [which]:
            if isinstance(w, bool) or not isinstance(w, (int, str)):
                raise ModelError(where, f"a solid is a product name or a 1-based index, got {w!r}")
            if isinstance(w, int):
                if not 1 <= w <= len(self.solids):
                    raise ModelError(where, f"solid {w} is out of range: {self.path.name} has "
                                            f"{len(self.solids)} solid{'s' * (len(self.solids) != 1)}")
                found = [self.solids[w - 1]]
            else:
                found = [s for s in self.solids if s.name == w]
                if not found:
                    names = ", ".join(sorted({s.name for s in self.solids if s.name}))
                    names = names or f"none; select by index, 1 to {len(self.solids)}"
                    raise ModelError(where, f"no solid named {w!r} in {self.path.name} (its names: {names})")
            picked += [s for s in found if s not in picked]
        return picked


_CACHE: dict = {}


def read(path, where: str = "file") -> StepFile:
    """The solids of the STEP file at path (read once per file version)."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError as e:
        raise ModelError(where, f"cannot read {str(p)!r} ({e.strerror or type(e).__name__})") from None
    if not p.is_file():
        raise ModelError(where, f"{str(p)!r} is not a file")
    key = (str(p.resolve()), st.st_mtime_ns, st.st_size)
    if key in _CACHE:
        return _CACHE[key]
    if st.st_size > MAX_BYTES:
        raise ModelError(where, f"{p.name} is {st.st_size / 2**20:.0f} MB: larger than the {MAX_BYTES // 2**20} MB "
                                "read (simplify the assembly, or export the parts needed)")
    if st.st_size == 0:
        raise ModelError(where, f"{p.name} is empty")
    with open(p, "rb") as f:
        head = f.read(4096).lstrip(b"\xef\xbb\xbf \t\r\n")
    if not head.startswith(_MAGIC):
        raise ModelError(where, f"{p.name} is not a STEP file (an ISO 10303-21 file begins with ISO-10303-21;)")
    occ = _occ(where)
    doc = occ["TDocStd"].TDocStd_Document(occ["TCollection"].TCollection_ExtendedString("aerolink"))
    reader = occ["STEPCAFControl"].STEPCAFControl_Reader()
    reader.SetNameMode(True)
    if reader.ReadFile(str(p)) != occ["IFSelect"].IFSelect_ReturnStatus.IFSelect_RetDone or not reader.Transfer(doc):
        raise ModelError(where, f"{p.name}: OpenCASCADE cannot read it as STEP")
    XS = occ["XCAFDoc"].XCAFDoc_ShapeTool
    seq = occ["collections"].Sequence_TDF_Label
    free = seq()
    occ["XCAFDoc"].XCAFDoc_DocumentTool.ShapeTool_s(doc.Main()).GetFreeShapes(free)

    def name(label) -> str:
        attr = occ["TDataStd"].TDataStd_Name()
        return attr.Get().ToExtString() if label.FindAttribute(occ["TDataStd"].TDataStd_Name.GetID_s(), attr) else ""

    solids = []

    def walk(label, shape, product):
        if XS.IsAssembly_s(label):
            comps = seq()
            XS.GetComponents_s(label, comps)
            for i in range(1, comps.Length() + 1):
                comp = comps.Value(i)
                ref = occ["TDF"].TDF_Label()
                XS.GetReferredShape_s(comp, ref)
                walk(ref, XS.GetShape_s(comp), name(ref))
            return
        found = []
        ex = occ["TopExp"].TopExp_Explorer(shape, occ["TopAbs"].TopAbs_ShapeEnum.TopAbs_SOLID)
        while ex.More():
            found.append(occ["TopoDS"].TopoDS.Solid(ex.Current()))
            ex.Next()
        for k, s in enumerate(found):
            solids.append(Solid(len(solids) + 1, product if len(found) == 1 else f"{product}#{k + 1}", s))

    for i in range(1, free.Length() + 1):
        label = free.Value(i)
        walk(label, XS.GetShape_s(label), name(label))
    if not solids:
        raise ModelError(where, f"{p.name} has no solids (surfaces or wireframes only?)")
    result = StepFile(p, tuple(solids))
    _CACHE[key] = result
    return result


@dataclass(frozen=True)
class Hole:
    """A cylindrical bore or pin of a solid (lengths in mm)."""

    solid: int
    name: str
    center: tuple
    axis: tuple
    radius: float
    length: float
    kind: str

    def to_dict(self) -> dict:
        return {"solid": self.solid, "name": self.name, "center": list(self.center), "axis": list(self.axis),
                "radius": self.radius, "length": self.length, "kind": self.kind}


def _cylinders(occ, solid):
    """(origin, unit axis, radius, v0, v1, angular span, material outside) of each cylindrical face."""
    BA = occ["BRepAdaptor"]
    from OCP.GeomAbs import GeomAbs_SurfaceType
    from OCP.gp import gp_Pnt, gp_Vec

    ex = occ["TopExp"].TopExp_Explorer(solid.shape, occ["TopAbs"].TopAbs_ShapeEnum.TopAbs_FACE)
    out = []
    while ex.More():
        face = occ["TopoDS"].TopoDS.Face(ex.Current())
        ex.Next()
        surf = BA.BRepAdaptor_Surface(face)
        if surf.GetType() != GeomAbs_SurfaceType.GeomAbs_Cylinder:
            continue
        cyl = surf.Cylinder()
        pos = cyl.Position()
        o = np.array(pos.Location().Coord())
        u = np.array(pos.Direction().Coord())
        u0, u1, _, _ = occ["BRepTools"].BRepTools.UVBounds_s(face)
        v0, v1 = _extent(occ, face, o, u)
        P, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
        surf.D1(0.5 * (u0 + u1), 0.5 * (v0 + v1), P, du, dv)
        normal = np.cross(np.array(du.Coord()), np.array(dv.Coord()))
        if face.Orientation() == occ["TopAbs"].TopAbs_Orientation.TopAbs_REVERSED:
            normal = -normal
        radial = np.array(P.Coord()) - o
        radial -= u * (radial @ u)
        out.append((o, u, cyl.Radius(), v0, v1, u1 - u0, float(normal @ radial) < 0.0))
    return out


def _extent(occ, face, o, u) -> tuple[float, float]:
    """The least and largest (P - o) . u over the face's boundary edges: each edge's curve
    sampled, then its extremes refined (bounded Brent): a cylinder face's extent along its axis."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from scipy.optimize import minimize_scalar

    lo, hi = math.inf, -math.inf
    ex = occ["TopExp"].TopExp_Explorer(face, occ["TopAbs"].TopAbs_ShapeEnum.TopAbs_EDGE)
    while ex.More():
        curve = BRepAdaptor_Curve(occ["TopoDS"].TopoDS.Edge(ex.Current()))
        ex.Next()
        a, b = curve.FirstParameter(), curve.LastParameter()

        def along(t):
            return (np.array(curve.Value(t).Coord()) - o) @ u

        ts = np.linspace(a, b, 65)
        vals = np.array([along(t) for t in ts])
        for sign, i in ((1.0, int(np.argmin(vals))), (-1.0, int(np.argmax(vals)))):
            lo_t, hi_t = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
            best = vals[i]
            if hi_t > lo_t:
                r = minimize_scalar(lambda t: sign * along(t), bounds=(lo_t, hi_t), method="bounded",
                                    options={"xatol": 1e-13 * max(1.0, abs(b - a))})
                best = min(sign * best, r.fun) * sign
            lo, hi = (min(lo, best), hi) if sign > 0 else (lo, max(hi, best))
    return lo, hi


def holes(step: StepFile, tol: float = 1e-9) -> list:
    """The bores and pins of every solid of step (see the module docstring); lengths in mm, in
    the order of the solids, then of the cylinders' first faces."""
    occ = _occ("file")
    result = []
    for s in step.solids:
        groups = []                                  # [origin, axis, radius, v0, v1, span, outside]
        for o, u, r, v0, v1, span, outside in _cylinders(occ, s):
            for g in groups:
                go, gu, gr = g[0], g[1], g[2]
                size = max(1.0, gr, np.abs(go).max())
                same_line = abs(abs(gu @ u) - 1.0) < 1e-12 and np.linalg.norm(np.cross(o - go, gu)) < tol * size
                if same_line and abs(gr - r) <= tol * size and g[6] == outside:
                    shift = (o - go) @ gu
                    a, b = sorted((shift + v0 * (u @ gu), shift + v1 * (u @ gu)))
                    if a <= g[4] + tol * size and b >= g[3] - tol * size:       # adjacent or overlapping
                        if abs(a - g[3]) > tol * size or abs(b - g[4]) > tol * size:
                            g[3], g[4] = min(g[3], a), max(g[4], b)
                        else:
                            g[5] += span                                       # the other half round
                        break
            else:
                groups.append([o, u, r, v0, v1, span, outside])
        for o, u, r, v0, v1, span, outside in groups:
            if span < 2.0 * math.pi * (1.0 - 1e-9):
                continue                            # not all the way round: a fillet or a slot's end
            c = o + u * (0.5 * (v0 + v1))
            k = int(np.argmax(np.abs(u)))
            u = u if u[k] > 0 else -u               # one direction for an axis: its largest component positive
            result.append(Hole(s.index, s.name, tuple(float(x) for x in c), tuple(float(x) for x in u),
                               float(r), float(v1 - v0), "bore" if outside else "pin"))
    return result


def mass_properties(solids, density: float, mm: float) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass (3,), inertia tensor (3, 3) about it, global axes) of solids of
    one density (model mass per model length^3); mm: millimetres per model length."""
    parts = []
    s = 1.0 / mm                                    # model lengths per mm
    for solid in solids:
        v, c, J = solid.volume_integrals
        parts.append((density * v * s ** 3, c * s, density * J * s ** 5))
    mass = sum(m for m, _, _ in parts)
    if not mass > 0.0:
        raise ModelError("geometry", "the solids have no volume")
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, J in parts:                           # each about its own centre, then moved (parallel axes)
        d = c - com
        inertia += J + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def compound(shapes):
    """One OpenCASCADE compound of shapes."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    c = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(c)
    for s in shapes:
        builder.Add(c, s)
    return c


def transform(R, t_mm):
    """The gp_Trsf of X = R x + t (R a rotation, t in mm)."""
    from OCP.gp import gp_Trsf

    T = gp_Trsf()
    T.SetValues(R[0, 0], R[0, 1], R[0, 2], t_mm[0], R[1, 0], R[1, 1], R[1, 2], t_mm[1],
                R[2, 0], R[2, 1], R[2, 2], t_mm[2])
    return T


def tessellate(shapes, deflection: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3) mm, faces (F, 3)) of the shapes' surfaces (OpenCASCADE shapes, placed),
    OpenCASCADE's mesh of chordal deflection `deflection` (mm), each face's triangles turned
    to face outwards."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.BRepTools import BRepTools as Tools
    from OCP.TopLoc import TopLoc_Location

    occ = _occ("geometry")
    verts, faces, n = [], [], 0
    for shape in shapes:
        Tools.Clean_s(shape)                         # a mesh of another deflection is made again
        BRepMesh_IncrementalMesh(shape, deflection, False, 0.5, True)
        ex = occ["TopExp"].TopExp_Explorer(shape, occ["TopAbs"].TopAbs_ShapeEnum.TopAbs_FACE)
        while ex.More():
            face = occ["TopoDS"].TopoDS.Face(ex.Current())
            ex.Next()
            loc = TopLoc_Location()
            tri = BRep_Tool.Triangulation_s(face, loc)
            if tri is None:
                continue
            trsf = loc.Transformation()
            verts.append(np.array([tri.Node(i).Transformed(trsf).Coord() for i in range(1, tri.NbNodes() + 1)]))
            f = np.array([tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)], dtype=np.int64) - 1
            if face.Orientation() == occ["TopAbs"].TopAbs_Orientation.TopAbs_REVERSED:
                f = f[:, ::-1]
            faces.append(f + n)
            n += len(verts[-1])
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.concatenate(verts), np.concatenate(faces)


def geometries(model) -> list:
    """[(owner, Geometry, location)] of the model's bodies with geometry, then of its ground
    (owner: the body's name, or the ground's)."""
    found = [(b, body.geometry, f"bodies.{b}.geometry") for b, body in model.bodies.items()
             if body.geometry is not None]
    if model.ground_geometry is not None:
        found.append((model.ground, model.ground_geometry, "ground_geometry"))
    return found


def mm_per_length(model) -> float:
    """Millimetres per model length: the unit STEP geometry is read and written in here."""
    return LENGTH_UNITS[model.units.length] * 1e3


def geometry_path(geometry, base=None) -> Path:
    """The file of a geometry entry, relative to base (default the working folder)."""
    path = Path(geometry.file)
    return path if path.is_absolute() else Path(base if base is not None else os.getcwd()) / path


def solids_of(geometry, where: str, base=None) -> list:
    """The solids a geometry entry selects (its file relative to base)."""
    step = read(geometry_path(geometry, base), f"{where}.file")
    return step.select(geometry.solid, f"{where}.solid")


def resolve(model, base=None):
    """The model with the mass properties of each body that has ``geometry`` with a ``density``
    and no ``mass`` from its solids (see the module docstring), ``_mass_sources`` ({body:
    text}) saying where each body's came from, and every geometry file made absolute (from
    base, default the working folder), so that models made from this one find them too.
    Unchanged where no body has geometry."""
    if not geometries(model):
        return model
    from .model import validated

    mm = mm_per_length(model)
    data = model.to_dict()
    sources = {}
    for b, body in model.bodies.items():
        g = body.geometry
        where = f"bodies.{b}.geometry"
        solids = solids_of(g, where, base) if g is not None else []
        if g is not None:
            data["bodies"][b]["geometry"]["file"] = str(geometry_path(g, base).resolve())
        if body.mass is not None:
            sources[b] = "explicit"
        elif g is not None and g.density is not None:
            mass, com, I = mass_properties(solids, g.density, mm)
            data["bodies"][b].update(mass=float(mass), com=[float(x) for x in com],
                                     inertia=[float(I[0, 0]), float(I[1, 1]), float(I[2, 2]), float(I[0, 1]),
                                              float(I[0, 2]), float(I[1, 2])])
            names = ", ".join(s.name or f"#{s.index}" for s in solids)
            sources[b] = f"solids {names} of {Path(g.file).name}, density {g.density:g}"
        else:
            sources[b] = "none (massless)"
    if model.ground_geometry is not None:
        solids_of(model.ground_geometry, "ground_geometry", base)
        data["ground_geometry"]["file"] = str(geometry_path(model.ground_geometry, base).resolve())
    out = validated(data)
    out._mass_sources = sources
    return out
