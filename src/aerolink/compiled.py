"""A model compiled once into array functions: the kinematic kernel.

`compile_model` turns a validated :class:`~aerolink.model.Model` into a
:class:`CompiledModel` of plain arrays.  Its methods evaluate, for a batch of
configurations at once (leading dimension N), the point positions, velocities
and accelerations, the constraint residual ``Phi``, its analytic Jacobian
``Phi_q``, ``Phi_t`` and the acceleration right side ``gamma`` of
``Phi_q qdd = gamma``.  Solvers see only this object, never the model.

Kernel units: radians for revolute coordinates, the model length unit for
everything else; times in s.

Equations (rows), in this order: each constraint's equations in file order,
then one row per coordinate driver.  Rows are scaled to length units so that
residual tolerances are lengths:

- rod P-Q of current length L and nominal length L0:
  ``(|X_P - X_Q|^2 - L^2) / (2 L0)`` (the paper's eqs. 2, 7, 10; a driven rod
  has ``L = L0 + extension(t)``);
- the other closures by their primitive rows (:mod:`aerolink.constraints`):
  coincidence ``X_P - X_Q`` (3 rows), line ``(X_Q - X_P) . (R_i e)``, dot
  ``size (R_i a) . (R_j b)`` (a revolute closure with axis u: coincidence and
  the dots of u with the two unit vectors normal to it), coupler
  ``w (q_b - f(q_a))``;
- coordinate driver: ``w (q_k - c(t))``, with w = model size for an angle.

Point kinematics use the joint axes as spatial vectors ``s_j = (u_j, o_j x u_j)``
in global coordinates (u_j the current axis, o_j a point on it): a point X on
body b has velocity ``sum_j s_j qd_j`` applied at X over the joints j on the
path from b to the ground, and acceleration ``a0 + alpha x X + omega x v``
with the twist derivative built up joint by joint.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constraints import kind as closure_kind
from .joints import FIXED, KINDS as JOINT_KINDS, PRISMATIC, REVOLUTE, screws
from .model import Model
from .rotations import rotation_skew, skew


def _mv(A, x):
    """Batched matrix-vector product (..., 3, 3) x (..., 3)."""
    return np.einsum("...ij,...j->...i", A, x)


@dataclass(frozen=True, eq=False)
class Row:
    """One scalar equation: the constraint or driver it belongs to and its label."""

    owner: str          # constraint or driver name
    label: str          # e.g. "CD", "K.x", "K.axis_1", "roll_input"
    kind: str           # "closure", "actuator" (a driven rod), "driver"


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """Array form of a model.  Build with :func:`compile_model`.

    The kernel's "bodies" are the elementary screws of the tree joints
    (:mod:`aerolink.joints`): a model body on a joint of one screw is one of
    them; a joint of several screws adds a massless frame, without points,
    before its body for each screw but the last, named after that screw's
    coordinate (``column.slide``).

    Attributes (nb bodies and frames, n coordinates, np points, nr rods, m rows)
    ----------
    coordinates : tuple of str, (n,)  coordinate names (see Model.coordinates)
    is_angle : (n,) bool              revolute coordinate (rad inside the kernel)
    body_names : tuple of str, (nb,)  bodies and frames, parents first
    body_of : tuple of str, (nb,)     the model body each one belongs to
    virtual : (nb,) bool              a joint's intermediate frame (no mass, no points)
    body_parent : (nb,) int           parent body index, -1 for the ground
    body_joint : (nb,) int            REVOLUTE, PRISMATIC or FIXED (the screw)
    body_coord : (nb,) int            coordinate index, -1 for a fixed joint
    joint_origin, joint_axis : (nb, 3)  design-position origin and unit axis
    ancestors : (nb + 1, n) bool      coordinate j moves body b (last row: ground)
    point_names : tuple of str; point_body : (np,) int (-1 ground); point_at : (np, 3)
    rows : tuple of Row, (m,)
    """

    size: float
    coordinates: tuple
    is_angle: np.ndarray
    body_names: tuple
    body_of: tuple
    virtual: np.ndarray
    body_parent: np.ndarray
    body_joint: np.ndarray
    body_coord: np.ndarray
    joint_origin: np.ndarray
    joint_axis: np.ndarray
    joint_skew: np.ndarray      # (nb, 2, 3, 3): skew(u) and skew(u)^2, for Rodrigues' formula
    ancestors: np.ndarray
    coord_parent: np.ndarray
    point_names: tuple
    point_body: np.ndarray
    point_at: np.ndarray
    rod_names: tuple
    rod_points: np.ndarray      # (nr, 2) point indices
    rod_nominal: np.ndarray     # (nr,) nominal length L0
    rod_design: np.ndarray      # (nr,) distance at the design position
    rod_row: np.ndarray         # (nr,) row index
    sph_points: np.ndarray      # (ns, 2) point indices of every coincidence triple
    sph_row: np.ndarray         # (ns,) first of three rows
    line_points: np.ndarray     # (nl, 2) points P (on body i) and Q of every line row
    line_vector: np.ndarray     # (nl, 3) e, fixed in body i (design position)
    line_row: np.ndarray        # (nl,)
    dot_bodies: np.ndarray      # (nv, 2) bodies i and j (-1 the ground) of every dot row
    dot_vectors: np.ndarray     # (nv, 2, 3) a (in i) and b (in j) at the design position
    dot_row: np.ndarray         # (nv,)
    cpl_coords: np.ndarray      # (nc, 2) coordinates a and b of every coupler
    cpl_row: np.ndarray         # (nc,)
    cpl_weight: np.ndarray      # (nc,) row scale w
    cpl_laws: tuple             # (nc,) (Coupler, kernel units per model unit of q_a, of q_b)
    charts: tuple               # (body, index of its first Cardan turn, sequence) of spherical and free joints
    driver_names: tuple
    driver_rod: np.ndarray      # (nd,) rod index or -1
    driver_coord: np.ndarray    # (nd,) coordinate index or -1
    driver_row: np.ndarray      # (nd,) row index
    driver_weight: np.ndarray   # (nd,) row scale w (coordinate drivers)
    driver_scale: np.ndarray    # (nd,) kernel units per model unit
    driver_angle: np.ndarray    # (nd,) bool, drives a revolute coordinate (rad)
    rows: tuple

    @property
    def n(self) -> int:
        return len(self.coordinates)

    @property
    def m(self) -> int:
        return len(self.rows)

    # ---- tree kinematics -------------------------------------------------------
    def frames(self, q):
        """Body rotations and translations, and joint axes as spatial vectors.

        Parameters
        ----------
        q : (N, n) array, rad or length

        Returns
        -------
        R : (N, nb + 1, 3, 3)   body rotation; index -1 (last) is the ground
        t : (N, nb + 1, 3)      body translation: X = R x + t for design position x
        S : (N, n, 6)           joint axis (u, o x u) of each coordinate, global
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        N, nb = q.shape[0], len(self.body_names)
        R = np.empty((N, nb + 1, 3, 3))
        t = np.empty((N, nb + 1, 3))
        R[:, -1] = np.eye(3)
        t[:, -1] = 0.0
        S = np.zeros((N, self.n, 6))
        for b in range(nb):
            p = self.body_parent[b]
            Rp, tp = R[:, p], t[:, p]
            u, o, j = self.joint_axis[b], self.joint_origin[b], self.body_coord[b]
            kind = self.body_joint[b]
            if kind == REVOLUTE:
                rot = rotation_skew(*self.joint_skew[b], q[:, j])
                R[:, b] = Rp @ rot
                t[:, b] = tp + _mv(Rp, o - _mv(rot, o))
                ug = _mv(Rp, u)
                og = _mv(Rp, o) + tp
                S[:, j, :3] = ug
                S[:, j, 3:] = np.cross(og, ug)
            elif kind == PRISMATIC:
                ug = _mv(Rp, u)
                R[:, b] = Rp
                t[:, b] = tp + ug * q[:, j, None]
                S[:, j, 3:] = ug
            else:
                R[:, b] = Rp
                t[:, b] = tp
        return R, t, S

    def positions(self, q, frames=None):
        """Global point positions X : (N, np, 3) at coordinates q : (N, n)."""
        R, t, _ = self.frames(q) if frames is None else frames
        b = self.point_body
        return np.einsum("Npij,pj->Npi", R[:, b], self.point_at) + t[:, b]

    def point_jacobian(self, X, S):
        """dX/dq : (N, np, 3, n) for positions X (N, np, 3) and axes S (N, n, 6)."""
        col = np.cross(S[:, None, :, :3], X[:, :, None, :]) + S[:, None, :, 3:]   # (N, np, n, 3)
        col = col * self.ancestors[self.point_body][None, :, :, None]
        return np.swapaxes(col, -1, -2)

    def twists(self, S, qd, qdd=None):
        """Body twists and their time derivatives, referred to the global origin.

        Returns
        -------
        V : (N, nb + 1, 6)  (omega, v0): a point X of the body moves at v0 + omega x X
        A : (N, nb + 1, 6)  d/dt of (omega, v0); with qdd None, the part at qdd = 0
        """
        qd = np.atleast_2d(qd)
        sq = S * qd[..., None]
        V = np.einsum("bj,Njk->Nbk", self.ancestors, sq)
        Vp = V[:, self.coord_parent]                          # twist of each joint's parent
        c = np.concatenate([np.cross(Vp[..., :3], sq[..., :3]),
                            np.cross(Vp[..., :3], sq[..., 3:]) + np.cross(Vp[..., 3:], sq[..., :3])], -1)
        if qdd is not None:
            c = c + S * np.atleast_2d(qdd)[..., None]
        A = np.einsum("bj,Njk->Nbk", self.ancestors, c)
        return V, A

    def point_motion(self, X, V, A):
        """Point velocities and accelerations (N, np, 3) from body twists V and derivatives A."""
        Vb, Ab = V[:, self.point_body], A[:, self.point_body]
        v = Vb[..., 3:] + np.cross(Vb[..., :3], X)
        a = Ab[..., 3:] + np.cross(Ab[..., :3], X) + np.cross(Vb[..., :3], v)
        return v, a

    # ---- constraint equations --------------------------------------------------
    def residual(self, q, L, c):
        """Phi : (N, m) in length units.

        Parameters
        ----------
        q : (N, n) coordinates; L : (N or 1, nr) rod lengths;
        c : (N or 1, nd) driver values in kernel units (only coordinate drivers are read)
        """
        q = np.atleast_2d(q)
        R, t, S = fr = self.frames(q)
        X = self.positions(q, fr)
        out = np.empty((q.shape[0], self.m))
        if len(self.rod_names):
            d = X[:, self.rod_points[:, 0]] - X[:, self.rod_points[:, 1]]
            out[:, self.rod_row] = (np.einsum("Nri,Nri->Nr", d, d) - np.atleast_2d(L) ** 2) / (2 * self.rod_nominal)
        for k in range(3):
            out[:, self.sph_row + k] = X[:, self.sph_points[:, 0], k] - X[:, self.sph_points[:, 1], k]
        if len(self.line_row):
            d, e = self._line_vectors(R, X)
            out[:, self.line_row] = np.einsum("Nli,Nli->Nl", d, e)
        if len(self.dot_row):
            a, b = self._dot_vectors(R)
            out[:, self.dot_row] = self.size * np.einsum("Nvi,Nvi->Nv", a, b)
        if len(self.cpl_row):
            f, _, _ = self._coupler(q)
            out[:, self.cpl_row] = self.cpl_weight * (q[:, self.cpl_coords[:, 1]] - f)
        dc = self.driver_coord >= 0
        if dc.any():
            c = np.atleast_2d(c)
            out[:, self.driver_row[dc]] = self.driver_weight[dc] * (q[:, self.driver_coord[dc]] - c[:, dc])
        return out

    def _dot_vectors(self, R):
        """The dot rows' vectors a (body i) and b (body j), global: (N, nv, 3) each."""
        a = np.einsum("Nvij,vj->Nvi", R[:, self.dot_bodies[:, 0]], self.dot_vectors[:, 0])
        b = np.einsum("Nvij,vj->Nvi", R[:, self.dot_bodies[:, 1]], self.dot_vectors[:, 1])
        return a, b

    def _line_vectors(self, R, X):
        """The line rows' d = X_Q - X_P and e (fixed in P's body), global: (N, nl, 3) each."""
        d = X[:, self.line_points[:, 1]] - X[:, self.line_points[:, 0]]
        e = np.einsum("Nlij,lj->Nli", R[:, self.point_body[self.line_points[:, 0]]], self.line_vector)
        return d, e

    def _coupler(self, q):
        """f(q_a), f'(q_a), f''(q_a) of every coupler in kernel units: (N, nc) each."""
        q = np.atleast_2d(q)
        out = np.zeros((3, q.shape[0], len(self.cpl_row)))
        for k, (c, sa, sb) in enumerate(self.cpl_laws):
            f, f1, f2 = c.law(q[:, self.cpl_coords[k, 0]] / sa)
            out[:, :, k] = sb * f, sb / sa * f1, sb / sa ** 2 * f2
        return out

    def _jacobian_rest(self, J, q, R, w):
        """The dot, coupler and driver rows of Phi_q into J (N, m, n), from the coordinates
        q, body rotations R and the joints' angular screw parts w (N, n, 3); returns J."""
        if len(self.dot_row):
            a, b = self._dot_vectors(R)
            ai = self.ancestors[self.dot_bodies[:, 0]]                    # (nv, n)
            aj = self.ancestors[self.dot_bodies[:, 1]]
            # d(a.b)/dq_m = (w_m x a).b [m moves i] + a.(w_m x b) [m moves j] = w_m.(a x b) (ai - aj)
            J[:, self.dot_row] = self.size * np.einsum("Nmi,Nvi->Nvm", w, np.cross(a, b)) * (ai.astype(float) - aj)
        if len(self.cpl_row):
            _, f1, _ = self._coupler(q)
            for k, row in enumerate(self.cpl_row):
                J[:, row, self.cpl_coords[k, 0]] = -self.cpl_weight[k] * f1[:, k]
                J[:, row, self.cpl_coords[k, 1]] += self.cpl_weight[k]
        dc = self.driver_coord >= 0
        if dc.any():
            J[:, self.driver_row[dc], self.driver_coord[dc]] = self.driver_weight[dc]
        return J

    def jacobian(self, q):
        """Phi_q : (N, m, n), analytic."""
        q = np.atleast_2d(q)
        R, t, S = fr = self.frames(q)
        X = self.positions(q, fr)
        JX = self.point_jacobian(X, S)
        J = np.zeros((q.shape[0], self.m, self.n))
        if len(self.rod_names):
            p, r = self.rod_points[:, 0], self.rod_points[:, 1]
            d = X[:, p] - X[:, r]
            J[:, self.rod_row] = np.einsum("Nri,Nrij->Nrj", d, JX[:, p] - JX[:, r]) / self.rod_nominal[:, None]
        for k in range(3):
            J[:, self.sph_row + k] = JX[:, self.sph_points[:, 0], k] - JX[:, self.sph_points[:, 1], k]
        w = S[..., :3]                                                # (N, n, 3)
        if len(self.line_row):
            d, e = self._line_vectors(R, X)
            p, r = self.line_points[:, 0], self.line_points[:, 1]
            # d(d.e)/dq_m = e.(dX_Q - dX_P)/dq_m + d.(w_m x e) [m moves P's body]
            J[:, self.line_row] = (np.einsum("Nli,Nlij->Nlj", e, JX[:, r] - JX[:, p])
                                   + np.einsum("Nmi,Nli->Nlm", w, np.cross(e, d)) * self.ancestors[self.point_body[p]])
        return self._jacobian_rest(J, q, R, w)

    def jacobian_at(self, q, R, X, S):
        """Phi_q : (N, m, n) at configurations given whole: coordinates q (N, n), body
        rotations R (N, nb + 1, 3, 3), point positions X (N, np, 3) and joint axes S
        (N, n, 6) (as `frames` and `positions` give them), rather than recomputed from q
        and the design geometry, so that each row may be a linkage of its own points
        and axes (the variants of a design study).  The closures' vectors (lines, dots)
        and the couplers are the design's; a rod row is scaled by the design nominal
        length, as in `residual`.  Equals `jacobian` on the design geometry to rounding.
        """
        q = np.atleast_2d(q)
        J = np.zeros((q.shape[0], self.m, self.n))
        w, v = S[..., :3], S[..., 3:]                                  # (N, n, 3) each
        if len(self.rod_names):
            # d.(dX_P/dq_j) = d.(w_j x X_P + v_j) = w_j.(X_P x d) + v_j.d over the joints moving P,
            # and X_P x d = X_Q x d = X_Q x X_P: the rod's line (d, X_Q x X_P) on each joint's screw
            p, r = self.rod_points[:, 0], self.rod_points[:, 1]
            d = X[:, p] - X[:, r]
            line = np.cross(X[:, r], X[:, p]) @ np.swapaxes(w, 1, 2) + d @ np.swapaxes(v, 1, 2)    # (N, nr, n)
            anc = self.ancestors[self.point_body].astype(float)
            J[:, self.rod_row] = line * ((anc[p] - anc[r]) / self.rod_nominal[:, None])
        pts = np.concatenate([self.sph_points.ravel(), self.line_points.ravel()]).astype(int)
        JX = {}
        if len(pts):                     # dX/dq (N, 3, n) of the few points of coincidences and lines
            col = (np.cross(w[:, None], X[:, pts, None]) + v[:, None]) * self.ancestors[self.point_body[pts]][None, :, :, None]
            JX = dict(zip(pts.tolist(), np.swapaxes(col, -1, -2).transpose(1, 0, 2, 3)))
        for (p, r), row in zip(self.sph_points, self.sph_row):
            J[:, row:row + 3] = JX[p] - JX[r]
        if len(self.line_row):
            d, e = self._line_vectors(R, X)
            for k, ((p, r), row) in enumerate(zip(self.line_points, self.line_row)):
                # d(d.e)/dq_m = e.(dX_Q - dX_P)/dq_m + d.(w_m x e) [m moves P's body]
                J[:, row] = (np.einsum("Ni,Nij->Nj", e[:, k], JX[r] - JX[p])
                             + np.einsum("Nmi,Ni->Nm", w, np.cross(e[:, k], d[:, k])) * self.ancestors[self.point_body[p]])
        return self._jacobian_rest(J, q, R, w)

    def phi_t(self, L, Ld, cd):
        """dPhi/dt : (N, m) for rod lengths L, their rates Ld (N, nr), driver rates cd (N, nd)."""
        L, Ld = np.atleast_2d(L), np.atleast_2d(Ld)
        N = max(L.shape[0], Ld.shape[0], np.atleast_2d(cd).shape[0])
        out = np.zeros((N, self.m))
        if len(self.rod_names):
            out[:, self.rod_row] = -L * Ld / self.rod_nominal
        dc = self.driver_coord >= 0
        if dc.any():
            out[:, self.driver_row[dc]] = -self.driver_weight[dc] * np.atleast_2d(cd)[:, dc]
        return out

    def gamma(self, q, qd, L, Ld, Ldd, cdd):
        """Acceleration right side gamma : (N, m) of ``Phi_q qdd = gamma``.

        gamma = -(Phi_q qd)_q qd - 2 Phi_qt qd - Phi_tt, evaluated analytically as
        minus the constraint's second time derivative at qdd = 0.
        """
        q, qd = np.atleast_2d(q), np.atleast_2d(qd)
        R, t, S = fr = self.frames(q)
        X = self.positions(q, fr)
        V, A0 = self.twists(S, qd)
        v, a0 = self.point_motion(X, V, A0)
        out = np.zeros((q.shape[0], self.m))
        if len(self.rod_names):
            p, r = self.rod_points[:, 0], self.rod_points[:, 1]
            d, dv, da = X[:, p] - X[:, r], v[:, p] - v[:, r], a0[:, p] - a0[:, r]
            L, Ld, Ldd = np.atleast_2d(L), np.atleast_2d(Ld), np.atleast_2d(Ldd)
            out[:, self.rod_row] = (-(np.einsum("Nri,Nri->Nr", dv, dv) + np.einsum("Nri,Nri->Nr", d, da))
                                    + Ld ** 2 + L * Ldd) / self.rod_nominal
        for k in range(3):
            out[:, self.sph_row + k] = -(a0[:, self.sph_points[:, 0], k] - a0[:, self.sph_points[:, 1], k])
        def turning(bodies, x):
            """dx/dt and d2x/dt2 (at qdd = 0) of vectors x fixed in bodies."""
            w, al = V[:, bodies, :3], A0[:, bodies, :3]
            xd = np.cross(w, x)
            return xd, np.cross(al, x) + np.cross(w, xd)

        if len(self.line_row):
            d, e = self._line_vectors(R, X)
            p, r = self.line_points[:, 0], self.line_points[:, 1]
            ed, edd = turning(self.point_body[p], e)
            dd, ddd = v[:, r] - v[:, p], a0[:, r] - a0[:, p]
            out[:, self.line_row] = -(np.einsum("Nli,Nli->Nl", ddd, e) + 2 * np.einsum("Nli,Nli->Nl", dd, ed)
                                      + np.einsum("Nli,Nli->Nl", d, edd))
        if len(self.dot_row):
            a, b = self._dot_vectors(R)
            ad, add = turning(self.dot_bodies[:, 0], a)
            bd, bdd = turning(self.dot_bodies[:, 1], b)
            out[:, self.dot_row] = -self.size * (np.einsum("Nvi,Nvi->Nv", add, b) + 2 * np.einsum("Nvi,Nvi->Nv", ad, bd)
                                                 + np.einsum("Nvi,Nvi->Nv", a, bdd))
        if len(self.cpl_row):
            _, _, f2 = self._coupler(q)
            out[:, self.cpl_row] = self.cpl_weight * f2 * qd[:, self.cpl_coords[:, 0]] ** 2
        dc = self.driver_coord >= 0
        if dc.any():
            out[:, self.driver_row[dc]] = self.driver_weight[dc] * np.atleast_2d(cdd)[:, dc]
        return out

    def closure_miss(self, q, L, c):
        """How far each row misses, in length units, (N, m): as `residual`, but
        ``|X_P - X_Q| - L`` for a rod rather than the scaled squared form."""
        q = np.atleast_2d(q)
        X = self.positions(q)
        out = self.residual(q, L, c)
        if len(self.rod_names):
            d = X[:, self.rod_points[:, 0]] - X[:, self.rod_points[:, 1]]
            out[:, self.rod_row] = np.linalg.norm(d, axis=-1) - np.atleast_2d(L)
        return out

    def structure(self):
        """Boolean sparsity (m, n) of Phi_q: which coordinates each row can depend on.

        A closure row depends on the coordinates that move one of its two bodies
        but not both: a joint shared by both paths moves both points together and
        leaves every closure equation unchanged.
        """
        out = np.zeros((self.m, self.n), dtype=bool)

        def pair(points, rows, width):
            for (p, r), row in zip(points, rows):
                dep = self.ancestors[self.point_body[p]] ^ self.ancestors[self.point_body[r]]
                out[row:row + width] = dep

        pair(self.rod_points, self.rod_row, 1)
        pair(self.sph_points, self.sph_row, 3)
        pair(self.line_points, self.line_row, 1)
        for (i, j), row in zip(self.dot_bodies, self.dot_row):
            out[row] = self.ancestors[i] ^ self.ancestors[j]
        for (a, b), row in zip(self.cpl_coords, self.cpl_row):
            out[row, [a, b]] = True
        dc = self.driver_coord >= 0
        out[self.driver_row[dc], self.driver_coord[dc]] = True
        return out


def compile_model(model: Model) -> CompiledModel:
    """Compile a validated model into its array form (done once per model)."""
    names, owner, parent, joint, origin, axis, coords = [], [], [], [], [], [], []
    index = {model.ground: -1}
    for b in model.body_order():
        chain = screws(model.bodies[b].joint, b)
        up = index[model.bodies[b].joint.parent]
        for k, sc in enumerate(chain):
            if sc.code not in (REVOLUTE, PRISMATIC, FIXED):
                raise ValueError(f"joint of {b}: unknown screw code {sc.code}")
            names.append(b if k == len(chain) - 1 else sc.coordinate)
            owner.append(b)
            parent.append(up)
            joint.append(sc.code)
            origin.append(sc.origin)
            axis.append(sc.axis)
            coords.append(sc.coordinate)
            up = len(names) - 1
        index[b] = up
    order = tuple(names)
    coords_t = tuple(c for c in coords if c is not None)
    if coords_t != model.coordinates():
        raise ValueError("the joints' screws do not carry their coordinates in order")
    cindex = {c: j for j, c in enumerate(coords_t)}
    nb, n = len(order), len(coords_t)
    parent = np.array(parent, dtype=int)
    joint = np.array(joint, dtype=int)
    bcoord = np.array([-1 if c is None else cindex[c] for c in coords], dtype=int)
    origin = np.array(origin, dtype=float).reshape(-1, 3)
    axis = np.array(axis, dtype=float).reshape(-1, 3)
    coords = coords_t
    anc = np.zeros((nb + 1, n), dtype=bool)
    for i in range(nb):
        k = i
        while k >= 0:
            if bcoord[k] >= 0:
                anc[i, bcoord[k]] = True
            k = parent[k]
    coord_parent = np.array([parent[int(np.flatnonzero(bcoord == j)[0])] for j in range(n)], dtype=int)

    pnames = tuple(model.points)
    pindex = {p: i for i, p in enumerate(pnames)}
    pbody = np.array([index[model.points[p].body] for p in pnames], dtype=int)
    pat = np.array([model.points[p].at for p in pnames], dtype=float).reshape(-1, 3)

    rows: list[Row] = []
    driven = {d.constraint: name for name, d in model.drivers.items() if d.constraint is not None}
    rods, sph, lines, dots, cpls = [], [], [], [], []
    size = model.size()
    for name, c in model.constraints.items():
        prim = closure_kind(c).rows(c)
        if prim.coupler:
            a, b = (model.coordinates().index(x) for x in c.between)
            sa, sb = (model.angle_scale() if model.coordinate_is_angle(x) else 1.0 for x in c.between)
            cpls.append(((a, b), len(rows), size if model.coordinate_is_angle(c.between[1]) else 1.0, (c, sa, sb)))
            rows.append(Row(name, name, "closure"))
            continue
        pair = (pindex[c.between[0]], pindex[c.between[1]])
        if prim.rod:
            rods.append((name, pair, model.rod_length(name), model.design_distance(*c.between), len(rows)))
            rows.append(Row(name, name, "actuator" if name in driven else "closure"))
        if prim.coincide:
            sph.append((pair, len(rows)))
            rows += [Row(name, f"{name}.{x}", "closure") for x in "xyz"]
        labels = iter(prim.labels)
        for e in prim.line:
            lines.append((pair, e, len(rows)))
            rows.append(Row(name, f"{name}.{next(labels)}", "closure"))
        for va, vb in prim.dot:
            dots.append(((pbody[pair[0]], pbody[pair[1]]), (va, vb), len(rows)))
            rows.append(Row(name, f"{name}.{next(labels)}", "closure"))
    rod_index = {r[0]: i for i, r in enumerate(rods)}

    dnames = tuple(model.drivers)
    d_rod, d_coord, d_row, d_w, d_scale = [], [], [], [], []
    for name in dnames:
        d = model.drivers[name]
        d_scale.append(model.driver_scale(name))
        if d.constraint is not None:
            d_rod.append(rod_index[d.constraint])
            d_coord.append(-1)
            d_row.append(rods[rod_index[d.constraint]][4])
            d_w.append(1.0)
        else:
            d_rod.append(-1)
            d_coord.append(cindex[d.coordinate])
            d_row.append(len(rows))
            d_w.append(size if model.coordinate_is_angle(d.coordinate) else 1.0)
            rows.append(Row(name, name, "driver"))

    ia = lambda x: np.array(x, dtype=int)
    return CompiledModel(
        size=size, coordinates=coords,
        is_angle=np.array([model.coordinate_is_angle(b) for b in coords], dtype=bool),
        body_names=order, body_of=tuple(owner), virtual=np.array([a != b for a, b in zip(order, owner)], dtype=bool),
        body_parent=parent, body_joint=joint, body_coord=bcoord,
        joint_origin=origin, joint_axis=axis,
        joint_skew=np.array([[skew(u), skew(u) @ skew(u)] for u in axis]).reshape(-1, 2, 3, 3), ancestors=anc, coord_parent=coord_parent,
        point_names=pnames, point_body=pbody, point_at=pat,
        rod_names=tuple(r[0] for r in rods), rod_points=ia([r[1] for r in rods]).reshape(-1, 2),
        rod_nominal=np.array([r[2] for r in rods], dtype=float), rod_design=np.array([r[3] for r in rods], dtype=float),
        rod_row=ia([r[4] for r in rods]),
        sph_points=ia([s[0] for s in sph]).reshape(-1, 2), sph_row=ia([s[1] for s in sph]),
        line_points=ia([x[0] for x in lines]).reshape(-1, 2),
        line_vector=np.array([x[1] for x in lines], dtype=float).reshape(-1, 3), line_row=ia([x[2] for x in lines]),
        dot_bodies=ia([x[0] for x in dots]).reshape(-1, 2),
        dot_vectors=np.array([x[1] for x in dots], dtype=float).reshape(-1, 2, 3), dot_row=ia([x[2] for x in dots]),
        cpl_coords=ia([x[0] for x in cpls]).reshape(-1, 2), cpl_row=ia([x[1] for x in cpls]),
        cpl_weight=np.array([x[2] for x in cpls], dtype=float), cpl_laws=tuple(x[3] for x in cpls),
        charts=tuple((b, cindex[JOINT_KINDS[model.bodies[b].joint.type].coordinates(b)[JOINT_KINDS[
            model.bodies[b].joint.type].turns]], model.bodies[b].joint.sequence)
            for b in model.body_order() if JOINT_KINDS[model.bodies[b].joint.type].turns >= 0),
        driver_names=dnames, driver_rod=ia(d_rod), driver_coord=ia(d_coord), driver_row=ia(d_row),
        driver_weight=np.array(d_w, dtype=float), driver_scale=np.array(d_scale, dtype=float),
        driver_angle=np.array([model.driver_is_angle(d) for d in dnames], dtype=bool),
        rows=tuple(rows),
    )
