"""``posture-opt trajectory PROBLEM (--to RESULT.json | --pose Px=..,Pz=..,Ry=..) --out DIR``.

Moves the body from the problem's initial pose (or ``--start``) to the target along a straight
line with a velocity profile (the paper's Section III.2) and writes into DIR: trajectory.csv,
summary.json, profile/snapshots/joints figures (PNG and SVG) and side_view.gif. DIR is replaced
atomically (written beside it, then renamed into place).

Exit status: 0 every step reachable within the torque limits; 3 some step is not (each one
reported with its time, limb or joint and value; everything computed is still written, the
steps marked in the CSV's ``status`` column and in summary.json); 2 bad input.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..problem import load_problem
from ..trajectory.io import atomic_dir, summary_dict, write_csv, write_json
from ..trajectory.plan import plan_trajectory
from ..trajectory.profiles import (DEFAULT_ACCEL_SHARE, DEFAULT_DT_S, DEFAULT_DURATION_S, PROFILES, make_profile)
from .common import parse_pose_arg

MAX_ISSUE_LINES = 12


def register(sub) -> None:
    p = sub.add_parser("trajectory", help="straight-line trajectory from the initial posture to a target, with figures")
    p.add_argument("problem", help="problem YAML file")
    target = p.add_mutually_exclusive_group(required=True)
    target.add_argument("--to", metavar="RESULT.json", help="target: the design of a `solve --json` output")
    target.add_argument("--pose", help="target design values, e.g. Px=0.03,Pz=0.61,Ry=-1 (m, deg)")
    p.add_argument("--start", help="start design values (default: the problem's initial pose)")
    p.add_argument("--profile", default="trapezoid", choices=PROFILES, help="velocity profile (default trapezoid)")
    p.add_argument("--duration", type=float, default=DEFAULT_DURATION_S, help="duration [s] (default 4)")
    p.add_argument("--dt", type=float, default=DEFAULT_DT_S, help="time step [s] (default 0.2)")
    p.add_argument("--accel-share", type=float, default=DEFAULT_ACCEL_SHARE,
                   help="trapezoid: share of the duration spent accelerating, and decelerating (default 0.25)")
    p.add_argument("--no-figures", action="store_true", help="write the CSV and summary only")
    p.add_argument("--out", required=True, help="output directory (replaced)")
    p.set_defaults(func=run)


def design_from_result(problem, path: str) -> np.ndarray:
    """The design (SI) of a ``solve --json`` file: its "design" maps report names to file units."""
    try:
        with open(path) as fh:
            doc = json.load(fh)
    except OSError as exc:
        raise InputError(path, "", "a readable `solve --json` output", str(exc)) from None
    except json.JSONDecodeError as exc:
        raise InputError(path, "", "JSON (a `solve --json` output)", f"invalid JSON: {exc.msg}", exc.lineno) from None
    design = doc.get("design") if isinstance(doc, dict) else None
    if not isinstance(design, dict):
        status = doc.get("status") if isinstance(doc, dict) else None
        raise InputError(path, "design", "a design object (a result that found a posture)",
                         f"{design!r}" + (f" (status {status})" if status else ""))
    out = []
    for v in problem.design:
        if v.report_name not in design:
            raise InputError(path, f"design.{v.report_name}", f"a value for each design variable of {problem.name}",
                             f"keys {sorted(design)}")
        value = design[v.report_name]
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(path, f"design.{v.report_name}", "a finite number", repr(value))
        lo, hi = v.to_file_units(v.lower), v.to_file_units(v.upper)
        if not lo - 1e-9 <= value <= hi + 1e-9:
            raise InputError(path, f"design.{v.report_name}", f"a value within [{lo:g}, {hi:g}] {v.unit}", f"{value:g}")
        out.append(math.radians(value) if v.unit == "deg" else float(value))
    return np.array(out)


def run(args) -> int:
    problem = load_problem(args.problem)
    target = design_from_result(problem, args.to) if args.to else parse_pose_arg(problem, args.pose)
    start = parse_pose_arg(problem, args.start) if getattr(args, "start", None) else problem.initial_design
    profile = make_profile(args.profile, args.duration, getattr(args, "accel_share", DEFAULT_ACCEL_SHARE))
    traj = plan_trajectory(problem, target, profile, args.dt, start_design=start)

    out = Path(args.out)
    with atomic_dir(out) as tmp:
        files = ["trajectory.csv"]
        write_csv(tmp / "trajectory.csv", problem, traj)
        if not getattr(args, "no_figures", False):
            from ..trajectory.figures import write_figures

            files += write_figures(tmp, problem, traj)
        files.append("summary.json")
        write_json(tmp / "summary.json", summary_dict(problem, traj, start, target, files))

    print(render_text(problem, traj, out))
    if traj.issues:
        for issue in traj.issues[:MAX_ISSUE_LINES]:
            print(f"error: {args.problem}: {issue['message']}", file=sys.stderr)
        if len(traj.issues) > MAX_ISSUE_LINES:
            print(f"error: ... {len(traj.issues) - MAX_ISSUE_LINES} more (summary.json lists them all)",
                  file=sys.stderr)
        bad = sum(1 for s in traj.status if s != "ok")
        print(f"error: {bad} of {traj.n_steps} steps unreachable or over a torque limit; written, marked, to {out}",
              file=sys.stderr)
        return 3
    return 0


def render_text(problem, traj, out) -> str:
    def dd(d):
        return ", ".join(f"{v.report_name}={v.to_file_units(x):.6g}" for v, x in zip(problem.design, d))

    p = traj.profile
    ok = traj.ok_steps
    m = traj.metrics
    if not ok.any():
        return "\n".join([f"problem {problem.name}: trajectory {dd(traj.design[0])} -> {dd(traj.design[-1])}",
                          f"no step of {traj.n_steps} is ok; written to {out}"])
    return "\n".join([
        f"problem {problem.name}: trajectory {dd(traj.design[0])} -> {dd(traj.design[-1])}",
        f"profile {p.name}" + (f" (acceleration share {p.accel_share:g})" if p.accel_share is not None else "")
        + f", {p.duration_s:g} s, {traj.n_steps} steps; path length {traj.path_length_m:.4f} m, "
          f"peak speed {traj.speed_m_s.max():.4f} m/s, "
          f"peak joint speed {np.degrees(np.abs(traj.q_dot[ok]).max()):.3f} deg/s",
        f"over the ok steps: max closure residual {traj.closure_max[ok].max():.2e}, minimum remaining torque "
        f"{m[ok, 2].min():.2f} Nm (start {m[0, 2]:.2f}, end {m[-1, 2]:.2f})",
        f"steps ok: {sum(s == 'ok' for s in traj.status)} of {traj.n_steps}; written to {out}",
    ])
