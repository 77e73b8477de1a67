"""The case-3 trajectory in the reproduce report (the paper's Section III.2, Figs. 7 and 11).

From the problem's initial design to the target design (the certified optimum of the case) along
the straight line with the trajectory package's default velocity profile (trapezoid, 4 s,
0.2 s steps). Written with that package's own CSV, summary and figure writers into
``<case folder>/trajectory/``; this module only calls them and returns the report blocks.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from .doc import Figure, Heading, Para

FIGURE_CAPTIONS = {
    "profile": "Velocity and distance profiles along the straight line (the paper's Fig. 7).",
    "snapshots": "Side-view snapshots from the initial posture to the optimum (the paper's Fig. 11).",
    "joints": "Joint angles and torque ratios against time.",
}


def write_trajectory(problem, target_design, folder, target_label: str) -> tuple[list, str]:
    """Plan and write the trajectory into folder/trajectory; returns (report blocks, one-line note).

    Never raises for a trajectory problem: a missing package or a failure becomes the note.
    """
    try:
        from ..plotting.trajectory_plots import write_figures
        from .trajectory_files import summary_dict, write_csv, write_json
        from ..trajectory.plan import plan_trajectory
        from ..trajectory.profiles import DEFAULT_DT_S, make_profile
    except ImportError as exc:  # the trajectory package is not installed in this tree
        note = f"Trajectory not written: the trajectory module is not available ({exc})."
        return [Heading("Trajectory to the optimum"), Para(note)], note
    out = Path(folder) / "trajectory"
    try:
        out.mkdir(parents=True, exist_ok=True)
        profile = make_profile("trapezoid")
        start = problem.initial_design
        traj = plan_trajectory(problem, target_design, profile, DEFAULT_DT_S, start_design=start)
        files = ["trajectory.csv"]
        write_csv(out / "trajectory.csv", problem, traj)
        files += write_figures(out, problem, traj)
        files.append("summary.json")
        write_json(out / "summary.json", summary_dict(problem, traj, start, target_design, files))
    except Exception as exc:  # reported in the report, never a lost report
        shutil.rmtree(out, ignore_errors=True)  # no half-written trajectory folder beside the note
        note = f"Trajectory failed: {type(exc).__name__}: {exc}"
        return [Heading("Trajectory to the optimum"), Para(note)], note
    bad = sum(1 for s in traj.status if s != "ok")
    p = traj.profile
    text = (f"From the initial posture to {target_label} along a straight line in (Px, Pz) with Ry on the same "
            f"normalized profile: {p.name} profile, {p.duration_s:g} s, {traj.n_steps} steps of {DEFAULT_DT_S:g} s, "
            f"path length {traj.path_length_m:.4f} m, peak speed {float(traj.speed_m_s.max()):.4f} m/s; "
            + (f"**{bad} step{'s' if bad > 1 else ''} unreachable or over a torque limit** (marked in the CSV"
               + (f"; first: {traj.issues[0]['message']}" if traj.issues else "") + ")." if bad
               else "every step reachable within the torque limits.")
            + " Files: [trajectory.csv](trajectory/trajectory.csv), [summary.json](trajectory/summary.json).")
    blocks = [Heading("Trajectory to the optimum"), Para(text)]
    for stem, caption in FIGURE_CAPTIONS.items():
        if (out / f"{stem}.png").exists():
            blocks.append(Figure(f"trajectory/{stem}", caption))
    if (out / "side_view.gif").exists():
        blocks.append(Figure("trajectory/side_view", "The motion, animated side view.", ext="gif", svg=False))
    note = (f"Case 3 moves from the initial posture to {target_label} in {p.duration_s:g} s ({traj.n_steps} steps, "
            f"{'all ok' if not bad else f'{bad} not ok'}); see [case3](case3/report.md#trajectory-to-the-optimum).")
    return blocks, note
