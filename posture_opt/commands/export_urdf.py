"""``posture-opt export-urdf ROBOT.yaml --out FILE.urdf [--wrapper FILE.yaml]``.

Writes the robot as a URDF that Pinocchio and other URDF tools load (model/urdf.py says how:
one link per joint, revolute joints with origin, axis and limits, effort = the torque limit, each
contact frame a fixed child link named after the contact). ``--wrapper`` also writes the robot
YAML that names the URDF and adds the contacts (limb, kind, support rectangle), so a problem can
use the URDF robot: ``robot: that.yaml``. Outputs are written whole or not at all.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("export-urdf", help="write a robot file as URDF (and the wrapper YAML that adds its contacts)")
    p.add_argument("robot", help="robot YAML file (the project's tree, or a URDF wrapper)")
    p.add_argument("--out", required=True, help="URDF file to write")
    p.add_argument("--wrapper", help="also write this robot YAML: urdf: the --out file, and the contacts")
    p.set_defaults(func=run)


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def run(args) -> int:
    from ..model.loading import load_robot  # casadi: imported here, not at --help
    from ..model.urdf import robot_to_urdf, wrapper_yaml

    robot = load_robot(args.robot, planar_ik=False)
    out = Path(args.out)
    text = robot_to_urdf(robot, Path(args.robot).name)
    if args.wrapper:
        wrapper = Path(args.wrapper)
        ref = os.path.relpath(out.resolve(), wrapper.resolve().parent)
        _write(out, text)
        _write(wrapper, wrapper_yaml(robot, Path(ref).as_posix(), Path(args.robot).name))
        print(f"wrote {out} and {wrapper}", file=sys.stderr)
    else:
        _write(out, text)
        print(f"wrote {out}", file=sys.stderr)
    return 0
