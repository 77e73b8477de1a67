"""The report's tables, as :class:`~posture_opt.report.doc.Table` blocks of formatted strings.

Formats (the same strings go to Markdown, HTML and the terminal; every number via numbers.py):
metrics with 4 decimals (the paper prints torques with 4 and ratios with 2), rates of change in %
with 2, objective values with 6 decimals, lengths in m with 5 decimals, angles in deg with 3, gaps with 3 significant
digits, violations in scientific notation. Missing values are an em dash. No wall times: they
change on every run and live in timings.json (case.py), so the tables are byte-stable.

Table 6-8 form (the paper's, named so only for a problem with a ``reference`` block), per solver:
Item | Initial posture (A) | solver's posture (B) |
Difference (B - A) | Rate of change [%] = 100 (B - A) / |A| | the paper's result posture.
"""

from __future__ import annotations

import math

from ..model.objectives import METRIC_NAMES
from . import numbers
from ..study.comparison import Comparison
from .doc import Table
from ..study.paper import PRINTED_DECIMALS, source_of, units
from .styles import DASH, METRIC_LABELS


_ok = numbers.ok
fnum = numbers.fixed  # the one formatter (numbers.py): d decimals
fsig = numbers.sig  # n significant digits
fsci = numbers.sci  # violations, scientific


def rate_pct(a, b):
    return 100.0 * (b - a) / abs(a) if _ok(a) and _ok(b) and a != 0 else None


def design_label(v) -> str:
    return f"{v.name} [{v.unit}]"


def design_fmt(v, value_si) -> str:
    if not _ok(value_si):
        return DASH
    return fnum(v.to_file_units(value_si), numbers.TABLE_DECIMALS.get(v.unit, 5))


def objective_label(problem) -> str:
    u = units(problem)
    return f"Objective F, {problem.objective.name} ({problem.objective.sense})" + (f" [{u}]" if u else "")


# ---- problem ---------------------------------------------------------------------------------
def design_table(problem) -> Table:
    rows = [(v.name, v.unit, design_fmt(v, v.lower), design_fmt(v, v.upper), design_fmt(v, v.initial))
            for v in problem.design]
    return Table(("Variable", "Unit", "Lower", "Upper", "Initial"), tuple(rows), "llrrr",
                 "Design variables (body pose) and their bounds", key="design")


def contacts_table(problem) -> Table:
    rows = []
    solved = getattr(problem, "forces", "fixed") != "fixed"
    for c, t in zip(problem.robot.contacts, problem.contacts):
        pos = ", ".join(f"{x:.4f}" for x in t.position_m)
        rpy = ", ".join(f"{math.degrees(a):g}" for a in t.rpy_rad)
        f = "solved from equilibrium" if solved else "(" + ", ".join(f"{x:g}" for x in t.force_N) + ")"
        m = "solved from equilibrium" if solved else "(" + ", ".join(f"{x:g}" for x in t.moment_Nm) + ")"
        if c.closure == "point":  # a force only
            m = "none (point contact)"
        rows.append((c.name, c.limb, f"({pos})", f"({rpy})", f, m))
    return Table(("Contact", "Limb", "Position [m]", "Euler X-Y-Z [deg]", "Force on robot [N]", "Moment [Nm]"),
                 tuple(rows), "llllll", "Contacts, fixed in the world, and the fixed wrenches", key="contacts")


# ---- results ---------------------------------------------------------------------------------
def summary_table(c: Comparison) -> Table:
    p = c.problem
    headers = ("Solver", "Backend", "Status", "F") + tuple(design_label(v) for v in p.design) + (
        "Max violation", "Evaluations")
    rows = [("initial posture (A)", DASH, DASH, fnum(c.F_initial, 6))
            + tuple(design_fmt(v, v.initial) for v in p.design) + (DASH, DASH)]
    for r in c.results:
        d = r.design if r.design is not None else [None] * p.n_design
        rows.append((r.solver, r.backend, r.status + (" (interrupted)" if r.interrupted else ""),
                     fnum(r.objective_value, 6)) + tuple(design_fmt(v, x) for v, x in zip(p.design, d))
                    + (fsci(r.max_violation), str(r.evaluations)))
    return Table(headers, tuple(rows), "lll" + "r" * (len(headers) - 3),
                 f"Every solver on {p.name}; F = {objective_label(p).removeprefix('Objective F, ')}", key="summary")


def gap_table(c: Comparison) -> Table:
    u = units(c.problem)
    unit = f" [{u}]" if u else ""
    rows = []
    for r, (g, share) in zip(c.results, c.gaps):
        rows.append((r.solver, r.status, fnum(r.objective_value, 6), fsig(g),
                     fsig(None if share is None else 100 * share)))
    ref = "certified optimum" if c.best_certified else "best value found (no certified answer)"
    return Table(("Solver", "Status", "F", f"Gap F* - F{unit}, sense-aware",
                  "Share of possible improvement missed [%]"),
                 tuple(rows), "llrrr", f"Optimality gap against F* = {fnum(c.F_best, 6)}, the {ref}", key="gaps")


def solver_table(c: Comparison, k: int) -> Table:
    """The paper's Table 6-8 form for result k, with the paper's result in its own column."""
    p = c.problem
    r = c.results[k]
    pc = c.paper
    paper_col = f"Paper's GA result ({pc.label}, published)" if pc else None
    A = c.initial["metrics"]
    B = r.metrics if r.metrics is not None else [None] * len(METRIC_NAMES)
    rows = []
    for name, a, b in zip(METRIC_NAMES, A, B):
        row = [METRIC_LABELS[name], fnum(a), fnum(b), fnum(b - a if _ok(b) else None), fnum(rate_pct(a, b), 2)]
        if pc:
            row.append(fnum(pc.metrics.get(name), PRINTED_DECIMALS[name]) if name in pc.metrics else DASH)
        rows.append(tuple(row))
    Fa, Fb = c.F_initial, r.objective_value
    row = [objective_label(p), fnum(Fa, 6), fnum(Fb, 6), fnum(Fb - Fa if _ok(Fb) else None, 6),
           fnum(rate_pct(Fa, Fb), 2)]
    if pc:
        row.append(f"{pc.F_paper:.6f} ± {pc.F_uncertainty:.1g} (from its metrics)" if pc.F_paper is not None else DASH)
    rows.append(tuple(row))
    d = r.design if r.design is not None else [None] * p.n_design
    for v, x in zip(p.design, d):
        a = v.to_file_units(v.initial)
        b = v.to_file_units(x) if _ok(x) else None
        row = [design_label(v), design_fmt(v, v.initial), design_fmt(v, x),
               fnum(b - a if _ok(b) else None, 3 if v.unit == "deg" else 5), fnum(rate_pct(a, b), 2)]
        if pc:
            val = pc.design.get(v.report_name)
            row.append(f"about {val:g} (from its figure/text)" if val is not None else "not printed")
        rows.append(tuple(row))
    headers = ["Item", "Initial posture (A)", f"{r.solver} (B)", "Difference (B - A)", "Rate of change [%]"]
    if pc:
        headers.append(paper_col)
    return Table(tuple(headers), tuple(rows), "l" + "r" * (len(headers) - 1),
                 f"{r.solver} ({r.backend}): initial posture against the solver's posture"
                 + (", in the form of the paper's Tables 6-8" if source_of(p) else ""), key=f"solver-{k}")


def detail_table(c: Comparison, k: int) -> Table:
    r = c.results[k]
    g, share = c.gaps[k]
    rows = [("status", r.status + (f" (raw: {r.raw_status})" if r.raw_status else "")),
            ("reason / message", r.message or DASH),
            ("interrupted", "yes" if r.interrupted else "no"),
            ("max constraint violation", fsci(r.max_violation)),
            ("closure residual (max abs) [m, rad]", fsci(r.closure_residual)),
            ("evaluations", str(r.evaluations)),
            ("seed", DASH if r.seed is None else str(r.seed)),
            ("gap F* - F", fsig(g)),
            ("share of possible improvement missed [%]", fsig(None if share is None else 100 * share))]
    return Table(("Quantity", "Value"), tuple(rows), "ll", f"{r.solver}: run details", key=f"detail-{k}")


def joints_table(c: Comparison, what: str) -> Table:
    """Per joint: angle [deg] (what='angle') or torque [Nm] and ratio (what='torque'), initial and every solver."""
    p = c.problem
    cols = [("initial (A)", c.initial["q"], c.initial["tau_Nm"])] + [
        (r.solver, r.q, r.tau_Nm) for r in c.results]
    headers = ["No.", "Joint", "Max torque [Nm]"] + [
        f"{name} [deg]" if what == "angle" else f"{name} [Nm]" for name, _, _ in cols]
    rows = []
    for j in p.robot.joints:
        row = [str(j.number), j.name, f"{j.torque_max_Nm:g}"]
        for _, q, tau in cols:
            if what == "angle":
                row.append(fnum(math.degrees(q[j.index]), 4) if q is not None else DASH)
            else:
                row.append(fnum(tau[j.index], 4) if tau is not None else DASH)
        rows.append(tuple(row))
    cap = "Joint angles [deg]" if what == "angle" else "Joint torques [Nm]"
    return Table(tuple(headers), tuple(rows), "rlr" + "r" * len(cols), cap, key=f"joints-{what}")

