"""Closed-form kinematics, block by block, compiled with numba.

Where the block-triangular decomposition (:mod:`aerolink.structure`) splits
a linkage into 1x1 blocks of the common kinds, each block is solved in closed
form, one after another, sample by sample, in a scalar loop that numba
compiles to machine code (cached on disk after the first call):

- a coordinate driver: ``q = c(t)``;
- a revolute coordinate closed by one rod (the RSSR loop of docs/references.md):
  ``a cos t + b sin t = d``, ``t = atan2(b, a) + s acos(d / sqrt(a^2 + b^2))``
  with the sign s of the design position's branch; the rod may be driven
  (a linear actuator), so that its length L(t) varies;
- a prismatic coordinate closed by one rod: ``s^2 + 2 (u.c) s + |c|^2 - L^2 = 0``.

A singular position of an RSSR loop, where ``a = b = 0`` and the two branches
cross (the parallelogram four-bar with every link aligned), is reported like a
dead centre: the sign that keeps the branch would jump to the other branch
there.  It is seen as the direction of ``(a, b)`` turning by more than 120 deg
from one sample (or the starting configuration) to the next, or, on the way
there, as the rod standing normal to the moved point's path to within 1e-4
(cosine), where the rates would be 0 / 0.

Velocities and accelerations follow by differentiating each block's equation
(``e . (v_P - v_Q) = L L'`` and its derivative), in the same order.  Every
block keeps its design branch for good: the root's sign never changes, and a
sample where no real root exists is a dead centre (toggle).

The toggle ratio of a rod block is ``|d| / sqrt(a^2 + b^2)`` for the RSSR loop
and ``sqrt(1 - (e . u / |e|)^2)`` for a slider (the sine of the angle between
rod and slide, which is a right angle at its dead centre); it reaches 1 at
the dead centre.
"""
from __future__ import annotations

import functools
import mmap
from dataclasses import dataclass

import numpy as np

from .compiled import FIXED, PRISMATIC, REVOLUTE, CompiledModel
from .structure import Structure

DRIVER, RSSR, SLIDER, COUPLER, DOT = 0, 1, 2, 3, 4


@dataclass(frozen=True, eq=False)
class Program:
    """The solving program: one op per body, in an order where every body's
    parent and every block's far point are known before they are used.

    ops : (k, 6) int  -- kind (DRIVER, RSSR, SLIDER, or -1 for a fixed body),
        body, coordinate, driver or rod index, moved point, far point
    rod_ops : indices of the rod blocks in ops; rod_names : their rods
    geometry : the model's own Geometry (one variant)
    """

    ops: np.ndarray
    rod_ops: tuple
    rod_names: tuple
    geometry: "Geometry"


@dataclass(frozen=True, eq=False)
class Geometry:
    """Hard points, joint axes and origins, rod lengths and branch signs of G
    variants of one linkage (G = 1 for the model itself).

    origin, axis : (G, nb, 3); skew : (G, nb, 2, 3, 3) skew(u) and its square;
    point_at : (G, np, 3); length : (G, nr) nominal rod lengths; sign : (G, ops) the
    branch sign of each rod block, the ratio of each coupler block
    """

    origin: np.ndarray
    axis: np.ndarray
    skew: np.ndarray
    point_at: np.ndarray
    length: np.ndarray
    sign: np.ndarray

    @property
    def size(self) -> int:
        return self.point_at.shape[0]


def plan(cm: CompiledModel, st: Structure) -> Program | None:
    """The closed-form program for a compiled model, or None when some block
    is not of a closed-form kind (the Newton path then solves the model)."""
    if st.block_index is None or st.conflicting_drivers or st.dof_with_drivers:
        return None
    if not all(_implied(cm, r) for r in set(range(len(cm.rows))) - set(st.kept_rows)):
        return None      # redundant equations that the blocks would not keep
    nb = len(cm.body_names)
    ready = np.zeros(nb + 1, dtype=bool)
    ready[-1] = True                                           # the ground
    rod_of_row = {int(r): i for i, r in enumerate(cm.rod_row)}
    cpl_of_row = {int(r): i for i, r in enumerate(cm.cpl_row)}
    dot_of_row = {int(r): i for i, r in enumerate(cm.dot_row)}
    drv_of_row = {int(r): i for i, r in enumerate(cm.driver_row) if cm.driver_coord[i] >= 0}
    pending = []
    for rows, cols in st.block_index:
        if len(rows) != 1:
            return None
        pending.append((rows[0], cols[0]))
    ops = []

    def fixed_children():
        grown = True
        while grown:
            grown = False
            for b in range(nb):
                if not ready[b] and cm.body_joint[b] == FIXED and ready[cm.body_parent[b]]:
                    ops.append((-1, b, -1, -1, -1, -1))
                    ready[b] = grown = True

    def moved_by(point):
        return _moved(cm, cm.point_body[point])

    fixed_children()
    while pending:
        for item in pending:
            row, j = item
            b = int(np.flatnonzero(cm.body_coord == j)[0])
            if not ready[cm.body_parent[b]]:
                continue
            if row in drv_of_row:
                ops.append((DRIVER, b, j, drv_of_row[row], -1, -1))
            elif row in cpl_of_row:
                c = cpl_of_row[row]
                ja = int(cm.cpl_coords[c, 0])
                if cm.cpl_laws[c][0].constant is None:
                    return None                                # a ratio table: the Newton path
                if not ready[int(np.flatnonzero(cm.body_coord == ja)[0])]:
                    continue
                ops.append((COUPLER, b, j, c, ja, -1))
            elif row in dot_of_row and cm.body_joint[b] == REVOLUTE:
                v = dot_of_row[row]
                i_, j_ = (int(x) for x in cm.dot_bodies[v])
                mine = [s for s, x in enumerate((i_, j_)) if x >= 0 and _moved(cm, x) == b]
                if len(mine) != 1 or not ready[(j_, i_)[mine[0]]]:
                    continue
                np_ = len(cm.point_names)          # the vectors follow the points in the geometry
                known, own = 2 * v + 1 - mine[0], 2 * v + mine[0]
                ops.append((DOT, b, j, (j_, i_)[mine[0]], np_ + known, np_ + own))
            elif row in rod_of_row:
                r = rod_of_row[row]
                p, q = cm.rod_points[r]
                if moved_by(q) == b:
                    p, q = q, p
                if moved_by(p) != b or not ready[cm.point_body[q]]:
                    continue
                kind = RSSR if cm.body_joint[b] == REVOLUTE else SLIDER
                ops.append((kind, b, j, r, p, q))
            else:
                return None
            ready[b] = True
            pending.remove(item)
            fixed_children()
            break
        else:
            return None                                        # nothing could be scheduled
    ops = np.array(ops, dtype=np.int64).reshape(-1, 6)
    rod_ops = tuple(i for i, o in enumerate(ops) if o[0] in (RSSR, SLIDER))
    return Program(ops, rod_ops, tuple(cm.rod_names[ops[i][3]] for i in rod_ops),
                   geometry(ops, cm.joint_origin[None], cm.joint_axis[None], cm.point_at[None], cm.rod_nominal[None],
                            coupler_ratios(cm), cm.dot_vectors))


def _moved(cm, b: int) -> int:
    """The body whose joint moves body b directly: b, or the first body with a
    coordinate up a chain of fixed joints (which move nothing)."""
    while b >= 0 and cm.body_joint[b] == FIXED:
        b = cm.body_parent[b]
    return b


def _fixed_point(cm, p: int) -> bool:
    """Point p stays where it is whatever the coordinates: every joint between its
    body and the ground is a revolute whose axis passes through it."""
    b, x = cm.point_body[p], cm.point_at[p]
    while b >= 0:
        if cm.body_joint[b] == PRISMATIC:
            return False
        if cm.body_joint[b] == REVOLUTE:
            r = x - cm.joint_origin[b]
            if np.linalg.norm(r - (r @ cm.joint_axis[b]) * cm.joint_axis[b]) > 1e-9 * cm.size:
                return False
        b = cm.body_parent[b]
    return True


def _implied(cm, row: int) -> bool:
    """A redundant row that holds identically: a coincidence of two points that
    never move (the cross of a Cardan joint between two shafts whose axes meet there)."""
    for (p, q), r in zip(cm.sph_points, cm.sph_row):
        if r <= row < r + 3:
            return _fixed_point(cm, p) and _fixed_point(cm, q)
    return False


def block_name(prog: Program, cm: CompiledModel, i: int) -> str:
    """The constraint (or driver) that block i of the program solves: a rod's name, a
    coupler's, or the closure whose pair of axes it keeps normal."""
    kind, _, _, idx, p, _ = prog.ops[i]
    if kind == DOT:                 # p: the known body's vector, after the points
        return cm.rows[cm.dot_row[(p - len(cm.point_names)) // 2]].owner
    if kind == COUPLER:
        return cm.rows[cm.cpl_row[idx]].owner
    if kind == DRIVER:
        return cm.driver_names[idx]
    return cm.rod_names[idx]


def describe(prog: Program | None, cm: CompiledModel) -> dict:
    """How a model is solved, for ``aerolink check``: the method and, for the
    closed form, each block's equation, unknown and kind."""
    if prog is None:
        return {"method": "newton", "blocks": []}
    kinds = {DRIVER: "driver", RSSR: "RSSR loop", SLIDER: "slider and rod", COUPLER: "coupler", DOT: "axes kept normal"}
    blocks = []
    for i, (kind, b, j, idx, p, _) in enumerate(prog.ops):
        if kind < 0:
            continue
        eq = cm.rows[cm.dot_row[(p - len(cm.point_names)) // 2]].label if kind == DOT else block_name(prog, cm, i)
        blocks.append({"equation": eq, "unknown": cm.coordinates[j], "kind": kinds[kind]})
    return {"method": "closed-form", "blocks": blocks}


def coupler_ratios(cm) -> np.ndarray:
    """Each coupler's ratio in kernel units (rad or length per rad or length); NaN for a table."""
    return np.array([np.nan if c.constant is None else c.constant * sb / sa for c, sa, sb in cm.cpl_laws])


def geometry(ops, origin, axis, point_at, length, ratios=(), vectors=None) -> Geometry:
    """Geometry of G variants (leading dimension of every array), with the
    branch sign of each rod or dot block taken from each variant's design
    position, and each coupler block's ratio (kernel units) in its place.

    origin, axis : (G, nb, 3), model length unit; axis any non-zero length;
    point_at : (G, np, 3); length : (G, nr); ratios : (ncouplers,);
    vectors : (nv, 2, 3) the dot rows' vectors (CompiledModel.dot_vectors),
    appended to point_at for the dot blocks.
    """
    from .rotations import skew, unit

    axis = unit(np.asarray(axis, dtype=float))
    origin, point_at = np.asarray(origin, dtype=float), np.asarray(point_at, dtype=float)
    G = max(a.shape[0] for a in (origin, axis, point_at, np.atleast_2d(length)))
    rep = lambda a: np.ascontiguousarray(np.broadcast_to(a, (G,) + a.shape[1:]))
    if vectors is not None and len(vectors):
        point_at = np.concatenate([point_at, np.broadcast_to(np.reshape(vectors, (1, -1, 3)),
                                                             (point_at.shape[0], 2 * len(vectors), 3))], axis=1)
    origin, axis, point_at, length = rep(origin), rep(axis), rep(point_at), rep(np.atleast_2d(length))
    k = skew(axis)
    sign = np.zeros((G, len(ops)))
    for i, (kind, b, _, idx, p, q) in enumerate(ops):
        if kind == COUPLER:
            sign[:, i] = ratios[idx]
        if kind == DOT:            # f'(0) = v . (u x b) at the design position: the root there
            bb = np.einsum("gi,gi->g", point_at[:, p], np.cross(axis[:, b], point_at[:, q]))
            sign[:, i] = np.where(bb >= 0, -1.0, 1.0)
        if kind not in (RSSR, SLIDER):
            continue
        u, o, P, Q = axis[:, b], origin[:, b], point_at[:, p], point_at[:, q]
        if kind == SLIDER:     # the root with e . u of the design position's sign
            s = np.einsum("gi,gi->g", u, P - Q)
            sign[:, i] = np.where(s >= 0, 1.0, -1.0)
        else:                  # f'(0) = b at the design position, and f' = -s R sin(acos k)
            r = P - o
            c = o + u * np.einsum("gi,gi->g", u, r)[:, None] - Q
            bb = np.einsum("gi,gi->g", c, np.cross(u, r))
            sign[:, i] = np.where(bb >= 0, -1.0, 1.0)
    return Geometry(origin, axis, np.ascontiguousarray(np.stack([k, k @ k], axis=2)), point_at, length, sign)


@functools.cache
def kernel():
    """The compiled kernel, :func:`aerolink._kernels.run_with` (numba compiles it on first
    use and caches it on disk), and :func:`aerolink._kernels.run_size`, its workspace's
    length."""
    from ._compile import watch
    from ._kernels import run_size, run_with

    watch()

    return run_with, run_size


def workspace(prog, cm) -> np.ndarray:
    """The kernel's float workspace for program prog of compiled model cm."""
    return np.empty(kernel()[1](len(cm.body_parent), cm.n, prog.geometry.length.shape[1], len(prog.ops)))


_NO_BODIES = np.zeros((0, 0, 24))
"""The kernel's body-state output, not asked for (the reduced equations ask for it)."""


def _output(shape) -> np.ndarray:
    """A zeroed output array.  Large ones come from an anonymous mmap: numpy
    asks the kernel for transparent huge pages, whose first touch can cost
    more than the whole solve (2.5 s against 0.3 s for 864 MB, measured)."""
    nbytes = int(np.prod(shape)) * 8
    if nbytes < 1 << 24:
        return np.zeros(shape)
    return np.frombuffer(mmap.mmap(-1, nbytes), dtype=float).reshape(shape)


def solve(prog: Program, cm: CompiledModel, c, cd, cdd, q_start=None, geom: Geometry | None = None):
    """Closed-form solution of every sample.

    Parameters
    ----------
    c, cd, cdd : (N, nd) arrays, driver values and their derivatives, kernel units
    q_start : (n,) configuration the first sample continues from (default: design)
    geom : variants, one per sample (G = N), or None for the model's own geometry

    Returns
    -------
    q, qd, qdd : (N, n); X, V, A : (N, np, 3); ratio : (N, rod blocks);
    failed : (sample, rod name) of the first dead centre, or None; with
        variants, an (N,) bool array of the variants that cannot assemble
    """
    N, n, npt = c.shape[0], cm.n, len(cm.point_names)
    q, qd, qdd = _output((N, n)), _output((N, n)), _output((N, n))
    X, V, A = _output((N, npt, 3)), _output((N, npt, 3)), _output((N, npt, 3))
    ratio = _output((N, len(prog.ops)))
    bad = np.zeros(N, dtype=np.bool_)
    start = np.zeros(n) if q_start is None else np.asarray(q_start, dtype=float)
    f = np.ascontiguousarray
    g = prog.geometry if geom is None else geom
    if g.size not in (1, N):
        raise ValueError(f"{g.size} geometry variants for {N} samples")
    sample, op = kernel()[0](prog.ops, g.sign, cm.body_parent, cm.body_joint, g.origin, g.axis, g.skew,
                             cm.point_body, g.point_at, g.length, cm.driver_rod,
                             f(c, dtype=float), f(cd, dtype=float), f(cdd, dtype=float), start, q, qd, qdd, X, V, A,
                             _NO_BODIES, ratio, bad, workspace(prog, cm))
    failed = None if sample < 0 else (int(sample), block_name(prog, cm, op))
    if geom is not None and geom.size > 1:
        failed = bad
    return q, qd, qdd, X, V, A, ratio[:, list(prog.rod_ops)], failed
