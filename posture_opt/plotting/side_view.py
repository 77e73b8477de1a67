"""The robot in side view: the world x-z plane, y dropped (the paper's Fig. 11 view).

Every position comes from the problem's compiled Functions, never from kinematics re-derived
here:

    joint_frames(pose, q) -> T_world_<joint>    joint frame origins (robot joint order) [m]
    fk(pose, q)           -> T_world_<contact>  contact frames (robot contact order) [m]

Drawn: the ground line z = 0, the pushed object as a hatched block starting at the palms' x,
the trunk from the hips' mean through the body frame origin and the joints the palms' chains share
(a URDF robot's waist) to the shoulders' mean, each limb as a polyline from its first joint of its
own (the first its chain shares with no other palm's) through its joints to its contact point
(right limbs solid, left dashed; joints as dots): the kinematic tree's links as lines between
joint origins and contact frames. The circle is the COG: the body frame origin for the paper's
massless robot, the whole-body centre of mass (problem.f('com')) under gravity. The soles are
bars along the sole frame's x axis, and the
contact forces (the force the environment applies to the robot, world frame) as arrows whose
heads sit on the contact points, length ``force_scale_m_per_N`` metres per newton, labelled
in N. Contacts sharing a point and a force (the two palms in side view) share one arrow, and
each distinct force is labelled once.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Rectangle

FORCE_SCALE_M_PER_N = 1.0e-3  # 180 N -> 0.18 m
OBJECT_WIDTH_M = 0.12
FORCE_COLOR = "tab:red"


def side_points(problem, pose, q) -> dict:
    """Positions in the x-z plane from the problem's Functions.

    Returns dict with ``joints`` (n_joints, 2) joint-frame origins [m], ``contacts``
    (n_contacts, 2) contact points [m], ``R_contacts`` (n_contacts, 3, 3) contact rotations in
    the world, ``cog`` (2,) the body frame origin [m], and ``limbs``: contact name -> (k, 2)
    polyline from the limb's first joint to its contact point (coincident consecutive joints
    merged).
    """
    pose = np.asarray(pose, float)
    q = np.asarray(q, float)
    T_joint = [np.array(T) for T in _as_list(problem.f("joint_frames")(pose, q))]
    T_contact = [np.array(T) for T in _as_list(problem.f("fk")(pose, q))]
    joints = np.array([[T[0, 3], T[2, 3]] for T in T_joint])
    contacts = np.array([[T[0, 3], T[2, 3]] for T in T_contact])
    shared = shared_palm_joints(problem.robot)
    limbs = {}
    for k, c in enumerate(problem.robot.contacts):
        own = c.chain[len(shared):] if c.kind == "palm" else c.chain
        limbs[c.name] = _merged([joints[i] for i in own] + [contacts[k]])
    cog = np.array([pose[0], pose[2]])
    if getattr(problem, "gravity_mps2", None) is not None:  # the weight acts at the whole-body COM
        com = np.array(problem.f("com")(pose, q)).ravel()
        cog = np.array([com[0], com[2]])
    return {"joints": joints, "contacts": contacts, "R_contacts": np.array([T[:3, :3] for T in T_contact]),
            "cog": cog, "base": np.array([pose[0], pose[2]]), "shared": [joints[i] for i in shared],
            "limbs": limbs}


def shared_palm_joints(robot) -> tuple[int, ...]:
    """The joints every palm's chain starts with (a URDF humanoid's waist; none in the paper robot):
    drawn as the trunk, not as part of each arm."""
    chains = [c.chain for c in robot.contacts if c.kind == "palm"]
    if len(chains) < 2:
        return ()
    prefix = []
    for column in zip(*chains):
        if len(set(column)) > 1:
            break
        prefix.append(column[0])
    return tuple(prefix)


def _merged(pts) -> np.ndarray:
    """The polyline with coincident consecutive points merged."""
    merged = [pts[0]]
    for p in pts[1:]:
        if np.linalg.norm(p - merged[-1]) > 1e-12:
            merged.append(p)
    return np.array(merged)


def _as_list(out):
    return list(out) if isinstance(out, (list, tuple)) else [out]


def _side(limb: str) -> str:
    return "left" if limb.startswith("l") else "right"


def draw_scene(ax, problem, *, object_width_m: float = OBJECT_WIDTH_M, x_offset: float = 0.0) -> dict:
    """Ground line and the pushed object (hatched block from the palms' x, ground to above them)."""
    palms = [t for c, t in zip(problem.robot.contacts, problem.contacts) if c.kind == "palm"]
    soles = [t for c, t in zip(problem.robot.contacts, problem.contacts) if c.kind == "sole"]
    artists = {}
    xs = [t.position_m[0] for t in problem.contacts]
    x_lo, x_hi = min(xs) - 0.25, max(xs) + object_width_m + 0.1
    ground_z = min((t.position_m[2] for t in soles), default=0.0)
    artists["ground"] = ax.axhline(ground_z, color="0.3", lw=1.2, zorder=1)
    ax.add_patch(Rectangle((x_lo + x_offset, ground_z - 0.04), x_hi - x_lo, 0.04, facecolor="none",
                           edgecolor="0.6", hatch="////", lw=0, zorder=0))
    if palms:
        x0 = min(t.position_m[0] for t in palms)
        top = max(t.position_m[2] for t in palms) + 0.15
        artists["object"] = ax.add_patch(Rectangle((x0 + x_offset, ground_z), object_width_m, top - ground_z,
                                                   facecolor="0.92", edgecolor="0.35", hatch="xx", lw=1.0,
                                                   zorder=1, label="object"))
    return artists


def _force_groups(problem, W):
    """(x, z, fx, fz) -> contact names, for contacts with a non-zero x-z force."""
    groups: dict = {}
    for k, t in enumerate(problem.contacts):
        fx, fz = float(W[0, k]), float(W[2, k])
        if abs(fx) + abs(fz) < 1e-12:
            continue
        key = (round(t.position_m[0], 9), round(t.position_m[2], 9), round(fx, 6), round(fz, 6))
        groups.setdefault(key, []).append(t.name)
    return groups


def force_note(problem, wrenches=None) -> str:
    """One line naming the drawn forces, e.g. 'contact forces (fx, fz) [N]: r_sole, l_sole (80, 180); ...'."""
    W = problem.wrenches if wrenches is None else np.asarray(wrenches, float)
    by_force: dict = {}
    for (_x, _z, fx, fz), names in _force_groups(problem, W).items():
        by_force.setdefault((fx, fz), []).extend(names)
    parts = [f"{', '.join(names)} ({fx:g}, {fz:g})" for (fx, fz), names in by_force.items()]
    return "contact forces (fx, fz) [N]: " + "; ".join(parts)


def draw_forces(ax, problem, wrenches=None, *, force_scale_m_per_N: float = FORCE_SCALE_M_PER_N,
                x_offset: float = 0.0, labels: bool = True, fontsize: float = 7) -> list:
    """Contact forces as arrows ending at the contact targets (world x-z components).

    wrenches: (6, n_contacts) [f; m] in the world, robot contact order; default the problem's
    fixed forces. Contacts with the same point and force share one arrow; each distinct force
    is labelled once in N ("each" when several contacts carry it), beyond the tail of its
    left-most arrow. Returns one dict per arrow: contacts (names), head_m and tail_m (x, z),
    force_N (fx, fz), arrow and text (the label artist, or None).
    """
    W = problem.wrenches if wrenches is None else np.asarray(wrenches, float)
    artists = []
    for (x, z, fx, fz), names in _force_groups(problem, W).items():
        head = np.array([x + x_offset, z])
        tail = head - force_scale_m_per_N * np.array([fx, fz])
        arrow = FancyArrowPatch(tuple(tail), tuple(head), arrowstyle="-|>", mutation_scale=10, color=FORCE_COLOR,
                                lw=1.6, zorder=6)
        ax.add_patch(arrow)
        artists.append({"contacts": tuple(names), "head_m": head, "tail_m": tail, "force_N": (fx, fz),
                        "arrow": arrow, "text": None})
    if labels:
        by_force: dict = {}
        for item in artists:
            by_force.setdefault(item["force_N"], []).append(item)
        for (fx, fz), items in by_force.items():
            item = min(items, key=lambda it: it["tail_m"][0])
            n = sum(len(it["contacts"]) for it in items)
            text = f"({fx:g}, {fz:g}) N" + (" each" if n > 1 else "")
            d = item["tail_m"] - item["head_m"]
            d = d / (np.linalg.norm(d) or 1.0)
            pos = item["tail_m"] + 0.015 * d  # beyond the tail, away from the robot
            ha = "left" if d[0] > 0.3 else ("right" if d[0] < -0.3 else "center")
            va = "bottom" if d[1] > 0.3 else ("top" if d[1] < -0.3 else "center")
            item["text"] = ax.text(pos[0], pos[1], text, color=FORCE_COLOR, fontsize=fontsize, ha=ha, va=va,
                                   zorder=7, bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    return artists


def draw_posture(ax, problem, pose, q, *, label=None, color=None, alpha: float = 1.0, forces: bool = True,
                 scene: bool = True, wrenches=None, force_scale_m_per_N: float = FORCE_SCALE_M_PER_N,
                 x_offset: float = 0.0, legend: bool = True, lw: float = 2.0, adjustable: str = "datalim") -> dict:
    """Draw one posture (pose (6,) m/rad, q (n_joints,) rad) on ``ax`` in the x-z plane.

    label: legend text of this posture; color: its colour (default matplotlib's next cycle
    colour); alpha: its opacity (fading snapshots); forces: draw the contact-force arrows;
    scene: draw the ground and the object; wrenches: (6, n_contacts) forces to draw instead of
    the problem's; x_offset [m]: shift along x (side-by-side snapshots; the drawn data are
    shifted too); adjustable: how the equal aspect is kept ("datalim", or "box" when the caller
    fixes the limits). Returns the artists: ``limbs`` (contact name -> Line2D), ``trunk``, ``cog``,
    ``soles``, ``forces``, ``scene``.
    """
    pts = side_points(problem, pose, q)
    if color is None:
        color = ax._get_lines.get_next_color()
    dx = np.array([x_offset, 0.0])
    out = {"scene": draw_scene(ax, problem, x_offset=x_offset) if scene else {}}
    robot = problem.robot
    hips = [pts["limbs"][c.name][0] for c in robot.contacts if c.kind == "sole"]
    shoulders = [pts["limbs"][c.name][0] for c in robot.contacts if c.kind == "palm"]
    trunk = [np.mean(hips, axis=0)] if hips else []
    trunk.append(pts["base"])
    trunk += pts["shared"]
    if shoulders:
        trunk.append(np.mean(shoulders, axis=0))
    trunk = _merged(trunk) + dx
    (out["trunk"],) = ax.plot(trunk[:, 0], trunk[:, 1], "-", color=color, lw=lw * 2.2, alpha=alpha,
                              solid_capstyle="round", zorder=3)
    (out["cog"],) = ax.plot(*(pts["cog"] + dx), marker="o", ms=9, mfc="white", mec=color, mew=2, alpha=alpha,
                            ls="none", zorder=5)
    out["limbs"], out["soles"] = {}, {}
    for k, c in enumerate(robot.contacts):
        line = pts["limbs"][c.name] + dx
        style = "--" if _side(c.limb) == "left" else "-"
        (out["limbs"][c.name],) = ax.plot(line[:, 0], line[:, 1], ls=style, color=color, lw=lw, alpha=alpha,
                                          marker="o", ms=4, markevery=list(range(len(line) - 1)), zorder=4)
        if c.kind == "sole":
            half = 0.5 * (c.support_length_m or 0.16)
            ex = pts["R_contacts"][k][[0, 2], 0]  # the sole frame's x axis in (x, z)
            bar = np.array([line[-1] - half * ex, line[-1] + half * ex])
            (out["soles"][c.name],) = ax.plot(bar[:, 0], bar[:, 1], ls=style, color=color, lw=lw * 1.5,
                                              alpha=alpha, solid_capstyle="butt", zorder=4)
        else:
            ax.plot(*line[-1], marker="s", ms=5, color=color, alpha=alpha, zorder=5)
    out["forces"] = draw_forces(ax, problem, wrenches, force_scale_m_per_N=force_scale_m_per_N,
                                x_offset=x_offset) if forces else []
    if label is not None:
        out["limbs"][robot.contacts[0].name].set_label(label)
    ax.set_aspect("equal", adjustable=adjustable)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    if legend:
        add_legend(ax)
    return out


def legend_handles(ax) -> list:
    """Posture labels on the axes, then the line-style key (right solid, left dashed) and force."""
    handles = [h for h in ax.get_lines() if not h.get_label().startswith("_")]
    key = [Line2D([], [], color="0.2", ls="-", lw=1.5, label="right limbs"),
           Line2D([], [], color="0.2", ls="--", lw=1.5, label="left limbs"),
           Line2D([], [], color="0.2", marker="o", mfc="white", ls="none", ms=7, label="COG")]
    if any(isinstance(p, FancyArrowPatch) for p in ax.patches):
        key.append(Line2D([], [], color=FORCE_COLOR, lw=1.6, marker=">", ms=5, label="contact force"))
    return handles + key


def add_legend(ax, **kw):
    kw.setdefault("loc", "upper left")
    kw.setdefault("fontsize", 7)
    kw.setdefault("framealpha", 0.9)
    return ax.legend(handles=legend_handles(ax), **kw)


def figure_posture(problem, postures, title: str = "", *, forces: bool = True, figsize=(6.4, 6.0)) -> Figure:
    """One side view with several postures overlaid (initial vs optima).

    postures: list of (label, pose (6,) m/rad, q (n,) rad); the first is drawn with the scene
    and the forces, each in its own colour.
    """
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    for k, (label, pose, q) in enumerate(postures):
        draw_posture(ax, problem, pose, q, label=label, color=f"C{k}", forces=forces and k == 0, scene=k == 0,
                     legend=False)
    add_legend(ax)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)
    return fig


def draw_lean(ax, cog_xz, Ry_rad: float, *, length_m: float = 0.5, color: str = "C3", label: str | None = None):
    """A trunk-lean indicator: a dashed segment of ``length_m`` through the COG (x, z) along the body z
    axis rotated by Ry about y, (sin Ry, cos Ry) in (x, z); for a reference that prints only Ry."""
    d = 0.5 * length_m * np.array([np.sin(Ry_rad), np.cos(Ry_rad)])
    a, b = np.asarray(cog_xz, float) - d, np.asarray(cog_xz, float) + d
    (line,) = ax.plot([a[0], b[0]], [a[1], b[1]], ls=(0, (4, 2)), color=color, lw=2.4, alpha=0.9, zorder=6,
                      label=label)
    return line


def _newtons(f: float) -> str:
    """A force component to 0.1 N: '80', '-89.2'."""
    text = f"{f:.1f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def figure_overlay(problem, postures, title: str = "", *, lean=None, figsize=(6.4, 5.6)) -> Figure:
    """Several postures overlaid in ONE side view, with a legend naming each.

    postures: list of dicts with ``label``, ``pose`` (6,) m/rad, ``q`` (n,) rad and optionally
    ``color``, ``lw``, ``alpha``, ``forces`` (draw its contact forces), ``wrenches`` (6, n_contacts)
    and ``force_scale_m_per_N``; the scene (ground, object) is drawn once, under the first.
    lean: optional dict (``cog`` (2,) m, ``Ry_rad``, ``label``, ``color``) drawn by :func:`draw_lean`.
    """
    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.add_subplot()
    for k, ps in enumerate(postures):
        out = draw_posture(ax, problem, ps["pose"], ps["q"], label=ps["label"], color=ps.get("color", f"C{k}"),
                           alpha=ps.get("alpha", 1.0), lw=ps.get("lw", 2.0), forces=ps.get("forces", False),
                           scene=k == 0, legend=False, wrenches=ps.get("wrenches"),
                           force_scale_m_per_N=ps.get("force_scale_m_per_N", FORCE_SCALE_M_PER_N))
        for item in out["forces"]:  # solved wrenches: labels to 0.1 N, not six digits of the solver's noise
            if item["text"] is not None:
                each = " each" if item["text"].get_text().endswith(" each") else ""
                item["text"].set_text("(" + ", ".join(_newtons(f) for f in item["force_N"]) + f") N{each}")
    if lean is not None:
        draw_lean(ax, lean["cog"], lean["Ry_rad"], color=lean.get("color", "C3"), label=lean.get("label"))
    add_legend(ax, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=7)  # below: the robot stays clear
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    return fig


__all__ = ["draw_posture", "figure_posture", "side_points", "draw_scene", "draw_forces", "force_note", "add_legend",
           "figure_overlay", "draw_lean"]
