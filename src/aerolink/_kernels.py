"""The numba kernels, at module level so that numba caches them on disk.

- :func:`run_with`: the closed-form kinematics of :mod:`aerolink.closedform`, sample by
  sample (see that module for the method);
- :func:`equations` and :func:`derivative`: the reduced equations of motion of
  :mod:`aerolink.reduced`, built on :func:`run_with`.

Imported lazily (by ``closedform.kernel()`` and ``reduced.Compiled``), so that
importing aerolink stays cheap.  The first call compiles (a few seconds), later
processes load the compiled code from ``__pycache__``.
"""
import numba
import numpy as np
from numba.core import cgutils, types
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic, register_jitable
from numba.np.arrayobj import make_array, populate_array

from . import _layout as layout, joints
from ._compile import fresh
from .joints import REVOLUTE


@intrinsic
def _shaped(typingctx, a, shape):
    """a.reshape(shape) for a C-contiguous a of at least prod(shape) elements (not
    checked): the same view as numba's reshape, with its strides built inline.  numba's
    reshape calls two out-of-line helpers per view (normalize_reshape_value and
    numba_attempt_nocopy_reshape) and hands them the shape and strides through memory, so
    that LLVM knows no view's strides afterwards; with some 60 views per call that made a
    derivative evaluation of the seed 6.1 us instead of 3.2 us (measured)."""
    if not (isinstance(a, types.Array) and a.layout == "C" and isinstance(shape, types.UniTuple)
            and isinstance(shape.dtype, types.Integer)):
        return None
    nd = shape.count
    ret = a.copy(ndim=nd, layout="C")

    def codegen(context, builder, sig, args):
        ary = make_array(sig.args[0])(context, builder, args[0])
        dims = [context.cast(builder, d, shape.dtype, types.intp) for d in cgutils.unpack_tuple(builder, args[1], nd)]
        strides = [None] * nd
        step = ary.itemsize
        for i in range(nd - 1, -1, -1):
            strides[i] = step
            step = builder.mul(step, dims[i])
        view = make_array(sig.return_type)(context, builder)
        populate_array(view, data=ary.data, shape=dims, strides=strides, itemsize=ary.itemsize,
                       meminfo=ary.meminfo, parent=ary.parent)
        return impl_ret_borrowed(context, builder, sig.return_type, view._getvalue())

    return ret(a, shape), codegen


# ---- closed-form kinematics ---------------------------------------------------------------


@numba.njit(inline="always")
def place(R, t, b, g, pat, p, out):
    """Point p of body b (row b of R, t), global."""
    for x in range(3):
        out[x] = R[b, x, 0] * pat[g, p, 0] + R[b, x, 1] * pat[g, p, 1] + R[b, x, 2] * pat[g, p, 2] + t[b, x]


@numba.njit(inline="always")
def rssr_ab(og, ug, P0, Qx):
    """The RSSR loop of the moved point P0 turning about (og, ug), with the far
    point Qx: P(t) = o + u ur + cos t p + sin t w, and |P - Q|^2 = L^2 reads
    a cos t + b sin t = L^2 - |c|^2 - |p|^2.  Returns (a, b), with the sample
    loop's arithmetic."""
    r0, r1, r2 = P0[0] - og[0], P0[1] - og[1], P0[2] - og[2]
    ur = ug[0] * r0 + ug[1] * r1 + ug[2] * r2
    p0, p1, p2 = r0 - ug[0] * ur, r1 - ug[1] * ur, r2 - ug[2] * ur
    w0 = ug[1] * r2 - ug[2] * r1
    w1 = ug[2] * r0 - ug[0] * r2
    w2 = ug[0] * r1 - ug[1] * r0
    c0, c1, c2 = og[0] + ug[0] * ur - Qx[0], og[1] + ug[1] * ur - Qx[1], og[2] + ug[2] * ur - Qx[2]
    return 2.0 * (c0 * p0 + c1 * p1 + c2 * p2), 2.0 * (c0 * w0 + c1 * w1 + c2 * w2)


@register_jitable
def run_size(nb, n, nrod, nops):
    """Length of the float workspace of :func:`run_with` for nb bodies, n coordinates,
    nrod rods and nops ops."""
    return 24 * (nb + 1) + n + 3 * nrod + 24 + 2 * nops


@numba.njit(cache=True, fastmath=False)
def run_with(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, c, cd, cdd, q_start,
             q, qd, qdd, X, V, A, BS, ratio, failed, work):
    """Solve every sample n of the driver values c, cd, cdd (N, nd) into
    q, qd, qdd (N, n), X, V, A (N, np, 3) and the rod blocks' toggle ratios
    (N, ops); q_start (n,) is the configuration the first sample continues
    from.  Geometry (sign, origin, axis, skew2, pat, L0) has a leading
    dimension G: 1 for one linkage along a motion, N for N variants, one
    per sample, each continuing from q_start.  Returns (sample, op) of the
    first dead centre, or (-1, -1); with variants, a variant with no real
    root is marked in failed (N,) and filled with NaN instead.  work: floats, at
    least :func:`run_size` (their contents on entry do not matter; nothing is allocated)."""
    N = c.shape[0]
    G = pat.shape[0]
    nb = parent.shape[0]
    nops = ops.shape[0]
    nrod = L0.shape[1]
    size = run_size(nb, q_start.shape[0], nrod, nops)
    for i in range(size):
        work[i] = 0.0
    o = 9 * (nb + 1)
    R = _shaped(work[0:o], (nb + 1, 3, 3))
    t = _shaped(work[o:o + 3 * (nb + 1)], (nb + 1, 3))
    o += 3 * (nb + 1)
    w = _shaped(work[o:o + 3 * (nb + 1)], (nb + 1, 3))
    o += 3 * (nb + 1)
    v0 = _shaped(work[o:o + 3 * (nb + 1)], (nb + 1, 3))
    o += 3 * (nb + 1)
    al = _shaped(work[o:o + 3 * (nb + 1)], (nb + 1, 3))
    o += 3 * (nb + 1)
    a0 = _shaped(work[o:o + 3 * (nb + 1)], (nb + 1, 3))
    o += 3 * (nb + 1)
    for k in range(3):
        R[nb, k, k] = 1.0
    qprev = work[o:o + q_start.shape[0]]
    o += q_start.shape[0]
    for x in range(q_start.shape[0]):
        qprev[x] = q_start[x]
    L = work[o:o + nrod]
    Ld = work[o + nrod:o + 2 * nrod]
    Ldd = work[o + 2 * nrod:o + 3 * nrod]
    o += 3 * nrod
    ug = work[o:o + 3]
    og = work[o + 3:o + 6]
    Pw = work[o + 6:o + 9]
    Qw = work[o + 9:o + 12]
    tmp = work[o + 12:o + 15]
    rot = _shaped(work[o + 15:o + 24], (3, 3))
    o += 24
    # the RSSR terms (a, b) at q_start: a block whose (a, b) turns over between
    # samples has passed through a singular position (a = b = 0, where the two
    # branches cross); the fixed branch sign would jump to the other branch.  With one
    # linkage the loop starts at sample -1, q_start itself, which poses the bodies there
    # and records these terms, nothing else (a copy of the pose code before the loop
    # cost a second of compile)
    abp = _shaped(work[o:o + 2 * nops], (nops, 2))
    for n in range(-1 if G == 1 and N > 0 else 0, N):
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
            kb = nb
            P0x = P0y = P0z = vx = vy = vz = ex = ey = ez = den = Lr = Lrd = Lrdd = 0.0
            P0 = P1 = P2 = Q0 = Q1 = Q2 = vQ0 = vQ1 = vQ2 = aQ0 = aQ1 = aQ2 = 0.0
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
            # the small vectors below are scalars, read from the work slices once: every
            # array item numba types and lowers on its own, and there were hundreds
            u0, u1, u2 = ug[0], ug[1], ug[2]
            o0, o1, o2 = og[0], og[1], og[2]
            wp0, wp1, wp2 = w[pa, 0], w[pa, 1], w[pa, 2]         # the parent's twist
            vp0, vp1, vp2 = v0[pa, 0], v0[pa, 1], v0[pa, 2]
            lp0, lp1, lp2 = al[pa, 0], al[pa, 1], al[pa, 2]      # and its derivative
            ap0, ap1, ap2 = a0[pa, 0], a0[pa, 1], a0[pa, 2]
            # spatial axis s = (u, o x u) for a revolute joint, (0, u) for a slider
            if joint[b] == REVOLUTE:
                s0, s1, s2 = o1 * u2 - o2 * u1, o2 * u0 - o0 * u2, o0 * u1 - o1 * u0
            else:
                s0, s1, s2 = u0, u1, u2
            if n < 0:                                        # sample -1: the pose at q_start
                qj = q_start[j]
                if kind == 1:
                    place(R, t, pa, 0, pat, pp, Pw)
                    place(R, t, pbody[qq] if pbody[qq] >= 0 else nb, 0, pat, qq, Qw)
                    abp[i, 0], abp[i, 1] = rssr_ab(og, ug, Pw, Qw)
            elif kind == 0:
                qj, qdj, qddj = c[n, idx], cd[n, idx], cdd[n, idx]
            elif kind == 3:                                  # coupler: q_j = r q_pp (r in sign)
                qj, qdj, qddj = sign[g, i] * q[n, pp], sign[g, i] * qd[n, pp], sign[g, i] * qdd[n, pp]
            elif kind == 4:
                # dot: (R_k a) . (R_b b) = 0 for the turn q_j of body b; body k (index idx,
                # -1 the ground) is known; a, b are the vectors pat[pp], pat[qq] (design)
                kb = idx if idx >= 0 else nb
                for x in range(3):
                    Pw[x] = R[kb, x, 0] * pat[g, pp, 0] + R[kb, x, 1] * pat[g, pp, 1] + R[kb, x, 2] * pat[g, pp, 2]
                    Qw[x] = R[pa, x, 0] * pat[g, qq, 0] + R[pa, x, 1] * pat[g, qq, 1] + R[pa, x, 2] * pat[g, qq, 2]
                P0, P1, P2 = Pw[0], Pw[1], Pw[2]
                Q0, Q1, Q2 = Qw[0], Qw[1], Qw[2]
                ub = u0 * Q0 + u1 * Q1 + u2 * Q2
                p0, p1, p2 = Q0 - u0 * ub, Q1 - u1 * ub, Q2 - u2 * ub      # b normal to the axis
                w0 = u1 * Q2 - u2 * Q1
                w1 = u2 * Q0 - u0 * Q2
                w2 = u0 * Q1 - u1 * Q0
                aa = P0 * p0 + P1 * p1 + P2 * p2
                bb = P0 * w0 + P1 * w1 + P2 * w2
                cc = (P0 * u0 + P1 * u1 + P2 * u2) * ub
                hb = np.hypot(aa, bb)
                k_ = -cc / hb if hb > 0.0 else np.inf
                ratio[n, i] = abs(k_)
                if not abs(k_) <= 1.0:
                    if G == 1:
                        return n, i
                    bad = True
                    break
                qj = np.arctan2(bb, aa) + sign[g, i] * np.arccos(k_)
                qj = qj - 2.0 * np.pi * np.floor((qj - qprev[j]) / (2.0 * np.pi) + 0.5)
                ss, cc_ = np.sin(qj), np.cos(qj)
                ex, ey, ez = u0 * ub + cc_ * p0 + ss * w0, u1 * ub + cc_ * p1 + ss * w1, u2 * ub + cc_ * p2 + ss * w2
                # rates: d/dt (v . e) = (w_k x v) . e + v . ((w_pa + u qd_j) x e) = 0
                vx = w[kb, 1] * P2 - w[kb, 2] * P1                # dv/dt
                vy = w[kb, 2] * P0 - w[kb, 0] * P2
                vz = w[kb, 0] * P1 - w[kb, 1] * P0
                dPx = u1 * ez - u2 * ey                           # u x e
                dPy = u2 * ex - u0 * ez
                dPz = u0 * ey - u1 * ex
                den = P0 * dPx + P1 * dPy + P2 * dPz
                if den == 0.0:
                    ratio[n, i] = 1.0
                    if G == 1:
                        return n, i
                    bad = True
                    break
                P0x = vx * ex + vy * ey + vz * ez + (P0 * (wp1 * ez - wp2 * ey)
                                                     + P1 * (wp2 * ex - wp0 * ez)
                                                     + P2 * (wp0 * ey - wp1 * ex))
                qdj = -P0x / den
            else:
                for x in range(3):
                    Pw[x] = (R[pa, x, 0] * pat[g, pp, 0] + R[pa, x, 1] * pat[g, pp, 1]
                             + R[pa, x, 2] * pat[g, pp, 2] + t[pa, x])
                fb = pbody[qq] if pbody[qq] >= 0 else nb
                for x in range(3):
                    Qw[x] = R[fb, x, 0] * pat[g, qq, 0] + R[fb, x, 1] * pat[g, qq, 1] + R[fb, x, 2] * pat[g, qq, 2] + t[fb, x]
                P0, P1, P2 = Pw[0], Pw[1], Pw[2]
                Q0, Q1, Q2 = Qw[0], Qw[1], Qw[2]
                wf0, wf1, wf2 = w[fb, 0], w[fb, 1], w[fb, 2]
                lf0, lf1, lf2 = al[fb, 0], al[fb, 1], al[fb, 2]
                vQ0 = v0[fb, 0] + wf1 * Q2 - wf2 * Q1
                vQ1 = v0[fb, 1] + wf2 * Q0 - wf0 * Q2
                vQ2 = v0[fb, 2] + wf0 * Q1 - wf1 * Q0
                aQ0 = a0[fb, 0] + lf1 * Q2 - lf2 * Q1 + wf1 * vQ2 - wf2 * vQ1
                aQ1 = a0[fb, 1] + lf2 * Q0 - lf0 * Q2 + wf2 * vQ0 - wf0 * vQ2
                aQ2 = a0[fb, 2] + lf0 * Q1 - lf1 * Q0 + wf0 * vQ1 - wf1 * vQ0
                Lr, Lrd, Lrdd = L[idx], Ld[idx], Ldd[idx]
                if kind == 1:
                    # RSSR: P(t) = o + r_par + cos t r_perp + sin t (u x r)
                    r0, r1, r2 = P0 - o0, P1 - o1, P2 - o2
                    ur = u0 * r0 + u1 * r1 + u2 * r2
                    p0, p1, p2 = r0 - u0 * ur, r1 - u1 * ur, r2 - u2 * ur
                    w0 = u1 * r2 - u2 * r1
                    w1 = u2 * r0 - u0 * r2
                    w2 = u0 * r1 - u1 * r0
                    c0, c1, c2 = o0 + u0 * ur - Q0, o1 + u1 * ur - Q1, o2 + u2 * ur - Q2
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
                    c0, c1, c2 = P0 - Q0, P1 - Q1, P2 - Q2
                    uc = u0 * c0 + u1 * c1 + u2 * c2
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
                if joint[b] == REVOLUTE:
                    ss, cc_ = np.sin(qj), np.cos(qj)
                    P0x = o0 + u0 * ur + cc_ * p0 + ss * w0
                    P0y = o1 + u1 * ur + cc_ * p1 + ss * w1
                    P0z = o2 + u2 * ur + cc_ * p2 + ss * w2
                    dPx = u1 * (P0z - o2) - u2 * (P0y - o1)
                    dPy = u2 * (P0x - o0) - u0 * (P0z - o2)
                    dPz = u0 * (P0y - o1) - u1 * (P0x - o0)
                else:
                    P0x, P0y, P0z = P0 + qj * u0, P1 + qj * u1, P2 + qj * u2
                    dPx, dPy, dPz = u0, u1, u2
                ex, ey, ez = P0x - Q0, P0y - Q1, P0z - Q2
                # velocity of P with qd_j = 0 (the parent's twist at P)
                vx = vp0 + wp1 * P0z - wp2 * P0y
                vy = vp1 + wp2 * P0x - wp0 * P0z
                vz = vp2 + wp0 * P0y - wp1 * P0x
                den = ex * dPx + ey * dPy + ez * dPz
                if den == 0.0:                               # exactly at a dead centre: no rate
                    ratio[n, i] = 1.0
                    if G == 1:
                        return n, i
                    bad = True
                    break
                if kind == 1 and G == 1 and abs(den) <= 1e-4 * np.sqrt(
                        (ex * ex + ey * ey + ez * ez) * (dPx * dPx + dPy * dPy + dPz * dPz)):
                    ratio[n, i] = 1.0                        # the rod is normal to the point's path
                    return n, i
                qdj = (Lr * Lrd - (ex * (vx - vQ0) + ey * (vy - vQ1) + ez * (vz - vQ2))) / den
                vx += dPx * qdj
                vy += dPy * qdj
                vz += dPz * qdj
            # body state: rotation, translation, twist and its derivative (qdd_j = 0 first)
            if joint[b] == REVOLUTE:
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
                wb0, wb1, wb2 = wp0 + u0 * qdj, wp1 + u1 * qdj, wp2 + u2 * qdj
                # (w_p, v0_p) x* (u, o x u) qd_j
                lb0 = lp0 + (wp1 * u2 - wp2 * u1) * qdj
                lb1 = lp1 + (wp2 * u0 - wp0 * u2) * qdj
                lb2 = lp2 + (wp0 * u1 - wp1 * u0) * qdj
                ab0 = ap0 + (wp1 * s2 - wp2 * s1 + vp1 * u2 - vp2 * u1) * qdj
                ab1 = ap1 + (wp2 * s0 - wp0 * s2 + vp2 * u0 - vp0 * u2) * qdj
                ab2 = ap2 + (wp0 * s1 - wp1 * s0 + vp0 * u1 - vp1 * u0) * qdj
            else:
                for x in range(3):
                    t[b, x] = t[pa, x] + ug[x] * qj
                    for y in range(3):
                        R[b, x, y] = R[pa, x, y]
                wb0, wb1, wb2 = wp0, wp1, wp2
                lb0, lb1, lb2 = lp0, lp1, lp2
                ab0 = ap0 + (wp1 * u2 - wp2 * u1) * qdj
                ab1 = ap1 + (wp2 * u0 - wp0 * u2) * qdj
                ab2 = ap2 + (wp0 * u1 - wp1 * u0) * qdj
            if n < 0:                                        # (no rates at q_start)
                continue
            if kind == 4:
                # d2/dt2 (v . e) = vdd . e + 2 vd . ed + v . edd = 0, edd = edd0 + (u x e) qdd_j
                edx = wb1 * ez - wb2 * ey
                edy = wb2 * ex - wb0 * ez
                edz = wb0 * ey - wb1 * ex
                e0x = lb1 * ez - lb2 * ey + wb1 * edz - wb2 * edy
                e0y = lb2 * ex - lb0 * ez + wb2 * edx - wb0 * edz
                e0z = lb0 * ey - lb1 * ex + wb0 * edy - wb1 * edx
                vdx = al[kb, 1] * P2 - al[kb, 2] * P1 + w[kb, 1] * vz - w[kb, 2] * vy
                vdy = al[kb, 2] * P0 - al[kb, 0] * P2 + w[kb, 2] * vx - w[kb, 0] * vz
                vdz = al[kb, 0] * P1 - al[kb, 1] * P0 + w[kb, 0] * vy - w[kb, 1] * vx
                qddj = -(vdx * ex + vdy * ey + vdz * ez + 2.0 * (vx * edx + vy * edy + vz * edz)
                         + P0 * e0x + P1 * e0y + P2 * e0z) / den
            if kind == 1 or kind == 2:
                # acceleration of P with qdd_j = 0, then qdd_j from the rod's second derivative
                ax = ab0 + lb1 * P0z - lb2 * P0y + wb1 * vz - wb2 * vy
                ay = ab1 + lb2 * P0x - lb0 * P0z + wb2 * vx - wb0 * vz
                az = ab2 + lb0 * P0y - lb1 * P0x + wb0 * vy - wb1 * vx
                rx, ry, rz = vx - vQ0, vy - vQ1, vz - vQ2
                qddj = (Lrd * Lrd + Lr * Lrdd - (rx * rx + ry * ry + rz * rz)
                        - (ex * (ax - aQ0) + ey * (ay - aQ1) + ez * (az - aQ2))) / den
            if joint[b] == REVOLUTE:
                lb0, lb1, lb2 = lb0 + u0 * qddj, lb1 + u1 * qddj, lb2 + u2 * qddj
            w[b, 0], w[b, 1], w[b, 2] = wb0, wb1, wb2
            v0[b, 0], v0[b, 1], v0[b, 2] = vp0 + s0 * qdj, vp1 + s1 * qdj, vp2 + s2 * qdj
            al[b, 0], al[b, 1], al[b, 2] = lb0, lb1, lb2
            a0[b, 0], a0[b, 1], a0[b, 2] = ab0 + s0 * qddj, ab1 + s1 * qddj, ab2 + s2 * qddj
            q[n, j] = qj
            qd[n, j] = qdj
            qdd[n, j] = qddj
            qprev[j] = qj
        if n < 0:                # (sample -1 has no outputs)
            continue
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
            x0, x1, x2 = X[n, p, 0], X[n, p, 1], X[n, p, 2]
            wb0, wb1, wb2 = w[b, 0], w[b, 1], w[b, 2]
            lb0, lb1, lb2 = al[b, 0], al[b, 1], al[b, 2]
            V[n, p, 0] = vx = v0[b, 0] + wb1 * x2 - wb2 * x1
            V[n, p, 1] = vy = v0[b, 1] + wb2 * x0 - wb0 * x2
            V[n, p, 2] = vz = v0[b, 2] + wb0 * x1 - wb1 * x0
            A[n, p, 0] = a0[b, 0] + lb1 * x2 - lb2 * x1 + wb1 * vz - wb2 * vy
            A[n, p, 1] = a0[b, 1] + lb2 * x0 - lb0 * x2 + wb2 * vx - wb0 * vz
            A[n, p, 2] = a0[b, 2] + lb0 * x1 - lb1 * x0 + wb0 * vy - wb1 * vx
        for b in range(BS.shape[1]):                         # body states, when asked for
            for x in range(3):
                for y in range(3):
                    BS[n, b, 3 * x + y] = R[b, x, y]
                BS[n, b, 9 + x] = t[b, x]
                BS[n, b, 12 + x] = w[b, x]
                BS[n, b, 15 + x] = v0[b, x]
                BS[n, b, 18 + x] = al[b, x]
                BS[n, b, 21 + x] = a0[b, x]
    return -1, -1


# ---- reduced equations of motion ----------------------------------------------------------


@numba.njit(inline="always")
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@numba.njit(inline="always")
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(inline="always")
def vec(a, i):
    return (a[i, 0], a[i, 1], a[i, 2])


@numba.njit(inline="always")
def mat(M, v):
    return (M[0, 0] * v[0] + M[0, 1] * v[1] + M[0, 2] * v[2], M[1, 0] * v[0] + M[1, 1] * v[1] + M[1, 2] * v[2],
            M[2, 0] * v[0] + M[2, 1] * v[1] + M[2, 2] * v[2])


@numba.njit(cache=True)
def rotvec_jinv(Rr):
    """The rotation vector theta of a rotation matrix and J_l^-1(theta), the inverse of
    SO(3)'s left Jacobian (d theta = J^-1 d phi for a rotation d phi on the left).  The
    kernels call :func:`rotvec_jinv_into`; this small kernel is the tests' way in (and
    their probe of the first-use compile notice)."""
    J = np.empty((3, 3))
    th = rotvec_jinv_into(Rr, J)
    return th, J


@numba.njit(inline="always")
def rotvec_jinv_into(Rr, J):
    """:func:`rotvec_jinv` with J^-1 written into J (3, 3); returns theta."""
    tr = Rr[0, 0] + Rr[1, 1] + Rr[2, 2]
    c = min(1.0, max(-1.0, 0.5 * (tr - 1.0)))
    a = np.arccos(c)
    s0, s1, s2 = 0.5 * (Rr[2, 1] - Rr[1, 2]), 0.5 * (Rr[0, 2] - Rr[2, 0]), 0.5 * (Rr[1, 0] - Rr[0, 1])
    if a < 1e-4:
        f = 1.0 + a * a / 6.0
        th = (s0 * f, s1 * f, s2 * f)
    elif a > np.pi - 1e-4:                  # near a half turn: the axis from the symmetric part
        i = 0
        if Rr[1, 1] > Rr[i, i]:
            i = 1
        if Rr[2, 2] > Rr[i, i]:
            i = 2
        col = (0.5 * (Rr[0, i] + Rr[i, 0]), 0.5 * (Rr[1, i] + Rr[i, 1]), 0.5 * (Rr[2, i] + Rr[i, 2]))
        l0 = 0.5 * (Rr[0, 0] + 1.0) if i == 0 else col[0]
        l1 = 0.5 * (Rr[1, 1] + 1.0) if i == 1 else col[1]
        l2 = 0.5 * (Rr[2, 2] + 1.0) if i == 2 else col[2]
        nrm = np.sqrt(l0 ** 2 + l1 ** 2 + l2 ** 2)
        k0, k1, k2 = l0 / nrm, l1 / nrm, l2 / nrm
        if k0 * s0 + k1 * s1 + k2 * s2 < 0.0:
            k0, k1, k2 = -k0, -k1, -k2
        th = (a * k0, a * k1, a * k2)
    else:
        f = a / np.sin(a)
        th = (s0 * f, s1 * f, s2 * f)
    cc = 1.0 / 12.0 + a * a / 720.0 if a < 1e-4 else 1.0 / (a * a) - (1.0 + np.cos(a)) / (2.0 * a * np.sin(a))
    for x in range(3):                      # J = I - K / 2 + cc K K, K the skew matrix of theta
        for y in range(3):
            kk = _skew(th, x, 0) * _skew(th, 0, y) + _skew(th, x, 1) * _skew(th, 1, y) + _skew(th, x, 2) * _skew(th, 2, y)
            J[x, y] = ((1.0 if x == y else 0.0) - 0.5 * _skew(th, x, y)) + cc * kk
    return th


@numba.njit(inline="always")
def _skew(th, x, y):
    """Entry (x, y) of the skew matrix of th (th x v = K v)."""
    if x == y:
        return 0.0
    if x == 0:
        return -th[2] if y == 1 else th[1]
    if x == 1:
        return th[2] if y == 0 else -th[0]
    return -th[1] if y == 0 else th[0]


@numba.njit(inline="always")
def _ints(D, O, s):
    """Section s of the packed integers, one row per item of its declared width
    (aerolink._layout.INT_WIDTH)."""
    width = layout.INT_WIDTH[s]
    return _shaped(D[O[s]:O[s + 1]], ((O[s + 1] - O[s]) // width, width))


@numba.njit(inline="always")
def _floats(D, O, s, width=-1):
    """Section s of the packed floats, one row per item of its declared width
    (aerolink._layout.FLOAT_WIDTH), or of width (the hinge-moment tables')."""
    if width < 0:
        width = layout.FLOAT_WIDTH[s]
    if width == 0:
        return _shaped(D[O[s]:O[s]], (0, 1))
    return _shaped(D[O[s]:O[s + 1]], ((O[s + 1] - O[s]) // width, width))


SMALL_WORK, SINGULAR = layout.SMALL_WORK, layout.SINGULAR     # the statuses (see aerolink._layout)


@register_jitable
def equations_size(k, n, npx, nb, nops, nrod, nf, nd):
    """Length of the float workspace of :func:`equations` (k independent coordinates, n
    coordinates, npx points, nb bodies, nops ops, nrod rods, nf body frames, nd >= k columns
    of drivers and rods: the length of its drod); the flags workspace takes nd + 1 entries."""
    S = nd + 1
    return (3 * S * nd + 3 * S * n + 9 * S * npx + 24 * S * nb + S * nops + n + 18 * nf + 6 * nf * S
            + 15 + 6 * S + 45 + nd + (nd - k) * k + run_size(nb, n, nrod, nops))


@register_jitable
def derivative_size(k, n, npx, nb, nops, nrod, nf, nd):
    """Length of the float workspace of :func:`derivative`: that of :func:`equations`, then dy/dt
    and the (k + 1)-square system."""
    return equations_size(k, n, npx, nb, nops, nrod, nf, nd) + 2 * k + 2 + (k + 1) * (k + 2)


@register_jitable
def sizes(DI, IO):
    """(k, n, npx, mt, nf) of a model's packed integers (see aerolink._layout)."""
    return (DI[IO[layout.SIZES]], DI[IO[layout.SIZES] + 1], DI[IO[layout.SIZES] + 2], DI[IO[layout.SIZES] + 3],
            IO[layout.FRAMES + 1] - IO[layout.FRAMES])


@numba.njit(inline="always")
def _interp(x, xp, fp, m):
    """numpy.interp of x on the first m entries of the table (xp, fp)."""
    if m <= 0:
        return np.nan
    if m == 1:
        return fp[0]
    if x >= xp[m - 1]:
        return fp[m - 1]
    if not x >= xp[0]:
        return fp[0] if x < xp[0] else x                # (NaN stays NaN)
    lo, hi = 0, m - 1                                    # xp[lo] <= x < xp[hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if x >= xp[mid]:
            lo = mid
        else:
            hi = mid
    if x == xp[lo]:
        return fp[lo]
    slope = (fp[lo + 1] - fp[lo]) / (xp[lo + 1] - xp[lo])
    r = slope * (x - xp[lo]) + fp[lo]
    if np.isnan(r):
        r = slope * (x - xp[lo + 1]) + fp[lo + 1]
        if np.isnan(r) and fp[lo] == fp[lo + 1]:
            r = fp[lo]
    return r


@numba.njit(cache=True)
def equations(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO, z, zd, fext, out,
              work, flags):
    """Fill out = [Mr (k*k), Fr (k), KE, PE, damping power, applied power, q (n),
    qdd at the released coordinates' zdd = 0 and the driven ones' accelerations (DF's
    DRIVEN section; Fr holds their inertia) (n), partial rates B^T (k*n), ...]; q continues from the q in out
    (out's last k + nx + 2 entries are :func:`derivative`'s).
    DI, IO, DF, FO: the model's parameters in the sections of aerolink._layout.
    drod: the rod each driver moves (-1: none), then nx >= 0 entries more (nx = len(drod) - k),
    each a rod whose axial force is wanted (virtual work: the generalized force along a unit
    rate of its length at fixed drivers; :func:`derivative` finishes it).  The extra
    columns do not change the rest of out.
    work: floats, at least :func:`equations_size`; flags: booleans, at least len(drod) + 1 (their
    contents on entry do not matter; nothing is allocated).
    Returns -1, the op index of a dead centre, or SMALL_WORK."""
    k, n, npx, mt, nf = sizes(DI, IO)
    fb = _ints(DI, IO, layout.FRAMES)[:, 0]
    spi = _ints(DI, IO, layout.SPRINGS_I)
    tsi = _ints(DI, IO, layout.TORSIONS_I)[:, 0]
    sfi = _ints(DI, IO, layout.SURFACES_I)
    stn = _ints(DI, IO, layout.TABLE_LENGTHS)[:, 0]
    ldi = _ints(DI, IO, layout.LOADS_I)
    bui = _ints(DI, IO, layout.BUSHINGS_I)
    ns, nt, nsf, nl, nbu = spi.shape[0], tsi.shape[0], sfi.shape[0], ldi.shape[0], bui.shape[0]
    unit = DF[FO[layout.GLOBALS]]
    g = (DF[FO[layout.GLOBALS] + 1], DF[FO[layout.GLOBALS] + 2], DF[FO[layout.GLOBALS] + 3])
    mass = _floats(DF, FO, layout.MASSES)[:, 0]
    I0 = _shaped(_floats(DF, FO, layout.INERTIAS), (nf, 3, 3))
    com0 = _floats(DF, FO, layout.COMS)
    spf = _floats(DF, FO, layout.SPRINGS_F)
    tsf = _floats(DF, FO, layout.TORSIONS_F)
    sff = _floats(DF, FO, layout.SURFACES_F)
    su0 = _floats(DF, FO, layout.SURFACE_AXES)
    stx = _floats(DF, FO, layout.TABLE_X, mt)
    sty = _floats(DF, FO, layout.TABLE_Y, mt)
    ldf = _floats(DF, FO, layout.LOADS_F)
    dscale = _floats(DF, FO, layout.DRIVER_SCALES)[:, 0]
    buf = _floats(DF, FO, layout.BUSHINGS_F)

    nd = drod.shape[0]
    nx = nd - k
    S = nd + 1                      # sample 0: the actual rates; sample 1 + j: unit rate of z_j
    nb, nops, nrod = parent.shape[0], ops.shape[0], L0.shape[1]     # (then of the nx rods' lengths)
    if work.shape[0] < equations_size(k, n, npx, nb, nops, nrod, nf, nd) or flags.shape[0] < S:
        return SMALL_WORK
    rw = equations_size(k, n, npx, nb, nops, nrod, nf, nd) - run_size(nb, n, nrod, nops)
    for i in range(rw):             # (run_with clears its own part)
        work[i] = 0.0
    for i in range(S):
        flags[i] = False
    c = _shaped(work[0:S * nd], (S, nd))
    cd = _shaped(work[S * nd:2 * S * nd], (S, nd))
    cdd = _shaped(work[2 * S * nd:3 * S * nd], (S, nd))
    o = 3 * S * nd
    q = _shaped(work[o:o + S * n], (S, n))
    qd = _shaped(work[o + S * n:o + 2 * S * n], (S, n))
    qdd = _shaped(work[o + 2 * S * n:o + 3 * S * n], (S, n))
    o += 3 * S * n
    X = _shaped(work[o:o + 3 * S * npx], (S, npx, 3))
    V = _shaped(work[o + 3 * S * npx:o + 6 * S * npx], (S, npx, 3))
    A = _shaped(work[o + 6 * S * npx:o + 9 * S * npx], (S, npx, 3))
    o += 9 * S * npx
    BS = _shaped(work[o:o + 24 * S * nb], (S, nb, 24))
    o += 24 * S * nb
    ratio = _shaped(work[o:o + S * nops], (S, nops))
    o += S * nops
    q_start = work[o:o + n]
    o += n
    R = _shaped(work[o:o + 9 * nf], (nf, 3, 3))
    o += 9 * nf
    W = _shaped(work[o:o + 3 * nf * S], (nf, S, 3))
    o += 3 * nf * S
    VC = _shaped(work[o:o + 3 * nf * S], (nf, S, 3))
    o += 3 * nf * S
    AL = _shaped(work[o:o + 3 * nf], (nf, 3))
    XC = _shaped(work[o + 3 * nf:o + 6 * nf], (nf, 3))
    AC = _shaped(work[o + 6 * nf:o + 9 * nf], (nf, 3))
    o += 9 * nf
    Ig = _shaped(work[o:o + 9], (3, 3))
    x6 = work[o + 9:o + 15]
    o += 15
    xd = _shaped(work[o:o + 6 * S], (S, 6))
    o += 6 * S
    Ra = _shaped(work[o:o + 9], (3, 3))
    Rb = _shaped(work[o + 9:o + 18], (3, 3))
    RaT = _shaped(work[o + 18:o + 27], (3, 3))
    Rr = _shaped(work[o + 27:o + 36], (3, 3))
    Jinv = _shaped(work[o + 36:o + 45], (3, 3))
    o += 45
    Fr = work[o:o + nd]             # the generalized forces (out's Fr: the first k)
    MX = _shaped(work[o + nd:o + nd + nx * k], (nx, k))      # the rods' rows of the mass matrix
    o += nd + nx * k
    for s in range(S):
        for j in range(k):
            c[s, j] = z[j]
        if s > 0:
            cd[s, s - 1] = 1.0
    driven = _floats(DF, FO, layout.DRIVEN)
    for j in range(k):
        cd[0, j] = zd[j]
        if driven[j, 0] != 0.0:
            cdd[0, j] = driven[j, 1]         # a driven coordinate's acceleration (zdd = 0 for the others)
    qo = k * k + k + 4
    for x in range(n):
        q_start[x] = out[qo + x]
    if k == 1:
        # one sample, at the unit rate (sample 1, then the rods' ones); sample 0, at the rate zd and
        # acceleration cdd, follows from it: the rates are linear in zd, the accelerations B cdd +
        # (quadratic in zd)
        sample, op = run_with(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod,
                              _shaped(c[1], (nd, nd)), _shaped(cd[1], (nd, nd)), _shaped(cdd[1], (nd, nd)), q_start,
                              _shaped(q[1], (nd, n)), _shaped(qd[1], (nd, n)), _shaped(qdd[1], (nd, n)),
                              _shaped(X[1], (nd, npx, 3)), _shaped(V[1], (nd, npx, 3)), _shaped(A[1], (nd, npx, 3)),
                              _shaped(BS[1], (nd, nb, 24)), _shaped(ratio[1], (nd, nops)), flags[1:S], work[o:])
        if sample >= 0:
            return op
        r1, r2, a1 = zd[0], zd[0] * zd[0], cdd[0, 0]
        for x in range(n):
            q[0, x], qd[0, x], qdd[0, x] = q[1, x], r1 * qd[1, x], r2 * qdd[1, x] + a1 * qd[1, x]
        for p in range(npx):
            for x in range(3):
                X[0, p, x], V[0, p, x] = X[1, p, x], r1 * V[1, p, x]
                A[0, p, x] = r2 * A[1, p, x] + a1 * V[1, p, x]
        for b in range(nb):
            for x in range(12):
                BS[0, b, x] = BS[1, b, x]
            for x in range(12, 18):
                BS[0, b, x] = r1 * BS[1, b, x]
            for x in range(18, 24):
                BS[0, b, x] = r2 * BS[1, b, x] + a1 * BS[1, b, x - 6]
    else:
        sample, op = run_with(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, c, cd, cdd,
                              q_start, q, qd, qdd, X, V, A, BS, ratio, flags, work[o:])
        if sample >= 0:
            return op
    Mr = _shaped(out[0:k * k], (k, k))
    for i in range(k * k + k + 4):
        out[i] = 0.0
    KE = PE = Pd = Pa = 0.0
    # body frames: rotation, angular velocity per sample, angular acceleration at zdd = 0,
    # and the centre of mass: position, velocity per sample, acceleration at zdd = 0
    for f in range(nf):
        b = fb[f]
        for x in range(3):
            for y in range(3):
                R[f, x, y] = BS[0, b, 3 * x + y]
            AL[f, x] = BS[0, b, 18 + x]
        xc = mat(R[f], (com0[f, 0], com0[f, 1], com0[f, 2]))
        xc = (xc[0] + BS[0, b, 9], xc[1] + BS[0, b, 10], xc[2] + BS[0, b, 11])
        XC[f, 0], XC[f, 1], XC[f, 2] = xc
        for s in range(S):
            w = (BS[s, b, 12], BS[s, b, 13], BS[s, b, 14])
            W[f, s, 0], W[f, s, 1], W[f, s, 2] = w
            wx = cross(w, xc)
            VC[f, s, 0], VC[f, s, 1], VC[f, s, 2] = BS[s, b, 15] + wx[0], BS[s, b, 16] + wx[1], BS[s, b, 17] + wx[2]
        ax = cross(vec(AL, f), xc)
        wv = cross(vec(W[f], 0), vec(VC[f], 0))
        for x in range(3):
            AC[f, x] = BS[0, b, 21 + x] + ax[x] + wv[x]
    # inertia and gravity
    for f in range(nf):
        m = mass[f]
        if m == 0.0:
            continue
        for x in range(3):
            for y in range(3):
                acc = 0.0
                for u in range(3):
                    for v in range(3):
                        acc += R[f, x, u] * I0[f, u, v] * R[f, y, v]
                Ig[x, y] = acc
        w = vec(W[f], 0)
        Iw = mat(Ig, w)
        gyro = cross(w, Iw)
        Ial = mat(Ig, vec(AL, f))
        rot = (Ial[0] + gyro[0], Ial[1] + gyro[1], Ial[2] + gyro[2])
        a0 = vec(AC, f)
        v0 = vec(VC[f], 0)
        KE += 0.5 * unit * (m * dot(v0, v0) + dot(w, Iw))
        xc = vec(XC, f)
        PE -= unit * m * (g[0] * (xc[0] - com0[f, 0]) + g[1] * (xc[1] - com0[f, 1]) + g[2] * (xc[2] - com0[f, 2]))
        for j in range(nd):
            vj = vec(VC[f], 1 + j)
            wj = vec(W[f], 1 + j)
            Fr[j] += unit * (m * dot(g, vj) - m * dot(vj, a0) - dot(wj, rot))
            if j >= k:
                continue
            Iwj = mat(Ig, wj)
            for l in range(nd):
                M_lj = unit * (m * dot(vec(VC[f], 1 + l), vj) + dot(vec(W[f], 1 + l), Iwj))
                if l < k:
                    Mr[l, j] += M_lj
                else:
                    MX[l - k, j] += M_lj
    # springs between points
    for e_ in range(ns):
        p, r = spi[e_, 0], spi[e_, 1]
        d = (X[0, p, 0] - X[0, r, 0], X[0, p, 1] - X[0, r, 1], X[0, p, 2] - X[0, r, 2])
        L = np.sqrt(dot(d, d))
        nv = (d[0] / L, d[1] / L, d[2] / L)
        Ld = dot(nv, (V[0, p, 0] - V[0, r, 0], V[0, p, 1] - V[0, r, 1], V[0, p, 2] - V[0, r, 2]))
        kk, cc, Lf, pre, Ldes = spf[e_, 0], spf[e_, 1], spf[e_, 2], spf[e_, 3], spf[e_, 4]
        T = kk * (L - Lf) + cc * Ld + pre
        PE += 0.5 * kk * (L - Lf) ** 2 + pre * (L - Ldes)
        Pd += cc * Ld * Ld
        for j in range(nd):
            Fr[j] -= T * dot(nv, (V[1 + j, p, 0] - V[1 + j, r, 0], V[1 + j, p, 1] - V[1 + j, r, 1],
                                  V[1 + j, p, 2] - V[1 + j, r, 2]))
    # torsion springs on joint coordinates
    for e_ in range(nt):
        jc = tsi[e_]
        kk, cc, neutral, half = tsf[e_, 0], tsf[e_, 1], tsf[e_, 2], tsf[e_, 3]
        x = q[0, jc] - neutral
        xe = np.sign(x) * max(abs(x) - half, 0.0)
        tau = -kk * xe - cc * qd[0, jc]
        PE += 0.5 * kk * xe * xe
        Pd += cc * qd[0, jc] ** 2
        for j in range(nd):
            Fr[j] += tau * qd[1 + j, jc]
    # hinge moments: a torque sign * H about the hinge axis, on the surface
    for e_ in range(nsf):
        jc, f, fp, kind = sfi[e_, 0], sfi[e_, 1], sfi[e_, 2], sfi[e_, 3]
        sg, a, bcoef, to_model = sff[e_, 0], sff[e_, 1], sff[e_, 2], sff[e_, 3]
        delta = sg * q[0, jc] * to_model
        if kind == 1:
            H = _interp(delta, stx[e_], sty[e_], stn[e_])
        else:
            H = a + bcoef * delta
        u = (su0[e_, 0], su0[e_, 1], su0[e_, 2])
        if fp >= 0:
            u = mat(R[fp], u)
        for j in range(nd):
            P = sg * H * dot(u, vec(W[f], 1 + j))
            Fr[j] += P
            if j < k:
                Pa += P * zd[j]
    # loads: force at a point, torque on a body, each with its per-input part
    for e_ in range(nl):
        p, f, dr = ldi[e_, 0], ldi[e_, 1], ldi[e_, 2]
        val = z[dr] / dscale[dr] if dr >= 0 else 0.0
        F = (ldf[e_, 0] + val * ldf[e_, 6], ldf[e_, 1] + val * ldf[e_, 7], ldf[e_, 2] + val * ldf[e_, 8])
        T = (ldf[e_, 3] + val * ldf[e_, 9], ldf[e_, 4] + val * ldf[e_, 10], ldf[e_, 5] + val * ldf[e_, 11])
        for j in range(nd):
            P = 0.0
            if p >= 0:
                P += dot(F, vec(V[1 + j], p))
            if f >= 0:
                P += dot(T, vec(W[f], 1 + j))
            Fr[j] += P
            if j < k:
                Pa += P * zd[j]
    # bushings: f = K x + C dx/dt on x = (u, theta) of B relative to A, in A's axes
    for e_ in range(nbu):
        ia, ib = bui[e_, 0], bui[e_, 1]
        P = (buf[e_, 0], buf[e_, 1], buf[e_, 2])
        for x in range(3):
            for y in range(3):
                Ra[x, y] = Rb[x, y] = 1.0 if x == y else 0.0
        ta = (0.0, 0.0, 0.0)
        tb = (0.0, 0.0, 0.0)
        if ia >= 0:
            for x in range(3):
                for y in range(3):
                    Ra[x, y] = BS[0, ia, 3 * x + y]
            ta = (BS[0, ia, 9], BS[0, ia, 10], BS[0, ia, 11])
        if ib >= 0:
            for x in range(3):
                for y in range(3):
                    Rb[x, y] = BS[0, ib, 3 * x + y]
            tb = (BS[0, ib, 9], BS[0, ib, 10], BS[0, ib, 11])
        pa_, pb_ = mat(Ra, P), mat(Rb, P)
        xa = (pa_[0] + ta[0], pa_[1] + ta[1], pa_[2] + ta[2])
        xb = (pb_[0] + tb[0], pb_[1] + tb[1], pb_[2] + tb[2])
        for x in range(3):
            for y in range(3):
                RaT[x, y] = Ra[y, x]
        for x in range(3):
            for y in range(3):
                Rr[x, y] = RaT[x, 0] * Rb[0, y] + RaT[x, 1] * Rb[1, y] + RaT[x, 2] * Rb[2, y]
        u = mat(RaT, (xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]))
        th = rotvec_jinv_into(Rr, Jinv)
        for i in range(3):
            x6[i] = u[i]
            x6[3 + i] = th[i]
        for s in range(S):
            wa = va = wb = vb = (0.0, 0.0, 0.0)
            if ia >= 0:
                wa = (BS[s, ia, 12], BS[s, ia, 13], BS[s, ia, 14])
                va = (BS[s, ia, 15], BS[s, ia, 16], BS[s, ia, 17])
            if ib >= 0:
                wb = (BS[s, ib, 12], BS[s, ib, 13], BS[s, ib, 14])
                vb = (BS[s, ib, 15], BS[s, ib, 16], BS[s, ib, 17])
            cb, ca = cross(wb, xb), cross(wa, xb)
            ud = mat(RaT, (vb[0] + cb[0] - va[0] - ca[0], vb[1] + cb[1] - va[1] - ca[1], vb[2] + cb[2] - va[2] - ca[2]))
            tw = mat(Jinv, mat(RaT, (wb[0] - wa[0], wb[1] - wa[1], wb[2] - wa[2])))
            for i in range(3):
                xd[s, i] = ud[i]
                xd[s, 3 + i] = tw[i]
        for i in range(6):
            f = 0.0
            for l in range(6):
                f += buf[e_, 3 + 6 * i + l] * x6[l] + buf[e_, 39 + 6 * i + l] * xd[0, l]
                PE += 0.5 * x6[i] * buf[e_, 3 + 6 * i + l] * x6[l]
                Pd += xd[0, i] * buf[e_, 39 + 6 * i + l] * xd[0, l]
            for j in range(nd):
                Fr[j] -= f * xd[1 + j, i]
    # driver force laws act on their own independent coordinate
    for j in range(k):
        Fr[j] += fext[j]
        Pa += fext[j] * zd[j]
    out[k * k + k] = KE
    out[k * k + k + 1] = PE
    out[k * k + k + 2] = Pd
    out[k * k + k + 3] = Pa
    for x in range(n):
        out[qo + x] = q[0, x]
        out[qo + n + x] = qdd[0, x]
    for j in range(k):
        out[k * k + j] = Fr[j]
        for x in range(n):
            out[qo + 2 * n + j * n + x] = qd[1 + j, x]
    for r in range(nx):             # the rods' generalized forces, for derivative
        out[qo + 2 * n + k * n + k + r] = Fr[k + r]
    return -1


@numba.njit(inline="always")
def _lu_solve(K, r, m):
    """Solve K x = r (the leading m x m of K; both overwritten, x in r) by LU with partial
    pivoting (the first largest pivot, as LAPACK's dgesv).  False for a singular K."""
    for col in range(m):
        p = col
        best = abs(K[col, col])
        for i in range(col + 1, m):
            if abs(K[i, col]) > best:
                best = abs(K[i, col])
                p = i
        if not best > 0.0:
            return False
        if p != col:
            for j in range(m):
                K[col, j], K[p, j] = K[p, j], K[col, j]
            r[col], r[p] = r[p], r[col]
        inv = 1.0 / K[col, col]
        for i in range(col + 1, m):
            f = K[i, col] * inv
            K[i, col] = f
            for j in range(col + 1, m):
                K[i, j] -= f * K[col, j]
            r[i] -= f * r[col]
    for i in range(m - 1, -1, -1):
        acc = r[i]
        for j in range(i + 1, m):
            acc -= K[i, j] * r[j]
        r[i] = acc / K[i, i]
    return True


@numba.njit(cache=True)
def derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO, y, fext, held, out,
               work, flags):
    """dy/dt of y = [z, zd, dissipated, applied] (k + k + 2), out as in equations, then
    each driver's effort (k), the axial force of each of the nx rods of drod's extra entries
    (tension positive: the generalized force along its length's unit rate at fixed drivers,
    less its part of the motion's inertia and of a held stop's force), the stop's multiplier
    and the status: -1, the op of a dead centre, SINGULAR or SMALL_WORK.  held >= 0: the coordinate held at a stop (a Lagrange
    multiplier keeps its rate zero; the multiplier, the stop's generalized force along that
    coordinate, is out[-2]).  A driver marked in the DRIVEN section moves at its rate in y
    with the acceleration that section gives; the others (released) follow the equations
    over the released coordinates alone; a driver's effort is fext for a released one and,
    for a driven one, the generalized force its motion takes: (Mr zdd)_p - Fr_p minus the
    stop's generalized force on it (Fr is at the driven accelerations, the released zdd = 0).
    work: floats, at least :func:`derivative_size`; flags as in equations.  The result is a
    view of work (valid until the next call); nothing is allocated."""
    k, n, npx, _, nf = sizes(DI, IO)
    last = out.shape[0] - 1
    nb, nops, nrod, nd = parent.shape[0], ops.shape[0], L0.shape[1], drod.shape[0]
    if work.shape[0] < derivative_size(k, n, npx, nb, nops, nrod, nf, nd):
        out[last] = SMALL_WORK
        return work[0:0]
    o = equations_size(k, n, npx, nb, nops, nrod, nf, nd)
    yd = work[o:o + 2 * k + 2]
    o += 2 * k + 2
    for i in range(2 * k + 2):
        yd[i] = 0.0
    status = equations(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, IO, DF, FO, y[:k],
                       y[k:2 * k], fext, out, work, flags)
    out[last] = status
    if status != -1:
        return yd
    qo = k * k + k + 4
    bo = qo + 2 * n
    eo = bo + k * n
    driven = _floats(DF, FO, layout.DRIVEN)[:, 0]
    accel = _floats(DF, FO, layout.DRIVEN)[:, 1]
    kf = 0                                   # the released coordinates, in order
    for i in range(k):
        if driven[i] == 0.0:
            kf += 1
    m = kf + 1 if held >= 0 else kf
    K = _shaped(work[o:o + m * m], (m, m))
    x = work[o + (k + 1) * (k + 1):o + (k + 1) * (k + 1) + m]
    for i in range(m):
        x[i] = 0.0
        for j in range(m):
            K[i, j] = 0.0
    a = 0
    for i in range(k):
        if driven[i] != 0.0:
            continue
        x[a] = out[k * k + i]
        c_ = 0
        for j in range(k):
            if driven[j] == 0.0:
                K[a, c_] = out[i * k + j]
                c_ += 1
        if held >= 0:
            K[a, kf] = K[kf, a] = out[bo + i * n + held]
        a += 1
    if held >= 0:
        x[kf] = -out[qo + n + held]
    if m == 1 and K[0, 0] != 0.0:
        x[0] = x[0] / K[0, 0]
    elif m == 1 or (m > 1 and not _lu_solve(K, x, m)):
        out[last] = SINGULAR
        return yd
    lam = x[kf] if held >= 0 else 0.0
    out[last - 1] = -lam                     # the stop's force along the held coordinate
    a = 0
    for i in range(k):
        yd[i] = y[k + i]
        if driven[i] == 0.0:
            yd[k + i] = x[a]
            a += 1
        else:
            yd[k + i] = accel[i]
    for i in range(k):
        if driven[i] == 0.0:
            out[eo + i] = fext[i]
            continue
        e = -out[k * k + i] + (lam * out[bo + i * n + held] if held >= 0 else 0.0)
        for j in range(k):                   # (Fr holds the driven accelerations' inertia)
            if driven[j] == 0.0:
                e += out[i * k + j] * yd[k + j]
        out[eo + i] = e
    # the rods' forces: equations left each one's generalized force in out, its mass-matrix row
    # MX and its sample's partial rates qd in work (the offsets of equations' layout)
    S = nd + 1
    mx = equations_size(k, n, npx, nb, nops, nrod, nf, nd) - run_size(nb, n, nrod, nops) - (nd - k) * k
    qd0 = 3 * S * nd + S * n
    for r in range(nd - k):
        e = -out[eo + k + r] + (lam * work[qd0 + (1 + k + r) * n + held] if held >= 0 else 0.0)
        for j in range(k):
            if driven[j] == 0.0:
                e += work[mx + r * k + j] * yd[k + j]
        out[eo + k + r] = -e                 # the rod holds its length with -e: tension positive
    yd[2 * k] = out[k * k + k + 2]
    yd[2 * k + 1] = out[k * k + k + 3]
    return yd


fresh([run_with, rotvec_jinv, equations, derivative], layout, joints)   # (they read their constants)
