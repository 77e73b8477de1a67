"""The push study's report: the largest push at the optimum against the fixed-force postures it
is compared with, and the shape of the optimum set.

Postures compared, all evaluated with the push problem's own statics settings (weight,
friction, cones, CoP, torque limits: ``statics_data.push_block``), solved and gathered by
``posture_opt.study.run`` (this module solves nothing):

- the initial posture (the problem's initial design; "the paper's initial posture (Table N)"
  where it is the initial posture of the fixed-force problem with a ``reference`` block);
- the certified optimum of each fixed-force case beside the push file (``study.case_optima``);
- each solver's answer on the push problem.

"How much more": with P_opt the push F* (the best certified answer) and P the push at a
posture, ``more_N = P_opt - P`` and ``more_pct = 100 (P_opt - P) / P``.

Optimum set (:func:`optimum_set`): from the 1-D slices through the optimum (figures.slices),
the variables along which P stays within SET_TOL_N of P_opt wherever the IK reaches are "flat";
when exactly one variable is not, the interval of it where P >= P_opt - SET_TOL_N is bracketed by
the slice and its lower end bisected, and P below it is fitted by a line. The claim is then
checked at SLAB_CHECKS random postures inside that slab.
"""

from __future__ import annotations

import numpy as np

from ..problem.views import design_dict
from .paper import table_label
from ..study.statics_data import push_block

SET_TOL_N = 1e-3  # pushes within this of P_opt count as optimal (LP tolerance ~1e-6 N; GA/grid polish ~1e-6)
SLAB_CHECKS = 12
BISECTION_STEPS = 30


def initial_label(c) -> str:
    """The initial posture's name: the paper's (with its table) only where its source says so."""
    src = c.sources.get("initial")
    return f"the paper's initial posture ({table_label(src)})" if src else "the initial posture"


def compared_postures(c) -> str:
    """What the push is compared with: "the paper's postures" where they come from referenced files."""
    return "the paper's postures" if c.sources.get("initial") or c.sources.get("cases") else "the fixed-force postures"


def _row(posture, kind, design, push, P_opt, **extra) -> dict:
    push = push or {}
    P = push.get("largest_push_N")
    more = None if P is None or P_opt is None else P_opt - P
    return dict({"posture": posture, "kind": kind, "design": design, "largest_push_N": P,
                 "largest_push_status": push.get("largest_push_status", "not evaluated"),
                 "limited_by": push.get("limited_by", []), "more_N": more,
                 "more_pct": None if more is None or P <= 0 else 100.0 * more / P}, **extra)


def push_rows(c, statics: dict, cases: list[dict]) -> list[dict]:
    """The rows of the push table: the initial posture, case optima, each answer on the push problem."""
    p = c.problem
    P_opt = c.F_best
    rows = [_row(initial_label(c), "initial", design_dict(p, p.initial_design),
                 statics["initial"]["push"], P_opt)]
    for k in cases:
        name = f"{k['case']} certified optimum" if k.get("certified") else f"{k['case']} optimum (not certified)"
        rows.append(_row(name, "case", k.get("design"), k.get("push"), P_opt, case=k["case"], source=k.get("solver")))
    for r, blk in zip(c.results, statics["results"]):
        rows.append(_row(f"{p.name}: {r.solver}", "solver", blk["design"] if blk else None,
                         blk["push"] if blk else None,
                         P_opt, source=r.solver, status=r.status))
    return rows


def short_name(posture: str) -> str:
    """A posture's name without its table reference: "the paper's initial posture (Table 2)" -> "... posture"."""
    return posture.split(" (Table ")[0]


def more_sentence(c, rows: list[dict]) -> str:
    """How much more the robot can push at the push optimum than at the postures it is compared with."""
    b = c.best
    if b is None:
        return ("No solver found a posture that holds a push, so there is nothing to compare with "
                f"{compared_postures(c)}.")
    parts = []
    for row in rows:
        if row["kind"] == "solver":
            continue
        P = row["largest_push_N"]
        what = short_name(row["posture"])
        if P is None:
            parts.append(f"{what}: no push ({row['largest_push_status']})")
        else:
            parts.append(f"{row['more_N']:.2f} N (+{row['more_pct']:.1f} %) more than at {what} ({P:.2f} N)")
    cert = "certified" if c.best_certified else "not certified"
    return (f"At its optimum (`{b.solver}`, {cert}) the robot can push {c.F_best:.2f} N along the push direction: "
            + "; ".join(parts) + ".")


# ---- the optimum set ----------------------------------------------------------------------------
def _push_at(pm, st, design) -> float | None:
    return push_block(pm, design, st, relax=False)["largest_push_N"]


def optimum_set(c, sl: list[dict], st, seed: int = 0) -> dict | None:
    """The optimum set from the slices (module docstring); None without an optimum or slices."""
    p, b = c.problem, c.best
    if b is None or not sl:
        return None
    P_opt = c.F_best
    x0 = np.asarray(b.design, float)
    flat, varying = [], []
    for s in sl:
        F = np.concatenate([s["F"], s["zoom_F"]])
        F = F[np.isfinite(F)]
        dev = float(np.max(np.abs(F - P_opt))) if F.size else 0.0
        (flat if dev <= SET_TOL_N else varying).append((s, dev))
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

    def edge(inside, outside):
        """Bisect between an optimal x and a non-optimal one."""
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (inside + outside)
            val = P(mid)
            if val is not None and val >= P_opt - SET_TOL_N:
                inside = mid
            else:
                outside = mid
        return inside

    lo = xs[lo_i] if lo_i == 0 else edge(xs[lo_i], xs[lo_i - 1])
    hi = xs[hi_i] if hi_i == len(xs) - 1 else edge(xs[hi_i], xs[hi_i + 1])
    # above the last optimal point: only unreachable designs (NaN) -> the set ends at the bound
    # wherever the IK reaches; else P falls there too
    unreachable_above = hi_i < len(xs) - 1 and not np.isfinite(F[hi_i + 1:]).any()
    top = v.upper if unreachable_above or hi_i == len(xs) - 1 else hi
    out.update(variable=v.name, unit=v.unit, lower=v.to_file_units(lo), upper=v.to_file_units(top),
               reached_upper=v.to_file_units(hi), contiguous=bool(good[lo_i:hi_i + 1].all()),
               at_lower_bound=bool(lo_i == 0), at_upper_bound=bool(top == v.upper),
               unreachable_above=bool(unreachable_above))
    below = np.isfinite(F) & (xs < lo - 1e-9) & (F < P_opt - SET_TOL_N)
    if below.sum() >= 3:
        xf = np.array([v.to_file_units(x) for x in xs[below]])
        slope, icpt = np.polyfit(xf, F[below], 1)
        out["below"] = {"slope_N_per_unit": float(slope), "intercept_N": float(icpt),
                        "max_fit_error_N": float(np.max(np.abs(slope * xf + icpt - F[below]))),
                        "from": float(xf.min()), "points": int(below.sum())}
    # the claim checked away from the slices: random postures of the slab
    rng = np.random.default_rng(seed)
    D = rng.uniform(p.lower, p.upper, (SLAB_CHECKS, p.n_design))
    D[:, k] = rng.uniform(lo, top, SLAB_CHECKS)
    vals = [_push_at(p, st, d) for d in D]
    fin = [x for x in vals if x is not None]
    out["checks"] = {"n": SLAB_CHECKS, "reachable": len(fin),
                     "max_deviation_N": float(max(abs(x - P_opt) for x in fin)) if fin else None}
    return out


def optimum_set_sentence(c, os_: dict | None) -> str:
    if not os_ or "variable" not in os_:
        if os_ and os_["varying"]:
            return ("Along " + ", ".join(os_["varying"]) + " the largest push changes away from the optimum; along "
                    + (", ".join(os_["flat"]) or "no variable") + f" it stays within {SET_TOL_N:g} N of F*.")
        return ""
    v = os_["variable"]
    fmt = (lambda x: f"{x:.3f}") if os_["unit"] == "deg" else (lambda x: f"{x:.5f}")
    flat = ", ".join(os_["flat"])
    text = (f"The optimum is not a single posture but a slab: along {flat} (through the optimum) the largest push "
            f"stays within {SET_TOL_N:g} N of F* = {c.F_best:.3f} N wherever the IK reaches (largest deviation "
            + ", ".join(f"{n} {d:.1e} N" for n, d in os_["flat"].items()) + f"), and it equals F* for {v} from "
            f"{fmt(os_['lower'])} {os_['unit']} up to "
            + (f"the bound {fmt(os_['upper'])} {os_['unit']}" if os_["at_upper_bound"]
               else f"{fmt(os_['upper'])} {os_['unit']}")
            + (" wherever the IK reaches (at the optimum's other variables it reaches up to "
               f"{fmt(os_['reached_upper'])} "
               f"{os_['unit']})" if os_["unreachable_above"] else "") + ".")
    b = os_.get("below")
    if b:
        text += (f" Below {fmt(os_['lower'])} {os_['unit']} it falls on a line, P = {b['intercept_N']:.2f} + "
                 f"{b['slope_N_per_unit']:.2f} {v} [N, {v} in {os_['unit']}] (fit error at most "
                 f"{b['max_fit_error_N']:.1e} N over {b['points']} slice points), reaching the cap at the knee "
                 f"{v} = {fmt(os_['lower'])} {os_['unit']}.")
    ch = os_.get("checks")
    if ch and ch["reachable"]:
        text += (f" Check: at {ch['reachable']} of {ch['n']} random postures with {v} in that interval (the others "
                 f"out of reach) the largest push is F* within {ch['max_deviation_N']:.1e} N. Solvers may therefore "
                 "report different designs of the same push; a problem file's `tie_break` (most upright, "
                 "least joint motion) chooses one posture within the set.")
    return text
