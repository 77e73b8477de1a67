"""Speed benchmark of issue 13 (items 3, 5, 6, 7): the code of one commit against today's, side by
side in ONE process on the same model code. Not a test: prints, and writes reports/bench/speed.md
(with --json PATH, every number as JSON too).

1. The grid (solvers/grid.yaml: 40^3 cells + polish) on the three paper cases, and grid-coarse on
   push-max: grid.solve with today's polish against the same solve with the reference polish
   (``_polish_reference`` below, the polish of BASE_REV kept verbatim: one evaluate_batch call
   per iteration and per bisection step, revisited points evaluated again); design bytes and
   objective compared; wall time best of --repeat, alternating.
2. The paper GA (sga-paper, DEAP, binary): today's ga.py against BASE_REV's ga.py / ga_ops.py
   (loaded from git into this process): the same design bytes at seeds 0-2, time per run.
3. The tuned GA (ga-tuned, coding real: numpy-vectorized operators today, DEAP's at BASE_REV):
   the gap at seeds 0..--seeds-1 and time per run, before and after, and the gaps over
   --seeds-wide seeds.
4. CMA-ES (solvers/cmaes.yaml) at seeds 0-4: final gap, evaluations to a 0.1 % gap, time.

Gap = (F* - F) / (F* - F_initial) (backends/base.py), F* the grid's certificate of this run.
The machine is shared: its load (os.getloadavg) is recorded before and after.

Usage: python benchmarks/bench_speed.py [--repeat 3] [--seeds 10] [--seeds-wide 40] [--out reports/bench]
[--json PATH]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASE_REV = "f04c170"  # the code before issue 13's items 3 and 6
CASES = ("paper-case1", "paper-case2", "paper-case3")


# ---- the reference polish (grid.py at BASE_REV), verbatim but for names ------------------------
def _grid():
    from posture_opt.backends import grid

    return grid


def _polish_reference(problem, centers: np.ndarray, g_centers: np.ndarray, h0: np.ndarray, opts, sign: float):
    """grid._polish as of f04c170 (one evaluate_batch call per iteration and per bisection step,
    every point evaluated again when revisited), kept verbatim as the reference of the speed-up
    and of the bit identity (tests/test_backend_grid.py).

    Returns the final centers, their g, the final step per branch (n_branch, n_design), the
    iterations run, and the evaluations spent.
    """
    lo, hi = problem.lower, problem.upper
    n, m = problem.n_design, opts.points
    c, gc = centers.copy(), g_centers.copy()
    H = np.tile(h0, (len(c), 1))
    offsets = np.stack(np.meshgrid(*[np.linspace(-1, 1, m)] * n, indexing="ij"), axis=-1).reshape(-1, n)
    evals = iters = 0
    for _ in range(opts.iterations):
        active = np.flatnonzero(np.max(H / (hi - lo), axis=1) >= opts.min_step_share)
        if active.size == 0:
            break
        iters += 1
        A = active.size
        D = np.clip(c[active, None, :] + offsets[None, :, :] * H[active, None, :], lo, hi)
        r = _grid()._evaluate(problem, D.reshape(-1, n), opts.chunk_size)
        evals += D.shape[0] * D.shape[1]
        feas = r["feasible"].reshape(A, -1)
        g = np.where(feas, sign * r["F"].reshape(A, -1), -np.inf)
        j = np.argmax(g, axis=1)
        g_new, d_new = g[np.arange(A), j], D[np.arange(A), j]
        edge = np.any(np.abs(offsets[j]) == 1, axis=1)
        if opts.boundary_lines > 0:
            owner, Y, gy, n_b = _boundary_points_reference(problem, D, feas, g, opts, sign)
            evals += n_b
            for q in np.flatnonzero(np.isfinite(gy)):
                a = owner[q]
                if gy[q] > g_new[a]:
                    g_new[a], d_new[a], edge[a] = gy[q], Y[q], True  # moved along the boundary: keep the step
        better = g_new > gc[active]
        moved = active[better]
        c[moved] = d_new[better]
        gc[moved] = g_new[better]
        H[active[better & edge]] *= opts.grow  # progress at the window's edge: keep going, farther
        H[active[~(better & edge)]] *= opts.shrink  # no progress, or the best is inside: zoom in
    return c, gc, H, iters, evals


def _boundary_points_reference(problem, D, feas, g, opts, sign: float):
    """Bisect the feasibility boundary inside each branch's local grid.

    D (A, m^n, n) local grids, feas / g (A, m^n). Per branch: the axis along which neighbouring
    local points switch feasibility most often; on each of its grid lines the switching pair
    next to the line's best feasible point; the ``boundary_lines`` pairs with the best feasible
    end are bisected ``bisection_steps`` times, all branches in one batch per step.
    Returns owner branch, feasible ends (P, n), their g (-inf if none) and evaluations spent.
    """
    A, _, n = D.shape
    m = opts.points
    owner, Yf, Yi = [], [], []
    for a in range(A):
        fz, ga, Da = feas[a].reshape((m,) * n), g[a].reshape((m,) * n), D[a].reshape((m,) * n + (n,))
        switches = [np.count_nonzero(np.diff(fz.astype(np.int8), axis=k)) for k in range(n)]
        k = int(np.argmax(switches))
        if switches[k] == 0:
            continue
        fk = np.moveaxis(fz, k, -1).reshape(-1, m)
        gk = np.moveaxis(ga, k, -1).reshape(-1, m)
        Dk = np.moveaxis(Da, k, -2).reshape(-1, m, n)
        pairs = []
        for line in range(fk.shape[0]):
            cut = np.flatnonzero(fk[line][:-1] != fk[line][1:])
            if cut.size:
                ends = [(s, s + 1) if fk[line][s] else (s + 1, s) for s in cut]
                f_end, i_end = max(ends, key=lambda e: gk[line][e[0]])
                pairs.append((gk[line][f_end], Dk[line][f_end], Dk[line][i_end]))
        pairs.sort(key=lambda t: -t[0])
        for _, yf, yi in pairs[:opts.boundary_lines]:
            owner.append(a), Yf.append(yf), Yi.append(yi)
    if not owner:
        return np.zeros(0, int), np.zeros((0, n)), np.zeros(0), 0
    Yf, Yi = np.array(Yf), np.array(Yi)
    for _ in range(opts.bisection_steps):
        M = 0.5 * (Yf + Yi)
        ok = _grid()._evaluate(problem, M, opts.chunk_size)["feasible"]
        Yf[ok], Yi[~ok] = M[ok], M[~ok]
    r = _grid()._evaluate(problem, Yf, opts.chunk_size)
    gy = np.where(r["feasible"], sign * r["F"], -np.inf)
    return np.array(owner), Yf, gy, len(Yf) * (opts.bisection_steps + 1)


# ---- BASE_REV's GA, loaded from git as modules beside today's ----------------------------------
def reference_ga(rev: str = BASE_REV):
    """BASE_REV's posture_opt/backends/ga.py (with its ga_ops.py) as a module of this process."""
    import posture_opt.backends  # noqa: F401  (the package the modules load into)

    def load(name, text):
        spec = importlib.util.spec_from_loader(f"posture_opt.backends.{name}", loader=None)
        mod = importlib.util.module_from_spec(spec)
        mod.__package__ = "posture_opt.backends"
        sys.modules[spec.name] = mod
        exec(compile(text, f"{rev}:{name}", "exec"), mod.__dict__)
        return mod

    show = lambda path: subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{path}"], check=True,  # noqa: E731
                                       capture_output=True, text=True).stdout
    load("_reference_ga_ops", show("posture_opt/backends/ga_ops.py"))
    text = show("posture_opt/backends/ga.py").replace("from . import ga_ops as ops",
                                                       "from . import _reference_ga_ops as ops")
    text = text.replace("from ..config.validate import", "from ..config.validation import")  # since moved
    return load("_reference_ga", text)


# ---- measurements ----------------------------------------------------------------------------------
def _load(case: str, solver: str):
    from posture_opt.backends.registry import load_profile
    from posture_opt.problem.build import load_problem

    return load_problem(ROOT / "problems" / f"{case}.yaml"), load_profile(ROOT / "solvers" / f"{solver}.yaml")


class _CallCounter:
    """Counts evaluate_batch calls and points of one problem class while active."""

    def __init__(self, cls):
        self.cls, self.calls, self.points = cls, 0, 0

    def __enter__(self):
        self.original = self.cls.evaluate_batch
        counter = self

        def counted(problem, D):
            counter.calls += 1
            counter.points += len(D)
            return counter.original(problem, D)

        self.cls.evaluate_batch = counted
        return self

    def __exit__(self, *exc):
        self.cls.evaluate_batch = self.original


def bench_grid(repeat: int) -> list[dict]:
    """grid.solve with today's polish and with the reference polish, alternating, best of ``repeat``."""
    grid = _grid()
    today = grid._polish
    rows = []
    for case, solver in [(c, "grid") for c in CASES] + [("push-max", "grid-coarse")]:
        p, prof = _load(case, solver)
        grid.solve(p, prof, 0)  # warm-up: the mapped Functions of the coarse grid's chunks are built once
        best, out, polish_s = {"old": np.inf, "new": np.inf}, {}, {"old": np.inf, "new": np.inf}
        for rep in range(repeat):
            for variant in (("old", "new") if rep % 2 == 0 else ("new", "old")):
                polish = _polish_reference if variant == "old" else today
                spent = []

                def timed_polish(*a, _polish=polish, _spent=spent):
                    t0 = time.perf_counter()
                    r = _polish(*a)
                    _spent.append(time.perf_counter() - t0)
                    return r

                grid._polish = timed_polish
                try:
                    with _CallCounter(type(p)) as calls:
                        t0 = time.perf_counter()
                        r = grid.solve(p, prof, 0)
                        t = time.perf_counter() - t0
                finally:
                    grid._polish = today
                best[variant] = min(best[variant], t)
                polish_s[variant] = min(polish_s[variant], spent[0])
                out[variant] = (r, calls.calls, calls.points)
        (ro, co, po), (rn, cn, pn) = out["old"], out["new"]
        same = ro.design.tobytes() == rn.design.tobytes() and ro.objective_value == rn.objective_value
        rows.append({"case": case, "profile": solver, "old_s": best["old"], "new_s": best["new"],
                     "speedup": best["old"] / best["new"], "polish_old_s": polish_s["old"],
                     "polish_new_s": polish_s["new"], "polish_speedup": polish_s["old"] / polish_s["new"],
                     "calls_old": co, "calls_new": cn, "points_old": po, "points_new": pn,
                     "identical": bool(same), "objective": rn.objective_value, "design_hex": rn.design.tobytes().hex()})
        print(f"grid {case}: {best['old']:.2f} s -> {best['new']:.2f} s ({best['old'] / best['new']:.2f}x; polish "
              f"{polish_s['old']:.2f} -> {polish_s['new']:.2f} s), calls {co} -> {cn}, points {po} -> {pn}, "
              f"bit-identical {same}", flush=True)
    return rows


def _gap_and_evals(problem, r, F_star: float, F0: float, share: float = 1e-3):
    """(final gap, cumulative evaluations at which the best-so-far first came within ``share``)."""
    from posture_opt.backends.base import gap

    g = gap(problem, r.objective_value, F_star, F0) if r.found else float("inf")
    total, best, at = 0, None, None
    sign = 1.0 if problem.objective.sense == "maximize" else -1.0
    for row in r.history:
        total += row["evals"]
        b = row["best_objective"]
        if b == b and (best is None or sign * b > sign * best):
            best = b
        if best is not None and gap(problem, best, F_star, F0) <= share:
            at = total
            break
    return g, at


def bench_ga(F_star: dict, repeat: int, seeds: int, seeds_wide: int) -> dict:
    """Paper GA old/new (bit identity, time) and tuned GA old/new (gaps, time; and gaps over
    ``seeds_wide`` seeds, to tell a change of the algorithm from the luck of a few seeds)."""
    from posture_opt.backends import ga

    ref = reference_ga()
    out = {"paper": [], "tuned": []}
    for case in CASES:
        p, paper = _load(case, "sga-paper")
        _, tuned = _load(case, "ga-tuned")
        F0 = float(p.evaluate(p.initial_design)["objective"][0])
        t = {"old": [], "new": []}
        same = True
        for seed in (0, 1, 2):
            best = {"old": np.inf, "new": np.inf}
            for rep in range(repeat):
                for variant in (("old", "new") if rep % 2 == 0 else ("new", "old")):
                    mod = ref if variant == "old" else ga
                    t0 = time.perf_counter()
                    r = mod.solve(p, paper, seed)
                    best[variant] = min(best[variant], time.perf_counter() - t0)
                    if variant == "old":
                        r_old = r
                    else:
                        r_new = r
            same &= r_old.design.tobytes() == r_new.design.tobytes() and r_old.history == r_new.history
            for v in t:
                t[v].append(best[v])
        row = {"case": case, "old_s": statistics.mean(t["old"]), "new_s": statistics.mean(t["new"]),
               "identical_seeds_0_2": bool(same)}
        row["speedup"] = row["old_s"] / row["new_s"]
        out["paper"].append(row)
        print(f"paper GA {case}: {row['old_s']:.3f} -> {row['new_s']:.3f} s/run ({row['speedup']:.2f}x), "
              f"bit-identical at seeds 0-2: {same}", flush=True)
        g = {"old": [], "new": []}
        ev = {"old": [], "new": []}
        tt = {"old": 0.0, "new": 0.0}
        for seed in range(seeds):
            for variant in (("old", "new") if seed % 2 == 0 else ("new", "old")):
                mod = ref if variant == "old" else ga
                t0 = time.perf_counter()
                r = mod.solve(p, tuned, seed)
                tt[variant] += time.perf_counter() - t0
                gg, at = _gap_and_evals(p, r, F_star[case], F0)
                g[variant].append(gg)
                ev[variant].append(at)
        row = {"case": case, "seeds": seeds, "old_s": tt["old"] / seeds, "new_s": tt["new"] / seeds,
               "gaps_old": g["old"], "gaps_new": g["new"], "evals_to_0.1%_old": ev["old"],
               "evals_to_0.1%_new": ev["new"]}
        row["speedup"] = row["old_s"] / row["new_s"]
        for variant in ("old", "new"):
            mod = ref if variant == "old" else ga
            more = [_gap_and_evals(p, mod.solve(p, tuned, seed), F_star[case], F0)[0]
                    for seed in range(seeds, seeds_wide)]
            row[f"gaps_wide_{variant}"] = g[variant] + more
        out["tuned"].append(row)
        print(f"tuned GA {case}: {row['old_s']:.3f} -> {row['new_s']:.3f} s/run; median gap "
              f"{100 * statistics.median(g['old']):.4f} -> {100 * statistics.median(g['new']):.4f} %, worst "
              f"{100 * max(g['old']):.4f} -> {100 * max(g['new']):.4f} %", flush=True)
    return out


def bench_cmaes(F_star: dict) -> list[dict]:
    from posture_opt.solving.runner import run_profile

    rows = []
    for case in CASES:
        p, prof = _load(case, "cmaes")
        F0 = float(p.evaluate(p.initial_design)["objective"][0])
        for seed in range(5):
            t0 = time.perf_counter()
            r = run_profile(p, prof, seed)
            t = time.perf_counter() - t0
            g, at = _gap_and_evals(p, r, F_star[case], F0)
            rows.append({"case": case, "seed": seed, "gap": g, "evals_to_0.1%": at, "evaluations": r.evaluations,
                         "runs": r.extra.get("runs"), "time_s": t, "status": r.status})
        mine = [x for x in rows if x["case"] == case]
        print(f"cmaes {case}: gaps " + ", ".join(f"{100 * x['gap']:.4f}%" for x in mine) + "; evals to 0.1 %: "
              + ", ".join(str(x["evals_to_0.1%"]) for x in mine), flush=True)
    return rows


# ---- report ---------------------------------------------------------------------------------------
def _pct(x) -> str:
    return "inf" if x == float("inf") else f"{100 * x:.4f}"


def markdown(rep: dict) -> str:
    L = ["# Speed benchmark (issue 13: grid polish, CMA-ES, vectorized tuned GA)", "",
         f"Written by `python benchmarks/bench_speed.py --repeat {rep['repeat']} --seeds {rep['seeds']} --seeds-wide "
         f"{rep['seeds_wide']}`. Machine: "
         f"{rep['machine']['cpus']} cores, Python {rep['machine']['python']}, shared with other runs: load average "
         f"{rep['load_before'][0]:.2f} / {rep['load_before'][1]:.2f} / {rep['load_before'][2]:.2f} (1 / 5 / 15 min) "
         f"before, {rep['load_after'][0]:.2f} / {rep['load_after'][1]:.2f} / {rep['load_after'][2]:.2f} after; "
         f"{rep['wall_s']:.0f} s in all. \"old\" is {BASE_REV}'s code, run in the same process on the same model "
         "code as today's; wall times are the best of the repeats, old and new alternating.", "",
         "## 1. Grid: 40^3 cells + polish (solvers/grid.yaml), grid-coarse on push-max", "",
         "The whole `grid.solve`, today's polish against the reference polish (one evaluate_batch call per "
         "iteration and per bisection step, every revisited point evaluated again). Bit-identical: design bytes "
         "and objective equal.", "",
         "| case | profile | old [s] | new [s] | speed-up | polish old [s] | polish new [s] | polish speed-up "
         "| evaluate_batch calls old -> new | points old -> new | bit-identical |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rep["grid"]:
        L.append(f"| {r['case']} | {r['profile']} | {r['old_s']:.2f} | {r['new_s']:.2f} | {r['speedup']:.2f}x | "
                 f"{r['polish_old_s']:.2f} | {r['polish_new_s']:.2f} | {r['polish_speedup']:.2f}x | "
                 f"{r['calls_old']:,} -> {r['calls_new']:,} | {r['points_old']:,} -> {r['points_new']:,} | "
                 f"{'yes' if r['identical'] else 'NO'} |")
    L += ["", "## 2. Paper GA (sga-paper: DEAP, binary, 30,100 evaluations)", "",
          "Time per run: the best of the repeats per seed, averaged over seeds 0-2. Bit-identical: the same "
          "design bytes and logbook at seeds 0-2.", "",
          "| case | old [s/run] | new [s/run] | speed-up | bit-identical, seeds 0-2 |", "|---|---|---|---|---|"]
    for r in rep["ga"]["paper"]:
        L.append(f"| {r['case']} | {r['old_s']:.3f} | {r['new_s']:.3f} | {r['speedup']:.2f}x | "
                 f"{'yes' if r['identical_seeds_0_2'] else 'NO'} |")
    L += ["", f"## 3. Tuned GA (ga-tuned: real coding, 9,060 evaluations), seeds 0-{rep['seeds'] - 1}", "",
          "Old: DEAP's operators on the global random; new: the same operators vectorized in numpy, a numpy "
          "Generator (the answers change: other draws). Gap = (F* - F) / (F* - F_initial) in % of the possible "
          "improvement, F* the grid's certificate above. Time: mean per run.", "",
          "| case | old [s/run] | new [s/run] | speed-up | median gap old -> new [%] | mean gap old -> new [%] "
          "| worst gap old -> new [%] | seeds within 0.1 % old -> new |", "|---|---|---|---|---|---|---|---|"]
    for r in rep["ga"]["tuned"]:
        go, gn = r["gaps_old"], r["gaps_new"]
        L.append(f"| {r['case']} | {r['old_s']:.3f} | {r['new_s']:.3f} | {r['speedup']:.2f}x | "
                 f"{_pct(statistics.median(go))} -> {_pct(statistics.median(gn))} | "
                 f"{_pct(statistics.mean(go))} -> {_pct(statistics.mean(gn))} | {_pct(max(go))} -> {_pct(max(gn))} | "
                 f"{sum(g <= 1e-3 for g in go)} -> {sum(g <= 1e-3 for g in gn)} of {len(gn)} |")
    W = rep["seeds_wide"]
    L += ["", f"The same over seeds 0-{W - 1} (the first {rep['seeds']} included): whether a change is the "
          "algorithm's or the luck of ten seeds.", "",
          "| case | median gap old -> new [%] | mean gap old -> new [%] | worst gap old -> new [%] "
          "| seeds within 0.1 % old -> new |", "|---|---|---|---|---|"]
    for r in rep["ga"]["tuned"]:
        go, gn = r["gaps_wide_old"], r["gaps_wide_new"]
        L.append(f"| {r['case']} | {_pct(statistics.median(go))} -> {_pct(statistics.median(gn))} | "
                 f"{_pct(statistics.mean(go))} -> {_pct(statistics.mean(gn))} | {_pct(max(go))} -> {_pct(max(gn))} | "
                 f"{sum(g <= 1e-3 for g in go)} -> {sum(g <= 1e-3 for g in gn)} of {len(gn)} |")
    L += ["", "## 4. CMA-ES (solvers/cmaes.yaml: IPOP, 4,000 evaluations), seeds 0-4", "",
          "Evaluations to 0.1 %: the cumulative evaluations at the first generation whose best-so-far is within "
          "0.1 % of the possible improvement (— if never). The tuned GA's, for comparison: "
          + "; ".join(f"{r['case']} median "
                      + (str(int(statistics.median([e for e in r['evals_to_0.1%_new'] if e is not None])))
                         if any(e is not None for e in r['evals_to_0.1%_new']) else "—")
                      + f" ({sum(e is not None for e in r['evals_to_0.1%_new'])} of {r['seeds']} seeds)"
                      for r in rep["ga"]["tuned"]) + ".", "",
          "| case | seed | final gap [%] | evaluations to 0.1 % | evaluations | runs | time [s] |",
          "|---|---|---|---|---|---|---|"]
    for r in rep["cmaes"]:
        at = "—" if r["evals_to_0.1%"] is None else f"{r['evals_to_0.1%']:,}"
        L.append(f"| {r['case']} | {r['seed']} | {_pct(r['gap'])} | {at} | {r['evaluations']:,} | {r['runs']} | "
                 f"{r['time_s']:.2f} |")
    n_ok = sum(r["gap"] <= 1e-3 for r in rep["cmaes"])
    L += ["", f"{n_ok} of {len(rep['cmaes'])} CMA-ES runs end within 0.1 %.", ""]
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--seeds-wide", type=int, default=40, help="tuned GA gaps over more seeds as well")
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench"))
    ap.add_argument("--json", default=None, metavar="PATH", help="also write every number as JSON")
    args = ap.parse_args()
    t0 = time.perf_counter()
    rep = {"repeat": args.repeat, "seeds": args.seeds, "seeds_wide": max(args.seeds_wide, args.seeds),
           "base_rev": BASE_REV, "load_before": os.getloadavg(),
           "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                       "processor": platform.processor() or platform.machine()}}
    rep["grid"] = bench_grid(args.repeat)
    F_star = {r["case"]: r["objective"] for r in rep["grid"] if r["case"] in CASES}
    rep["F_star"] = F_star
    rep["ga"] = bench_ga(F_star, args.repeat, args.seeds, rep["seeds_wide"])
    rep["cmaes"] = bench_cmaes(F_star)
    rep["load_after"] = os.getloadavg()
    rep["wall_s"] = time.perf_counter() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = markdown(rep)
    (out / "speed.md").write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(rep, indent=1, default=float) + "\n")
    print(text)


if __name__ == "__main__":
    main()
