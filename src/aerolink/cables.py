"""Control cables routed over pulleys: exact 3-D geometry, tension, capstan friction.

A route runs from a start element to an end element over pulleys 1..m.  Its ends
are points (``start`` P, ``end`` Q) or pulleys that carry the anchor (a quadrant
or sector: the cable is fixed at angle phi on the pulley's circle and wraps from
there).  A pulley is a circle: centre c, unit axis a, radius r, and a wrap sense
s = +1 or -1, the sign of the cable's rotation about a as it runs along the
route from start to end (:func:`infer_senses` picks it at a design position).

Geometry.  Each span leaves one element tangentially and meets the next one
tangentially: a contact point T lies on the circle (|T - c| = r,
(T - c) . a = 0) and the span direction d is perpendicular to the radius,
d . (T - c) = 0 (the cable leaves the groove where it stops pressing on it).
With u = (T - c) / r and the circle's tangent t = a x u, the wrap sense asks
s d . t > 0.

- Point X to a pulley: (T - X) . (T - c) = 0 reads (X - c) . u = r, which only
  sees X's projection on the pulley's plane: a closed form in 3-D, the two
  tangents from the projected point, picked by the wrap sense.
- Pulley j to pulley k: the two conditions (T_k - T_j) . u_j = 0 and
  (T_k - T_j) . u_k = 0 in the two circle angles, solved by a Newton iteration
  with the analytic 2 x 2 Jacobian (:func:`pulley_span_residual`), started from
  a few alternating point-tangent closed forms.

Length L = sum of span lengths + sum of r * wrap, the wrap being the arc from the
entry to the exit contact point in the wrap sense, in [0, 2 pi).  A wrap near
2 pi after a small one means the cable has lifted off that pulley (the geometry
no longer touches it); the route does not detect that.

Derivative dL/dx.  With the contact angles delta held, moving P, Q or a centre c
moves the span ends rigidly: dL/dP = -d_first, dL/dQ = d_last,
dL/dc = d_in - d_out.  Out of a pulley's plane, L is not stationary in the
contact angles (dL/d delta = r (d . t - s) at an entry, which vanishes only for
an in-plane span), so the contact points' motion adds lambda . d delta / dx,
found from the tangency conditions by the implicit function theorem, span by
span (each span's conditions involve only its own two contact angles).  The
same holds for a small rotation of a pulley's frame about its centre
(``dl_drotation``: pulleys and quadrants on turning bodies) and for an anchor's
angle (``dl_danchor``).  A tension N acts on each of these coordinates with
the generalised force -N dL/dx (its virtual work is -N dL).

Tension.  N = pretension + ea (L - L_rig) / L_rig + ea (alpha_s - alpha_c)
(theta - theta0), tension-only (:func:`cable_tension`); capstan friction over a
pulley, T_tight / T_slack = exp(mu wrap) (:func:`span_tensions`).

In a model (the second half of this module): ``pulleys`` and ``cable`` elements are
placed once at the design position when the model is validated (:func:`check_cables`:
a route end on its pulley's circle is anchored there, the wrap senses inferred, the rig
length taken); a closed circuit is a coupler with ``cables`` whose ratio the quadrants
give (:func:`_circuit`).  The analyses read :func:`route_geometry` (the route at
configurations, pulleys turned with their bodies), :func:`wrenches` and :func:`energy`
(the element's law in :mod:`aerolink.elements`) and :func:`cable_loads` (the tensions of
``aerolink loads``, a circuit's load shared between its runs).

Units: lengths in the model's length unit, angles in rad, forces in the model's
force unit (``ea`` and tensions alike), temperatures in any unit consistent with
the expansion coefficients (per degree).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ModelError, SolveError
from .joints import kind as joint_kind

__all__ = [
    "Route",
    "RouteGeometry",
    "Tension",
    "cable_tension",
    "capstan_ratio",
    "infer_senses",
    "pulley_span_residual",
    "solve_route",
    "span_tensions",
]

TWO_PI = 2.0 * np.pi


# ---- small vector helpers (leading batch dimension N) -----------------------------------


def _dot(x, y):
    return np.einsum("...i,...i->...", x, y)


def _unit(x):
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _vectors(value, shape, location, allow_none=False):
    """`value` as a float array broadcast to (N,) + shape, or None."""
    if value is None:
        if allow_none:
            return None
        raise ModelError(location, "is required")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(location, f"must be an array of shape {shape} or (N,) + {shape}") from None
    if arr.shape == shape:
        arr = arr[None]
    if arr.ndim != len(shape) + 1 or arr.shape[1:] != shape:
        raise ModelError(location, f"must be an array of shape {shape} or (N,) + {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(location, "must be finite")
    return arr


def _frame(axis, ref, location):
    """Unit axes a and in-plane reference e1 (angle 0), e2 = a x e1, each (N, m, 3)."""
    norm = np.linalg.norm(axis, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ModelError(f"{location}.axis", "must be non-zero 3-vectors")
    a = axis / norm
    if ref is None:
        # the coordinate axis least aligned with a, made perpendicular to it
        k = np.argmin(np.abs(a), axis=-1)
        ref = np.zeros_like(a)
        np.put_along_axis(ref, k[..., None], 1.0, axis=-1)
    e1 = ref - _dot(ref, a)[..., None] * a
    n1 = np.linalg.norm(e1, axis=-1, keepdims=True)
    if np.any(n1 < 1e-9):
        raise ModelError(f"{location}.ref", "must not be parallel to the pulley's axis")
    e1 = e1 / n1
    return a, e1, np.cross(a, e1)


def _signed_angle(u1, u2, a):
    """Angle (rad) from u1 to u2 about a, in (-pi, pi]."""
    return np.arctan2(_dot(a, np.cross(u1, u2)), _dot(u1, u2))


# ---- the route -------------------------------------------------------------------------


@dataclass(frozen=True)
class Route:
    """A cable's route: the pulleys it runs over and how its ends are held.

    Parameters
    ----------
    radius : tuple of float
        Radius of each pulley 1..m, in route order, model length unit (> 0).
    sense : tuple of int
        Wrap sense of each pulley: +1 if the cable, running from start to end,
        turns about the pulley's axis in the positive sense, -1 otherwise.
    start_anchor, end_anchor : float, optional
        If given, the route starts (ends) on its first (last) pulley, anchored at
        this angle (rad) on the circle, measured about the axis from the pulley's
        reference direction ``ref``; the route then has no start (end) point.
    location : str
        Dotted name of the cable, used in error messages.
    """

    radius: tuple = ()
    sense: tuple = ()
    start_anchor: float | None = None
    end_anchor: float | None = None
    location: str = "cable"

    def __post_init__(self):
        radius = tuple(float(r) for r in self.radius)
        sense = tuple(self.sense)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "sense", sense)
        if len(sense) != len(radius):
            raise ModelError(f"{self.location}.sense", f"needs one entry per pulley ({len(radius)}), got {len(sense)}")
        for j, r in enumerate(radius):
            if not (np.isfinite(r) and r > 0.0):
                raise ModelError(f"{self.location}.route.{j + 1}.radius", f"must be a positive length, got {r}")
        for j, s in enumerate(sense):
            if s not in (1, -1):
                raise ModelError(f"{self.location}.route.{j + 1}.sense", f"must be +1 or -1, got {s!r}")
        for name in ("start_anchor", "end_anchor"):
            phi = getattr(self, name)
            if phi is not None:
                if not np.isfinite(float(phi)):
                    raise ModelError(f"{self.location}.{name}", "must be a finite angle")
                object.__setattr__(self, name, float(phi))
        needed = (self.start_anchor is not None) + (self.end_anchor is not None)
        if len(radius) < needed or (needed == 2 and len(radius) < 2):
            raise ModelError(f"{self.location}.route",
                             "an anchored end needs its own pulley (both ends anchored: two pulleys at least)")

    @property
    def n_pulleys(self) -> int:
        return len(self.radius)

    @property
    def n_spans(self) -> int:
        """Number of free (straight) spans, segments 1..n_spans."""
        return self.n_pulleys + 1 - (self.start_anchor is not None) - (self.end_anchor is not None)

    @property
    def interior(self) -> tuple:
        """Indices (from 0) of the pulleys between two free spans, in route order:
        the ones over which the cable slides (capstan friction)."""
        first = 1 if self.start_anchor is not None else 0
        last = self.n_pulleys - (1 if self.end_anchor is not None else 0)
        return tuple(range(first, last))


@dataclass(frozen=True)
class RouteGeometry:
    """The solved geometry of a route at N configurations.

    Attributes
    ----------
    segments : (N, n_spans, 2, 3) array, model length
        Start and end point of each free span, in route order.
    direction : (N, n_spans, 3) array
        Unit direction of each span, from its start to its end.
    span_length : (N, n_spans) array, model length
    contact_in, contact_out : (N, m, 3) array, model length
        Entry and exit point of the cable on each pulley (for an anchored end
        pulley, its anchor point stands for the missing one).
    wrap : (N, m) array, rad
        Arc from entry to exit on each pulley, in its wrap sense, in [0, 2 pi).
    length : (N,) array, model length
        Spans plus sum of r * wrap.
    fairlead : (N, n_spans, 2) array, rad
        Misalignment asin(|d . a|) of each span against the plane of the pulley
        at its start (column 0) and at its end (column 1); NaN where that end is
        a point.
    dl_dstart, dl_dend : (N, 3) array or None
        dL/dP and dL/dQ (None for an anchored end).
    dl_dcenter : (N, m, 3) array
        dL/dc of each pulley centre (axis and reference held).
    dl_danchor : (N, 2) array, model length per rad
        dL/dphi of the start and end anchor angle (0 where the end is a point).
    dl_drotation : (N, m, 3) array, model length per rad
        dL/d omega: the length's rate under a small rotation omega of pulley j's
        frame (axis, reference and anchor together) about its centre.  A pulley
        on a body turning by omega (centre moving by dc) changes L by
        dl_dcenter . dc + dl_drotation . omega.  About its own axis it is 0 for a
        free pulley and dl_danchor for an anchored one.
    iterations : int
        Largest number of Newton steps any pulley-to-pulley span took.
    """

    route: Route
    segments: np.ndarray
    direction: np.ndarray
    span_length: np.ndarray
    contact_in: np.ndarray
    contact_out: np.ndarray
    wrap: np.ndarray
    length: np.ndarray
    fairlead: np.ndarray
    dl_dstart: np.ndarray | None
    dl_dend: np.ndarray | None
    dl_dcenter: np.ndarray
    dl_danchor: np.ndarray
    dl_drotation: np.ndarray
    iterations: int

    def interior_wrap(self) -> np.ndarray:
        """(N, len(route.interior)) wraps of the pulleys the cable slides over, rad,
        the input of :func:`span_tensions`."""
        return self.wrap[:, list(self.route.interior)]

    def to_pandas(self):
        """One row per configuration: ``length``, ``span:<k>`` (k from 1),
        ``wrap:<j>`` and ``fairlead:<k>`` (the larger of the span's two
        misalignments, rad), pulleys j from 1."""
        import pandas as pd

        data = {"length": self.length}
        for k in range(self.span_length.shape[1]):
            data[f"span:{k + 1}"] = self.span_length[:, k]
        for j in range(self.wrap.shape[1]):
            data[f"wrap:{j + 1}"] = self.wrap[:, j]
        worst = np.fmax(self.fairlead[..., 0], self.fairlead[..., 1])
        for k in range(worst.shape[1]):
            data[f"fairlead:{k + 1}"] = worst[:, k]
        return pd.DataFrame(data)


# ---- tangents ---------------------------------------------------------------------------


def _point_tangent(X, c, a, r, sigma, where):
    """Unit radius u (N, 3) to the contact point of the line through X tangent to the
    circle (c, a, r), the one with sigma (T - X) . (a x u) > 0."""
    v = X - c
    p = v - _dot(v, a)[:, None] * a
    rho = np.linalg.norm(p, axis=-1)
    bad = rho <= r * (1.0 + 1e-12)
    if np.any(bad):
        raise SolveError(f"{where}: the point lies inside the pulley's circle seen along its axis "
                         f"(configuration {int(np.argmax(bad))}): no tangent", constraint=where)
    ph = p / rho[:, None]
    cb = r / rho
    sb = np.sqrt(1.0 - cb * cb)
    return cb[:, None] * ph + (sigma * sb)[:, None] * np.cross(a, ph)


def pulley_span_residual(cj, aj, rj, uj, ck, ak, rk, uk):
    """Tangency residual of the span from pulley j to pulley k, and its Jacobian.

    Parameters
    ----------
    cj, ck : (N, 3) array, model length
        Pulley centres.
    aj, ak : (N, 3) array
        Unit axes.
    rj, rk : float, model length
        Radii.
    uj, uk : (N, 3) array
        Unit radii to the contact points T = c + r u (perpendicular to the axes).

    Returns
    -------
    F : (N, 2) array, model length
        F = (D . uj, D . uk) with D = T_k - T_j; zero at a tangent span.
    J : (N, 2, 2) array, model length per rad
        dF / d(delta_j, delta_k), delta the rotation of u about its pulley's axis.
    """
    tj, tk = np.cross(aj, uj), np.cross(ak, uk)
    D = ck + rk * uk - cj - rj * uj
    F = np.stack([_dot(D, uj), _dot(D, uk)], axis=-1)
    J = np.empty(F.shape + (2,))
    J[:, 0, 0] = _dot(D, tj)
    J[:, 0, 1] = rk * _dot(tk, uj)
    J[:, 1, 0] = -rj * _dot(tj, uk)
    J[:, 1, 1] = _dot(D, tk)
    return F, J


def _rotate(u, a, delta):
    u = np.cos(delta)[:, None] * u + np.sin(delta)[:, None] * np.cross(a, u)
    return _unit(u - _dot(u, a)[:, None] * a)


def _pulley_tangent(cj, aj, rj, sj, ck, ak, rk, sk, tol, max_iter, where):
    """Contact radii (uj, uk) of the span from pulley j (exit) to pulley k (entry),
    and the number of Newton steps taken."""
    # a few alternating closed forms put Newton on the branch of the wrap senses
    uj = _point_tangent(ck, cj, aj, rj, -sj, where)
    uk = _point_tangent(cj + rj * uj, ck, ak, rk, sk, where)
    for _ in range(3):
        uj = _point_tangent(ck + rk * uk, cj, aj, rj, -sj, where)
        uk = _point_tangent(cj + rj * uj, ck, ak, rk, sk, where)
    for it in range(max_iter + 1):
        F, J = pulley_span_residual(cj, aj, rj, uj, ck, ak, rk, uk)
        scale = np.linalg.norm(ck - cj, axis=-1) + rj + rk
        if np.all(np.abs(F).max(axis=-1) <= tol * scale):
            break
        if it == max_iter:
            raise SolveError(f"{where}: the tangent between the two pulleys did not converge "
                             f"in {max_iter} Newton steps", constraint=where)
        try:
            step = np.linalg.solve(J, -F[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise SolveError(f"{where}: singular tangency Jacobian between the two pulleys",
                             constraint=where) from None
        step = np.clip(step, -0.5, 0.5)   # keeps a poor start from jumping to another tangent
        uj, uk = _rotate(uj, aj, step[:, 0]), _rotate(uk, ak, step[:, 1])
    d = ck + rk * uk - cj - rj * uj
    if np.any(sj * _dot(d, np.cross(aj, uj)) <= 0.0) or np.any(sk * _dot(d, np.cross(ak, uk)) <= 0.0):
        raise SolveError(f"{where}: the span between the two pulleys cannot keep their wrap senses",
                         constraint=where)
    return uj, uk, it


def solve_route(route: Route, center, axis, start=None, end=None, ref=None, *,
                tol: float = 1e-13, max_iter: int = 30) -> RouteGeometry:
    """Solve the contact points, spans, wraps, length and dL/dx of a route.

    Parameters
    ----------
    route : Route
    center : (m, 3) or (N, m, 3) array, model length
        Pulley centres, in route order.
    axis : (m, 3) or (N, m, 3) array
        Pulley axes (normalised here).
    start, end : (3,) or (N, 3) array, model length
        Start point P and end point Q; must be None where that end is anchored.
    ref : (m, 3) or (N, m, 3) array, optional
        Each pulley's reference direction (angle 0 of an anchor, projected on
        the pulley's plane); needed for anchored ends, turning with the body.
    tol : float
        Tangency tolerance relative to the span's size.
    max_iter : int
        Newton steps allowed per pulley-to-pulley span.

    Returns
    -------
    RouteGeometry

    Raises
    ------
    ModelError
        Inputs of the wrong shape, or ends inconsistent with the route.
    SolveError
        A point inside a pulley's circle (seen along its axis), or a tangent
        between two pulleys that cannot be found with the given wrap senses.
    """
    loc = route.location
    m = route.n_pulleys
    if m == 0 and (start is None or end is None):
        raise ModelError(f"{loc}.route", "a route without pulleys needs a start and an end point")
    center = _vectors(center, (m, 3), f"{loc}.center") if m else np.zeros((1, 0, 3))
    axis = _vectors(axis, (m, 3), f"{loc}.axis") if m else np.zeros((1, 0, 3))
    refs = _vectors(ref, (m, 3), f"{loc}.ref", allow_none=True) if m else None
    for name, value, anchor in (("start", start, route.start_anchor), ("end", end, route.end_anchor)):
        if anchor is not None and value is not None:
            raise ModelError(f"{loc}.{name}", "the route's end is anchored on a pulley: give no point")
        if anchor is None and value is None:
            raise ModelError(f"{loc}.{name}", "is required (or anchor the route on its pulley)")
    if (route.start_anchor is not None or route.end_anchor is not None) and refs is None:
        raise ModelError(f"{loc}.ref", "is required to place an anchor angle")
    P = _vectors(start, (3,), f"{loc}.start", allow_none=True)
    Q = _vectors(end, (3,), f"{loc}.end", allow_none=True)
    sizes = {x.shape[0] for x in (center, axis, refs, P, Q) if x is not None} - {1}
    if len(sizes) > 1:
        raise ModelError(loc, f"inputs have different numbers of configurations {sorted(sizes)}")
    N = sizes.pop() if sizes else 1
    grow = (lambda x: None if x is None else np.broadcast_to(x, (N,) + x.shape[1:]))
    center, axis, refs, P, Q = map(grow, (center, axis, refs, P, Q))
    if m:
        a, e1, e2 = _frame(axis, refs, loc)
    r = np.asarray(route.radius, dtype=float)
    s = np.asarray(route.sense, dtype=float)

    u_in = np.full((N, m, 3), np.nan)
    u_out = np.full((N, m, 3), np.nan)
    if route.start_anchor is not None:
        phi = route.start_anchor
        u_in[:, 0] = np.cos(phi) * e1[:, 0] + np.sin(phi) * e2[:, 0]
    if route.end_anchor is not None:
        phi = route.end_anchor
        u_out[:, -1] = np.cos(phi) * e1[:, -1] + np.sin(phi) * e2[:, -1]

    # spans: (kind of start, index) -> (kind of end, index); "p" a point, "c" a pulley
    spans = []
    if route.start_anchor is None:
        spans.append((("p", None), ("c", 0) if m else ("p", None)))
    for j in range(m - 1):
        spans.append((("c", j), ("c", j + 1)))
    if route.end_anchor is None and m:
        spans.append((("c", m - 1), ("p", None)))

    iterations = 0
    for (ka, ja), (kb, jb) in spans:
        where = f"{loc}.route.{(ja + 1) if ka == 'c' else 'start'}-{(jb + 1) if kb == 'c' else 'end'}"
        if ka == "p" and kb == "c":
            u_in[:, jb] = _point_tangent(P, center[:, jb], a[:, jb], r[jb], s[jb], where)
        elif ka == "c" and kb == "p":
            u_out[:, ja] = _point_tangent(Q, center[:, ja], a[:, ja], r[ja], -s[ja], where)
        elif ka == "c" and kb == "c":
            uj, uk, it = _pulley_tangent(center[:, ja], a[:, ja], r[ja], s[ja], center[:, jb], a[:, jb],
                                         r[jb], s[jb], tol, max_iter, where)
            u_out[:, ja], u_in[:, jb] = uj, uk
            iterations = max(iterations, it)

    T_in = center + r[None, :, None] * u_in
    T_out = center + r[None, :, None] * u_out
    ends = []
    for (ka, ja), (kb, jb) in spans:
        A = P if ka == "p" else T_out[:, ja]
        B = Q if kb == "p" else T_in[:, jb]
        ends.append((A, B))
    segments = np.stack([np.stack(ab, axis=1) for ab in ends], axis=1)
    vec = segments[:, :, 1] - segments[:, :, 0]
    span_length = np.linalg.norm(vec, axis=-1)
    if np.any(span_length <= 0.0):
        raise SolveError(f"{loc}: a span has zero length", constraint=loc)
    d = vec / span_length[..., None]

    if m:
        wrap = np.mod(s * _signed_angle(u_in, u_out, a), TWO_PI)
        # a grazing contact (wrap 0) rounded just below zero is still 0, not 2 pi
        wrap = np.where(wrap > TWO_PI - 1e-10, 0.0, wrap)
    else:
        wrap = np.zeros((N, 0))
    length = span_length.sum(axis=1) + (r * wrap).sum(axis=1)

    fairlead = np.full(span_length.shape + (2,), np.nan)
    d_in = np.zeros((N, m, 3))    # direction of the span arriving at each pulley
    d_out = np.zeros((N, m, 3))   # direction of the span leaving it
    for i, ((ka, ja), (kb, jb)) in enumerate(spans):
        if ka == "c":
            fairlead[:, i, 0] = np.arcsin(np.clip(np.abs(_dot(d[:, i], a[:, ja])), 0.0, 1.0))
            d_out[:, ja] = d[:, i]
        if kb == "c":
            fairlead[:, i, 1] = np.arcsin(np.clip(np.abs(_dot(d[:, i], a[:, jb])), 0.0, 1.0))
            d_in[:, jb] = d[:, i]

    # dL/dx with the contact angles held, then the contact points' motion
    dl_dstart = None if P is None else -d[:, 0].copy()
    dl_dend = None if Q is None else d[:, -1].copy()
    dl_dcenter = d_in - d_out
    dl_danchor = np.zeros((N, 2))
    # a rotation omega of the frame moves a contact point by r omega x u
    rr = r[None, :, None]
    dl_drotation = rr * (np.cross(u_in, d_in) - np.cross(u_out, d_out))
    if m:
        t_in, t_out = np.cross(a, u_in), np.cross(a, u_out)
        lam_in = r * (_dot(d_in, t_in) - s)     # dL/d delta at an entry
        lam_out = r * (s - _dot(d_out, t_out))  # dL/d delta at an exit
        if route.start_anchor is not None:
            dl_danchor[:, 0] = -s[0] * r[0]
        if route.end_anchor is not None:
            dl_danchor[:, 1] = s[-1] * r[-1]
    for (ka, ja), (kb, jb) in spans:
        if ka == "p" and kb == "c":
            # F = (P - c) . u - r = 0
            g = _dot(P - center[:, jb], t_in[:, jb])
            w = (lam_in[:, jb] / g)[:, None] * u_in[:, jb]
            dl_dstart -= w
            dl_dcenter[:, jb] += w
            dl_drotation[:, jb] -= (lam_in[:, jb] / g)[:, None] * np.cross(u_in[:, jb], P - center[:, jb])
        elif ka == "c" and kb == "p":
            g = _dot(Q - center[:, ja], t_out[:, ja])
            w = (lam_out[:, ja] / g)[:, None] * u_out[:, ja]
            dl_dend -= w
            dl_dcenter[:, ja] += w
            dl_drotation[:, ja] -= (lam_out[:, ja] / g)[:, None] * np.cross(u_out[:, ja], Q - center[:, ja])
        elif ka == "c" and kb == "c":
            uj, uk = u_out[:, ja], u_in[:, jb]
            _, J = pulley_span_residual(center[:, ja], a[:, ja], r[ja], uj, center[:, jb], a[:, jb], r[jb], uk)
            lam = np.stack([lam_out[:, ja], lam_in[:, jb]], axis=-1)
            mu = np.linalg.solve(np.swapaxes(J, 1, 2), lam[..., None])[..., 0]
            w = mu[:, :1] * uj + mu[:, 1:] * uk
            dl_dcenter[:, ja] += w
            dl_dcenter[:, jb] -= w
            # dF/d omega_j = (uj x D, -rj uj x uk), dF/d omega_k = (rk uk x uj, uk x D)
            D = center[:, jb] + r[jb] * uk - center[:, ja] - r[ja] * uj
            ujk = np.cross(uj, uk)
            dl_drotation[:, ja] -= mu[:, :1] * np.cross(uj, D) - mu[:, 1:] * r[ja] * ujk
            dl_drotation[:, jb] -= -mu[:, :1] * r[jb] * ujk + mu[:, 1:] * np.cross(uk, D)

    return RouteGeometry(
        route=route, segments=segments, direction=d, span_length=span_length,
        contact_in=T_in, contact_out=T_out, wrap=wrap, length=length, fairlead=fairlead,
        dl_dstart=dl_dstart, dl_dend=dl_dend, dl_dcenter=dl_dcenter, dl_danchor=dl_danchor,
        dl_drotation=dl_drotation, iterations=iterations)


def infer_senses(center, axis, radius, start=None, end=None, *, ref=None, start_anchor=None,
                 end_anchor=None, given=None, location: str = "cable") -> tuple:
    """Wrap senses of a route's pulleys from its design position.

    A pulley between two neighbours sits on the inside of the cable's bend: its
    sense is the sign of ((c - prev) x (next - c)) . a over the neighbouring
    points or centres.  In the pulley's plane, a span between circles of radii
    r1, r2 whose centres are l apart deviates from the line of centres by at most
    asin((r1 + r2) / l), so the rule is sure only where the bend of the centre
    line (seen along the axis) exceeds the two neighbouring deviations; a shallower bend (a cable passing nearly straight,
    which could go either side) is refused: give those senses.  An anchored end
    pulley has no bend: it takes the sense whose wrap from the anchor is the
    smaller (needs ``ref``).

    Parameters
    ----------
    center : (m, 3) array, model length
    axis : (m, 3) array
    radius : sequence of float, model length
    start, end : (3,) array, model length, or None for an anchored end
    ref : (m, 3) array, optional
        Reference directions of the anchor angles.
    start_anchor, end_anchor : float, optional, rad
    given : {pulley index: +1 or -1}, optional
        Senses known already (not inferred).
    location : str
        Dotted name of the cable, for error messages.

    Returns
    -------
    tuple of int
        +1 or -1 per pulley.
    """
    given = dict(given or {})
    center = np.atleast_2d(np.asarray(center, dtype=float))
    m = center.shape[0]
    center = _vectors(center, (m, 3), f"{location}.center")[0]
    axis = _vectors(axis, (m, 3), f"{location}.axis")[0]
    Route(tuple(radius), (1,) * m, location=location)   # checks the radii
    a = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    senses = [given.get(j, 1) for j in range(m)]
    nodes = [None if start is None else np.asarray(start, float)] + list(center) \
        + [None if end is None else np.asarray(end, float)]
    radii = [0.0] + [float(r) for r in radius] + [0.0]
    for j in range(m):
        prev, here, nxt = nodes[j], nodes[j + 1], nodes[j + 2]
        if prev is None or nxt is None or j in given:
            continue
        v1, v2 = here - prev, nxt - here
        v1, v2 = v1 - (v1 @ a[j]) * a[j], v2 - (v2 @ a[j]) * a[j]   # seen along the axis
        l1, l2 = np.linalg.norm(v1), np.linalg.norm(v2)
        turn = float(np.cross(v1, v2) @ a[j])
        bend = np.arctan2(abs(turn), float(v1 @ v2))
        slack = sum(np.arcsin(min(1.0, (radii[j + 1] + rr) / ll)) if ll > 0.0 else np.pi
                    for rr, ll in ((radii[j], l1), (radii[j + 2], l2)))
        if bend <= slack:
            raise ModelError(f"{location}.route.{j + 1}",
                             "the cable bends too little over this pulley to tell its wrap side: give its sense")
        senses[j] = 1 if turn > 0 else -1
    for j, anchor in ((0, start_anchor), (m - 1, end_anchor)):
        if anchor is None or j in given:
            continue
        if ref is None:
            raise ModelError(f"{location}.ref", "is required to place an anchor angle")
        options = []
        for sense in (1, -1):
            route = Route(tuple(radius), tuple(senses[:j] + [sense] + senses[j + 1:]),
                          start_anchor=start_anchor, end_anchor=end_anchor, location=location)
            try:
                options.append((solve_route(route, center, axis, start=start, end=end, ref=ref).wrap[0, j], sense))
            except SolveError:
                continue
        if not options:
            raise ModelError(f"{location}.route.{j + 1}", "no wrap sense places the anchor on this pulley")
        senses[j] = min(options)[1]
    return tuple(senses)


# ---- tension ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Tension:
    """Cable tension at N configurations.

    Attributes
    ----------
    tension : (N,) array, force
        Tension-only: 0 where the run is slack.
    slack : (N,) bool array
        True where the elastic law gives N <= 0.
    stiffness : (N,) array, force per model length
        dN/dL: ea / L_rig where taut, 0 where slack.
    """

    tension: np.ndarray
    slack: np.ndarray
    stiffness: np.ndarray

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame({"tension": self.tension, "slack": self.slack, "stiffness": self.stiffness})


def cable_tension(length, rig_length: float, ea: float, pretension: float, *,
                  alpha_cable: float = 0.0, alpha_structure: float = 0.0,
                  temperature=None, reference: float | None = None, location: str = "cable") -> Tension:
    """Tension of a cable run, tension-only.

    N = pretension + ea (L - L_rig) / L_rig + ea (alpha_s - alpha_c) (theta - theta0);
    a run with N <= 0 is slack and carries 0.

    Parameters
    ----------
    length : (N,) array, model length
        Route length L (e.g. ``RouteGeometry.length``).
    rig_length : float, model length
        L_rig, the length at the design (rig) position.
    ea : float, force
        Axial rigidity E A (> 0).
    pretension : float, force
        Rig tension at the design position and the reference temperature.
    alpha_cable, alpha_structure : float, per degree
        Thermal expansion coefficients of the cable and of the structure that
        holds its pulleys and ends.
    temperature : float or (N,) array, optional, degree
        theta; with ``reference`` (theta0, the rig temperature).
    location : str
        Dotted name of the cable, for error messages.
    """
    if not (np.isfinite(rig_length) and rig_length > 0.0):
        raise ModelError(f"{location}.rig_length", f"must be a positive length, got {rig_length}")
    if not (np.isfinite(ea) and ea > 0.0):
        raise ModelError(f"{location}.ea", f"must be a positive force, got {ea}")
    if not np.isfinite(pretension):
        raise ModelError(f"{location}.pretension", "must be finite")
    if (temperature is None) != (reference is None):
        raise ModelError(f"{location}.thermal", "a temperature needs the reference (rig) temperature, and back")
    L = np.atleast_1d(np.asarray(length, dtype=float))
    raw = pretension + ea * (L - rig_length) / rig_length
    if temperature is not None:
        raw = raw + ea * (alpha_structure - alpha_cable) * (np.asarray(temperature, dtype=float) - reference)
    slack = raw <= 0.0
    return Tension(tension=np.where(slack, 0.0, raw), slack=slack,
                   stiffness=np.where(slack, 0.0, ea / rig_length) * np.ones_like(raw))


def capstan_ratio(mu, wrap):
    """T_tight / T_slack = exp(mu * wrap) of a cable sliding over a pulley (wrap in rad)."""
    return np.exp(np.asarray(mu, dtype=float) * np.asarray(wrap, dtype=float))


def span_tensions(start_tension, wrap, mu, motion, *, location: str = "cable"):
    """Tension of each span from the tension at the route's start, by the capstan law.

    Parameters
    ----------
    start_tension : float or (N,) array, force (>= 0)
        Tension of span 1 (the route's start).
    wrap : (k,) or (N, k) array, rad
        Wraps of the k pulleys between spans 1..k+1
        (``RouteGeometry.interior_wrap()``).
    mu : float or (k,) array
        Friction coefficient of each of those pulleys.
    motion : float or (N,) array
        Sign of the cable's motion: > 0 it slides toward the route's end (the end
        side is tight, T_{i+1} = T_i exp(mu wrap)), < 0 toward the start
        (T_{i+1} = T_i exp(-mu wrap)), 0 at rest (no friction).

    Returns
    -------
    (N, k + 1) array, force
        Column i is segment i + 1 (segments counted from 1).
    """
    wrap = np.asarray(wrap, dtype=float)
    if wrap.ndim == 1:
        wrap = wrap[None]
    if wrap.ndim != 2 or not np.all(np.isfinite(wrap)) or np.any(wrap < 0.0):
        raise ModelError(f"{location}.wrap", "must be a (k,) or (N, k) array of non-negative angles")
    mu = np.broadcast_to(np.asarray(mu, dtype=float), wrap.shape[1:])
    if np.any(mu < 0.0) or not np.all(np.isfinite(mu)):
        raise ModelError(f"{location}.friction", "must be non-negative")
    t0 = np.atleast_1d(np.asarray(start_tension, dtype=float))
    if np.any(t0 < 0.0) or not np.all(np.isfinite(t0)):
        raise ModelError(f"{location}.tension", "must be non-negative (a cable carries no compression)")
    sign = np.sign(np.atleast_1d(np.asarray(motion, dtype=float)))
    steps = sign[:, None] * mu * wrap                      # (N, k)
    log_ratio = np.concatenate([np.zeros((steps.shape[0], 1)), np.cumsum(steps, axis=1)], axis=1)
    return t0[:, None] * np.exp(log_ratio)


# ---- cables in a model ------------------------------------------------------------------

ANCHOR_TOL = 1e-6
"""A route's end point within this distance (relative to the model's size) of the next
pulley's circle, and on that pulley's body, is anchored on it."""

FAIRLEAD_LIMIT = 3.0
"""Degrees: the misalignment of a span against its pulley's plane above which ``check``
warns (14 CFR 25.689(d), AC 43.13-1B 7-149; docs/references.md)."""


@dataclass(frozen=True, eq=False)
class Placed:
    """A model's cable at its design position: its Route, the point of each free end (None
    where anchored), its pulleys (names, bodies, design centres, unit axes and reference
    directions, global), its rig length L_rig and the solved design geometry."""

    name: str
    route: Route
    start: str | None
    end: str | None
    pulleys: tuple
    bodies: tuple
    center: np.ndarray
    axis: np.ndarray
    ref: np.ndarray
    rig_length: float
    design: RouteGeometry


def _place(model, name, el) -> Placed:
    loc = f"elements.{name}"
    route = el.route
    for i, x in enumerate(route):
        where = f"{loc}.route.{i + 1}"
        if i in (0, len(route) - 1):
            if x not in model.points:
                raise ModelError(where, f"'{x}' is not a point: a route starts and ends at points (an end on a "
                                 "quadrant is a point on its circle)" if x in model.pulleys else f"unknown point '{x}'")
        elif x not in model.pulleys:
            raise ModelError(where, f"unknown pulley '{x}'" + (" (a point may only start or end a route)"
                                                                if x in model.points else ""))
    names = tuple(route[1:-1])
    if len(set(names)) != len(names):
        raise ModelError(f"{loc}.route", "runs over the same pulley twice")
    for p in el.senses:
        if p not in names:
            raise ModelError(f"{loc}.senses.{p}", "is not a pulley of the route")
    if not names and model.points[route[0]].body == model.points[route[-1]].body:
        raise ModelError(f"{loc}.route", "both ends are on one body: the cable pulls on nothing")
    m = len(names)
    pulleys = [model.pulleys[p] for p in names]
    center = np.array([p.center for p in pulleys], dtype=float).reshape(m, 3)
    axis = np.array([p.axis for p in pulleys], dtype=float).reshape(m, 3)
    axis = axis / np.linalg.norm(axis, axis=1, keepdims=True) if m else axis
    ref = _frame(axis[None], None, loc)[1][0] if m else np.zeros((0, 3))
    tol = ANCHOR_TOL * model.size()
    anchors, ends = [None, None], [route[0], route[-1]]
    for k, (x, j) in enumerate(((route[0], 0), (route[-1], m - 1))):
        if not m or model.points[x].body != pulleys[j].body:
            continue
        v = np.asarray(model.points[x].at, dtype=float) - center[j]
        out = float(v @ axis[j])
        inplane = v - out * axis[j]
        off = math.hypot(out, float(np.linalg.norm(inplane)) - pulleys[j].radius)
        if off > tol:
            raise ModelError(f"{loc}.route.{1 if k == 0 else len(route)}", f"point {x} is on {pulleys[j].body}, the "
                             f"body of pulley {names[j]}, but not on its circle ({off:.6g} {model.units.length} off "
                             "it): an end anchored on a quadrant lies on its circle")
        e2 = np.cross(axis[j], ref[j])
        anchors[k] = float(np.arctan2(inplane @ e2, inplane @ ref[j]))
        ends[k] = None
    if anchors[0] is not None and anchors[1] is not None and m < 2:
        raise ModelError(f"{loc}.route", "both ends are anchored on one pulley: the cable pulls on nothing")
    P, Q = (None if e is None else np.asarray(model.points[e].at, dtype=float) for e in ends)
    radius = tuple(p.radius for p in pulleys)
    try:
        senses = infer_senses(center, axis, radius, P, Q, ref=ref, start_anchor=anchors[0], end_anchor=anchors[1],
                              given={names.index(p): s for p, s in el.senses.items()}, location=loc) if m else ()
        r = Route(radius, senses, anchors[0], anchors[1], location=loc)
        geo = solve_route(r, center, axis, P, Q, ref)
    except SolveError as e:
        raise ModelError(f"{loc}.route", f"cannot be placed at the design position: {e}") from None
    return Placed(name, r, ends[0], ends[1], names, tuple(p.body for p in pulleys), center, axis, ref,
                  float(geo.length[0]), geo)


def check_cables(model) -> dict:
    """Check the pulleys and cables of a model, place each cable at the design position (kept
    on the model for the analyses), and return the constraints with each cable circuit's
    ``between`` and ``ratio`` filled in (:class:`aerolink.constraints.Coupler`)."""
    for name, p in model.pulleys.items():
        if p.body != model.ground and p.body not in model.bodies:
            raise ModelError(f"pulleys.{name}.body", f"unknown body '{p.body}'")
        if p.friction and p.body != model.ground:
            raise ModelError(f"pulleys.{name}.friction", "capstan friction is taken on pulleys on the ground only (a "
                             "moving pulley's slip is not the cable's speed)")
    placed = {name: _place(model, name, el) for name, el in model.elements.items() if el.type == "cable"}
    model._cables.clear()
    model._cables.update(placed)
    out, owner, pairs = dict(model.constraints), {}, {}
    for name, c in model.constraints.items():
        if c.type == "coupler" and c.cables is not None:
            for cab in c.cables:
                if cab in owner:
                    raise ModelError(f"constraints.{name}.cables", f"cable {cab} is already a run of circuit "
                                     f"{owner[cab]}")
                owner[cab] = name
            out[name] = _circuit(model, name, c, placed)
            pair = frozenset(out[name].between)
            if pair in pairs:
                raise ModelError(f"constraints.{name}", f"circuit {pairs[pair]} already joins "
                                 f"{' and '.join(sorted(pair))}: parallel circuits are not shared by the statics "
                                 "(give each pair of bodies one circuit)")
            pairs[pair] = name
    return out


def _circuit(model, name, c, placed):
    """The coupler of a closed circuit with its bodies and ratio from the cables' quadrants."""
    loc = f"constraints.{name}"
    size = model.size()
    rates = []
    for cab in c.cables:
        if cab not in placed:
            raise ModelError(f"{loc}.cables", f"'{cab}' is not a cable (an element of type cable)")
        p = placed[cab]
        where = f"elements.{cab}.route"
        if p.start is not None or p.end is not None:
            raise ModelError(where, f"cable {cab} of circuit {name} must be anchored on a quadrant at both ends (its "
                             "end points on the circles of its first and last pulleys, on their bodies)")
        for pul, b in zip(p.pulleys[1:-1], p.bodies[1:-1]):
            if b != model.ground:
                raise ModelError(where, f"pulley {pul} is on the moving body {b}: a circuit's cables run over "
                                 "pulleys on the ground between its two quadrants")
        rate = {}
        for j, phi in ((0, 0), (-1, 1)):
            b, pul = p.bodies[j], p.pulleys[j]
            if b == model.ground or not joint_kind(model.bodies[b].joint).hinge:
                raise ModelError(f"pulleys.{pul}.body", f"a circuit's quadrant turns with a body on a revolute "
                                 f"joint; {b} is " + ("the ground" if b == model.ground else
                                                      f"on a {model.bodies[b].joint.type} joint"))
            jt = model.bodies[b].joint
            if jt.parent != model.ground:
                raise ModelError(f"pulleys.{pul}.body", f"a circuit's quadrant turns with a body hinged on the "
                                 f"ground; {b} hangs on {jt.parent} (the coupler would couple its relative angle)")
            u = np.asarray(jt.axis, dtype=float) / np.linalg.norm(jt.axis)
            off = p.center[j] - np.asarray(jt.origin, dtype=float)
            if abs(abs(u @ p.axis[j]) - 1.0) > 1e-9 or np.linalg.norm(off - (off @ u) * u) > ANCHOR_TOL * size:
                raise ModelError(f"pulleys.{pul}", f"a circuit's quadrant turns about its body's hinge: its axis "
                                 f"along {b}'s joint axis and its centre on it")
            if b in rate:
                raise ModelError(where, f"both ends are on {b}: a circuit joins two bodies")
            rate[b] = float(p.design.dl_danchor[0, phi] * (u @ p.axis[j]))    # dL / dq_b, per rad
        rates.append(rate)
    if set(rates[0]) != set(rates[1]):
        raise ModelError(f"{loc}.cables", f"the cables join different bodies ({', '.join(rates[0])} and "
                         f"{', '.join(rates[1])})")
    between = tuple(c.between) if c.between is not None else tuple(rates[0])
    if set(between) != set(rates[0]):
        raise ModelError(f"{loc}.between", f"the circuit's cables join {' and '.join(rates[0])}")
    a, b = between
    ratios = [-r[a] / r[b] for r in rates]
    if abs(ratios[0] - ratios[1]) > 1e-9 * abs(ratios[0]):
        raise ModelError(f"{loc}.cables", f"the two cables give different ratios ({ratios[0]:.9g} and "
                         f"{ratios[1]:.9g}): the circuit would fight itself; check the quadrants' radii")
    if rates[0][b] * rates[1][b] >= 0.0:
        raise ModelError(f"{loc}.cables", "both cables wind the same way onto the quadrants: in a closed circuit "
                         "one run pays out as the other takes in")
    if c.ratio is not None and abs(c.ratio - ratios[0]) > 1e-9 * abs(ratios[0]):
        raise ModelError(f"{loc}.ratio", f"the circuit's cables give a ratio of {ratios[0]:.9g}, not {c.ratio:g}")
    return c.model_copy(update={"between": between, "ratio": float(ratios[0])})


def circuit_cables(model) -> dict:
    """{coupler: (cable, cable)} of the model's closed circuits."""
    return {n: tuple(c.cables) for n, c in model.constraints.items() if c.type == "coupler" and c.cables}


def placed(model, name: str) -> Placed:
    """The placed cable `name` of a model (as :func:`check_cables` left it)."""
    return model._cables[name]


def route_geometry(model, cm, name: str, conf):
    """(RouteGeometry, pulley centres (N, m, 3)) of cable `name` at a
    :class:`aerolink.elements.Configuration` (kernel units; lengths in the model's unit).

    Each wrap is followed from its design value, within half a turn of it: one that goes
    below zero (the cable unwound from its quadrant, or lifted off a pulley) or past a full
    turn is a SolveError."""
    p = placed(model, name)
    index = {b: i for i, b in enumerate(cm.body_names)} | {model.ground: -1}
    bi = [index[b] for b in p.bodies]
    R, t = conf.R[:, bi], conf.t[:, bi]
    center = np.einsum("Nmij,mj->Nmi", R, p.center) + t
    axis = np.einsum("Nmij,mj->Nmi", R, p.axis)
    ref = np.einsum("Nmij,mj->Nmi", R, p.ref)
    X = {e: conf.X[:, cm.point_names.index(e)] for e in (p.start, p.end) if e is not None}
    geo = solve_route(p.route, center, axis, X.get(p.start), X.get(p.end), ref)
    w0 = p.design.wrap[0]
    unwrapped = w0 + (np.mod(geo.wrap - w0 + np.pi, TWO_PI) - np.pi)   # followed from the design value
    bad = (unwrapped < 0.0) | (unwrapped >= TWO_PI)
    if bad.any():
        j = int(np.flatnonzero(bad.any(axis=0))[0])
        anchored = (j == 0 and p.route.start_anchor is not None) or (
            j == p.route.n_pulleys - 1 and p.route.end_anchor is not None)
        what = (f"unwound from {p.pulleys[j]} (its anchor has passed the point where it leaves)" if anchored
                else f"lifted off pulley {p.pulleys[j]}") if (unwrapped < 0.0).any() else \
            f"wrapped more than a full turn on {p.pulleys[j]}"
        raise SolveError(f"elements.{name}: the cable has {what} at a sample", name)
    return geo, center


def tension_law(model, name: str, length) -> Tension:
    """The tension law of cable `name` at route lengths (N,), at its thermal ``temperature``
    (the reference where none is set)."""
    el, p = model.elements[name], placed(model, name)
    th = el.thermal
    hot = {} if th is None or th.temperature is None else dict(
        alpha_cable=th.cable, alpha_structure=th.structure, temperature=th.temperature, reference=th.reference)
    return cable_tension(length, p.rig_length, el.ea, el.pretension, location=f"elements.{name}", **hot)


def wrenches(model, cm, name: str, conf, tensions=None) -> list:
    """The Wrenches of cable `name` at a Configuration: -N dL/dx on its end points, and on each
    pulley a force at its centre and a torque (the tension law's N, or `tensions` (N,))."""
    from .elements import Wrench

    p = placed(model, name)
    geo, center = route_geometry(model, cm, name, conf)
    T = (tension_law(model, name, geo.length).tension if tensions is None else np.asarray(tensions, float))[:, None]
    out = []
    for e, dl in ((p.start, geo.dl_dstart), (p.end, geo.dl_dend)):
        if e is not None:
            i = cm.point_names.index(e)
            out.append(Wrench(int(cm.point_body[i]), i, -T * dl, 0.0))
    index = {b: i for i, b in enumerate(cm.body_names)} | {model.ground: -1}
    for j, b in enumerate(p.bodies):
        out.append(Wrench(index[b], center[:, j], -T * geo.dl_dcenter[:, j], -T * geo.dl_drotation[:, j]))
    return out


def energy(model, cm, name: str, conf) -> np.ndarray:
    """Strain energy (N,) of cable `name`: N^2 / 2k with k = ea / L_rig, the integral of the
    tension-only law over the stretch (its derivative by L is N)."""
    geo, _ = route_geometry(model, cm, name, conf)
    k = model.elements[name].ea / placed(model, name).rig_length
    return tension_law(model, name, geo.length).tension ** 2 / (2.0 * k)


@dataclass(frozen=True, eq=False)
class CableLoads:
    """Cable tensions along a statics sweep, force unit.

    tension : {cable: (N,)} at the route's start (column ``tension:<cable>``)
    spans : {cable: (N, k)} of each free span, from 1 (``tension:<cable>.<k>``): the capstan
        law over the pulleys it slides on, in the direction the cable moves for increasing input,
        about the frictionless tension (the geometric mean of the first and last spans), the
        capstan change half each way, whichever end the route starts at
    slack : {cable: (N,) bool} where the run carries nothing
    margin : {cable: (N,)} strength / tension - 1 (+inf where slack), for the cables with a
        ``strength`` (``margin:<cable>``)
    share : {cable: (N,)} for the runs of the circuits, the tension change that carries the
        coupler's load (tension less the tension law's)
    friction : {cable: (N,)} the pulleys' friction along the cable, |T_last - T_first| (force)
    speed : {cable: (N,)} the cable's speed along its route per unit of the input (model length
        per model unit of the input; positive toward the route's end)
    """

    tension: dict
    spans: dict
    slack: dict
    margin: dict
    share: dict
    friction: dict
    speed: dict

    def effort_share(self, per_input: float = 1.0):
        """(N,) the pulleys' friction share of the driver's effort, by virtual work: sum over the
        cables of friction x |speed| (per kernel unit of the input: `per_input` model units per
        kernel unit)."""
        return sum(f * np.abs(self.speed[c]) * per_input for c, f in self.friction.items())


def _unit_rates(model, cm, name, conf):
    """(N, n) dL/dq of cable `name` (kernel units): minus the generalized force of a unit tension."""
    from .statics import generalized_forces

    T = np.ones(conf.q.shape[0])
    return -generalized_forces(cm, conf.X, conf.S, wrenches(model, cm, name, conf, T))


def _start_rate(model, cm, name, conf):
    """(N,) the rate of the route's length from the motion of its start alone, at conf's rates."""
    p = placed(model, name)
    geo, center = route_geometry(model, cm, name, conf)
    if p.start is not None:
        return _dot(geo.dl_dstart, conf.vel[:, cm.point_names.index(p.start)])
    index = {b: i for i, b in enumerate(cm.body_names)} | {model.ground: -1}
    V = conf.V[:, index[p.bodies[0]]]
    v = V[:, 3:] + np.cross(V[:, :3], center[:, 0])
    return _dot(geo.dl_dcenter[:, 0], v) + _dot(geo.dl_drotation[:, 0], V[:, :3])


def cable_loads(model, cm, conf, moving, couplers: dict) -> CableLoads:
    """The tensions of a model's cables at a statics sweep's configurations `conf`.

    Each cable's tension law at its length (the frictionless tension; the capstan law over the
    pulleys it slides on spreads the spans about it, their difference the friction along it); a closed circuit (a coupler with ``cables``) held
    inextensible by its coupler adds what the coupler carries, shared as the compliant circuit
    shares it: the coupler's effort lam on its second body (the multiplier, a torque) is carried
    by tension changes dT_i = -lam k_i g_i / sum k_j g_j^2 (k = ea / L_rig, g = dL/dq_b), and a
    run that would go below zero is slack, its share carried by the other.

    moving : a Configuration with the rates dq/d(input) (the direction of motion for the
        capstan law); couplers : {coupler: (N,) lam} from the equilibrium.
    """
    tension, slack, share = {}, {}, {}
    for name, el in model.elements.items():
        if el.type == "cable":
            geo, _ = route_geometry(model, cm, name, conf)
            law = tension_law(model, name, geo.length)
            tension[name], slack[name] = law.tension.copy(), law.slack.copy()
    for cname, (c1, c2) in circuit_cables(model).items():
        jb = cm.coordinates.index(model.constraints[cname].between[1])
        lam = couplers[cname]
        k = [model.elements[c].ea / placed(model, c).rig_length for c in (c1, c2)]
        g = [_unit_rates(model, cm, c, conf)[:, jb] for c in (c1, c2)]
        stiff = k[0] * g[0] ** 2 + k[1] * g[1] ** 2
        T = [tension[c] - lam * kk * gg / stiff for c, kk, gg in zip((c1, c2), k, g)]
        carried = tension[c1] * g[0] + tension[c2] * g[1] - lam          # sum T_i g_i
        for i, j in ((0, 1), (1, 0)):
            off = T[i] < 0.0
            T[i] = np.where(off, 0.0, T[i])
            T[j] = np.where(off, carried / g[j], T[j])
        for c, t in zip((c1, c2), T):
            share[c] = np.maximum(t, 0.0) - tension[c]
            tension[c] = np.maximum(t, 0.0)
            slack[c] = t <= 0.0
    spans, margin, friction, speed = {}, {}, {}, {}
    for name, t in list(tension.items()):
        p, el = placed(model, name), model.elements[name]
        geo, _ = route_geometry(model, cm, name, conf)
        inner = p.route.interior
        mu = [model.pulleys[p.pulleys[j]].friction for j in inner]
        speed[name] = -_start_rate(model, cm, name, moving)          # > 0: the cable runs toward its end
        profile = span_tensions(np.ones_like(t), geo.wrap[:, list(inner)], mu, np.sign(speed[name]),
                                location=f"elements.{name}")
        # the frictionless tension is the band's centre: the capstan change half each way (as the
        # effort's friction band), whichever end the route starts at
        spans[name] = profile * (t / np.sqrt(profile[:, 0] * profile[:, -1]))[:, None]
        tension[name] = spans[name][:, 0]
        friction[name] = np.abs(spans[name][:, -1] - spans[name][:, 0])
        if el.strength is not None:          # at the most loaded span
            top = spans[name].max(axis=1)
            margin[name] = np.where(top > 0.0, el.strength / np.where(top > 0.0, top, 1.0) - 1.0, np.inf)
    return CableLoads(tension, spans, slack, margin, share, friction, speed)


def refuse_pulley_friction(model, analysis: str) -> None:
    """A ModelError at the first pulley with capstan friction: `analysis` does not take it."""
    for name, p in model.pulleys.items():
        if p.friction:
            raise ModelError(f"pulleys.{name}.friction", f"{analysis} does not take the pulleys' capstan friction "
                             "(loads and inverse do: the effort band); set it to 0 for this analysis")


def check_independent(model, rows, cm) -> None:
    """A ModelError naming a cable circuit whose coupler the solver set aside as redundant
    (another circuit or path already couples its bodies): the statics cannot share the load
    between parallel paths (`rows`: the equations kept, as kin.newton.rows)."""
    kept = {cm.rows[i].owner for i in rows}
    for name in circuit_cables(model):
        if name not in kept:
            raise ModelError(f"constraints.{name}", "the circuit is redundant: another circuit or path already "
                             "couples its bodies, and the rigid statics cannot share the load between parallel "
                             "paths (take the parallel runs as one circuit of their own)")


def cable_columns(result: CableLoads) -> list:
    """``tension:<cable>``, ``tension:<cable>.<k>`` and ``margin:<cable>`` columns as (name, owner, array)."""
    cols = []
    for name, t in result.tension.items():
        cols.append((f"tension:{name}", f"cable {name}", t))
        for k in range(result.spans[name].shape[1]):
            cols.append((f"tension:{name}.{k + 1}", f"cable {name}", result.spans[name][:, k]))
    cols += [(f"margin:{n}", f"cable {n}", v) for n, v in result.margin.items()]
    return cols


def at_temperature(model, temperature: float):
    """The model with every cable at `temperature` (the unit of its ``thermal.reference``): each
    cable needs ``thermal``."""
    from .model import model_from_dict

    names = [n for n, el in model.elements.items() if el.type == "cable"]
    if not names:
        raise ModelError("temperature", "the model has no cable")
    if not np.isfinite(temperature):
        raise ModelError("temperature", f"must be finite, got {temperature}")
    d = model.to_dict()
    for n in names:
        if model.elements[n].thermal is None:
            raise ModelError(f"elements.{n}.thermal", "is needed for a temperature: {cable: alpha_c, structure: "
                             "alpha_s, reference: T0} (per degree, and the rig temperature)")
        d["elements"][n]["thermal"]["temperature"] = float(temperature)
    return model_from_dict(d)


def design_report(model) -> dict:
    """{cable: {rig_length, wrap: {pulley: deg}, fairlead: {span: deg}, warnings: [...]}} at the
    design position: each pulley's wrap, and each span's largest misalignment against the
    planes of the pulleys at its ends, with a warning above FAIRLEAD_LIMIT."""
    out = {}
    for name, p in model._cables.items():
        geo = p.design
        wrap = {pul: float(np.degrees(geo.wrap[0, j])) for j, pul in enumerate(p.pulleys)}
        worst = np.degrees(np.fmax(geo.fairlead[0, :, 0], geo.fairlead[0, :, 1]))
        fair = {k + 1: (None if np.isnan(v) else float(v)) for k, v in enumerate(worst)}
        warnings = [f"span {k} of cable {name} is {v:.2f} deg out of its pulley's plane (over {FAIRLEAD_LIMIT:g} "
                    "deg: a fairlead or a pulley aligned with the cable)" for k, v in fair.items()
                    if v is not None and v > FAIRLEAD_LIMIT]
        out[name] = {"rig_length": p.rig_length, "wrap": wrap, "fairlead": fair, "warnings": warnings}
    return out
