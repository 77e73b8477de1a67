"""The objective around the optimum: the numbers of a report's landscape figures.

With x0 the centre (the best answer's design, else the initial design), for each design variable
k, the others held at x0 (SI units throughout):

    slice k     F along the whole bound [l_k, u_k]                      (N points + x0_k)
    zoom k      F along x0_k +- ZOOM_SHARE (u_k - l_k), clipped         (N points + x0_k)
    span k      max - min of the feasible F of slice k
    contour     F over the two variables of the largest spans (``important_pair``), an
                M x M grid over their bounds, the others at x0

F is the problem's objective where the problem's one verdict (``problem.violations(out).feasible``)
holds and F is finite, NaN elsewhere; every point through ``problem.evaluate_batch``. A statics
objective costs one linear program per point, so its landscapes are coarser (N, M =
N_SLICE_STATICS, N_CONTOUR_STATICS against N_SLICE, N_CONTOUR).

``landscape(c)`` returns the JSON-ready block of results.json (NaN as null, see ``as_json``);
``slices_of(block, problem)`` gives the slices back as arrays for the figures and the optimum set.
"""

from __future__ import annotations

import numpy as np

N_SLICE = 241  # points per 1-D slice
N_CONTOUR = 101  # points per axis of the 2-D contour
# a statics objective costs one linear program per point (~5 ms): coarser landscapes
N_SLICE_STATICS = 61
N_CONTOUR_STATICS = 31
ZOOM_SHARE = 0.05  # the zoomed 1-D slices span the optimum +- this share of each variable's range


def landscape_resolution(problem) -> tuple[int, int]:
    """(points per 1-D slice, points per axis of the 2-D contour) for this problem's objective."""
    return (N_SLICE_STATICS, N_CONTOUR_STATICS) if problem.statics_objective else (N_SLICE, N_CONTOUR)


def landscape_center(c) -> np.ndarray:
    """x0: the best answer's design (SI), else the problem's initial design."""
    b = c.best
    return np.array(b.design, float) if b is not None and b.design is not None else c.problem.initial_design.copy()


def feasible_objective(problem, out) -> np.ndarray:
    """F where feasible (the problem's one verdict, problem.violations(out).feasible), NaN elsewhere."""
    F = np.asarray(out["objective"], float)[:, 0]
    ok = problem.violations(out).feasible & np.isfinite(F)
    return np.where(ok, F, np.nan)


def slices(c, n: int | None = None, zoom_share: float = ZOOM_SHARE) -> list[dict]:
    """Per design variable: ``var``, ``k``, ``grid``/``F`` (whole bound), ``zoom_grid``/``zoom_F`` and
    ``span`` (module docstring), as numpy arrays."""
    p = c.problem
    n = landscape_resolution(p)[0] if n is None else n
    x0 = landscape_center(c)
    out = []
    for k, v in enumerate(p.design):
        half = zoom_share * (v.upper - v.lower)
        full = np.union1d(np.linspace(v.lower, v.upper, n), [x0[k]])
        zoom = np.union1d(np.linspace(max(v.lower, x0[k] - half), min(v.upper, x0[k] + half), n), [x0[k]])
        grid = np.concatenate([full, zoom])
        D = np.repeat(x0[None, :], grid.size, axis=0)
        D[:, k] = grid
        F = feasible_objective(p, p.evaluate_batch(D))
        Ff, Fz = F[:full.size], F[full.size:]
        span = float(np.nanmax(Ff) - np.nanmin(Ff)) if np.isfinite(Ff).any() else 0.0
        out.append({"var": v, "k": k, "grid": full, "F": Ff, "zoom_grid": zoom, "zoom_F": Fz, "span": span})
    return out


def important_pair(sl: list[dict]) -> tuple[int, int] | None:
    """The two variables along which F varies most (largest feasible range on the slices)."""
    if len(sl) < 2:
        return None
    order = sorted(range(len(sl)), key=lambda i: -sl[i]["span"])
    return tuple(sorted(order[:2]))


def contour(c, pair: tuple[int, int], n: int | None = None) -> dict:
    """F over the variables ``pair`` = (i, j) on an n x n grid of their bounds, the others at x0:
    ``grid_i``, ``grid_j`` (n,) SI and ``F`` (n, n), row r at grid_j[r], column s at grid_i[s]."""
    p = c.problem
    n = landscape_resolution(p)[1] if n is None else n
    i, j = pair
    vi, vj = p.design[i], p.design[j]
    x0 = landscape_center(c)
    gi, gj = np.linspace(vi.lower, vi.upper, n), np.linspace(vj.lower, vj.upper, n)
    Gi, Gj = np.meshgrid(gi, gj)
    D = np.repeat(x0[None, :], Gi.size, axis=0)
    D[:, i], D[:, j] = Gi.ravel(), Gj.ravel()
    F = feasible_objective(p, p.evaluate_batch(D)).reshape(Gi.shape)
    return {"pair": [i, j], "grid_i": gi, "grid_j": gj, "F": F}


def as_json(x):
    """An array (any shape) as nested lists of floats, NaN and infinities as None (JSON null)."""
    a = np.asarray(x, float)
    if a.ndim == 0:
        return float(a) if np.isfinite(a) else None
    return [as_json(row) for row in a]


def from_json(x) -> np.ndarray:
    """as_json's inverse: nested lists with None -> a float array with NaN there."""
    if isinstance(x, list):
        return np.array([from_json(v) for v in x], float) if x else np.zeros(0)
    return np.nan if x is None else float(x)


def landscape(c) -> dict:
    """The landscape block of results.json: the slices, the pair and its contour (module docstring)."""
    p = c.problem
    n1, n2 = landscape_resolution(p)
    sl = slices(c, n1)
    pair = important_pair(sl)
    return block(c, sl, pair, None if pair is None else contour(c, pair, n2))


def block(c, sl, pair, cont) -> dict:
    """The JSON-ready landscape block of slices, pair and contour already computed."""
    p = c.problem
    n1, n2 = landscape_resolution(p)
    return {"center_si": as_json(landscape_center(c)), "points_per_slice": n1, "points_per_axis": n2,
            "zoom_share": ZOOM_SHARE,
            "slices": [{"variable": s["var"].name, "k": s["k"], "grid_si": as_json(s["grid"]), "F": as_json(s["F"]),
                        "zoom_grid_si": as_json(s["zoom_grid"]), "zoom_F": as_json(s["zoom_F"]), "span": s["span"]}
                       for s in sl],
            "pair": None if pair is None else list(pair),
            "contour": None if cont is None else {"grid_i_si": as_json(cont["grid_i"]),
                                                  "grid_j_si": as_json(cont["grid_j"]), "F": as_json(cont["F"])}}


def slices_of(blk: dict, problem) -> list[dict]:
    """The slices of a landscape block as ``slices`` returns them (arrays, NaN where infeasible)."""
    return [{"var": problem.design[s["k"]], "k": s["k"], "grid": from_json(s["grid_si"]), "F": from_json(s["F"]),
             "zoom_grid": from_json(s["zoom_grid_si"]), "zoom_F": from_json(s["zoom_F"]), "span": s["span"]}
            for s in blk["slices"]]


def contour_of(blk: dict) -> dict | None:
    """The contour of a landscape block as arrays (``contour``'s form), None without one."""
    cont = blk.get("contour")
    if cont is None:
        return None
    return {"pair": blk["pair"], "grid_i": from_json(cont["grid_i_si"]), "grid_j": from_json(cont["grid_j_si"]),
            "F": from_json(cont["F"])}
