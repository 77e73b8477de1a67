"""The numerical IK (model/ik_numeric.py): failure rate and time per pose, against the planar IK.

    python benchmarks/bench_ik.py [--out reports/bench/ik.md] [--reps 5] [--n 10000]

Problems: paper-case1 (planar IK) and paper-case1-numerical-ik (the same, ik: numerical) on the
paper robot; humanoid24-lean (tests/reference/: the paper robot with 6-DOF arms, body rolling and
yawing, numerical only); g1-stance (tests/reference/: the Unitree G1 of example-robot-data, waist and
wrist yaws locked, body in x, z, roll, pitch, yaw); and every problems/*.yaml on the G1.

Failure rate. Paper robot: the poses of random designs in a box wider than Table 3's (Px -0.05..0.2 m,
Pz 0.55..0.85 m, Ry -25..25 deg) that the planar IK reaches within the joint limits are the reachable
ones; a failure is a reachable pose the numerical IK does not close to the problem's tolerance
within the limits, and a false success one it closes that the planar IK says is not reachable.
Other robots (no analytic answer): random designs in the problem's box; a pose the mapped IK does
not close is re-solved by the slow continuation of the seed search (ik_numeric.solve_seed, from
the initial posture's angles); a failure is a pose that continuation closes within the limits.
Where the IK reports success, the closure residual at its q (the ``closure`` Function) is
reported: it must be within the tolerance.

Time per pose: the ``ik`` Function over N poses, through fastcall's buffers interpreted and
compiled (C), best of --reps, methods interleaved in each repetition, after a warm-up (compilation
reported apart); interpreted and compiled outputs are checked bit for bit.
"""

from __future__ import annotations

import argparse
import platform
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from posture_opt.numerics.fastcall import compiled_batch, interpreted_batch  # noqa: E402
from posture_opt.model import ik_numeric  # noqa: E402
from posture_opt.problem.build import load_problem  # noqa: E402

PAPER = ("problems/paper-case1.yaml", "problems/paper-case1-numerical-ik.yaml")
OTHERS = ("tests/reference/humanoid24-lean.yaml", "tests/reference/g1-stance.yaml")
WIDE_LO, WIDE_HI = np.array([-0.05, 0.55, np.radians(-25)]), np.array([0.2, 0.85, np.radians(25)])


def g1_problems() -> list[str]:
    out = []
    for path in sorted((ROOT / "problems").glob("*.yaml")):
        text = path.read_text()
        if "robots/g1" in text:
            out.append(str(path.relative_to(ROOT)))
    return out


def poses_of(problem, D) -> np.ndarray:
    return np.array([problem.pose_of(d) for d in D])


def ik_verdict(problem, out) -> np.ndarray:
    """(N,) the IK closed every contact (reach within the tolerance) within the joint limits."""
    tol = problem.tolerance
    if problem.ik_method == "numerical":
        reach = np.all(-out["reach_margin"] <= tol, axis=1)
    else:
        reach = np.all(out["reach_margin"] >= -tol, axis=1) & np.all(np.abs(out["lateral_error_m"]) <= tol, axis=1)
    return reach & np.all(out["limit_excess_rad"] <= tol, axis=1)


def closure_max(problem, poses, q) -> np.ndarray:
    fn = problem.f("closure").map(poses.shape[0])
    return np.max(np.abs(np.array(fn(poses.T, q.T))), axis=0)


def same_bits(a: dict, b: dict) -> bool:
    return all(np.array_equal(np.asarray(a[k]).view(np.uint64), np.asarray(b[k]).view(np.uint64)) for k in a)


def timings(problem, poses, reps):
    fn = problem.f("ik")
    interp = interpreted_batch(fn)
    comp = compiled_batch(fn)  # built (or loaded from the disk cache) in the failure-rate section
    a, b = interp(pose=poses), comp(pose=poses)
    best = {"interpreted": np.inf, "compiled": np.inf}
    for _ in range(reps):
        for name, caller in (("interpreted", interp), ("compiled", comp)):
            t = time.perf_counter()
            caller(pose=poses)
            best[name] = min(best[name], time.perf_counter() - t)
    return {k: v / poses.shape[0] for k, v in best.items()}, same_bits(a, b), comp.compiled


def paper_rates(planar, numeric, n, rng):
    D = WIDE_LO + rng.random((n, 3)) * (WIDE_HI - WIDE_LO)
    poses = poses_of(planar, D)
    a = compiled_batch(planar.f("ik"))(pose=poses)
    b = compiled_batch(numeric.f("ik"))(pose=poses)
    ok_a, ok_b = ik_verdict(planar, a), ik_verdict(numeric, b)
    res = closure_max(numeric, poses[ok_b], b["q"][ok_b]) if ok_b.any() else np.zeros(0)
    return {"poses": n, "reachable": int(ok_a.sum()), "failures": int((ok_a & ~ok_b).sum()),
            "false successes": int((ok_b & ~ok_a).sum()),
            "max |q - q_planar| [rad]": float(np.max(np.abs(a["q"][ok_a & ok_b] - b["q"][ok_a & ok_b]))),
            "max closure residual where closed": float(res.max(initial=0.0))}


def other_rates(problem, n, rng, n_check):
    D = problem.lower + rng.random((n, problem.n_design)) * (problem.upper - problem.lower)
    poses = poses_of(problem, D)
    b = compiled_batch(problem.f("ik"))(pose=poses)
    ok = ik_verdict(problem, b)
    res = closure_max(problem, poses[ok], b["q"][ok]) if ok.any() else np.zeros(0)
    setup = problem.ik
    targets = {t.name: (t.position_m, t.R_world) for t in problem.contacts}
    failed = np.flatnonzero(~ok)[:n_check]
    closed_by_continuation = 0
    for k in failed:
        q, open_contacts = ik_numeric.solve_seed(problem.robot, setup.chains, poses[k], targets, setup.q_fix,
                                                 setup.seed_q, problem.tolerance)
        excess = [max(lim[0] - q[j.index], q[j.index] - lim[1]) for j in problem.robot.joints
                  if (lim := j.limits_rad) is not None and j.index not in setup.locked]
        if not open_contacts and max(excess, default=0.0) <= problem.tolerance:
            closed_by_continuation += 1
    share = closed_by_continuation / max(len(failed), 1)
    return {"poses": n, "closed by the IK": int(ok.sum()), "not closed": int((~ok).sum()),
            "not closed, re-solved": len(failed), "of these closed by the continuation (failures)":
            closed_by_continuation, "estimated failure rate": share * float((~ok).mean()),
            "max closure residual where closed": float(res.max(initial=0.0))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "ik.md"))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--check", type=int, default=200, help="not-closed poses re-solved by the continuation")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    uptime0 = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    lines = ["# The numerical IK: failure rate and time per pose (model/ik_numeric.py)", "",
             f"`python benchmarks/bench_ik.py --n {args.n} --reps {args.reps} --check {args.check}`, "
             f"{time.strftime('%Y-%m-%d %H:%M')}. "
             f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
             f"CasADi {ca.__version__}, numpy {np.__version__}. LM: {ik_numeric.ITERATIONS} steps per chain, "
             "unrolled. `uptime` at start: `" + uptime0 + "`.", ""]
    planar, numeric = (load_problem(ROOT / p) for p in PAPER)
    others = [load_problem(ROOT / p) for p in OTHERS + tuple(g1_problems())]

    lines += ["## Failure rate", "", "### paper robot (reachability from the analytic planar IK)", ""]
    for k, v in paper_rates(planar, numeric, args.n, rng).items():
        lines.append(f"- {k}: {v:.3g}" if isinstance(v, float) else f"- {k}: {v}")
    for p in others:
        lines += ["", f"### {p.name} ({p.robot.name}, {p.ik_method} IK, design {[v.name for v in p.design]})", ""]
        for k, v in other_rates(p, args.n, rng, args.check).items():
            lines.append(f"- {k}: {v:.3g}" if isinstance(v, float) else f"- {k}: {v}")

    lines += ["", "Other robots: a pose neither the mapped IK nor the continuation closes is counted unreachable, so "
              "their failure rate is an estimate (no analytic answer says which poses are reachable).", ""]
    lines += ["", f"## Time per pose: the `ik` Function over {args.n:,} poses (best of {args.reps}, interleaved)", "",
              "| problem | IK | interpreted [us/pose] | compiled [us/pose] | bit-identical |",
              "|---|---|---:|---:|---|"]
    for p in (planar, numeric, *others):
        D = p.lower + rng.random((args.n, p.n_design)) * (p.upper - p.lower)
        per, same, compiled = timings(p, poses_of(p, D), args.reps)
        lines.append(f"| {p.name} | {p.ik_method} | {per['interpreted'] * 1e6:.2f} | "
                     f"{per['compiled'] * 1e6:.2f}{'' if compiled else ' (not compiled)'} | "
                     f"{'yes' if same else 'NO'} |")
    uptime1 = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    lines += ["", "`uptime` at end: `" + uptime1 + "`. The machine is shared (2 cores): times are the best of the "
              "repetitions; the compile time depends on the load and is cached on disk after the first run.", ""]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
