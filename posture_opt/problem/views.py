"""The posture summary shared by ``evaluate``, every solver Result and the reports.

Units in this JSON form: lengths in m, angles in degrees (keys ending ``_deg``), torques in Nm.
"""

from __future__ import annotations

import numpy as np

from ..config.problem_file import POSE_KEYS
from .constraints import limb_reasons
from ..model.objectives import METRIC_NAMES


def pose_dict(pose) -> dict:
    out = {}
    for key, value in zip(POSE_KEYS, np.asarray(pose, float)):
        angle = key.startswith("R")
        out[f"{key}_deg" if angle else key] = float(np.degrees(value)) if angle else float(value)
    return out


def design_dict(problem, design) -> dict:
    """{Px, Pz, Ry_deg, ...: value in file units} of an SI design."""
    return named_values(problem, problem.design_in_file_units(design))


def named_values(problem, values) -> dict:
    """{Px, Pz, Ry_deg, ...: value} of values already in file units, one per design variable."""
    return {v.report_name: float(x) for v, x in zip(problem.design, values)}


def design_from_file_units(problem, values) -> np.ndarray:
    """Design values in file units (m, deg), one per variable of ``problem.design`` in its order
    -> the design vector in SI (m, rad): the inverse of DesignVar.to_file_units (design_dict)."""
    values = [float(x) for x in values]
    if len(values) != len(problem.design):
        raise ValueError(f"{len(values)} values for {len(problem.design)} design variables")
    return problem.design_from_file_units(values)


def unreachable_limbs(problem, ev: dict) -> list[dict]:
    """Limbs the IK cannot reach, with the reason, from an ``evaluate`` output (problem/constraints.py)."""
    return [{"limb": problem.robot.contacts[k].limb, "contact": problem.robot.contacts[k].name,
             "reason": "; ".join(reasons)} for k, reasons in limb_reasons(problem, ev)]


def joints_list(problem, q, tau, with_torques: bool = True) -> list[dict]:
    rows = []
    for j in problem.robot.joints:
        rows.append({
            "number": j.number,
            "name": j.name,
            "angle_deg": float(np.degrees(q[j.index])) if q is not None and np.isfinite(q[j.index]) else None,
            "torque_Nm": float(tau[j.index]) if (with_torques and tau is not None) else None,
            "torque_max_Nm": j.torque_max_Nm,
        })
    return rows


def contacts_list(problem, W_world) -> list[dict] | None:
    """[{name, force_N, moment_Nm}] per robot contact of wrenches W_world (6, n_contacts), world
    frame, on the robot, at the contact points (PostureProblem.contact_wrenches); None for None."""
    if W_world is None:
        return None
    W = np.asarray(W_world, float)
    return [{"name": c.name, "force_N": W[:3, k].tolist(), "moment_Nm": W[3:, k].tolist()}
            for k, c in enumerate(problem.robot.contacts)]


def metrics_dict(m) -> dict:
    return {k: float(v) for k, v in zip(METRIC_NAMES, np.asarray(m, float))}


def objective_dict(problem, value) -> dict | None:
    if problem.objective is None:
        return None
    return {"name": problem.objective.name, "sense": problem.objective.sense,
            "value": None if value is None else float(value)}


def posture_summary(problem, design) -> dict:
    """Everything ``evaluate`` reports at one design; torques are None where the IK fails."""
    ev = problem.evaluate(design)
    bad = unreachable_limbs(problem, ev)
    viol = problem.violations(ev)
    ok = not bad  # every limb reached: the torques are a posture's (the verdict is "feasible")
    return {
        "problem": problem.name,
        "pose": pose_dict(ev["pose"]),
        "design": design_dict(problem, design),
        "ik_ok": ok,
        "unreachable": bad,
        # where a limb is not reached, the angles are where the IK stopped (past a limit, or not closed)
        "joints": joints_list(problem, ev["q"], ev["tau_Nm"], with_torques=ok),
        "metrics": metrics_dict(ev["metrics"]) if ok else None,
        "objective": objective_dict(problem, ev["objective"][0] if ok else None),
        "feasible": bool(viol.feasible[0]),
        "violations": viol.as_dict(),
    }
