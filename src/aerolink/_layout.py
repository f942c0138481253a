"""The packed parameters of the compiled reduced equations, declared once.

:mod:`aerolink.reduced` packs a model into two flat arrays, integers ``DI`` and
floats ``DF``, in named sections; the numba kernel (:func:`aerolink._kernels.equations`)
reads each section by its name through the offsets ``IO`` and ``FO`` that
:func:`pack` returns.  A section holds one row per item (a body frame, a spring,
a surface ...) of a fixed width, given here, except the hinge-moment tables,
whose width is the longest table of the model (``SIZES``' last entry).  No
offset is written by hand anywhere else.
"""
from __future__ import annotations

import numpy as np

# integer sections
INT_SECTIONS = ("SIZES", "FRAMES", "SPRINGS_I", "TORSIONS_I", "SURFACES_I", "TABLE_LENGTHS", "LOADS_I", "BUSHINGS_I")
SIZES, FRAMES, SPRINGS_I, TORSIONS_I, SURFACES_I, TABLE_LENGTHS, LOADS_I, BUSHINGS_I = range(len(INT_SECTIONS))
INT_WIDTH = (4, 1, 2, 1, 4, 1, 3, 2)
"""SIZES: (k independent coordinates, n coordinates, points, table width);
FRAMES: the body of each frame with mass or a load; SPRINGS_I: its two points;
TORSIONS_I: its coordinate; SURFACES_I: coordinate, frame, parent frame (-1:
the ground), 1 for a table; TABLE_LENGTHS: entries of each surface's table;
LOADS_I: point (-1: a torque only), frame, driver of its per-input part (-1:
none); BUSHINGS_I: bodies A and B (-1: the ground)."""

# float sections
FLOAT_SECTIONS = ("GLOBALS", "MASSES", "INERTIAS", "COMS", "SPRINGS_F", "TORSIONS_F", "SURFACES_F", "SURFACE_AXES",
                  "TABLE_X", "TABLE_Y", "LOADS_F", "DRIVER_SCALES", "BUSHINGS_F", "DRIVEN")
GLOBALS, MASSES, INERTIAS, COMS, SPRINGS_F, TORSIONS_F, SURFACES_F, SURFACE_AXES, TABLE_X, TABLE_Y, LOADS_F, \
    DRIVER_SCALES, BUSHINGS_F, DRIVEN = range(len(FLOAT_SECTIONS))
FLOAT_WIDTH = (4, 1, 9, 3, 5, 4, 4, 3, 0, 0, 12, 1, 75, 2)
"""GLOBALS: (inertia unit, gravity x, y, z); MASSES, INERTIAS (3x3 about the
centre of mass), COMS: per frame; SPRINGS_F: stiffness, damping, free length,
preload, design length; TORSIONS_F: stiffness, damping, neutral, half the free
play (kernel units); SURFACES_F: sign, a, b of H = a + b delta (or the table),
model angle unit per rad; SURFACE_AXES: the hinge axis at the design position;
TABLE_X, TABLE_Y: each surface's table (width: SIZES' last); LOADS_F: force,
torque, and their per-input parts; DRIVER_SCALES: kernel units per model unit;
BUSHINGS_F: the point, the 6x6 stiffness and damping; DRIVEN: per driver, 1 where its
coordinate is driven by position (the fixed-step simulator's position inputs: its rate is
the state's, its acceleration the second entry, kernel units per s^2), else 0 (released).
0: the table width."""


# the kernels' statuses beside -1 (done) and the op index of a dead centre (>= 0)
SINGULAR = -5
"""A derivative whose reduced mass matrix (with a held stop's row) is singular."""
SMALL_WORK = -7
"""An evaluation given a workspace shorter than the kernels' sizes (nothing is done)."""


def pack(ints: dict, floats: dict, table_width: int):
    """(DI, IO, DF, FO) from {section: rows} (rows of each section's width)."""
    def flat(sections, widths, dtype):
        parts, offsets = [], [0]
        for s, width in enumerate(widths):
            w = width or table_width
            rows = np.asarray(sections.get(s, []), dtype=dtype).reshape(-1, w) if w else np.zeros((0, 0), dtype)
            parts.append(rows.ravel())
            offsets.append(offsets[-1] + rows.size)
        return np.concatenate(parts).astype(dtype), np.asarray(offsets, dtype=np.int64)

    DI, IO = flat(ints, INT_WIDTH, np.int64)
    DF, FO = flat(floats, FLOAT_WIDTH, np.float64)
    return DI, IO, DF, FO

