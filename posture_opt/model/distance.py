"""Signed distances between swept-sphere primitives (spheres, capsules) and the environment
(boxes, half-spaces), written once for two algebras: numpy arrays (a batch of postures and pairs
at a time, for the GA, CMA-ES and the grid) and CasADi SX (the expressions IPOPT differentiates).

A vector is a tuple of its three components (x, y, z), each a numpy array (any shape, all the same)
or a CasADi SX (a column, one row per pair); the six non-linear functions come from an ``Ops``
(``NUMPY`` or ``CASADI``). So both algebras evaluate the same operations in the same order, and
agree to round-off (tests/test_collision_geometry.py: 1e-12 on random inputs). Units: m.

Smoothing (each step lowers a distance, never raises it, so the primitives stay conservative):
- norm:     |w|_eta = sqrt(|w|^2 + eta^2) - eta,  eta = ETA_M = 1e-6 m:  |w| - eta <= |w|_eta <= |w|,
            smooth at w = 0 (where |w| has a cone);
- softmin:  smin_tau(x_1..x_n) = m - tau log sum_i exp(-(x_i - m)/tau),  m = min_i x_i,
            tau = TAU_M = 1e-4 m:  min - tau ln n <= smin <= min, smooth where two x_i cross
            (the expression's derivative with respect to m is zero, so m's kink does not show).
Clamps clamp(t) = 0 if t <= 0, 1 if t >= 1, else t stay hard: each sits where the value it feeds
is stationary in t, so the distance stays C^1 across it. They are written as if_else, not min/max,
so that a parameter clamped exactly at a bound (t = 0/DEN at parallel segments, a segment parallel
to a box face) has derivative 0: min/max split a tie's derivative in half and pass on that of
t = num/(den + DEN), ~1/DEN.

Formulas (points a, b, c, p; radii r; segments [a, b] with u = b - a):
- point-segment: t = clamp((p - a).u / (u.u + DEN)),  d_ps(p; a, b) = |p - a - t u|_eta;
- segment-segment: the exact distance is the least of five candidates, each the distance between
  two points of the segments (so none is below it): the four end-point-to-segment distances and
  the distance between the lines' closest points with their parameters clamped,
      s = clamp((B E - C D)/(den + DEN)), t = clamp((A E - B D)/(den + DEN)),
      A = u.u, B = u.v, C = v.v, D = u.w, E = v.w, w = a1 - a2, den = max(A C - B^2, 0)
  (when the closest points are interior they are these, when one is an end point a candidate of
  the first four is exact); d_ss = smin_tau of the five: exact up to tau ln 5 + eta, smooth where
  the segments turn parallel (where the exact distance has a kink);
- sphere-sphere   |c1 - c2|_eta - r1 - r2;   sphere-capsule   d_ps(c; a, b) - r1 - r2;
  capsule-capsule d_ss - r1 - r2;
- half-space H = {x : n.x <= h} (n a unit vector out of the solid; the ground: n = +z, h = 0):
  sphere n.c - h - r,  capsule smin_tau(n.a - h, n.b - h) - r;
- box B (centre, rotation R_world_box, half sizes e): a point's signed distance in the box frame
  x_b = R^T (x - centre), q = |x_b| - e (per axis):  sdf(x) = |max(q, 0)|_eta + min(max_i q_i, 0)
  (exact outside, the depth inside); sphere sdf(c) - r; capsule: smin_tau over 28 candidates - r,
  sdf at both ends and at the 6 points where the segment's line meets the faces' planes (clamped
  to the segment), the 8 box corners' distances to the segment and the 12 box edges' clamped
  closest-point distances to it. Each candidate is the distance (or sdf) between a point of the
  segment and a point of the box, so none is below the true value; when the segment is outside,
  the nearest pair is an end point to the box, a corner to the segment or an edge's interior to
  the segment's, so one candidate is exact; when it meets the box, an end inside or a face
  crossing gives a candidate <= 0.
So every self pair's value v satisfies  d - tau ln n - eta <= v <= d  (d the exact distance
between the primitives, n the candidates), and a box's the same outside and v <= -r inside.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce
from typing import Callable

import casadi as ca
import numpy as np

ETA_M = 1e-6
TAU_M = 1e-4
DEN = 1e-30  # keeps 0/0 finite (a zero-length segment, parallel segments); far below any real u.u


@dataclass(frozen=True)
class Ops:
    """The non-linear functions the formulas use, for one algebra."""

    fmin: Callable
    fmax: Callable
    sqrt: Callable
    exp: Callable
    log: Callable
    fabs: Callable
    where: Callable  # where(condition, if_true, if_false)


NUMPY = Ops(np.minimum, np.maximum, np.sqrt, np.exp, np.log, np.abs, np.where)
CASADI = Ops(ca.fmin, ca.fmax, ca.sqrt, ca.exp, ca.log, ca.fabs, ca.if_else)


# ---- the environment ------------------------------------------------------------------------------
@dataclass(frozen=True)
class HalfSpace:
    """The solid {x : normal . x <= offset_m} (world frame; normal a unit vector out of it)."""

    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    offset_m: float = 0.0
    name: str = "ground"

    def __post_init__(self):
        if not abs(float(np.linalg.norm(self.normal)) - 1.0) <= 1e-9:
            raise ValueError(f"a half-space's normal is a unit vector, not {self.normal}")


@dataclass(frozen=True)
class Box:
    """A box: centre [m] and rotation R_world_box (3x3, rows of tuples) in the world, edge lengths
    size_m along its own axes [m]."""

    centre_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    R_world_box: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    name: str = "box"

    def __post_init__(self):
        R = np.asarray(self.R_world_box, float)
        if not (R.shape == (3, 3) and np.abs(R.T @ R - np.eye(3)).max() <= 1e-9 and np.linalg.det(R) > 0):
            raise ValueError(f"a box's R_world_box is a rotation matrix, not {self.R_world_box}")
        if not all(s > 0 for s in self.size_m):
            raise ValueError(f"a box's sizes are positive, not {self.size_m}")


# ---- vector helpers (tuples of components) ---------------------------------------------------------
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def scale(t, a):
    return (t * a[0], t * a[1], t * a[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm_eta(o: Ops, w):
    """|w|_eta = sqrt(|w|^2 + eta^2) - eta."""
    return o.sqrt(dot(w, w) + ETA_M * ETA_M) - ETA_M


def softmin(o: Ops, xs, tau: float = TAU_M):
    """smin_tau(xs) = m - tau log sum exp(-(x - m)/tau), m = min xs: within tau ln n below the min."""
    m = reduce(o.fmin, xs)
    return m - tau * o.log(reduce(lambda s, x: s + x, [o.exp((m - x) / tau) for x in xs]))


def clamp01(o: Ops, t):
    """t clamped to [0, 1], with derivative 0 at and beyond the bounds."""
    return o.where(t <= 0.0, 0.0, o.where(t >= 1.0, 1.0, t))


# ---- primitives against primitives -----------------------------------------------------------------
def point_segment(o: Ops, p, a, b):
    """d_ps(p; a, b) = |p - a - t u|_eta, t = clamp((p - a).u / (u.u + DEN))."""
    u = sub(b, a)
    t = clamp01(o, dot(sub(p, a), u) / (dot(u, u) + DEN))
    return norm_eta(o, sub(sub(p, a), scale(t, u)))


def lines_clamped(o: Ops, a1, b1, a2, b2):
    """|P1(s) - P2(t)|_eta at the lines' closest parameters, each clamped to [0, 1]."""
    u, v, w = sub(b1, a1), sub(b2, a2), sub(a1, a2)
    A, B, C, D, E = dot(u, u), dot(u, v), dot(v, v), dot(u, w), dot(v, w)
    den = o.fmax(A * C - B * B, 0.0) + DEN
    s = clamp01(o, (B * E - C * D) / den)
    t = clamp01(o, (A * E - B * D) / den)
    return norm_eta(o, sub(add(w, scale(s, u)), scale(t, v)))


def segment_segment(o: Ops, a1, b1, a2, b2):
    """d_ss: smin_tau of the four end-point distances and the clamped closest-point one."""
    return softmin(o, [point_segment(o, a1, a2, b2), point_segment(o, b1, a2, b2),
                       point_segment(o, a2, a1, b1), point_segment(o, b2, a1, b1),
                       lines_clamped(o, a1, b1, a2, b2)])


def sphere_sphere(o: Ops, c1, r1, c2, r2):
    return norm_eta(o, sub(c1, c2)) - r1 - r2


def sphere_capsule(o: Ops, c, r1, a, b, r2):
    return point_segment(o, c, a, b) - r1 - r2


def capsule_capsule(o: Ops, a1, b1, r1, a2, b2, r2):
    return segment_segment(o, a1, b1, a2, b2) - r1 - r2


# ---- primitives against a half-space ---------------------------------------------------------------
def sphere_halfspace(o: Ops, c, r, plane: HalfSpace):
    return dot(plane.normal, c) - plane.offset_m - r


def capsule_halfspace(o: Ops, a, b, r, plane: HalfSpace):
    n = plane.normal
    return softmin(o, [dot(n, a) - plane.offset_m, dot(n, b) - plane.offset_m]) - r


# ---- primitives against a box ----------------------------------------------------------------------
def to_box(box: Box, x):
    """x_b = R_world_box^T (x - centre): a world point in the box's frame."""
    d = sub(x, box.centre_m)
    R = box.R_world_box
    return tuple(R[0][k] * d[0] + R[1][k] * d[1] + R[2][k] * d[2] for k in range(3))


def box_sdf(o: Ops, x_b, half):
    """sdf of the point x_b (box frame) to the box [-half, half]: |max(q, 0)|_eta + min(max q, 0)."""
    q = tuple(o.fabs(x_b[k]) - half[k] for k in range(3))
    outside = norm_eta(o, tuple(o.fmax(qk, 0.0) for qk in q))
    return outside + o.fmin(o.fmax(q[0], o.fmax(q[1], q[2])), 0.0)


def _corners(half):
    return [(sx * half[0], sy * half[1], sz * half[2]) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]


def _edges(half):
    """The box's 12 edges as (from, to) pairs of corners."""
    out = []
    for k in range(3):
        i, j = [m for m in range(3) if m != k]
        for si in (-1, 1):
            for sj in (-1, 1):
                lo, hi = [0.0] * 3, [0.0] * 3
                lo[i] = hi[i] = si * half[i]
                lo[j] = hi[j] = sj * half[j]
                lo[k], hi[k] = -half[k], half[k]
                out.append((tuple(lo), tuple(hi)))
    return out


def _face_crossings(o: Ops, a, u, half):
    """The segment's points where its line meets the 6 face planes x_k = +-half_k, t clamped."""
    out = []
    for k in range(3):
        for sign in (-1.0, 1.0):
            t = clamp01(o, (sign * half[k] - a[k]) * u[k] / (u[k] * u[k] + DEN))
            out.append(add(a, scale(t, u)))
    return out


def sphere_box(o: Ops, c, r, box: Box):
    half = tuple(0.5 * s for s in box.size_m)
    return box_sdf(o, to_box(box, c), half) - r


def capsule_box(o: Ops, a, b, r, box: Box):
    """smin_tau of the 28 candidates of the module docstring, minus r."""
    half = tuple(0.5 * s for s in box.size_m)
    a_b, b_b = to_box(box, a), to_box(box, b)
    u = sub(b_b, a_b)
    points = [a_b, b_b] + _face_crossings(o, a_b, u, half)
    candidates = [box_sdf(o, x, half) for x in points]
    candidates += [point_segment(o, corner, a_b, b_b) for corner in _corners(half)]
    candidates += [lines_clamped(o, a_b, b_b, lo, hi) for lo, hi in _edges(half)]
    return softmin(o, candidates) - r
