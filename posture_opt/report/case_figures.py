"""The report's figures, as matplotlib Figures (no pyplot state), saved as PNG (and SVG when the
formats in force hold it: ``posture_opt.plotting.save.figure_formats``).

- postures: side views (x-z) of the initial posture and each solver's optimum, one panel per
  solver, drawn by ``posture_opt.plotting.side_view.draw_posture`` (the paper's Figs. 4, 8a-10a);
- torque ratios: 100 |tau_i| / tau_max_i per joint, initial against each optimum, grouped bars
  with the limit at 100 % (Figs. 8b-10b);
- convergence: each GA's best and mean objective of the feasible individuals per generation
  (Result.history), the number feasible on a twin axis, the certified optimum F* as a line;
- landscape: landscape_figures.py.

Every number drawn comes from the Comparison (its Results, statics and analyses, computed in
study/); a posture is drawn from its pose and joint angles through the problem's FK Functions.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..plotting.save import save_figure
from ..plotting.side_view import FORCE_SCALE_M_PER_N, add_legend, draw_posture
from . import numbers
from ..study.comparison import Comparison, ratio_pct
from ..study.paper import paper_design, table_label, units
from .styles import INITIAL_COLOR, solver_color

STATICS_FORCE_SCALE = 0.5  # solved wrenches (one sole may carry ~450 N): shorter arrows than the fixed forces


def save(fig: Figure, folder, stem: str) -> list[Path]:
    """Write <folder>/<stem>.png (110 dpi) and, when asked, .svg, byte-stable across runs; returns the paths."""
    return save_figure(fig, folder, stem, dpi=110)


def as_written(blocks, folder) -> list:
    """The blocks with each figure's SVG link kept only where <folder>/<stem>.svg was written (an
    Answer's figure too), so that neither report.md nor report.html links a file that is not there."""
    from .doc import Answer, Figure as FigureBlock

    def fix(b):
        if isinstance(b, FigureBlock) and b.svg and not (Path(folder) / f"{b.stem}.svg").is_file():
            return dataclasses.replace(b, svg=False)
        if isinstance(b, Answer) and b.figure is not None:
            return dataclasses.replace(b, figure=fix(b.figure))
        return b

    return [fix(b) for b in blocks]


def axis_label(problem) -> str:
    """The objective's axis label: 'F = name [unit]'."""
    u = units(problem)
    return f"F = {problem.objective.name}" + (f" [{u}]" if u else "")


# ---- postures --------------------------------------------------------------------------------
def posture_figure(c: Comparison, wrenches=None) -> Figure:
    """wrenches: per result, (6, n_contacts) forces to draw instead of the problem's fixed ones (or None)."""
    p = c.problem
    W_of = {id(r): w for r, w in zip(c.results, wrenches)} if wrenches is not None else {}
    found = [r for r in c.results if r.design is not None and r.q is not None]
    panels = found or [None]
    ncol = min(2, len(panels))
    nrow = math.ceil(len(panels) / ncol)
    fig = Figure(figsize=(5.2 * ncol, 4.9 * nrow), layout="constrained")
    init_pose = p.pose_of(p.initial_design)
    for k, r in enumerate(panels):
        ax = fig.add_subplot(nrow, ncol, k + 1)
        draw_posture(ax, p, init_pose, c.initial["q"], label="initial (A)", color=INITIAL_COLOR, alpha=0.75,
                     forces=r is None, scene=True, legend=False, lw=1.6)
        if r is not None:
            draw_posture(ax, p, p.pose_of(r.design), r.q, label=f"{r.solver} (B)", color=solver_color(c, r),
                         forces=True,
                         scene=False, legend=False, wrenches=W_of.get(id(r)),
                         force_scale_m_per_N=FORCE_SCALE_M_PER_N * (STATICS_FORCE_SCALE if id(r) in W_of else 1.0))
            ax.set_title(f"{r.solver} ({r.status}): " + ", ".join(_design_text(p, r.design)), fontsize=9)
        else:
            ax.set_title("initial posture (no solver found a posture)", fontsize=9)
        ax.grid(True, lw=0.3, alpha=0.5)
        add_legend(ax, loc="upper left", fontsize=7)
    fig.suptitle(f"{p.name}: side view (x-z), initial posture (grey) and each solver's optimum", fontsize=11)
    return fig


SAME_POSTURE = {"m": 1e-4, "deg": 1e-2}  # designs closer than the words' resolution draw as one posture
SAME_F_SHARE = 1e-6  # another answer this share of the possible improvement from F* is optimal too


def _same(problem, a, b) -> bool:
    return all(abs(v.to_file_units(x) - v.to_file_units(y)) < SAME_POSTURE.get(v.unit, 1e-4)
               for v, x, y in zip(problem.design, a, b))


def overview_figure(c: Comparison, wrenches=None, initial_label: str = "initial posture") -> tuple[Figure, list[str]]:
    """ONE side view: the initial posture, the paper's (where its reference block gives a design: the
    whole posture, or only its trunk lean when it prints only Ry) and the optimal postures (F*, bold,
    with its contact forces; other answers within SAME_F_SHARE of the possible improvement from F*
    that are different postures, thin: the optimal set). Returns (figure, the parts of its caption
    naming what is drawn)."""
    from ..plotting.side_view import figure_overlay

    p = c.problem
    W_of = {id(r): w for r, w in zip(c.results, wrenches)} if wrenches is not None else {}
    postures = [dict(label=initial_label, pose=p.pose_of(p.initial_design), q=c.initial["q"], color=INITIAL_COLOR,
                     lw=1.8, alpha=0.9)]
    said = [f"{initial_label} (grey)"]
    lean = None
    d_paper, given = paper_design(p)
    src = getattr(getattr(p, "reference", None), "source", None)
    paper_label = f"the paper's posture ({table_label(src)})" if src else "the reference posture"
    ref = c.reference_posture  # study/paper.py: the posture of a whole reference design, where the IK reaches it
    if ref is not None:
        postures.append(dict(label=paper_label, pose=p.pose_of(np.array(ref["design_si"], float)),
                             q=np.array(ref["q_rad"], float), color="C3", lw=1.8))
        said.append(f"{paper_label} (red)")
    b = c.best
    if b is not None and b.design is not None and b.q is not None:
        sc = STATICS_FORCE_SCALE if id(b) in W_of else 1.0
        postures.append(dict(label=f"optimum F* ({b.solver}): " + ", ".join(_design_text(p, b.design)),
                             pose=p.pose_of(b.design), q=b.q, color=solver_color(c, b), lw=2.6, forces=True,
                             wrenches=W_of.get(id(b)), force_scale_m_per_N=FORCE_SCALE_M_PER_N * sc))
        said.append(f"the optimum F* of `{b.solver}` (bold, with its contact forces)")
        drawn = [b.design]
        for r, (g, share) in zip(c.results, c.gaps):
            if r is b or r.design is None or r.q is None or share is None or abs(share) > SAME_F_SHARE:
                continue
            if any(_same(p, r.design, d) for d in drawn):
                continue
            drawn.append(r.design)
            postures.append(dict(label=f"also optimal ({r.solver}): " + ", ".join(_design_text(p, r.design)),
                                 pose=p.pose_of(r.design), q=r.q, color=solver_color(c, r), lw=1.3, alpha=0.85))
        if len(drawn) > 1:
            said.append("other answers of the same F* (within numerical precision) that are different postures: the "
                        "optimum is a set (thin)")
        if d_paper is None and "Ry_deg" in given and any(v.report_name == "Ry_deg" for v in p.design):
            pose = p.pose_of(b.design)
            lean = dict(cog=(pose[0], pose[2]), Ry_rad=np.radians(float(given["Ry_deg"])), color="C3",
                        label=f"the paper's trunk lean, Ry ≈ {given['Ry_deg']:g} deg (it prints no Px, Pz)")
            said.append(f"the paper's trunk lean Ry ≈ {given['Ry_deg']:g} deg as a red dashed line through the "
                        "optimum's COG (its figure gives only that angle, so its whole posture cannot be drawn)")
    fig = figure_overlay(p, postures, f"{p.name}: side view (x-z)", lean=lean, figsize=(6.6, 5.4))
    return fig, said


def _design_text(problem, design) -> list[str]:
    return [f"{v.name} = {numbers.design_value(v, v.to_file_units(x))}" for v, x in zip(problem.design, design)]


# ---- torque ratios ---------------------------------------------------------------------------
def torque_ratio_figure(c: Comparison) -> Figure:
    p = c.problem
    rows = [("initial (A)", ratio_pct(p, c.initial["tau_Nm"]), INITIAL_COLOR)] + [
        (r.solver, ratio_pct(p, r.tau_Nm), solver_color(c, r)) for r in c.results if r.tau_Nm is not None]
    n = p.robot.n_joints
    fig = Figure(figsize=(11.5, 4.8), layout="constrained")
    ax = fig.add_subplot()
    width = 0.84 / len(rows)
    x = np.arange(n)
    for k, (label, ratio, color) in enumerate(rows):
        ax.bar(x - 0.42 + width * (k + 0.5), ratio, width, label=label, color=color, edgecolor="none")
    ax.axhline(100.0, color="tab:red", ls="--", lw=1.2, label="torque limit (100 %)")
    ax.set_xticks(x, [f"{j.number} {j.name}" for j in p.robot.joints], rotation=55, ha="right", fontsize=8)
    ax.set_xlim(-0.6, n - 0.4)
    top = max(105.0, max(float(np.max(r)) for _, r, _ in rows) * 1.08)
    ax.set_ylim(0, top)
    ax.set_xlabel("joint (number and name)")
    ax.set_ylabel("torque ratio 100 |τ| / τmax [%]")
    ax.set_title(f"{p.name}: torque ratio of every joint, initial posture against each optimum", fontsize=10)
    ax.grid(True, axis="y", lw=0.3, alpha=0.6)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.9)
    return fig


# ---- GA convergence --------------------------------------------------------------------------
def ga_results(c: Comparison):
    return [r for r in c.results if r.history and "gen" in r.history[0]]


def cumulative_evals(history) -> np.ndarray:
    """Evaluations so far at each generation: the cumulative sum of the rows' per-generation "evals"."""
    return np.cumsum([float(h.get("evals") or 0) for h in history])


def convergence_figure(c: Comparison) -> Figure | None:
    """Every result with a per-generation history on ONE axis of objective evaluations (cumulative),
    so that GA profiles of different population sizes compare: best of generation (solid) and mean
    of the feasible (thin) above, the share of the population feasible below; None without one."""
    runs = ga_results(c)
    if not runs:
        return None
    p = c.problem
    fig = Figure(figsize=(9.6, 6.0), layout="constrained")
    ax, axf = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    bests, means = [], []
    for r in runs:
        x = cumulative_evals(r.history)
        best = np.array([_num(h.get("best_objective")) for h in r.history])
        mean = np.array([_num(h.get("mean_objective")) for h in r.history])
        nfeas = np.array([_num(h.get("n_feasible")) for h in r.history])
        # each row's own evaluations: the population (GA), or a CMA-ES generation whose restarts grow it
        pop = np.array([_num(h.get("evals")) or float(np.nanmax(nfeas) or 1.0) for h in r.history])
        color = solver_color(c, r)
        share = c.gaps[list(c.results).index(r)][1]
        share = 0.0 if share is not None and abs(share) < 1e-9 else share  # a tie with F*, not rounding noise
        final = (f": final F = {numbers.sig(r.objective_value, 7)}"
                 + (f", {numbers.sig(100 * share, 3)} % of the possible improvement missed" if share is not None
                    else "") if r.objective_value is not None else f": {r.status}")
        ax.plot(x, best, color=color, lw=1.7, label=f"{r.solver}, best of generation{final}")
        ax.plot(x, mean, color=color, lw=0.9, ls=":", alpha=0.9, label=f"{r.solver}, mean of feasible")
        axf.step(x, 100.0 * nfeas / pop, where="post", color=color, lw=1.1, label=r.solver)
        bests.append(best)
        means.append(mean)
    if c.F_best is not None:
        what = "certified optimum F*" if c.best_certified else f"{c.best_label} F*"
        ax.axhline(c.F_best, color="k", ls="--", lw=1.0, label=f"{what} = {numbers.sig(c.F_best, 7)}")
    _convergence_ylim(ax, np.concatenate(bests), np.concatenate(means), c.F_best, c.F_initial)
    ax.set_ylabel(axis_label(p))
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.legend(fontsize=7, loc="lower right" if p.objective.sense == "maximize" else "upper right", framealpha=0.9)
    axf.set_ylim(0, 105)
    axf.set_ylabel("feasible [%]")
    axf.set_xlabel("objective evaluations (cumulative)")
    axf.grid(True, lw=0.3, alpha=0.5)
    axf.legend(fontsize=7, loc="lower right", framealpha=0.9)
    fig.suptitle(f"{p.name}: GA convergence against evaluations, objective {p.objective.sense}d", fontsize=11)
    return fig


def _num(x) -> float:
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def _convergence_ylim(ax, best, mean, F_star, F_init):
    """Zoom on the informative band: the best curve, F*, the initial value and the mean's bulk."""
    vals = [v for v in np.concatenate([best, [F_star if F_star is not None else np.nan, F_init]]) if np.isfinite(v)]
    m = mean[np.isfinite(mean)]
    if m.size:
        vals += list(np.percentile(m, [5, 95]))
    if not vals:
        return
    lo, hi = min(vals), max(vals)
    pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi) * 0.01, 1e-6)
    ax.set_ylim(lo - pad, hi + pad)
