"""What ``inspect`` and ``targets`` share: the robot a path names, and joint angles and body
poses from the command line (deg and m in, rad and m out).

A path may be a robot YAML, a URDF wrapper, a bare URDF (its tree without contact frames) or,
for ``inspect``, a problem file (its robot, with the problem's locked and designed joints held).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from .common import first_use, named_items

POSE_KEYS = ("Px", "Py", "Pz", "Rx", "Ry", "Rz")


@dataclass(frozen=True)
class RobotSource:
    """A loaded robot and where it came from."""

    robot: object  # model.robot.Robot
    urdf: object = None  # model.urdf.UrdfDoc of a bare URDF (its links for the leaves), else None
    problem: Path | None = None  # the problem file the robot was named by, else None
    held_deg: dict = field(default_factory=dict)  # joint name -> angle [deg] a problem locks (designed: initial)
    pose0: np.ndarray | None = None  # a problem's initial body pose (6,) [m, rad]
    auto: bool = False  # the problem says redundancy: auto (it locks more joints when it loads)


def load_robot_source(path: str, problems: bool = False) -> RobotSource:
    """The robot of ``path`` (module docstring); every failure an InputError (exit 2)."""
    from ..config.yamlio import load_yaml, regular_file_problem

    what = regular_file_problem(Path(path))
    if what is not None:
        raise InputError(str(path), "", "an existing robot file" if what == "no such file" else "a robot file", what)
    if Path(path).suffix.lower() == ".urdf":
        return RobotSource(*_bare_urdf(path))
    doc = load_yaml(path)
    if isinstance(doc.data, dict) and ("body_pose" in doc.data or "robot" in doc.data):
        if not problems:
            raise InputError(str(path), "", "a robot YAML, a URDF wrapper or a URDF (a problem file names its "
                             "robot under robot:)", "a problem file")
        return _problem_robot(path, doc)
    from ..model.loading import load_robot

    return RobotSource(load_robot(path))


def _bare_urdf(path):
    _need_urdf_extra()
    from ..model.urdf import read_urdf, robot_from_urdf

    urdf = read_urdf(path)
    return robot_from_urdf(urdf, ()), urdf


def _need_urdf_extra() -> None:
    import importlib.util

    missing = [m for m in ("yourdfpy", "lxml") if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError("command line", "ROBOT", "the urdf extra for a URDF robot (pip install 'posture-opt[urdf]')",
                         f"{', '.join(missing)} not installed")


def _problem_robot(path, doc) -> RobotSource:
    """A problem file's robot, with its joints.locked (and joints.design at their initial) held."""
    from ..config.problem_file import ProblemFile
    from ..config.validation import validate
    from ..model.loading import load_robot
    from ..problem.params import extract

    spec = validate(ProblemFile, extract(doc, None)[0])
    robot = load_robot((Path(path).parent / spec.robot).resolve())
    names = {j.name for j in robot.joints}
    held = {}
    for key, values in (("locked", spec.joints.locked), ("design", spec.joints.design)):
        for name, v in values.items():
            if name not in names:
                raise doc.error(("joints", key, name), f"a joint of robot '{robot.name}'", f"'{name}'")
            held[name] = float(v) if key == "locked" else float(v.initial)
    bp = spec.body_pose
    pose = [bp.design[k].initial if k in bp.design else bp.fixed[k] for k in POSE_KEYS]
    pose0 = np.array([math.radians(v) if k[0] == "R" else v for k, v in zip(POSE_KEYS, pose)], float)
    return RobotSource(robot, None, Path(path), held, pose0, spec.redundancy == "auto")


def parse_joint_angles(robot, text: str | None, flag: str = "--q") -> dict[int, float]:
    """``name=deg,name=deg`` -> {joint index: angle [rad]}; each a joint of the robot, once,
    within its position limits."""
    out: dict[int, float] = {}
    by_name = {j.name: j for j in robot.joints}
    for name, value in named_items(text, flag):
        j = by_name.get(name)
        if j is None:
            raise InputError("command line", f"{flag} {name}", f"a joint of robot '{robot.name}' "
                             f"({', '.join(by_name)})", repr(name))
        if j.index in out:
            raise InputError("command line", f"{flag} {name}", "each joint once", "a repeat")
        rad = math.radians(value)
        if j.limits_rad is not None and not j.limits_rad[0] - 1e-12 <= rad <= j.limits_rad[1] + 1e-12:
            lo, hi = (math.degrees(x) for x in j.limits_rad)
            raise InputError("command line", f"{flag} {name}", f"an angle within the joint's position limits "
                             f"[{lo:.6g}, {hi:.6g}] deg", f"{value:g} deg")
        out[j.index] = rad
    return out


def parse_body_pose(text: str | None, flag: str = "--pose", base=None) -> np.ndarray:
    """``Px=..,Pz=..,Ry=..`` (m and deg; unnamed components those of ``base`` (6,) [m, rad], or 0)
    -> pose (6,) [m, rad]."""
    pose = np.zeros(6) if base is None else np.array(base, float)
    seen = set()
    for key, value in named_items(text, flag):
        key = first_use(key[:-4] if key.endswith("_deg") else key, POSE_KEYS, seen, flag,
                        f"a body-pose component among {list(POSE_KEYS)}")
        k = POSE_KEYS.index(key)
        limit = 360.0 if k >= 3 else 100.0
        if not abs(value) <= limit:
            raise InputError("command line", f"{flag} {key}", f"|value| <= {limit:g} {'deg' if k >= 3 else 'm'}",
                             f"{value:g}")
        pose[k] = math.radians(value) if k >= 3 else value
    return pose


def zero_posture(robot) -> np.ndarray:
    """(n,) [rad] every joint at 0, or at its nearer limit where 0 lies outside its limits."""
    return np.array([min(max(0.0, j.limits_rad[0]), j.limits_rad[1]) if j.limits_rad else 0.0
                     for j in robot.joints])


def deg(x: float, digits: int = 6) -> str:
    """An angle [rad] in deg, short (no -0)."""
    return f"{round(math.degrees(x), digits) + 0.0:g}"
