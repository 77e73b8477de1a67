"""Figures of a trajectory (PNG + SVG) and its animated side view (GIF).

- ``profile``: speed [m/s] and distance [m] along the path against time (the paper's Fig. 7),
  the profile's closed form drawn densely, the time steps as dots, via points' times dashed.
- ``snapshots``: the side view every 0.8 s on one canvas, one panel a snapshot (Fig. 11), the
  start posture faded in every panel for reference.
- ``joints``: joint angles [deg] (top row) and torque ratios |tau| / tau_max [%] (bottom row)
  against time, one column a limb; joints at zero throughout are left out (named in the note).
- ``side_view.gif``: the side view at real time, a frame every step (1 / dt frames a second)
  or, for small steps, every few steps (``gif_frames``): a frame lasts at least GIF_MIN_FRAME_S (GIF
  delays are whole centiseconds, and viewers slow shorter ones down) and there are at most
  about GIF_MAX_FRAMES frames, the last step always shown; GIF_DPI pixels an inch, one palette of
  GIF_COLORS colours, the still parts drawn once (``write_gif``).
Time steps are drawn as dots up to MAX_MARKED_STEPS steps, as plain lines beyond.
PNG (and SVG when asked) go through ``posture_opt.plotting.save.save_figure``: a re-run writes the same bytes.
Steps with problems (status not "ok") are marked in red.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .save import save_figure
from .side_view import add_legend, draw_forces, draw_posture, draw_scene, force_note, legend_handles

BAD = "tab:red"
GIF_MIN_FRAME_S = 0.04  # 25 frames a second at most
GIF_MAX_FRAMES = 250
GIF_DPI = 80  # 528 x 400 pixels: the 7-point labels stay legible
GIF_COLORS = 64  # one palette for every frame; the figure has a few colours and their antialiased edges
MAX_MARKED_STEPS = 101  # more steps: lines without a dot per step (files stay small)


def gif_frames(traj) -> tuple[list[int], float]:
    """(step indices drawn, seconds a frame): every ``stride``-th step and the last one."""
    n = traj.n_steps
    dt = float(traj.t_s[1] - traj.t_s[0]) if n > 1 else 1.0
    stride = max(1, math.ceil(GIF_MIN_FRAME_S / dt - 1e-9), math.ceil((n - 1) / (GIF_MAX_FRAMES - 1)))
    idx = list(range(0, n, stride))
    if idx[-1] != n - 1:
        idx.append(n - 1)
    return idx, stride * dt


def _dots(traj) -> str:
    return "o" if traj.n_steps <= MAX_MARKED_STEPS else ""


def _bad_spans(traj):
    """(t0, t1) [s] of each run of consecutive steps that are not ok, widened by half a step."""
    spans, t = [], traj.t_s
    half = 0.5 * (t[1] - t[0]) if len(t) > 1 else 0.0
    k = 0
    while k < len(t):
        if traj.status[k] == "ok":
            k += 1
            continue
        k0 = k
        while k + 1 < len(t) and traj.status[k + 1] != "ok":
            k += 1
        spans.append((max(t[0], t[k0] - half), min(t[-1], t[k] + half)))
        k += 1
    return spans


def _shade_bad(ax, traj):
    for n, (t0, t1) in enumerate(_bad_spans(traj)):
        ax.axvspan(t0, t1, color=BAD, alpha=0.12, lw=0, label="step not ok" if n == 0 else None)


def short_status(status: str) -> str:
    """'unreachable:right_leg;unreachable:left_leg' -> 'unreachable: right_leg, left_leg' (one line a kind)."""
    if status == "ok":
        return "ok"
    kinds: dict = {}
    for mark in status.split(";"):
        kind, _, what = mark.partition(":")
        kinds.setdefault(kind, []).append(what)
    return "\n".join(f"{kind.replace('_', ' ')}: {', '.join(w)}" for kind, w in kinds.items())


def _title(problem, traj) -> str:
    p = traj.profile
    share = f", acceleration share {p.accel_share:g}" if p.accel_share is not None else ""
    return f"{problem.name}: {p.name} profile{share}, T = {p.duration_s:g} s, path length {traj.path_length_m:.4f} m"


def figure_profile(problem, traj) -> Figure:
    fig = Figure(figsize=(8.0, 3.6), layout="constrained")
    ax_v, ax_d = fig.subplots(1, 2)
    t = np.linspace(0.0, traj.profile.duration_s, 801)
    L = traj.path_length_m
    ax_v.plot(t, traj.profile.ds_dt(t) * L, "-", color="C0", label="profile")
    if _dots(traj):
        ax_v.plot(traj.t_s, traj.speed_m_s, "o", color="C0", ms=4, label="time steps")
    ax_v.set_xlabel("t [s]")
    ax_v.set_ylabel("speed [m/s]")
    ax_v.set_title("(a) velocity profile", fontsize=9)
    ax_d.plot(t, traj.profile.s(t) * L, "-", color="C1", label="profile")
    if _dots(traj):
        ax_d.plot(traj.t_s, traj.distance_m, "o", color="C1", ms=4, label="time steps")
    ax_d.axhline(L, color="0.5", lw=0.8, ls=":", label=f"path length {L:.4f} m")
    ax_d.set_xlabel("t [s]")
    ax_d.set_ylabel("distance [m]")
    ax_d.set_title("(b) distance profile", fontsize=9)
    for ax in (ax_v, ax_d):
        _shade_bad(ax, traj)
        for n, k in enumerate(traj.via_steps):  # none on the straight line
            ax.axvline(traj.t_s[k], color="C2", lw=0.9, ls="--", label="via point" if n == 0 else None)
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(fontsize=7, loc="upper left" if ax is ax_d else "lower center")
        ax.set_xlim(0, traj.profile.duration_s)
        ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    fig.suptitle(_title(problem, traj), fontsize=9)
    return fig


def _limits(problem, traj):
    xs = np.concatenate([[t.position_m[0] for t in problem.contacts], traj.pose[:, 0]])
    zs = np.concatenate([[t.position_m[2] for t in problem.contacts], traj.pose[:, 2]])
    return (xs.min() - 0.22, xs.max() + 0.2), (-0.24, zs.max() + 0.22)


def figure_snapshots(problem, traj, every_s: float = 0.8) -> Figure:
    idx = traj.snapshot_indices(every_s)
    fig = Figure(figsize=(2.1 * len(idx) + 0.6, 3.9), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(idx), sharey=True))
    xlim, zlim = _limits(problem, traj)
    last = len(idx) - 1
    for n, (ax, k) in enumerate(zip(axes, idx)):
        if k != 0:
            draw_posture(ax, problem, traj.pose[0], traj.q[0], color="0.75", alpha=0.8, forces=False, scene=False,
                         legend=False, adjustable="box", label="start" if n == last else None, lw=1.2)
        draw_posture(ax, problem, traj.pose[k], traj.q[k], color="C0", forces=False, scene=True, legend=False,
                     adjustable="box", label="posture" if n == last else None)
        draw_forces(ax, problem, labels=False)  # fixed in the world: named in the title
        ax.set_aspect("equal", adjustable="box")  # limits fixed: let the box take the aspect
        ax.set_xlim(*xlim)
        ax.set_ylim(*zlim)
        ok = traj.status[k] == "ok"
        ax.set_title(f"t = {traj.t_s[k]:.1f} s" + ("" if ok else "\n" + short_status(traj.status[k])),
                     fontsize=9 if ok else 7, color="black" if ok else BAD)
        if n:
            ax.set_ylabel("")
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3, alpha=0.5)
    fig.legend(handles=legend_handles(axes[-1]), loc="outside lower center", ncol=7, fontsize=7)
    fig.suptitle(_title(problem, traj) + f"; a snapshot every {every_s:g} s\n" + force_note(problem), fontsize=9)
    return fig


def figure_joints(problem, traj) -> Figure:
    robot = problem.robot
    ratio = 100 * np.abs(traj.tau_Nm) / problem.torque_max_Nm
    moving = np.any(np.abs(traj.q) > 1e-12, axis=0) | np.any(np.abs(traj.tau_Nm) > 1e-9, axis=0)
    limbs = [(c.limb, [i for i in c.chain]) for c in robot.contacts]
    fig = Figure(figsize=(3.0 * len(limbs), 5.6), layout="constrained")
    axes = fig.subplots(2, len(limbs), sharex=True)
    for col, (limb, chain) in enumerate(limbs):
        ax_q, ax_r = axes[0, col], axes[1, col]
        for m, i in enumerate(i for i in chain if moving[i]):
            j = robot.joints[i]
            lab = f"{j.number} {j.name}"
            ax_q.plot(traj.t_s, np.degrees(traj.q[:, i]), "-" + _dots(traj), ms=2.5, color=f"C{m}", label=lab)
            ax_r.plot(traj.t_s, ratio[:, i], "-" + _dots(traj), ms=2.5, color=f"C{m}", label=lab)
        ax_q.set_title(limb.replace("_", " "), fontsize=9)
        ax_q.set_ylabel("joint angle [deg]" if col == 0 else "")
        ax_r.set_ylabel("torque ratio |tau|/tau_max [%]" if col == 0 else "")
        ax_r.set_xlabel("t [s]")
        top = max(105.0, float(ratio[:, chain].max()) * 1.05) if np.any(ratio[:, chain] > 100) else None
        ax_r.set_ylim(0, top)
        if top is not None:
            ax_r.axhline(100, color=BAD, lw=0.8, ls="--", label="limit")
        for ax in (ax_q, ax_r):
            _shade_bad(ax, traj)
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.tick_params(labelsize=7)
        ax_q.legend(fontsize=6, loc="best")
    still = [robot.joints[i].number for i in range(robot.n_joints) if not moving[i]]
    note = f"; joints at zero angle and torque throughout (not drawn): {', '.join(map(str, still))}" if still else ""
    fig.suptitle(_title(problem, traj) + note, fontsize=8)
    return fig


def write_gif(path, problem, traj, *, dpi: int = GIF_DPI) -> int:
    """The animated side view at real time, the steps of ``gif_frames``; returns the frame count.

    The scene, forces, start posture, axes and legend are drawn once (a full Agg draw) and kept as
    the background; each frame restores it and draws only what moves (the posture, its COG path and
    the title) on top, in their z-order: one small draw a frame instead of two full ones (the
    animation writer's). Every frame is mapped without dithering onto ONE palette of at most
    GIF_COLORS colours, chosen from the first, middle and last frames (and the first not-ok one, for
    its red title), so the GIF stores one colour table and Pillow writes each frame as the rectangle
    that changed. Deterministic: a re-run writes the same bytes.
    """
    from PIL import Image

    fig = Figure(figsize=(6.6, 5.0), dpi=dpi)
    canvas = FigureCanvasAgg(fig)  # frames rendered by Agg, whatever the user's backend
    ax = fig.add_axes((0.11, 0.09, 0.62, 0.78))
    xlim, zlim = _limits(problem, traj)
    idx, frame_s = gif_frames(traj)
    note = force_note(problem)
    draw_posture(ax, problem, traj.pose[0], traj.q[0], color="0.8", forces=False, scene=False, legend=False,
                 adjustable="box", label="start", lw=1.2)
    draw_scene(ax, problem)
    draw_forces(ax, problem, labels=False)  # named in the title
    (path_line,) = ax.plot([], [], ":", color="C1", lw=1.2, label="COG path")
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, lw=0.3, alpha=0.5)
    title = ax.set_title("", fontsize=7)
    moving: list = []

    def pose_at(k):
        for artist in moving:
            artist.remove()
        before = set(ax.get_children())
        draw_posture(ax, problem, traj.pose[k], traj.q[k], color="C0", forces=False, scene=False, legend=False,
                     adjustable="box", label="posture")
        moving[:] = [a for a in ax.get_children() if a not in before]
        ax.set_xlim(*xlim)
        ax.set_ylim(*zlim)
        path_line.set_data(traj.pose[: k + 1, 0], traj.pose[: k + 1, 2])
        ok = traj.status[k] == "ok"
        title.set_text(f"{problem.name}, {traj.profile.name}: t = {traj.t_s[k]:.2f} s, s = {traj.s[k]:.3f}\n{note}"
                       + ("" if ok else "\n" + short_status(traj.status[k]).replace("\n", "; ")))
        title.set_color("black" if ok else BAD)

    pose_at(idx[0])
    add_legend(ax, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7)  # names the moving posture too
    # redrawn every frame: what moves, and what lies above it (the start posture's COG circle, ...)
    z_moving = min(a.get_zorder() for a in moving)
    legend = ax.get_legend()
    above = [a for a in ax.get_children() if a.get_zorder() >= z_moving and a not in moving
             and a is not legend and isinstance(a, (Line2D, Patch))]
    text = title.get_text()
    title.set_text("")  # positioned by the background's draw (a hidden title would be put far off)
    for artist in [path_line] + moving + above:
        artist.set_visible(False)
    canvas.draw()  # the background, laid out once (the aspect fixes the axes box here)
    background = canvas.copy_from_bbox(fig.bbox)
    title.set_text(text)
    for artist in [path_line] + moving + above:
        artist.set_visible(True)
    frames = []
    for n, k in enumerate(idx):
        if n:
            pose_at(k)
        canvas.restore_region(background)
        ax.draw_artist(path_line)  # below the postures (zorder 2)
        redrawn = set(moving + above)
        for artist in sorted((a for a in ax.get_children() if a in redrawn), key=lambda a: a.get_zorder()):
            ax.draw_artist(artist)  # in Axes.draw's order: by zorder, ties in the order added
        ax.draw_artist(title)
        frames.append(Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba()).convert("RGB"))
    sample = sorted({0, len(frames) // 2, len(frames) - 1} | {next((n for n, k in enumerate(idx)
                                                                  if traj.status[k] != "ok"), 0)})
    strip = Image.new("RGB", (frames[0].width, frames[0].height * len(sample)))
    for m, n in enumerate(sample):
        strip.paste(frames[n], (0, m * frames[0].height))
    palette = strip.quantize(colors=GIF_COLORS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    frames = [f.quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    frames[0].save(str(path), save_all=True, append_images=frames[1:], loop=0,
                   duration=int(1000 / max(1.0, 1.0 / frame_s)))  # as the animation writer rounded it
    return len(idx)


FIGURES = {"profile": figure_profile, "snapshots": figure_snapshots, "joints": figure_joints}


def write_figures(out_dir, problem, traj, stems=None, gif: bool = True) -> list[str]:
    """The figures ``stems`` (default: every one of FIGURES) as PNG (and SVG where the formats in
    force hold it; byte-stable across runs: plotting.save), and the GIF unless ``gif`` is False,
    into out_dir.

    Returns the file names written.
    """
    names = []
    for stem in FIGURES if stems is None else stems:
        names += [p.name for p in save_figure(FIGURES[stem](problem, traj), out_dir, stem, dpi=130)]
    if gif:
        write_gif(Path(out_dir) / "side_view.gif", problem, traj)
        names.append("side_view.gif")
    return names
