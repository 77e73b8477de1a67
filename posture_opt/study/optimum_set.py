"""The shape of a push study's optimum set, from the landscape slices through the optimum.

With P_opt = F* (the best answer's largest push) and the 1-D slices of ``landscape.slices``
(whole bound and zoom, NaN where the IK does not reach):

- a variable is "flat" when P stays within SET_TOL_N of P_opt all along its slices, "varying"
  otherwise;
- when exactly one variable varies, the interval of it where P >= P_opt - SET_TOL_N is bracketed
  by its slice and each end bisected (BISECTION_STEPS linear programs per end); an end beyond
  which only unreachable designs lie is the bound itself (``unreachable_above``);
- below the interval, P is fitted by a line in the variable's file unit (``below``: slope,
  intercept, the largest fit error) where at least three slice points lie there;
- the claim is checked at SLAB_CHECKS random postures of the slab (the varying variable inside
  the interval, the others anywhere in their bounds; numpy's default_rng(seed)):
  ``checks.max_deviation_N`` = max |P - P_opt| over those the IK reaches.

Each P is one linear program (``statics_data.push_block`` without the relaxed families): up to
2 BISECTION_STEPS + SLAB_CHECKS = 72 programs.
"""

from __future__ import annotations

import numpy as np

from .statics_data import push_block

SET_TOL_N = 1e-3  # pushes within this of P_opt count as optimal (LP tolerance ~1e-6 N; GA/grid polish ~1e-6)
SLAB_CHECKS = 12
BISECTION_STEPS = 30


def _push_at(pm, st, design) -> float | None:
    return push_block(pm, design, st, relax=False)["largest_push_N"]


def _split(sl, P_opt):
    """(flat [(slice, largest deviation)], varying [(slice, deviation)]) by SET_TOL_N."""
    flat, varying = [], []
    for s in sl:
        F = np.concatenate([s["F"], s["zoom_F"]])
        F = F[np.isfinite(F)]
        dev = float(np.max(np.abs(F - P_opt))) if F.size else 0.0
        (flat if dev <= SET_TOL_N else varying).append((s, dev))
    return flat, varying


def _bisect(P, inside, outside, P_opt):
    """Bisect between an optimal x and a non-optimal one; returns the last optimal x."""
    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (inside + outside)
        val = P(mid)
        if val is not None and val >= P_opt - SET_TOL_N:
            inside = mid
        else:
            outside = mid
    return inside


def _below(v, xs, F, lo, P_opt) -> dict | None:
    """The line P = intercept + slope x (x in v's file unit) through the slice points below lo."""
    below = np.isfinite(F) & (xs < lo - 1e-9) & (F < P_opt - SET_TOL_N)
    if below.sum() < 3:
        return None
    xf = np.array([v.to_file_units(x) for x in xs[below]])
    slope, icpt = np.polyfit(xf, F[below], 1)
    return {"slope_N_per_unit": float(slope), "intercept_N": float(icpt),
            "max_fit_error_N": float(np.max(np.abs(slope * xf + icpt - F[below]))),
            "from": float(xf.min()), "points": int(below.sum())}


def optimum_set(c, sl: list[dict], st, seed: int = 0) -> dict | None:
    """The optimum set from the slices (module docstring); None without an optimum or slices.
    st: the push problem's Statics (statics_data.statics_of)."""
    p, b = c.problem, c.best
    if b is None or not sl:
        return None
    P_opt = c.F_best
    x0 = np.asarray(b.design, float)
    flat, varying = _split(sl, P_opt)
    out = {"tolerance_N": SET_TOL_N, "flat": {s["var"].name: dev for s, dev in flat},
           "varying": [s["var"].name for s, _ in varying]}
    if len(varying) != 1:
        return out
    s = varying[0][0]
    v, k = s["var"], s["k"]
    xs = np.concatenate([s["grid"], s["zoom_grid"]])
    F = np.concatenate([s["F"], s["zoom_F"]])
    order = np.argsort(xs)
    xs, F = xs[order], F[order]
    good = np.isfinite(F) & (F >= P_opt - SET_TOL_N)
    if not good.any():
        return out
    lo_i, hi_i = int(np.flatnonzero(good)[0]), int(np.flatnonzero(good)[-1])

    def P(x):
        d = x0.copy()
        d[k] = x
        return _push_at(p, st, d)

    lo = xs[lo_i] if lo_i == 0 else _bisect(P, xs[lo_i], xs[lo_i - 1], P_opt)
    hi = xs[hi_i] if hi_i == len(xs) - 1 else _bisect(P, xs[hi_i], xs[hi_i + 1], P_opt)
    # above the last optimal point: only unreachable designs (NaN) -> the set ends at the bound
    # wherever the IK reaches; else P falls there too
    unreachable_above = hi_i < len(xs) - 1 and not np.isfinite(F[hi_i + 1:]).any()
    top = v.upper if unreachable_above or hi_i == len(xs) - 1 else hi
    out.update(variable=v.name, unit=v.unit, lower=v.to_file_units(lo), upper=v.to_file_units(top),
               reached_upper=v.to_file_units(hi), contiguous=bool(good[lo_i:hi_i + 1].all()),
               at_lower_bound=bool(lo_i == 0), at_upper_bound=bool(top == v.upper),
               unreachable_above=bool(unreachable_above))
    line = _below(v, xs, F, lo, P_opt)
    if line is not None:
        out["below"] = line
    # the claim checked away from the slices: random postures of the slab
    rng = np.random.default_rng(seed)
    D = rng.uniform(p.lower, p.upper, (SLAB_CHECKS, p.n_design))
    D[:, k] = rng.uniform(lo, top, SLAB_CHECKS)
    vals = [_push_at(p, st, d) for d in D]
    fin = [x for x in vals if x is not None]
    out["checks"] = {"n": SLAB_CHECKS, "reachable": len(fin),
                     "max_deviation_N": float(max(abs(x - P_opt) for x in fin)) if fin else None}
    return out
