"""Sweep wall time (issue 12): a 2 x 10 sweep on the Dask local cluster against one process.

The same 20 points of problems/push-box.yaml (box_distance_m x box_height_m), solved (a) in one
process, one after another (load, compile, then with_params + solve per point), and (b) by
``posture_opt.study.sweep_run.run_sweep`` on a LocalCluster of one worker process per core (cluster start,
each worker's load and compile included). Interleaved, best of ``--repeat``; the answers of (b)
are checked against (a). Run: ``python benchmarks/bench_sweep.py [--profile grid-coarse] [--repeat 2]``;
output in reports/bench/sweep.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import posture_opt as po
from posture_opt.study.sweep_run import grid_points, parse_param, run_sweep

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "push-box.yaml"
PARAMS = ["box_distance_m=0.45:0.55:2", "box_height_m=0.60:0.80:10"]


def one_process(profile: str, seed: int) -> tuple[float, list]:
    t0 = time.perf_counter()
    p = po.load_problem(PROBLEM)
    prof = po.load_profile(profile)
    points = grid_points([parse_param(t) for t in PARAMS])
    F = [po.solve(p.with_params(**v), prof, seed).objective_value for v in points]
    return time.perf_counter() - t0, F


def on_dask(profile: str, seed: int) -> tuple[float, list]:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        done = run_sweep(PROBLEM, profile, [parse_param(t) for t in PARAMS], Path(tmp) / "s", seed=seed)
        wall = time.perf_counter() - t0
    return wall, [done[k]["objective"] for k in sorted(done)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--profile", default="grid-coarse")  # seconds per point: the sweep's overheads amortize
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "sweep.md"))
    args = ap.parse_args()
    load0 = os.getloadavg()[0]
    serial, dask = [], []
    for _ in range(args.repeat):
        t, F1 = one_process(args.profile, 0)
        serial.append(t)
        t, F2 = on_dask(args.profile, 0)
        dask.append(t)
    worst = max(abs(a - b) for a, b in zip(F1, F2) if a is not None and b is not None)
    same = all((a is None) == (b is None) for a, b in zip(F1, F2))
    ratio = min(dask) / min(serial)
    lines = ["# Sweep benchmark (issue 12: Dask local cluster against one process)", "",
             f"`python benchmarks/bench_sweep.py --profile {args.profile} --repeat {args.repeat}` on "
             f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, load average {load0:.2f} at the "
             "start (the machine is shared).", "",
             f"20 points of problems/push-box.yaml ({', '.join(PARAMS)}), profile `{args.profile}`, seed 0.", "",
             "| run | wall times [s] | best [s] |", "|---|---|---:|",
             f"| one process (load, compile, 20 solves) | {', '.join(f'{t:.1f}' for t in serial)} "
             f"| {min(serial):.1f} |",
             f"| Dask LocalCluster, {os.cpu_count()} workers (start, load, compile, 20 solves) | "
             f"{', '.join(f'{t:.1f}' for t in dask)} | {min(dask):.1f} |", "",
             f"Ratio (best Dask / best one process): **{ratio:.2f}**. Same feasibility at every point: {same}; largest "
             f"difference of the objective between the two: {worst:.2g} N (the same solves, seed 0)."]
    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
