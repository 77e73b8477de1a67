"""The report's landscape figures, drawn from ``Comparison.landscape`` (study/landscape.py: the
objective along each design variable through the optimum, and over the two variables it varies
most along; NaN where infeasible: the IK fails or a torque is over its limit).

- ``landscape_1d``: top row, each slice over the whole bound; bottom row, zoomed around the
  optimum (the zoom share of each variable's range); grey spans over infeasible runs;
- ``landscape_2d``: a filled contour over the pair, infeasible designs hatched, the optimum, the
  initial posture and each solver's answer projected onto the plane.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from ..study.landscape import contour_of, slices_of
from .case_figures import axis_label
from .styles import INFEASIBLE_COLOR, solver_color


def landscape_slices(c) -> list[dict]:
    """The slices of c.landscape as arrays (study/landscape.py: slices_of)."""
    return slices_of(c.landscape, c.problem)


def _shade_runs(ax, xs, bad):
    """Grey spans over the runs of infeasible samples; run edges halfway to the next feasible sample."""
    k, n, first = 0, len(xs), True
    while k < n:
        if not bad[k]:
            k += 1
            continue
        m = k
        while m + 1 < n and bad[m + 1]:
            m += 1
        lo = xs[0] if k == 0 else 0.5 * (xs[k - 1] + xs[k])
        hi = xs[-1] if m == n - 1 else 0.5 * (xs[m] + xs[m + 1])
        ax.axvspan(lo, hi, color=INFEASIBLE_COLOR, alpha=0.8, lw=0, label="infeasible" if first else None)
        first = False
        k = m + 1


def _row_ylim(arrays):
    """One y range for a row of slices (same objective units), padded; None without data."""
    vals = np.concatenate([np.asarray(a, float).ravel() for a in arrays])
    vals = vals[np.isfinite(vals)]
    if not vals.size:
        return None
    lo, hi = float(vals.min()), float(vals.max())
    pad = 0.06 * (hi - lo) if hi > lo else max(1e-3 * abs(hi), 1e-9)
    return lo - pad, hi + pad


def landscape_1d_figure(c, sl: list[dict]) -> Figure:
    """Top row: each slice over the whole bound; bottom row: zoomed around the optimum."""
    p = c.problem
    x0 = np.array(c.landscape["center_si"], float)
    zoom_share = c.landscape["zoom_share"]
    F_star = c.F_best
    fig = Figure(figsize=(4.3 * len(sl), 7.0), layout="constrained")
    for row, (gkey, fkey) in enumerate((("grid", "F"), ("zoom_grid", "zoom_F"))):
        ylim = _row_ylim([s[fkey] for s in sl] + [np.array([F_star if F_star is not None else np.nan])])
        for i, s in enumerate(sl):
            v = s["var"]
            ax = fig.add_subplot(2, len(sl), row * len(sl) + i + 1)
            xs = np.array([v.to_file_units(g) for g in s[gkey]])
            F = s[fkey]
            bad = ~np.isfinite(F)
            _shade_runs(ax, xs, bad)
            ax.plot(xs, F, color="tab:blue", lw=1.5, label="F along the slice")
            ax.axvline(v.to_file_units(x0[s["k"]]), color="k", ls="--", lw=0.9)
            if F_star is not None:
                ax.plot(v.to_file_units(x0[s["k"]]), F_star, marker="*", ms=12, color="white", mec="k", ls="none",
                        label="optimum F*", zorder=5, clip_on=False)
            if row == 0:
                ax.axvline(v.to_file_units(v.initial), color="0.45", ls=":", lw=1.2, label="initial")
            if not np.isfinite(F).any():
                ax.text(0.5, 0.5, "infeasible except at the optimum" if F_star is not None else "infeasible",
                        transform=ax.transAxes, ha="center", va="center", fontsize=8,
                        bbox=dict(fc="white", ec="0.6", boxstyle="round,pad=0.3"))
            ax.set_xlabel(f"{v.name} [{v.unit}]")
            ax.set_ylabel(axis_label(p) if i == 0 else "")
            zoom = f" (zoom: ±{100 * zoom_share:g} % of its range)" if row == 1 else " (whole bound)"
            ax.set_title(f"along {v.name}{zoom}", fontsize=9)
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.ticklabel_format(axis="y", useOffset=False)
            ax.xaxis.set_major_locator(MaxNLocator(5))
            ax.set_xlim(xs[0], xs[-1])
            if ylim is not None:
                ax.set_ylim(*ylim)
            if i == 0 and row == 0:
                ax.legend(fontsize=7, framealpha=0.9)
    fig.suptitle(f"{p.name}: objective along each design variable through the optimum, the others held there",
                 fontsize=11)
    return fig


def landscape_2d_figure(c) -> Figure | None:
    """The contour of c.landscape over its pair (None without one: a single design variable)."""
    cont = contour_of(c.landscape)
    if cont is None:
        return None
    p = c.problem
    i, j = cont["pair"]
    pair = (i, j)
    vi, vj = p.design[i], p.design[j]
    x0 = np.array(c.landscape["center_si"], float)
    Gi, Gj = np.meshgrid(cont["grid_i"], cont["grid_j"])
    F = cont["F"]
    Xi = np.vectorize(vi.to_file_units)(Gi)
    Xj = np.vectorize(vj.to_file_units)(Gj)
    fig = Figure(figsize=(7.4, 5.6), layout="constrained")
    ax = fig.add_subplot()
    bad = ~np.isfinite(F)
    if bad.any():
        ax.contourf(Xi, Xj, bad.astype(float), levels=[0.5, 1.5], colors=[INFEASIBLE_COLOR], hatches=["//"])
    if np.isfinite(F).any():
        cs = ax.contourf(Xi, Xj, np.ma.masked_invalid(F), levels=20, cmap="viridis")
        ax.contour(Xi, Xj, np.ma.masked_invalid(F), levels=cs.levels[::2], colors="k", linewidths=0.35, alpha=0.6)
        cb = fig.colorbar(cs, ax=ax)
        cb.set_label(axis_label(p))
    handles = [Patch(facecolor=INFEASIBLE_COLOR, hatch="//", label="infeasible (IK fails or torque over limit)")]
    (h,) = ax.plot(vi.to_file_units(x0[i]), vj.to_file_units(x0[j]), marker="*", ms=16, color="white", mec="k",
                   ls="none", label="optimum F*", clip_on=False, zorder=5)
    handles.append(h)
    (h,) = ax.plot(vi.to_file_units(vi.initial), vj.to_file_units(vj.initial), marker="o", ms=8, color="0.5", mec="k",
                   ls="none", label="initial posture", clip_on=False, zorder=6)
    handles.append(h)
    markers = "sD^vP"
    for k, r in enumerate(x for x in c.results if x.design is not None):
        (h,) = ax.plot(vi.to_file_units(r.design[i]), vj.to_file_units(r.design[j]), marker=markers[k % len(markers)],
                       ms=7, mfc="none", mec=solver_color(c, r), mew=1.6, ls="none", label=f"{r.solver}", clip_on=False,
                       zorder=8)
        handles.append(h)
    others = [v.name for m, v in enumerate(p.design) if m not in pair]
    held = f", {', '.join(others)} held at the optimum" if others else ""
    ax.set_xlabel(f"{vi.name} [{vi.unit}]")
    ax.set_ylabel(f"{vj.name} [{vj.unit}]")
    ax.set_title(f"{p.name}: objective over ({vi.name}, {vj.name}){held}\n(solver answers projected onto this plane)",
                 fontsize=9)
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, framealpha=0.9)
    return fig
