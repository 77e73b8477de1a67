"""The grid backend: exhaustive evaluation of the design box, then a local derivative-free polish.

Maths. With g = sign * F maximized (sign = +1 to maximize, -1 to minimize) over the box
lower <= d <= upper (n_design <= 3 unless ``max_design_variables`` allows more):

1. Coarse grid: the tensor grid of n_i = resolution points per variable (both bounds
   included, spacing h_i = (upper_i - lower_i) / (n_i - 1)), evaluated through
   ``problem.evaluate_batch`` in chunks of ``chunk_size`` designs (one mapped CasADi call
   each). A cell is feasible when the problem's constraint layer says so (every group within
   the problem's tolerance: posture_opt/problem/constraints.py); its violation is the layer's worst.
2. Polish (adaptive pattern search on local grids, derivative-free): the ``top_k`` best
   feasible cells, taken greedily best-first with at least ``separation`` cells between them
   (Chebyshev distance, so that a set of optima, not one neighbourhood, is polished), start one
   branch each with step h = h_0. An iteration evaluates the local grid of m = ``points`` per
   variable spanning center +- h (clipped to the box) and moves the center to its best feasible
   point if that improves g. If the best point lies on the local grid's edge the step grows,
   h <- ``grow`` h (the optimum is farther that way); otherwise it shrinks, h <- ``shrink`` h.
   A branch stops when max_i h_i / (upper_i - lower_i) < ``min_step_share``.
   Boundary projection: where an optimum lies on the feasibility boundary (the reach boundary
   of a straight arm) the objective falls off like sqrt(distance inside it), a ridge a lattice
   almost never lands on. So in each local grid, along the axis whose neighbouring points switch
   feasibility most often, the ``boundary_lines`` switching pairs with the best feasible end
   are bisected ``bisection_steps`` times; their feasible ends join the candidates (the search
   then moves along the boundary surface, where the objective is no longer cusped).
   Batching (the answer is the same, bit for bit, however it is batched): each iteration
   evaluates the local grids of all active branches in one batch, a point evaluated before
   (the inner points of a shrunk local grid, points clipped onto the box, a converged branch)
   looked up, not evaluated again; then the lines of all branches are bisected together,
   ``bisection_batch`` = k steps per batch: the batch holds every midpoint those k steps may
   need (2^k - 1 per line, the nodes of its bisection tree), so a line needs bisection_steps / k
   calls instead of bisection_steps, for (2^k - 1) / k times the points (default k = 2, or 1
   where a point costs a convex program: push-max). A midpoint equal to
   an end (a line bisected below its rounding) takes that end's verdict. ``evaluations``
   counts the points evaluated (speculative ones included).
3. The answer is the best feasible point evaluated, status ``optimal``. For up to three design
   variables this is the certificate the other backends are judged against: every region of
   the box is sampled at the stated resolution, and the polish settles the value around the
   best cells. It rests on one assumption, stated with the resolution in ``extra``: no better
   optimum hides in a basin narrower than a cell, or next to cells the coarse grid ranks below
   the ``top_k`` (no Lipschitz bound on the objective is used).

The near-optimal set (a non-unique optimum) is described by the points within a share
``near_optimal_gap`` of the possible improvement, F_best - F_initial: coarse cells and polished
branches, with their count and their extent in each variable (file units).
When no cell is feasible the status is ``infeasible`` and the message names the constraints
that no cell meets (unmet.py: a limb's IK in every cell, a joint's torque limit in every
IK-feasible cell, with the least |tau| there).
"""

from __future__ import annotations

import time

import numpy as np
from pydantic import Field, field_validator

from ..config.validation import Strict
from .base import Profile, make_result, sense_sign
from .registry import profile_error
from ..problem.views import design_dict, named_values
from .unmet import UnmetTally


name = "grid"
MAX_CELLS = 1_000_000_000  # cells of the coarse grid at most (hours of evaluation; memory of F per cell)
certifies = True  # within its stated assumption (module docstring, extra['assumption'])


class Options(Strict):
    resolution: int | list[int] = Field(100)  # points per design variable (bounds included), or one per variable
    chunk_size: int = Field(50_000, ge=1, le=1_000_000)  # designs per evaluate_batch call (memory: ~1 kB each)
    top_k: int = Field(8, ge=1)  # polished branches
    separation: int = Field(3, ge=0)  # min Chebyshev distance between polished cells [cells]
    points: int = Field(5, ge=3)  # local grid points per variable in one polish iteration
    iterations: int = Field(60, ge=0)  # polish iterations at most
    boundary_lines: int = Field(5, ge=0)  # feasibility-boundary pairs bisected per branch and iteration (0: none)
    bisection_steps: int = Field(20, ge=1)
    # bisection steps per evaluate_batch call (speculative; the same answer for any value); null: 2, or 1 where
    # each point costs a convex program (objectives over the statics program: push-max)
    bisection_batch: int | None = Field(None, ge=1)
    shrink: float = Field(0.5, gt=0, lt=1)  # step factor when a local grid brings no progress at its edge
    grow: float = Field(2.0, ge=1)  # step factor when the best point lies on the local grid's edge
    min_step_share: float = Field(1e-13, gt=0)  # a branch stops when its step / box width falls below this
    near_optimal_gap: float = Field(1e-3, ge=0)  # share of F_best - F_initial defining "near optimal"
    max_design_variables: int = Field(3, ge=1)  # refuse larger boxes unless raised

    @field_validator("resolution")
    @classmethod
    def _at_least_two(cls, v):
        # the length of a list is checked at solve time, against the problem's design variables
        values = v if isinstance(v, list) else [v]
        if not values or any(r < 2 for r in values):
            raise ValueError(f"an integer >= 2 (both bounds), or a non-empty list of them, one per design "
                             f"variable (found {v})")
        return v


def available() -> bool:
    return True


def _resolution(problem, profile: Profile) -> np.ndarray:
    opts = profile.options
    res = opts.resolution if isinstance(opts.resolution, list) else [opts.resolution] * problem.n_design
    if len(res) != problem.n_design or any(r < 2 for r in res):
        raise profile_error(profile, ("options", "resolution"),
                            f"an integer >= 2 or a list of {problem.n_design} of them, one per design variable "
                            f"({', '.join(v.name for v in problem.design)})", str(opts.resolution))
    cells = int(np.prod([int(r) for r in res], dtype=object))
    if cells > MAX_CELLS:
        raise profile_error(profile, ("options", "resolution"),
                            f"at most {MAX_CELLS:.0e} cells in all (resolution^{problem.n_design} here)",
                            f"{opts.resolution}: {cells:.3g} cells")
    return np.array(res, int)


def _evaluate(problem, D: np.ndarray, chunk: int, tally: UnmetTally | None = None, violation: bool = True) -> dict:
    """Objective, feasibility and (unless ``violation`` is False) the worst violation for designs
    D (N, n_design), in chunks; each chunk is also counted into ``tally`` when given."""
    out = {k: [] for k in ("F", "feasible") + (("violation",) if violation else ())}
    for i in range(0, D.shape[0], chunk):
        ev = problem.evaluate_batch(D[i:i + chunk])
        v = problem.violations(ev)
        out["F"].append(ev["objective"][:, 0])
        out["feasible"].append(v.feasible & np.isfinite(ev["objective"][:, 0]))
        if violation:
            out["violation"].append(v.worst)
        if tally is not None:
            tally.add(ev)
    return {k: np.concatenate(v) for k, v in out.items()}


def _cells(axes, flat_idx) -> np.ndarray:
    sub = np.unravel_index(flat_idx, tuple(len(a) for a in axes))
    return np.column_stack([a[s] for a, s in zip(axes, sub)])


def _coarse(problem, axes, chunk: int) -> dict:
    """Evaluate every grid cell; keeps F, feasibility and violation per cell, and per-constraint counts."""
    N = int(np.prod([len(a) for a in axes]))
    F = np.empty(N)
    feas = np.zeros(N, bool)
    viol = np.empty(N)
    tally = UnmetTally(problem)
    for i in range(0, N, chunk):
        idx = np.arange(i, min(N, i + chunk))
        r = _evaluate(problem, _cells(axes, idx), chunk, tally)
        F[idx], feas[idx], viol[idx] = r["F"], r["feasible"], r["violation"]
    return {"F": F, "feasible": feas, "violation": viol, "tally": tally, "reachable": tally.reachable, "N": N}


def _pick_centers(g: np.ndarray, shape, k: int, sep: int) -> list[int]:
    """Best-first feasible cells (g > -inf) at least ``sep`` cells apart (Chebyshev)."""
    order = np.argsort(-g, kind="stable")
    order = order[np.isfinite(g[order])]
    chosen, subs = [], []
    for idx in order:
        s = np.array(np.unravel_index(idx, shape))
        if all(np.max(np.abs(s - t)) >= sep for t in subs):
            chosen.append(int(idx))
            subs.append(s)
            if len(chosen) == k:
                break
    return chosen


class _Memo:
    """The polish's evaluations, memoized by each design's bytes.

    A polish revisits points exactly: a local grid shrunk around an unmoved center shares its
    3^n inner points with the last one, points clipped onto the box coincide, a converged
    branch's step falls below the rounding of its center, and every bisected line's feasible
    end was evaluated before. Each request evaluates only the designs not seen yet, all of them
    in one evaluate_batch call (chunked at ``chunk``); the rest are looked up. A point's values
    do not depend on the batch it is evaluated in (problem/types.py), so the polish is the same, bit
    for bit, as evaluating every request in full.
    """

    def __init__(self, problem, chunk: int):
        self.problem, self.chunk = problem, chunk
        self.index: dict[bytes, int] = {}  # design bytes -> slot
        self.F, self.feasible = np.empty(1024), np.zeros(1024, bool)  # by slot, grown by doubling
        self.evaluations = self.calls = 0

    def __call__(self, D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(F, feasible) of designs D (..., n_design), shaped D.shape[:-1]."""
        n = D.shape[-1]
        flat = np.ascontiguousarray(D.reshape(-1, n), dtype=float)
        buf, width, index = flat.tobytes(), flat.itemsize * n, self.index
        start = len(index)
        # a new key gets the next slot (len(index) before it is inserted), so slots follow first sight
        slots = np.fromiter((index.setdefault(buf[i:i + width], len(index)) for i in range(0, len(buf), width)),
                            int, flat.shape[0])
        k = len(index) - start
        if k:
            seen = np.flatnonzero(slots >= start)
            rows = seen[np.unique(slots[seen], return_index=True)[1]]  # the first row of each new slot, in order
            r = _evaluate(self.problem, flat[rows], self.chunk, violation=False)
            while start + k > self.F.size:
                self.F, self.feasible = np.resize(self.F, 2 * self.F.size), np.resize(self.feasible, 2 * self.F.size)
            self.F[start:start + k], self.feasible[start:start + k] = r["F"], r["feasible"]
            self.evaluations += k
            self.calls += -(-k // self.chunk)
        return self.F[slots].reshape(D.shape[:-1]), self.feasible[slots].reshape(D.shape[:-1])


def _polish(problem, centers: np.ndarray, g_centers: np.ndarray, h0: np.ndarray, opts: Options, sign: float):
    """Adaptive local grids around each center (one branch per center), with boundary projection.

    Per iteration: the local grids of all active branches in one batch (``_Memo``: only points
    not evaluated before), then the bisection of all their boundary lines together
    (``_bisect``: ``bisection_batch`` steps per batch). Returns the final centers, their g, the
    final step per branch (n_branch, n_design), the iterations run, and the evaluations spent.
    """
    lo, hi = problem.lower, problem.upper
    n, m = problem.n_design, opts.points
    c, gc = centers.copy(), g_centers.copy()
    H = np.tile(h0, (len(c), 1))
    offsets = np.stack(np.meshgrid(*[np.linspace(-1, 1, m)] * n, indexing="ij"), axis=-1).reshape(-1, n)
    memo = _Memo(problem, opts.chunk_size)
    iters = 0
    for _ in range(opts.iterations):
        active = np.flatnonzero(np.max(H / (hi - lo), axis=1) >= opts.min_step_share)
        if active.size == 0:
            break
        iters += 1
        A = active.size
        D = np.clip(c[active, None, :] + offsets[None, :, :] * H[active, None, :], lo, hi)
        F, feas = memo(D)
        g = np.where(feas, sign * F, -np.inf)
        j = np.argmax(g, axis=1)
        g_new, d_new = g[np.arange(A), j], D[np.arange(A), j]
        edge = np.any(np.abs(offsets[j]) == 1, axis=1)
        if opts.boundary_lines > 0:
            owner, Y, gy = _boundary_points(memo, D, feas, F, g, opts, sign)
            for q in np.flatnonzero(np.isfinite(gy)):
                a = owner[q]
                if gy[q] > g_new[a]:
                    g_new[a], d_new[a], edge[a] = gy[q], Y[q], True  # moved along the boundary: keep the step
        better = g_new > gc[active]
        moved = active[better]
        c[moved] = d_new[better]
        gc[moved] = g_new[better]
        H[active[better & edge]] *= opts.grow  # progress at the window's edge: keep going, farther
        H[active[~(better & edge)]] *= opts.shrink  # no progress, or the best is inside: zoom in
    return c, gc, H, iters, memo.evaluations


def _boundary_pairs(feas: np.ndarray, F: np.ndarray, g: np.ndarray, D: np.ndarray, m: int, n: int, lines: int):
    """One branch's bisection lines: (feasible ends (P, n), their F (P,), infeasible ends (P, n)).

    feas / F / g (m^n,), D (m^n, n) its local grid. The axis along which neighbouring points
    switch feasibility most often (the first such axis); on each grid line along it that
    switches, the switching pair whose feasible end has the best g (the first such pair); the
    ``lines`` pairs with the best feasible ends (ties in line order).
    """
    fz = feas.reshape((m,) * n)
    switches = [np.count_nonzero(np.diff(fz.astype(np.int8), axis=k)) for k in range(n)]
    k = int(np.argmax(switches))
    if switches[k] == 0:
        return None
    fk = np.moveaxis(fz, k, -1).reshape(-1, m)
    gk = np.moveaxis(g.reshape((m,) * n), k, -1).reshape(-1, m)
    Fk = np.moveaxis(F.reshape((m,) * n), k, -1).reshape(-1, m)
    Dk = np.moveaxis(D.reshape((m,) * n + (n,)), k, -2).reshape(-1, m, n)
    cut = fk[:, :-1] != fk[:, 1:]  # (lines, m - 1): a switch between s and s + 1
    s = np.arange(m - 1)
    f_end = np.where(fk[:, :-1], s, s + 1)  # the feasible end of each pair (where there is a switch)
    i_end = np.where(fk[:, :-1], s + 1, s)
    g_end = np.where(cut, np.take_along_axis(gk, f_end, axis=1), -np.inf)  # feasible g is finite
    best = np.argmax(g_end, axis=1)  # the first best pair per line
    rows = np.flatnonzero(cut.any(axis=1))
    rows = rows[np.argsort(-g_end[rows, best[rows]], kind="stable")][:lines]
    fe, ie = f_end[rows, best[rows]], i_end[rows, best[rows]]
    return Dk[rows, fe], Fk[rows, fe], Dk[rows, ie]


def _boundary_points(memo: _Memo, D, feas, F, g, opts: Options, sign: float):
    """Bisect the feasibility boundary inside each branch's local grid.

    D (A, m^n, n) local grids, feas / F / g (A, m^n). Per branch the pairs of
    ``_boundary_pairs``; all branches' pairs are bisected together (``_bisect``). Returns owner
    branch, feasible ends (P, n) and their g.
    """
    A, _, n = D.shape
    owner, Yf, Fy, Yi = [], [], [], []
    for a in range(A):
        pairs = _boundary_pairs(feas[a], F[a], g[a], D[a], opts.points, n, opts.boundary_lines)
        if pairs is not None:
            owner.append(np.full(len(pairs[0]), a)), Yf.append(pairs[0]), Fy.append(pairs[1]), Yi.append(pairs[2])
    if not owner:
        return np.zeros(0, int), np.zeros((0, n)), np.zeros(0)
    Yf, Fy = _bisect(memo, np.concatenate(Yf), np.concatenate(Fy), np.concatenate(Yi), opts)
    return np.concatenate(owner), Yf, sign * Fy


def _same_bytes(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Rows equal bit for bit (0.0 and -0.0 differ: the model may tell them apart)."""
    return np.all(X.view(np.uint64) == Y.view(np.uint64), axis=-1)


def _bisect(memo: _Memo, Yf: np.ndarray, Fy: np.ndarray, Yi: np.ndarray, opts: Options):
    """``bisection_steps`` bisections of the segments [Yf, Yi] (P, n) (Yf feasible with objective
    Fy, Yi not): M = (Yf + Yi) / 2 replaces Yf where feasible, else Yi.

    ``bisection_batch`` = k steps per evaluate_batch call: each call evaluates every midpoint the
    next k steps may need, the 2^k - 1 nodes of each line's bisection tree (the node reached by
    outcomes o_1..o_d has the interval the sequential steps would have after them, built by the
    same arithmetic), then walks the tree by the outcomes. So the lines end where the sequential
    bisection ends, bit for bit, for any k: a larger k trades points for calls. A midpoint equal
    to an end (a line bisected below its rounding) is that end's verdict, not evaluated; the
    others go through the memo (a line bisected again in the next iteration repeats its
    midpoints). Returns the final Yf and their F.
    """
    Yf, Fy, Yi = Yf.copy(), Fy.copy(), Yi.copy()
    P, n = Yf.shape
    done = 0
    per_call = opts.bisection_batch or (1 if memo.problem.statics_objective else 2)
    while done < opts.bisection_steps:
        k = min(per_call, opts.bisection_steps - done)
        ends_f, ends_i, mids = [Yf[:, None, :]], [Yi[:, None, :]], []
        for d in range(k):  # level d: 2^d nodes per line; children 2j (M feasible) and 2j + 1 (not)
            M = 0.5 * (ends_f[d] + ends_i[d])
            mids.append(M)
            if d + 1 < k:
                ends_f.append(np.stack([M, ends_f[d]], axis=2).reshape(P, 2 ** (d + 1), n))
                ends_i.append(np.stack([ends_i[d], M], axis=2).reshape(P, 2 ** (d + 1), n))
        M = np.concatenate([x.reshape(-1, n) for x in mids])
        at_f = _same_bytes(M, np.concatenate([x.reshape(-1, n) for x in ends_f]))
        at_i = _same_bytes(M, np.concatenate([x.reshape(-1, n) for x in ends_i])) & ~at_f
        ok, FM = at_f.copy(), np.full(len(M), np.nan)
        need = np.flatnonzero(~(at_f | at_i))
        if need.size:
            FM[need], ok[need] = memo(M[need])
        node, base = np.zeros(P, int), 0
        for d in range(k):
            idx = base + np.arange(P) * 2 ** d + node
            o, Md = ok[idx], M[idx]
            moved = o & ~at_f[idx]  # a new feasible end, with its objective (an end kept keeps its own)
            Fy[moved] = FM[idx][moved]
            Yf[o], Yi[~o] = Md[o], Md[~o]
            node = 2 * node + ~o
            base += P * 2 ** d
        done += k
    return Yf, Fy


def solve(problem, profile: Profile, seed: int | None):
    t0 = time.perf_counter()
    opts: Options = profile.options
    if problem.n_design > opts.max_design_variables:
        raise profile_error(profile, ("options", "max_design_variables"),
                            f">= {problem.n_design} to grid {problem.n_design} design variables "
                            f"({', '.join(v.name for v in problem.design)}); the grid certifies up to "
                            f"{opts.max_design_variables}", str(opts.max_design_variables))
    sign = sense_sign(problem)
    res = _resolution(problem, profile)
    axes = [np.linspace(v.lower, v.upper, n) for v, n in zip(problem.design, res)]
    h0 = (problem.upper - problem.lower) / (res - 1)
    _warn_if_long(problem, int(np.prod(res)))
    co = _coarse(problem, axes, opts.chunk_size)
    extra = {"resolution": res.tolist(), "cells_evaluated": co["N"], "feasible_cells": int(co["feasible"].sum()),
             "reachable_cells": co["reachable"],
             "spacing": design_dict(problem, h0),
             "assumption": "no better optimum in a basin narrower than a cell, or next to cells ranked below "
                           "the polished ones"}
    wall = lambda: time.perf_counter() - t0  # noqa: E731

    if not co["feasible"].any():
        k = int(np.argmin(co["violation"]))
        msg = _infeasible_message(problem, co)
        return make_result(problem, profile, design=_cells(axes, [k])[0], status="infeasible",
                           raw_status="no feasible cell", message=msg, wall_time_s=wall(), evaluations=co["N"],
                           seed=seed, extra=extra)

    g = np.where(co["feasible"], sign * co["F"], -np.inf)
    shape = tuple(res)
    idx = _pick_centers(g, shape, opts.top_k, opts.separation)
    centers = _cells(axes, idx)
    c, gc, H, iters, n_polish = _polish(problem, centers, g[idx], h0, opts, sign)
    b = int(np.argmax(gc))
    best, F_best = c[b], sign * gc[b]
    F_init = float(problem.evaluate(problem.initial_design)["objective"][0])
    tol = opts.near_optimal_gap * abs(F_best - F_init)
    near_cells = np.flatnonzero(g >= sign * F_best - tol)
    near_branches = np.flatnonzero(gc >= sign * F_best - tol)
    extra.update({
        "best_coarse": {"design": design_dict(problem, centers[0]), "objective": float(sign * g[idx[0]])},
        "refinement": {"iterations": iters, "branches": len(idx), "points": opts.points,
                       "boundary_lines": opts.boundary_lines, "bisection_steps": opts.bisection_steps,
                       "evaluations": n_polish,
                       "final_step_best": design_dict(problem, H[b])},
        "polished": [{"from": design_dict(problem, centers[i]), "design": design_dict(problem, c[i]),
                      "objective": float(sign * gc[i])} for i in range(len(idx))],
        "near_optimal": {"gap_share": opts.near_optimal_gap, "tolerance": tol,
                         "coarse_cells": _spread(problem, _cells(axes, near_cells)),
                         "polished_branches": _spread(problem, c[near_branches])},
    })
    return make_result(problem, profile, design=best, status="optimal",
                       raw_status=f"grid {'x'.join(map(str, res))} + {iters} polish iterations",
                       message=f"certified at resolution {'x'.join(map(str, res))}; {len(near_branches)} of "
                               f"{len(idx)} polished branches within {tol:.3g} of the best",
                       wall_time_s=wall(), evaluations=co["N"] + n_polish, seed=seed, extra=extra)


SECONDS_PER_PROGRAM = 7.5e-4  # one statics program per cell (an LP ~0.3-0.8 ms here, a QP ~1.8 ms)
LONG_RUN_S = 30.0


def _warn_if_long(problem, cells: int) -> None:
    """Say before it starts when the coarse grid alone will take minutes: an objective that solves a
    convex program per cell (a push, a balanced torque objective) on a fine grid."""
    if not problem.statics_objective:
        return
    estimate = cells * SECONDS_PER_PROGRAM
    if estimate >= LONG_RUN_S:
        import sys

        print(f"grid: {cells:,} cells, each a statics program: about {estimate:.0f} s before the polish "
              "(solvers/grid-coarse.yaml is sized for such objectives)", file=sys.stderr)


def _infeasible_message(problem, co) -> str:
    """Name the constraints no cell meets (unmet.py, shared with IPOPT's starts)."""
    N = co["N"]
    parts = co["tally"].parts("cells")
    if not parts:
        parts.append("each constraint is met somewhere, never all at once "
                     f"({co['reachable']} of {N} cells reachable)")
    return f"no feasible cell among {N}: " + "; ".join(parts)


def _spread(problem, D: np.ndarray) -> dict:
    """Count and extent per variable (file units) of a set of designs (M, n_design)."""
    if D.shape[0] == 0:
        return {"count": 0}
    U = np.array([problem.design_in_file_units(row) for row in D])
    return {"count": int(D.shape[0]), "min": named_values(problem, U.min(axis=0)),
            "max": named_values(problem, U.max(axis=0)),
            "spread": named_values(problem, U.max(axis=0) - U.min(axis=0))}
