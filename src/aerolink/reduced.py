"""The reduced equations of motion compiled with numba (Kane's equations).

Where the closed-form kernel of issue 3 solves a linkage, it also gives, for
the independent coordinates z (the released drivers), every point's velocity
for a unit rate of each z_k (the partial velocities) and every point's
acceleration at zdd = 0.  Four frame points on each body that carries mass or
moments (its centre of mass ``c`` and ``c + l e_i``, i = x, y, z, at the
design position) give the body's rotation ``R = [e_1 e_2 e_3]``, its angular
velocity ``w = 1/2 sum_i e_i x (v_i - v_c) / l`` and angular acceleration
``al = 1/2 sum_i e_i x ((a_i - a_c) / l - w x (w x e_i))``.  Then

    Mr_kl = sum_b m v_c,k . v_c,l + w_k . I w_l
    Fr_k  = sum (applied forces . partial velocities)
            - sum_b m v_c,k . a_c0 + w_k . (I al_0 + w x I w)

which are the equations ``B^T M B zdd = B^T (Q - h - M b)`` of
:class:`aerolink.dynamics.Dynamics`, evaluated in one compiled call of a few
microseconds instead of a few milliseconds.  The applied forces are the same
set: gravity, springs, torsion springs (with free play), hinge moments,
loads (with their per-input parts) and driver force laws.  Everything is in
kernel units (rad, model length) and the model's force unit, as in
:mod:`aerolink.dynamics`.
"""
from __future__ import annotations

import functools

import numpy as np

from .statics import surface_signs


@functools.cache
def _compiled():
    import numba

    from .closedform import kernel

    run = kernel()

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
    def equations(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, DF, z, zd, fext, out):
        """Fill out = [Mr (k*k), Fr (k), KE, PE, damping power, applied power, q (n),
        qdd at zdd = 0 (n), partial rates B^T (k*n)]; q continues from the q in out.
        Returns -1, or the op index of a dead centre."""
        nf, ns, nt, nsf, nl, k, n, npx, mt = DI[0], DI[1], DI[2], DI[3], DI[4], DI[5], DI[6], DI[7], DI[8]
        o = 9
        fb = DI[o:o + nf]
        o += nf
        spi = DI[o:o + 2 * ns].reshape((ns, 2))
        o += 2 * ns
        tsi = DI[o:o + nt]
        o += nt
        sfi = DI[o:o + 4 * nsf].reshape((nsf, 4))
        o += 4 * nsf
        stn = DI[o:o + nsf]
        o += nsf
        ldi = DI[o:o + 3 * nl].reshape((nl, 3))
        unit, ell = DF[0], DF[1]
        g = (DF[2], DF[3], DF[4])
        o = 5
        mass = DF[o:o + nf]
        o += nf
        I0 = DF[o:o + 9 * nf].reshape((nf, 3, 3))
        o += 9 * nf
        com0 = DF[o:o + 3 * nf].reshape((nf, 3))
        o += 3 * nf
        spf = DF[o:o + 5 * ns].reshape((ns, 5))
        o += 5 * ns
        tsf = DF[o:o + 4 * nt].reshape((nt, 4))
        o += 4 * nt
        sff = DF[o:o + 4 * nsf].reshape((nsf, 4))
        o += 4 * nsf
        su0 = DF[o:o + 3 * nsf].reshape((nsf, 3))
        o += 3 * nsf
        stx = DF[o:o + nsf * mt].reshape((nsf, mt))
        o += nsf * mt
        sty = DF[o:o + nsf * mt].reshape((nsf, mt))
        o += nsf * mt
        ldf = DF[o:o + 12 * nl].reshape((nl, 12))
        o += 12 * nl
        dscale = DF[o:o + k]

        S = k + 1                       # sample 0: the actual rates; sample 1 + j: unit rate of z_j
        c = np.empty((S, k))
        cd = np.zeros((S, k))
        cdd = np.zeros((S, k))
        for s in range(S):
            for j in range(k):
                c[s, j] = z[j]
            if s > 0:
                cd[s, s - 1] = 1.0
        for j in range(k):
            cd[0, j] = zd[j]
        q = np.zeros((S, n))
        qd = np.zeros((S, n))
        qdd = np.zeros((S, n))
        X = np.zeros((S, npx, 3))
        V = np.zeros((S, npx, 3))
        A = np.zeros((S, npx, 3))
        ratio = np.zeros((S, ops.shape[0]))
        failed = np.zeros(S, dtype=np.bool_)
        qo = k * k + k + 4
        q_start = out[qo:qo + n].copy()
        sample, op = run(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, c, cd, cdd, q_start,
                         q, qd, qdd, X, V, A, ratio, failed)
        if sample >= 0:
            return op
        Mr = out[0:k * k].reshape((k, k))
        Fr = out[k * k:k * k + k]
        for i in range(k * k + k + 4):
            out[i] = 0.0
        KE = PE = Pd = Pa = 0.0
        # frames: rotation, angular velocity per sample, angular acceleration at zdd = 0
        R = np.empty((nf, 3, 3))
        W = np.empty((nf, S, 3))
        AL = np.empty((nf, 3))
        for f in range(nf):
            b0 = fb[f]
            for i in range(3):
                for x in range(3):
                    R[f, x, i] = (X[0, b0 + 1 + i, x] - X[0, b0, x]) / ell
            for s in range(S):
                w = (0.0, 0.0, 0.0)
                for i in range(3):
                    e = (R[f, 0, i], R[f, 1, i], R[f, 2, i])
                    dv = vec(V[s], b0 + 1 + i)
                    v0 = vec(V[s], b0)
                    cr = cross(e, ((dv[0] - v0[0]) / ell, (dv[1] - v0[1]) / ell, (dv[2] - v0[2]) / ell))
                    w = (w[0] + 0.5 * cr[0], w[1] + 0.5 * cr[1], w[2] + 0.5 * cr[2])
                W[f, s, 0], W[f, s, 1], W[f, s, 2] = w
            w = vec(W[f], 0)
            al = (0.0, 0.0, 0.0)
            for i in range(3):
                e = (R[f, 0, i], R[f, 1, i], R[f, 2, i])
                wwe = cross(w, cross(w, e))
                da, a0 = vec(A[0], b0 + 1 + i), vec(A[0], b0)
                rel = ((da[0] - a0[0]) / ell - wwe[0], (da[1] - a0[1]) / ell - wwe[1], (da[2] - a0[2]) / ell - wwe[2])
                cr = cross(e, rel)
                al = (al[0] + 0.5 * cr[0], al[1] + 0.5 * cr[1], al[2] + 0.5 * cr[2])
            AL[f, 0], AL[f, 1], AL[f, 2] = al
        # inertia and gravity
        Ig = np.empty((3, 3))
        for f in range(nf):
            m = mass[f]
            if m == 0.0:
                continue
            b0 = fb[f]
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
            a0 = vec(A[0], b0)
            v0 = vec(V[0], b0)
            KE += 0.5 * unit * (m * dot(v0, v0) + dot(w, Iw))
            xc = vec(X[0], b0)
            PE -= unit * m * (g[0] * (xc[0] - com0[f, 0]) + g[1] * (xc[1] - com0[f, 1]) + g[2] * (xc[2] - com0[f, 2]))
            for j in range(k):
                vj = vec(V[1 + j], b0)
                wj = vec(W[f], 1 + j)
                Fr[j] += unit * (m * dot(g, vj) - m * dot(vj, a0) - dot(wj, rot))
                Iwj = mat(Ig, wj)
                for l in range(k):
                    Mr[l, j] += unit * (m * dot(vec(V[1 + l], b0), vj) + dot(vec(W[f], 1 + l), Iwj))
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
            for j in range(k):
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
            for j in range(k):
                Fr[j] += tau * qd[1 + j, jc]
        # hinge moments: a torque sign * H about the hinge axis, on the surface
        for e_ in range(nsf):
            jc, f, fp, kind = sfi[e_, 0], sfi[e_, 1], sfi[e_, 2], sfi[e_, 3]
            sg, a, bcoef, to_model = sff[e_, 0], sff[e_, 1], sff[e_, 2], sff[e_, 3]
            delta = sg * q[0, jc] * to_model
            if kind == 1:
                H = np.interp(delta, stx[e_, :stn[e_]], sty[e_, :stn[e_]])
            else:
                H = a + bcoef * delta
            u = (su0[e_, 0], su0[e_, 1], su0[e_, 2])
            if fp >= 0:
                u = mat(R[fp], u)
            for j in range(k):
                P = sg * H * dot(u, vec(W[f], 1 + j))
                Fr[j] += P
                Pa += P * zd[j]
        # loads: force at a point, torque on a body, each with its per-input part
        for e_ in range(nl):
            p, f, dr = ldi[e_, 0], ldi[e_, 1], ldi[e_, 2]
            val = z[dr] / dscale[dr] if dr >= 0 else 0.0
            F = (ldf[e_, 0] + val * ldf[e_, 6], ldf[e_, 1] + val * ldf[e_, 7], ldf[e_, 2] + val * ldf[e_, 8])
            T = (ldf[e_, 3] + val * ldf[e_, 9], ldf[e_, 4] + val * ldf[e_, 10], ldf[e_, 5] + val * ldf[e_, 11])
            for j in range(k):
                P = 0.0
                if p >= 0:
                    P += dot(F, vec(V[1 + j], p))
                if f >= 0:
                    P += dot(T, vec(W[f], 1 + j))
                Fr[j] += P
                Pa += P * zd[j]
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
            for x in range(n):
                out[qo + 2 * n + j * n + x] = qd[1 + j, x]
        return -1

    @numba.njit(cache=True)
    def derivative(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, DF, y, fext, held, out):
        """dy/dt of y = [z, zd, dissipated, applied] (k + k + 2), out as in equations,
        and its last entry: -1 or the op of a dead centre.  held >= 0: the
        coordinate held at a stop (a Lagrange multiplier keeps its rate zero; the
        multiplier, the stop's generalized force along that coordinate, is out[-2])."""
        k, n = DI[5], DI[6]
        z = y[:k].copy()
        zd = y[k:2 * k].copy()
        yd = np.zeros(2 * k + 2)
        status = equations(ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod, DI, DF, z, zd, fext,
                           out)
        out[out.shape[0] - 1] = status
        if status >= 0:
            return yd
        qo = k * k + k + 4
        m = k + 1 if held >= 0 else k
        K = np.zeros((m, m))
        r = np.zeros(m)
        for i in range(k):
            r[i] = out[k * k + i]
            for j in range(k):
                K[i, j] = out[i * k + j]
        if held >= 0:
            for i in range(k):
                K[i, k] = K[k, i] = out[qo + 2 * n + i * n + held]
            r[k] = -out[qo + n + held]
        x = np.linalg.solve(K, r)
        out[out.shape[0] - 2] = -x[k] if held >= 0 else 0.0     # the stop's force along the held coordinate
        for i in range(k):
            yd[i] = zd[i]
            yd[k + i] = x[i]
        yd[2 * k] = out[k * k + k + 2]
        yd[2 * k + 1] = out[k * k + k + 3]
        return yd

    return equations, derivative


class Compiled:
    """The reduced equations of a :class:`aerolink.dynamics.Dynamics` in one compiled
    call; built by :meth:`build`, which returns None where the closed-form kernel
    does not solve the linkage (the Dynamics then uses its general route).

    After ``status = self(z, zd, fext)`` (status -1, or the op index of a dead
    centre) or :meth:`derivative`: ``Mr`` (k, k), ``Fr`` (k,), ``kinetic``, ``potential``,
    ``damping_power``, ``applied_power``, ``q`` (n,), ``b`` (n,, qdd at zdd = 0)
    and ``B`` (n, k), all views of one buffer, valid until the next call.
    """

    @classmethod
    def build(cls, dyn) -> "Compiled | None":
        if dyn.kin.program is None or any(el.type == "bushing" for el in dyn.model.elements.values()):
            return None
        return cls(dyn)

    def __init__(self, dyn):
        kin, cm, model = dyn.kin, dyn.cm, dyn.model
        prog = kin.program
        geo = prog.geometry
        k, n, npt = dyn.k, cm.n, len(cm.point_names)
        body = {b: i for i, b in enumerate(cm.body_names)}
        point = {p: i for i, p in enumerate(cm.point_names)}
        mass_of = {b: (m, c, I) for b, m, c, I in dyn.bodies}
        framed = sorted(set(mass_of) | {body[s.body] for s in model.surfaces.values()}
                        | {cm.body_parent[body[s.body]] for s in model.surfaces.values()}
                        | {body[ld.body] for ld in model.loads.values() if ld.body in body})
        framed = [b for b in framed if b >= 0]
        frame = {b: i for i, b in enumerate(framed)}
        self.ell = ell = model.size()
        extra_at, extra_body, fb, masses, I0, com0 = [], [], [], [], [], []
        for b in framed:
            m, c, I = mass_of.get(b, (0.0, cm.joint_origin[b], np.zeros((3, 3))))
            fb.append(npt + len(extra_at))
            extra_at += [c] + [c + ell * e for e in np.eye(3)]
            extra_body += [b] * 4
            masses.append(m)
            I0.append(I)
            com0.append(c)
        self.kernel_args = (prog.ops, geo.sign, cm.body_parent, cm.body_joint, geo.origin, geo.axis, geo.skew,
                            np.concatenate([cm.point_body, np.asarray(extra_body, dtype=cm.point_body.dtype)]),
                            np.concatenate([geo.point_at, np.asarray(extra_at, dtype=float).reshape(1, -1, 3)], axis=1),
                            geo.length, cm.driver_rod)
        springs = [el for el in model.elements.values() if el.type == "spring"]
        torsions = [el for el in model.elements.values() if el.type == "torsion_spring"]
        spi, spf = [], []
        for el in springs:
            spi += [point[el.between[0]], point[el.between[1]]]
            Ldes = model.design_distance(*el.between)
            spf += [el.stiffness, el.damping, el.free_length if el.free_length is not None else Ldes, el.preload, Ldes]
        tsi, tsf = [], []
        for el in torsions:
            j = cm.coordinates.index(el.coordinate)
            s = model.angle_scale() if cm.is_angle[j] else 1.0
            tsi.append(j)
            tsf += [el.stiffness, el.damping, el.neutral * s, 0.5 * el.free_play * s]
        signs = surface_signs(kin)
        sfi, sff, su0, tables = [], [], [], []
        ks = model.angle_scale()
        for name, sg in signs.items():
            s = model.surfaces[name]
            b = body[s.body]
            hm = s.hinge_moment
            pb = cm.body_parent[b]
            if hm.table is not None:
                kind, a, bc = 1, 0.0, 0.0
                tables.append((hm.table.deflection, hm.table.moment))
            else:
                kind = 0
                tables.append(((), ()))
                if hm.constant is not None:
                    a, bc = hm.constant, 0.0
                else:
                    qsc = hm.q * hm.S * hm.c
                    a = qsc * ((hm.ch0 or 0.0) + (hm.ch_alpha or 0.0) * hm.alpha * ks)
                    bc = qsc * hm.ch_delta * ks
            sfi += [cm.body_coord[b], frame[b], frame[pb] if pb >= 0 else -1, kind]
            sff += [sg, a, bc, 1.0 / ks]
            su0 += list(cm.joint_axis[b])
        mt = max([len(x) for x, _ in tables], default=0)
        stx = np.zeros((len(tables), mt))
        sty = np.zeros((len(tables), mt))
        for i, (x, y) in enumerate(tables):
            stx[i, :len(x)], sty[i, :len(y)] = x, y
        ldi, ldf = [], []
        drivers = list(cm.driver_names)
        for ld in model.loads.values():
            if ld.body not in body:                 # on the ground: no work
                continue
            per = ld.per_input
            v = lambda x: list(x) if x is not None else [0.0, 0.0, 0.0]   # noqa: E731
            ldi += [point[ld.point] if ld.point is not None else -1, frame[body[ld.body]],
                    drivers.index(per.driver) if per is not None else -1]
            ldf += v(ld.force) + v(ld.torque) + (v(per.force) + v(per.torque) if per is not None else [0.0] * 6)
        nl = len(ldi) // 3
        self.DI = np.asarray([len(framed), len(springs), len(torsions), len(signs), nl, k, n,
                              npt + len(extra_at), mt] + fb + spi + tsi + sfi + [len(x) for x, _ in tables] + ldi,
                             dtype=np.int64)
        self.DF = np.concatenate([[dyn.unit, ell], dyn.gravity, masses, np.ravel(I0), np.ravel(com0), spf, tsf, sff,
                                  su0, stx.ravel(), sty.ravel(), ldf, cm.driver_scale]).astype(float)
        self.k, self.n = k, n
        self.out = np.zeros(k * k + k + 4 + 2 * n + k * n + 2)
        o = k * k + k
        self.Mr = self.out[:k * k].reshape(k, k)
        self.Fr = self.out[k * k:o]
        self.q = self.out[o + 4:o + 4 + n]
        self.b = self.out[o + 4 + n:o + 4 + 2 * n]
        self.B = self.out[o + 4 + 2 * n:o + 4 + 2 * n + k * n].reshape(k, n).T
        self._fn, self._derivative = _compiled()

    @property
    def energies(self):
        """(kinetic, potential, damping power, applied power) of the last call."""
        o = self.k * self.k + self.k
        return tuple(float(x) for x in self.out[o:o + 4])

    def __call__(self, z, zd, fext) -> int:
        return self._fn(*self.kernel_args, self.DI, self.DF, z, zd, fext, self.out)

    def derivative(self, y, fext, held: int = -1) -> np.ndarray:
        """dy/dt of the state y = [z, zd, dissipated, applied]; afterwards ``status``
        (-1, or the op index of a dead centre), ``multiplier`` (with a held coordinate)
        and the views above are those of y."""
        return self._derivative(*self.kernel_args, self.DI, self.DF, y, fext, held, self.out)

    @property
    def status(self) -> int:
        return int(self.out[-1])

    @property
    def multiplier(self) -> float:
        return float(self.out[-2])
