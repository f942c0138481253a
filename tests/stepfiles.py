"""STEP files for the CAD tests, built with gmsh (its own OpenCASCADE build, not aerolink.cad).

Every builder takes solids as gmsh OCC calls in millimetres and writes a file whose products
are named as given (gmsh names none: the names are written into the PRODUCT entities of the
text) in the length unit asked for: the coordinates are built in that unit and the file's
unit declaration says so (gmsh writes millimetres).
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import gmsh
import numpy as np

SCALE = {"mm": 1.0, "m": 1000.0, "in": 25.4}
"""mm per unit."""

_INCH = """#990001 = DIMENSIONAL_EXPONENTS(1.,0.,0.,0.,0.,0.,0.);
#990002 = LENGTH_MEASURE_WITH_UNIT(LENGTH_MEASURE(25.4),#990003);
#990003 = ( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.) );
"""


def _start():
    if not gmsh.isInitialized():
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
    gmsh.clear()


def write(path, build, names=(), unit="mm") -> Path:
    """Run build(occ, s) (s: the unit's scale, a length in mm times s is one in the file's unit),
    then write path with the solids' products named names (in the order gmsh writes them)."""
    _start()
    s = 1.0 / SCALE[unit]
    build(gmsh.model.occ, s)
    gmsh.model.occ.synchronize()
    path = Path(path)
    gmsh.write(str(path))
    text = path.read_text()
    found = list(dict.fromkeys(re.findall(r"'Open CASCADE STEP translator [\d.]+ \d+(?:\.\d+)?'", text)))
    parts = [p for p in found if re.search(r" \d+\.\d+'$", p)]
    products = parts or found                   # one solid: a part, no assembly
    assert len(products) >= len(names), "gmsh's product names changed: see tests/stepfiles.py"
    for old, name in zip(products, names):
        text = text.replace(old, f"'{name}'")
    if unit == "m":
        text = text.replace("SI_UNIT(.MILLI.,.METRE.)", "SI_UNIT($,.METRE.)")
    elif unit == "in":
        text = text.replace("( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.) )",
                            "( CONVERSION_BASED_UNIT('INCH',#990002) LENGTH_UNIT() NAMED_UNIT(#990001) )")
        text = re.sub(r"(ENDSEC;\s*END-ISO-10303-21;)", _INCH + r"\1", text)
    path.write_text(text)
    return path


def rotate_about(occ, tags, axis, angle_deg, at=(0.0, 0.0, 0.0)):
    occ.rotate([(3, t) for t in tags], *at, *axis, math.radians(angle_deg))


def rotation(axis, angle_deg) -> np.ndarray:
    """The rotation matrix about a unit axis (Rodrigues)."""
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    a = math.radians(angle_deg)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K
