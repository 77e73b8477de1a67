"""``posture-opt evaluate PROBLEM [--pose Px=..,Pz=..,Ry=..] [--json]``.

IK joint angles, the torques, their limits and the four metrics at the problem's initial pose
or the given one. An unreachable pose names the limb and why (the joint past its limit, with the
angle asked and the limit) and exits 2; the JSON is still printed, its angles where the IK stopped.
"""

from __future__ import annotations

import sys

from .common import format_table, parse_pose_arg, print_json


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="joint angles, torques and metrics at a body pose")
    p.add_argument("problem", help="problem YAML file")
    p.add_argument("--pose", help="design values, e.g. Px=0.1,Pz=0.7,Ry=-5 (m, deg); default: the initial pose")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..problem.build import load_problem  # casadi: imported here, not at --help
    from ..problem.views import posture_summary

    problem = load_problem(args.problem)
    design = parse_pose_arg(problem, args.pose) if args.pose else problem.initial_design
    s = posture_summary(problem, design)  # po.evaluate's answer: --json prints it whole
    if args.json:
        print_json(s)
    else:
        print(render_text(problem, s))
    if not s["ik_ok"]:
        for u in s["unreachable"]:
            print(f"error: {args.problem}: pose {s['design']} is not reachable: {u['limb']} ({u['contact']}): "
                  f"{u['reason']}", file=sys.stderr)
        return 2
    return 0


def render_text(problem, s: dict) -> str:
    pose = ", ".join(f"{k}={v:.6g}" for k, v in s["pose"].items())
    lines = [f"problem {problem.name}: body pose {pose}"]
    if not s["ik_ok"]:
        lines.append("IK: no solution for " + ", ".join(u["limb"] for u in s["unreachable"]))
        return "\n".join(lines)
    rows = []
    for j in s["joints"]:
        ratio = abs(j["torque_Nm"]) / j["torque_max_Nm"] * 100
        rows.append([j["number"], j["name"], f"{j['angle_deg']:.4f}", f"{j['torque_Nm']:.4f}",
                     f"{j['torque_max_Nm']:.1f}", f"{ratio:.2f}"])
    lines.append(format_table(["no.", "joint", "angle [deg]", "torque [Nm]", "max [Nm]", "ratio [%]"], rows,
                              "rlrrrr"))
    m = s["metrics"]
    lines += ["", f"sum of torque             {m['sum_torque_Nm']:.4f} Nm",
              f"sum of torque ratio       {m['sum_torque_ratio_pct']:.2f} %",
              f"minimum remaining torque  {m['min_remaining_torque_Nm']:.2f} Nm",
              f"sum of deviation          {m['sum_deviation']:.4f}"]
    if s["objective"] is not None:
        o = s["objective"]
        lines.append(f"objective {o['name']} ({o['sense']}): {o['value']:.6g}")
    return "\n".join(lines)
