"""The report of a sweep: the answer as maps over the swept parameters (renders only).

For a sweep over parameters (a, b, ...) with finished points {k: row} (posture_opt/sweep.py),
the map draws the objective F(a, b) over the first two parameters (the others at each of their
values in turn would need more panels: a sweep over more than two draws the first two at the
first value of the rest, said in the caption), the infeasible points hatched and marked x, the
failed ones marked !. report.md says the best point first, then the table of every point.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..plotting.save import save_figure


def _fmt(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}"


def _grid(params, done: dict, metric: str | None = None):
    """F (or a metric) over the first two parameters (rows: the second, columns: the first), NaN
    where not feasible."""
    a = params[0]
    b = params[1] if len(params) > 1 else None
    rest = {p.name: p.values[0] for p in params[2:]}
    F = np.full((len(b.values) if b else 1, len(a.values)), np.nan)
    state = np.full(F.shape, "", dtype=object)
    for r in done.values():
        v = r["values"]
        if any(v[k] != x for k, x in rest.items()):
            continue
        i = a.values.index(v[a.name])
        j = b.values.index(v[b.name]) if b else 0
        state[j, i] = r["status"]
        value = r.get("objective") if metric is None else (r.get("metrics") or {}).get(metric)
        if r["status"] in ("optimal", "feasible") and value is not None:
            F[j, i] = value
    return F, state, rest


METRIC_PANELS = {"min_remaining_torque_Nm": "min remaining torque [Nm]"}


def draw_map(params, done: dict, objective_label: str) -> Figure:
    panels = [(None, objective_label)] + [(m, lab) for m, lab in METRIC_PANELS.items()
                                          if objective_label != lab and any((r.get("metrics") or {}).get(m) is not None
                                                                            for r in done.values())]
    fig = Figure(figsize=(6.4 * len(panels), 4.6), layout="constrained")
    for k, (metric, label) in enumerate(panels):
        _panel(fig.add_subplot(1, len(panels), k + 1), fig, params, done, metric, label)
    return fig


def _panel(ax, fig, params, done, metric, objective_label):
    F, state, rest = _grid(params, done, metric)
    a = params[0]
    b = params[1] if len(params) > 1 else None
    xs = np.array(a.values)
    ys = np.array(b.values) if b else np.array([0.0])
    if b is not None and len(xs) > 1 and len(ys) > 1:
        mesh = ax.pcolormesh(xs, ys, np.ma.masked_invalid(F), shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=objective_label)
        bad = np.argwhere((state != "") & ~np.isfinite(F))
        for j, i in bad:
            ax.plot(xs[i], ys[j], marker="!" if state[j, i] == "error" else "x", color="tab:red", ms=8,
                    ls="none")
        if bad.size:
            ax.plot([], [], marker="x", color="tab:red", ls="none", label="infeasible (no posture holds it)")
            ax.legend(loc="upper right", fontsize=8)
        ax.set_ylabel(b.name)
    else:
        ok = np.isfinite(F[0])
        ax.plot(xs[ok], F[0][ok], "o-", color="tab:blue")
        ax.plot(xs[~ok], np.full((~ok).sum(), np.nanmin(F) if ok.any() else 0.0), "x", color="tab:red",
                label="infeasible")
        ax.set_ylabel(objective_label)
    ax.set_xlabel(a.name)
    title = "Sweep: " + objective_label
    if rest:
        title += " (" + ", ".join(f"{k} = {v:g}" for k, v in rest.items()) + ")"
    ax.set_title(title, fontsize=10)


def write_sweep_report(out, params, done: dict, objective_label: str | None = None) -> list[Path]:
    """report.md and maps.png/.svg in ``out`` (beside results.csv); returns the files written."""
    out = Path(out)
    label = objective_label or "objective"
    files = save_figure(draw_map(params, done, label), out, "maps")
    feas = {k: r for k, r in done.items() if r["status"] in ("optimal", "feasible") and r.get("objective") is not None}
    names = [p.name for p in params]
    lines = [f"# Sweep over {', '.join(names)}", ""]
    if feas:
        k = max(feas, key=lambda i: feas[i]["objective"])
        lo = min(feas, key=lambda i: feas[i]["objective"])
        best, worst = feas[k], feas[lo]
        top = best["objective"]
        plateau = [i for i in feas if abs(feas[i]["objective"] - top) <= 1e-6 * max(1.0, abs(top))]
        at = ", ".join(f"{n} = {_fmt(best['values'][n])}" for n in names)
        where = (f"at {at}" if len(plateau) == 1 else
                 f"at {len(plateau)} points (a plateau), e.g. {at}; ranges there: "
                 + ", ".join(f"{n} {_fmt(min(feas[i]['values'][n] for i in plateau))} to "
                             f"{_fmt(max(feas[i]['values'][n] for i in plateau))}" for n in names))
        lines.append(f"**Largest {label}: {_fmt(top, 6)} {where}.** The smallest feasible is "
                     f"{_fmt(worst['objective'], 6)} (at "
                     + ", ".join(f"{n} = {_fmt(worst['values'][n])}" for n in names)
                     + f"). {len(feas)} of {len(done)} points are feasible"
                     f"{'' if len(feas) == len(done) else '; the others are marked on the map'}.")
    else:
        lines.append(f"No feasible point among {len(done)}.")
    lines += ["", "![maps](maps.png)", "", "| point | " + " | ".join(names) + " | status | objective | message |",
              "|" + "---|" * (len(names) + 4)]
    for k in sorted(done):
        r = done[k]
        lines.append(f"| {k} | " + " | ".join(_fmt(r["values"][n]) for n in names)
                     + f" | {r['status']} | {_fmt(r.get('objective'), 6)} | {str(r.get('message', ''))[:80]} |")
    (out / "report.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return files + [out / "report.md"]
