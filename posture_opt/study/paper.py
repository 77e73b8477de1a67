"""The paper's published numbers (a problem's ``reference`` block) against the answers here.

The paper prints four metrics of its GA's posture, not the pose, so its objective value is
recovered from the metrics where an identity allows it. With x_i = |tau_i|/tau_max_i, n joints,
S1 = sum x_i = (sum of torque ratio)/100 and D = sum (x_i - mean x)^2 (the sum of deviation):

    sum x_i^2 = D + S1^2 / n                              (expanding the square)
    rate_of_remaining_torque  F = sum (1 - x_i^2) = n - D - S1^2/n      exact
    torque_ratio_std          F = sqrt(D / n)                           exact
    min_remaining_torque      F = minimum remaining torque              printed directly
    sum_torque_ratio          F = S1;   sum_torque  F = sum of torque

The paper rounds its metrics to the decimals of :data:`PRINTED_DECIMALS`; the uncertainty of a
recovered F is that half-unit rounding propagated linearly (sum of |dF/dm| * half unit).

Where the reference block gives the whole design (every design variable), its posture is drawn
beside the answers: ``reference_posture`` evaluates it once (the IK's joint angles).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..model.objectives import METRIC_NAMES

PRINTED_DECIMALS = {"sum_torque_Nm": 4, "sum_torque_ratio_pct": 2, "min_remaining_torque_Nm": 2, "sum_deviation": 4}
OBJECTIVE_UNITS = {"min_remaining_torque": "Nm", "sum_torque": "Nm", "max_push_force": "N"}

_FORMULAS = {
    "rate_of_remaining_torque": (("sum_torque_ratio_pct", "sum_deviation"),
                                 lambda m, n: n - m["sum_deviation"] - (m["sum_torque_ratio_pct"] / 100) ** 2 / n,
                                 "F = n - D - S1^2/n from the sum of deviation D and S1 = sum of torque ratio / 100"),
    "torque_ratio_std": (("sum_deviation",), lambda m, n: math.sqrt(max(m["sum_deviation"], 0.0) / n),
                         "F = sqrt(D / n) from the sum of deviation D"),
    "min_remaining_torque": (("min_remaining_torque_Nm",), lambda m, n: m["min_remaining_torque_Nm"],
                             "F = the printed minimum remaining torque"),
    "sum_torque_ratio": (("sum_torque_ratio_pct",), lambda m, n: m["sum_torque_ratio_pct"] / 100,
                         "F = sum of torque ratio / 100"),
    "sum_torque": (("sum_torque_Nm",), lambda m, n: m["sum_torque_Nm"], "F = the printed sum of torque"),
}


def units(problem) -> str:
    return OBJECTIVE_UNITS.get(problem.objective.name, "") if problem.objective else ""


def objective_from_metrics(kind: str, metrics: dict, n: int):
    """(F, half-unit rounding uncertainty, formula text), or None when the metrics do not allow it."""
    spec = _FORMULAS.get(kind)
    if spec is None or any(k not in metrics for k in spec[0]):
        return None
    keys, fn, text = spec
    F = float(fn(metrics, n))
    unc = 0.0
    for k in keys:
        h = 0.5 * 10.0 ** -PRINTED_DECIMALS[k]
        up, dn = dict(metrics), dict(metrics)
        up[k] += h
        dn[k] -= h
        unc += abs(fn(up, n) - fn(dn, n)) / 2
    return F, unc, text


def source_of(problem) -> str | None:
    """The source of the problem file's ``reference`` block (e.g. "Choi & Hong 2008, Table 6 ..."),
    None for a problem without one: a report speaks of "the paper" only where this is not None,
    so that a user's own problem reads as theirs."""
    ref = getattr(problem, "reference", None) if problem is not None else None
    return None if ref is None else (ref.source or "the reference")


def table_label(source: str) -> str:
    m = re.search(r"Table\s+\d+", source or "")
    return m.group(0) if m else "published"


@dataclass(frozen=True)
class PaperComparison:
    source: str
    note: str
    label: str  # e.g. "Table 6"
    metrics: dict  # the paper's printed metrics
    design: dict  # whatever pose components the paper states (file units)
    F_paper: float | None
    F_uncertainty: float | None
    formula: str
    F_best: float | None
    best_solver: str | None
    verdict: str

    def to_json(self) -> dict:
        return {"source": self.source, "note": self.note, "table": self.label, "metrics": self.metrics,
                "design": self.design, "objective_from_metrics": self.F_paper,
                "objective_rounding_uncertainty": self.F_uncertainty, "formula": self.formula,
                "verdict": self.verdict}


def metric_differs(name: str, ours: float, theirs: float) -> bool:
    """True when our metric differs from the paper's beyond the paper's printed rounding."""
    return abs(ours - theirs) > 0.5 * 10.0 ** -PRINTED_DECIMALS.get(name, 4) + 1e-12


def verdict(problem, F_ours: float, who: str, F_paper: float, unc: float, F_initial: float,
            certified: bool = False) -> str:
    """One sentence: which posture is better under this model, and by how much."""
    s = 1.0 if problem.objective.sense == "maximize" else -1.0
    u = units(problem)
    unit = f" {u}" if u else ""
    d = s * (F_ours - F_paper)
    possible = s * (F_ours - F_initial)
    if abs(F_ours - F_paper) <= unc:
        return (f"{who} (F = {F_ours:.6g}) and the paper's reported posture (F = {F_paper:.6g} ± {unc:.2g}, "
                "from its printed metrics) agree within the paper's rounding.")
    if d > 0:
        share = (f", {100 * d / possible:.1f} % of the improvement over the initial posture" if possible > 0 else "")
        return (f"Under this model {who} is better than the paper's reported posture: F = {F_ours:.6g} against "
                f"{F_paper:.6g} ± {unc:.2g} (from the paper's printed metrics), by {d:.4g}{unit}{share}.")
    tail = (" Since that answer is certified optimal under this model, no posture inside the bounds reaches the "
            "paper's number here: the paper's model differs from this reconstruction in details it does not print."
            if certified else "")
    return (f"The paper reports a better value than {who}: F = {F_paper:.6g} ± {unc:.2g} (from its printed metrics) "
            f"against {F_ours:.6g}, by {-d:.4g}{unit}.{tail}")


def compare(problem, best, F_initial: float, certified: bool = True) -> PaperComparison | None:
    """The paper's numbers against the best answer here (a Result, or None)."""
    ref = problem.reference
    if ref is None or not ref.metrics or problem.objective is None:
        return None
    n = problem.robot.n_joints
    metrics = {k: float(ref.metrics[k]) for k in METRIC_NAMES if k in ref.metrics}
    rec = objective_from_metrics(problem.objective.name, metrics, n)
    F_paper, unc, formula = rec if rec else (None, None, "the printed metrics do not determine this objective")
    F_best = best.objective_value if best is not None else None
    who = f"the best answer here ({best.solver})" if best is not None else "no solver here"
    if F_paper is None:
        text = ("The paper's printed metrics do not determine this objective; compare the metrics row by row "
                "in the tables below.")
    elif F_best is None:
        text = f"No solver found a feasible posture here; the paper reports F = {F_paper:.6g} ({formula})."
    else:
        text = verdict(problem, F_best, who, F_paper, unc, F_initial, certified)
    return PaperComparison(ref.source, ref.note, table_label(ref.source), metrics, dict(ref.design), F_paper, unc,
                           formula, F_best, best.solver if best is not None else None, text)


def paper_design(problem) -> tuple:
    """(the reference block's design in SI when it gives every design variable, else None; the
    design values it gives, file units)."""
    ref = getattr(problem, "reference", None)
    given = dict(getattr(ref, "design", None) or {})
    if given and all(v.report_name in given for v in problem.design):
        return np.array([v.from_file_units(float(given[v.report_name])) for v in problem.design]), given
    return None, given


def reference_posture(problem) -> dict | None:
    """The reference block's whole posture, where it gives every design variable and the IK reaches
    it: ``design_si`` and its joint angles ``q_rad`` (one ``problem.evaluate``); else None."""
    d, _ = paper_design(problem)
    if d is None:
        return None
    q = np.asarray(problem.evaluate(d)["q"], float).ravel()
    if not np.all(np.isfinite(q)):
        return None
    return {"design_si": d.tolist(), "q_rad": q.tolist()}
