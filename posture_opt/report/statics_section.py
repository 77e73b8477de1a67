"""The "Statics" section of a comparison report (issue 6, item 4), and its numbers.

:func:`compute` (run time, with the solver profiles) fills ``Comparison.statics``, JSON-ready:

    kind            "fixed": the report's problem has fixed forces (the paper's cases);
                    "push": a statics objective (push-max)
    initial         {design, paper_forces, push}: the statics of the initial posture,
    results         the same per result (None without a feasible answer); see statics_data.py:
                    paper_forces = statics_data.fixed_force_block with the paper's forces (the
                    report's own problem, or, for "push", paper-initial.yaml beside it),
                    push = statics_data.push_block (kind "push" only)
    cases           (push) the paper cases' certified optima and their pushes (push.case_optima)
    push_table      (push) push.push_rows

:func:`section` (write time, with the landscape slices) builds the blocks, draws the figure
``figures/statics_torques`` and adds ``optimum_set`` (push) to the JSON. The tables read the
very numbers of the JSON, so report.md, report.html and results.json agree.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..summary import design_dict
from . import push as push_mod
from . import tables
from .compare import display_path
from .doc import Figure, Heading, Para, Table
from .statics_data import fixed_force_block, posture_list, push_block, statics_of

DASH = tables.DASH


def compute(c, profiles=(), seed=None) -> dict:
    """The statics of every posture of comparison c (module docstring)."""
    t0 = time.perf_counter()
    p = c.problem
    push_kind = bool(p.statics_objective)
    fp = push_mod.paper_forces_problem(p) if push_kind else p
    st_fp = statics_of(fp) if fp is not None else None
    st_p = statics_of(p) if push_kind else None
    blocks = []
    for _, r, d in posture_list(c):
        if d is None:
            blocks.append(None)
            continue
        blk = {"design": design_dict(p, d), "paper_forces": fixed_force_block(fp, d, st_fp) if fp is not None else None}
        if push_kind:
            blk["push"] = push_block(p, d, st_p)
        blocks.append(blk)
    out = {"kind": "push" if push_kind else "fixed", "initial": blocks[0], "results": blocks[1:],
           "paper_forces_file": None if fp is None else display_path(fp.path)}
    ref = next((b["paper_forces"] for b in blocks if b and b["paper_forces"]), None)
    if ref is not None:
        out.update(weight_N=ref["weight_N"], weight_source=ref["weight_source"], paper_push_N=ref["push_N"],
                   cone=ref["cone"], push_direction=ref["push_direction"])
    if push_kind:  # the push is computed with the problem's own settings
        out.update(weight_N=float(p.weight_N), weight_source="problem file", cone=p.statics.friction_cone,
                   push_direction=list(p.statics.push_direction))
    if push_kind:
        out["cases"] = push_mod.case_optima(p, profiles, seed, st_p)
        out["push_table"] = push_mod.push_rows(c, out, out["cases"])
    out["wall_time_s"] = time.perf_counter() - t0
    return out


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


def held_text(h: dict) -> str:
    if h["push_N"] is None:
        return DASH
    return f"{tables.fnum(h['push_N'], 2)} ({'paper' if h['basis'] == 'paper_push' else 'largest'})"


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
        row = [label, pct(pf["fixed_max_ratio"]), balance_text(pf), binding_text(pf), held_text(pf["held"]),
               pct(pf["held"]["max_ratio"])]
        if with_push:
            row.append(tables.fnum(pf["largest_push_N"], 2))
        row.append(tables.fnum(pf["imbalance"]["net_moment_Nm"][1], 2))
        rows.append(tuple(row))
    return Table(tuple(headers), tuple(rows), "lrllrr" + "r" * (len(headers) - 6),
                 f"Statics per posture: the paper's fixed forces against whole-body equilibrium (P_eq: the paper's "
                 f"{P0:g} N push where the posture holds it, else the largest push it holds)", key="statics-summary")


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
                 f"Joint torques at {what}: under the paper's fixed forces, and under the least max-ratio wrenches "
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
                 f"Largest push at the paper's postures and at each push-max answer; P* = {tables.fnum(c.F_best, 3)} N, "
                 "the push-max optimum", key="push")


def relaxed_table(c, st: dict) -> Table:
    from ..statics import FAMILIES

    picks = [("the paper's initial posture", st["initial"]["push"])]
    picks += [(f"{k['case']} optimum", k["push"]) for k in st["cases"] if k.get("found")]
    if c.best_index is not None and st["results"][c.best_index]:
        picks.append((f"push-max optimum (`{c.best.solver}`)", st["results"][c.best_index]["push"]))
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

    from .figures import solver_color

    p = c.problem
    series = []
    for name, blk, color in [("initial", st["initial"], "0.6")] + (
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
    ax.set_title(f"{p.name}: torque ratio under the paper's fixed forces (solid) and in equilibrium (hatched)",
                 fontsize=10)
    ax.grid(True, axis="y", lw=0.3, alpha=0.6)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    return fig


# ---- the section -------------------------------------------------------------------------------
@dataclass
class StaticsSection:
    blocks: list
    paper_blocks: list = field(default_factory=list)  # replaces "Against the paper" (kind "push")
    comparison_json: dict = field(default_factory=dict)  # results.json comparison.statics


def _intro(st: dict, fp_note: str) -> str:
    mus = ("friction pyramids" if st.get("cone") == "pyramid" else "second-order friction cones") + \
        " (mu from the problem file)"
    return ("The paper fixes the contact forces; here, at each posture, the contact wrenches are also solved from "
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
    text = (f"**Moment imbalance of the paper's forces.** With the weight, they leave a net force of "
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
        hold = (f" The largest push each posture holds is {min(pushes):.2f} to {max(pushes):.2f} N, below the paper's "
                f"{P0:g} N; the equilibrium torques are therefore shown at that largest push.") if pushes else ""
        return (f"**Balance under the paper's push.** Under {P0:g} N, no wrenches within the friction cones and the "
                f"feet balance the robot at any posture of this report (torque limits aside){why}.{hold}")
    named = [(label, b["paper_forces"]) for label, b in _labelled(c, st) if b and b["paper_forces"]]
    bad = "; ".join(f"{label} ({_or(pf['balance_binding']) + ' binds' if pf['balance_binding'] else pf['balance_status']})"
                    for label, pf in named if not pf["balance_feasible"])
    return (f"**Balance under the paper's push.** Under {P0:g} N, {len(ok)} of {len(pfs)} postures of this report "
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


def _paper_intro(st: dict) -> str:
    P0 = st.get("paper_push_N")
    text = "The paper does not optimize the push: its contact forces are fixed"
    paper = [r for r in st["push_table"] if r["kind"] in ("initial", "case")]
    pushes = [r["largest_push_N"] for r in paper]
    if P0 is None or not paper or any(P is None for P in pushes):
        return text + ". What compares is the largest push its postures hold under the same statics as here."
    held = sum(P >= P0 for P in pushes)
    names = ", ".join(r["posture"].replace(" (Table 2)", "") for r in paper)
    return (f"{text}, a {P0:g} N push. {'None' if held == 0 else held} of its {len(paper)} postures here ({names}) "
            f"can hold that push in equilibrium: they hold {min(pushes):.2f} to {max(pushes):.2f} N. What compares "
            "is the largest push its postures hold under the same statics as here.")


def section(c, st: dict, folder, sl=None) -> StaticsSection:
    """The blocks of the Statics section (and, for a statics objective, of "Against the paper")."""
    from . import figures as figs

    if st is None:
        return StaticsSection([Heading("Statics"), Para("Not computed.")])
    blocks = [Heading("Statics")]
    fp_note = ""
    if st["kind"] == "push":
        fp_note = (f"The paper's fixed forces come from `{st['paper_forces_file']}` (Table 2's forces, a "
                   f"{st.get('paper_push_N', 0):g} N push)." if st["paper_forces_file"] else
                   "No fixed-force file with the paper's forces lies beside this problem, so the fixed-force columns "
                   "are empty.")
    blocks.append(Para(_intro(st, fp_note)))
    paper_blocks, cj = [], {k: st[k] for k in st if k not in ("initial", "results")}
    if st["kind"] == "push":
        os_ = push_mod.optimum_set(c, sl, statics_of(c.problem), c.seed or 0) if sl is not None else None
        cj["optimum_set"] = os_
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
            blocks.append(Para("The paper cases' optima were solved here with " + ", ".join(
                f"`{s}`" for s in cases[0]["solvers"]) + " on " + ", ".join(f"`{k['problem_file']}`" for k in cases)
                + " (F* chosen as in their reports); where a case's optimum is not unique (case 3: the straight-arm "
                  "posture), the push differs along its optimal set, and the value here is at the answer shown."))
        paper_blocks = [Heading("Against the paper"), Para(_paper_intro(st)), Para(f"**{more}**")]
        if st["paper_forces_file"] is None:
            return StaticsSection(blocks, paper_blocks, cj)
        blocks.append(Heading("The paper's fixed forces at these postures", 3))
    text = _imbalance_text(c, st)
    if not text:
        return StaticsSection(blocks, paper_blocks, cj)
    blocks += [Para(text), Para(_balance_text(c, st))]
    if st["kind"] == "fixed":
        blocks.append(Para(_push_text(c, st)))
    blocks += [summary_table(c, st, with_push=st["kind"] == "fixed"), joints_table(c, st)]
    f = statics_figure(c, st)
    figs.save(f, folder, "figures/statics_torques")
    blocks.append(Figure("figures/statics_torques", "Torque ratio per joint under the paper's fixed forces (solid) "
                         "and under the least max-ratio wrenches in equilibrium (hatched), at the initial posture "
                         "(grey) and at F*; the dashed line is the limit."))
    return StaticsSection(blocks, paper_blocks, cj)


def statics_json(st: dict | None, index: int | None) -> dict | None:
    """The per-posture block of results.json (index None: the initial posture)."""
    if st is None:
        return None
    return st["initial"] if index is None else st["results"][index]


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
    text = (f"statics: the paper's fixed forces tip the robot about y by {init['imbalance']['net_moment_Nm'][1]:.2f} Nm "
            f"at the initial posture; largest push there {tables.fnum(init['largest_push_N'], 2)} N")
    if pf:
        text += (f", at F* ({c.best.solver}) {tables.fnum(pf['largest_push_N'], 2)} N; balanced under the paper's "
                 f"{pf['push_N']:g} N at F*: {'yes' if pf['balance_feasible'] else 'no'}")
    return text
