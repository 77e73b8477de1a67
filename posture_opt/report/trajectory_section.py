"""The case-3 trajectories of the reproduce report (the paper's Section III.2, Figs. 7 and 11).

Planned in study/trajectories.py; here their folders beside the case report are written with the
trajectory package's own writers (``write_straight``: ``trajectory/`` with its CSV, figures, GIF and
summary.json; ``write_via``: ``trajectory-via/`` with its CSV, ROS-shaped exports, the VIA_FIGURES
and summary.json), and the report's blocks and the index's note are rendered from each
trajectory's record (``Comparison.trajectories``, results.json's ``trajectories``).
"""

from __future__ import annotations

from pathlib import Path

from .doc import Figure, Heading, Para

FIGURE_CAPTIONS = {
    "profile": "Velocity and distance profiles along the straight line (the paper's Fig. 7).",
    "snapshots": "Side-view snapshots from the initial posture to the optimum (the paper's Fig. 11).",
    "joints": "Joint angles and torque ratios against time.",
}
# the via-point trajectory's figures, those its report section shows: not its joint-angle figure nor a
# GIF (the straight trajectory's are beside it)
VIA_FIGURES = {"snapshots": "Side-view snapshots through the via point.",
               "profile": "Speed and distance along the curve; the via point's time dashed."}
HEADINGS = {"straight": "Trajectory to the optimum", "via": "Trajectory through a via point"}


def write_straight(out: Path, problem, traj, target_design) -> list[str]:
    """trajectory.csv, every figure and the GIF, summary.json into out; returns the file names."""
    from ..plotting.trajectory_plots import write_figures
    from .trajectory_files import summary_dict, write_csv, write_json

    out.mkdir(parents=True, exist_ok=True)
    files = ["trajectory.csv"]
    write_csv(out / "trajectory.csv", problem, traj)
    files += write_figures(out, problem, traj)
    files.append("summary.json")
    write_json(out / "summary.json", summary_dict(problem, traj, problem.initial_design, target_design, files))
    return files


def write_via(out: Path, problem, traj, target_design) -> list[str]:
    """The trajectory package's outputs (CSV, exports, VIA_FIGURES, summary.json) into out; the names."""
    from .trajectory_files import write_outputs

    out.mkdir(parents=True, exist_ok=True)
    return write_outputs(out, problem, traj, problem.initial_design, target_design, stems=tuple(VIA_FIGURES),
                         gif=False)


def _straight_text(r: dict) -> str:
    bad = r["steps_not_ok"]
    return (f"From the initial posture to {r['target_label']} along a straight line in (Px, Pz) with Ry on the same "
            f"normalized profile: {r['profile']} profile, {r['duration_s']:g} s, {r['steps']} steps of "
            f"{r['dt_s']:g} s, path length {r['path_length_m']:.4f} m, peak speed {r['peak_speed_m_s']:.4f} m/s; "
            + (f"**{bad} step{'s' if bad > 1 else ''} unreachable or over a torque limit** (marked in the CSV"
               + (f"; first: {r['first_issue']}" if r["first_issue"] else "") + ")." if bad
               else "every step reachable within the torque limits.")
            + " Files: [trajectory.csv](trajectory/trajectory.csv), [summary.json](trajectory/summary.json).")


def _where(problem, r: dict) -> str:
    d = r["via_design"]
    return ", ".join(f"{v.name} = {d[v.report_name]:.4g} {v.unit}" for v in problem.design)


def _via_text(problem, r: dict) -> str:
    bad = r["steps_not_ok"]
    return (f"The same motion through one via point, the straight line's midpoint lifted by {r['lift_m']:g} m "
            f"({_where(problem, r)}): the cubic spline through start, via point and target (one parabola), timed by "
            f"its arc length (the paper's eq. 9), path length {r['path_length_m']:.4f} m; the via point is passed at "
            f"t = {r['via_at_s']:.3f} s (off by {r['via_error_si']:.1e}, velocity jump "
            f"{r['velocity_jump_si']:.1e}); " + (f"**{bad} step{'s' if bad > 1 else ''} not ok** (marked in the CSV)."
                                                 if bad else "every step reachable within the torque limits.")
            + " Files: [trajectory.csv](trajectory-via/trajectory.csv), joint states for ROS tools "
              "([joint_states.json](trajectory-via/joint_states.json), "
              "[joint_trajectory.json](trajectory-via/joint_trajectory.json)).")


def blocks(problem, records) -> list:
    """The report blocks of each trajectory record (none for a record without a folder)."""
    out = []
    for r in records:
        if r["folder"] is None:
            continue
        out.append(Heading(HEADINGS[r["kind"]]))
        if not r["ok"]:
            out.append(Para(r["note"]))
            continue
        straight = r["kind"] == "straight"
        out.append(Para(_straight_text(r) if straight else _via_text(problem, r)))
        captions = FIGURE_CAPTIONS if straight else VIA_FIGURES
        out += [Figure(f"{r['folder']}/{stem}", caption) for stem, caption in captions.items()
                if f"{stem}.png" in r["files"]]
        if straight and "side_view.gif" in r["files"]:
            out.append(Figure("trajectory/side_view", "The motion, animated side view.", ext="gif", svg=False))
    return out


def note(problem, r: dict) -> str:
    """The index's sentence of one trajectory record."""
    if not r["ok"]:
        return r["note"]
    bad = r["steps_not_ok"]
    if r["kind"] == "straight":
        return (f"Case 3 moves from the initial posture to {r['target_label']} in {r['duration_s']:g} s "
                f"({r['steps']} steps, {'all ok' if not bad else f'{bad} not ok'}); see "
                "[case3](case3/report.md#trajectory-to-the-optimum).")
    return (f"A second case-3 trajectory passes one via point ({_where(problem, r)}) at t = {r['via_at_s']:.2f} s "
            f"({'all steps ok' if not bad else f'{bad} steps not ok'}).")


def notes(problem, records) -> str:
    """The index's note of a case's trajectories ('' without one)."""
    return " ".join(note(problem, r) for r in records)
