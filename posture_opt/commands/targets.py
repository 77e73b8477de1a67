"""``posture-opt targets ROBOT [--pose ...] [--q name=deg,...] [--fit-plane [C1,C2:]x=0.34 ...]``.

Every contact frame of the robot at a posture, printed as a problem file's ``contacts:`` lines
(``position_m``, ``euler_xyz_deg``: X-Y-Z Euler angles, config/rotation.py), ready to paste;
``--json`` gives them unrounded, with the rotation matrices.

The posture: the body pose ``--pose`` (m, deg; unnamed components 0, or a problem file's initial
pose) and the joint angles: every
joint at 0 (or at its nearer limit where 0 is outside), a problem file's locked and designed
joints at their angles, ``--q`` over both. With ``--fit-plane`` the command first moves the
joints of the named contacts' chains to the posture nearest that one that lays those contacts
flat on the plane (model/placement.py: the frame's +z along the plane's normal toward the body,
its origin on the plane or at ``--at CONTACT=x,y,z``), within the joint limits; ``--hold`` keeps
joints where they are (a problem's locked joints: held always). The contacts of a plane without
``C1,C2:`` are the robot's palms. Exit 0; 2 a bad input; 3 no posture lays them flat (the
nearest is printed on stderr).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from ..errors import InputError
from .common import print_json
from .robot_args import POSE_KEYS, load_robot_source, parse_body_pose, parse_joint_angles, zero_posture

AXES = "xyz"


def register(sub) -> None:
    p = sub.add_parser("targets", help="contact frames at a posture as problem-file lines; fit hands flat on a plane")
    p.add_argument("robot", help="robot YAML or URDF wrapper (with contact frames), or a problem file (its robot, "
                   "locked joints and initial body pose)")
    p.add_argument("--pose", help="body pose, e.g. Pz=0.72,Ry=5 (m, deg; the others 0, or a problem's initial ones)")
    p.add_argument("--q", help="joint angles, e.g. left_knee_joint=55 (deg); the others 0 (or their nearer limit)")
    p.add_argument("--fit-plane", action="append", default=[], metavar="[C1,C2:]AXIS=VALUE",
                   help="lay contacts (default: the palms) flat on the plane AXIS = VALUE m, near the posture "
                   "(repeatable: one plane each)")
    p.add_argument("--at", action="append", default=[], metavar="CONTACT=X,Y,Z",
                   help="where a fitted contact's origin goes on its plane (m; default: wherever is nearest)")
    p.add_argument("--hold", help="joints the fit keeps at their angles, e.g. waist_yaw_joint,waist_roll_joint")
    p.add_argument("--json", action="store_true", help="print JSON instead of YAML lines")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..model import placement  # casadi: imported here, not at --help

    src = load_robot_source(args.robot, problems=True)
    robot = src.robot
    if not robot.contacts:
        raise InputError(str(args.robot), "contacts", "a robot with contact frames (a URDF names them in a wrapper "
                         "YAML: README 'Bring your own URDF')", "none")
    pose = parse_body_pose(args.pose, base=src.pose0)
    q = zero_posture(robot)
    for name, value in src.held_deg.items():
        q[robot.joint(name).index] = math.radians(value)
    for i, angle in parse_joint_angles(robot, args.q).items():
        q[i] = angle
    fit = None
    for flag, given in (("--at", args.at), ("--hold", args.hold)):
        if given and not args.fit_plane:
            raise InputError("command line", flag, f"--fit-plane beside {flag} (it places fitted contacts)", "none")
    if args.fit_plane:
        planes = [_plane(robot, text) for text in args.fit_plane]
        held = {robot.joint(n).index for n in src.held_deg} | set(_names(robot, args.hold, "--hold"))
        try:
            fit = placement.fit_flat(robot, pose, q, planes, _points(robot, args.at, planes), held)
        except ValueError as exc:
            raise InputError("command line", "--fit-plane", "a plane the body origin is off, each contact on one "
                             "plane", str(exc)) from None
        if not fit.ok:
            _report_failure(robot, pose, fit, planes, _points(robot, args.at, planes))
            return 3
        q = fit.q
    data = targets_dict(robot, pose, q, fit)
    if args.json:
        print_json(data)
    else:
        print(render_yaml(args, data))
    return 0


def _plane(robot, text: str):
    """``[C1,C2:]AXIS=VALUE`` -> model.placement.Plane."""
    from ..model.placement import Plane

    names, _, spec = text.rpartition(":")
    axis, eq, raw = spec.partition("=")
    axis = axis.strip().lower()
    if not eq or axis not in AXES:
        raise InputError("command line", "--fit-plane", "[CONTACTS:]AXIS=VALUE with AXIS x, y or z (a plane "
                         "AXIS = VALUE m)", repr(text))
    try:
        value = float(raw)
    except ValueError:
        raise InputError("command line", f"--fit-plane {axis}", "a number [m]", repr(raw.strip())) from None
    if not abs(value) <= 100:
        raise InputError("command line", f"--fit-plane {axis}", "|value| <= 100 m", repr(raw.strip()))
    if names:
        contacts = tuple(n.strip() for n in names.split(",") if n.strip())
        unknown = [n for n in contacts if n not in {c.name for c in robot.contacts}]
        if unknown or not contacts:
            raise InputError("command line", "--fit-plane", f"contacts of robot '{robot.name}' "
                             f"({', '.join(c.name for c in robot.contacts)}) before the colon", repr(names))
    else:
        contacts = tuple(c.name for c in robot.contacts if c.kind == "palm")
        if not contacts:
            raise InputError("command line", "--fit-plane", "CONTACTS: before the plane (the robot has no palm)",
                             repr(text))
    return Plane(AXES.index(axis), value, contacts)


def _points(robot, items, planes) -> dict:
    """``--at CONTACT=x,y,z`` -> {contact: (3,) [m]}, each a fitted contact, on its plane."""
    plane_of = {c: pl for pl in planes for c in pl.contacts}
    out = {}
    for item in items:
        name, eq, raw = item.partition("=")
        name = name.strip()
        if not eq or name not in plane_of:
            raise InputError("command line", "--at", f"CONTACT=X,Y,Z with CONTACT one of the fitted contacts "
                             f"({', '.join(plane_of)})", repr(item))
        try:
            p = np.array([float(v) for v in raw.split(",")])
        except ValueError:
            raise InputError("command line", f"--at {name}", "three numbers X,Y,Z [m]", repr(raw)) from None
        if p.shape != (3,) or not np.all(np.abs(p) <= 100):
            raise InputError("command line", f"--at {name}", "three numbers X,Y,Z [m], each within 100 m", repr(raw))
        pl = plane_of[name]
        if abs(p[pl.axis] - pl.value_m) > 1e-12:
            raise InputError("command line", f"--at {name}", f"a point on its plane {AXES[pl.axis]} = "
                             f"{pl.value_m:g} m", f"{AXES[pl.axis]} = {p[pl.axis]:g} m")
        out[name] = p
    return out


def _names(robot, text, flag):
    out = []
    for name in filter(None, (s.strip() for s in (text or "").split(","))):
        if name not in {j.name for j in robot.joints}:
            raise InputError("command line", f"{flag} {name}", f"a joint of robot '{robot.name}'", repr(name))
        out.append(robot.joint(name).index)
    return out


def _report_failure(robot, pose, fit, planes, points) -> None:
    from ..model.placement import contact_frames

    T = contact_frames(robot, pose, fit.q)
    parts = []
    for pl in planes:
        for c in pl.contacts:
            tilt = np.degrees(np.arccos(np.clip(abs(T[c][pl.axis, 2]), 0.0, 1.0)))
            where = (f"{np.linalg.norm(T[c][:3, 3] - points[c]):.4g} m from its --at point" if c in points
                     else f"{T[c][pl.axis, 3] - pl.value_m:+.4g} m off the plane")
            parts.append(f"{c} {where}, its z axis {tilt:.3g} deg from the normal")
    print(f"error: no posture within the joint limits lays {', '.join(c for pl in planes for c in pl.contacts)} flat "
          f"on the plane{'s' if len(planes) > 1 else ''} (IPOPT: {fit.status}; the nearest: {'; '.join(parts)}): "
          "move the body (--pose) or the plane", file=sys.stderr)


def targets_dict(robot, pose, q, fit) -> dict:
    """The JSON form: the posture and every contact frame (m, deg)."""
    from ..model.placement import contact_frames, euler_xyz_deg

    T = contact_frames(robot, pose, q)
    out = {"robot": robot.name, "pose": {k if k[0] == "P" else f"{k}_deg": (v if k[0] == "P" else math.degrees(v))
                                         for k, v in zip(POSE_KEYS, pose)},
           "q_deg": {j.name: math.degrees(q[j.index]) for j in robot.joints},
           "contacts": {c.name: {"position_m": T[c.name][:3, 3].tolist(),
                                 "euler_xyz_deg": euler_xyz_deg(T[c.name][:3, :3]).tolist(),
                                 "R_world": T[c.name][:3, :3].tolist()} for c in robot.contacts}}
    if fit is not None:
        out["fit"] = {"status": fit.status, "violation": fit.violation, "distance_deg": math.degrees(fit.distance_rad),
                      "moved": [robot.joints[i].name for i in fit.joints],
                      "limit_margin_deg": _margins(robot, q, fit.joints)}
    return out


def _margins(robot, q, joints) -> dict:
    """{joint: how far inside its limits it is [deg]} for those of ``joints`` (indices) with limits."""
    return {robot.joints[i].name: math.degrees(min(q[i] - robot.joints[i].limits_rad[0],
                                                   robot.joints[i].limits_rad[1] - q[i]))
            for i in joints if robot.joints[i].limits_rad is not None}


def _num(x: float, digits: int) -> str:
    text = f"{round(x, digits) + 0.0:.{digits}f}".rstrip("0")
    return text + "0" if text.endswith(".") else text


def render_yaml(args, d: dict) -> str:
    """Comment lines saying the posture, then ``contacts:`` lines (m to 0.1 mm, deg to 0.01 deg)."""
    pose = ", ".join(f"{k}={_num(v, 6)}" for k, v in d["pose"].items())
    lines = [f"# {d['robot']} at body pose {pose} (m, deg)"]
    moved = set(d["fit"]["moved"]) if "fit" in d else set()
    q_text = ",".join(f"{n}={_num(v, 4)}" for n, v in d["q_deg"].items() if v != 0 or n in moved)
    if "fit" in d:
        f = d["fit"]
        closest = min(f["limit_margin_deg"].items(), key=lambda kv: kv[1]) if f["limit_margin_deg"] else None
        near = f"; closest to a limit: {closest[0]}, {_num(closest[1], 2)} deg inside" if closest else ""
        lines.append(f"# joints fitted (IPOPT {f['status']}, {_num(f['distance_deg'], 2)} deg from the given "
                     f"posture{near})")
    lines.append(f"# joint angles (deg): {q_text or 'all 0'}")
    lines.append("contacts:")
    for name, c in d["contacts"].items():
        p = ", ".join(_num(v, 4) for v in c["position_m"])
        e = ", ".join(_num(v, 2) for v in c["euler_xyz_deg"])
        lines.append(f"  {name}: {{position_m: [{p}], euler_xyz_deg: [{e}]}}")
    return "\n".join(lines)

