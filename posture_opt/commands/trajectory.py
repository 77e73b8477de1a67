"""``posture-opt trajectory PROBLEM (--to RESULT.json [--solver NAME] | --pose P) [--via P ...] --out DIR``.

P: design values such as ``Px=0.03,Pz=0.61,Ry=-1`` (m, deg).

Moves the body from the problem's initial pose (or ``--start``) to the target along a straight
line with a velocity profile (the paper's Section III.2), or with ``--via Px=..,Pz=..,Ry=..``
(repeatable, in order; file units, within the design bounds like --pose) along the cubic spline
through the via points timed by its arc length (the paper's eq. 9; ``posture_opt.trajectory.via``),
with continuous velocity at each via point. The target is a ``solve --out``/``--json`` result.json,
or a ``compare`` results.json with ``--solver NAME`` choosing its result (default: the comparison's
best solver). Writes into DIR: trajectory.csv, the ROS-shaped joint states (joint_states.json,
joint_states.csv, joint_trajectory.json: ``posture_opt.trajectory.exports``), summary.json,
profile/snapshots/joints figures (PNG and SVG) and side_view.gif. DIR is replaced
atomically (``posture_opt.report.atomic``: staged beside it, then renamed into place), and only
when it is new, empty or an earlier posture-opt output (its marker file); a folder of other files,
the working folder or one containing it is refused before any planning. The time step is capped
at ``MAX_STEPS`` steps over the duration.

Exit status: 0 every step reachable within the torque limits (and, with via points, within the
design bounds); 3 some step is not (each one
reported with its time, limb or joint and value; everything computed is still written, the
steps marked in the CSV's ``status`` column and in summary.json); 2 bad input.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from pathlib import Path

from ..errors import InputError
from ..trajectory.defaults import DEFAULT_ACCEL_SHARE, DEFAULT_DT_S, DEFAULT_DURATION_S, MAX_STEPS, PROFILES
from .common import parse_pose_arg

# numpy, the problem (casadi) and the planner are imported inside the functions, so that
# ``posture-opt --help`` does not load them.

MAX_ISSUE_LINES = 12


def register(sub) -> None:
    p = sub.add_parser("trajectory", help="straight-line trajectory from the initial posture to a target, with figures")
    p.add_argument("problem", help="problem YAML file")
    target = p.add_mutually_exclusive_group(required=True)
    target.add_argument("--to", metavar="RESULT.json",
                        help="target: the design of a `solve --out`/`--json` result of this problem, or of a `compare` "
                        "results.json (see --solver); status optimal or feasible")
    target.add_argument("--pose", help="target design values, e.g. Px=0.03,Pz=0.61,Ry=-1 (m, deg)")
    p.add_argument("--solver", metavar="NAME",
                   help="with --to a compare results.json: the solver whose result to go to (default: the best)")
    p.add_argument("--via", action="append", metavar="Px=..,Pz=..,Ry=..",
                   help="a via point (m, deg; repeatable, in order): the path is the cubic spline through them, "
                   "timed by its arc length (eq. 9), velocity continuous at each")
    p.add_argument("--start", help="start design values (default: the problem's initial pose)")
    p.add_argument("--profile", default="trapezoid", choices=PROFILES, help="velocity profile (default trapezoid)")
    p.add_argument("--duration", type=float, default=DEFAULT_DURATION_S, help="duration [s] (default 4)")
    p.add_argument("--dt", type=float, default=DEFAULT_DT_S,
                   help=f"time step [s] (default 0.2; at most {MAX_STEPS} steps over the duration)")
    p.add_argument("--accel-share", type=float, default=DEFAULT_ACCEL_SHARE,
                   help="trapezoid: share of the duration spent accelerating, and decelerating (default 0.25)")
    p.add_argument("--no-figures", action="store_true", help="write the CSV and summary only")
    p.add_argument("--out", required=True,
                   help="output directory: new, empty or an earlier trajectory/report output (replaced as a whole)")
    p.set_defaults(func=run)


TARGET_STATUSES = ("optimal", "feasible")  # a result that found an admissible posture


def design_from_result(problem, path: str, solver: str | None = None):
    """The design (SI) of a ``solve --json``/``--out`` result or of one result of a ``compare`` results.json.

    A result's "design" maps report names to file units. A compare file ({"problem", "results":
    [per-solver results], "comparison": {"best_solver", ...}}) gives the result of ``solver``, by
    default its best solver's; a name it does not hold is an InputError listing the solvers it has.
    For a single result, ``solver`` (when given) must be its "solver". The result must be of this
    problem ("problem" equal to its name), with a status in TARGET_STATUSES and exactly the
    problem's design variables, each finite and within its bounds; anything else is an InputError
    naming the file and the key.
    """
    doc = _load_result_json(path)
    where = ""
    if isinstance(doc, dict) and "results" in doc:
        if doc.get("problem") != problem.name:
            raise InputError(path, "problem", f"a comparison of problem {problem.name!r} ({problem.path})",
                             repr(doc.get("problem")) if "problem" in doc else "no problem key")
        doc, where = _pick_result(path, doc, solver)
    elif solver is not None and isinstance(doc, dict) and doc.get("solver") != solver:
        raise InputError(path, "solver", f"a result of solver {solver!r} (--solver)",
                         repr(doc.get("solver")) if "solver" in doc else "no solver key")
    return _design_of(problem, path, doc, where)


def _pick_result(path: str, doc: dict, solver: str | None) -> tuple[dict, str]:
    """(the chosen per-solver result, its key prefix) of a compare results.json."""
    results = doc["results"]
    if not isinstance(results, list) or not all(isinstance(r, dict) for r in results):
        raise InputError(path, "results", "a list of per-solver result objects (a `compare` results.json)",
                         type(results).__name__)
    names = [r.get("solver") for r in results]
    listing = ", ".join(f"{n} ({r.get('status')})" for n, r in zip(names, results)) or "none"
    if solver is None:
        comparison = doc.get("comparison")
        solver = comparison.get("best_solver") if isinstance(comparison, dict) else None
        if solver is None:
            raise InputError(path, "comparison.best_solver",
                             f"a comparison with a best solver, or --solver NAME: one of {listing}",
                             "none (no solver found an admissible posture)")
    if solver not in names:
        raise InputError("command line", "--solver", f"a solver of {path}: one of {listing}", repr(solver))
    i = names.index(solver)
    return results[i], f"results[{i}]."


def _load_result_json(path: str):
    from ..config.jsonio import load_json

    doc = load_json(path, "a `solve --json` output or a `compare` results.json")
    if not isinstance(doc, dict):
        raise InputError(path, "", "a JSON object (a `solve --json` output)", type(doc).__name__)
    return doc


def _design_of(problem, path: str, doc: dict, where: str):
    """The checked design (SI) of one result object; ``where`` prefixes its keys in messages."""
    if doc.get("problem") != problem.name:
        raise InputError(path, f"{where}problem", f"a result of problem {problem.name!r} ({problem.path})",
                         repr(doc.get("problem")) if "problem" in doc else "no problem key")
    status = doc.get("status")
    if status not in TARGET_STATUSES:
        raise InputError(path, f"{where}status",
                         f"one of {list(TARGET_STATUSES)} (a result that found an admissible posture)",
                         repr(status) if "status" in doc else "no status key")
    design = doc.get("design")
    if not isinstance(design, dict):
        raise InputError(path, f"{where}design", "a design object (a result that found a posture)",
                         f"{design!r} (status {status})")
    names = [v.report_name for v in problem.design]
    unknown = sorted(set(design) - set(names))
    if unknown:
        raise InputError(path, f"{where}design.{unknown[0]}", f"only the design variables of {problem.name}: {names}",
                         f"unknown key{'s' if len(unknown) > 1 else ''} {unknown}")
    out = []
    for v in problem.design:
        key = f"{where}design.{v.report_name}"
        if v.report_name not in design:
            raise InputError(path, key, f"a value for each design variable of {problem.name}",
                             f"keys {sorted(design)}")
        value = design[v.report_name]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(path, key, "a finite number", repr(value))
        lo, hi = v.to_file_units(v.lower), v.to_file_units(v.upper)
        if not lo - 1e-9 <= value <= hi + 1e-9:
            raise InputError(path, key, f"a value within [{lo:g}, {hi:g}] {v.unit}", f"{value:g}")
        out.append(float(value))
    from ..problem.views import design_from_file_units

    return design_from_file_units(problem, out)


def parse_via_args(problem, texts) -> list:
    """The --via points (SI design vectors, in order), each parsed and bounds-checked as --pose is.

    Unnamed design variables of a via point keep their initial values, as with --pose.
    """
    texts = list(texts or [])
    out = []
    for n, text in enumerate(texts, 1):
        try:
            out.append(parse_pose_arg(problem, text))
        except InputError as exc:
            name = "--via" if len(texts) == 1 else f"--via #{n}"
            raise dataclasses.replace(exc, key=exc.key.replace("--pose", name, 1)) from None
    return out


def check_out_dir(out) -> None:
    """Refuse an output folder that is the working folder or contains it (it would be swapped away
    under the running process); the rest (a file, a folder of other files) ``prepare_stage`` refuses."""
    here = Path.cwd()
    target = Path(os.path.abspath(Path(out).expanduser()))
    if target == here or target in here.parents:
        raise InputError("command line", "--out",
                         "a folder to (re)place that is not the working folder nor contains it",
                         f"{out!r} is {'the working folder' if target == here else 'a parent of the working folder'}")


def run(args) -> int:
    from ..problem.build import load_problem
    from ..report.atomic import atomic_dir, prepare_stage
    from ..report.trajectory_files import write_outputs
    from ..trajectory.plan import plan_trajectory
    from ..trajectory.profiles import make_profile, time_grid

    problem = load_problem(args.problem)
    solver = getattr(args, "solver", None)
    if solver is not None and not args.to:
        raise InputError("command line", "--solver", "--to RESULT.json (a compare results.json) beside it",
                         "--pose")
    target = design_from_result(problem, args.to, solver) if args.to else parse_pose_arg(problem, args.pose)
    start = parse_pose_arg(problem, args.start) if getattr(args, "start", None) else problem.initial_design
    via = parse_via_args(problem, getattr(args, "via", None))
    profile = make_profile(args.profile, args.duration, getattr(args, "accel_share", DEFAULT_ACCEL_SHARE))
    time_grid(profile.duration_s, args.dt)  # the step and its count, before the output folder is touched
    check_out_dir(args.out)
    stage = prepare_stage(args.out)  # refuses a folder of other files: before any planning

    with atomic_dir(args.out, stage) as tmp:
        traj = plan_trajectory(problem, target, profile, args.dt, start_design=start, via=via)
        write_outputs(tmp, problem, traj, start, target, figures=not getattr(args, "no_figures", False))

    out = Path(args.out)
    print(render_text(problem, traj, out))
    if traj.issues:
        for issue in traj.issues[:MAX_ISSUE_LINES]:
            print(f"error: {args.problem}: {issue['message']}", file=sys.stderr)
        if len(traj.issues) > MAX_ISSUE_LINES:
            print(f"error: ... {len(traj.issues) - MAX_ISSUE_LINES} more (summary.json lists them all)",
                  file=sys.stderr)
        bad = sum(1 for s in traj.status if s != "ok")
        what = "unreachable, over a torque limit or outside the design bounds" if via else \
            "unreachable or over a torque limit"
        print(f"error: {bad} of {traj.n_steps} steps {what}; written, marked, to {out}", file=sys.stderr)
        return 3
    return 0


def render_text(problem, traj, out) -> str:
    import numpy as np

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
        *_via_lines(problem, traj),
        f"steps ok: {sum(s == 'ok' for s in traj.status)} of {traj.n_steps}; written to {out}",
    ])


def _via_lines(problem, traj) -> list[str]:
    if traj.via_design is None:
        return []
    jumps = traj.path.rate_jumps()
    lines = []
    for n, (via, k) in enumerate(zip(traj.via_design, traj.via_steps)):
        where = ", ".join(f"{v.report_name}={v.to_file_units(x):.6g}" for v, x in zip(problem.design, via))
        lines.append(f"via point {n + 1} ({where}) at t = {traj.t_s[k]:.4f} s (step {k}): "
                     f"off by {float(abs(traj.design[k] - via).max()):.1e} (m, rad), "
                     f"velocity jump {jumps[n] * float(traj.ds_dt[k]):.1e} (m/s, rad/s)")
    return lines
