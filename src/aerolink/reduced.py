"""The reduced equations of motion compiled with numba (Kane's equations).

Where the closed-form kernel solves a linkage, it also gives, for
the independent coordinates z (the released drivers), every body's pose and
twist for a unit rate of each z_k (the partial velocities and angular
velocities) and its accelerations at zdd = 0.  For each body with mass, at
its centre of mass c (velocity v_c, acceleration a_c0 at zdd = 0) with its
angular velocity w, angular acceleration al_0 and inertia I = R I_0 R^T:

    Mr_kl = sum_b m v_c,k . v_c,l + w_k . I w_l
    Fr_k  = sum (applied forces . partial velocities)
            - sum_b m v_c,k . a_c0 + w_k . (I al_0 + w x I w)

which are the equations ``B^T M B zdd = B^T (Q - h - M b)`` of
:class:`aerolink.dynamics.Dynamics`, evaluated in one compiled call of a few
microseconds instead of a few milliseconds.  The applied forces are the same
set: gravity, springs, torsion springs (with free play), bushings, hinge
moments, loads (with their per-input parts) and driver force laws.  Everything is in
kernel units (rad, model length) and the model's force unit, as in
:mod:`aerolink.dynamics`.
"""
from __future__ import annotations

import functools

import numpy as np

from . import _layout as layout
from .elements import KINDS as ELEMENT_KINDS
from .errors import SolveError
from .statics import surface_signs

SINGULAR = layout.SINGULAR
"""The status of a derivative whose system is singular (aerolink._layout.SINGULAR)."""


@functools.cache
def _compiled():
    from ._compile import watch
    from ._kernels import derivative, derivative_size, equations

    watch()

    return equations, derivative, derivative_size


class Compiled:
    """The reduced equations of a :class:`aerolink.dynamics.Dynamics` in one compiled
    call; built by :meth:`build`, which returns None where the closed-form kernel
    does not solve the linkage (the Dynamics then uses its general route).

    After ``status = self(z, zd, fext)`` (status -1, or the op index of a dead
    centre) or :meth:`derivative`: ``Mr`` (k, k), ``Fr`` (k,), ``kinetic``, ``potential``,
    ``damping_power``, ``applied_power``, ``q`` (n,), ``b`` (n,, qdd at zdd = 0; with
    drivers moved by position, at their accelerations)
    and ``B`` (n, k), and after :meth:`derivative` ``efforts`` (k,: each driver's effort,
    what it applies where released, what its motion takes where driven by position), all
    views of one buffer, valid until the next call.  ``work`` and
    ``flags`` are the kernels' workspace (they allocate nothing).
    """

    @classmethod
    def build(cls, dyn) -> "Compiled | None":
        if dyn.kin.program is None or any("compiled" not in ELEMENT_KINDS[el.type].routes
                                          for el in dyn.model.elements.values()):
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
        fb, masses, I0, com0 = [], [], [], []
        for b in framed:
            m, c, I = mass_of.get(b, (0.0, cm.joint_origin[b], np.zeros((3, 3))))
            fb.append(b)
            masses.append(m)
            I0.append(I)
            com0.append(c)
        self.kernel_args = (prog.ops, geo.sign, cm.body_parent, cm.body_joint, geo.origin, geo.axis, geo.skew,
                            cm.point_body, geo.point_at, geo.length, cm.driver_rod)
        ints = {layout.FRAMES: [[b] for b in fb]}
        floats = {layout.GLOBALS: [[dyn.unit, *dyn.gravity]], layout.MASSES: [[m] for m in masses],
                  layout.INERTIAS: [np.ravel(I) for I in I0], layout.COMS: com0, layout.DRIVER_SCALES: [[s] for s in cm.driver_scale],
                  layout.DRIVEN: [[0.0, 0.0] for _ in cm.driver_names]}
        for el in model.elements.values():          # each element kind packs its own parameters
            si, row_i, sf, row_f = ELEMENT_KINDS[el.type].kernel(model, cm, el)
            ints.setdefault(si, []).append(row_i)
            floats.setdefault(sf, []).append(row_f)
        ks = model.angle_scale()
        tables = []
        for name, sg in surface_signs(kin).items():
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
            ints.setdefault(layout.SURFACES_I, []).append([cm.body_coord[b], frame[b], frame[pb] if pb >= 0 else -1, kind])
            floats.setdefault(layout.SURFACES_F, []).append([sg, a, bc, 1.0 / ks])
            floats.setdefault(layout.SURFACE_AXES, []).append(cm.joint_axis[b])
        mt = max([len(x) for x, _ in tables], default=0)
        ints[layout.TABLE_LENGTHS] = [[len(x)] for x, _ in tables]
        floats[layout.TABLE_X] = [list(x) + [0.0] * (mt - len(x)) for x, _ in tables]
        floats[layout.TABLE_Y] = [list(y) + [0.0] * (mt - len(y)) for _, y in tables]
        drivers = list(cm.driver_names)
        for ld in model.loads.values():
            if ld.body not in body:                 # on the ground: no work
                continue
            per = ld.per_input
            v = lambda x: list(x) if x is not None else [0.0, 0.0, 0.0]   # noqa: E731
            ints.setdefault(layout.LOADS_I, []).append([point[ld.point] if ld.point is not None else -1,
                                                   frame[body[ld.body]], drivers.index(per.driver) if per else -1])
            floats.setdefault(layout.LOADS_F, []).append(v(ld.force) + v(ld.torque) + (
                v(per.force) + v(per.torque) if per is not None else [0.0] * 6))
        ints[layout.SIZES] = [[k, n, npt, mt]]
        self.DI, self.IO, self.DF, self.FO = layout.pack(ints, floats, mt)
        self.k, self.n = k, n
        self.out = np.zeros(k * k + k + 4 + 2 * n + k * n + k + 2)
        o = k * k + k
        self.Mr = self.out[:k * k].reshape(k, k)
        self.Fr = self.out[k * k:o]
        self.q = self.out[o + 4:o + 4 + n]
        self.b = self.out[o + 4 + n:o + 4 + 2 * n]
        self.B = self.out[o + 4 + 2 * n:o + 4 + 2 * n + k * n].reshape(k, n).T
        self.efforts = self.out[o + 4 + 2 * n + k * n:o + 4 + 2 * n + k * n + k]
        self._fn, self._derivative, size = _compiled()
        ops, parent, L0 = self.kernel_args[0], self.kernel_args[2], self.kernel_args[9]
        self._size = functools.partial(size, k, n, npt, parent.shape[0], ops.shape[0], L0.shape[1], len(fb))
        self.work = np.zeros(self._size(k))
        self.flags = np.zeros(k + 1, dtype=bool)
        driven = set(int(r) for r in cm.driver_rod if r >= 0)
        self.rods = tuple(name for r, name in enumerate(cm.rod_names) if r not in driven)
        """The rods whose axial force :meth:`rod_forces` gives (a driven rod's is its driver's effort)."""
        self._rod_index = np.array([r for r in range(len(cm.rod_names)) if r not in driven], dtype=np.int64)

    @property
    def energies(self):
        """(kinetic, potential, damping power, applied power) of the last call."""
        o = self.k * self.k + self.k
        return tuple(float(x) for x in self.out[o:o + 4])

    def __call__(self, z, zd, fext) -> int:
        return self._fn(*self.kernel_args, self.DI, self.IO, self.DF, self.FO, z, zd, fext, self.out, self.work,
                        self.flags)

    def derivative(self, y, fext, held: int = -1) -> np.ndarray:
        """dy/dt of the state y = [z, zd, dissipated, applied]; afterwards ``status``
        (-1, or the op index of a dead centre), ``multiplier`` (with a held coordinate)
        and the views above are those of y.  SolveError where the reduced mass matrix (with
        the held coordinate's row) is singular."""
        yd = self._derivative(*self.kernel_args, self.DI, self.IO, self.DF, self.FO, y, fext, held, self.out,
                              self.work, self.flags).copy()
        if self.status == SINGULAR:
            raise SolveError("the reduced mass matrix is singular: a released coordinate moves no mass")
        return yd

    @functools.cached_property
    def rod_buffers(self) -> tuple:
        """(kernel_args, out, work, flags) of a derivative that also gives the axial force of
        each rod of :attr:`rods` (in out after the efforts; see aerolink._kernels.derivative),
        apart from the buffers of the equations above."""
        k, nx = self.k, len(self.rods)
        args = self.kernel_args[:-1] + (np.concatenate([self.kernel_args[-1], self._rod_index]),)
        return (args, np.zeros(self.out.shape[0] + nx), np.zeros(self._size(k + nx)),
                np.zeros(k + nx + 1, dtype=bool))

    def rod_forces(self, y, fext, held: int = -1, DF=None, q=None) -> np.ndarray:
        """The axial force (tension positive, the model's force unit) of each rod of
        :attr:`rods` at the state y, with the efforts fext and the stop holding `held` as in
        :meth:`derivative` (DF: packed floats other than the model's, e.g. with position inputs'
        accelerations); the kinematics continues from q (n,: the configuration at y or near it;
        default the last call's q, which it leaves as it was)."""
        args, out, work, flags = self.rod_buffers
        k, n = self.k, self.n
        qo = k * k + k + 4
        out[qo:qo + n] = self.out[qo:qo + n] if q is None else q
        self._derivative(*args, self.DI, self.IO, self.DF if DF is None else DF, self.FO,
                         np.asarray(y, dtype=float), np.asarray(fext, dtype=float), held, out, work, flags)
        if out[-1] == SINGULAR:
            raise SolveError("the reduced mass matrix is singular: a released coordinate moves no mass")
        if out[-1] != -1:
            raise SolveError("the rods' forces are not found at a dead centre of the linkage")
        eo = qo + 2 * n + k * n + k
        return out[eo:eo + len(self.rods)].copy()

    @property
    def status(self) -> int:
        return int(self.out[-1])

    @property
    def multiplier(self) -> float:
        return float(self.out[-2])
