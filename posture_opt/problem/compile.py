"""The CasADi compiler of a problem: every Function a backend consumes, built once from the robot,
the design, the contact targets, the objective(s) and the constraint groups.

    pose(d)                  the body pose: the designed components d, the others fixed
    q = IK(p)                the planar IK (model/ik.py) or the numerical one (model/ik_numeric.py)
    T_world_c, J_c           forward kinematics and geometric Jacobians of the contact frames
    tau = sum_c J_c^T w_c (+ gravity)   torques; closure residuals; metrics; the objective

The Functions (``ik``, ``fk``, ``jacobians``, ``torque_map``, ``torques``, ``closure``, ``evaluate``,
``evaluate_q``, ...) take the parameter vector ``p`` as their last input where the problem has
parameters (problem/params.py: the slots of contact values bound at call time).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from . import constraints as cons
from ..model import ik as ik_mod
from ..model import ik_numeric
from ..model.objectives import EXACT, METRIC_NAMES, metrics
from ..model.robot import Robot
from ..model.kinematics import forward_kinematics, jacobian_ad


def pose_expr(design, fixed_pose, d):
    pose = [ca.SX(float(v)) for v in fixed_pose]
    for k, v in enumerate(design):
        if v.joint is None:  # a designed joint angle enters the IK and q, not the pose
            pose[v.index] = d[k]
    return ca.vertcat(*pose)


def build_functions(robot: Robot, ik_setup, design, fixed_pose, targets, objective, groups, slots=None,
                    n_params: int = 0, objectives=(), gravity_mps2=None) -> dict:
    """Compile every Function of the model once.

    ``evaluate`` (design -> everything, q from the IK) and ``evaluate_q`` (design, q -> the same
    without the IK) both output ``violation`` and ``excess`` (n_groups,): each constraint
    group's worst and summed row excess (problem/constraints.py), in the order of ``groups``, and
    ``objectives`` (k,): every objective of ``objectives`` (NaN for a statics kind: filled in
    later, as ``objective``). ``objectives_of_tau`` gives the torque kinds' values of given torques.

    Parameters (problem/params.py): ``slots`` maps a file key path (("contacts", c, "position_m", i),
    ..., ("body_pose", "design", var, "lower")) to its index in the parameter vector p
    (n_params,); those numbers enter as p's entries, so the Functions that depend on them (ik,
    closure, torques, evaluate, evaluate_q) take ``p`` as their last input. Without parameters
    the expressions are exactly the constant ones.

    ``gravity_mps2`` (3,) or None: the links' weights join every torque (torque_map, and so
    torques, evaluate, evaluate_q and the NLPs built on them): tau = sum_c J_c^T w_c +
    tau_gravity (model/gravity.py), with ``com`` (pose, q) -> the whole-body COM and
    ``gravity_torques`` (pose, q) -> tau_gravity; None: the expressions exactly as without.
    """
    slots = dict(slots or {})
    n = robot.n_joints
    pose = ca.SX.sym("pose", 6)
    q = ca.SX.sym("q", n)
    P = ca.SX.sym("p", n_params)
    W = ca.SX.sym("W", 6, len(targets))
    frames = forward_kinematics(robot, pose, q)
    names = [t.name for t in targets]
    jac = [jacobian_ad(robot, frames, c, q) for c in names]
    tau_map = sum((ca.mtimes(J.T, W[:, k]) for k, J in enumerate(jac)), ca.SX.zeros(n, 1))
    fns = {}
    if gravity_mps2 is not None:
        from ..model import gravity

        tau_g = gravity.gravity_torques(robot, frames, q, gravity_mps2)
        tau_map = tau_map + tau_g
        fns["com"] = ca.Function("com", [pose, q], [gravity.com_world(robot, frames)], ["pose", "q"], ["com_world_m"])
        fns["gravity_torques"] = ca.Function("gravity_torques", [pose, q], [tau_g], ["pose", "q"], ["tau_gravity_Nm"])

    def target_vec(t, key, values):
        """A contact target's 3-vector: numbers, or p's entries where the file references a parameter."""
        keys = [("contacts", t.name, key, i) for i in range(3)]
        if not any(k in slots for k in keys):
            return values
        return ca.vertcat(*[P[slots[k]] if k in slots else float(v) for k, v in zip(keys, values)])

    position = {t.name: target_vec(t, "position_m", t.position_m) for t in targets}
    W_fixed = ca.horzcat(*[ca.vertcat(target_vec(t, "force_N", t.force_N), target_vec(t, "moment_Nm", t.moment_Nm))
                           for t in targets])
    closure = []
    for t in targets:
        closure.append(ik_numeric.closure_residual(frames.T_world_contact[t.name], position[t.name], t.R_world,
                                                   robot.contact(t.name).closure))
    closure = ca.vertcat(*closure)

    fns["fk"] = ca.Function("fk", [pose, q], [frames.T_world_contact[c] for c in names],
                            ["pose", "q"], [f"T_world_{c}" for c in names])
    fns["joint_frames"] = ca.Function("joint_frames", [pose, q], list(frames.T_world_joint),
                                      ["pose", "q"], [f"T_world_{j.name}" for j in robot.joints])
    fns["jacobians"] = ca.Function("jacobians", [pose, q], jac, ["pose", "q"], [f"J_{c}" for c in names])
    fns["torque_map"] = ca.Function("torque_map", [pose, q, W], [tau_map], ["pose", "q", "W"], ["tau_Nm"])
    tau_fixed = ca.substitute(tau_map, ca.vec(W), ca.vec(W_fixed))
    fns["torques"] = ca.Function("torques", [pose, q, P], [tau_fixed], ["pose", "q", "p"], ["tau_Nm"])
    fns["closure"] = ca.Function("closure", [pose, q, P], [closure], ["pose", "q", "p"], ["residual"])
    tau_sym = ca.SX.sym("tau", n)
    fns["metrics"] = ca.Function("metrics", [tau_sym], [metrics(tau_sym, ca.DM(robot.torque_max_Nm))], ["tau_Nm"],
                                 ["metrics"])

    # designed joint angles (ik_setup.designed, design order): an input of the IK, which takes them
    # as given (fixed numbers of each chain's LM, as locked joints), and their entries of q
    designed = tuple(getattr(ik_setup, "designed", ()))
    q_design = ca.SX.sym("q_design", len(designed))
    q_given = [ca.SX(float(v)) for v in ik_setup.q_fix]
    for k, i in enumerate(designed):
        q_given[i] = q_design[k]
    q_given = ca.vertcat(*q_given) if n else ca.SX(0, 1)
    if ik_setup.method == "planar":
        target_map = {t.name: (position[t.name], float(t.rpy_rad[1])) for t in targets}
        q_ik, margin, lateral, excess = ik_mod.planar_ik(robot, ik_setup.plans, pose, target_map)
        # the planar IK gives 0 to every joint it does not solve: those hold their given values
        # (locked, or designed), as numeric_ik's q_fix and IPOPT's bounds hold them
        solved = {i for plan in ik_setup.plans for i in plan.pitch}
        q_ik = ca.vertcat(*[q_ik[i] if i in solved else q_given[i] for i in range(n)])
    else:
        target_map = {t.name: (position[t.name], t.R_world) for t in targets}
        q_ik, margin, lateral, excess = ik_numeric.numeric_ik(robot, ik_setup.chains, pose, target_map,
                                                              q_given if designed else ik_setup.q_fix,
                                                              ik_setup.seed_q)
    fns["ik"] = ca.Function("ik", [pose, q_design, P], [q_ik, margin, lateral, excess],
                            ["pose", "q_design", "p"], ["q", "reach_margin", "lateral_error_m", "limit_excess_rad"])

    d = ca.SX.sym("design", len(design))
    pose_d = pose_expr(design, fixed_pose, d)
    q_d, margin_d, lateral_d, excess_d = fns["ik"](pose_d, ca.vertcat(*[d[k] for k, v in enumerate(design)
                                                                         if v.joint is not None]), P)
    tau_max = ca.DM(robot.torque_max_Nm)
    has_expr = objective is not None and objective.kind.expr is not None  # a statics kind: filled in later
    bounds = {}
    box = [(v, v.file_key + ("lower",), v.file_key + ("upper",)) for v in design]
    if any(lo in slots or hi in slots for _, lo, hi in box):
        scale = [np.radians(1.0) if v.unit == "deg" else 1.0 for v in design]
        bounds["design_bounds"] = (
            ca.vertcat(*[P[slots[lo]] * k if lo in slots else v.lower for (v, lo, _), k in zip(box, scale)]),
            ca.vertcat(*[P[slots[hi]] * k if hi in slots else v.upper for (v, _, hi), k in zip(box, scale)]))

    def values(tau):
        return ca.vertcat(*[o.kind.expr(tau, tau_max, EXACT) if o.kind.expr is not None else ca.SX(np.nan)
                            for o in objectives]) if objectives else ca.SX(0, 1)

    fns["objectives_of_tau"] = ca.Function("objectives_of_tau", [tau_sym], [values(tau_sym)], ["tau_Nm"],
                                           ["objectives"])

    def measured(q_at):
        """tau, objective and the groups' (violation, excess) at (pose(d), q_at)."""
        tau = fns["torques"](pose_d, q_at, P)
        obj = objective.kind.expr(tau, tau_max, EXACT) if has_expr else ca.SX(np.nan)
        rows = cons.group_rows(groups, robot, design=d, closure=fns["closure"](pose_d, q_at, P),
                               reach_margin=margin_d, q=q_at, tau_ratio=tau / tau_max)
        return tau, obj, cons.measure(groups, rows, bounds)

    tau_d, obj, (viol, total) = measured(q_d)
    fns["evaluate"] = ca.Function(
        "evaluate", [d, P], [pose_d, q_d, tau_d, metrics(tau_d, tau_max), obj, margin_d, lateral_d, excess_d, viol,
                             total, values(tau_d)],
        ["design", "p"], ["pose", "q", "tau_Nm", "metrics", "objective", "reach_margin", "lateral_error_m",
                          "limit_excess_rad", "violation", "excess", "objectives"])

    # the same quantities from an explicit joint vector (IPOPT's answer, trajectories): no IK
    q_in = ca.SX.sym("q", n)
    tau_q, obj_q, (viol_q, total_q) = measured(q_in)
    fns["evaluate_q"] = ca.Function(
        "evaluate_q", [d, q_in, P], [pose_d, tau_q, metrics(tau_q, tau_max), obj_q,
                                     fns["closure"](pose_d, q_in, P), viol_q, total_q, values(tau_q)],
        ["design", "q", "p"], ["pose", "tau_Nm", "metrics", "objective", "closure", "violation", "excess",
                               "objectives"])
    return fns


__all__ = ["build_functions", "pose_expr", "METRIC_NAMES"]
