"""The "Statics" section of a comparison report (issue 6, item 4): rendering only.

Its numbers are ``Comparison.statics``, computed by ``posture_opt.study.run.compute_statics``,
JSON-ready:

    kind            "fixed": the report's problem has fixed forces;
                    "push": a statics objective (a push problem)
    initial         {design, paper_forces, push}: the statics of the initial posture,
    results         the same per result (None without a feasible answer); see statics_data.py:
                    paper_forces = statics_data.fixed_force_block with the fixed forces (the
                    report's own problem, or, for "push", the fixed-force file beside it),
                    push = statics_data.push_block (kind "push" only)
    cases           (push) the fixed-force cases' certified optima and their pushes (study.case_optima)
    push_table      (push) study/push_rows.py's rows
    optimum_set     (push) the shape of the optimum set (study/optimum_set.py)

:func:`section` builds the blocks and draws the figure ``figures/statics_torques``. The tables
read the very numbers of results.json, so report.md, report.html and results.json agree. The text says "the
paper's" forces or push only where they come from a problem with a ``reference`` block
(``Comparison.sources["forces"]``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import case_figures as figs
from . import push_section as push_mod
from ..study.push_rows import initial_label
from . import tables
from .doc import Figure, Heading, Para, Table
from ..study.paper import table_label
from .styles import DASH, INITIAL_COLOR, solver_color


def forces_name(c) -> str:
    """ "the paper's fixed forces" where they come from a problem with a reference block, else "the fixed forces"."""
    return "the paper's fixed forces" if c.sources.get("forces") else "the fixed forces"


def push_name(c) -> str:
    """The push of the fixed forces: "the paper's push" (referenced), else "the fixed forces' push";
    under forces: equilibrium (a balanced torque objective) the problem's own push."""
    if c.problem.forces == "equilibrium":
        return "the problem's push"
    return "the paper's push" if c.sources.get("forces") else "the fixed forces' push"


def _possessive(c) -> str:
    """Whose push a number of newtons is: "the paper's" (referenced forces), "the problem's" (forces
    from equilibrium) or "the fixed forces'"."""
    if c.problem.forces == "equilibrium":
        return "the problem's"
    return "the paper's" if c.sources.get("forces") else "the fixed forces'"


NO_REFERENCE_TITLE = "Published numbers"
NO_REFERENCE_TEXT = "The problem file has no `reference` block, so there are no published numbers to compare with."


# ---- formatting --------------------------------------------------------------------------------
def pct(x) -> str:
    return tables.fnum(None if x is None else 100.0 * x, 2)


def moment_words(m) -> str:
    """A net moment about the COG [Nm] (world) in words: which way it turns the robot."""
    m = np.asarray(m, float)
    parts = []
    if abs(m[1]) > 1e-9:
        parts.append(f"tips the robot {'backward (top towards -x)' if m[1] < 0 else 'forward (top towards +x)'} by "
                     f"{abs(m[1]):.2f} Nm")
    if abs(m[0]) > 1e-9:
        parts.append(f"rolls it towards {'+y (left)' if m[0] < 0 else '-y (right)'} by {abs(m[0]):.2f} Nm")
    if abs(m[2]) > 1e-9:
        parts.append(f"turns it about z by {m[2]:.2f} Nm")
    return ", ".join(parts) if parts else "balances"


def _or(items) -> str:
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def balance_text(pf: dict) -> str:
    if pf["balance_feasible"]:
        return "yes"
    return f"no ({pf['balance_status']})" if pf["balance_status"] != "infeasible" else "no"


def binding_text(pf: dict) -> str:
    if pf["balance_feasible"]:
        return DASH
    b = pf["balance_binding"]
    if not b:
        return "no single or paired family"
    return b[0] if len(b) == 1 else ", ".join(b) + " (any one)"


def held_text(h: dict, cited: bool = True) -> str:
    if h["push_N"] is None:
        return DASH
    named = "paper" if cited else "fixed forces'"
    return f"{tables.fnum(h['push_N'], 2)} ({named if h['basis'] == 'paper_push' else 'largest'})"


# ---- tables ------------------------------------------------------------------------------------
def _rows(c, st: dict):
    labels = ["initial posture (A)"] + [r.solver for r in c.results]
    return list(zip(labels, [st["initial"]] + list(st["results"])))


def summary_table(c, st: dict, with_push: bool = True) -> Table:
    P0 = st.get("paper_push_N")
    headers = ["Posture", "Fixed-force max ratio [%]", f"Balanced under {P0:g} N (cones, feet)",
               "Which family binds", "Equilibrium push P_eq [N]", "Equilibrium max ratio [%]"]
    if with_push:
        headers.append("Largest push [N]")
    headers.append("Net moment of the fixed forces, about y [Nm]")
    rows = []
    for label, blk in _rows(c, st):
        pf = blk and blk["paper_forces"]
        if not pf:
            rows.append(tuple([label] + [DASH] * (len(headers) - 1)))
            continue
        row = [label, pct(pf["fixed_max_ratio"]), balance_text(pf), binding_text(pf),
               held_text(pf["held"], bool(c.sources.get("forces"))),
               pct(pf["held"]["max_ratio"])]
        if with_push:
            row.append(tables.fnum(pf["largest_push_N"], 2))
        row.append(tables.fnum(pf["imbalance"]["net_moment_Nm"][1], 2))
        rows.append(tuple(row))
    return Table(tuple(headers), tuple(rows), "lrllrr" + "r" * (len(headers) - 6),
                 f"Statics per posture: {forces_name(c)} against whole-body equilibrium (P_eq: "
                 f"{_possessive(c)} {P0:g} N push where the posture holds it, else the largest push it holds)",
                 key="statics-summary")


def joints_table(c, st: dict) -> Table:
    """Per joint: fixed-force and equilibrium torques at the initial posture and at F*."""
    p = c.problem
    cols = [("initial", st["initial"])]
    if c.best_index is not None and st["results"][c.best_index]:
        cols.append((c.best.solver, st["results"][c.best_index]))
    headers = ["No.", "Joint", "Max torque [Nm]"]
    for name, blk in cols:
        h = blk["paper_forces"]["held"]
        headers += [f"{name}: fixed forces [Nm]", f"{name}: equilibrium at {tables.fnum(h['push_N'], 2)} N [Nm]"]
    rows = []
    for j in p.robot.joints:
        row = [str(j.number), j.name, f"{j.torque_max_Nm:g}"]
        for _, blk in cols:
            pf = blk["paper_forces"]
            eq = pf["held"]["torques_Nm"]
            row += [tables.fnum(pf["fixed_torques_Nm"][j.index], 4), tables.fnum(eq[j.index], 4) if eq else DASH]
        rows.append(tuple(row))
    what = "the initial posture" + (f" and the optimum F* (`{c.best.solver}`)" if len(cols) > 1 else "")
    return Table(tuple(headers), tuple(rows), "rlr" + "r" * (len(headers) - 3),
                 f"Joint torques at {what}: under {forces_name(c)}, and under the least max-ratio wrenches "
                 "that balance the robot (equilibrium; a linear program: where the largest ratio is set by other "
                 "joints these wrenches are one of many optimal ones, and a foot may carry nothing)",
                 key="statics-joints")


def push_table(c, st: dict) -> Table:
    p = c.problem
    headers = ["Posture", "Source"] + [tables.design_label(v) for v in p.design] + [
        "Largest push [N]", "Status", "Limited by", "P* - P [N]", "More at the optimum [%]"]
    rows = []
    for row in st["push_table"]:
        d = row["design"] or {}
        cells = [row["posture"], f"`{row['source']}`" if row.get("source") else DASH]
        for v in p.design:
            x = d.get(v.report_name)
            cells.append(tables.fnum(x, 3 if v.unit == "deg" else 5) if x is not None else DASH)
        cells += [tables.fnum(row["largest_push_N"], 3), row["largest_push_status"],
                  ", ".join(row["limited_by"]) or DASH, tables.fnum(row["more_N"], 3), tables.fnum(row["more_pct"], 2)]
        rows.append(tuple(cells))
    return Table(tuple(headers), tuple(rows), "ll" + "r" * p.n_design + "rllrr",
                 f"Largest push at {push_mod.compared_postures(c)} and at each {p.name} answer; P* = "
                 f"{tables.fnum(c.F_best, 3)} N, the {p.name} optimum", key="push")


def relaxed_table(c, st: dict) -> Table:
    from ..statics import FAMILIES

    picks = [(push_mod.short_name(initial_label(c)), st["initial"]["push"])]
    picks += [(f"{k['case']} optimum", k["push"]) for k in st["cases"] if k.get("found")]
    if c.best_index is not None and st["results"][c.best_index]:
        picks.append((f"{c.problem.name} optimum (`{c.best.solver}`)", st["results"][c.best_index]["push"]))
    rows = []
    for label, pb in picks:
        cells = [label, tables.fnum(pb["largest_push_N"], 3)]
        for f in FAMILIES:
            r = pb["relaxed"].get(f, {})
            cells.append(tables.fnum(r.get("push_N"), 3) if r.get("status") == "optimal" else r.get("status", DASH))
        rows.append(tuple(cells))
    return Table(("Posture", "Largest push [N]") + tuple(f"{f} relaxed [N]" for f in FAMILIES), tuple(rows),
                 "l" + "r" * (1 + len(FAMILIES)), "What limits the push: the largest push with one constraint family "
                 "relaxed at a time", key="push-relaxed")


# ---- figure ------------------------------------------------------------------------------------
def statics_figure(c, st: dict):
    """Grouped bars: torque ratio per joint, fixed forces against equilibrium, initial and F*."""
    from matplotlib.figure import Figure as MplFigure

    p = c.problem
    series = []
    for name, blk, color in [("initial", st["initial"], INITIAL_COLOR)] + (
            [(c.best.solver, st["results"][c.best_index], solver_color(c, c.best))]
            if c.best_index is not None and st["results"][c.best_index] else []):
        pf = blk["paper_forces"]
        h = pf["held"]
        series.append((f"{name}: fixed forces", np.asarray(pf["fixed_torques_Nm"]), color, ""))
        if h["torques_Nm"] is not None:
            series.append((f"{name}: equilibrium at {h['push_N']:.1f} N", np.asarray(h["torques_Nm"]), color, "//"))
    n = p.robot.n_joints
    fig = MplFigure(figsize=(11.5, 4.8), layout="constrained")
    ax = fig.add_subplot()
    width = 0.84 / len(series)
    x = np.arange(n)
    top = 105.0
    for k, (label, tau, color, hatch) in enumerate(series):
        ratio = 100.0 * np.abs(tau) / p.torque_max_Nm
        top = max(top, float(np.max(ratio)) * 1.08)
        ax.bar(x - 0.42 + width * (k + 0.5), ratio, width, label=label, color=color if not hatch else "white",
               edgecolor=color, hatch=hatch, lw=0.8)
    ax.axhline(100.0, color="tab:red", ls="--", lw=1.2, label="torque limit (100 %)")
    ax.set_xticks(x, [f"{j.number} {j.name}" for j in p.robot.joints], rotation=55, ha="right", fontsize=8)
    ax.set_xlim(-0.6, n - 0.4)
    ax.set_ylim(0, top)
    ax.set_xlabel("joint (number and name)")
    ax.set_ylabel("torque ratio 100 |τ| / τmax [%]")
    ax.set_title(f"{p.name}: torque ratio under {forces_name(c)} (solid) and in equilibrium (hatched)",
                 fontsize=10)
    ax.grid(True, axis="y", lw=0.3, alpha=0.6)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    return fig


# ---- the section -------------------------------------------------------------------------------
@dataclass
class StaticsSection:
    blocks: list
    paper_blocks: list = field(default_factory=list)  # replaces "Against the paper" (kind "push")


def _intro(c, st: dict, fp_note: str) -> str:
    mus = ("friction pyramids" if st.get("cone") == "pyramid" else "second-order friction cones") + \
        " (mu from the problem file)"
    fixes = "The paper fixes" if c.sources.get("forces") else "The fixed-force problem fixes"
    return (f"{fixes} the contact forces; here, at each posture, the contact wrenches are also solved from "
            f"whole-body statics (cvxpy, posture_opt/statics): the weight {st.get('weight_N', 0):g} N at the COG "
            f"({st.get('weight_source', '')}), {mus}, unilateral normal forces, each sole's centre of pressure inside "
            "its foot, sole torsion bounded, and τ = Σ Jᵀw within the limits — the same torque mapping as the fixed "
            "forces. Constraint families, as named below: `friction` (the cones), `cop` (each sole's centre of "
            "pressure and torsion), `balance` (the moment balance), `torque_limits`. " + fp_note).strip()


def _imbalance_text(c, st: dict) -> str:
    blks = [b["paper_forces"] for b in [st["initial"], *st["results"]] if b and b["paper_forces"]]
    if not blks:
        return ""
    M = np.array([b["imbalance"]["net_moment_Nm"] for b in blks])
    F = np.array([b["imbalance"]["net_force_N"] for b in blks])
    m0 = M[0]
    same = bool(np.max(np.abs(M - m0)) <= 1e-6)
    whose = "the paper's forces" if c.sources.get("forces") else "the fixed forces"
    text = (f"**Moment imbalance of {whose}.** With the weight, they leave a net force of "
            f"{np.max(np.abs(F)):.2g} N but a net moment about the COG of ("
            + ", ".join(f"{x:.2f}" for x in m0) + f") Nm at the initial posture: it {moment_words(m0)}, a moment "
            "nothing in the fixed-force model resists.")
    if same:
        text += " It is the same at every posture of this report."
        return text
    # the contact forces carry the weight: about a COG moved by dx, their moment changes by mg dx
    # (about y, for vertical forces summing to mg); checked against the computed values
    x = np.array([b["cog_x_m"] for b in blks])
    mg = st.get("weight_N", 0.0)
    pred = m0[1] + mg * (x - x[0])
    lo, hi = float(M[:, 1].min()), float(M[:, 1].max())
    text += f" Over the postures of this report its y component ranges from {lo:.2f} to {hi:.2f} Nm (table)"
    if np.max(np.abs(pred - M[:, 1])) <= 1e-6 and mg > 0:
        x_zero = float(x[0] - m0[1] / mg)
        px = next((v for v in c.problem.design if v.name == "Px"), None)
        where = (f", outside the bounds ({px.name} ≤ {px.upper:g} m)" if px is not None and x_zero > px.upper
                 else "")
        text += (f": the fixed forces carry the weight, so moving the COG by dx along x changes their moment about it "
                 f"by mg dx ({mg:g} N times dx); it would vanish only with the COG at x = {x_zero:.3f} m{where}")
    return text + "."


def _balance_text(c, st: dict) -> str:
    P0 = st.get("paper_push_N")
    rows = [("the initial posture", st["initial"])] + [(None, b) for b in st["results"]]
    pfs = [b["paper_forces"] for _, b in rows if b and b["paper_forces"]]
    ok = [pf for pf in pfs if pf["balance_feasible"]]
    if not pfs:
        return ""
    if not ok:
        binds = {tuple(pf["balance_binding"]) for pf in pfs}
        why = ("; relaxing any one of " + _or(next(iter(binds))) + " alone would restore balance") \
            if len(binds) == 1 and next(iter(binds)) else ""
        pushes = [pf["largest_push_N"] for pf in pfs if pf["largest_push_N"] is not None]
        hold = ((f" The largest push each posture holds is {min(pushes):.2f} to {max(pushes):.2f} N, below "
                 f"{_possessive(c)} {P0:g} N; the equilibrium torques are therefore shown at that largest push.")
                if pushes else "")
        return (f"**Balance under {push_name(c)}.** Under {P0:g} N, no wrenches within the friction cones and the "
                f"feet balance the robot at any posture of this report (torque limits aside){why}.{hold}")
    named = [(label, b["paper_forces"]) for label, b in _labelled(c, st) if b and b["paper_forces"]]
    bad = "; ".join(f"{label} ("
                    f"{_or(pf['balance_binding']) + ' binds' if pf['balance_binding'] else pf['balance_status']})"
                    for label, pf in named if not pf["balance_feasible"])
    return (f"**Balance under {push_name(c)}.** Under {P0:g} N, {len(ok)} of {len(pfs)} postures of this report "
            "can be balanced by wrenches within the cones and the feet" + (f"; not {bad}" if bad else "") + ".")


def _push_text(c, st: dict) -> str:
    """The largest push at the initial posture and at F*, and the change."""
    P0 = st["initial"]["paper_forces"]["largest_push_N"] if st["initial"] else None
    b = st["results"][c.best_index] if c.best_index is not None else None
    P1 = b["paper_forces"]["largest_push_N"] if b else None
    text = (f"**Largest push** (within balance, friction, CoP and torque limits): {tables.fnum(P0, 2)} N at the "
            "initial posture")
    if P0 is not None and P1 is not None:
        d = P1 - P0
        text += (f", {P1:.2f} N at F* (`{c.best.solver}`): {abs(d):.2f} N {'more' if d >= 0 else 'less'} "
                 f"({100 * d / P0:+.1f} %). This objective ignores the push; the push-max problem maximizes it.")
    return text + ("" if P1 is not None else ".")


def _labelled(c, st: dict):
    return [("the initial posture", st["initial"])] + [(f"`{r.solver}`", b) for r, b in zip(c.results, st["results"])]


def _paper_intro(c, st: dict) -> str:
    P0 = st.get("paper_push_N")
    text = "The paper does not optimize the push: its contact forces are fixed"
    paper = [r for r in st["push_table"] if r["kind"] in ("initial", "case")]
    pushes = [r["largest_push_N"] for r in paper]
    if P0 is None or not paper or any(P is None for P in pushes):
        return text + ". What compares is the largest push its postures hold under the same statics as here."
    held = sum(P >= P0 for P in pushes)
    names = ", ".join(push_mod.short_name(r["posture"]) for r in paper)
    return (f"{text}, a {P0:g} N push. {'None' if held == 0 else held} of its {len(paper)} postures here ({names}) "
            f"can hold that push in equilibrium: they hold {min(pushes):.2f} to {max(pushes):.2f} N. What compares "
            "is the largest push its postures hold under the same statics as here.")


def section(c, folder) -> StaticsSection:
    """The blocks of the Statics section of ``c.statics`` (and, for a statics objective, of "Against
    the paper"); draws figures/statics_torques into folder."""
    st = c.statics
    if st is None:
        return StaticsSection([Heading("Statics"), Para("Not computed.")])
    blocks = [Heading("Statics")]
    fp_note = ""
    if st["kind"] == "push":
        src = c.sources.get("forces")
        fp_note = ((f"The paper's fixed forces come from `{st['paper_forces_file']}` ({table_label(src)}'s forces, a "
                    f"{st.get('paper_push_N', 0):g} N push)." if src else
                    f"The fixed forces come from `{st['paper_forces_file']}` (a {st.get('paper_push_N', 0):g} N push).")
                   if st["paper_forces_file"] else
                   "No fixed-force file lies beside this problem, so the fixed-force columns "
                   "are empty.")
    blocks.append(Para(_intro(c, st, fp_note)))
    paper_blocks = []
    if st["kind"] == "push":
        os_ = st.get("optimum_set")
        more = push_mod.more_sentence(c, st["push_table"])
        blocks += [Heading("The largest push", 3), push_table(c, st), Para(f"**{more}**")]
        text = push_mod.optimum_set_sentence(c, os_)
        if text:
            blocks.append(Para(text))
        blocks += [relaxed_table(c, st), Para(
            "A family whose relaxation raises the largest push limits it there (`limited_by` in results.json); "
            "\"unbounded\": without that family nothing bounds the push.")]
        cases = [k for k in st["cases"] if k.get("found")]
        if cases:
            whose = "The paper cases' optima" if c.sources.get("cases") else "The fixed-force cases' optima"
            blocks.append(Para(f"{whose} were solved here with " + ", ".join(
                f"`{s}`" for s in cases[0]["solvers"]) + " on " + ", ".join(f"`{k['problem_file']}`" for k in cases)
                + " (F* chosen as in their reports); where a case's optimum is not unique (case 3: the straight-arm "
                  "posture), the push differs along its optimal set, and the value here is at the answer shown."))
        if c.sources.get("initial") or c.sources.get("cases"):
            paper_blocks = [Heading("Against the paper"), Para(_paper_intro(c, st)), Para(f"**{more}**")]
        else:
            paper_blocks = [Heading(NO_REFERENCE_TITLE), Para(NO_REFERENCE_TEXT)]
        if st["paper_forces_file"] is None:
            return StaticsSection(blocks, paper_blocks)
        blocks.append(Heading(f"{forces_name(c)[0].upper()}{forces_name(c)[1:]} at these postures", 3))
    text = _imbalance_text(c, st)
    if not text:
        return StaticsSection(blocks, paper_blocks)
    blocks += [Para(text), Para(_balance_text(c, st))]
    if st["kind"] == "fixed":
        blocks.append(Para(_push_text(c, st)))
    blocks += [summary_table(c, st, with_push=st["kind"] == "fixed"), joints_table(c, st)]
    f = statics_figure(c, st)
    figs.save(f, folder, "figures/statics_torques")
    blocks.append(Figure("figures/statics_torques", f"Torque ratio per joint under {forces_name(c)} (solid) "
                         "and under the least max-ratio wrenches in equilibrium (hatched), at the initial posture "
                         "(grey) and at F*; the dashed line is the limit."))
    return StaticsSection(blocks, paper_blocks)


def terminal_text(c) -> str:
    """One or two lines of statics for the terminal summary."""
    st = c.statics
    if not st:
        return ""
    if st["kind"] == "push":
        return "statics: " + push_mod.more_sentence(c, st["push_table"])
    init = st["initial"]["paper_forces"]
    b = st["results"][c.best_index] if c.best_index is not None else None
    pf = b["paper_forces"] if b else None
    text = (f"statics: {forces_name(c)} tip the robot about y by {init['imbalance']['net_moment_Nm'][1]:.2f} Nm "
            f"at the initial posture; largest push there {tables.fnum(init['largest_push_N'], 2)} N")
    if pf:
        text += (f", at F* ({c.best.solver}) {tables.fnum(pf['largest_push_N'], 2)} N; balanced under "
                 f"{_possessive(c)} {pf['push_N']:g} N at F*: {'yes' if pf['balance_feasible'] else 'no'}")
    return text
