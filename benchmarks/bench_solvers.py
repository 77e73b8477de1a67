"""Speed and quality benchmark of the solvers (issue 3). Not a test: prints, and writes
reports/bench/solvers.md and solvers.json.

Measures, on this machine:
1. batch evaluation throughput (one mapped CasADi call for N poses) against calling the model
   one pose at a time, in poses per second;
2. the paper's GA (sga-paper: 100 x 300 = 30,000 evaluations) wall time per case;
3. IPOPT's time per start;
4. the grid's time for 10^6 cells (100^3) through the batch path;
5. both GA profiles' gaps over 10 seeds against the certified optimum (grid, confirmed by IPOPT),
   gap = (F* - F) / (F* - F_initial).

Usage: python benchmarks/bench_solvers.py [--seeds 10] [--out reports/bench]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = ("paper-case1", "paper-case2", "paper-case3")


def timed(fn, repeat=3):
    best = float("inf")
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench_throughput(problem, n=30000):
    rng = np.random.default_rng(0)
    D = rng.uniform(problem.lower, problem.upper, size=(n, problem.n_design))
    problem.evaluate_batch(D)  # build the mapped Function once
    t_batch, _ = timed(lambda: problem.evaluate_batch(D))
    n_single = 2000
    t_single, _ = timed(lambda: [problem.evaluate(d) for d in D[:n_single]], repeat=1)
    return {"batch_poses_per_s": n / t_batch, "single_poses_per_s": n_single / t_single,
            "speedup": (n / t_batch) / (n_single / t_single), "batch_size": n}


def main():
    from posture_opt.backends.base import gap
    from posture_opt.backends.registry import load_profile
    from posture_opt.problem.build import load_problem
    from posture_opt.solving.runner import run_profile

    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench"))
    args = ap.parse_args()

    prof = {n: load_profile(ROOT / "solvers" / f"{n}.yaml") for n in ("sga-paper", "ga-tuned", "ipopt", "grid")}
    import dataclasses

    grid_1e6 = dataclasses.replace(prof["grid"], options=prof["grid"].options.model_copy(
        update={"resolution": 100}))
    report = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                          "processor": platform.processor() or platform.machine()},
              "cases": {}}
    lines = ["# Solver benchmark", "",
             f"Machine: {os.cpu_count()} cores, Python {platform.python_version()}. "
             "Wall times are the best of 3 runs where repeated; the machine is shared, so expect noise.", ""]

    p1 = load_problem(ROOT / "problems" / "paper-case1.yaml")
    thr = bench_throughput(p1)
    report["throughput"] = thr
    lines += ["## Batch evaluation (case 1)", "",
              "| path | poses per second |", "|---|---|",
              f"| one mapped call for {thr['batch_size']} poses | {thr['batch_poses_per_s']:,.0f} |",
              f"| one call per pose | {thr['single_poses_per_s']:,.0f} |",
              f"| speed-up | {thr['speedup']:.1f}x |", ""]
    print(f"throughput: batch {thr['batch_poses_per_s']:.0f}/s, single {thr['single_poses_per_s']:.0f}/s, "
          f"speed-up {thr['speedup']:.1f}x", flush=True)

    lines += ["## Per case", "",
              "| case | F_initial | F* (grid) | F (IPOPT) | IPOPT s/start | grid 10^6 cells [s] "
              "| paper GA 30k evals [s] |",
              "|---|---|---|---|---|---|---|"]
    gap_rows = []
    for case in CASES:
        problem = load_problem(ROOT / "problems" / f"{case}.yaml")
        F0 = float(problem.evaluate(problem.initial_design)["objective"][0])
        t_grid, r_grid = timed(lambda: run_profile(problem, grid_1e6, 0), repeat=1)
        r_ip = run_profile(problem, prof["ipopt"], 0)
        starts = r_ip.extra.get("starts", [])
        t_start = (statistics.mean(s.get("time_s", s.get("wall_time_s", 0.0)) for s in starts) if starts
                   else float("nan"))
        t_ga, r_ga = timed(lambda: run_profile(problem, prof["sga-paper"], 0), repeat=3)
        sign = 1.0 if problem.objective.sense == "maximize" else -1.0
        best = max([r for r in (r_grid, r_ip) if r.found], key=lambda r: sign * r.objective_value)
        Fstar = best.objective_value
        gaps = {}
        for name in ("sga-paper", "ga-tuned"):
            vals = []
            for seed in range(args.seeds):
                r = run_profile(problem, prof[name], seed)
                vals.append(gap(problem, r.objective_value, Fstar, F0) if r.found else float("inf"))
            gaps[name] = vals
        report["cases"][case] = {"F_initial": F0, "F_star": Fstar, "F_star_from": best.solver,
                                 "F_grid_1e6": r_grid.objective_value, "F_ipopt": r_ip.objective_value,
                                 "grid_1e6_s": t_grid, "grid_cells": r_grid.evaluations,
                                 "ipopt_s_per_start": t_start, "ipopt_starts": len(starts),
                                 "sga_paper_s": t_ga, "sga_paper_evaluations": r_ga.evaluations,
                                 "gaps": gaps}
        lines.append(f"| {case} | {F0:.6g} | {Fstar:.6g} | {r_ip.objective_value:.6g} | {t_start:.3f} | "
                     f"{t_grid:.2f} ({r_grid.evaluations:,} evals) | {t_ga:.2f} ({r_ga.evaluations:,} evals) |")
        for name, vals in gaps.items():
            gap_rows.append(f"| {case} | {name} | {100 * statistics.median(vals):.3f} | {100 * min(vals):.3f} | "
                            f"{100 * max(vals):.3f} | {sum(v < 0.01 for v in vals)}/{len(vals)} |")
        print(f"{case}: F0 {F0:.6g} F* {Fstar:.6g} grid {t_grid:.2f}s ipopt {t_start:.3f}s/start "
              f"sga {t_ga:.2f}s gaps "
              + ", ".join(f"{k} median {100 * statistics.median(v):.3f}%" for k, v in gaps.items()),
              flush=True)
    lines += ["", f"## GA gaps over {args.seeds} seeds", "",
              "Gap = (F* - F) / (F* - F_initial), in % of the possible improvement missed.", "",
              "| case | profile | median gap [%] | best [%] | worst [%] | seeds below 1 % |",
              "|---|---|---|---|---|---|"]
    lines += gap_rows
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "solvers.md").write_text("\n".join(lines) + "\n")
    (out / "solvers.json").write_text(json.dumps(report, indent=2) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
