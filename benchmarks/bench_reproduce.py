"""Benchmark of ``posture-opt reproduce`` (issue 13 item 4). Not a test: prints, and writes
reports/bench/reproduce.md.

Measures in one run, on this machine, each reproduce in a fresh process (``python -c`` calling
the CLI's main with PYTHONPATH = the tree, cwd = the tree so that its problems/ and solvers/ are
used), the runs interleaved round by round, best of ``--repeat``:

1. this tree with ``--jobs 1`` and ``--jobs 2`` (default formats: PNG only), and ``--jobs 1
   --formats png,svg`` (the two formats of before: what writing the SVG too costs);
2. the old tree (``--old-tree``, e.g. ``git worktree add /tmp/base54 54b22fd``) under its own
   interpreter (``--old-python``: a venv with that commit's pins, cvxpy<1.10) with ``--jobs 1`` and
   ``--jobs 2``: the baseline, measured in the same run.

Wall time and the CPU time of the process and its children (the workers) are given, with the
1-minute load average before and after each run (the machine is shared). Same numbers: the
objective value of every case and solver in results.json, this tree's ``--jobs 1`` against its
``--jobs 2`` (results.json and report.md must be byte-identical) and against the old tree (IPOPT
and the grid must agree to 1e-9; GA values may differ where the GA changed: listed).

Usage: python benchmarks/bench_reproduce.py [--tree DIR] [--python PY] --old-tree /tmp/base54
--old-python /tmp/venv54/bin/python [--repeat 3] [--out reports/bench/reproduce.md]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = ("case1", "case2", "case3")
EXACT = ("ipopt", "grid")  # solvers whose objective must agree to TOL between the trees
TOL = 1e-9
MAIN = "import sys; from posture_opt.cli import main; sys.exit(main(sys.argv[1:]))"


def load1() -> float:
    return os.getloadavg()[0]


def run_reproduce(python: str, tree: Path, out: Path, args: list[str]) -> dict:
    """One reproduce in a fresh process: wall s, CPU s (children), load before/after, exit code."""
    env = dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    l0, t0 = load1(), time.perf_counter()
    proc = subprocess.run([python, "-c", MAIN, "reproduce", "--out", str(out), *args], cwd=tree, env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode not in (0, 3):
        sys.stderr.write(proc.stderr[-3000:])
        raise SystemExit(f"reproduce {args} in {tree} failed: exit {proc.returncode}")
    return {"wall_s": wall, "cpu_s": cpu, "load": (l0, load1()), "code": proc.returncode}


def objectives(out: Path) -> dict:
    """{(case, solver): objective value} from out/case*/results.json."""
    vals = {}
    for case in CASES:
        js = json.loads((out / case / "results.json").read_text(encoding="utf-8"))
        for r in js["results"]:
            vals[(case, r["solver"])] = (r.get("objective") or {}).get("value")
    return vals


def same_files(a: Path, b: Path, names) -> list[str]:
    """The names whose bytes differ between a and b."""
    return [n for n in names if (a / n).read_bytes() != (b / n).read_bytes()]


def run_name(tree_name: str, label: str, rep: int) -> str:
    """The output folder of one run: 'new-jobs1-0', 'new-jobs1-formatspng,svg-1', ..."""
    return f"{tree_name}-" + "-".join(w.strip("-") for w in label.split()).replace("jobs-", "jobs") + f"-{rep}"


def git_head(tree: Path) -> str:
    try:
        return subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"


def versions(python: str) -> str:
    code = ("import importlib.metadata as m; print(', '.join(f'{p} {m.version(p)}' for p in "
            "('casadi', 'matplotlib', 'cvxpy', 'numpy')))")
    return subprocess.run([python, "-c", code], capture_output=True, text=True).stdout.strip()


def fmt_runs(runs: list[dict]) -> str:
    best = min(runs, key=lambda r: r["wall_s"])
    loads = ", ".join(f"{r['load'][0]:.1f}-{r['load'][1]:.1f}" for r in runs)
    return (f"{best['wall_s']:.1f} | {min(r['cpu_s'] for r in runs):.1f} | "
            + " / ".join(f"{r['wall_s']:.1f}" for r in runs) + f" | {loads}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tree", default=str(ROOT), help="this tree (default: the repository of this script)")
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--old-tree", required=True)
    ap.add_argument("--old-python", required=True)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "reproduce.md"))
    args = ap.parse_args(argv)
    tree, old = Path(args.tree).resolve(), Path(args.old_tree).resolve()
    configs = [("new", "--jobs 1", args.python, tree, ["--jobs", "1"]),
               ("new", "--jobs 2", args.python, tree, ["--jobs", "2"]),
               ("new", "--jobs 1 --formats png,svg", args.python, tree, ["--jobs", "1", "--formats", "png,svg"]),
               ("old", "--jobs 1", args.old_python, old, ["--jobs", "1"]),
               ("old", "--jobs 2", args.old_python, old, ["--jobs", "2"])]
    uptime_before = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    tmp = Path(tempfile.mkdtemp(prefix="bench_reproduce_"))
    times: dict = {(c[0], c[1]): [] for c in configs}
    try:
        for rep in range(args.repeat):
            for tree_name, label, python, where, extra in configs:
                out = tmp / run_name(tree_name, label, rep)
                r = run_reproduce(python, where, out, extra)
                times[(tree_name, label)].append(r)
                print(f"round {rep + 1}: {tree_name} {label}: {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU, "
                      f"load {r['load'][0]:.1f}-{r['load'][1]:.1f}", flush=True)
        uptime_after = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
        new1, new2 = tmp / run_name("new", "--jobs 1", 0), tmp / run_name("new", "--jobs 2", 0)
        old1, old2 = tmp / run_name("old", "--jobs 1", 0), tmp / run_name("old", "--jobs 2", 0)
        names = [f"{c}/{n}" for c in CASES for n in ("results.json", "report.md")] + ["index.md"]
        differ_jobs = same_files(new1, new2, names)
        differ_rounds = same_files(new1, tmp / run_name("new", "--jobs 1", args.repeat - 1), names)
        differ_svg = same_files(new1, tmp / run_name("new", "--jobs 1 --formats png,svg", 0),
                                [f"{c}/results.json" for c in CASES])
        differ_old_jobs = same_files(old1, old2, [f"{c}/report.md" for c in CASES])
        vn, vo = objectives(new1), objectives(old1)
        rows, bad = [], []
        for key in sorted(set(vn) | set(vo), key=lambda k: (k[0], list(vn).index(k) if k in vn else 99)):
            a, b = vn.get(key), vo.get(key)
            d = None if a is None or b is None else abs(a - b)
            exact = key[1] in EXACT
            if exact and (d is None or d > TOL):
                bad.append(key)
            rows.append(f"| {key[0]} | {key[1]} | {'-' if a is None else f'{a:.10f}'} | "
                        f"{'-' if b is None else f'{b:.10f}'} | {'-' if d is None else f'{d:.1e}'} | "
                        + ("must agree to 1e-9: " + ("yes" if key not in bad else "**NO**") if exact
                           else ("same" if d == 0 else "may differ (GA changed since)")) + " |")
    finally:
        keep = os.environ.get("BENCH_KEEP")
        if keep:
            print(f"outputs kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)

    def best(t, label):
        return min(r["wall_s"] for r in times[(t, label)])

    base = best("old", "--jobs 2")  # the old default on this 2-core machine (one process per case, at most the CPUs)
    lines = [
        "# reproduce: wall time (benchmark)",
        "",
        f"Written by `python benchmarks/bench_reproduce.py --tree {tree} --old-tree {old} --old-python "
        f"{args.old_python} --repeat {args.repeat}` on {os.cpu_count()} cores, Python {platform.python_version()}. "
        f"**new** = {git_head(tree)} ({versions(args.python)}); **old** = {git_head(old)}, the baseline "
        f"({versions(args.old_python)}), measured in the same run, interleaved round by round. Each run is "
        "`posture-opt reproduce` in a fresh process into a temporary folder (imports, solving, statics, "
        "reports, figures, the case-3 trajectories and the index: the whole command).",
        "",
        f"The machine is shared with other engineers' jobs: `uptime` before: `{uptime_before}`; after: "
        f"`{uptime_after}`. Times: the best of {args.repeat} by wall time; CPU = this run's process and its "
        "workers (user + system), the least of the rounds, less sensitive to the load.",
        "",
        f"Summary: new `--jobs 2` {best('new', '--jobs 2'):.1f} s, `--jobs 1` {best('new', '--jobs 1'):.1f} s; "
        f"old `--jobs 2` (its default here) {base:.1f} s, `--jobs 1` {best('old', '--jobs 1'):.1f} s. "
        f"New over old: {best('new', '--jobs 2') / base:.2f} with two processes, "
        f"{best('new', '--jobs 1') / best('old', '--jobs 1'):.2f} with one (target: at most 0.5).",
        "",
        "| tree | options | best wall [s] | CPU [s] | wall of each round [s] | load (1 min) before-after, each round |",
        "|---|---|---:|---:|---|---|",
    ]
    for tree_name, label, *_ in configs:
        lines.append(f"| {tree_name} | `{label}` | {fmt_runs(times[(tree_name, label)])} |")
    lines += [
        "",
        "## Same numbers",
        "",
        "- new `--jobs 1` against new `--jobs 2`: results.json, report.md of the three cases and index.md "
        + ("byte-identical." if not differ_jobs else f"**differ**: {differ_jobs}."),
        "- new, round 1 against round 2 (`--jobs 1`): "
        + ("byte-identical." if not differ_rounds else f"**differ**: {differ_rounds}."),
        "- new with `--formats png,svg` against PNG only: results.json "
        + ("byte-identical." if not differ_svg else f"**differ**: {differ_svg}."),
        "- old `--jobs 1` against old `--jobs 2`: report.md "
        + ("byte-identical." if not differ_old_jobs else f"differ: {differ_old_jobs} (54b22fd's reports print "
                                                          "their wall times; timings.json holds them since c516862)."),
        "- new against old, objective value per case and solver (results.json of the `--jobs 1` runs): IPOPT "
        "and the grid " + ("agree to 1e-9 everywhere." if not bad else f"**do not agree**: {bad}.")
        + " The GAs may differ: the tuned GA's real coding draws from numpy since 1a991b9; the paper's SGA "
        "keeps DEAP's draws.",
        "",
        "| case | solver | F new | F old | abs difference | |",
        "|---|---|---:|---:|---:|---|",
        *rows,
        "",
    ]
    Path(args.out).write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    return 1 if bad or differ_jobs else 0


if __name__ == "__main__":
    raise SystemExit(main())
