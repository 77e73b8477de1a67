"""``posture-opt inspect ROBOT [--q name=deg,...] [--json]``: what a robot is, for writing its problems.

ROBOT: a robot YAML, a URDF wrapper, a bare URDF or a problem file (its robot, the problem's
locked and designed joints held at their angles). Printed: the joints (parent, axis, position
limits [deg], effort = torque limit [Nm], the mass each moves [kg]), the total mass, the contact
frames, and each contact chain (model/chains.py): the joints it shares with other chains (to
lock or design: the IK solves each chain alone), the rows its other joints move, square or not,
its Jacobian's conditioning at the posture, and for a redundant chain the candidate joints to
lock or design, best conditioned first. The posture: the numerical IK's start
(ik_numeric.nominal_q: 0, or mid-range where 0 lies within 10 % of a limit), the held joints at
their angles, ``--q`` over both. A bare URDF has no contact frames: its leaf links are listed
(where contacts usually go, ``parent:`` in a wrapper) with the chain to each.
"""

from __future__ import annotations

import math

import numpy as np

from .common import format_table, print_json
from .robot_args import deg, load_robot_source, parse_joint_angles

SHOWN_CANDIDATES = 8  # per redundant chain, in text (all in --json)


def register(sub) -> None:
    p = sub.add_parser("inspect", help="a robot's joints, mass, contact frames and chains (square, redundant)")
    p.add_argument("robot", help="robot YAML, URDF wrapper, URDF, or a problem file (its robot)")
    p.add_argument("--q", help="joint angles of the posture, e.g. left_knee_joint=40,right_knee_joint=40 (deg); "
                   "default: the IK's start (0, or mid-range near a limit)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..model import chains, ik_numeric  # casadi: imported here, not at --help

    src = load_robot_source(args.robot, problems=True)
    robot = src.robot
    q = ik_numeric.nominal_q(robot)
    held = [robot.joint(n).index for n in src.held_deg]
    for name, value in src.held_deg.items():
        q[robot.joint(name).index] = math.radians(value)
    for i, angle in parse_joint_angles(robot, args.q).items():
        q[i] = angle
    reports = chains.analyse_chains(robot, q, locked=held)
    data = inspect_dict(src, q, reports)
    if args.json:
        print_json(data)
    else:
        print(render_text(data))
    return 0


def inspect_dict(src, q: np.ndarray, reports) -> dict:
    """The JSON form (angles in deg, lengths in m, masses in kg, torques in Nm)."""
    from ..model import chains

    robot = src.robot
    names = [j.name for j in robot.joints]
    moved = {}
    for lk in robot.links:
        moved[lk.body] = moved.get(lk.body, 0.0) + lk.mass_kg
    out = {
        "robot": robot.name, "path": str(robot.path), "urdf": str(robot.urdf_path) if robot.urdf_path else None,
        "problem": str(src.problem) if src.problem else None, "base": robot.base,
        "mass_kg": robot.mass_kg, "base_mass_kg": moved.get(robot.base, 0.0),
        "joints": [{"number": j.number, "name": j.name, "parent": j.parent, "axis": [float(a) for a in j.axis],
                    "limits_deg": None if j.limits_rad is None else [math.degrees(x) for x in j.limits_rad],
                    "effort_Nm": j.torque_max_Nm, "mass_kg": moved.get(j.name, 0.0)} for j in robot.joints],
        "contacts": [{"name": c.name, "limb": c.limb, "kind": c.kind, "closure": c.closure, "joint": c.parent,
                      "rows": c.n_closure_rows} for c in robot.contacts],
        "posture_deg": {n: math.degrees(x) for n, x in zip(names, q)},
        "held": sorted(src.held_deg, key=names.index), "redundancy_auto": src.auto,
        "chains": [_chain_dict(robot, r) for r in reports],
    }
    if not robot.contacts:
        out["leaves"] = [{"joint": leaf, "links": _links_on(src, leaf),
                          "chain": [names[i] for i in chains.chain_to(robot, leaf)]}
                         for leaf in chains.leaf_links(robot)]
    return out


def _chain_dict(robot, r) -> dict:
    from ..model.chains import ROW_NAMES

    def name(i):
        return robot.joints[i].name

    return {"contact": r.contact, "closure": r.closure, "joints": [name(i) for i in r.joints],
            "shared": {name(i): list(others) for i, others in r.shared.items()},
            "free": [name(i) for i in r.free], "rows": [ROW_NAMES[k] for k in r.rows],
            "status": r.status, "extra": r.extra, "sigma_min": r.sigma_min, "cond": _finite(r.cond),
            "candidates": [{"lock": [name(i) for i in c.lock], "sigma_min": c.sigma_min, "cond": _finite(c.cond)}
                           for c in r.candidates]}


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


def _links_on(src, joint: str) -> list[str]:
    """The URDF links moved by ``joint``: its child link and those fixed below it."""
    if src.urdf is None:
        return []
    joints = src.urdf.model.joints
    link = next(j.child for j in joints if j.name == joint)
    out, stack = [], [link]
    while stack:
        lk = stack.pop()
        out.append(lk)
        stack += [j.child for j in joints if j.parent == lk and j.type == "fixed"]
    return out


# ---- text ----------------------------------------------------------------------------------------
def render_text(d: dict) -> str:
    where = d["path"] + (f" (URDF {d['urdf']})" if d["urdf"] and d["urdf"] != d["path"] else "")
    lines = [f"robot {d['robot']}: {where}" + (f", named by {d['problem']}" if d["problem"] else ""),
             f"base {d['base']}; {len(d['joints'])} joints, {len(d['contacts'])} contact frames; "
             + (f"mass {d['mass_kg']:.6g} kg ({d['base_mass_kg']:.6g} kg on the base)" if d["mass_kg"] > 0
                else "no masses (gravity: true needs them)"), "", "joints (limits [deg]; effort = torque limit [Nm]; "
             "mass [kg] of the links each moves):"]
    rows = [[j["number"], j["name"], j["parent"], "(" + ", ".join(f"{a:g}" for a in j["axis"]) + ")",
             "none" if j["limits_deg"] is None else f"[{j['limits_deg'][0]:.6g}, {j['limits_deg'][1]:.6g}]",
             f"{j['effort_Nm']:g}", f"{j['mass_kg']:.4g}"] for j in d["joints"]]
    lines.append(format_table(["no.", "joint", "parent", "axis", "limits", "effort", "mass"], rows, "rllllrr"))
    if d["contacts"]:
        lines += ["", "contact frames:"]
        rows = [[c["name"], c["limb"], c["kind"], c["closure"], c["joint"], c["rows"]] for c in d["contacts"]]
        lines.append(format_table(["contact", "limb", "kind", "closure", "on joint", "rows"], rows, "lllllr"))
    lines += ["", _posture_line(d)]
    for ch in d["chains"]:
        lines += _chain_text(ch)
    if "leaves" in d:
        lines += ["no contact frames (a bare URDF): a wrapper YAML adds them (urdf:, contacts: with parent: a link; "
                  "README 'Bring your own URDF'); the tree's ends:"]
        lines += [f"  {lf['joint']}: links {', '.join(lf['links'])}; {len(lf['chain'])} joints from the base"
                  for lf in d["leaves"]]
    return "\n".join(lines)


def _posture_line(d: dict) -> str:
    off = [f"{n}={deg(math.radians(v), 4)}" for n, v in d["posture_deg"].items() if v != 0]
    text = "chains at the posture: every joint at 0" + (f" except {', '.join(off)} (deg)" if off else "")
    if d["held"]:
        text += f"; held by the problem (out of the chains): {', '.join(d['held'])}"
    if d["redundancy_auto"]:
        text += "; the problem's redundancy: auto locks more when it loads (posture-opt validate says which)"
    return text


def _chain_text(ch: dict) -> list[str]:
    rows = " ".join(ch["rows"])
    head = f"  {ch['contact']} ({ch['closure']}, {len(ch['joints'])} joints from the base)"
    out = [head + ":"]
    if ch["shared"]:
        shared = ", ".join(f"{n} (with {', '.join(o)})" for n, o in ch["shared"].items())
        out.append(f"    shared with other chains: {shared}: lock or design them (the IK solves one chain at a time)")
    n, m = len(ch["free"]), len(ch["rows"])
    if ch["status"] == "square":
        cond = f"{ch['cond']:.4g}" if ch["cond"] is not None else "inf"
        out.append(f"    square: {n} joints for the {m} rows they move ({rows}); sigma_min {ch['sigma_min']:.4g}, "
                   f"cond {cond}")
    elif ch["status"] == "deficient":
        out.append(f"    deficient: {n} joints for the {m} rows they move ({rows}): the IK cannot close them all "
                   "(hold fewer of its joints, or make it a point contact: 3 rows)")
    else:
        out.append(f"    redundant: {n} joints for the {m} rows they move ({rows}): lock or design {ch['extra']}; "
                   "candidates, best conditioned first (sigma_min [m or rad per rad] and cond of the rest):")
        table = [[", ".join(c["lock"]), f"{c['sigma_min']:.4g}", "inf" if c["cond"] is None else f"{c['cond']:.4g}"]
                 for c in ch["candidates"][:SHOWN_CANDIDATES]]
        if table:
            out += ["      " + line for line in format_table(["lock or design", "sigma_min", "cond"], table,
                                                               "lrr").splitlines()]
        left = len(ch["candidates"]) - SHOWN_CANDIDATES
        if left > 0:
            out.append(f"      ... {left} more (--json lists them all)")
    return out
