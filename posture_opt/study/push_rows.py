"""The rows of a push study's table: the largest push at each posture it is compared with.

Postures, all evaluated with the push problem's own statics settings (``statics_data.push_block``):
the initial posture ("the paper's initial posture (Table N)" where it is the initial posture of
the fixed-force problem with a ``reference`` block), the optimum of each fixed-force case beside
the push file (``run.case_optima``), and each solver's answer on the push problem.

"How much more": with P_opt the push F* (the best answer) and P the push at a posture,
``more_N = P_opt - P`` and ``more_pct = 100 (P_opt - P) / P``.
"""

from __future__ import annotations

from ..problem.views import design_dict
from .paper import table_label


def initial_label(c) -> str:
    """The initial posture's name: the paper's (with its table) only where its source says so."""
    src = c.sources.get("initial")
    return f"the paper's initial posture ({table_label(src)})" if src else "the initial posture"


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
