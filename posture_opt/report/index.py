"""The index of ``posture-opt reproduce``: each case's answer in words beside one side view of
the three optima first, then the three case reports linked and summarized beside the paper's
Tables 6-8 (index.md and a self-contained index.html; wall times in timings.json)."""

from __future__ import annotations

import json
from pathlib import Path

from ..model.objectives import METRIC_NAMES
from . import html, markdown, tables
from ..study.comparison import Comparison
from .answer import case_line
from .case import TIMINGS
from .doc import Answer, Bullets, Document, Figure, Heading, Para, Table
from .paper import PRINTED_DECIMALS, units
from .push_section import short_name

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


def push_max_blocks(folder) -> list:
    """The committed push-max report beside this folder (``../push-max``): linked and summarized
    from its results.json when present; how to regenerate it either way."""
    here = Path(folder).parent / "push-max"
    how = (f"It is a committed extra, not part of `reproduce` (which keeps to the paper's three cases); regenerate "
           f"it from the repository root with `{PUSH_MAX_COMMAND}`.")
    try:
        js = json.loads((here / "results.json").read_text(encoding="utf-8"))
        rows = js["comparison"]["statics"]["push_table"]
        F = js["comparison"]["best_value"]
    except (OSError, ValueError, KeyError, TypeError):
        return [Heading("Extra: the largest push (push-max)"),
                Para("The push-max report (issue 6: the posture that pushes hardest, contact forces from "
                     "equilibrium) is not beside this folder. " + how)]
    paper = [r for r in rows if r["kind"] in ("initial", "case") and r["largest_push_N"] is not None]
    more = "; ".join(f"{short_name(r['posture'])} {r['largest_push_N']:.2f} N "
                     f"(+{r['more_N']:.2f} N, +{r['more_pct']:.1f} %)" for r in paper)
    return [Heading("Extra: the largest push (push-max)"),
            Para(f"[push-max](../push-max/report.md) maximizes the push itself, the contact forces solved from "
                 f"whole-body statics at every posture: its optimum holds {F:.2f} N, more than the paper's postures: "
                 f"{more}. " + how)]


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


def write_index(folder, cases, wall_time_s: float, seed, trajectory_note: str = "", jobs: int = 1) -> dict:
    """index.md, index.html and timings.json (the total wall time, the processes and each case's solver
    time); the case-3 trajectory's snapshot figure embedded when it was written."""
    folder = Path(folder)
    snap = "case3/trajectory/snapshots"
    blocks = [Figure(snap, "Case 3: side-view snapshots from the initial posture to the optimum (the paper's Fig. 11).")
              ] if (folder / f"{snap}.png").exists() else []
    doc = build_index(cases, seed, trajectory_note, blocks, push_max_blocks(folder), index_answer(cases, folder))
    from .case_figures import as_written

    doc.blocks = as_written(doc.blocks, folder)  # an SVG link only where an SVG was written
    paths = {"md": folder / "index.md", "html": folder / "index.html", "timings": folder / TIMINGS}
    paths["md"].write_text(markdown.render(doc), encoding="utf-8")
    paths["html"].write_text(html.render(doc, folder), encoding="utf-8")
    timings = {"wall_time_s": wall_time_s, "processes": jobs,
               "cases": {name: {"solvers_wall_time_s": c.wall_time_s} for name, c in cases}}
    paths["timings"].write_text(json.dumps(timings, indent=2) + "\n", encoding="utf-8")
    return paths
