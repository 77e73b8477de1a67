"""Trajectory output: ``trajectory.csv``, ``summary.json`` and (``write_outputs``) every file of a run.

The output folder itself is staged and swapped in by ``posture_opt.report.atomic`` (the one
implementation: it refuses a folder that is neither empty nor an earlier posture-opt output).

CSV columns (one row a time step; units in the header names):
``t_s, s, Px_m, ..., Ry_deg`` (the design variables, file units), ``distance_m, speed_m_s``,
``q<n>_<joint>_deg`` (18), ``qdot<n>_<joint>_deg_s`` (18), ``tau<n>_<joint>_Nm`` (18),
``ratio<n>_<joint>_pct`` (|tau| / tau_max, 18), the four metrics, ``closure_max``
(max |residual|, m and rad) and ``status`` ("ok" or what failed at that step). Numbers carry
10 significant digits; joint velocities are ``nan`` at steps the IK cannot reach.
With via points, summary.json has ``path`` (what the curve is) and ``via_points`` (each one's
design, step, time, progress, arc length, the distance of the path from it there and the jump of
dX/ds at it); without, summary.json is as it always was.
``write_outputs`` writes them all with the ROS-shaped exports (exports.py) and the figures.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from ..model.objectives import METRIC_NAMES
from ..problem.views import design_dict


def csv_header(problem) -> list[str]:
    js = problem.robot.joints
    design = [f"{v.name}_m" if v.unit == "m" else f"{v.name}_deg" for v in problem.design]
    return (["t_s", "s"] + design + ["distance_m", "speed_m_s"]
            + [f"q{j.number}_{j.name}_deg" for j in js] + [f"qdot{j.number}_{j.name}_deg_s" for j in js]
            + [f"tau{j.number}_{j.name}_Nm" for j in js] + [f"ratio{j.number}_{j.name}_pct" for j in js]
            + list(METRIC_NAMES) + ["closure_max", "status"])


def csv_rows(problem, traj) -> list[list]:
    ratio = 100 * np.abs(traj.tau_Nm) / problem.torque_max_Nm
    rows = []
    for k in range(traj.n_steps):
        design = [v.to_file_units(x) for v, x in zip(problem.design, traj.design[k])]
        nums = ([traj.t_s[k], traj.s[k]] + design + [traj.distance_m[k], traj.speed_m_s[k]]
                + list(np.degrees(traj.q[k])) + list(np.degrees(traj.q_dot[k])) + list(traj.tau_Nm[k])
                + list(ratio[k]) + list(traj.metrics[k]) + [traj.closure_max[k]])
        rows.append([f"{float(x):.10g}" for x in nums] + [traj.status[k]])
    return rows


def write_csv(path: Path, problem, traj) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(csv_header(problem))
        w.writerows(csv_rows(problem, traj))


def summary_dict(problem, traj, start_design, target_design, files: list[str]) -> dict:
    def dd(d):
        return design_dict(problem, d)

    prof = traj.profile
    return {
        "problem": problem.name,
        "ok": traj.ok,
        "profile": {"name": prof.name, "duration_s": prof.duration_s, "accel_share": prof.accel_share},
        "dt_s": float(traj.t_s[1] - traj.t_s[0]) if traj.n_steps > 1 else None,
        "steps": traj.n_steps,
        "start": dd(start_design),
        "target": dd(target_design),
        "path_length_m": traj.path_length_m,
        "peak_speed_m_s": float(np.max(traj.speed_m_s)),
        # over the steps that are ok (None when there is none)
        "max_joint_speed_deg_s": _max_ok(traj, np.degrees(np.max(np.abs(traj.q_dot), axis=1))),
        "max_closure_residual": _max_ok(traj, traj.closure_max),
        "min_remaining_torque_Nm": _max_ok(traj, -traj.metrics[:, METRIC_NAMES.index("min_remaining_torque_Nm")],
                                           sign=-1.0),
        **_via_summary(problem, traj),
        "snapshot_times_s": [float(traj.t_s[i]) for i in traj.snapshot_indices()],
        "failed_steps": sum(1 for s in traj.status if s != "ok"),
        "issues": list(traj.issues),
        "files": files,
    }


PATH_NOTE = ("cubic spline (not-a-knot) in the design space through start, via points and target, knots by chord "
             "length, timed by its arc length in position (eq. 9): the profile's distance is the distance along the "
             "curve, and the velocity is continuous at every via point")


def _via_summary(problem, traj) -> dict:
    if traj.via_design is None:
        return {}
    path, jumps = traj.path, traj.path.rate_jumps()
    rows = []
    for n, (via, k) in enumerate(zip(traj.via_design, traj.via_steps)):
        s_k = float(path.knot_progress[n + 1])
        rows.append({"design": design_dict(problem, via), "step": int(k), "time_s": float(traj.t_s[k]),
                     "progress": s_k, "arc_length_m": s_k * path.length_m,
                     "error_si": float(np.max(np.abs(traj.design[k] - via))),
                     "velocity_jump_si": float(jumps[n] * traj.ds_dt[k])})  # |X'(t_k+) - X'(t_k-)|, m/s and rad/s
    return {"path": PATH_NOTE, "via_points": rows}


def write_outputs(out_dir: Path, problem, traj, start_design, target_design, figures: bool = True,
                  stems=None, gif: bool = True) -> list[str]:
    """trajectory.csv, the exports, the figures (unless figures=False; ``stems`` and ``gif`` as
    figures.write_figures') and summary.json; returns the names."""
    from ..trajectory.exports import write_exports

    out_dir = Path(out_dir)
    files = ["trajectory.csv"]
    write_csv(out_dir / "trajectory.csv", problem, traj)
    files += write_exports(out_dir, problem, traj)
    if figures:
        from ..plotting.trajectory_plots import write_figures

        files += write_figures(out_dir, problem, traj, stems=stems, gif=gif)
    files.append("summary.json")
    write_json(out_dir / "summary.json", summary_dict(problem, traj, start_design, target_design, files))
    return files


def _max_ok(traj, values, sign: float = 1.0):
    ok = traj.ok_steps
    return float(sign * np.max(values[ok])) if ok.any() else None


def write_json(path: Path, obj) -> None:
    with open(path, "w") as fh:
        json.dump(obj, fh, indent=2, allow_nan=False)
        fh.write("\n")
