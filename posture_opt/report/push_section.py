"""The push study's sentences: the largest push at the optimum against the fixed-force postures it
is compared with, and the shape of the optimum set, rendered from the numbers of
``Comparison.statics`` (``push_table``: study/push_rows.py; ``optimum_set``: study/optimum_set.py).
"""

from __future__ import annotations

from ..study.optimum_set import SET_TOL_N
from ..study.push_rows import initial_label

__all__ = ["initial_label", "compared_postures", "short_name", "more_sentence", "optimum_set_sentence"]


def compared_postures(c) -> str:
    """What the push is compared with: "the paper's postures" where they come from referenced files."""
    return "the paper's postures" if c.sources.get("initial") or c.sources.get("cases") else "the fixed-force postures"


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
