"""The trajectories of the reproduce report (case 3; the paper's Section III.2, Figs. 7 and 11),
planned here and recorded for the report (report/trajectory.py writes their files and says them).

    straight(problem, target)        from the initial design to the target (the case's optimum)
                                     along the straight line, the trajectory package's default
                                     velocity profile (trapezoid, 4 s) and step (0.2 s)
    via_point(problem, target)       the line's midpoint with Pz raised by VIA_LIFT_M, clipped to
                                     the design bounds
    through_via(problem, target, v)  the same motion through the via point v: the cubic spline
                                     through start, v and target (one parabola), timed by its arc
                                     length (the paper's eq. 9)
    record(kind, problem, traj, ...) the numbers the report says of a trajectory (JSON-ready,
                                     results.json's ``trajectories``); ``failed(kind, note)``
                                     when none could be planned or written
"""

from __future__ import annotations

import numpy as np

from ..problem.views import design_dict
from ..trajectory.plan import plan_trajectory
from ..trajectory.profiles import DEFAULT_DT_S, make_profile

VIA_LIFT_M = 0.03  # the via point: the straight line's midpoint, Pz raised by this (0.05 m loses the arms' reach)
FOLDERS = {"straight": "trajectory", "via": "trajectory-via"}  # each kind's folder beside the case report


def straight(problem, target_design):
    return plan_trajectory(problem, target_design, make_profile("trapezoid"), DEFAULT_DT_S,
                           start_design=problem.initial_design)


def via_point(problem, target_design) -> np.ndarray:
    start = problem.initial_design
    via = 0.5 * (start + target_design)
    names = [v.name for v in problem.design]
    if "Pz" in names:
        via[names.index("Pz")] += VIA_LIFT_M
    return np.clip(via, problem.lower, problem.upper)  # a via point within the design bounds, as --via checks


def through_via(problem, target_design, via):
    return plan_trajectory(problem, target_design, make_profile("trapezoid"), DEFAULT_DT_S,
                           start_design=problem.initial_design, via=[via])


def steps_not_ok(traj) -> int:
    return sum(1 for s in traj.status if s != "ok")


def record(kind: str, problem, traj, files: list[str], target_label: str = "", via=None) -> dict:
    """What the report says of one trajectory written into FOLDERS[kind] with ``files``.

    straight: profile name, duration [s], steps, step [s], path length [m], peak speed [m/s], the
    steps not ok and the first issue's message; via: the via design (file units), the lift [m],
    path length, the via point's time [s], the largest design error there (SI) and the velocity
    jump there (m/s, rad/s)."""
    out = {"kind": kind, "folder": FOLDERS[kind], "ok": True, "files": list(files),
           "path_length_m": float(traj.path_length_m), "steps": int(traj.n_steps), "steps_not_ok": steps_not_ok(traj)}
    if kind == "straight":
        p = traj.profile
        out.update(target_label=target_label, profile=p.name, duration_s=float(p.duration_s), dt_s=DEFAULT_DT_S,
                   peak_speed_m_s=float(traj.speed_m_s.max()),
                   first_issue=traj.issues[0]["message"] if traj.issues else None)
        return out
    k = traj.via_steps[0]
    out.update(lift_m=VIA_LIFT_M, via_design=design_dict(problem, via), via_at_s=float(traj.t_s[k]),
               via_error_si=float(abs(traj.design[k] - via).max()),
               velocity_jump_si=float(traj.path.rate_jumps()[0] * traj.ds_dt[k]))
    return out


def failed(kind: str, note: str, folder: bool = True) -> dict:
    """A trajectory that could not be planned or written (folder False: none was attempted)."""
    return {"kind": kind, "folder": FOLDERS[kind] if folder else None, "ok": False, "note": note}
