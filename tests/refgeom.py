"""Independent reference geometry for the tests: plain numpy, nothing from aerolink."""
import math

import numpy as np


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def rodrigues(u, t):
    """Rotation matrix by angle t (rad) about the axis u (normalised here)."""
    u = unit(u)
    k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(t) * k + (1.0 - math.cos(t)) * (k @ k)


def turn(p, origin, axis, t):
    """Point p (design position) after a turn t (rad) about the axis through origin."""
    origin = np.asarray(origin, dtype=float)
    return origin + rodrigues(axis, t) @ (np.asarray(p, dtype=float) - origin)


def wrap_near(t, near):
    """t shifted by a multiple of 2 pi to lie within pi of near."""
    return (t - near + math.pi) % (2.0 * math.pi) - math.pi + near


def rssr_terms(origin, axis, p, q):
    """a, b and base of the RSSR loop (docs/references.md), so that for a body turning by t
    about (origin, axis), its point p (position at t = 0) satisfies
    |P(t) - q|^2 = base + a cos t + b sin t."""
    O, u = np.asarray(origin, float), unit(axis)
    r = np.asarray(p, float) - O
    r_par = u * (u @ r)
    r_perp = r - r_par
    w = np.cross(u, r)
    c = O + r_par - np.asarray(q, float)
    return 2.0 * c @ r_perp, 2.0 * c @ w, c @ c + r_perp @ r_perp


def circle_intersections(c1, r1, c2, r2):
    """The two intersections of circles (c1, r1) and (c2, r2) in the plane."""
    c1, c2 = np.asarray(c1, float), np.asarray(c2, float)
    dv = c2 - c1
    d = np.linalg.norm(dv)
    a = (r1**2 - r2**2 + d**2) / (2.0 * d)
    h = math.sqrt(r1**2 - a**2)
    m = c1 + a * dv / d
    perp = np.array([-dv[1], dv[0]]) / d
    return m + h * perp, m - h * perp
