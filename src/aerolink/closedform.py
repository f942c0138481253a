"""Closed-form kinematics, block by block, compiled with numba.

Where the block-triangular decomposition (:mod:`aerolink.structure`) splits
a linkage into 1x1 blocks of the common kinds, each block is solved in closed
form, one after another, sample by sample, in a scalar loop that numba
compiles to machine code (cached on disk after the first call):

- a coordinate driver: ``q = c(t)``;
- a revolute coordinate closed by one rod (the RSSR loop of REFERENCES.md):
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

from .compiled import FIXED, REVOLUTE, CompiledModel
from .structure import Structure

DRIVER, RSSR, SLIDER = 0, 1, 2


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
    point_at : (G, np, 3); length : (G, nr) nominal rod lengths; sign : (G, ops)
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
    if len(st.kept_rows) != len(cm.rows):
        return None      # redundant equations: not a chain of 1x1 rod blocks
    nb = len(cm.body_names)
    ready = np.zeros(nb + 1, dtype=bool)
    ready[-1] = True                                           # the ground
    rod_of_row = {int(r): i for i, r in enumerate(cm.rod_row)}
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
        """The body whose joint moves a point directly: its own, or the first
        body with a coordinate up a chain of fixed joints (which move nothing)."""
        b = cm.point_body[point]
        while b >= 0 and cm.body_joint[b] == FIXED:
            b = cm.body_parent[b]
        return b

    fixed_children()
    while pending:
        for item in pending:
            row, j = item
            b = int(np.flatnonzero(cm.body_coord == j)[0])
            if not ready[cm.body_parent[b]]:
                continue
            if row in drv_of_row:
                ops.append((DRIVER, b, j, drv_of_row[row], -1, -1))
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
                   geometry(ops, cm.joint_origin[None], cm.joint_axis[None], cm.point_at[None], cm.rod_nominal[None]))


def describe(prog: Program | None, cm: CompiledModel) -> dict:
    """How a model is solved, for ``aerolink check``: the method and, for the
    closed form, each block's equation, unknown and kind."""
    if prog is None:
        return {"method": "newton", "blocks": []}
    kinds = {DRIVER: "driver", RSSR: "RSSR loop", SLIDER: "slider and rod"}
    blocks = []
    for kind, b, j, idx, _, _ in prog.ops:
        if kind < 0:
            continue
        eq = cm.driver_names[idx] if kind == DRIVER else cm.rod_names[idx]
        blocks.append({"equation": eq, "unknown": cm.coordinates[j], "kind": kinds[kind]})
    return {"method": "closed-form", "blocks": blocks}


def geometry(ops, origin, axis, point_at, length) -> Geometry:
    """Geometry of G variants (leading dimension of every array), with the
    branch sign of each rod block taken from each variant's design position.

    origin, axis : (G, nb, 3), model length unit; axis any non-zero length;
    point_at : (G, np, 3); length : (G, nr)
    """
    from .rotations import skew, unit

    axis = unit(np.asarray(axis, dtype=float))
    origin, point_at = np.asarray(origin, dtype=float), np.asarray(point_at, dtype=float)
    G = max(a.shape[0] for a in (origin, axis, point_at, np.atleast_2d(length)))
    rep = lambda a: np.ascontiguousarray(np.broadcast_to(a, (G,) + a.shape[1:]))
    origin, axis, point_at, length = rep(origin), rep(axis), rep(point_at), rep(np.atleast_2d(length))
    k = skew(axis)
    sign = np.zeros((G, len(ops)))
    for i, (kind, b, _, _, p, q) in enumerate(ops):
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


def _kernel_source():
    """The numba kernel (built lazily so that importing aerolink stays cheap)."""
    import numba

    @numba.njit(inline="always")
    def joint_frame(R, t, pa, g, b, axis, origin, ug, og):
        """Body b's joint axis ug and origin og, global, from its parent's pose."""
        for x in range(3):
            ug[x] = R[pa, x, 0] * axis[g, b, 0] + R[pa, x, 1] * axis[g, b, 1] + R[pa, x, 2] * axis[g, b, 2]
            og[x] = (R[pa, x, 0] * origin[g, b, 0] + R[pa, x, 1] * origin[g, b, 1]
                     + R[pa, x, 2] * origin[g, b, 2] + t[pa, x])

    @numba.njit(inline="always")
    def pose(R, t, pa, g, b, revolute, origin, skew2, ug, qj, rot, tmp):
        """Body b's rotation R[b] and translation t[b] at its coordinate qj."""
        if revolute:
            ss, cc_ = np.sin(qj), np.cos(qj)
            for x in range(3):
                for y in range(3):
                    rot[x, y] = (1.0 if x == y else 0.0) + ss * skew2[g, b, 0, x, y] + (1.0 - cc_) * skew2[g, b, 1, x, y]
            for x in range(3):
                for y in range(3):
                    R[b, x, y] = R[pa, x, 0] * rot[0, y] + R[pa, x, 1] * rot[1, y] + R[pa, x, 2] * rot[2, y]
            for x in range(3):
                tmp[x] = origin[g, b, x] - (rot[x, 0] * origin[g, b, 0] + rot[x, 1] * origin[g, b, 1] + rot[x, 2] * origin[g, b, 2])
            for x in range(3):
                t[b, x] = t[pa, x] + R[pa, x, 0] * tmp[0] + R[pa, x, 1] * tmp[1] + R[pa, x, 2] * tmp[2]
        else:
            for x in range(3):
                t[b, x] = t[pa, x] + ug[x] * qj
                for y in range(3):
                    R[b, x, y] = R[pa, x, y]

    @numba.njit(inline="always")
    def place(R, t, b, g, pat, p, out):
        """Point p of body b (row b of R, t), global."""
        for x in range(3):
            out[x] = R[b, x, 0] * pat[g, p, 0] + R[b, x, 1] * pat[g, p, 1] + R[b, x, 2] * pat[g, p, 2] + t[b, x]

    @numba.njit(inline="always")
    def rssr(og, ug, P0, Qx):
        """The RSSR loop of the moved point P0 turning about (og, ug), with the far
        point Qx: P(t) = o + u ur + cos t p + sin t w, and |P - Q|^2 = L^2 reads
        a cos t + b sin t = L^2 - |c|^2 - |p|^2.  Returns ur, p, w, a, b and
        |c|^2 + |p|^2."""
        r0, r1, r2 = P0[0] - og[0], P0[1] - og[1], P0[2] - og[2]
        ur = ug[0] * r0 + ug[1] * r1 + ug[2] * r2
        p0, p1, p2 = r0 - ug[0] * ur, r1 - ug[1] * ur, r2 - ug[2] * ur
        w0 = ug[1] * r2 - ug[2] * r1
        w1 = ug[2] * r0 - ug[0] * r2
        w2 = ug[0] * r1 - ug[1] * r0
        c0, c1, c2 = og[0] + ug[0] * ur - Qx[0], og[1] + ug[1] * ur - Qx[1], og[2] + ug[2] * ur - Qx[2]
        aa = 2.0 * (c0 * p0 + c1 * p1 + c2 * p2)
        bb = 2.0 * (c0 * w0 + c1 * w1 + c2 * w2)
        return ur, p0, p1, p2, w0, w1, w2, aa, bb, c0 * c0 + c1 * c1 + c2 * c2 + p0 * p0 + p1 * p1 + p2 * p2

    @numba.njit(cache=True, fastmath=False)
    def run(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, c, cd, cdd, q_start,
            q, qd, qdd, X, V, A, ratio, failed):
        """Solve every sample n of the driver values c, cd, cdd (N, nd) into
        q, qd, qdd (N, n), X, V, A (N, np, 3) and the rod blocks' toggle ratios
        (N, ops); q_start (n,) is the configuration the first sample continues
        from.  Geometry (sign, origin, axis, skew2, pat, L0) has a leading
        dimension G: 1 for one linkage along a motion, N for N variants, one
        per sample, each continuing from q_start.  Returns (sample, op) of the
        first dead centre, or (-1, -1); with variants, a variant with no real
        root is marked in failed (N,) and filled with NaN instead."""
        N = c.shape[0]
        G = pat.shape[0]
        nb = parent.shape[0]
        nops = ops.shape[0]
        R = np.zeros((nb + 1, 3, 3))
        t = np.zeros((nb + 1, 3))
        w = np.zeros((nb + 1, 3))
        v0 = np.zeros((nb + 1, 3))
        al = np.zeros((nb + 1, 3))
        a0 = np.zeros((nb + 1, 3))
        for k in range(3):
            R[nb, k, k] = 1.0
        qprev = q_start.copy()
        nrod = L0.shape[1]
        L = np.empty(nrod)
        Ld = np.empty(nrod)
        Ldd = np.empty(nrod)
        ug = np.empty(3)
        og = np.empty(3)
        su = np.empty(3)
        P0 = np.empty(3)
        Qx = np.empty(3)
        rot = np.empty((3, 3))
        tmp = np.empty(3)
        vQ = np.empty(3)
        aQ = np.empty(3)
        # (the sample loop below repeats these helpers' arithmetic inline: through the
        # helpers it runs at 3.2 instead of 2.1 us per sample, measured on the seed)
        # the RSSR terms (a, b) at q_start: a block whose (a, b) turns over between
        # samples has passed through a singular position (a = b = 0, where the two
        # branches cross); the fixed branch sign would jump to the other branch
        abp = np.zeros((nops, 2))
        if G == 1:
            for i in range(nops):
                kind, b, j, pp, qq = ops[i, 0], ops[i, 1], ops[i, 2], ops[i, 4], ops[i, 5]
                pa = parent[b] if parent[b] >= 0 else nb
                if kind == -1:
                    for x in range(3):
                        t[b, x] = t[pa, x]
                        for y in range(3):
                            R[b, x, y] = R[pa, x, y]
                    continue
                joint_frame(R, t, pa, 0, b, axis, origin, ug, og)
                if kind == 1:
                    place(R, t, pa, 0, pat, pp, P0)
                    place(R, t, pbody[qq] if pbody[qq] >= 0 else nb, 0, pat, qq, Qx)
                    terms = rssr(og, ug, P0, Qx)
                    abp[i, 0], abp[i, 1] = terms[7], terms[8]
                pose(R, t, pa, 0, b, joint[b] == 0, origin, skew2, ug, q_start[j], rot, tmp)
        for n in range(N):
            g = n if G > 1 else 0
            if G > 1:                                            # every sample its own linkage
                for x in range(qprev.shape[0]):
                    qprev[x] = q_start[x]
            for r in range(nrod):
                L[r] = L0[g, r]
                Ld[r] = 0.0
                Ldd[r] = 0.0
            for k in range(drod.shape[0]):
                if drod[k] >= 0:
                    L[drod[k]] += c[n, k]
                    Ld[drod[k]] = cd[n, k]
                    Ldd[drod[k]] = cdd[n, k]
            bad = False
            for i in range(nops):
                kind, b, j, idx, pp, qq = ops[i, 0], ops[i, 1], ops[i, 2], ops[i, 3], ops[i, 4], ops[i, 5]
                qj = qdj = qddj = ur = p0 = p1 = p2 = w0 = w1 = w2 = 0.0
                P0x = P0y = P0z = vx = vy = vz = ex = ey = ez = den = Lr = Lrd = Lrdd = 0.0
                pa = parent[b] if parent[b] >= 0 else nb
                if kind == -1:                                   # fixed body: its parent's state
                    for x in range(3):
                        t[b, x] = t[pa, x]
                        w[b, x] = w[pa, x]
                        v0[b, x] = v0[pa, x]
                        al[b, x] = al[pa, x]
                        a0[b, x] = a0[pa, x]
                        for y in range(3):
                            R[b, x, y] = R[pa, x, y]
                    continue
                for x in range(3):                               # joint axis and origin, global
                    ug[x] = R[pa, x, 0] * axis[g, b, 0] + R[pa, x, 1] * axis[g, b, 1] + R[pa, x, 2] * axis[g, b, 2]
                    og[x] = (R[pa, x, 0] * origin[g, b, 0] + R[pa, x, 1] * origin[g, b, 1]
                             + R[pa, x, 2] * origin[g, b, 2] + t[pa, x])
                # spatial axis s = (u, o x u) for a revolute joint, (0, u) for a slider
                if joint[b] == 0:
                    su[0] = og[1] * ug[2] - og[2] * ug[1]
                    su[1] = og[2] * ug[0] - og[0] * ug[2]
                    su[2] = og[0] * ug[1] - og[1] * ug[0]
                else:
                    su[0] = ug[0]
                    su[1] = ug[1]
                    su[2] = ug[2]
                if kind == 0:
                    qj, qdj, qddj = c[n, idx], cd[n, idx], cdd[n, idx]
                else:
                    for x in range(3):
                        P0[x] = (R[pa, x, 0] * pat[g, pp, 0] + R[pa, x, 1] * pat[g, pp, 1]
                                 + R[pa, x, 2] * pat[g, pp, 2] + t[pa, x])
                    fb = pbody[qq] if pbody[qq] >= 0 else nb
                    for x in range(3):
                        Qx[x] = R[fb, x, 0] * pat[g, qq, 0] + R[fb, x, 1] * pat[g, qq, 1] + R[fb, x, 2] * pat[g, qq, 2] + t[fb, x]
                    vQ[0] = v0[fb, 0] + w[fb, 1] * Qx[2] - w[fb, 2] * Qx[1]
                    vQ[1] = v0[fb, 1] + w[fb, 2] * Qx[0] - w[fb, 0] * Qx[2]
                    vQ[2] = v0[fb, 2] + w[fb, 0] * Qx[1] - w[fb, 1] * Qx[0]
                    aQ[0] = a0[fb, 0] + al[fb, 1] * Qx[2] - al[fb, 2] * Qx[1] + w[fb, 1] * vQ[2] - w[fb, 2] * vQ[1]
                    aQ[1] = a0[fb, 1] + al[fb, 2] * Qx[0] - al[fb, 0] * Qx[2] + w[fb, 2] * vQ[0] - w[fb, 0] * vQ[2]
                    aQ[2] = a0[fb, 2] + al[fb, 0] * Qx[1] - al[fb, 1] * Qx[0] + w[fb, 0] * vQ[1] - w[fb, 1] * vQ[0]
                    Lr, Lrd, Lrdd = L[idx], Ld[idx], Ldd[idx]
                    if kind == 1:
                        # RSSR: P(t) = o + r_par + cos t r_perp + sin t (u x r)
                        r0, r1, r2 = P0[0] - og[0], P0[1] - og[1], P0[2] - og[2]
                        ur = ug[0] * r0 + ug[1] * r1 + ug[2] * r2
                        p0, p1, p2 = r0 - ug[0] * ur, r1 - ug[1] * ur, r2 - ug[2] * ur
                        w0 = ug[1] * r2 - ug[2] * r1
                        w1 = ug[2] * r0 - ug[0] * r2
                        w2 = ug[0] * r1 - ug[1] * r0
                        c0, c1, c2 = og[0] + ug[0] * ur - Qx[0], og[1] + ug[1] * ur - Qx[1], og[2] + ug[2] * ur - Qx[2]
                        aa = 2.0 * (c0 * p0 + c1 * p1 + c2 * p2)
                        bb = 2.0 * (c0 * w0 + c1 * w1 + c2 * w2)
                        dd = Lr * Lr - (c0 * c0 + c1 * c1 + c2 * c2) - (p0 * p0 + p1 * p1 + p2 * p2)
                        hb = np.hypot(aa, bb)
                        k_ = dd / hb if hb > 0.0 else np.inf
                        ratio[n, i] = abs(k_)
                        if G == 1:
                            hp = np.hypot(abp[i, 0], abp[i, 1])
                            if hp > 0.0 and aa * abp[i, 0] + bb * abp[i, 1] < -0.5 * hb * hp:
                                k_ = np.inf                      # through a singular position
                            abp[i, 0], abp[i, 1] = aa, bb
                        if not abs(k_) <= 1.0:
                            if G == 1:
                                return n, i
                            bad = True
                            break
                        qj = np.arctan2(bb, aa) + sign[g, i] * np.arccos(k_)
                        qj = qj - 2.0 * np.pi * np.floor((qj - qprev[j]) / (2.0 * np.pi) + 0.5)
                    else:
                        # slider: P(s) = P0 + s u
                        c0, c1, c2 = P0[0] - Qx[0], P0[1] - Qx[1], P0[2] - Qx[2]
                        uc = ug[0] * c0 + ug[1] * c1 + ug[2] * c2
                        disc = uc * uc - (c0 * c0 + c1 * c1 + c2 * c2) + Lr * Lr
                        if disc < 0.0:
                            ratio[n, i] = 1.0
                            if G == 1:
                                return n, i
                            bad = True
                            break
                        qj = -uc + sign[g, i] * np.sqrt(disc)
                        cs = (uc + qj) / Lr                      # cosine between rod and slide
                        ratio[n, i] = np.sqrt(max(0.0, 1.0 - cs * cs))
                    # the moved point at the solved position, and its motion for qd_j = 1
                    if joint[b] == 0:
                        ss, cc_ = np.sin(qj), np.cos(qj)
                        P0x = og[0] + ug[0] * ur + cc_ * p0 + ss * w0
                        P0y = og[1] + ug[1] * ur + cc_ * p1 + ss * w1
                        P0z = og[2] + ug[2] * ur + cc_ * p2 + ss * w2
                        dPx = ug[1] * (P0z - og[2]) - ug[2] * (P0y - og[1])
                        dPy = ug[2] * (P0x - og[0]) - ug[0] * (P0z - og[2])
                        dPz = ug[0] * (P0y - og[1]) - ug[1] * (P0x - og[0])
                    else:
                        P0x, P0y, P0z = P0[0] + qj * ug[0], P0[1] + qj * ug[1], P0[2] + qj * ug[2]
                        dPx, dPy, dPz = ug[0], ug[1], ug[2]
                    ex, ey, ez = P0x - Qx[0], P0y - Qx[1], P0z - Qx[2]
                    # velocity of P with qd_j = 0 (the parent's twist at P)
                    vx = v0[pa, 0] + w[pa, 1] * P0z - w[pa, 2] * P0y
                    vy = v0[pa, 1] + w[pa, 2] * P0x - w[pa, 0] * P0z
                    vz = v0[pa, 2] + w[pa, 0] * P0y - w[pa, 1] * P0x
                    den = ex * dPx + ey * dPy + ez * dPz
                    if kind == 1 and G == 1 and abs(den) <= 1e-4 * np.sqrt(
                            (ex * ex + ey * ey + ez * ez) * (dPx * dPx + dPy * dPy + dPz * dPz)):
                        ratio[n, i] = 1.0                        # the rod is normal to the point's path
                        return n, i
                    qdj = (Lr * Lrd - (ex * (vx - vQ[0]) + ey * (vy - vQ[1]) + ez * (vz - vQ[2]))) / den
                    vx += dPx * qdj
                    vy += dPy * qdj
                    vz += dPz * qdj
                # body state: rotation, translation, twist and its derivative (qdd_j = 0 first)
                if joint[b] == 0:
                    ss, cc_ = np.sin(qj), np.cos(qj)
                    for x in range(3):
                        for y in range(3):
                            rot[x, y] = (1.0 if x == y else 0.0) + ss * skew2[g, b, 0, x, y] + (1.0 - cc_) * skew2[g, b, 1, x, y]
                    for x in range(3):
                        for y in range(3):
                            R[b, x, y] = R[pa, x, 0] * rot[0, y] + R[pa, x, 1] * rot[1, y] + R[pa, x, 2] * rot[2, y]
                    for x in range(3):
                        tmp[x] = origin[g, b, x] - (rot[x, 0] * origin[g, b, 0] + rot[x, 1] * origin[g, b, 1] + rot[x, 2] * origin[g, b, 2])
                    for x in range(3):
                        t[b, x] = t[pa, x] + R[pa, x, 0] * tmp[0] + R[pa, x, 1] * tmp[1] + R[pa, x, 2] * tmp[2]
                    for x in range(3):
                        w[b, x] = w[pa, x] + ug[x] * qdj
                    # (w_p, v0_p) x* (u, o x u) qd_j
                    al[b, 0] = al[pa, 0] + (w[pa, 1] * ug[2] - w[pa, 2] * ug[1]) * qdj
                    al[b, 1] = al[pa, 1] + (w[pa, 2] * ug[0] - w[pa, 0] * ug[2]) * qdj
                    al[b, 2] = al[pa, 2] + (w[pa, 0] * ug[1] - w[pa, 1] * ug[0]) * qdj
                    a0[b, 0] = a0[pa, 0] + (w[pa, 1] * su[2] - w[pa, 2] * su[1] + v0[pa, 1] * ug[2] - v0[pa, 2] * ug[1]) * qdj
                    a0[b, 1] = a0[pa, 1] + (w[pa, 2] * su[0] - w[pa, 0] * su[2] + v0[pa, 2] * ug[0] - v0[pa, 0] * ug[2]) * qdj
                    a0[b, 2] = a0[pa, 2] + (w[pa, 0] * su[1] - w[pa, 1] * su[0] + v0[pa, 0] * ug[1] - v0[pa, 1] * ug[0]) * qdj
                else:
                    for x in range(3):
                        t[b, x] = t[pa, x] + ug[x] * qj
                        w[b, x] = w[pa, x]
                        al[b, x] = al[pa, x]
                        for y in range(3):
                            R[b, x, y] = R[pa, x, y]
                    a0[b, 0] = a0[pa, 0] + (w[pa, 1] * ug[2] - w[pa, 2] * ug[1]) * qdj
                    a0[b, 1] = a0[pa, 1] + (w[pa, 2] * ug[0] - w[pa, 0] * ug[2]) * qdj
                    a0[b, 2] = a0[pa, 2] + (w[pa, 0] * ug[1] - w[pa, 1] * ug[0]) * qdj
                for x in range(3):
                    v0[b, x] = v0[pa, x] + su[x] * qdj
                if kind != 0:
                    # acceleration of P with qdd_j = 0, then qdd_j from the rod's second derivative
                    ax = a0[b, 0] + al[b, 1] * P0z - al[b, 2] * P0y + w[b, 1] * vz - w[b, 2] * vy
                    ay = a0[b, 1] + al[b, 2] * P0x - al[b, 0] * P0z + w[b, 2] * vx - w[b, 0] * vz
                    az = a0[b, 2] + al[b, 0] * P0y - al[b, 1] * P0x + w[b, 0] * vy - w[b, 1] * vx
                    rx, ry, rz = vx - vQ[0], vy - vQ[1], vz - vQ[2]
                    qddj = (Lrd * Lrd + Lr * Lrdd - (rx * rx + ry * ry + rz * rz)
                            - (ex * (ax - aQ[0]) + ey * (ay - aQ[1]) + ez * (az - aQ[2]))) / den
                if joint[b] == 0:
                    for x in range(3):
                        al[b, x] += ug[x] * qddj
                for x in range(3):
                    a0[b, x] += su[x] * qddj
                q[n, j] = qj
                qd[n, j] = qdj
                qdd[n, j] = qddj
                qprev[j] = qj
            if bad:                  # a variant that cannot assemble: NaN, and on to the next
                failed[n] = True
                for x in range(q.shape[1]):
                    q[n, x] = qd[n, x] = qdd[n, x] = np.nan
                for p in range(pbody.shape[0]):
                    for x in range(3):
                        X[n, p, x] = V[n, p, x] = A[n, p, x] = np.nan
                continue
            for p in range(pbody.shape[0]):                      # every point
                b = pbody[p] if pbody[p] >= 0 else nb
                for x in range(3):
                    X[n, p, x] = R[b, x, 0] * pat[g, p, 0] + R[b, x, 1] * pat[g, p, 1] + R[b, x, 2] * pat[g, p, 2] + t[b, x]
                V[n, p, 0] = v0[b, 0] + w[b, 1] * X[n, p, 2] - w[b, 2] * X[n, p, 1]
                V[n, p, 1] = v0[b, 1] + w[b, 2] * X[n, p, 0] - w[b, 0] * X[n, p, 2]
                V[n, p, 2] = v0[b, 2] + w[b, 0] * X[n, p, 1] - w[b, 1] * X[n, p, 0]
                A[n, p, 0] = (a0[b, 0] + al[b, 1] * X[n, p, 2] - al[b, 2] * X[n, p, 1]
                              + w[b, 1] * V[n, p, 2] - w[b, 2] * V[n, p, 1])
                A[n, p, 1] = (a0[b, 1] + al[b, 2] * X[n, p, 0] - al[b, 0] * X[n, p, 2]
                              + w[b, 2] * V[n, p, 0] - w[b, 0] * V[n, p, 2])
                A[n, p, 2] = (a0[b, 2] + al[b, 0] * X[n, p, 1] - al[b, 1] * X[n, p, 0]
                              + w[b, 0] * V[n, p, 1] - w[b, 1] * V[n, p, 0])
        return -1, -1

    return run


@functools.cache
def kernel():
    """The compiled kernel (numba compiles it on first use and caches it on disk)."""
    return _kernel_source()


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
    sample, op = kernel()(prog.ops, g.sign, cm.body_parent, cm.body_joint, g.origin, g.axis, g.skew,
                          cm.point_body, g.point_at, g.length, cm.driver_rod,
                          f(c, dtype=float), f(cd, dtype=float), f(cdd, dtype=float), start, q, qd, qdd, X, V, A, ratio, bad)
    failed = None if sample < 0 else (int(sample), cm.rod_names[prog.ops[op, 3]])
    if geom is not None and geom.size > 1:
        failed = bad
    return q, qd, qdd, X, V, A, ratio[:, list(prog.rod_ops)], failed
