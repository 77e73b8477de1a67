"""The Pareto section of a comparison of a problem with ``objectives:`` (render only).

Its numbers: the fronts in the Results' ``extra["front"]``, the single-objective optima in
``extra["anchors"]``, and ``Comparison.pareto`` (study/fronts.py: the reference point, each front's
hypervolume, the postures drawn, evaluated there).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..statics import tradeoff as push_tradeoff
from ..study.fronts import anchors, fronts, signs
from .doc import Figure as FigureBlock
from .doc import Heading, Para, Table
from .case_figures import save

TRADEOFF_TEXT = ("What is traded (posture_opt/statics/tradeoff.py): a point is a posture θ holding a push P "
                 "between 0 and "
                 "its largest push F*(θ); objective 1 is P [N], objective 2 is {o2} of the contact wrenches that "
                 "optimize it among those balancing the weight and the push P (friction, CoP, torsion and the torque "
                 "limits; one LP at (θ, P)). NSGA-II carries the push share P / F*(θ) as one more gene; the "
                 "epsilon-constraint maximizes P over posture, joint angles and wrenches with |τ_i| ≤ τmax_i − ε, "
                 "each point recomputed by the LP at its push. A posture alone (the summary above, the single-"
                 "objective solvers) is taken at its largest push.")
MARKERS = {"nsga2": "o", "ipopt_eps": "s"}


def _label(o) -> str:
    return f"{o.name} [{o.unit}]" if getattr(o, "unit", "1") not in ("1", "") else o.name


def front_figure(c, fr, anc) -> Figure:
    p = c.problem
    o1, o2 = p.objectives[0], p.objectives[1]
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.add_subplot()
    for k, (r, F) in enumerate(fr):
        order = np.argsort(F[:, 0])
        ax.plot(F[order, 0], F[order, 1], marker=MARKERS.get(r.backend, "^"), ms=4, lw=0.8, color=f"C{k}",
                label=f"{r.solver} ({len(F)} points)")
    if anc:
        A, B = anc["primary"]["objectives"], anc.get("second", {})
        ax.plot([A[0]], [A[1]], "*", ms=13, color="k", label=f"{o1.name} optimum (IPOPT)")
        ax.axhline(B.get("value", np.nan), color="k", ls=":", lw=0.8, label=f"{o2.name} optimum (IPOPT, alone)")
    ax.set_xlabel(_label(o1))
    ax.set_ylabel(_label(o2))
    ax.ticklabel_format(useOffset=False)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"Pareto fronts of {p.name}", fontsize=9)
    return fig


def posture_figure(c, r, drawn: dict):
    """The points of front r that ``Comparison.pareto`` drew (first, middle, last) in one side view."""
    from ..plotting.side_view import figure_overlay

    p = c.problem
    front = r.extra["front"]
    postures = []
    for k, pt in enumerate(drawn["points"]):
        i = pt["index"]
        vals = ", ".join(f"{o.name} {x:.6g}" for o, x in zip(p.objectives, front[i]["objectives"]))
        postures.append({"label": f"point {i + 1}/{len(front)}: {vals}", "pose": np.array(pt["pose"], float),
                         "q": np.array(pt["q_rad"], float), "color": f"C{k}"})
    return figure_overlay(p, postures, f"Postures along the front of {r.solver}")


def blocks(c, folder) -> list:
    """The Pareto section's blocks (figures saved into folder)."""
    p = c.problem
    fr = fronts(c)
    trade = push_tradeoff.applies(p)
    out = [Heading("Pareto fronts")]
    if not fr:
        return out + [Para("No solver returned a front (the Pareto profiles are solvers/nsga2.yaml and "
                           "solvers/ipopt-eps.yaml).")]
    o1, o2 = p.objectives[0], p.objectives[1]
    anc = anchors(c)
    ref, hv = c.pareto["reference_point"], c.pareto["hypervolumes"]
    unit = f"{o1.unit}·{o2.unit}"
    if trade:
        out.append(Para(TRADEOFF_TEXT.format(o2=o2.name)))
    out.append(Para(f"Objective 1 ({o1.sense} {o1.name}, the primary) against objective 2 ({o2.sense} {o2.name}). "
                    "Every point is a feasible posture, recomputed by the problem's shared Functions, that no other "
                    "point of its front dominates. Hypervolume: the area dominated by a front with respect to the "
                    f"reference point ({ref[0]:.6g}, {ref[1]:.6g}), the worst value of each objective over all the "
                    "fronts shown."))
    rows = []
    for (r, F), h in zip(fr, hv):
        rows.append((r.solver, r.backend, str(len(F)), f"{F[:, 0].min():.6g} .. {F[:, 0].max():.6g}",
                     f"{F[:, 1].min():.6g} .. {F[:, 1].max():.6g}", f"{h:.6g}", f"{h / max(hv):.4f}"))
    out.append(Table(("solver", "backend", "points", f"{o1.name} range", f"{o2.name} range",
                      f"hypervolume [{unit}]", "share of the largest"), tuple(rows), "llrrrrr",
                     "The fronts"))
    if anc:
        A, B = anc["primary"]["objectives"], anc["second"]
        best1 = [(r.solver, (F[:, 0] * signs(p)[0]).max() * signs(p)[0]) for r, F in fr]
        best2 = [(r.solver, (F[:, 1] * signs(p)[1]).max() * signs(p)[1]) for r, F in fr]
        out.append(Para(f"Single-objective optima (IPOPT's multi-start, solved by the epsilon-constraint profile "
                        f"as its anchors): {o1.name} = {A[0]:.6g} alone (where {o2.name} = {A[1]:.6g}); {o2.name} = "
                        f"{B['value']:.6g} alone, on the problem file with {o2.name} its one objective"
                        + (" and no push (statics.push.force_N 0; the bound min τmax of the kind when it equals "
                           f"{min(p.torque_max_Nm):.6g} Nm: no push keeps more)" if trade else "")
                        + ". Front end points: " + "; ".join(f"`{s}` best {o1.name} {v:.6g}" for s, v in best1) + "; "
                        + "; ".join(f"`{s}` best {o2.name} {v:.6g}" for s, v in best2) + "."))
    f = front_figure(c, fr, anc)
    save(f, folder, "figures/pareto_front")
    out.append(FigureBlock("figures/pareto_front", f"{o1.name} against {o2.name}: each solver's front, the primary's "
                           "single-objective optimum (star) and the second objective's (dotted line)."))
    drawn = c.pareto["drawn"]
    r_draw = next(r for r, _ in fr if r.solver == drawn["solver"])
    f = posture_figure(c, r_draw, drawn)
    save(f, folder, "figures/pareto_postures")
    out.append(FigureBlock("figures/pareto_postures", f"Side view (x-z) of the first, middle and last points of "
                           f"`{r_draw.solver}`'s front (best {o1.name} first); right limbs solid, left dashed."))
    return out
