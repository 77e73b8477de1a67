"""The grid and the paper GA against the main of the issue's day (54b22fd), whole runs, one run.

Issue 13 asks: "the grid (40^3 + polish) at least 3x faster than today in the same run; the paper
GA at least 1.3x faster, bit-identical results at the same seed". This script times
``run_profile(problem, profile, seed 0)`` for solvers/grid.yaml and solvers/sga-paper.yaml on the
three paper cases in two interpreters: this tree, and a checkout of 54b22fd in its own virtualenv
(cvxpy < 1.10 as it pinned), alternating old and new, best of ``--repeat``; and compares the
answers' bits (the paper GA's design bytes must be equal; the grid's answer moved by the
constraint layer's tolerance, reported). Set-up of the old tree (nothing of it is committed):

    git worktree add /tmp/base54 54b22fd && python -m venv /tmp/venv54 && /tmp/venv54/bin/pip install -e /tmp/base54

Run: ``python benchmarks/bench_vs_main.py [--old-python /tmp/venv54/bin/python --old-root /tmp/base54]``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ("paper-case1", "paper-case2", "paper-case3")
PROFILES = ("grid", "sga-paper")

WORKER = r"""
import json, sys, time
root = sys.argv[1]
sys.path.insert(0, root)
from posture_opt.problem.build import load_problem
from posture_opt.backends.registry import load_profile
try:
    from posture_opt.solving.runner import run_profile
except ImportError:
    from posture_opt.solve import run_profile
out = {}
for case in %(cases)r:
    p = load_problem(f"{root}/problems/{case}.yaml")
    for name in %(profiles)r:
        prof = load_profile(f"{root}/solvers/{name}.yaml")
        run_profile(p, prof, 0)  # warm: compiled Functions, caches
        t = time.perf_counter()
        r = run_profile(p, prof, 0)
        dt = time.perf_counter() - t
        out[f"{case}/{name}"] = {"s": dt, "F": r.objective_value, "design": r.design.tobytes().hex()}
print(json.dumps(out))
"""


def run(python: str, root: str) -> dict:
    code = WORKER % {"cases": CASES, "profiles": PROFILES}
    env = os.environ | {"MPLBACKEND": "Agg"}
    res = subprocess.run([python, "-c", code, root], capture_output=True, text=True, env=env, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--old-python", default="/tmp/venv54/bin/python")
    ap.add_argument("--old-root", default="/tmp/base54")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "vs-main.md"))
    args = ap.parse_args()
    load0 = os.getloadavg()
    old, new = [], []
    for _ in range(args.repeat):
        old.append(run(args.old_python, args.old_root))
        new.append(run(sys.executable, str(ROOT)))
    lines = ["# The grid and the paper GA against 54b22fd (issue 13)", "",
             f"`python benchmarks/bench_vs_main.py --repeat {args.repeat}`: each run a fresh interpreter that warms "
             "up (one solve) and times the second solve; old and new alternating; best of the repeats. 2 cores, load "
             f"average {load0[0]:.2f} at the start, {os.getloadavg()[0]:.2f} at the end.", "",
             "| case / profile | 54b22fd [s] | now [s] | speed-up | F 54b22fd | F now | design bytes equal |",
             "|---|---:|---:|---:|---:|---:|---|"]
    for key in old[0]:
        to, tn = min(r[key]["s"] for r in old), min(r[key]["s"] for r in new)
        o, n = old[0][key], new[0][key]
        lines.append(f"| {key} | {to:.3f} | {tn:.3f} | {to / tn:.2f}x | {o['F']:.10g} | {n['F']:.10g} | "
                     f"{'yes' if o['design'] == n['design'] else 'no'} |")
    lines += ["", "The grid's answers differ from 54b22fd's where the constraint layer's tolerance moved them "
              "(issue 9: case 1 by -3.7e-10, case 3 along its optimal set at F = 57.8); the paper GA's must be "
              "the same bits."]
    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
