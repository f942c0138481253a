/* A line-by-line port of aerolink._kernels (run, equations, derivative) for one
 * linkage, and the fixed-step real-time step (RK4, then the joint stops' impulse).
 * The arithmetic follows the numba code operation by operation, in the same order
 * (compile without -ffast-math), so that the two agree to rounding.
 * aerolink_layout.h is written by aerolink.fmu from aerolink._layout (the section
 * numbers and widths are declared there once). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aerolink_kernel.h"
#include "aerolink_layout.h"

#define PI 3.141592653589793

/* the section widths this port reads (aerolink._layout) */
_Static_assert(AL_W_SIZES == 4 && AL_W_FRAMES == 1 && AL_W_SPRINGS_I == 2 && AL_W_TORSIONS_I == 1
               && AL_W_SURFACES_I == 4 && AL_W_TABLE_LENGTHS == 1 && AL_W_LOADS_I == 3 && AL_W_BUSHINGS_I == 2,
               "the integer sections of aerolink._layout changed: port aerolink_kernel.c");
_Static_assert(AL_W_GLOBALS == 4 && AL_W_MASSES == 1 && AL_W_INERTIAS == 9 && AL_W_COMS == 3 && AL_W_SPRINGS_F == 5
               && AL_W_TORSIONS_F == 4 && AL_W_SURFACES_F == 4 && AL_W_SURFACE_AXES == 3 && AL_W_TABLE_X == 0
               && AL_W_TABLE_Y == 0 && AL_W_LOADS_F == 12 && AL_W_DRIVER_SCALES == 1 && AL_W_BUSHINGS_F == 75
               && AL_W_DRIVEN == 2,
               "the float sections of aerolink._layout changed: port aerolink_kernel.c");

struct al_work {
    int64_t k, n, S;
    /* run */
    double *R, *t, *w, *v0, *al, *a0, *qprev, *L, *Ld, *Ldd, *abp;
    /* equations */
    double *c, *cd, *cdd, *q, *qd, *qdd, *X, *V, *A, *BS, *Rf, *W, *AL, *XC, *VC, *AC, *xd;
    double *Fg, *MX;   /* the generalized forces (k drivers, then the rods of drod's extra entries) and the rods' rows of Mr */
    /* derivative and the step */
    double *K, *r, *yt, *k1, *k2, *k3, *k4, *ynew, *qsave, *qkeep, *wv, *Bj;
    double *dkeep;   /* the driven coordinates' rate, start, second and acceleration at a step's start */
};

static void *zalloc(size_t n, size_t size) { return calloc(n + 1, size); }

int64_t al_k(const al_model *m) { return m->DI[m->IO[AL_SIZES]]; }
int64_t al_n(const al_model *m) { return m->DI[m->IO[AL_SIZES] + 1]; }
int64_t al_out_size(const al_model *m) {
    int64_t k = al_k(m), n = al_n(m);
    return k * k + k + 4 + 2 * n + k * n + k + (m->nd - k) + 2;
}

/* rows of integer section s (width given) */
static int64_t rows_i(const al_model *m, int s, int64_t width) {
    return width ? (m->IO[s + 1] - m->IO[s]) / width : 0;
}

al_work *al_work_new(const al_model *m) {
    al_work *w = calloc(1, sizeof(al_work));
    if (!w) return NULL;
    int64_t k = al_k(m), n = al_n(m), nd = m->nd, S = nd + 1, nb = m->nb, npt = m->npt;
    int64_t nf = rows_i(m, AL_FRAMES, 1);
    w->k = k; w->n = n; w->S = S;
    w->R = zalloc((nb + 1) * 9, sizeof(double));
    w->t = zalloc((nb + 1) * 3, sizeof(double));
    w->w = zalloc((nb + 1) * 3, sizeof(double));
    w->v0 = zalloc((nb + 1) * 3, sizeof(double));
    w->al = zalloc((nb + 1) * 3, sizeof(double));
    w->a0 = zalloc((nb + 1) * 3, sizeof(double));
    w->qprev = zalloc(n, sizeof(double));
    w->L = zalloc(m->nrod, sizeof(double));
    w->Ld = zalloc(m->nrod, sizeof(double));
    w->Ldd = zalloc(m->nrod, sizeof(double));
    w->abp = zalloc(m->nops * 2, sizeof(double));
    w->c = zalloc(S * nd, sizeof(double));
    w->cd = zalloc(S * nd, sizeof(double));
    w->cdd = zalloc(S * nd, sizeof(double));
    w->Fg = zalloc(nd, sizeof(double));
    w->MX = zalloc((nd - k) * k, sizeof(double));
    w->q = zalloc(S * n, sizeof(double));
    w->qd = zalloc(S * n, sizeof(double));
    w->qdd = zalloc(S * n, sizeof(double));
    w->X = zalloc(S * npt * 3, sizeof(double));
    w->V = zalloc(S * npt * 3, sizeof(double));
    w->A = zalloc(S * npt * 3, sizeof(double));
    w->BS = zalloc(S * nb * 24, sizeof(double));
    w->Rf = zalloc(nf * 9, sizeof(double));
    w->W = zalloc(nf * S * 3, sizeof(double));
    w->AL = zalloc(nf * 3, sizeof(double));
    w->XC = zalloc(nf * 3, sizeof(double));
    w->VC = zalloc(nf * S * 3, sizeof(double));
    w->AC = zalloc(nf * 3, sizeof(double));
    w->xd = zalloc(S * 6, sizeof(double));
    w->K = zalloc((k + 1) * (k + 1), sizeof(double));
    w->r = zalloc(k + 1, sizeof(double));
    w->yt = zalloc(2 * k + 2, sizeof(double));
    w->k1 = zalloc(2 * k + 2, sizeof(double));
    w->k2 = zalloc(2 * k + 2, sizeof(double));
    w->k3 = zalloc(2 * k + 2, sizeof(double));
    w->k4 = zalloc(2 * k + 2, sizeof(double));
    w->ynew = zalloc(2 * k + 2, sizeof(double));
    w->qsave = zalloc(n, sizeof(double));
    w->qkeep = zalloc(n, sizeof(double));
    w->wv = zalloc(k, sizeof(double));
    w->Bj = zalloc(k, sizeof(double));
    w->dkeep = zalloc(4 * k, sizeof(double));
    void *all[] = {w->R, w->t, w->w, w->v0, w->al, w->a0, w->qprev, w->L, w->Ld, w->Ldd, w->abp, w->c, w->cd,
                   w->cdd, w->q, w->qd, w->qdd, w->X, w->V, w->A, w->BS, w->Rf, w->W, w->AL, w->XC, w->VC,
                   w->AC, w->xd, w->K, w->r, w->yt, w->k1, w->k2, w->k3, w->k4, w->ynew,
                   w->qsave, w->qkeep, w->wv, w->Bj, w->dkeep, w->Fg, w->MX};
    for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); i++)
        if (!all[i]) { al_work_free(w); return NULL; }
    return w;
}

void al_work_free(al_work *w) {
    if (!w) return;
    void *all[] = {w->R, w->t, w->w, w->v0, w->al, w->a0, w->qprev, w->L, w->Ld, w->Ldd, w->abp, w->c, w->cd,
                   w->cdd, w->q, w->qd, w->qdd, w->X, w->V, w->A, w->BS, w->Rf, w->W, w->AL, w->XC, w->VC,
                   w->AC, w->xd, w->K, w->r, w->yt, w->k1, w->k2, w->k3, w->k4, w->ynew,
                   w->qsave, w->qkeep, w->wv, w->Bj, w->dkeep, w->Fg, w->MX};
    for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); i++) free(all[i]);
    free(w);
}

/* ---- closed-form kinematics (aerolink._kernels.run_with, one linkage) ------------------------ */

#define OPS(i, c) m->ops[(i) * 6 + (c)]
#define ORIGIN(b, x) m->origin[(b) * 3 + (x)]
#define AXIS(b, x) m->axis[(b) * 3 + (x)]
#define SKEW(b, s, x, y) m->skew2[(((b) * 2 + (s)) * 3 + (x)) * 3 + (y)]
#define PAT(p, x) m->pat[(p) * 3 + (x)]
#define RR(b, x, y) R[(b) * 9 + (x) * 3 + (y)]
#define V3(a, b, x) a[(b) * 3 + (x)]

/* Solve the N samples of c, cd, cdd (N, nd) into q, qd, qdd (N, n), X, V, A (N, npt, 3)
 * and the body states BS (N, nb, 24), from q_start.  Returns -1 or the op of a dead centre. */
/* body b turned by qj about its revolute joint on its parent pa: its rotation R_b = R_pa rot and
 * translation t_b = t_pa + R_pa (o - rot o), rot = I + sin qj S + (1 - cos qj) S^2 (the numba pose) */
static void revolute_pose(const al_model *m, double *R, double *t, int64_t pa, int64_t b, double qj, double *rot,
                          double *tmp) {
    double ss = sin(qj), cc_ = cos(qj);
    for (int x = 0; x < 3; x++)
        for (int y = 0; y < 3; y++)
            rot[x * 3 + y] = (x == y ? 1.0 : 0.0) + ss * SKEW(b, 0, x, y) + (1.0 - cc_) * SKEW(b, 1, x, y);
    for (int x = 0; x < 3; x++)
        for (int y = 0; y < 3; y++)
            RR(b, x, y) = RR(pa, x, 0) * rot[0 * 3 + y] + RR(pa, x, 1) * rot[1 * 3 + y] + RR(pa, x, 2) * rot[2 * 3 + y];
    for (int x = 0; x < 3; x++)
        tmp[x] = ORIGIN(b, x) - (rot[x * 3 + 0] * ORIGIN(b, 0) + rot[x * 3 + 1] * ORIGIN(b, 1) + rot[x * 3 + 2] * ORIGIN(b, 2));
    for (int x = 0; x < 3; x++)
        t[b * 3 + x] = t[pa * 3 + x] + RR(pa, x, 0) * tmp[0] + RR(pa, x, 1) * tmp[1] + RR(pa, x, 2) * tmp[2];
}

static int64_t run(const al_model *m, al_work *wk, int64_t N, const double *c, const double *cd,
                   const double *cdd, const double *q_start, double *q, double *qd, double *qdd, double *X,
                   double *V, double *A, double *BS) {
    const int64_t nb = m->nb, nops = m->nops, nq = wk->n, npt = m->npt, nd = m->nd;
    double *R = wk->R, *t = wk->t, *w = wk->w, *v0 = wk->v0, *al = wk->al, *a0 = wk->a0;
    double *qprev = wk->qprev, *L = wk->L, *Ld = wk->Ld, *Ldd = wk->Ldd, *abp = wk->abp;
    double ug[3], og[3], su[3], P0[3], Qx[3], rot[9], tmp[3], vQ[3] = {0.0, 0.0, 0.0}, aQ[3] = {0.0, 0.0, 0.0};
    memset(R, 0, (nb + 1) * 9 * sizeof(double));
    memset(t, 0, (nb + 1) * 3 * sizeof(double));
    memset(w, 0, (nb + 1) * 3 * sizeof(double));
    memset(v0, 0, (nb + 1) * 3 * sizeof(double));
    memset(al, 0, (nb + 1) * 3 * sizeof(double));
    memset(a0, 0, (nb + 1) * 3 * sizeof(double));
    for (int x = 0; x < 3; x++) RR(nb, x, x) = 1.0;
    for (int64_t x = 0; x < nq; x++) qprev[x] = q_start[x];
    memset(abp, 0, nops * 2 * sizeof(double));
    /* the RSSR terms (a, b) at q_start (see the numba kernel: a turn-over between
     * samples is a pass through a singular position) */
    for (int64_t i = 0; i < nops; i++) {
        int64_t kind = OPS(i, 0), b = OPS(i, 1), j = OPS(i, 2), pp = OPS(i, 4), qq = OPS(i, 5);
        int64_t pa = m->parent[b] >= 0 ? m->parent[b] : nb;
        if (kind == -1) {
            for (int x = 0; x < 3; x++) {
                t[b * 3 + x] = t[pa * 3 + x];
                for (int y = 0; y < 3; y++) RR(b, x, y) = RR(pa, x, y);
            }
            continue;
        }
        for (int x = 0; x < 3; x++) {      /* joint axis and origin, global */
            ug[x] = RR(pa, x, 0) * AXIS(b, 0) + RR(pa, x, 1) * AXIS(b, 1) + RR(pa, x, 2) * AXIS(b, 2);
            og[x] = (RR(pa, x, 0) * ORIGIN(b, 0) + RR(pa, x, 1) * ORIGIN(b, 1)
                     + RR(pa, x, 2) * ORIGIN(b, 2) + t[pa * 3 + x]);
        }
        if (kind == 1) {
            for (int x = 0; x < 3; x++)    /* place */
                P0[x] = RR(pa, x, 0) * PAT(pp, 0) + RR(pa, x, 1) * PAT(pp, 1) + RR(pa, x, 2) * PAT(pp, 2) + t[pa * 3 + x];
            int64_t fq = m->pbody[qq] >= 0 ? m->pbody[qq] : nb;
            for (int x = 0; x < 3; x++)
                Qx[x] = RR(fq, x, 0) * PAT(qq, 0) + RR(fq, x, 1) * PAT(qq, 1) + RR(fq, x, 2) * PAT(qq, 2) + t[fq * 3 + x];
            /* rssr_ab */
            double r0 = P0[0] - og[0], r1 = P0[1] - og[1], r2 = P0[2] - og[2];
            double ur = ug[0] * r0 + ug[1] * r1 + ug[2] * r2;
            double p0 = r0 - ug[0] * ur, p1 = r1 - ug[1] * ur, p2 = r2 - ug[2] * ur;
            double w0 = ug[1] * r2 - ug[2] * r1;
            double w1 = ug[2] * r0 - ug[0] * r2;
            double w2 = ug[0] * r1 - ug[1] * r0;
            double c0 = og[0] + ug[0] * ur - Qx[0], c1 = og[1] + ug[1] * ur - Qx[1], c2 = og[2] + ug[2] * ur - Qx[2];
            abp[i * 2] = 2.0 * (c0 * p0 + c1 * p1 + c2 * p2);
            abp[i * 2 + 1] = 2.0 * (c0 * w0 + c1 * w1 + c2 * w2);
        }
        /* pose at q_start[j] */
        double qj = q_start[j];
        if (m->joint[b] == 0) {
            revolute_pose(m, R, t, pa, b, qj, rot, tmp);
        } else {
            for (int x = 0; x < 3; x++) {
                t[b * 3 + x] = t[pa * 3 + x] + ug[x] * qj;
                for (int y = 0; y < 3; y++) RR(b, x, y) = RR(pa, x, y);
            }
        }
    }
    for (int64_t s = 0; s < N; s++) {
        for (int64_t r = 0; r < m->nrod; r++) {
            L[r] = m->L0[r];
            Ld[r] = 0.0;
            Ldd[r] = 0.0;
        }
        for (int64_t k = 0; k < nd; k++) {
            if (m->drod[k] >= 0) {
                L[m->drod[k]] += c[s * nd + k];
                Ld[m->drod[k]] = cd[s * nd + k];
                Ldd[m->drod[k]] = cdd[s * nd + k];
            }
        }
        for (int64_t i = 0; i < nops; i++) {
            int64_t kind = OPS(i, 0), b = OPS(i, 1), j = OPS(i, 2), idx = OPS(i, 3), pp = OPS(i, 4), qq = OPS(i, 5);
            double qj = 0.0, qdj = 0.0, qddj = 0.0, ur = 0.0, p0 = 0.0, p1 = 0.0, p2 = 0.0, w0 = 0.0, w1 = 0.0, w2 = 0.0;
            int64_t kb = nb;
            double P0x = 0.0, P0y = 0.0, P0z = 0.0, vx = 0.0, vy = 0.0, vz = 0.0, ex = 0.0, ey = 0.0, ez = 0.0;
            double den = 0.0, Lr = 0.0, Lrd = 0.0, Lrdd = 0.0, dPx = 0.0, dPy = 0.0, dPz = 0.0;
            double aa, bb, cc, hb, k_, ss, cc_;
            int64_t pa = m->parent[b] >= 0 ? m->parent[b] : nb;
            if (kind == -1) {                 /* fixed body: its parent's state */
                for (int x = 0; x < 3; x++) {
                    t[b * 3 + x] = t[pa * 3 + x];
                    w[b * 3 + x] = w[pa * 3 + x];
                    v0[b * 3 + x] = v0[pa * 3 + x];
                    al[b * 3 + x] = al[pa * 3 + x];
                    a0[b * 3 + x] = a0[pa * 3 + x];
                    for (int y = 0; y < 3; y++) RR(b, x, y) = RR(pa, x, y);
                }
                continue;
            }
            for (int x = 0; x < 3; x++) {
                ug[x] = RR(pa, x, 0) * AXIS(b, 0) + RR(pa, x, 1) * AXIS(b, 1) + RR(pa, x, 2) * AXIS(b, 2);
                og[x] = (RR(pa, x, 0) * ORIGIN(b, 0) + RR(pa, x, 1) * ORIGIN(b, 1)
                         + RR(pa, x, 2) * ORIGIN(b, 2) + t[pa * 3 + x]);
            }
            if (m->joint[b] == 0) {
                su[0] = og[1] * ug[2] - og[2] * ug[1];
                su[1] = og[2] * ug[0] - og[0] * ug[2];
                su[2] = og[0] * ug[1] - og[1] * ug[0];
            } else {
                su[0] = ug[0];
                su[1] = ug[1];
                su[2] = ug[2];
            }
            if (kind == 0) {
                qj = c[s * nd + idx]; qdj = cd[s * nd + idx]; qddj = cdd[s * nd + idx];
            } else if (kind == 3) {           /* coupler: q_j = r q_pp */
                qj = m->sign[i] * q[s * nq + pp]; qdj = m->sign[i] * qd[s * nq + pp]; qddj = m->sign[i] * qdd[s * nq + pp];
            } else if (kind == 4) {           /* dot: (R_k a) . (R_b b) = 0 */
                kb = idx >= 0 ? idx : nb;
                for (int x = 0; x < 3; x++) {
                    P0[x] = RR(kb, x, 0) * PAT(pp, 0) + RR(kb, x, 1) * PAT(pp, 1) + RR(kb, x, 2) * PAT(pp, 2);
                    Qx[x] = RR(pa, x, 0) * PAT(qq, 0) + RR(pa, x, 1) * PAT(qq, 1) + RR(pa, x, 2) * PAT(qq, 2);
                }
                double ub = ug[0] * Qx[0] + ug[1] * Qx[1] + ug[2] * Qx[2];
                p0 = Qx[0] - ug[0] * ub; p1 = Qx[1] - ug[1] * ub; p2 = Qx[2] - ug[2] * ub;
                w0 = ug[1] * Qx[2] - ug[2] * Qx[1];
                w1 = ug[2] * Qx[0] - ug[0] * Qx[2];
                w2 = ug[0] * Qx[1] - ug[1] * Qx[0];
                aa = P0[0] * p0 + P0[1] * p1 + P0[2] * p2;
                bb = P0[0] * w0 + P0[1] * w1 + P0[2] * w2;
                cc = (P0[0] * ug[0] + P0[1] * ug[1] + P0[2] * ug[2]) * ub;
                hb = hypot(aa, bb);
                k_ = hb > 0.0 ? -cc / hb : INFINITY;
                if (!(fabs(k_) <= 1.0)) return i;
                qj = atan2(bb, aa) + m->sign[i] * acos(k_);
                qj = qj - 2.0 * PI * floor((qj - qprev[j]) / (2.0 * PI) + 0.5);
                ss = sin(qj); cc_ = cos(qj);
                ex = ug[0] * ub + cc_ * p0 + ss * w0; ey = ug[1] * ub + cc_ * p1 + ss * w1; ez = ug[2] * ub + cc_ * p2 + ss * w2;
                vx = V3(w, kb, 1) * P0[2] - V3(w, kb, 2) * P0[1];
                vy = V3(w, kb, 2) * P0[0] - V3(w, kb, 0) * P0[2];
                vz = V3(w, kb, 0) * P0[1] - V3(w, kb, 1) * P0[0];
                dPx = ug[1] * ez - ug[2] * ey;
                dPy = ug[2] * ex - ug[0] * ez;
                dPz = ug[0] * ey - ug[1] * ex;
                den = P0[0] * dPx + P0[1] * dPy + P0[2] * dPz;
                if (den == 0.0) return i;
                P0x = vx * ex + vy * ey + vz * ez + (P0[0] * (V3(w, pa, 1) * ez - V3(w, pa, 2) * ey)
                                                     + P0[1] * (V3(w, pa, 2) * ex - V3(w, pa, 0) * ez)
                                                     + P0[2] * (V3(w, pa, 0) * ey - V3(w, pa, 1) * ex));
                qdj = -P0x / den;
            } else {
                for (int x = 0; x < 3; x++)
                    P0[x] = (RR(pa, x, 0) * PAT(pp, 0) + RR(pa, x, 1) * PAT(pp, 1)
                             + RR(pa, x, 2) * PAT(pp, 2) + t[pa * 3 + x]);
                int64_t fb = m->pbody[qq] >= 0 ? m->pbody[qq] : nb;
                for (int x = 0; x < 3; x++)
                    Qx[x] = RR(fb, x, 0) * PAT(qq, 0) + RR(fb, x, 1) * PAT(qq, 1) + RR(fb, x, 2) * PAT(qq, 2) + t[fb * 3 + x];
                vQ[0] = V3(v0, fb, 0) + V3(w, fb, 1) * Qx[2] - V3(w, fb, 2) * Qx[1];
                vQ[1] = V3(v0, fb, 1) + V3(w, fb, 2) * Qx[0] - V3(w, fb, 0) * Qx[2];
                vQ[2] = V3(v0, fb, 2) + V3(w, fb, 0) * Qx[1] - V3(w, fb, 1) * Qx[0];
                aQ[0] = V3(a0, fb, 0) + V3(al, fb, 1) * Qx[2] - V3(al, fb, 2) * Qx[1] + V3(w, fb, 1) * vQ[2] - V3(w, fb, 2) * vQ[1];
                aQ[1] = V3(a0, fb, 1) + V3(al, fb, 2) * Qx[0] - V3(al, fb, 0) * Qx[2] + V3(w, fb, 2) * vQ[0] - V3(w, fb, 0) * vQ[2];
                aQ[2] = V3(a0, fb, 2) + V3(al, fb, 0) * Qx[1] - V3(al, fb, 1) * Qx[0] + V3(w, fb, 0) * vQ[1] - V3(w, fb, 1) * vQ[0];
                Lr = L[idx]; Lrd = Ld[idx]; Lrdd = Ldd[idx];
                if (kind == 1) {              /* RSSR */
                    double r0 = P0[0] - og[0], r1 = P0[1] - og[1], r2 = P0[2] - og[2];
                    ur = ug[0] * r0 + ug[1] * r1 + ug[2] * r2;
                    p0 = r0 - ug[0] * ur; p1 = r1 - ug[1] * ur; p2 = r2 - ug[2] * ur;
                    w0 = ug[1] * r2 - ug[2] * r1;
                    w1 = ug[2] * r0 - ug[0] * r2;
                    w2 = ug[0] * r1 - ug[1] * r0;
                    double c0 = og[0] + ug[0] * ur - Qx[0], c1 = og[1] + ug[1] * ur - Qx[1], c2 = og[2] + ug[2] * ur - Qx[2];
                    aa = 2.0 * (c0 * p0 + c1 * p1 + c2 * p2);
                    bb = 2.0 * (c0 * w0 + c1 * w1 + c2 * w2);
                    double dd = Lr * Lr - (c0 * c0 + c1 * c1 + c2 * c2) - (p0 * p0 + p1 * p1 + p2 * p2);
                    hb = hypot(aa, bb);
                    k_ = hb > 0.0 ? dd / hb : INFINITY;
                    double hp = hypot(abp[i * 2], abp[i * 2 + 1]);
                    if (hp > 0.0 && aa * abp[i * 2] + bb * abp[i * 2 + 1] < -0.5 * hb * hp)
                        k_ = INFINITY;        /* through a singular position */
                    abp[i * 2] = aa; abp[i * 2 + 1] = bb;
                    if (!(fabs(k_) <= 1.0)) return i;
                    qj = atan2(bb, aa) + m->sign[i] * acos(k_);
                    qj = qj - 2.0 * PI * floor((qj - qprev[j]) / (2.0 * PI) + 0.5);
                } else {                      /* slider: P(s) = P0 + s u */
                    double c0 = P0[0] - Qx[0], c1 = P0[1] - Qx[1], c2 = P0[2] - Qx[2];
                    double uc = ug[0] * c0 + ug[1] * c1 + ug[2] * c2;
                    double disc = uc * uc - (c0 * c0 + c1 * c1 + c2 * c2) + Lr * Lr;
                    if (disc < 0.0) return i;
                    qj = -uc + m->sign[i] * sqrt(disc);
                }
                if (m->joint[b] == 0) {
                    ss = sin(qj); cc_ = cos(qj);
                    P0x = og[0] + ug[0] * ur + cc_ * p0 + ss * w0;
                    P0y = og[1] + ug[1] * ur + cc_ * p1 + ss * w1;
                    P0z = og[2] + ug[2] * ur + cc_ * p2 + ss * w2;
                    dPx = ug[1] * (P0z - og[2]) - ug[2] * (P0y - og[1]);
                    dPy = ug[2] * (P0x - og[0]) - ug[0] * (P0z - og[2]);
                    dPz = ug[0] * (P0y - og[1]) - ug[1] * (P0x - og[0]);
                } else {
                    P0x = P0[0] + qj * ug[0]; P0y = P0[1] + qj * ug[1]; P0z = P0[2] + qj * ug[2];
                    dPx = ug[0]; dPy = ug[1]; dPz = ug[2];
                }
                ex = P0x - Qx[0]; ey = P0y - Qx[1]; ez = P0z - Qx[2];
                vx = V3(v0, pa, 0) + V3(w, pa, 1) * P0z - V3(w, pa, 2) * P0y;
                vy = V3(v0, pa, 1) + V3(w, pa, 2) * P0x - V3(w, pa, 0) * P0z;
                vz = V3(v0, pa, 2) + V3(w, pa, 0) * P0y - V3(w, pa, 1) * P0x;
                den = ex * dPx + ey * dPy + ez * dPz;
                if (den == 0.0) return i;     /* exactly at a dead centre */
                if (kind == 1 && fabs(den) <= 1e-4 * sqrt((ex * ex + ey * ey + ez * ez) * (dPx * dPx + dPy * dPy + dPz * dPz)))
                    return i;                 /* the rod is normal to the point's path */
                qdj = (Lr * Lrd - (ex * (vx - vQ[0]) + ey * (vy - vQ[1]) + ez * (vz - vQ[2]))) / den;
                vx += dPx * qdj;
                vy += dPy * qdj;
                vz += dPz * qdj;
            }
            /* body state: rotation, translation, twist and its derivative (qdd_j = 0 first) */
            if (m->joint[b] == 0) {
                revolute_pose(m, R, t, pa, b, qj, rot, tmp);
                for (int x = 0; x < 3; x++)
                    V3(w, b, x) = V3(w, pa, x) + ug[x] * qdj;
                V3(al, b, 0) = V3(al, pa, 0) + (V3(w, pa, 1) * ug[2] - V3(w, pa, 2) * ug[1]) * qdj;
                V3(al, b, 1) = V3(al, pa, 1) + (V3(w, pa, 2) * ug[0] - V3(w, pa, 0) * ug[2]) * qdj;
                V3(al, b, 2) = V3(al, pa, 2) + (V3(w, pa, 0) * ug[1] - V3(w, pa, 1) * ug[0]) * qdj;
                V3(a0, b, 0) = V3(a0, pa, 0) + (V3(w, pa, 1) * su[2] - V3(w, pa, 2) * su[1] + V3(v0, pa, 1) * ug[2] - V3(v0, pa, 2) * ug[1]) * qdj;
                V3(a0, b, 1) = V3(a0, pa, 1) + (V3(w, pa, 2) * su[0] - V3(w, pa, 0) * su[2] + V3(v0, pa, 2) * ug[0] - V3(v0, pa, 0) * ug[2]) * qdj;
                V3(a0, b, 2) = V3(a0, pa, 2) + (V3(w, pa, 0) * su[1] - V3(w, pa, 1) * su[0] + V3(v0, pa, 0) * ug[1] - V3(v0, pa, 1) * ug[0]) * qdj;
            } else {
                for (int x = 0; x < 3; x++) {
                    t[b * 3 + x] = t[pa * 3 + x] + ug[x] * qj;
                    V3(w, b, x) = V3(w, pa, x);
                    V3(al, b, x) = V3(al, pa, x);
                    for (int y = 0; y < 3; y++) RR(b, x, y) = RR(pa, x, y);
                }
                V3(a0, b, 0) = V3(a0, pa, 0) + (V3(w, pa, 1) * ug[2] - V3(w, pa, 2) * ug[1]) * qdj;
                V3(a0, b, 1) = V3(a0, pa, 1) + (V3(w, pa, 2) * ug[0] - V3(w, pa, 0) * ug[2]) * qdj;
                V3(a0, b, 2) = V3(a0, pa, 2) + (V3(w, pa, 0) * ug[1] - V3(w, pa, 1) * ug[0]) * qdj;
            }
            for (int x = 0; x < 3; x++)
                V3(v0, b, x) = V3(v0, pa, x) + su[x] * qdj;
            if (kind == 4) {
                double edx = V3(w, b, 1) * ez - V3(w, b, 2) * ey;
                double edy = V3(w, b, 2) * ex - V3(w, b, 0) * ez;
                double edz = V3(w, b, 0) * ey - V3(w, b, 1) * ex;
                double e0x = V3(al, b, 1) * ez - V3(al, b, 2) * ey + V3(w, b, 1) * edz - V3(w, b, 2) * edy;
                double e0y = V3(al, b, 2) * ex - V3(al, b, 0) * ez + V3(w, b, 2) * edx - V3(w, b, 0) * edz;
                double e0z = V3(al, b, 0) * ey - V3(al, b, 1) * ex + V3(w, b, 0) * edy - V3(w, b, 1) * edx;
                double vdx = V3(al, kb, 1) * P0[2] - V3(al, kb, 2) * P0[1] + V3(w, kb, 1) * vz - V3(w, kb, 2) * vy;
                double vdy = V3(al, kb, 2) * P0[0] - V3(al, kb, 0) * P0[2] + V3(w, kb, 2) * vx - V3(w, kb, 0) * vz;
                double vdz = V3(al, kb, 0) * P0[1] - V3(al, kb, 1) * P0[0] + V3(w, kb, 0) * vy - V3(w, kb, 1) * vx;
                qddj = -(vdx * ex + vdy * ey + vdz * ez + 2.0 * (vx * edx + vy * edy + vz * edz)
                         + P0[0] * e0x + P0[1] * e0y + P0[2] * e0z) / den;
            }
            if (kind == 1 || kind == 2) {
                double ax = V3(a0, b, 0) + V3(al, b, 1) * P0z - V3(al, b, 2) * P0y + V3(w, b, 1) * vz - V3(w, b, 2) * vy;
                double ay = V3(a0, b, 1) + V3(al, b, 2) * P0x - V3(al, b, 0) * P0z + V3(w, b, 2) * vx - V3(w, b, 0) * vz;
                double az = V3(a0, b, 2) + V3(al, b, 0) * P0y - V3(al, b, 1) * P0x + V3(w, b, 0) * vy - V3(w, b, 1) * vx;
                double rx = vx - vQ[0], ry = vy - vQ[1], rz = vz - vQ[2];
                qddj = (Lrd * Lrd + Lr * Lrdd - (rx * rx + ry * ry + rz * rz)
                        - (ex * (ax - aQ[0]) + ey * (ay - aQ[1]) + ez * (az - aQ[2]))) / den;
            }
            if (m->joint[b] == 0)
                for (int x = 0; x < 3; x++) V3(al, b, x) += ug[x] * qddj;
            for (int x = 0; x < 3; x++) V3(a0, b, x) += su[x] * qddj;
            q[s * nq + j] = qj;
            qd[s * nq + j] = qdj;
            qdd[s * nq + j] = qddj;
            qprev[j] = qj;
        }
        for (int64_t p = 0; p < npt; p++) {  /* every point */
            int64_t b = m->pbody[p] >= 0 ? m->pbody[p] : nb;
            double *Xp = X + (s * npt + p) * 3, *Vp = V + (s * npt + p) * 3, *Ap = A + (s * npt + p) * 3;
            for (int x = 0; x < 3; x++)
                Xp[x] = RR(b, x, 0) * PAT(p, 0) + RR(b, x, 1) * PAT(p, 1) + RR(b, x, 2) * PAT(p, 2) + t[b * 3 + x];
            Vp[0] = V3(v0, b, 0) + V3(w, b, 1) * Xp[2] - V3(w, b, 2) * Xp[1];
            Vp[1] = V3(v0, b, 1) + V3(w, b, 2) * Xp[0] - V3(w, b, 0) * Xp[2];
            Vp[2] = V3(v0, b, 2) + V3(w, b, 0) * Xp[1] - V3(w, b, 1) * Xp[0];
            Ap[0] = (V3(a0, b, 0) + V3(al, b, 1) * Xp[2] - V3(al, b, 2) * Xp[1]
                     + V3(w, b, 1) * Vp[2] - V3(w, b, 2) * Vp[1]);
            Ap[1] = (V3(a0, b, 1) + V3(al, b, 2) * Xp[0] - V3(al, b, 0) * Xp[2]
                     + V3(w, b, 2) * Vp[0] - V3(w, b, 0) * Vp[2]);
            Ap[2] = (V3(a0, b, 2) + V3(al, b, 0) * Xp[1] - V3(al, b, 1) * Xp[0]
                     + V3(w, b, 0) * Vp[1] - V3(w, b, 1) * Vp[0]);
        }
        for (int64_t b = 0; b < nb; b++) {   /* body states */
            double *B = BS + (s * nb + b) * 24;
            for (int x = 0; x < 3; x++) {
                for (int y = 0; y < 3; y++) B[3 * x + y] = RR(b, x, y);
                B[9 + x] = t[b * 3 + x];
                B[12 + x] = V3(w, b, x);
                B[15 + x] = V3(v0, b, x);
                B[18 + x] = V3(al, b, x);
                B[21 + x] = V3(a0, b, x);
            }
        }
    }
    return -1;
}

/* ---- reduced equations of motion ------------------------------------------------------ */

static inline void cross(const double *a, const double *b, double *o) {
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}
static inline double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void mat(const double *M, const double *v, double *o) {
    o[0] = M[0] * v[0] + M[1] * v[1] + M[2] * v[2];
    o[1] = M[3] * v[0] + M[4] * v[1] + M[5] * v[2];
    o[2] = M[6] * v[0] + M[7] * v[1] + M[8] * v[2];
}
static inline void matmul3(const double *A, const double *B, double *o) {
    for (int x = 0; x < 3; x++)
        for (int y = 0; y < 3; y++)
            o[x * 3 + y] = A[x * 3 + 0] * B[0 * 3 + y] + A[x * 3 + 1] * B[1 * 3 + y] + A[x * 3 + 2] * B[2 * 3 + y];
}

/* aerolink._kernels.rotvec_jinv: the rotation vector th of Rr and J_l^-1(th). */
static void rotvec_jinv(const double *Rr, double *th, double *J) {
    double tr = Rr[0] + Rr[4] + Rr[8];
    double c = fmin(1.0, fmax(-1.0, 0.5 * (tr - 1.0)));
    double a = acos(c);
    double s0 = 0.5 * (Rr[7] - Rr[5]), s1 = 0.5 * (Rr[2] - Rr[6]), s2 = 0.5 * (Rr[3] - Rr[1]);
    if (a < 1e-4) {
        double f = 1.0 + a * a / 6.0;
        th[0] = s0 * f; th[1] = s1 * f; th[2] = s2 * f;
    } else if (a > PI - 1e-4) {
        int i = 0;
        if (Rr[4] > Rr[i * 4]) i = 1;
        if (Rr[8] > Rr[i * 4]) i = 2;
        double lst[3] = {0.5 * (Rr[0 * 3 + i] + Rr[i * 3 + 0]), 0.5 * (Rr[1 * 3 + i] + Rr[i * 3 + 1]),
                         0.5 * (Rr[2 * 3 + i] + Rr[i * 3 + 2])};
        lst[i] = 0.5 * (Rr[i * 4] + 1.0);
        double nrm = sqrt(lst[0] * lst[0] + lst[1] * lst[1] + lst[2] * lst[2]);
        double k0 = lst[0] / nrm, k1 = lst[1] / nrm, k2 = lst[2] / nrm;
        if (k0 * s0 + k1 * s1 + k2 * s2 < 0.0) { k0 = -k0; k1 = -k1; k2 = -k2; }
        th[0] = a * k0; th[1] = a * k1; th[2] = a * k2;
    } else {
        double f = a / sin(a);
        th[0] = s0 * f; th[1] = s1 * f; th[2] = s2 * f;
    }
    double K[9] = {0.0, -th[2], th[1], th[2], 0.0, -th[0], -th[1], th[0], 0.0}, KK[9];
    double cc = a < 1e-4 ? 1.0 / 12.0 + a * a / 720.0 : 1.0 / (a * a) - (1.0 + cos(a)) / (2.0 * a * sin(a));
    matmul3(K, K, KK);
    for (int x = 0; x < 9; x++) J[x] = ((x % 4 == 0) ? 1.0 : 0.0) - 0.5 * K[x] + cc * KK[x];
}

/* numpy.interp of x on the table (xp, fp) of n entries */
static double interp(double x, const double *xp, const double *fp, int64_t n) {
    if (n <= 0) return NAN;
    if (n == 1) return fp[0];
    if (x >= xp[n - 1]) return fp[n - 1];
    if (!(x >= xp[0])) return (x < xp[0]) ? fp[0] : x;      /* (NaN stays NaN) */
    int64_t lo = 0, hi = n - 1;                               /* xp[lo] <= x < xp[hi] */
    while (hi - lo > 1) {
        int64_t mid = (lo + hi) / 2;
        if (x >= xp[mid]) lo = mid; else hi = mid;
    }
    if (x == xp[lo]) return fp[lo];
    double slope = (fp[lo + 1] - fp[lo]) / (xp[lo + 1] - xp[lo]);
    double r = slope * (x - xp[lo]) + fp[lo];
    if (isnan(r)) {
        r = slope * (x - xp[lo + 1]) + fp[lo + 1];
        if (isnan(r) && fp[lo] == fp[lo + 1]) r = fp[lo];
    }
    return r;
}

static inline double sgn(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : (x == 0.0 ? 0.0 : x)); }

#define SEC_I(s) (m->DI + m->IO[s])
#define SEC_F(s) (DF + m->FO[s])

int64_t al_equations(const al_model *m, al_work *wk, const double *DF, const double *z, const double *zd,
                     const double *fext, double *out) {
    const int64_t *sz = SEC_I(AL_SIZES);
    const int64_t k = sz[0], n = sz[1], npx = sz[2], mt = sz[3];
    const int64_t nf = rows_i(m, AL_FRAMES, 1), ns = rows_i(m, AL_SPRINGS_I, 2), nt = rows_i(m, AL_TORSIONS_I, 1);
    const int64_t nsf = rows_i(m, AL_SURFACES_I, 4), nl = rows_i(m, AL_LOADS_I, 3), nbu = rows_i(m, AL_BUSHINGS_I, 2);
    const int64_t *fb = SEC_I(AL_FRAMES), *spi = SEC_I(AL_SPRINGS_I), *tsi = SEC_I(AL_TORSIONS_I);
    const int64_t *sfi = SEC_I(AL_SURFACES_I), *stn = SEC_I(AL_TABLE_LENGTHS), *ldi = SEC_I(AL_LOADS_I);
    const int64_t *bui = SEC_I(AL_BUSHINGS_I);
    const double unit = SEC_F(AL_GLOBALS)[0];
    const double g[3] = {SEC_F(AL_GLOBALS)[1], SEC_F(AL_GLOBALS)[2], SEC_F(AL_GLOBALS)[3]};
    const double *mass = SEC_F(AL_MASSES), *I0 = SEC_F(AL_INERTIAS), *com0 = SEC_F(AL_COMS);
    const double *spf = SEC_F(AL_SPRINGS_F), *tsf = SEC_F(AL_TORSIONS_F), *sff = SEC_F(AL_SURFACES_F);
    const double *su0 = SEC_F(AL_SURFACE_AXES), *stx = SEC_F(AL_TABLE_X), *sty = SEC_F(AL_TABLE_Y);
    const double *ldf = SEC_F(AL_LOADS_F), *dscale = SEC_F(AL_DRIVER_SCALES), *buf = SEC_F(AL_BUSHINGS_F);
    (void)npx;
    /* samples: 0 the actual rates, 1 + j a unit rate of z_j, then of each extra rod's length */
    const int64_t nd = m->nd, nx = nd - k, S = nd + 1, nb = m->nb, npt = m->npt;
    double *c = wk->c, *cd = wk->cd, *cdd = wk->cdd, *q = wk->q, *qd = wk->qd, *qdd = wk->qdd;
    double *X = wk->X, *V = wk->V, *A = wk->A, *BS = wk->BS;
    memset(c, 0, S * nd * sizeof(double));
    memset(cd, 0, S * nd * sizeof(double));
    memset(cdd, 0, S * nd * sizeof(double));
    for (int64_t s = 0; s < S; s++) {
        for (int64_t j = 0; j < k; j++) c[s * nd + j] = z[j];
        if (s > 0) cd[s * nd + s - 1] = 1.0;
    }
    const double *driven = SEC_F(AL_DRIVEN);
    for (int64_t j = 0; j < k; j++) {
        cd[j] = zd[j];
        if (driven[2 * j] != 0.0) cdd[j] = driven[2 * j + 1];   /* a driven coordinate's acceleration */
    }
    memset(q, 0, S * n * sizeof(double));
    memset(qd, 0, S * n * sizeof(double));
    memset(qdd, 0, S * n * sizeof(double));
    memset(X, 0, S * npt * 3 * sizeof(double));
    memset(V, 0, S * npt * 3 * sizeof(double));
    memset(A, 0, S * npt * 3 * sizeof(double));
    memset(BS, 0, S * nb * 24 * sizeof(double));
    const int64_t qo = k * k + k + 4;
    double *q_start = wk->qsave;
    for (int64_t x = 0; x < n; x++) q_start[x] = out[qo + x];
    int64_t op = run(m, wk, S, c, cd, cdd, q_start, q, qd, qdd, X, V, A, BS);
    if (op >= 0) return op;
    double *Mr = out, *Fr = wk->Fg, *MX = wk->MX;
    for (int64_t i = 0; i < k * k + k + 4; i++) out[i] = 0.0;
    for (int64_t i = 0; i < nd; i++) Fr[i] = 0.0;
    for (int64_t i = 0; i < nx * k; i++) MX[i] = 0.0;
    double KE = 0.0, PE = 0.0, Pd = 0.0, Pa = 0.0;
    double *R = wk->Rf, *W = wk->W, *AL = wk->AL, *XC = wk->XC, *VC = wk->VC, *AC = wk->AC;
#define BSV(s, b, i) BS[((s) * nb + (b)) * 24 + (i)]
    for (int64_t f = 0; f < nf; f++) {
        int64_t b = fb[f];
        for (int x = 0; x < 3; x++) {
            for (int y = 0; y < 3; y++) R[f * 9 + x * 3 + y] = BSV(0, b, 3 * x + y);
            AL[f * 3 + x] = BSV(0, b, 18 + x);
        }
        double xc[3];
        mat(R + f * 9, com0 + f * 3, xc);
        xc[0] = xc[0] + BSV(0, b, 9); xc[1] = xc[1] + BSV(0, b, 10); xc[2] = xc[2] + BSV(0, b, 11);
        XC[f * 3] = xc[0]; XC[f * 3 + 1] = xc[1]; XC[f * 3 + 2] = xc[2];
        for (int64_t s = 0; s < S; s++) {
            double ww[3] = {BSV(s, b, 12), BSV(s, b, 13), BSV(s, b, 14)}, wx[3];
            double *Wfs = W + (f * S + s) * 3, *VCfs = VC + (f * S + s) * 3;
            Wfs[0] = ww[0]; Wfs[1] = ww[1]; Wfs[2] = ww[2];
            cross(ww, xc, wx);
            VCfs[0] = BSV(s, b, 15) + wx[0]; VCfs[1] = BSV(s, b, 16) + wx[1]; VCfs[2] = BSV(s, b, 17) + wx[2];
        }
        double ax[3], wv[3];
        cross(AL + f * 3, xc, ax);
        cross(W + (f * S) * 3, VC + (f * S) * 3, wv);
        for (int x = 0; x < 3; x++) AC[f * 3 + x] = BSV(0, b, 21 + x) + ax[x] + wv[x];
    }
    /* inertia and gravity */
    double Ig[9];
    for (int64_t f = 0; f < nf; f++) {
        double ms = mass[f];
        if (ms == 0.0) continue;
        const double *Rf = R + f * 9, *I0f = I0 + f * 9;
        for (int x = 0; x < 3; x++)
            for (int y = 0; y < 3; y++) {
                double acc = 0.0;
                for (int u = 0; u < 3; u++)
                    for (int v = 0; v < 3; v++) acc += Rf[x * 3 + u] * I0f[u * 3 + v] * Rf[y * 3 + v];
                Ig[x * 3 + y] = acc;
            }
        const double *ww = W + (f * S) * 3;
        double Iw[3], gyro[3], Ial[3], rt[3];
        mat(Ig, ww, Iw);
        cross(ww, Iw, gyro);
        mat(Ig, AL + f * 3, Ial);
        rt[0] = Ial[0] + gyro[0]; rt[1] = Ial[1] + gyro[1]; rt[2] = Ial[2] + gyro[2];
        const double *a0 = AC + f * 3, *v0 = VC + (f * S) * 3, *xc = XC + f * 3;
        KE += 0.5 * unit * (ms * dot(v0, v0) + dot(ww, Iw));
        PE -= unit * ms * (g[0] * (xc[0] - com0[f * 3]) + g[1] * (xc[1] - com0[f * 3 + 1]) + g[2] * (xc[2] - com0[f * 3 + 2]));
        for (int64_t j = 0; j < nd; j++) {
            const double *vj = VC + (f * S + 1 + j) * 3, *wj = W + (f * S + 1 + j) * 3;
            double Iwj[3];
            Fr[j] += unit * (ms * dot(g, vj) - ms * dot(vj, a0) - dot(wj, rt));
            if (j >= k) continue;
            mat(Ig, wj, Iwj);
            for (int64_t l = 0; l < nd; l++) {
                double Mlj = unit * (ms * dot(VC + (f * S + 1 + l) * 3, vj) + dot(W + (f * S + 1 + l) * 3, Iwj));
                if (l < k) Mr[l * k + j] += Mlj;
                else MX[(l - k) * k + j] += Mlj;
            }
        }
    }
#define PT(arr, s, p) ((arr) + ((s) * npt + (p)) * 3)
    /* springs between points */
    for (int64_t e = 0; e < ns; e++) {
        int64_t p = spi[e * 2], r = spi[e * 2 + 1];
        const double *Xp = PT(X, 0, p), *Xr = PT(X, 0, r), *Vp = PT(V, 0, p), *Vr = PT(V, 0, r);
        double d[3] = {Xp[0] - Xr[0], Xp[1] - Xr[1], Xp[2] - Xr[2]};
        double Ls = sqrt(dot(d, d));
        double nv[3] = {d[0] / Ls, d[1] / Ls, d[2] / Ls};
        double dv[3] = {Vp[0] - Vr[0], Vp[1] - Vr[1], Vp[2] - Vr[2]};
        double Lsd = dot(nv, dv);
        double kk = spf[e * 5], cc = spf[e * 5 + 1], Lf = spf[e * 5 + 2], pre = spf[e * 5 + 3], Ldes = spf[e * 5 + 4];
        double T = kk * (Ls - Lf) + cc * Lsd + pre;
        PE += 0.5 * kk * ((Ls - Lf) * (Ls - Lf)) + pre * (Ls - Ldes);
        Pd += cc * Lsd * Lsd;
        for (int64_t j = 0; j < nd; j++) {
            const double *Vpj = PT(V, 1 + j, p), *Vrj = PT(V, 1 + j, r);
            double dj[3] = {Vpj[0] - Vrj[0], Vpj[1] - Vrj[1], Vpj[2] - Vrj[2]};
            Fr[j] -= T * dot(nv, dj);
        }
    }
    /* torsion springs on joint coordinates */
    for (int64_t e = 0; e < nt; e++) {
        int64_t jc = tsi[e];
        double kk = tsf[e * 4], cc = tsf[e * 4 + 1], neutral = tsf[e * 4 + 2], half = tsf[e * 4 + 3];
        double x = q[jc] - neutral;
        double xe = sgn(x) * fmax(fabs(x) - half, 0.0);
        double tau = -kk * xe - cc * qd[jc];
        PE += 0.5 * kk * xe * xe;
        Pd += cc * (qd[jc] * qd[jc]);
        for (int64_t j = 0; j < nd; j++) Fr[j] += tau * qd[(1 + j) * n + jc];
    }
    /* hinge moments: a torque sign * H about the hinge axis, on the surface */
    for (int64_t e = 0; e < nsf; e++) {
        int64_t jc = sfi[e * 4], f = sfi[e * 4 + 1], fp = sfi[e * 4 + 2], kind = sfi[e * 4 + 3];
        double sg = sff[e * 4], a = sff[e * 4 + 1], bcoef = sff[e * 4 + 2], to_model = sff[e * 4 + 3];
        double delta = sg * q[jc] * to_model;
        double H = kind == 1 ? interp(delta, stx + e * mt, sty + e * mt, stn[e]) : a + bcoef * delta;
        double u[3] = {su0[e * 3], su0[e * 3 + 1], su0[e * 3 + 2]};
        if (fp >= 0) {
            double uu[3];
            mat(R + fp * 9, u, uu);
            u[0] = uu[0]; u[1] = uu[1]; u[2] = uu[2];
        }
        for (int64_t j = 0; j < nd; j++) {
            double P = sg * H * dot(u, W + (f * S + 1 + j) * 3);
            Fr[j] += P;
            if (j < k) Pa += P * zd[j];
        }
    }
    /* loads: force at a point, torque on a body, each with its per-input part */
    for (int64_t e = 0; e < nl; e++) {
        int64_t p = ldi[e * 3], f = ldi[e * 3 + 1], dr = ldi[e * 3 + 2];
        const double *lf = ldf + e * 12;
        double val = dr >= 0 ? z[dr] / dscale[dr] : 0.0;
        double F[3] = {lf[0] + val * lf[6], lf[1] + val * lf[7], lf[2] + val * lf[8]};
        double T[3] = {lf[3] + val * lf[9], lf[4] + val * lf[10], lf[5] + val * lf[11]};
        for (int64_t j = 0; j < nd; j++) {
            double P = 0.0;
            if (p >= 0) P += dot(F, PT(V, 1 + j, p));
            if (f >= 0) P += dot(T, W + (f * S + 1 + j) * 3);
            Fr[j] += P;
            if (j < k) Pa += P * zd[j];
        }
    }
    /* bushings: f = K x + C dx/dt on x = (u, theta) of B relative to A, in A's axes */
    double x6[6];
    double *xd = wk->xd;
    for (int64_t e = 0; e < nbu; e++) {
        int64_t ia = bui[e * 2], ib = bui[e * 2 + 1];
        const double *bf = buf + e * 75;
        double P[3] = {bf[0], bf[1], bf[2]};
        double Ra[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, Rb[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        double ta[3] = {0.0, 0.0, 0.0}, tb[3] = {0.0, 0.0, 0.0};
        if (ia >= 0) {
            for (int x = 0; x < 9; x++) Ra[x] = BSV(0, ia, x);
            ta[0] = BSV(0, ia, 9); ta[1] = BSV(0, ia, 10); ta[2] = BSV(0, ia, 11);
        }
        if (ib >= 0) {
            for (int x = 0; x < 9; x++) Rb[x] = BSV(0, ib, x);
            tb[0] = BSV(0, ib, 9); tb[1] = BSV(0, ib, 10); tb[2] = BSV(0, ib, 11);
        }
        double pa_[3], pb_[3];
        mat(Ra, P, pa_);
        mat(Rb, P, pb_);
        double xa[3] = {pa_[0] + ta[0], pa_[1] + ta[1], pa_[2] + ta[2]};
        double xb[3] = {pb_[0] + tb[0], pb_[1] + tb[1], pb_[2] + tb[2]};
        double RaT[9], RaTRb[9], th[3], Jinv[9], u[3];
        for (int x = 0; x < 3; x++)
            for (int y = 0; y < 3; y++) RaT[x * 3 + y] = Ra[y * 3 + x];
        double dx[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
        mat(RaT, dx, u);
        matmul3(RaT, Rb, RaTRb);
        rotvec_jinv(RaTRb, th, Jinv);
        for (int i = 0; i < 3; i++) {
            x6[i] = u[i];
            x6[3 + i] = th[i];
        }
        for (int64_t s = 0; s < S; s++) {
            double wa[3] = {0, 0, 0}, va[3] = {0, 0, 0}, wb[3] = {0, 0, 0}, vb[3] = {0, 0, 0};
            if (ia >= 0) {
                for (int x = 0; x < 3; x++) { wa[x] = BSV(s, ia, 12 + x); va[x] = BSV(s, ia, 15 + x); }
            }
            if (ib >= 0) {
                for (int x = 0; x < 3; x++) { wb[x] = BSV(s, ib, 12 + x); vb[x] = BSV(s, ib, 15 + x); }
            }
            double cb[3], ca[3], ud[3], tw1[3], tw[3];
            cross(wb, xb, cb);
            cross(wa, xb, ca);
            double dv[3] = {vb[0] + cb[0] - va[0] - ca[0], vb[1] + cb[1] - va[1] - ca[1], vb[2] + cb[2] - va[2] - ca[2]};
            mat(RaT, dv, ud);
            double dw[3] = {wb[0] - wa[0], wb[1] - wa[1], wb[2] - wa[2]};
            mat(RaT, dw, tw1);
            mat(Jinv, tw1, tw);
            for (int i = 0; i < 3; i++) {
                xd[s * 6 + i] = ud[i];
                xd[s * 6 + 3 + i] = tw[i];
            }
        }
        for (int i = 0; i < 6; i++) {
            double f = 0.0;
            for (int l = 0; l < 6; l++) {
                f += bf[3 + 6 * i + l] * x6[l] + bf[39 + 6 * i + l] * xd[l];
                PE += 0.5 * x6[i] * bf[3 + 6 * i + l] * x6[l];
                Pd += xd[i] * bf[39 + 6 * i + l] * xd[l];
            }
            for (int64_t j = 0; j < nd; j++) Fr[j] -= f * xd[(1 + j) * 6 + i];
        }
    }
    /* driver force laws act on their own independent coordinate */
    for (int64_t j = 0; j < k; j++) {
        Fr[j] += fext[j];
        Pa += fext[j] * zd[j];
    }
    out[k * k + k] = KE;
    out[k * k + k + 1] = PE;
    out[k * k + k + 2] = Pd;
    out[k * k + k + 3] = Pa;
    for (int64_t x = 0; x < n; x++) {
        out[qo + x] = q[x];
        out[qo + n + x] = qdd[x];
    }
    for (int64_t j = 0; j < k; j++) {
        out[k * k + j] = Fr[j];
        for (int64_t x = 0; x < n; x++) out[qo + 2 * n + j * n + x] = qd[(1 + j) * n + x];
    }
    for (int64_t r = 0; r < nx; r++) out[qo + 2 * n + k * n + k + r] = Fr[k + r];  /* for al_derivative */
    return -1;
#undef BSV
#undef PT
}

/* Solve K x = r (m x m, row-major, both overwritten) by LU with partial pivoting (as
 * LAPACK's dgesv: the first largest pivot); x in r.  0, or -1 for a singular K. */
static int lu_solve(double *K, double *r, int64_t mm) {
    for (int64_t col = 0; col < mm; col++) {
        int64_t p = col;
        double best = fabs(K[col * mm + col]);
        for (int64_t i = col + 1; i < mm; i++)
            if (fabs(K[i * mm + col]) > best) { best = fabs(K[i * mm + col]); p = i; }
        if (!(best > 0.0)) return -1;
        if (p != col) {
            for (int64_t j = 0; j < mm; j++) {
                double tmp = K[col * mm + j]; K[col * mm + j] = K[p * mm + j]; K[p * mm + j] = tmp;
            }
            double tmp = r[col]; r[col] = r[p]; r[p] = tmp;
        }
        double inv = 1.0 / K[col * mm + col];
        for (int64_t i = col + 1; i < mm; i++) {
            double l = K[i * mm + col] * inv;
            K[i * mm + col] = l;
            for (int64_t j = col + 1; j < mm; j++) K[i * mm + j] -= l * K[col * mm + j];
            r[i] -= l * r[col];
        }
    }
    for (int64_t i = mm - 1; i >= 0; i--) {
        double acc = r[i];
        for (int64_t j = i + 1; j < mm; j++) acc -= K[i * mm + j] * r[j];
        r[i] = acc / K[i * mm + i];
    }
    return 0;
}

int64_t al_derivative(const al_model *m, al_work *wk, const double *DF, const double *y, const double *fext,
                      int64_t held, double *out, double *yd) {
    const int64_t k = wk->k, n = wk->n, no = al_out_size(m);
    const double *z = y, *zd = y + k;
    for (int64_t i = 0; i < 2 * k + 2; i++) yd[i] = 0.0;
    int64_t status = al_equations(m, wk, DF, z, zd, fext, out);
    out[no - 1] = (double)status;
    if (status >= 0) return status;
    const int64_t qo = k * k + k + 4, bo = qo + 2 * n, eo = bo + k * n;
    const double *driven = DF + m->FO[AL_DRIVEN];       /* (flag, acceleration) per driver */
    int64_t kf = 0;                                     /* the released coordinates, in order */
    for (int64_t i = 0; i < k; i++)
        if (driven[2 * i] == 0.0) kf++;
    const int64_t mm = held >= 0 ? kf + 1 : kf;
    double *K = wk->K, *r = wk->r;
    for (int64_t i = 0; i < mm * mm; i++) K[i] = 0.0;
    for (int64_t i = 0; i < mm; i++) r[i] = 0.0;
    for (int64_t i = 0, a = 0; i < k; i++) {
        if (driven[2 * i] != 0.0) continue;
        r[a] = out[k * k + i];
        for (int64_t j = 0, c = 0; j < k; j++)
            if (driven[2 * j] == 0.0) K[a * mm + c++] = out[i * k + j];
        if (held >= 0) K[a * mm + kf] = K[kf * mm + a] = out[bo + i * n + held];
        a++;
    }
    if (held >= 0) r[kf] = -out[qo + n + held];
    if (mm == 1 && K[0] != 0.0) {
        r[0] = r[0] / K[0];
    } else if (mm == 1 || (mm > 1 && lu_solve(K, r, mm) != 0)) {
        out[no - 1] = (double)AL_SINGULAR;
        return AL_SINGULAR;
    }
    const double lam = held >= 0 ? r[kf] : 0.0;
    out[no - 2] = -lam;                                 /* the stop's force along the held coordinate */
    for (int64_t i = 0, a = 0; i < k; i++) {
        yd[i] = zd[i];
        yd[k + i] = driven[2 * i] == 0.0 ? r[a++] : driven[2 * i + 1];
    }
    for (int64_t i = 0; i < k; i++) {                   /* each driver's effort */
        if (driven[2 * i] == 0.0) {
            out[eo + i] = fext[i];
            continue;
        }
        double e = -out[k * k + i] + (held >= 0 ? lam * out[bo + i * n + held] : 0.0);
        for (int64_t j = 0; j < k; j++)
            if (driven[2 * j] == 0.0) e += out[i * k + j] * yd[k + j];
        out[eo + i] = e;
    }
    for (int64_t rr = 0; rr < m->nd - k; rr++) {       /* the extra rods' axial forces, tension positive */
        double e = -out[eo + k + rr] + (held >= 0 ? lam * wk->qd[(1 + k + rr) * n + held] : 0.0);
        for (int64_t j = 0; j < k; j++)
            if (driven[2 * j] == 0.0) e += wk->MX[rr * k + j] * yd[k + j];
        out[eo + k + rr] = -e;
    }
    yd[2 * k] = out[k * k + k + 2];
    yd[2 * k + 1] = out[k * k + k + 3];
    return -1;
}

/* ---- the fixed step --------------------------------------------------------------------- */

int64_t al_step(const al_model *m, al_work *wk, double *DF, double *y, int64_t *held, const double *fext,
                double h, const double *target, double *start, double *second, double *out) {
    const int64_t k = wk->k, n = wk->n, ny = 2 * k + 2, qo = k * k + k + 4, bo = qo + 2 * n;
    double *ys = wk->yt, *k1 = wk->k1, *k2 = wk->k2, *k3 = wk->k3, *k4 = wk->k4, *scratch = wk->ynew;
    double *qkeep = wk->qkeep, *dkeep = wk->dkeep;
    double *driven = DF + m->FO[AL_DRIVEN];             /* (flag, acceleration) per driver */
    const double half = 0.5 * h, h6 = h / 6.0;
    int64_t st;
    for (int64_t x = 0; x < n; x++) qkeep[x] = out[qo + x];
    for (int64_t i = 0; i < k; i++) {
        dkeep[i] = y[k + i];
        dkeep[k + i] = start[i];
        dkeep[2 * k + i] = second[i];
        dkeep[3 * k + i] = driven[2 * i + 1];
    }
#define FAIL(s) do { \
        for (int64_t x_ = 0; x_ < n; x_++) out[qo + x_] = qkeep[x_]; \
        for (int64_t i_ = 0; i_ < k; i_++) { \
            y[k + i_] = dkeep[i_]; start[i_] = dkeep[k + i_]; second[i_] = dkeep[2 * k + i_]; \
            driven[2 * i_ + 1] = dkeep[3 * k + i_]; \
        } \
        return (s); } while (0)
    int64_t hs = *held, hj = hs >= 0 ? m->stop_j[hs] : -1;
    /* 0. position inputs: the parabola that reaches them at the step's end, its acceleration the
     * inputs' second difference (half a step back) extrapolated to mid-step */
    for (int64_t i = 0; i < k; i++) {
        if (driven[2 * i] == 0.0) continue;
        double d2 = (target[i] - 2.0 * y[i] + start[i]) / (h * h);
        double acc = 1.5 * d2 - 0.5 * second[i];
        double rate = (target[i] - y[i]) / h - 0.5 * h * acc;
        y[k + i] = rate;
        driven[2 * i + 1] = acc;
        start[i] = y[i];
        second[i] = d2;
    }
    /* 1. classical RK4 at the held inputs (a stop the state rests on held by its multiplier) */
    for (int64_t i = 0; i < ny; i++) ys[i] = y[i];
    if ((st = al_derivative(m, wk, DF, ys, fext, hj, out, k1)) != -1) FAIL(st);
    for (int64_t i = 0; i < ny; i++) ys[i] = y[i] + half * k1[i];
    if ((st = al_derivative(m, wk, DF, ys, fext, hj, out, k2)) != -1) FAIL(st);
    for (int64_t i = 0; i < ny; i++) ys[i] = y[i] + half * k2[i];
    if ((st = al_derivative(m, wk, DF, ys, fext, hj, out, k3)) != -1) FAIL(st);
    for (int64_t i = 0; i < ny; i++) ys[i] = y[i] + h * k3[i];
    if ((st = al_derivative(m, wk, DF, ys, fext, hj, out, k4)) != -1) FAIL(st);
    for (int64_t i = 0; i < k; i++)                     /* the driven accelerations at the step's end */
        if (driven[2 * i] != 0.0) driven[2 * i + 1] = 2.0 * driven[2 * i + 1] - second[i];
    for (int64_t i = 0; i < ny; i++) ys[i] = y[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    if ((st = al_derivative(m, wk, DF, ys, fext, hj, out, scratch)) != -1) FAIL(st);
    for (int64_t i = 0; i < ny; i++)
        if (!isfinite(ys[i])) FAIL(AL_NOT_FINITE);
    /* 2. the stop held lets go where its multiplier would pull */
    if (hs >= 0 && m->stop_side[hs] * out[al_out_size(m) - 2] > 0.0) hs = -1;
    /* 3. of the stops passed and moving further out, the one passed first */
    int64_t fired = -1;
    double best = 0.0;
    for (int64_t s = 0; s < m->nstops; s++) {
        if (s == *held) continue;
        int64_t j = m->stop_j[s];
        double side = m->stop_side[s];
        double past = side * (out[qo + j] - m->stop_bound[s]);
        if (past > 0.0) {
            double vn = 0.0;
            for (int64_t i = 0; i < k; i++) vn += out[bo + i * n + j] * ys[k + i];
            if (side * vn > 0.0 && (fired < 0 || past / (side * vn) > best)) {
                fired = s;
                best = past / (side * vn);
            }
        }
    }
    if (fired >= 0 && hs >= 0) FAIL(AL_FAILED_STOP);          /* two stops in contact at once */
    if (fired >= 0) {
        int64_t j = m->stop_j[fired];
        double *bj = wk->Bj, *w = wk->wv, *M = wk->K;
        for (int64_t i = 0; i < k; i++) {        /* over the released coordinates (identity rows else) */
            bj[i] = out[bo + i * n + j];
            w[i] = driven[2 * i] == 0.0 ? bj[i] : 0.0;
            for (int64_t c = 0; c < k; c++)
                M[i * k + c] = driven[2 * i] == 0.0 && driven[2 * c] == 0.0 ? out[i * k + c] : (i == c ? 1.0 : 0.0);
        }
        for (int64_t p = 0; p < k; p++) {        /* M w = B_j^T: Gauss elimination (M positive definite) */
            if (!(M[p * k + p] > 0.0)) FAIL(AL_FAILED_STOP);
            for (int64_t r = p + 1; r < k; r++) {
                double f = M[r * k + p] / M[p * k + p];
                for (int64_t c = p + 1; c < k; c++) M[r * k + c] -= f * M[p * k + c];
                w[r] -= f * w[p];
            }
        }
        for (int64_t p = k - 1; p >= 0; p--) {
            double acc = w[p];
            for (int64_t c = p + 1; c < k; c++) acc -= M[p * k + c] * w[c];
            w[p] = acc / M[p * k + p];
        }
        double g = 0.0, vn = 0.0, before = 0.0, after = 0.0;
        for (int64_t i = 0; i < k; i++) {
            g += bj[i] * w[i];
            vn += bj[i] * ys[k + i];
        }
        if (!(g > 1e-300)) FAIL(AL_FAILED_DRIVEN);      /* only position inputs move this coordinate */
        for (int64_t i = 0; i < k; i++) {
            double acc = 0.0;
            for (int64_t c = 0; c < k; c++) acc += out[i * k + c] * ys[k + c];
            before += ys[k + i] * acc;
        }
        /* no rebound below what a step's acceleration into the stop gives: a_n = B_j zdd + b_j */
        double an = out[qo + n + j];
        for (int64_t i = 0; i < k; i++) an += bj[i] * scratch[k + i];
        double e = m->stop_e[fired] * fabs(vn) > m->stop_stick[fired] + 2.0 * h * fabs(an) ? m->stop_e[fired] : 0.0;
        double qj = out[qo + j];
        for (int64_t i = 0; i < k; i++) {
            ys[i] += w[i] * (m->stop_bound[fired] - qj) / g;
            ys[k + i] -= w[i] * (1.0 + e) * vn / g;
        }
        for (int64_t i = 0; i < k; i++) {
            double acc = 0.0;
            for (int64_t c = 0; c < k; c++) acc += out[i * k + c] * ys[k + c];
            after += ys[k + i] * acc;
        }
        ys[2 * k] += 0.5 * before - 0.5 * after;
        if (e == 0.0) hs = fired;               /* too slow to rebound: it rests on the stop */
        if ((st = al_derivative(m, wk, DF, ys, fext, hs >= 0 ? m->stop_j[hs] : -1, out, scratch)) != -1) FAIL(st);
    }
    /* 4. a spherical or free joint's middle Cardan turn at its chart's switch */
    for (int64_t c = 0; c < m->nmiddles; c++)
        if (fabs(sin(out[qo + m->middles[c]])) >= m->cardan_switch) FAIL(AL_FAILED_CHART);
    for (int64_t i = 0; i < ny; i++) y[i] = ys[i];
    *held = hs;
    return -1;
#undef FAIL
}
