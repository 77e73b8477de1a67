"""Benchmark of the largest-push statics (issue 9 item 2). Not a test: prints, and writes
reports/bench/push.md.

Measures in one run, on this machine, side by side:
1. largest-push LPs per second at 300 reachable random push-max postures: the fast path
   (statics/lp.py) in one batch and one posture at a time, against cvxpy's ``Problem.solve``
   (``Statics(direct=False)``), best of ``--repeat``;
2. one batch of 100 postures (a GA population): the LPs alone (``Statics.solve_batch``), and
   ``problem.evaluate_batch`` of 100 designs (the GA's whole fitness path: IK, kinematics,
   LPs, torques, metrics);
3. the wall time of the four push-max solver runs of the report (IPOPT, grid-coarse, GA tuned,
   the paper's SGA), each in a fresh process, with its CPU time and the load average.

With ``--old-tree DIR --old-python PY`` the same measurements run, alternately, on another
checkout (e.g. ``git worktree add /tmp/old 54b22fd``: the former direct.py path, Clarabel on
cvxpy's private compiled data) under another interpreter (a venv with cvxpy 1.9), and the
largest pushes of the two trees are compared posture by posture.

Usage: python benchmarks/bench_push.py [--repeat 5] [--tree DIR] [--old-tree /tmp/old --old-python
/tmp/oldvenv/bin/python] [--no-backends] [--out reports/bench/push.md]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
WEIGHT_N = 360.0
N_POSTURES = 300
RUNS = [  # (label, profile, seed): the rows of the report
    ("IPOPT", "ipopt", 0), ("grid", "grid-coarse", None), ("GA tuned", "ga-tuned", 1),
    ("GA paper SGA, 100 x 300", "sga-paper", 1),
]


def best_of(fn, repeat: int) -> tuple[float, float]:
    """(best wall, best CPU time of this process) [s] over ``repeat`` calls of fn."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return wall, cpu


# ---- worker side: runs with the tree under test first on sys.path -----------------------------

def reachable_postures(problem, n: int, seed: int = 7):
    """(designs, PostureData list): n random designs within the bounds where the IK reaches."""
    from posture_opt.statics.contacts import PostureBatch

    rng = np.random.default_rng(seed)
    designs, poses, qs = [], [], []
    while len(designs) < n:
        D = problem.lower + (problem.upper - problem.lower) * rng.random((2 * n, problem.n_design))
        P = np.tile(np.asarray(problem.fixed_pose, float), (2 * n, 1))
        for j, v in enumerate(problem.design):
            P[:, v.index] = D[:, j]
        ik = problem.f("ik").map(2 * n).call({"pose": P.T})
        ok = ((np.array(ik["reach_margin"]).min(axis=0) >= 0) & (np.abs(np.array(ik["lateral_error_m"])).max(axis=0)
              <= 1e-9) & (np.array(ik["limit_excess_rad"]).max(axis=0) <= 0))
        designs += list(D[ok])
        poses += list(P[ok])
        qs += list(np.array(ik["q"]).T[ok])
    designs, poses, qs = designs[:n], poses[:n], qs[:n]
    return np.array(designs), PostureBatch(problem)(np.array(poses), np.array(qs))


def work_lp(tree: Path, repeat: int) -> dict:
    from posture_opt.problem.build import load_problem
    from posture_opt.statics import Statics, statics_spec

    problem = load_problem(tree / "problems" / "push-max.yaml")
    designs, datas = reachable_postures(problem, N_POSTURES)
    spec = statics_spec(problem, problem.statics.friction_cone, problem.statics.push_direction,
                        torsion=problem.statics.torsion)
    n = problem.robot.n_joints
    fast, ref = Statics(spec, n), Statics(spec, n, direct=False)
    values = [r.value for r in fast.solve_batch(datas, WEIGHT_N, None, "max_push")]  # also builds everything
    ref_values = [ref.solve(d, WEIGHT_N, None, "max_push").value for d in datas]
    paths = sorted({r.path for r in fast.solve_batch(datas[:20], WEIGHT_N, None, "max_push")})
    N = len(datas)
    t_batch = best_of(lambda: fast.solve_batch(datas, WEIGHT_N, None, "max_push"), repeat)
    t_single = best_of(lambda: [fast.solve(d, WEIGHT_N, None, "max_push") for d in datas], max(2, repeat // 2))
    t_cvxpy = best_of(lambda: [ref.solve(d, WEIGHT_N, None, "max_push") for d in datas], max(2, repeat // 2))
    t_100 = best_of(lambda: fast.solve_batch(datas[:100], WEIGHT_N, None, "max_push"), repeat)
    problem.evaluate_batch(designs[:100])
    t_eval = best_of(lambda: problem.evaluate_batch(designs[:100]), repeat)
    out = {"n": N, "paths": paths, "values": values, "ref_values": ref_values,
           "lp_per_s_batch": [N / t for t in t_batch], "lp_per_s_single": [N / t for t in t_single],
           "lp_per_s_cvxpy": [N / t for t in t_cvxpy], "batch100_lp_ms": [1e3 * t for t in t_100],
           "batch100_evaluate_ms": [1e3 * t for t in t_eval]}
    if hasattr(fast, "fast_lp"):  # the data of the fast path alone (one mapped CasADi call)
        lp = fast.fast_lp("max_push")
        out["batch100_data_ms"] = [1e3 * t for t in best_of(lambda: lp.data(datas[:100], WEIGHT_N, None), repeat)]
    import cvxpy
    out["cvxpy"] = cvxpy.__version__
    try:
        import clarabel
        out["clarabel"] = clarabel.__version__
    except ImportError:
        out["clarabel"] = None
    return out


def work_backend(tree: Path, profile: str, seed) -> dict:
    from posture_opt.backends.registry import load_profile
    from posture_opt.problem.build import load_problem
    try:
        from posture_opt.solving.runner import run_profile
    except ImportError:  # an older tree (before the rename of solve.py)
        from posture_opt.solve import run_profile

    problem = load_problem(tree / "problems" / "push-max.yaml")
    r = run_profile(problem, load_profile(tree / "solvers" / f"{profile}.yaml"), seed)
    design = None if r.design is None else [v.to_file_units(x) for v, x in zip(problem.design, r.design)]
    return {"objective": r.objective_value, "design": design, "status": r.status, "raw_status": r.raw_status,
            "evaluations": r.evaluations, "wall_time_s": r.wall_time_s}


# ---- parent side ------------------------------------------------------------------------------

def run_worker(python: str, tree: Path, *args) -> dict:
    """One measurement in a fresh process with ``tree`` first on the path; adds its wall and CPU
    time [s] and the 1-minute load average before and after."""
    env = {**os.environ, "PYTHONPATH": str(tree), "MPLBACKEND": "Agg"}
    load0 = os.getloadavg()[0]
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([python, str(Path(__file__).resolve()), "--worker", str(tree), *map(str, args)],
                          env=env, capture_output=True, text=True, cwd=str(tree))
    wall = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"worker {args} on {tree} failed:\n{proc.stderr[-3000:]}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out.update(process_s=wall, cpu_s=(cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime),
               load=(load0, os.getloadavg()[0]))
    return out


def fmt_load(load) -> str:
    return f"{load[0]:.1f}-{load[1]:.1f}" if abs(load[0] - load[1]) >= 0.05 else f"{load[0]:.1f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("rest", nargs="*", help=argparse.SUPPRESS)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--tree", type=Path, default=ROOT, help="the checkout measured as 'new' (default: this one)")
    ap.add_argument("--old-tree", type=Path)
    ap.add_argument("--old-python", default=sys.executable)
    ap.add_argument("--old-label", default="old")
    ap.add_argument("--backend-repeat", type=int, default=2, help="runs of each solver per tree (the best kept)")
    ap.add_argument("--no-backends", action="store_true")
    ap.add_argument("--out", type=Path, default=ROOT / "reports" / "bench" / "push.md")
    args = ap.parse_args()
    if args.worker:  # one measurement, JSON on stdout
        tree = Path(args.worker)
        kind = args.rest[0]
        if kind == "lp":
            res = work_lp(tree, int(args.rest[1]))
        else:
            res = work_backend(tree, args.rest[1], None if args.rest[2] == "None" else int(args.rest[2]))
        print(json.dumps(res))
        return

    trees = [("new", sys.executable, args.tree.resolve())]
    if args.old_tree:
        trees.append((args.old_label, args.old_python, args.old_tree.resolve()))
    commit = {}
    for label, _, tree in trees:
        commit[label] = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=tree, capture_output=True,
                                       text=True).stdout.strip() or "?"
    if args.old_tree:
        commit["between"] = subprocess.run(["git", "rev-list", "--count", f"{commit[args.old_label]}..HEAD"],
                                           cwd=args.tree, capture_output=True, text=True).stdout.strip() or "?"
    lp = {}
    for label, py, tree in trees:
        print(f"LPs on {label} ({tree}) ...", flush=True)
        lp[label] = run_worker(py, tree, "lp", args.repeat)
    runs = {label: {} for label, _, _ in trees}
    if not args.no_backends:
        for name, profile, seed in RUNS:
            for _ in range(args.backend_repeat):
                for label, py, tree in trees:  # alternately: both trees see the same load drift
                    print(f"{name} on {label} ...", flush=True)
                    x = run_worker(py, tree, "backend", profile, seed)
                    best = runs[label].get(name)
                    walls = (best["walls"] if best else []) + [x["wall_time_s"]]
                    runs[label][name] = {**(x if best is None or x["wall_time_s"] < best["wall_time_s"] else best),
                                         "walls": walls}
    text = report(args, trees, commit, lp, runs)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(text)


def report(args, trees, commit, lp, runs) -> str:
    new = lp["new"]
    labels = [t[0] for t in trees]
    L = ["# push-max: the largest push over the body pose (benchmark of the statics LP)", "",
         "`problems/push-max.yaml`: the paper's robot, contacts and bounds; `forces: equilibrium`, weight",
         "360 N at the COG, push along +x, inscribed friction pyramids (mu 0.6 soles, 0.5 palms), CoP in",
         "the 0.20 x 0.10 m feet, sole torsion bounded, torque limits of Table 4; objective",
         "`max_push_force`: one LP per posture (18 variables, 6 equalities, 68 inequalities).", "",
         f"Written by `python benchmarks/bench_push.py` (repeat {args.repeat}"
         + (f", old tree `{args.old_tree}` at {commit.get(args.old_label)}" if args.old_tree else "") + ") "
         f"on {os.cpu_count()} cores, Python {platform.python_version()}, cvxpy {new['cvxpy']}, "
         f"clarabel {new['clarabel']}. The machine is shared with other engineers' jobs: wall times "
         "depend on the load (1-minute load average given per measurement, before-after).", "",
         "Paths: **new** = this tree (" + commit["new"] + "): the LP data A(theta), b(theta), c(theta) of a batch of "
         "postures from ONE mapped CasADi Function read off the rows' Jacobian (posture_opt/statics/lp.py), each "
         "posture one solve of a persistent Clarabel solver through its own Python API."
         + (f" **{args.old_label}** = commit {commit[args.old_label]}: Clarabel on cvxpy's private compiled problem "
            "data (the former posture_opt/statics/direct.py), cvxpy " + lp[args.old_label]["cvxpy"] + ". The new tree "
            f"is {commit.get('between', '?')} commits after it: the LP rows compare the statics paths, the solver runs "
            "the whole code (other engineers' changes to the backends and the constraint layer included)."
            if args.old_tree else ""), ""]
    sga = "GA paper SGA, 100 x 300"
    if sga in runs["new"]:
        x = runs["new"][sga]
        line = (f"Summary: the paper's SGA on push-max (30,100 LPs) took {x['wall_time_s']:.1f} s solver wall "
                f"({x['cpu_s']:.1f} s CPU) on the new path")
        if args.old_tree and sga in runs[args.old_label]:
            o = runs[args.old_label][sga]
            line += (f", {o['wall_time_s']:.1f} s ({o['cpu_s']:.1f} s CPU) on the {args.old_label} direct path "
                     "in the same run")
        L += [line + "; committed for direct.py: 18.4 s (20.0 s CPU) at load 3.4-4.9. One batch of 100 postures' "
              f"LPs: {new['batch100_lp_ms'][0]:.1f} ms" + (f" against {lp[args.old_label]['batch100_lp_ms'][0]:.1f} ms"
                                                          if args.old_tree else "") + ".", ""]
    L += ["## The LP per posture", "",
          f"{new['n']} reachable random push-max designs (numpy seed 7), largest push, best of {args.repeat} "
          "(single-posture and cvxpy loops: best of " + str(max(2, args.repeat // 2)) + "); "
          "each cell: by wall time / by this process's CPU time (the latter less sensitive to the other jobs).", "",
          "| | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]

    def row(name, key, f="{:.0f}"):
        cells = [(f + " / " + f).format(*lp[k][key]) if key in lp[k] else "-" for k in labels]
        L.append(f"| {name} | " + " | ".join(cells) + " |")

    row("fast path, one batch of 300 [LPs per s]", "lp_per_s_batch")
    row("fast path, one posture at a time (`Statics.solve`) [LPs per s]", "lp_per_s_single")
    row("cvxpy `Problem.solve` (`Statics(direct=False)`) [LPs per s]", "lp_per_s_cvxpy")
    row("one batch of 100 postures, LPs only (`solve_batch`) [ms]", "batch100_lp_ms", "{:.1f}")
    row("  of which the LP data of the 100 (one mapped CasADi call) [ms]", "batch100_data_ms", "{:.2f}")
    row("`evaluate_batch` of 100 designs (the GA's fitness: IK, kinematics, LPs, torques, metrics) [ms]",
        "batch100_evaluate_ms", "{:.1f}")
    L.append("| load average during the run | " + " | ".join(fmt_load(lp[k]["load"]) for k in labels) + " |")
    def compare(a, b) -> str:
        """Largest relative difference of two lists of optimal values (None: not optimal), and
        whether the same postures are optimal."""
        a, b = np.array(a, float), np.array(b, float)
        both = np.isfinite(a) & np.isfinite(b)
        worst = np.max(np.abs(a[both] - b[both]) / np.maximum(np.abs(b[both]), 1.0))
        same = bool(np.all(np.isfinite(a) == np.isfinite(b)))
        return f"{worst:.1e} ({int(both.sum())} optimal; the same statuses: {same})"

    L += ["", f"Agreement at these {new['n']} postures: new fast path vs cvxpy `Problem.solve`, largest relative "
          f"difference {compare(new['values'], new['ref_values'])}"]
    if args.old_tree:
        L[-1] += f"; new vs the {args.old_label} direct path {compare(new['values'], lp[args.old_label]['values'])}"
    L[-1] += ". tests/test_statics_lp.py checks the same at 352 postures (as reached and with the joints perturbed)."
    if any(runs.values()):
        L += ["", "## push-max solver runs", "",
              f"Each run in a fresh process, {args.backend_repeat} runs per tree alternating between the trees, "
              "the fastest shown (all runs' solver walls in the last column); wall = the backend's own time / the "
              "whole process (imports, problem load, compilation); CPU = user + system of that process.", "",
              "| backend (profile, seed) | tree | largest push [N] | design (Px m, Pz m, Ry deg) | status "
              "| evaluations | wall [s] (solver / process) | CPU [s] | load | solver walls of all runs [s] |",
              "|---|---|---|---|---|---|---|---|---|---|"]
        for name, profile, seed in RUNS:
            for k in labels:
                x = runs[k][name]
                d = ", ".join(f"{a:.6g}" for a in x["design"]) if x["design"] else "-"
                obj = f"{x['objective']:.9f}" if x["objective"] is not None else "-"
                L.append(f"| {name} ({profile}, {seed}) | {k} | {obj} | {d} | {x['status']} | {x['evaluations']:,} | "
                         f"{x['wall_time_s']:.1f} / {x['process_s']:.1f} | {x['cpu_s']:.1f} | {fmt_load(x['load'])} | "
                         + ", ".join(f"{w:.2f}" for w in x["walls"]) + " |")
    L += ["", HISTORY]
    return "\n".join(L) + "\n"


HISTORY = """## History (committed numbers of earlier code, for comparison)

| path (commit) | paper SGA, solver wall [s] | one `Statics.solve` [ms] | `evaluate_batch` / design [ms] | load |
|---|---|---|---|---|
| cvxpy `Problem.solve` per posture (1a29da0) | 195.5 (239 at another time) | 3.78 | 4.31 | 3.5-3.6 |
| direct.py: Clarabel on cvxpy's private data (54b22fd) | **18.4** (21.4 process), CPU 20 | 0.75 | 0.54 | 3.4-4.9 |

The direct.py numbers are those push.md had at 54b22fd (LP with cp.abs replaced by two rows: 18
variables instead of 50). Their answers: all four backends within 1.2e-8 N of 179.688311 N.

## The optimal posture set is not unique

With the contact points fixed in the world, balance, friction and CoP depend on the posture only
through the COG's x, and in this box the torque limits never bind at the optimum, so
P*(Px, Pz, Ry) = min(73.37 + 733.73 Px [N, Px in m], 179.688 N): CoP-bound below the knee at
Px = 0.144896 m, friction-bound above it. The optimum is the slab Px in [0.14490, 0.15] m times
every reachable (Pz, Ry): the backends' answers lie anywhere in it (checked at 54b22fd's parent
code; the LP is the same program).
"""


if __name__ == "__main__":
    main()
