"""Capsules (or spheres) that contain a collision mesh: fitted once per mesh file, cached on disk.

Method (deterministic: the same mesh gives the same primitives, bit for bit).
1. One capsule C = {x : dist(x, [a, b]) <= r} around the piece's points P (the vertices of its
   triangles, or their convex hull): for each principal axis u of P (the SVD of the centred
   points), the axis line is the one through the centre of the smallest circle holding P projected
   across u (Welzl's algorithm), of radius r_min; for a radius r >= r_min the segment is the
   shortest with every point within r of it,

       t0 = min_p (tau_p + s_p),  t1 = max_p (tau_p - s_p),  s_p = sqrt(r^2 - rho_p^2)

   (tau_p along the axis, rho_p from it), and r is chosen by bounded Brent to make the capsule
   reach least beyond P's hull: excess(C, P) = max_n [max(n.a, n.b) + r - max_p n.p] over
   N_DIRECTIONS directions n (the support functions' difference, i.e. the Hausdorff distance
   between the two convex sets). Of the three axes, the capsule of least excess is kept.
2. Pieces: the whole mesh first; then the piece whose capsule reaches furthest beyond the mesh
   (its excess over the mesh vertices it holds, so that a round end reaching into the
   neighbouring piece's part of the mesh does not count) is cut in two by a plane across one of
   its principal axes at 1/3, 1/2 or 2/3 of its extent (the cut whose halves' capsules have the
   smaller largest excess), with trimesh's plane slice: the triangles are clipped exactly, so
   the two halves hold every point of the piece. Of this sequence of 1 .. MAX_CAPSULES pieces, the first whose
   worst excess is within KEEP_WITHIN_M of the least is kept: a capsule's round section around
   a flat part reaches ~0.2 x its thickness beyond it, so a cut pays only where it thins a part.
3. Containment: a capsule is convex, so holding a piece's vertices it holds their hull, which
   holds the piece's triangles (and, for a closed mesh, the solid they bound: a solid lies in
   the hull of its boundary). The radius is max_p dist(p, [a, b]) + 2 PAD_M, checked: every
   vertex lies at least PAD_M (1e-9 m) inside. So the union of the capsules contains the mesh and
   a distance between the primitives is never larger than between the meshes (model/distance.py's
   formulas only lower it further). A capsule shorter than SPHERE_BELOW_M is a sphere.

Tolerance of the fit: 0 outside (containment up to that pad). How far the primitives reach
beyond the mesh (their conservativeness) is the price: 1-4 cm for the G1's chunky links, below
1 cm for its thin ones; benchmarks/bench_collision_fit.py measures it per link and in distances
at random configurations against coal's (reports/bench/collision-fit.md).

Meshes are read with trimesh (STL, OBJ, PLY natively, DAE through pycollada), which yourdfpy
already installs for URDF robots: one reader for every format URDFs use, with the plane slice
the splits need and scipy's Qhull for hulls. coal reads meshes too, but only into BVHs for its
own queries, and it is the tests' independent check (tests/collision_oracle.py): it should not
also make the primitives it checks.

Cache: one JSON file per fitted mesh (floats written by repr, which reads back bit for bit) in
the user's cache directory (platformdirs: ~/.cache/posture-opt/collision-fit on Linux;
POSTURE_OPT_CACHE_DIR overrides it), named by the SHA-256 of the mesh file's bytes, its scale
and the fit's parameters: an edited mesh or a changed fit is fitted again.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MAX_CAPSULES = 4
KEEP_WITHIN_M = 0.001
CUTS = (1 / 3, 1 / 2, 2 / 3)
N_DIRECTIONS = 256
PAD_M = 1e-9
SPHERE_BELOW_M = 1e-6
FIT_VERSION = 2
CACHE_ENV = "POSTURE_OPT_CACHE_DIR"


class MeshReadError(ValueError):
    """A mesh file trimesh cannot read triangles from (the message says why)."""


@dataclass(frozen=True)
class Fitted:
    """A fitted primitive in the mesh's frame: the segment a -> b and the radius [m]; a sphere
    when a == b."""

    a_m: tuple[float, float, float]
    b_m: tuple[float, float, float]
    radius_m: float

    @property
    def is_sphere(self) -> bool:
        return self.a_m == self.b_m


# ---- points, segments and hulls ---------------------------------------------------------------------
def segment_distances(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """dist(p, [a, b]) for every row p of P (n, 3) [m]."""
    u = b - a
    uu = float(u @ u)
    t = np.zeros(len(P)) if uu == 0.0 else np.clip((P - a) @ u / uu, 0.0, 1.0)
    return np.linalg.norm(P - a - t[:, None] * u, axis=1)


def capsule_volume(length_m: float, radius_m: float) -> float:
    return float(np.pi * radius_m ** 2 * length_m + 4.0 / 3.0 * np.pi * radius_m ** 3)


def total_volume(fits) -> float:
    """The summed volume of the primitives [m^3] (overlaps counted twice)."""
    return sum(capsule_volume(float(np.linalg.norm(np.subtract(f.b_m, f.a_m))), f.radius_m) for f in fits)


def principal_axes(P: np.ndarray) -> np.ndarray:
    """The points' principal axes as rows, largest variance first, each with its largest component
    positive (so that nothing depends on the SVD's choice of signs)."""
    _, _, Vt = np.linalg.svd(P - P.mean(axis=0), full_matrices=False)
    return np.array([v if v[np.argmax(np.abs(v))] > 0 else -v for v in Vt])


def hull_points(P: np.ndarray) -> np.ndarray:
    """The vertices of the points' convex hull, in 2 or 3 dimensions (all of them when they are
    too few or flat for Qhull)."""
    from scipy.spatial import ConvexHull, QhullError

    if len(P) <= P.shape[1] + 1:
        return P
    try:
        return P[ConvexHull(P).vertices]
    except QhullError:
        return P


def directions(n: int = N_DIRECTIONS) -> np.ndarray:
    """n unit vectors spread evenly over the sphere (a Fibonacci lattice), as rows."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5.0 ** 0.5) * k
    rho = np.sqrt(1.0 - z * z)
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])


def excess(fit: Fitted, P: np.ndarray, N: np.ndarray) -> float:
    """How far the capsule reaches beyond the hull of the points P [m]: max over the directions N
    (rows) of max(n.a, n.b) + r - max_p n.p."""
    a, b = np.asarray(fit.a_m), np.asarray(fit.b_m)
    return float((np.maximum(N @ a, N @ b) + fit.radius_m - (P @ N.T).max(axis=0)).max())


# ---- the smallest circle (Welzl) --------------------------------------------------------------------
def _circle2(p, q) -> tuple[float, float, float]:
    cx, cy = 0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])
    return cx, cy, math.hypot(p[0] - cx, p[1] - cy)


def _circle3(p, q, s) -> tuple[float, float, float]:
    """The smallest circle holding three points: a pair's when it holds the third, else the
    circumcircle."""
    held = []
    for a, b, c in ((p, q, s), (p, s, q), (q, s, p)):
        cx, cy, r = _circle2(a, b)
        if math.hypot(c[0] - cx, c[1] - cy) <= r:
            held.append((cx, cy, r))
    if held:
        return min(held, key=lambda c: c[2])
    bx, by, cx, cy = q[0] - p[0], q[1] - p[1], s[0] - p[0], s[1] - p[1]
    d = 2.0 * (bx * cy - by * cx)
    ux = (cy * (bx * bx + by * by) - by * (cx * cx + cy * cy)) / d
    uy = (bx * (cx * cx + cy * cy) - cx * (bx * bx + by * by)) / d
    return p[0] + ux, p[1] + uy, math.hypot(ux, uy)


def enclosing_circle(X: np.ndarray) -> tuple[np.ndarray, float]:
    """The smallest circle holding the points X (n, 2): (centre, radius). Welzl's incremental
    algorithm on the vertices of their hull, in a fixed pseudo-random order (expected linear work,
    a reproducible answer)."""
    X = hull_points(np.asarray(X, float))
    pts = [tuple(map(float, x)) for x in X[np.random.default_rng(0).permutation(len(X))]]
    slack = 1e-12 * (1.0 + float(np.abs(X).max()))

    def outside(c, x):
        return math.hypot(x[0] - c[0], x[1] - c[1]) > c[2] + slack

    c = (*pts[0], 0.0)
    for i in range(1, len(pts)):
        if not outside(c, pts[i]):
            continue
        c = (*pts[i], 0.0)
        for j in range(i):
            if not outside(c, pts[j]):
                continue
            c = _circle2(pts[i], pts[j])
            for k in range(j):
                if outside(c, pts[k]):
                    c = _circle3(pts[i], pts[j], pts[k])
    return np.array(c[:2]), c[2]


# ---- one capsule ------------------------------------------------------------------------------------
def _frame(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing u to a right-handed orthonormal frame."""
    e1 = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def _segment_for(tau: np.ndarray, rho: np.ndarray, r: float) -> tuple[float, float]:
    """[t0, t1] of the module docstring (step 1); one point, a sphere, when t0 > t1."""
    s = np.sqrt(np.maximum(r * r - rho * rho, 0.0))
    t0, t1 = float((tau + s).min()), float((tau - s).max())
    return (t0, t1) if t0 <= t1 else (0.5 * (t0 + t1),) * 2


def axis_capsule(P: np.ndarray, u: np.ndarray, N: np.ndarray) -> Fitted:
    """The capsule along the unit direction u around the points P (n, 3) of least excess over
    them (module docstring, step 1): r on [r_min, r_min + the points' extent along u]."""
    from scipy.optimize import minimize_scalar

    e1, e2 = _frame(u)
    c2, r_min = enclosing_circle(np.column_stack([P @ e1, P @ e2]))
    tau, rho = P @ u, np.hypot(P @ e1 - c2[0], P @ e2 - c2[1])
    base = c2[0] * e1 + c2[1] * e2
    h_P = (P @ N.T).max(axis=0)

    def reach(r):
        t0, t1 = _segment_for(tau, rho, r)
        return float((np.maximum(N @ (base + t0 * u), N @ (base + t1 * u)) + r - h_P).max())

    span = float(np.ptp(tau))
    r = r_min
    if span > 0:
        found = minimize_scalar(reach, bounds=(r_min, r_min + span), method="bounded",
                                options={"xatol": 1e-7 * (r_min + span)}).x
        r = found if reach(found) < reach(r_min) else r_min
    t0, t1 = _segment_for(tau, rho, r)
    return _closed(P, base + t0 * u, base + t1 * u)


def fit_capsule(P: np.ndarray, N: np.ndarray | None = None) -> Fitted:
    """Of the capsules along the three principal axes of the points P (n, 3) [m], the one that
    reaches least beyond their hull; every point PAD_M inside it."""
    P = hull_points(np.asarray(P, float))
    N = directions() if N is None else N
    return min((axis_capsule(P, u, N) for u in principal_axes(P)), key=lambda f: excess(f, P, N))


def _closed(P: np.ndarray, a: np.ndarray, b: np.ndarray) -> Fitted:
    """The capsule on [a, b] whose radius takes every point in with PAD_M to spare (a sphere at the
    middle when the segment is shorter than SPHERE_BELOW_M)."""
    if np.linalg.norm(b - a) < SPHERE_BELOW_M:
        a = b = 0.5 * (a + b)
    out = Fitted(tuple(map(float, a)), tuple(map(float, b)), float(segment_distances(P, a, b).max()) + 2 * PAD_M)
    worst = float((segment_distances(P, np.array(out.a_m), np.array(out.b_m)) - out.radius_m).max())
    if not worst <= -PAD_M:  # never expected: containment is the fit's promise, so it is checked
        raise ArithmeticError(f"capsule fit: a point {worst:.3e} m outside its capsule")
    return out


# ---- a mesh: pieces and their capsules --------------------------------------------------------------
@dataclass(frozen=True)
class Piece:
    """A part of the mesh (its clipped triangles), its capsule and how far that reaches beyond
    the mesh vertices it holds [m]."""

    mesh: object  # trimesh.Trimesh
    fit: Fitted
    excess_m: float


def used_vertices(mesh) -> np.ndarray:
    """The vertices the mesh's triangles use (a slice keeps the others in its vertex array)."""
    return np.asarray(mesh.vertices, float)[np.unique(np.asarray(mesh.faces))]


def _piece(part, V_all: np.ndarray, N: np.ndarray) -> Piece:
    """The part's capsule and its excess over the part's points and the mesh's vertices it holds."""
    own = used_vertices(part)
    fit = fit_capsule(own, N)
    held = V_all[segment_distances(V_all, np.array(fit.a_m), np.array(fit.b_m)) <= fit.radius_m]
    return Piece(part, fit, excess(fit, np.vstack([own, held]), N))


def _halves(part, axis: np.ndarray, fraction: float) -> list:
    """The part cut in two across the axis at that fraction of its vertices' extent along it
    (trimesh's plane slice, no cap); empty halves dropped."""
    s = used_vertices(part) @ axis
    origin = (s.min() + fraction * (s.max() - s.min())) * axis
    halves = [part.slice_plane(origin, normal, cap=False) for normal in (axis, -axis)]
    return [h for h in halves if h is not None and len(h.faces)]


def _split(piece: Piece, V_all: np.ndarray, N: np.ndarray) -> list[Piece] | None:
    """The piece cut where its halves' capsules have the smaller largest excess, across one of its
    principal axes at one of CUTS of its extent; None when no cut leaves two non-empty halves."""
    best = None
    for axis in principal_axes(used_vertices(piece.mesh)):
        for fraction in CUTS:
            halves = _halves(piece.mesh, axis, fraction)
            if len(halves) == 2:
                pieces = [_piece(h, V_all, N) for h in halves]
                if best is None or max(p.excess_m for p in pieces) < max(p.excess_m for p in best):
                    best = pieces
    return best


def fit_mesh(mesh, max_pieces: int = MAX_CAPSULES) -> tuple[Piece, ...]:
    """The mesh's pieces and their capsules (module docstring, step 2): the splits' sequence up to
    max_pieces, of which the first whose worst excess is within KEEP_WITHIN_M of the least."""
    N = directions()
    V_all = used_vertices(mesh)
    seq = [(_piece(mesh, V_all, N),)]
    while len(seq[-1]) < max_pieces:
        pieces = seq[-1]
        worst = max(range(len(pieces)), key=lambda i: pieces[i].excess_m)
        halves = _split(pieces[worst], V_all, N)
        if halves is None:
            break
        seq.append(pieces[:worst] + tuple(halves) + pieces[worst + 1:])
    worst_of = [max(p.excess_m for p in pieces) for pieces in seq]
    return next(pieces for pieces, w in zip(seq, worst_of) if w <= min(worst_of) + KEEP_WITHIN_M)


# ---- mesh files and the cache ------------------------------------------------------------------------
def read_mesh(path: Path, scale=(1.0, 1.0, 1.0)):
    """The mesh of a file as one trimesh.Trimesh, its vertices scaled [m]. Raises MeshReadError with
    the reason when trimesh cannot read triangles from it."""
    import trimesh

    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for a bad file; the caller words the message
        raise MeshReadError(f"{type(exc).__name__}: {exc}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshReadError("no triangles")
    mesh.apply_transform(np.diag([*map(float, scale), 1.0]))
    if not np.all(np.isfinite(mesh.vertices)):
        raise MeshReadError("vertices that are not finite numbers")
    return mesh


def cache_dir() -> Path:
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    import platformdirs

    return Path(platformdirs.user_cache_dir("posture-opt")) / "collision-fit"


def cache_key(data: bytes, scale) -> str:
    """SHA-256 of the mesh file's bytes, its scale and the fit's parameters."""
    params = {"scale": [float(x) for x in scale], "version": FIT_VERSION, "max": MAX_CAPSULES,
              "keep": KEEP_WITHIN_M, "cuts": CUTS, "directions": N_DIRECTIONS, "pad": PAD_M}
    return hashlib.sha256(data + json.dumps(params, sort_keys=True).encode()).hexdigest()


def _from_json(text: str) -> tuple[Fitted, ...] | None:
    try:
        rows = json.loads(text)["primitives"]
        return tuple(Fitted(tuple(map(float, r[0:3])), tuple(map(float, r[3:6])), float(r[6])) for r in rows) or None
    except (ValueError, KeyError, TypeError, IndexError):
        return None  # a damaged entry is fitted again


def _to_json(fit: tuple[Fitted, ...], path: Path, scale) -> str:
    return json.dumps({"mesh": str(path), "scale": [float(x) for x in scale], "fit_version": FIT_VERSION,
                       "primitives": [[*f.a_m, *f.b_m, f.radius_m] for f in fit]}, indent=1)


def mesh_primitives(path: Path, scale=(1.0, 1.0, 1.0), use_cache: bool = True) -> tuple[Fitted, ...]:
    """The primitives holding the mesh file (its frame, scaled), from the cache when it has them."""
    data = Path(path).read_bytes()
    entry = cache_dir() / f"{cache_key(data, scale)}.json"
    if use_cache and entry.is_file():
        cached = _from_json(entry.read_text())
        if cached:
            return cached
    fit = tuple(p.fit for p in fit_mesh(read_mesh(path, scale)))
    if use_cache:
        _write_atomic(entry, _to_json(fit, path, scale))
    return fit


def _write_atomic(path: Path, text: str) -> None:
    """Write so that a concurrent reader sees the old file or the whole new one; a cache that
    cannot be written (a read-only home) only costs a fit next time."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    except OSError:
        pass
