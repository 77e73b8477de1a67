"""The tuned GA's gaps, this tree against an older one (issue 13 item 6: "its 10-seed gaps must not
get worse"). Not a test: prints, and writes reports/bench/ga-gaps.md.

Each tree's ``solvers/ga-tuned.yaml`` on the three paper cases at seeds 0..--seeds-1 (and, to tell
the algorithm from the luck of ten seeds, at seeds 0..--seeds-wide-1), each tree in a fresh process
of its own interpreter (``--old-python``: a venv of the old commit, e.g. 54b22fd, where the tuned
GA ran on DEAP's operators; this tree's runs them vectorized in numpy, ga_ops.py). Gap =
(F* - F) / (F* - F_initial), sense-aware, in % of the possible improvement, F* the certificate of
this tree's grid (solvers/grid.yaml: 40^3 cells + polish), F_initial at the problem's initial
design. The evaluations per run are printed beside: the same budget in both trees.

One command, a few minutes on 2 cores: python benchmarks/bench_ga_gaps.py --old-tree /tmp/base54
--old-python /tmp/venv54/bin/python [--seeds 10] [--seeds-wide 40] [--out reports/bench/ga-gaps.md]
(``git worktree add /tmp/base54 54b22fd && python3 -m venv /tmp/venv54 && /tmp/venv54/bin/pip
install -e /tmp/base54`` makes the old tree.)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ("paper-case1", "paper-case2", "paper-case3")
WITHIN = 0.1  # %: the gap a run counts as "within"
SAME = 1e-6  # %: gaps closer than this count as equal (case 2's runs all end within ~1e-8 % of F*: rounding)


def worker(seeds: int) -> dict:
    """In the tree on sys.path (cwd = the tree): ga-tuned at seeds 0..seeds-1 on every case.

    Only API both trees have: load_problem, load_profile, backends.ga.solve, Result fields."""
    from posture_opt.backends import ga
    from posture_opt.backends.registry import load_profile
    from posture_opt.problem.build import load_problem

    profile = load_profile(Path("solvers") / "ga-tuned.yaml")
    out = {"options": profile.options.model_dump(), "cases": {}}
    for case in CASES:
        problem = load_problem(Path("problems") / f"{case}.yaml")
        F0 = float(problem.evaluate(problem.initial_design)["objective"][0])
        runs = []
        for seed in range(seeds):
            t0 = time.perf_counter()
            r = ga.solve(problem, profile, seed)
            runs.append({"seed": seed, "F": r.objective_value, "status": r.status, "evaluations": r.evaluations,
                         "time_s": time.perf_counter() - t0})
        out["cases"][case] = {"F0": F0, "sense": problem.objective.sense, "runs": runs}
    return out


def run_worker(python: str, tree: Path, seeds: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    proc = subprocess.run([python, str(Path(__file__).resolve()), "--worker", "--seeds", str(seeds)], cwd=tree,
                          env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr[-3000:])
        raise SystemExit(f"the worker in {tree} failed: exit {proc.returncode}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def certificates() -> dict:
    """{case: F*} from this tree's grid (solvers/grid.yaml), in this process."""
    from posture_opt.backends.registry import load_profile
    from posture_opt.problem.build import load_problem
    from posture_opt.solving.runner import run_profile

    grid = load_profile(ROOT / "solvers" / "grid.yaml")
    out = {}
    for case in CASES:
        r = run_profile(load_problem(ROOT / "problems" / f"{case}.yaml"), grid, 0)
        if r.status != "optimal":
            raise SystemExit(f"the grid did not certify {case}: {r.status}")
        out[case] = float(r.objective_value)
    return out


def gap_pct(F: float | None, F_star: float, F0: float, sense: str) -> float:
    """100 (F* - F) / (F* - F0) with F* and F0 in the objective's sense (inf if no answer)."""
    if F is None:
        return float("inf")
    s = 1.0 if sense == "maximize" else -1.0
    return 100.0 * s * (F_star - F) / (s * (F_star - F0))


def stats(g: list[float]) -> dict:
    return {"median": statistics.median(g), "mean": statistics.mean(g), "worst": max(g),
            "within": sum(x <= WITHIN for x in g), "n": len(g)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--seeds-wide", type=int, default=40)
    ap.add_argument("--old-tree")
    ap.add_argument("--old-python")
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "ga-gaps.md"))
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.seeds)))
        return 0
    if not args.old_tree or not args.old_python:
        ap.error("--old-tree and --old-python are required")
    t_start = time.perf_counter()
    uptime_before = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    F_star = certificates()
    trees = {"old": (args.old_python, Path(args.old_tree).resolve()), "new": (args.python, ROOT)}
    runs = {name: run_worker(py, tree, max(args.seeds, args.seeds_wide)) for name, (py, tree) in trees.items()}
    uptime_after = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    heads = {name: subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True,
                                  text=True).stdout.strip() for name, (_, tree) in trees.items()}
    table = {}
    for case in CASES:
        for name in trees:
            c = runs[name]["cases"][case]
            g = [gap_pct(r["F"], F_star[case], c["F0"], c["sense"]) for r in c["runs"]]
            ev = sorted({r["evaluations"] for r in c["runs"]})
            table[(case, name)] = {"narrow": stats(g[:args.seeds]), "wide": stats(g), "evals": ev,
                                   "time_s": statistics.mean(r["time_s"] for r in c["runs"])}
    verdict = {case: all(table[(case, "new")]["narrow"][k] <= table[(case, "old")]["narrow"][k] + SAME
                         for k in ("median", "worst")) for case in CASES}
    L = ["# Tuned GA: 10-seed gaps, this tree against 54b22fd (benchmark)", "",
         f"Written by `python benchmarks/bench_ga_gaps.py --old-tree {args.old_tree} --old-python {args.old_python} "
         f"--seeds {args.seeds} --seeds-wide {args.seeds_wide}` in {time.perf_counter() - t_start:.0f} s on "
         f"{os.cpu_count()} cores, Python {platform.python_version()}. **old** = {heads['old']} (its "
         f"solvers/ga-tuned.yaml, DEAP's operators on the global random), **new** = {heads['new']} (its "
         "solvers/ga-tuned.yaml, the operators vectorized in numpy: backends/ga_ops.py), each in a fresh process of "
         "its own interpreter. Gap = (F* - F) / (F* - F_initial) in % of the possible improvement, F* the "
         "certificate of this tree's grid (40^3 + polish); \"within\" counts the seeds at most "
         f"{WITHIN:g} % off; \"at least as good\": the median and the worst gap at most the old ones (+ {SAME:g} "
         "%, rounding). Deterministic: a re-run gives the same gaps (only the times move with the load).", "",
         f"`uptime` before: `{uptime_before}`; after: `{uptime_after}`.", "",
         f"Options: old `{json.dumps(runs['old']['options'], sort_keys=True)}`", "",
         f"new `{json.dumps(runs['new']['options'], sort_keys=True)}`", "",
         f"## Seeds 0-{args.seeds - 1}", "",
         "| case | F* | median gap old -> new [%] | worst gap old -> new [%] | mean gap old -> new [%] | "
         f"within {WITHIN:g} % old -> new | evaluations per run old / new | s per run old / new | "
         "new at least as good (median and worst) |", "|---|---:|---|---|---|---|---|---|---|"]
    for case in CASES:
        o, n = table[(case, "old")], table[(case, "new")]
        a, b = o["narrow"], n["narrow"]
        L.append(f"| {case} | {F_star[case]:.10g} | {a['median']:.4f} -> {b['median']:.4f} | "
                 f"{a['worst']:.4f} -> {b['worst']:.4f} | {a['mean']:.4f} -> {b['mean']:.4f} | "
                 f"{a['within']} -> {b['within']} of {a['n']} | {'/'.join(map(str, o['evals']))} / "
                 f"{'/'.join(map(str, n['evals']))} | {o['time_s']:.3f} / {n['time_s']:.3f} | "
                 f"{'yes' if verdict[case] else 'NO'} |")
    L += ["", f"## Seeds 0-{args.seeds_wide - 1} (the first {args.seeds} included): the algorithm, not the luck "
          "of ten seeds", "",
          "| case | median gap old -> new [%] | worst gap old -> new [%] | mean gap old -> new [%] | "
          f"within {WITHIN:g} % old -> new |", "|---|---|---|---|---|"]
    for case in CASES:
        a, b = table[(case, "old")]["wide"], table[(case, "new")]["wide"]
        L.append(f"| {case} | {a['median']:.4f} -> {b['median']:.4f} | {a['worst']:.4f} -> {b['worst']:.4f} | "
                 f"{a['mean']:.4f} -> {b['mean']:.4f} | {a['within']} -> {b['within']} of {a['n']} |")
    L += ["", "Gaps per seed (seeds 0-{}), old / new [%]:".format(args.seeds - 1), ""]
    for case in CASES:
        per = []
        for name in ("old", "new"):
            c = runs[name]["cases"][case]
            per.append(", ".join(f"{gap_pct(r['F'], F_star[case], c['F0'], c['sense']):.4f}"
                                 for r in c["runs"][:args.seeds]))
        L.append(f"- {case}: old {per[0]}; new {per[1]}")
    text = "\n".join(L) + "\n"
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text, encoding="utf-8")
    print(text)
    return 0 if all(verdict.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
