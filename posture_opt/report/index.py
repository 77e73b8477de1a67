"""The index of ``posture-opt reproduce``: each case's answer in words beside one side view of
the three optima first, then the three case reports linked and summarized beside the paper's
Tables 6-8 (index.md and a self-contained index.html; wall times in timings.json).

Rendered from the cases' Comparisons (rebuilt from their results.json) and the index's own
results.json (``index_results``: the seed, the case folders, and the numbers of the committed
push-max report beside it, read when reproduce ran), so that render.py rewrites the same bytes.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..model.objectives import METRIC_NAMES
from . import html, markdown, tables
from ..study.comparison import Comparison
from .answer import case_line
from ..study.paper import PRINTED_DECIMALS, units
from ..study.results_file import results_text
from .case import TIMINGS
from .doc import Answer, Bullets, Document, Figure, Heading, Para, Table
from .push_section import short_name
from .trajectory_section import notes as trajectory_notes

DASH = tables.DASH


def solver_names(comparisons) -> list[str]:
    names = []
    for c in comparisons:
        for r in c.results:
            if r.solver not in names:
                names.append(r.solver)
    return names


def cases_table(cases) -> Table:
    rows = []
    for name, c in cases:
        p = c.problem
        pc = c.paper
        b = c.best
        u = units(p)
        paper_F = f"{pc.F_paper:.6f} ± {pc.F_uncertainty:.1g}" if pc and pc.F_paper is not None else DASH
        rows.append((f"[{name}]({name}/report.md)",
                     f"{p.objective.sense} {p.objective.name}" + (f" [{u}]" if u else ""),
                     tables.fnum(c.F_initial, 6), paper_F, tables.fnum(c.F_best, 6),
                     f"{b.solver} ({c.best_label})" if b else DASH))
    return Table(("Case", "Objective F", "F initial (A)", "F of the paper's GA (from its metrics)", "F* here",
                  "F* from"), tuple(rows), "llrrrl",
                 "The three cases: initial posture, the paper's answer, the optimum here",
                 key="cases")


def metrics_table(cases) -> Table:
    """Per case, the four metrics of Tables 6-8 and F: initial, the paper's GA, each solver."""
    names = solver_names([c for _, c in cases])
    rows = []
    for name, c in cases:
        pc = c.paper
        by_solver = {r.solver: r for r in c.results}
        for i, m in enumerate(METRIC_NAMES):
            row = [name, tables.METRIC_LABELS[m], tables.fnum(c.initial["metrics"][i])]
            row.append(tables.fnum(pc.metrics[m], PRINTED_DECIMALS[m]) if pc and m in pc.metrics else DASH)
            for s in names:
                r = by_solver.get(s)
                row.append(tables.fnum(r.metrics[i]) if r is not None and r.metrics is not None else DASH)
            rows.append(tuple(row))
        row = [name, f"F = {c.problem.objective.name}", tables.fnum(c.F_initial, 6),
               f"{pc.F_paper:.6f}" if pc and pc.F_paper is not None else DASH]
        for s in names:
            r = by_solver.get(s)
            row.append(tables.fnum(r.objective_value, 6) if r is not None else DASH)
        rows.append(tuple(row))
    headers = ("Case", "Item", "Initial posture (A)", "Paper's GA (B, published)") + tuple(f"{s} (B)" for s in names)
    return Table(headers, tuple(rows), "ll" + "r" * (len(headers) - 2),
                 "Beside the paper's Tables 6-8: the result posture of each solver here against the paper's",
                 key="metrics")


def solvers_table(cases) -> Table:
    rows = []
    for name, c in cases:
        for r, (g, share) in zip(c.results, c.gaps):
            rows.append((name, r.solver, r.status, tables.fnum(r.objective_value, 6), tables.fsig(g),
                         tables.fsig(None if share is None else 100 * share), str(r.evaluations)))
    return Table(("Case", "Solver", "Status", "F", "Gap F* - F", "Share of possible improvement missed [%]",
                  "Evaluations"), tuple(rows), "lll" + "r" * 4,
                 "Every solver on every case: optimality gap against the certified optimum", key="solvers")


def statics_table(cases) -> Table:
    """Per case: the statics of the initial posture and of F* (statics_section.compute)."""
    rows = []
    P0 = None
    for name, c in cases:
        st = c.statics
        init = st["initial"]["paper_forces"] if st and st["initial"] else None
        b = st["results"][c.best_index] if st and c.best_index is not None else None
        pf = b["paper_forces"] if b else None
        P0 = P0 or (pf or init or {}).get("push_N")
        rows.append((f"[{name}]({name}/report.md#statics)", c.best.solver if c.best else DASH,
                     _pct(pf and pf["fixed_max_ratio"]), tables.fnum(pf and pf["held"]["push_N"], 2),
                     _pct(pf and pf["held"]["max_ratio"]), ("yes" if pf["balance_feasible"] else "no") if pf else DASH,
                     tables.fnum(pf and pf["imbalance"]["net_moment_Nm"][1], 2),
                     tables.fnum(init and init["largest_push_N"], 2), tables.fnum(pf and pf["largest_push_N"], 2)))
    balanced = "Balanced under the fixed forces' push at F*" if P0 is None else f"Balanced under {P0:g} N at F*"
    return Table(("Case", "F* from", "Fixed-force max ratio at F* [%]", "Equilibrium push P_eq [N]",
                  "Equilibrium max ratio at F* [%]", balanced,
                  "Net moment of the fixed forces at F*, about y [Nm]", "Largest push, initial posture [N]",
                  "Largest push at F* [N]"), tuple(rows), "ll" + "r" * 3 + "l" + "r" * 3,
                 "Statics at each case's optimum F*: the paper's fixed forces against whole-body equilibrium "
                 "(P_eq: the paper's push where F* holds it, else the largest push it holds)", key="statics")


def _pct(x) -> str:
    return tables.fnum(None if x is None else 100.0 * x, 2)


PUSH_MAX_COMMAND = ("posture-opt compare problems/push-max.yaml --solver solvers/ipopt.yaml "
                    "--solver solvers/grid-coarse.yaml --solver solvers/ga-tuned.yaml --out reports/push-max")


INDEX_KIND = "reproduce index"  # results.json's "index" key: this file, not a case's


def push_max_summary(folder) -> dict | None:
    """The numbers the index says of the committed push-max report beside ``folder``
    (``../push-max/results.json``): its optimum and the push at the paper's postures; None when absent."""
    here = Path(folder).parent / "push-max"
    try:
        js = json.loads((here / "results.json").read_text(encoding="utf-8"))
        rows = js["comparison"]["statics"]["push_table"]
        F = js["comparison"]["best_value"]
        paper = [{k: r[k] for k in ("posture", "largest_push_N", "more_N", "more_pct")} for r in rows
                 if r["kind"] in ("initial", "case") and r["largest_push_N"] is not None]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return {"results_file": "../push-max/results.json", "best_value": F, "postures": paper}


def index_results(seed, case_names, folder) -> dict:
    """The index's results.json: the seed, the case folders (each with its results.json) and
    ``push_max`` (push_max_summary; None when that report is not beside the folder)."""
    return {"index": INDEX_KIND, "seed": seed, "cases": list(case_names), "push_max": push_max_summary(folder)}


def push_max_blocks(pm: dict | None) -> list:
    """The committed push-max report: linked and summarized from its numbers (push_max_summary)
    when present; how to regenerate it either way."""
    how = (f"It is a committed extra, not part of `reproduce` (which keeps to the paper's three cases); regenerate "
           f"it from the repository root with `{PUSH_MAX_COMMAND}`.")
    if pm is None:
        return [Heading("Extra: the largest push (push-max)"),
                Para("The push-max report (issue 6: the posture that pushes hardest, contact forces from "
                     "equilibrium) is not beside this folder. " + how)]
    more = "; ".join(f"{short_name(r['posture'])} {r['largest_push_N']:.2f} N "
                     f"(+{r['more_N']:.2f} N, +{r['more_pct']:.1f} %)" for r in pm["postures"])
    return [Heading("Extra: the largest push (push-max)"),
            Para(f"[push-max](../push-max/report.md) maximizes the push itself, the contact forces solved from "
                 f"whole-body statics at every posture: its optimum holds {pm['best_value']:.2f} N, more than the "
                 f"paper's postures: {more}. " + how)]


def index_answer(cases, folder) -> Answer:
    """The index's opening: each case's answer in words (answer.case_line) beside ONE side view
    overlaying the initial posture and the three optima (figures/cases_posture)."""
    from ..plotting.side_view import figure_overlay
    from .case_figures import _design_text, save
    from .styles import INITIAL_COLOR

    first: Comparison = cases[0][1]
    p0 = first.problem
    postures = [dict(label="initial posture (Table 2)", pose=p0.pose_of(p0.initial_design), q=first.initial["q"],
                     color=INITIAL_COLOR, lw=1.8)]
    for k, (name, c) in enumerate(cases):
        b = c.best
        if b is not None and b.design is not None and b.q is not None:
            words = ", ".join(_design_text(c.problem, b.design))
            postures.append(dict(label=f"{name} optimum ({c.best_label}): {words}", pose=c.problem.pose_of(b.design),
                                 q=b.q, color=f"C{k}", lw=2.2))
    fig = figure_overlay(p0, postures, "The paper's three cases: side view (x-z), initial posture and each optimum",
                         figsize=(6.6, 5.4))
    save(fig, folder, "figures/cases_posture")
    figure = Figure("figures/cases_posture", "Side view (x-z), overlaid: the initial posture (grey) and the optimum "
                    "F* of each case (colours; right limbs solid, left dashed, the circle is the COG, the arrows the "
                    "fixed contact forces). The paper prints no whole pose for its answers (only Ry ≈ -8 deg for "
                    "cases 1 and 2), so they are not drawn here; each case report draws that lean.")
    lead = ("**Answers.** `posture-opt reproduce` solved the paper's three cases with every solver profile (the "
            "paper's simple GA, a tuned GA, CMA-ES, IPOPT and the certifying grid; seed and versions below). "
            "The optimum of each, in the problem's units (lengths to 0.1 mm, angles to 0.01 deg):")
    items = [case_line(n, c) for n, c in cases]
    return Answer((Para(lead), Bullets(tuple(items))), figure)


def build_index(cases, seed, trajectory_note: str = "", trajectory_blocks=(), extra_blocks=(),
                answer: Answer | None = None) -> Document:
    """cases: [(folder name, Comparison)] in order. No wall time (timings.json holds it)."""
    doc = Document("Reproducing Choi & Hong (2008): whole-body pushing posture of an 18-DOF humanoid")
    first: Comparison = cases[0][1]
    v = first.versions
    if answer is not None:
        doc.add(answer)
    doc.add(Para("`posture-opt reproduce` ran the paper's three cases (problems/paper-case1..3.yaml) with every "
                 "solver profile: the paper's simple GA, a tuned GA, CMA-ES, IPOPT and the certifying grid, "
                 f"seed {seed} (casadi {v.get('casadi')}, deap {v.get('deap')}, "
                 f"ipopt {v.get('ipopt')}); wall times are in timings.json beside this file. Each case has its own "
                 "report: " + ", ".join(f"[{n}]({n}/report.md)" for n, _ in cases) + "."))
    doc.add(Heading("The cases"), cases_table(cases))
    doc.add(Heading("Against the paper"),
            Para("The paper prints four metrics of its GA's posture, not the pose, so its objective is recovered from "
                 "them (exactly, by identities of the metrics; ± from the paper's rounding)."),
            Bullets(tuple(f"**{n}**: {c.paper.verdict}" for n, c in cases if c.paper is not None)))
    doc.add(metrics_table(cases))
    doc.add(Heading("Solvers"), solvers_table(cases))
    notes = [f"{n}: {x}" for n, c in cases for x in c.notes]
    if notes:
        doc.add(Bullets(tuple(notes)))
    if all(c.statics for _, c in cases):
        doc.add(Heading("Statics"),
                Para("The paper's fixed forces balance forces but not moments; each case report's Statics section "
                     "solves the contact wrenches from whole-body equilibrium instead (weight, friction cones, the "
                     "feet, torque limits) and gives the largest push."), statics_table(cases))
    doc.add(Heading("Trajectory (case 3)"), Para(trajectory_note or "Not written."))
    doc.add(*trajectory_blocks)
    doc.add(*extra_blocks)
    return doc


def write_index(folder, index_js: dict, cases, timings: dict | None = None) -> dict:
    """index.md, index.html and results.json (= index_js) into folder, from the cases [(folder name,
    Comparison)] and index_js (index_results); timings.json too when ``timings`` is given (the total
    wall time, the processes and each case's solver time: reproduce). The case-3 trajectory's
    snapshot figure is embedded where its record lists it."""
    from .case_figures import as_written

    folder = Path(folder)
    snap = "case3/trajectory/snapshots"
    traj = next((r for name, c in cases if name == "case3" for r in c.trajectories if r["kind"] == "straight"), None)
    blocks = [Figure(snap, "Case 3: side-view snapshots from the initial posture to the optimum (the paper's Fig. 11).")
              ] if traj is not None and traj["ok"] and "snapshots.png" in traj["files"] else []
    note = " ".join(n for n in (trajectory_notes(c.problem, c.trajectories) for _, c in cases) if n)
    doc = build_index(cases, index_js["seed"], note, blocks, push_max_blocks(index_js["push_max"]),
                      index_answer(cases, folder))
    doc.blocks = as_written(doc.blocks, folder)  # an SVG link only where an SVG was written
    paths = {"md": folder / "index.md", "html": folder / "index.html", "json": folder / "results.json"}
    paths["md"].write_text(markdown.render(doc), encoding="utf-8")
    paths["html"].write_text(html.render(doc, folder), encoding="utf-8")
    paths["json"].write_text(results_text(index_js) + "\n", encoding="utf-8")
    if timings is not None:
        paths["timings"] = folder / TIMINGS
        paths["timings"].write_text(json.dumps(timings, indent=2) + "\n", encoding="utf-8")
    return paths
