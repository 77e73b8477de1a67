"""Re-solving in real time (issue 12 item 4): the Resolver's warm steps against cold solves.

The box of problems/case1-box.yaml moves along a 200-step path (a few mm per step, 20 cm of
travel in all); at each step the warm Resolver (one IPOPT start from the last answer and its
multipliers) and a cold multi-start (solvers/ipopt.yaml through run_profile) solve the same
problem. Reports the median and 95th percentile of the warm step time, the worst objective
gap of the warm answer to the cold one (relative), and the same with CasADi's JIT of the NLP.
Run: ``python benchmarks/bench_resolve.py [--steps 200] [--out reports/bench/resolve.md]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

import posture_opt as po
from posture_opt.solving.resolve import Resolver

ROOT = Path(__file__).resolve().parents[1]


def path(k: int, n: int) -> dict:
    s = k / max(n - 1, 1)
    return {"box_distance_m": 0.47 + 0.08 * s + 0.01 * np.sin(6.28 * 3 * s),
            "box_height_m": 0.66 + 0.10 * s + 0.01 * np.cos(6.28 * 2 * s)}


def run(steps: int, jit: bool, problem, prof, cold_F):
    R = Resolver(problem, prof, seed=0, jit=jit)
    t0 = time.perf_counter()
    R.resolve(**path(0, steps))  # the first step is the cold one, plus compiling
    first = time.perf_counter() - t0
    times, gaps = [], []
    for k in range(1, steps):
        t = time.perf_counter()
        r = R.resolve(**path(k, steps))
        times.append(time.perf_counter() - t)
        if cold_F[k] is not None and r.objective_value is not None:
            gaps.append((cold_F[k] - r.objective_value) / max(abs(cold_F[k]), 1e-12))  # maximized: > 0 is worse
    return {"first_s": first, "median_ms": 1e3 * np.median(times), "p95_ms": 1e3 * np.percentile(times, 95),
            "max_ms": 1e3 * max(times), "worst_gap": max(gaps), "fallbacks": R.fallbacks, "steps": steps}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "resolve.md"))
    args = ap.parse_args()
    problem = po.load_problem(ROOT / "problems" / "case1-box.yaml")
    prof = po.load_profile("ipopt")
    t0 = time.perf_counter()
    cold = [po.solve(problem.with_params(**path(k, args.steps)), prof, seed=0) for k in range(args.steps)]
    cold_time = (time.perf_counter() - t0) / args.steps
    cold_F = [r.objective_value if r.found else None for r in cold]
    load = os.getloadavg()
    rows = {"interpreted": run(args.steps, False, problem, prof, cold_F),
            "JIT": run(args.steps, True, problem, prof, cold_F)}
    lines = ["# Re-solve benchmark (issue 12: warm-started IPOPT as the box moves)", "",
             f"`python benchmarks/bench_resolve.py --steps {args.steps}` on "
             f"{platform.processor() or platform.machine()}, "
             f"{os.cpu_count()} cores, load average {load[0]:.2f} at the start.", "",
             f"problems/case1-box.yaml (paper case 1 with the palms' box as parameters); the box moves along "
             f"{args.steps} steps (distance 0.47 -> 0.55 m, height 0.66 -> 0.76 m, with wiggles of 1 cm). Cold: "
             f"solvers/ipopt.yaml's multi-start at each step, {1e3 * cold_time:.1f} ms per step on average; "
             f"{sum(f is not None for f in cold_F)} of {args.steps} steps feasible.", "",
             "| NLP | first step [s] | median step [ms] | 95th percentile [ms] | slowest [ms] | worst gap to cold [%] "
             "| fallbacks to cold |", "|---|---:|---:|---:|---:|---:|---:|"]
    for name, r in rows.items():
        lines.append(f"| {name} | {r['first_s']:.2f} | {r['median_ms']:.2f} | {r['p95_ms']:.2f} | {r['max_ms']:.1f} | "
                     f"{100 * r['worst_gap']:.2g} | {r['fallbacks']} |")
    lines += ["", "Gap: (F_cold - F_warm) / |F_cold| at each step (maximized: positive means the warm answer is "
              "worse). A warm step that IPOPT does not finish falls back to the cold multi-start (counted), so "
              "the slowest steps are those."]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
