"""One comparison report: the document, its figures, and the files of a report folder.

    <folder>/report.md, report.html (self-contained), results.json, figures/<name>.png (and .svg
    when the formats in force hold it, see plotting/save.py), timings.json (every wall time; the
    other files hold none, so they are byte-stable)

Every report opens with the answer in words (answer.py) beside ONE figure overlaying the initial,
the paper's and the optimal postures; the tables follow.

``write_case_report(c, folder)`` writes the results.json of a Comparison that ``study/`` solved and
analysed (study/results_file.py), then renders the report from that file's content alone (the
Comparison rebuilt from it: ``comparison_from_json``), so that ``render_from_results`` (render.py)
rewrites the same bytes from a committed results.json without solving anything. The folder is
written as it is (the caller makes it atomic, see atomic.py). The paper (its figures, its tables)
is named only for a problem with a ``reference`` block.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..model.objectives import METRIC_NAMES
from ..study.comparison import Comparison, is_certified
from ..study.paper import PRINTED_DECIMALS, metric_differs, source_of, verdict
from ..study.push_rows import initial_label
from ..study.results_file import comparison_from_json, results_json, results_text, split_times
from . import case_figures as figs
from . import html, landscape_figures, markdown, statics_section, tables
from .answer import answer_blocks
from .doc import Answer, Bullets, Document, Figure, Heading, Para
from .text import format_table

SECTION_TITLES = ("Problem", "Software", "Summary", "Optimality gap", "Against the paper", "Statics",
                  "Results per solver", "Figures", "Joint angles and torques")


def _wrenches(c: Comparison) -> list | None:
    """Per result, the contact wrenches (6, n_contacts) to draw: under a statics objective those of
    its largest push (the problem has no fixed forces); None: the problem's fixed forces."""
    st = c.statics
    if not c.problem.push_objective or st is None:
        return None
    out = []
    for blk in st["results"]:
        W = (blk or {}).get("push", {}).get("wrenches_world") if blk else None
        out.append(None if W is None else np.asarray(W, float).T)
    return out


def overview_block(c: Comparison, folder) -> Figure:
    """The report's first figure: initial, the paper's and the optimal postures in ONE side view."""
    statics_obj = bool(c.problem.push_objective)
    init = initial_label(c) if statics_obj else "initial posture (A)"
    f, said = figs.overview_figure(c, _wrenches(c), init)
    figs.save(f, folder, "figures/posture")
    forces = (" The arrows are the contact wrenches of its largest push, solved from equilibrium (at half the fixed "
              "forces' scale)." if statics_obj else " The arrows are the fixed contact forces on the robot.")
    return Figure("figures/posture", "Side view (x-z), overlaid: " + "; ".join(said) + ". Right limbs solid, left "
                  "dashed; the circle is the COG." + forces)


def make_figures(c: Comparison, folder) -> list[Figure]:
    """Draw and save every figure but the overview; returns the Figure blocks in report order."""
    blocks = []
    statics_obj = bool(c.problem.push_objective)
    cited = source_of(c.problem) is not None
    f = figs.posture_figure(c, _wrenches(c))
    figs.save(f, folder, "figures/posture_per_solver")
    forces = ("the contact wrenches of each posture's largest push (solved from equilibrium) as arrows, at half the "
              "fixed forces' scale"
              if statics_obj else "contact forces on the robot as arrows")
    blocks.append(Figure("figures/posture_per_solver", "Side view (x-z) of the initial posture (grey) and each "
                         f"solver's optimum, one panel each; right limbs solid, left dashed, {forces}"
                         + (" (the paper's Figs. 4 and 8a-10a)." if cited else ".")))
    f = figs.torque_ratio_figure(c)
    figs.save(f, folder, "figures/torque_ratio")
    tau = (" The torques are the equilibrium ones: those of the contact wrenches that realize each posture's largest "
           "push." if statics_obj else "")
    blocks.append(Figure("figures/torque_ratio", "Torque ratio 100 |τ|/τmax of every joint, initial posture against "
                         "each optimum; the dashed line is the limit"
                         + (" (the paper's Figs. 8b-10b)." if cited else ".")
                         + tau))
    f = figs.convergence_figure(c)
    if f is not None:
        figs.save(f, folder, "figures/convergence")
        blocks.append(Figure("figures/convergence", "GA convergence against objective evaluations (cumulative), "
                             "every GA profile on one axis: best of each generation (solid) and mean of its feasible "
                             "individuals (dotted), the optimum F* as a dashed line; below, the share of each "
                             "generation that is feasible."))
    return blocks + landscape_blocks(c, folder)


def landscape_blocks(c: Comparison, folder) -> list[Figure]:
    """The landscape figures of c.landscape (study/landscape.py), saved; their Figure blocks."""
    if c.landscape is None:
        return [Para("The landscape was not computed.")]
    statics_obj = bool(c.problem.push_objective)
    blocks = []
    f = landscape_figures.landscape_1d_figure(c, landscape_figures.landscape_slices(c))
    figs.save(f, folder, "figures/landscape_1d")
    n1, n2 = c.landscape["points_per_slice"], c.landscape["points_per_axis"]
    cost = (f" One linear program per point (the largest push), so the slices are coarser: {n1} points over each "
            "bound and as many in each zoom." if statics_obj else "")
    blocks.append(Figure("figures/landscape_1d", "The objective along each design variable through the optimum "
                         "(the others held there); grey: infeasible (IK fails or a torque over its limit)." + cost))
    f = landscape_figures.landscape_2d_figure(c)
    if f is not None:
        pair = c.landscape["pair"]
        figs.save(f, folder, "figures/landscape_2d")
        names = " and ".join(c.problem.design[k].name for k in pair)
        cost = f" A coarse {n2} x {n2} grid: one linear program per point." if statics_obj else ""
        blocks.append(Figure("figures/landscape_2d", f"The objective over {names}, the two variables along which it "
                             "varies most, with the rest held at the optimum; hatched: infeasible." + cost))
    return blocks


def _problem_blocks(c: Comparison) -> list:
    p = c.problem
    r = p.robot
    obj = p.objective
    return [
        Heading("Problem"),
        Para(p.description or p.name),
        Bullets((f"robot `{r.name}`: {r.n_joints} joints, contacts "
                 + ", ".join(f"`{x.name}` ({x.limb})" for x in r.contacts),
                 f"objective: **{obj.sense} {obj.name}**, {obj.kind.description}",
                 "constraints: " + ", ".join({"torque_limits": "|τ_i| ≤ τmax_i for every joint",
                                              "ik_exists": "the IK has a solution (every contact reached)"}.get(k, k)
                                             for k in p.constraints),
                 f"problem file `{c.problem_file}`; seed {c.seed}")),
        tables.contacts_table(p),
        tables.design_table(p),
    ]


def _software_blocks(c: Comparison) -> list:
    v = c.versions
    return [Heading("Software"),
            Bullets(tuple(f"{k} {v[k]}" for k in ("casadi", "deap", "ipopt", "numpy", "matplotlib") if k in v))]


def _gap_blocks(c: Comparison) -> list:
    b = c.best
    if b is None:
        text = "No solver found a feasible posture, so there is no optimum to measure gaps against."
    else:
        what = ("the best optimum found, certified (the grid's certificate confirms it)" if c.best_certified
                else f"the best answer found ({c.best_label}); **no solver certified an optimum**, so these gaps "
                     "are relative")
        text = (f"F* = {b.objective_value:.6f} from `{b.solver}` ({b.backend}), {what}. The gap is F* - F in "
                f"objective units (sense-aware: positive means worse), and the share of the possible improvement "
                f"missed is (F* - F) / (F* - F_initial) with F_initial = {c.F_initial:.6f} at the initial posture.")
    out = [Heading("Optimality gap"), Para(text), tables.gap_table(c)]
    out += [Para(t) for t in (optimum_set_text(c), binding_text(c)) if t]
    if c.notes:
        out.append(Bullets(c.notes))
    return out


def optimum_set_text(c: Comparison) -> str:
    """Where the grid's polished branches (extra.near_optimal) spread, the optimum is a set: say how wide."""
    for r in c.results:
        near = (r.extra or {}).get("near_optimal") if r.backend == "grid" else None
        br = (near or {}).get("polished_branches") or {}
        if not br.get("count") or "min" not in br or "max" not in br:
            continue
        parts = []
        for v in c.problem.design:
            lo, hi = br["min"].get(v.report_name), br["max"].get(v.report_name)
            if lo is None or hi is None:
                continue
            if hi - lo > (1e-3 if v.unit == "deg" else 1e-6):
                parts.append(f"{v.name} from {tables.fnum(lo, 3 if v.unit == 'deg' else 5)} to "
                             f"{tables.fnum(hi, 3 if v.unit == 'deg' else 5)} {v.unit}")
        tol = near.get("tolerance")
        within = f" within {tables.fsig(tol)} of F*" if tol is not None else ""
        if parts:
            return (f"The optimum is not a single posture: the grid's {br['count']} polished branches{within} "
                    f"spread over " + ", ".join(parts) + ", so solvers may report different designs of (nearly) "
                    "the same value.")
        return f"The grid's {br['count']} polished branches{within} meet at one posture: the optimum is unique."
    return ""


def binding_text(c: Comparison) -> str:
    """For a min-type objective, the joints that attain the minimum at F*."""
    b = c.best
    if b is None or b.tau_Nm is None or c.problem.objective.name != "min_remaining_torque":
        return ""
    p = c.problem
    remaining = p.torque_max_Nm - abs(b.tau_Nm)
    m = remaining.min()
    joints = [f"{j.number} {j.name}" for j in p.robot.joints if remaining[j.index] <= m + 1e-6]
    tau0 = c.initial["tau_Nm"]
    idle = [j for j in p.robot.joints if abs(b.tau_Nm[j.index]) < 1e-9 and abs(tau0[j.index]) < 1e-9]
    text = f"At F* the minimum remaining torque {m:.4f} Nm is attained by joints " + ", ".join(joints) + "."
    if idle:
        cap = min(j.torque_max_Nm for j in idle)
        text += (" Joints " + ", ".join(f"{j.number} {j.name}" for j in idle) + " carry no torque at the initial "
                 "posture nor at the optimum (the limbs move in their sagittal planes only), so they keep their whole "
                 f"limit and F cannot exceed {cap:g} Nm; an optimum at that bound is reached wherever every other "
                 "joint keeps at least as much.")
    return text


def _paper_blocks(c: Comparison, statics=None) -> list:
    if statics is not None and statics.paper_blocks:
        return list(statics.paper_blocks)
    pc = c.paper
    if source_of(c.problem) is None:
        return [Heading(statics_section.NO_REFERENCE_TITLE), Para(statics_section.NO_REFERENCE_TEXT)]
    out = [Heading("Against the paper")]
    if pc is None:
        return out + [Para("The problem file gives no published numbers to compare with.")]
    out.append(Para(f"Published: {pc.source}. {pc.note}"))
    out.append(Para("The paper prints four metrics of its GA's posture, not the pose itself, so its posture cannot be "
                    "re-evaluated under this model; what can be compared is its objective value recovered from the "
                    f"printed metrics ({pc.formula}; uncertainty from the paper's rounding) and the metrics row by "
                    "row."))
    out.append(Para(f"**{pc.verdict}**"))
    return out


def _solver_blocks(c: Comparison) -> list:
    out = [Heading("Results per solver")]
    p = c.problem
    pc = c.paper
    for k, r in enumerate(c.results):
        out.append(Heading(f"{r.solver} ({r.backend}): {r.status}", 3))
        if not r.found:
            out.append(Para(f"No feasible posture: status **{r.status}**"
                            + (f", reason: {r.message}" if r.message else "") + "."))
        out.append(tables.solver_table(c, k))
        if pc is not None and r.found and r.metrics is not None:
            diffs = [f"{tables.METRIC_LABELS[n].split(' [')[0].lower()} {r.metrics[i]:.4f} against "
                     f"{pc.metrics[n]:.{PRINTED_DECIMALS[n]}f}" for i, n in enumerate(METRIC_NAMES)
                     if n in pc.metrics and metric_differs(n, r.metrics[i], pc.metrics[n])]
            if pc.F_paper is not None:
                out.append(Para(verdict(p, r.objective_value, f"`{r.solver}`", pc.F_paper, pc.F_uncertainty,
                                        c.F_initial,
                                        certified=is_certified(r))))
            if diffs:
                out.append(Para("Metrics that differ from the paper's beyond its rounding: " + "; ".join(diffs) + "."))
        out.append(tables.detail_table(c, k))
    return out


def build_document(c: Comparison, figure_blocks, extra_blocks=(), statics=None, overview=None) -> Document:
    """The report: the answer in words beside the overview figure first (answer.py), then the tables;
    statics: a statics_section.StaticsSection (its blocks after "Against the paper")."""
    p = c.problem
    doc = Document(f"Solver comparison: {p.name}")
    os_ = (c.statics or {}).get("optimum_set")
    doc.add(Answer(tuple(answer_blocks(c, os_)), overview))
    doc.add(*_problem_blocks(c), *_software_blocks(c))
    doc.add(Heading("Summary"), tables.summary_table(c))
    doc.add(*_gap_blocks(c), *_paper_blocks(c, statics))
    if statics is not None:
        doc.add(*statics.blocks)
    doc.add(*_solver_blocks(c))
    doc.add(Heading("Figures"), *figure_blocks)
    doc.add(*extra_blocks)
    doc.add(Heading("Joint angles and torques"), tables.joints_table(c, "angle"), tables.joints_table(c, "torque"))
    return doc


TIMINGS = "timings.json"  # wall times, apart from the committed report files (study/results_file.split_times)


def write_case_report(c: Comparison, folder) -> dict:
    """Write results.json, report.md, report.html, the figures and timings.json into folder; returns
    the paths. The report is rendered from results.json's content (render_case), every wall time in
    timings.json alone, so a re-run rewrites the other files byte for byte unless an answer changed."""
    js, timings = split_times(results_json(c))
    paths = render_case(comparison_from_json(js, c.problem), js, folder)
    paths["timings"] = Path(folder) / TIMINGS
    paths["timings"].write_text(json.dumps(timings, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return paths


def render_case(c: Comparison, js: dict, folder) -> dict:
    """results.json (= js), report.md, report.html and the figures of c (``comparison_from_json(js)``)
    into folder; returns the paths. Draws and writes only: every number comes from c."""
    from . import trajectory_section as trajectory

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    overview = overview_block(c, folder)
    fig_blocks = make_figures(c, folder)
    stat = statics_section.section(c, folder)
    extra_blocks = tuple(trajectory.blocks(c.problem, c.trajectories))
    if len(getattr(c.problem, "objectives", ())) > 1:  # a Pareto problem: its fronts (pareto.py)
        from . import pareto

        extra_blocks = (*pareto.blocks(c, folder), *extra_blocks)
    doc = build_document(c, fig_blocks, extra_blocks, stat, overview)
    doc.blocks = figs.as_written(doc.blocks, folder)  # an SVG link only where an SVG was written
    paths = {"md": folder / "report.md", "html": folder / "report.html", "json": folder / "results.json"}
    paths["md"].write_text(markdown.render(doc), encoding="utf-8")
    paths["html"].write_text(html.render(doc, folder), encoding="utf-8")
    paths["json"].write_text(results_text(js) + "\n", encoding="utf-8")
    return paths


def terminal_table(c: Comparison) -> str:
    """The comparison as a plain-text table for the terminal."""
    rows = []
    for r, (g, share) in zip(c.results, c.gaps):
        d = r.design if r.design is not None else [None] * c.problem.n_design
        rows.append([r.solver, r.backend, r.status, tables.fnum(r.objective_value, 6)]
                    + [tables.design_fmt(v, x) for v, x in zip(c.problem.design, d)]
                    + [tables.fsig(g), tables.fsig(None if share is None else 100 * share),
                       tables.fnum(r.wall_time_s, 2),
                       str(r.evaluations)])
    headers = (["solver", "backend", "status", "F"] + [tables.design_label(v) for v in c.problem.design]
               + ["gap F*-F", "gap share [%]", "time [s]", "evals"])
    return format_table(headers, rows, "lll" + "r" * (len(headers) - 3))
