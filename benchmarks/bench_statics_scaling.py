"""Benchmark of the statics fast path's Clarabel scaling (issue 21 item 5). Not a test: prints,
and writes reports/bench/statics-scaling.md.

The persistent Clarabel solver of statics/lp.py once kept the equilibration of its FIRST problem
through every in-place update; the largest-push LP's optimal wrenches are not unique, so the
torques it reported at a design hung on the posture it had solved first. Measured here, side by
side in one run, for each variant of the solver's settings (each on a freshly loaded push-max):

1. history: the design of reports/push-max's IPOPT answer evaluated on a fresh problem, and on
   a fresh problem that first evaluated another posture (each of 5 random designs): the largest
   torque difference [Nm] and push difference [N] between the two;
2. time: ``problem.evaluate_batch`` of 600 random designs (the GA's fitness path), best of
   ``--repeat``, per design [ms];
3. accuracy: the largest push against cvxpy's reference (``Statics(direct=False)``) at 120
   reachable designs, the largest relative difference.

Variants: ``equilibrated`` (the former settings: Clarabel's default equilibration and 1e-8
tolerances), ``fresh`` (the same, a new solver for every posture: no history, no update),
``unscaled-1e-8`` (equilibration off, default tolerances), ``unscaled`` (equilibration off,
tolerances 1e-10: statics/lp.py's settings now).

Usage: python benchmarks/bench_statics_scaling.py [--repeat 3] [--out reports/bench/statics-scaling.md]
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "push-max.yaml"
VARIANTS = {
    "equilibrated": ({"equilibrate_enable": True}, {}, False),
    "fresh": ({"equilibrate_enable": True}, {}, True),
    "unscaled-1e-8": ({"equilibrate_enable": False}, {}, False),
    "unscaled": ({"equilibrate_enable": False}, None, False),  # None: lp.TOLERANCES as shipped
}


def configure(name: str):
    """Set statics/lp.py's settings to the variant's (module state: one variant at a time)."""
    from posture_opt.statics import lp

    forced, tolerances, fresh = VARIANTS[name]
    lp.UPDATE_SETTINGS.update(forced)
    lp.TOLERANCES.clear()
    lp.TOLERANCES.update({"tol_feas": 1e-10, "tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10}
                         if tolerances is None else tolerances)
    if not hasattr(lp.StaticsLP, "_original_solve_many"):
        lp.StaticsLP._original_solve_many = lp.StaticsLP.solve_many

    def solve_many(self, *args, **kwargs):
        for answer in lp.StaticsLP._original_solve_many(self, *args, **kwargs):
            if fresh:
                self._solver = None  # the next posture builds its own solver
            yield answer

    lp.StaticsLP.solve_many = solve_many


def designs(problem, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return problem.lower + (problem.upper - problem.lower) * rng.random((n, problem.n_design))


def history(name: str) -> dict:
    """The largest torque and push differences at the IPOPT answer between a fresh problem and
    one that first evaluated another posture (5 of them), under the variant's settings."""
    import posture_opt as po

    configure(name)
    answer = next(r for r in json.loads((ROOT / "reports/push-max/results.json").read_text())["results"]
                  if r["solver"] == "ipopt")
    design = np.asarray(answer["design_si"], float)
    base = po.load_problem(PROBLEM).evaluate(design)
    d_tau, d_push = 0.0, 0.0
    for first in designs(po.load_problem(PROBLEM), 5, 1):
        p = po.load_problem(PROBLEM)
        p.evaluate(first)
        ev = p.evaluate(design)
        d_tau = max(d_tau, float(np.max(np.abs(ev["tau_Nm"] - base["tau_Nm"]))))
        d_push = max(d_push, float(abs(ev["objective"][0] - base["objective"][0])))
    return {"history_tau_Nm": d_tau, "history_push_N": d_push}


def accuracy(problem) -> tuple[float, int]:
    """The largest relative difference of the largest push against cvxpy's, at 120 reachable designs."""
    from posture_opt.statics import Statics

    evaluator = problem._push_objective()
    ref = Statics(evaluator.spec, problem.robot.n_joints, direct=False)
    ev = problem.evaluate_batch(designs(problem, 160, 2))
    ok = np.flatnonzero(np.isfinite(ev["objective"][:, 0]))[:120]
    worst = 0.0
    for d, k in zip(evaluator._postures(ev["pose"][ok], ev["q"][ok]), ok):
        r = ref.solve(d, problem.weight_N, None, "max_push")
        if r.ok:
            worst = max(worst, abs(ev["objective"][k, 0] - r.value) / max(abs(r.value), 1.0))
    return worst, len(ok)


def measure(repeat: int) -> list[dict]:
    """Every variant: history, accuracy, and the batch time, the variants timed in turn within
    each of ``repeat`` rounds (so that the machine's load falls on all of them alike)."""
    import posture_opt as po

    rows, problems = [], {}
    for name in VARIANTS:
        row = {"variant": name, **history(name)}
        configure(name)
        p = problems[name] = po.load_problem(PROBLEM)  # its solvers take the variant's settings when built
        row["vs_cvxpy_rel"], row["compared"] = accuracy(p)
        rows.append(row)
    D = designs(problems["unscaled"], 600, 0)
    best = dict.fromkeys(VARIANTS, np.inf)
    for _ in range(repeat):
        for name, p in problems.items():
            configure(name)
            t0 = time.perf_counter()
            p.evaluate_batch(D)
            best[name] = min(best[name], time.perf_counter() - t0)
    for row in rows:
        row["ms_per_design"] = 1e3 * best[row["variant"]] / len(D)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "reports/bench/statics-scaling.md"))
    args = ap.parse_args()
    rows = measure(args.repeat)
    lines = ["# The statics fast path's Clarabel scaling (issue 21 item 5)", "",
             f"`python benchmarks/bench_statics_scaling.py --repeat {args.repeat}` on {platform.machine()}, "
             f"Python {platform.python_version()}; push-max (`problems/push-max.yaml`). History: at the IPOPT "
             "answer of reports/push-max, a fresh problem against one that first evaluated another posture "
             "(5 of them), the largest differences. Time: evaluate_batch of 600 random designs, best of "
             f"{args.repeat} rounds, the variants in turn within each round. Accuracy: the largest push "
             "against cvxpy's reference at reachable designs.", "",
             "| variant | history: torques [Nm] | history: push [N] | ms per design | vs cvxpy (relative) | postures |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['variant']} | {r['history_tau_Nm']:.3g} | {r['history_push_N']:.3g} | "
                     f"{r['ms_per_design']:.3f} | {r['vs_cvxpy_rel']:.2g} | {r['compared']} |")
    lines += ["", "`unscaled` is statics/lp.py's setting: no history (the answer at a posture is a function of "
              "its data alone), and within 1e-7 of cvxpy's push (tests/test_statics_lp.py; Clarabel's default "
              "1e-8 tolerances unscaled leave 4e-7 at some of its 300 postures)."]
    text = "\n".join(lines) + "\n"
    Path(args.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
