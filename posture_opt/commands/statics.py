"""``posture-opt statics PROBLEM [--pose Px=..,Pz=..,Ry=..] [--weight N] [--push N] [--cone pyramid|soc] [--json]``.

At one posture (the problem's initial design, or --pose): the moment imbalance of the problem's
fixed contact forces; whether any wrenches within the friction cones and the feet balance the
robot under the push (torque limits aside); the distributed contact wrenches and joint torques
that hold it with the least loaded joint (or least sum of squared ratios); and the largest push
within torque limits, friction and balance, with what each constraint family costs.

Conventions (posture_opt/statics/contacts.py): wrenches act on the robot, world frame, at the
contact points; the push is the robot's force on the object along the push direction, the
object's reaction on the palms being opposite.

Defaults (posture_opt/statics/settings.py): every flag left out is taken from the problem
file's ``statics:`` block (weight_N, push.force_N, push.direction, friction_cone, torsion); what
the block does not say falls back to: the vertical load the fixed forces carry (weight; 360 N
in the paper's files), the push of the fixed palm forces (forces: fixed; 160 N), +x, pyramid,
torsion bounded. An equilibrium problem that declares no push force (push-max.yaml) is analysed
under its largest push at the pose, P*, less DEFAULT_PUSH_MARGIN * max(|P*|, 1 N): at P* itself
the feasible wrenches are a single face, which an interior-point solver reports as
``optimal_inaccurate``; just inside it they are the least-loading wrenches that hold the largest
push. The output names each setting's source. Exit 0 with the statuses printed (an infeasible
push is an answer); 2 for bad input or an unreachable pose.
"""

from __future__ import annotations

import argparse
import math
import sys

from ..errors import InputError
from .common import format_table, parse_pose_arg, print_json

# numpy, the problem (casadi) and the statics (cvxpy) are imported inside the functions, so that
# ``posture-opt --help`` does not load them.


def register(sub) -> None:
    p = sub.add_parser("statics", help="contact forces from equilibrium, and the largest push, at a body pose")
    p.add_argument("problem", help="problem YAML file")
    p.add_argument("--pose", help="design values, e.g. Px=0.1,Pz=0.7,Ry=-5 (m, deg); default: the initial pose")
    p.add_argument("--weight", type=float,
                   help="body weight mg [N] at the COG (default: the problem's statics.weight_N, "
                   "else the vertical load of its fixed forces)")
    p.add_argument("--push", type=float,
                   help="push on the object [N] (default: the problem's statics.push.force_N, else "
                   "the fixed palm forces' push, else the largest push at the pose)")
    p.add_argument("--direction",
                   help="direction the robot pushes, world X,Y,Z (default: statics.push.direction, else 1,0,0)")
    p.add_argument("--cone", choices=["pyramid", "soc"],
                   help="friction cones: inscribed 4-face pyramid (LP) or second-order cone (default: "
                   "statics.friction_cone, else pyramid)")
    p.add_argument("--objective", choices=["max_ratio", "sum_squares"], default="max_ratio",
                   help="distribution objective: least max torque ratio, or least sum of squared ratios")
    p.add_argument("--mu-sole", type=float, help="friction coefficient of the soles (default: the problem file's)")
    p.add_argument("--mu-palm", type=float, help="friction coefficient of the palms (default: the problem file's)")
    p.add_argument("--foot", help="sole support rectangle LENGTH,WIDTH [m] (default: the robot file's)")
    p.add_argument("--torsion", action=argparse.BooleanOptionalAction, default=None,
                   help="bound the soles' torsion moment |m_z| (default: statics.torsion, else bounded)")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(func=run)


def _vector(text: str, key: str, n: int) -> list[float]:
    try:
        values = [float(s) for s in text.split(",")]
    except ValueError:
        values = []
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise InputError("command line", key, f"{n} comma-separated numbers", repr(text))
    return values


DEFAULT_PUSH_MARGIN = 1e-6  # relative: the default push of an equilibrium problem, just inside its largest push


def analyse(problem, design, weight_N, push_N, spec, objective="max_ratio") -> dict:
    """Everything the command prints, as numbers (None where a status is not optimal).
    ``push_N`` None: the largest push at the pose, less DEFAULT_PUSH_MARGIN (0 N when there is
    none); the push used is ``out["push_N"]``."""
    from ..statics import FAMILIES, Statics, check_wrenches, fixed_force_imbalance, largest_push, posture_at_design

    data = posture_at_design(problem, design)
    statics = Statics(spec, problem.robot.n_joints)
    top = largest_push(statics, data, weight_N)
    out = {"data": data, "imbalance": fixed_force_imbalance(problem, data, weight_N), "largest_push": top,
           "largest_push_relaxed": {f: largest_push(statics, data, weight_N, drop=(f,), diagnose=False)
                                    for f in FAMILIES}}
    if push_N is None:
        push_N = top.value - DEFAULT_PUSH_MARGIN * max(abs(top.value), 1.0) if top.ok else 0.0
    out["push_N"] = push_N
    out["balance_only"] = statics.distribute(data, weight_N, push_N, "feasibility", drop=("torque_limits",))
    d = out["distribution"] = statics.distribute(data, weight_N, push_N, objective)
    out["check"] = check_wrenches(spec, data, d.W_world, weight_N, push_N) if d.ok else None
    return out


def run(args) -> int:
    from ..problem.build import load_problem
    from ..statics import statics_spec
    from ..statics.settings import resolve_statics
    from ..problem.views import design_dict, unreachable_limbs

    problem = load_problem(args.problem)
    design = parse_pose_arg(problem, args.pose) if args.pose else problem.initial_design
    if args.push is not None and (not math.isfinite(args.push) or args.push < 0):
        raise InputError("command line", "--push", "a push >= 0 in N", repr(args.push))
    cfg = resolve_statics(problem, args.weight, args.push,
                          None if args.direction is None else _vector(args.direction, "--direction", 3),
                          args.cone, args.torsion)
    mu = {k: v for k, v in (("sole", args.mu_sole), ("palm", args.mu_palm)) if v is not None}
    for flag, value in (("--mu-sole", args.mu_sole), ("--mu-palm", args.mu_palm)):
        if value is not None and not (math.isfinite(value) and 0 <= value <= 10):
            raise InputError("command line", flag, "a friction coefficient from 0 to 10", repr(value))
    support = {"sole": _vector(args.foot, "--foot", 2)} if args.foot else None
    spec = statics_spec(problem, cfg.cone, cfg.push_direction, mu, support, torsion=cfg.torsion)
    ev = problem.evaluate(design)
    bad = unreachable_limbs(problem, ev)
    if bad:
        for u in bad:
            print(f"error: {args.problem}: pose {design_dict(problem, design)} is not reachable: {u['limb']} "
                  f"({u['contact']}): {u['reason']}", file=sys.stderr)
        return 2
    res = analyse(problem, design, cfg.weight_N, cfg.push_N, spec, args.objective)
    doc = to_json(problem, spec, design, cfg, res)
    if args.json:
        print_json(doc)
    else:
        print(render_text(doc))
    return 0


def _result_json(spec, r, joints=None) -> dict:
    out = {"status": r.status, "raw_status": r.raw_status, "solver": r.solver, "objective": r.objective,
           "value": r.value, "push_N": r.push_N, "solve_time_s": r.solve_time_s}
    if r.relaxations:
        out["relaxations"] = dict(r.relaxations)
        out["feasible_when_relaxed"] = r.binding
    if r.ok and joints is not None:
        out["contacts"] = []
        for k, c in enumerate(spec.contacts):
            w = r.W_world[:, k]
            item = {"name": c.name, "force_N": w[:3].tolist(), "moment_Nm": w[3:].tolist()}
            out["contacts"].append(item)
        out["joints"] = [{"number": j.number, "name": j.name, "torque_Nm": float(r.tau_Nm[j.index]),
                          "torque_max_Nm": j.torque_max_Nm, "ratio": float(r.ratio[j.index])} for j in joints]
    return out


def _push_source(cfg, res) -> str:
    if cfg.push_N is not None:
        return cfg.push_source
    top = res["largest_push"]
    if top.ok:
        return f"none declared: the largest push at this pose, {top.value:.6g} N, less {DEFAULT_PUSH_MARGIN:g} relative"
    return f"none declared, and the largest push is {top.status}: 0 N"


def to_json(problem, spec, design, cfg, res) -> dict:
    import numpy as np

    from ..problem.views import design_dict, pose_dict

    data, imb = res["data"], res["imbalance"]
    tiny_N = 1e-6 * cfg.weight_N  # a normal force below this carries no meaningful CoP or friction use
    fixed = problem.forces == "fixed"  # under equilibrium the file has no fixed forces to compare
    tau_fixed = np.array(problem.f("torques")(data.pose, data.q)).ravel()
    dist = _result_json(spec, res["distribution"], problem.robot.joints)
    if res["distribution"].ok:
        for j, item in zip(problem.robot.joints, dist["joints"]):
            item["fixed_force_torque_Nm"] = float(tau_fixed[j.index]) if fixed else None
        for k, (c, item) in enumerate(zip(spec.contacts, dist["contacts"])):
            f, m = data.R_world_c[k].T @ np.array(item["force_N"]), data.R_world_c[k].T @ np.array(item["moment_Nm"])
            item["normal_force_N"] = float(f[2])
            item["friction_use"] = float(np.hypot(f[0], f[1]) / (c.mu * f[2])) if c.mu * f[2] > tiny_N else None
            if c.surface:
                item["cop_local_m"] = [float(-m[1] / f[2]), float(m[0] / f[2])] if f[2] > tiny_N else None
        dist["check"] = res["check"]
    return {
        "problem": problem.name,
        "pose": pose_dict(data.pose),
        "design": design_dict(problem, design),
        "weight_N": cfg.weight_N, "weight_source": cfg.weight_source,
        "push_N": res["push_N"], "push_source": _push_source(cfg, res),
        "push_direction": spec.push_direction.tolist(), "cone": spec.cone, "torsion_bounded": spec.torsion,
        "settings_source": dict(cfg.sources),
        "contacts": [{"name": c.name, "kind": c.kind, "closure": c.closure, "mu": c.mu,
                      "support_m": [2 * c.half_length_m, 2 * c.half_width_m] if c.surface else None}
                     for c in spec.contacts],
        "forces": problem.forces,
        "fixed_forces": {"net_force_N": imb["net_force_N"].tolist(),
                         "net_moment_about_cog_Nm": imb["net_moment_Nm"].tolist(),
                         "tipping_backward_Nm": imb["tipping_backward_Nm"]} if fixed else None,
        "balance_without_torque_limits": _result_json(spec, res["balance_only"]),
        "distribution": dist,
        "largest_push": _result_json(spec, res["largest_push"], problem.robot.joints),
        "largest_push_with_relaxed": {f: {"status": r.status, "push_N": r.value}
                                      for f, r in res["largest_push_relaxed"].items()},
    }


def _fmt(v, spec=".4g"):
    return "-" if v is None else format(v, spec)


def _status_line(r: dict) -> str:
    text = r["status"] + ("" if r["status"] == r["raw_status"] else f" (solver: {r['raw_status']})")
    if "relaxations" in r:
        ok = r["feasible_when_relaxed"]
        text += "; solvable with " + (" or ".join(ok) + " relaxed" if ok else "no single or paired family relaxed")
    return text


def render_text(doc: dict) -> str:
    pose = ", ".join(f"{k}={v:.6g}" for k, v in doc["pose"].items())
    d = doc["push_direction"]
    mus = ", ".join(f"{c['name']} {c['mu']:g}" for c in doc["contacts"])
    src = doc["settings_source"]
    L = [f"problem {doc['problem']}: body pose {pose}",
         f"weight {doc['weight_N']:g} N ({doc['weight_source']}); push {doc['push_N']:.6g} N ({doc['push_source']})",
         f"push direction ({d[0]:g}, {d[1]:g}, {d[2]:g}) ({src['direction']}); cones {doc['cone']} ({src['cone']}); "
         f"torsion {'bounded' if doc['torsion_bounded'] else 'free'} ({src['torsion']}); mu {mus}", ""]
    ff = doc["fixed_forces"]
    if ff is None:
        L.append("no fixed contact forces (forces: equilibrium): the wrenches below are solved")
    else:
        L.append("fixed contact forces + weight: net force (" + ", ".join(f"{v:.4g}" for v in ff["net_force_N"])
                 + ") N, net moment about the COG (" + ", ".join(f"{v:.4g}" for v in ff["net_moment_about_cog_Nm"])
                 + f") Nm: tips the robot {'backward' if ff['tipping_backward_Nm'] >= 0 else 'forward'} by "
                 f"{abs(ff['tipping_backward_Nm']):.2f} Nm")
    L.append(f"balance under {doc['push_N']:g} N (friction, feet, no torque limits): "
             + _status_line(doc["balance_without_torque_limits"]))
    dist = doc["distribution"]
    L += ["", f"distributed wrenches ({dist['objective']}) under {doc['push_N']:g} N: " + _status_line(dist)]
    if dist["status"] == "optimal":
        point = {c["name"] for c in doc["contacts"] if c["closure"] == "point"}  # a force only: no moment
        rows = [[c["name"], *(f"{v:.2f}" for v in c["force_N"]),
                 *(["-"] * 3 if c["name"] in point else [f"{v:.2f}" for v in c["moment_Nm"]]),
                 _fmt(c["friction_use"], ".2f"),
                 "-" if c.get("cop_local_m") is None else ", ".join(f"{v:.3f}" for v in c["cop_local_m"])]
                for c in dist["contacts"]]
        L.append(format_table(["contact", "fx", "fy", "fz [N]", "mx", "my", "mz [Nm]", "friction use", "CoP [m]"], rows,
                              "lrrrrrrrl"))
        fixed = ff is not None
        rows = [[j["number"], j["name"], f"{j['torque_Nm']:.3f}",
                 *([f"{j['fixed_force_torque_Nm']:.3f}"] if fixed else []),
                 f"{j['torque_max_Nm']:.1f}", f"{100 * j['ratio']:.2f}"] for j in dist["joints"]]
        head = ["no.", "joint", "torque [Nm]", *(["fixed-force [Nm]"] if fixed else []), "max [Nm]", "ratio [%]"]
        L += ["", format_table(head, rows, "rlrrrr" if fixed else "rlrrr"),
              f"largest torque ratio {100 * max(j['ratio'] for j in dist['joints']):.2f} %"]
    lp = doc["largest_push"]
    L += ["", f"largest push: {_fmt(lp['value'], '.2f')} N ({_status_line(lp)})"]
    L.append("  with one family relaxed: " + ", ".join(
        f"{f} {_fmt(r['push_N'], '.2f') if r['status'] == 'optimal' else r['status']}"
        for f, r in doc["largest_push_with_relaxed"].items()))
    return "\n".join(L)
