"""The IPOPT NLP of a statics objective (``max_push_force``, forces: equilibrium).

Variables x = (d, q, w): the design d, the joint angles q, and the local contact wrenches w
(posture_opt/statics/rows.py: per contact (f, m) in its own frame, f only at the palms). With
pose(d) the body pose, T_c = problem.f('fk')(pose, q) (a point contact's rotation R_c the target
frame's: statics/contacts.py point_normal_frames), p_cog = pose[:3] (under gravity the
whole-body COM problem.f('com')(pose, q), with the robot's weight; torque_map has the weights' torques):

    maximize    P(pose, q, w) = -d_push . sum_palms R_c f_c            the push [N]
    subject to  r_kept(pose(d), q) = 0                                  the closure groups (nlp.py)
                balance(pose, q, w) = 0                                 forces and moments about the COG
                -tau_max <= torque_map(pose, q, W(w)) <= tau_max        the one torque mapping (where
                                                                        torque_limits are declared)
                cone / unilateral / CoP / torsion rows (w) >= 0         statics rows (rows.py)
                P(pose, q, w) >= 0                                      a push, not a pull
                lower <= d <= upper, joint position limits              bounds on x (nlp.py)

The balance, torque, cone and push rows are the constraint layer's ``statics`` group in its
NLP form: its verdict at x is their worst excess over the weight mg (N rows; Nm rows over
mg x 1 m; torques over tau_max), the same normalization as the statics violation v.

The weight mg, the push size P_0 and the unit push direction d_push are not numbers of the
NLP but entries of its parameter vector, after the problem's own parameters (problem/params.py):
p = (p_problem, mg, P_0, d_push) (STATICS_P), so that one compiled NLP serves every weight, push
and direction (``problem.with_params`` of a push parameter compiles nothing); the cache key holds
only what the rows are built of (options, cone, torsion; the objective kind for a torque one).

The wrenches enter as ipopt.py's extra variables ``s``: the backend's multi-start, status map
and recomputation (make_result: the largest push re-solved by the LP at the final (d, q)) are
unchanged. A start's wrenches are the LP's maximizing wrenches at that start (when the LP is
optimal there), else the soles carrying mg/2 each.

A torque objective under forces: equilibrium (issue 11 item 2; posture_opt/statics/balanced.py)
gets the same NLP with the push fixed and the objective the torque kind's own, through the
SmoothOps reformulation of ipopt.py (epigraph variables s after the wrenches, x = (d, q, w, s)):

    maximize    g(tau, s) = sign * F(tau) as ipopt.py reformulates it, tau = torque_map(pose, q, W(w))
    subject to  the closure, balance, torque-limit and cone/CoP/torsion rows above,
                P(pose, q, w) - P_0 = 0, P_0 = statics.push.force_N   the push, fixed [N]
                rows(tau, s) >= 0                                       epigraph rows (smooth.py)

Its starts' wrenches are the balanced program's optimal ones at the start (statics/design.py
BalancedObjective), else the soles carrying mg/2 and the palms force_N/2 each along their normals.
"""

from __future__ import annotations

import time
from dataclasses import replace

import casadi as ca
import numpy as np

from . import nlp as nlp_mod
from ..base import sense_sign
from .smooth import SmoothOps
from ...statics.contacts import point_normal_frames
from ...statics.rows import local_slices, statics_rows


class _WrenchStart:
    """(d, q, problem) -> the start values of w: the LP's wrenches at that posture, in the local
    frames (else the soles carrying mg/2 each)."""

    def __init__(self, slices):
        self.slices = slices

    def __call__(self, d, q, problem):
        po = problem._push_objective()
        fallback = np.zeros(self.slices[-1].stop)
        for c, sl in zip(po.spec.contacts, self.slices):
            if not c.pushes:
                fallback[sl.start + 2] = problem.weight_N / 2
        pose = problem.pose_of(np.asarray(d, float).ravel())
        q = np.asarray(q, float).ravel()
        try:
            from ...statics.contacts import posture_data

            data = posture_data(problem, pose, q)
            r = po.statics.solve(data, po.weight_N, None, "max_push")
        except Exception:  # noqa: BLE001 - a start without a good guess still runs
            return fallback
        if not r.ok:
            return fallback
        x = np.zeros(self.slices[-1].stop)
        for k, sl in enumerate(self.slices):
            R = data.R_world_c[k]
            x[sl.start:sl.start + 3] = R.T @ r.W_world[:3, k]
            if sl.stop - sl.start == 6:
                x[sl.start + 3:sl.stop] = R.T @ r.W_world[3:, k]
        return x


class _BalancedStart:
    """(d, q, problem) -> the start values of (w, s): the balanced program's optimal wrenches at
    that posture in the local frames (else the soles carrying mg/2 and the palms force_N/2 each),
    and the epigraph variables' exact values there."""

    def __init__(self, slices, init):
        self.slices, self.init = slices, init

    def __call__(self, d, q, problem):
        bo = problem._push_objective()
        w = np.zeros(self.slices[-1].stop)
        for c, sl in zip(bo.spec.contacts, self.slices):
            w[sl.start + 2] = bo.push_N / 2 if c.pushes else bo.weight_N / 2
        d = np.asarray(d, float).ravel()
        q = np.asarray(q, float).ravel()
        try:
            from ...statics.contacts import posture_data

            data = posture_data(problem, problem.pose_of(d), q)
            r = bo.at_data(data)
        except Exception:  # noqa: BLE001 - a start without a good guess still runs
            r = {"status": "failed"}
        if r["status"] == "optimal":
            for k, sl in enumerate(self.slices):
                R = data.R_world_c[k]
                w[sl.start:sl.start + 3] = R.T @ r["W_world"][:3, k]
                if sl.stop - sl.start == 6:
                    w[sl.start + 3:sl.stop] = R.T @ r["W_world"][3:, k]
        s = np.array(self.init(d, q, w, problem.param_values)).ravel()
        return np.concatenate([w, s])


STATICS_P = ("weight_N", "push_N", "push_direction_x", "push_direction_y", "push_direction_z")
PUSH_ROW, PUSH_NOTE = "push = P_0", "P_0 N"  # the compiled NLP's placeholders for the push P_0 (bound per problem)


def statics_values(problem) -> np.ndarray:
    """The NLP's statics entries of p (STATICS_P) for ``problem``: mg [N], the push P_0 [N] (0 where
    none is declared: the largest-push NLP does not read it), the unit direction (as the LP's)."""
    po = problem._push_objective()
    push = getattr(po, "push_N", None)
    return np.concatenate([[po.weight_N, 0.0 if push is None else push], po.spec.push_direction]).astype(float)


def build_push_nlp(problem, options, profile_file: str = "profile"):
    """The NLP above bound to the problem (nlp.bind, p = its parameters then the statics entries),
    or a message when dropped closure rows are off; compiled once per problem family, options
    and cone/torsion (weight, push and direction are entries of p). A torque objective (under
    forces: equilibrium): its NLP with the push fixed (the module docstring's second program)."""
    st = problem.statics
    balanced = not problem.objective.kind.statics
    key = ("balanced-nlp" if balanced else "push-nlp", nlp_mod.options_key(options), st.friction_cone, st.torsion)
    if balanced:
        key += (problem.objective.name, "torque_limits" in problem.constraints)
    raw, mg_rows = problem.compiled.solver(key, lambda: _compile_push_nlp(problem, options, profile_file, balanced))
    values = statics_values(problem)
    bound = nlp_mod.bind(raw, problem, np.concatenate([problem.param_values, values]))
    if isinstance(bound, str):
        return bound
    mg, push = values[0], values[1]
    scale = np.where(mg_rows, raw.row_scale * mg, raw.row_scale)  # the verdict's normalization by mg
    if not balanced:
        return replace(bound, row_scale=scale)
    names = tuple(f"push = {push:g} N" if r == PUSH_ROW else r for r in raw.row_names)
    notes = tuple(n.replace(PUSH_NOTE, f"{push:g} N") for n in raw.notes)
    return replace(bound, row_scale=scale, row_names=names, notes=notes)


def _compile_push_nlp(problem, options, profile_file: str, balanced: bool = False):
    """(the NLP, its rows' mask of those normalized by mg): the NLP's scale holds 1 N there."""
    t0 = time.perf_counter()
    n = problem.robot.n_joints
    po = problem._push_objective()
    spec = po.spec
    slices = local_slices(spec)
    w = ca.SX.sym("w", slices[-1].stop)
    sym = nlp_mod.posture_symbols(problem)
    q, pose, dq = sym.q, sym.pose, sym.dq
    p_statics = ca.SX.sym("statics", len(STATICS_P))  # STATICS_P: mg, P_0, d_push
    weight, push, direction = p_statics[0], p_statics[1], p_statics[2:5]
    p = ca.vertcat(sym.p, p_statics)
    closure, closure_names, closure_places = sym.closure, sym.closure_names, sym.closure_places

    T = problem.f("fk")(pose, q)
    T = list(T) if isinstance(T, (tuple, list)) else [T]
    for k, R_target in point_normal_frames(problem):  # the cone about the environment's normal
        T[k] = ca.vertcat(ca.horzcat(ca.DM(R_target), T[k][:3, 3]), ca.DM([[0.0, 0.0, 0.0, 1.0]]))
    # the weight at the body point, or under gravity at the whole-body COM (torque_map then has the weights' torques)
    p_cog = problem.f("com")(pose, q) if problem.gravity_mps2 is not None else pose[:3]
    rows = statics_rows(spec, T, p_cog, w, weight, direction)
    tau = problem.f("torque_map")(pose, q, rows.W_world)
    limits = "torque_limits" in problem.constraints  # inside the statics group under equilibrium
    tmax = problem.torque_max_Nm
    tau_rows = tau if limits else ca.SX(0, 1)  # Nm, as the torque NLP's rows
    n_tau = tau_rows.shape[0]
    n_eq, n_in = rows.equalities.shape[0], rows.inequalities.shape[0]
    n_kept = closure.shape[0]
    tmax = tmax[:n_tau]
    # the push: >= 0 (maximized), or P - P_0 = 0 (a torque objective: the push the wrenches balance)
    push_row, push_hi = (rows.push_N - push, 0.0) if balanced else (rows.push_N, np.inf)
    if balanced:  # the torque objective of model/objectives.py, as ipopt.py reformulates it
        ops = SmoothOps(options.abs_smoothing_eps, options.softmin_temperature)
        ref = ops.finish(problem.objective.kind.expr(tau, ca.DM(problem.torque_max_Nm), ops), sense_sign(problem))
        f, s, epi = -ref.objective, ref.variables, ref.rows
    else:
        f, s, epi = -rows.push_N, ca.SX(0, 1), ca.SX(0, 1)
    n_epi = epi.shape[0]
    g = ca.vertcat(closure, rows.equalities, tau_rows, rows.inequalities, push_row, epi)
    lbg = np.concatenate([np.zeros(n_kept + n_eq), -tmax, np.zeros(n_in), [0.0], np.zeros(n_epi)])
    ubg = np.concatenate([np.zeros(n_kept + n_eq), tmax, np.full(n_in, np.inf), [push_hi], np.full(n_epi, np.inf)])
    tau_names = [f"tau {j.name}" for j in problem.robot.joints] if limits else []
    push_name = PUSH_ROW if balanced else "push >= 0"
    row_names = tuple(closure_names + list(rows.eq_names) + tau_names + list(rows.ineq_names) + [push_name]
                      + [f"epigraph {k}" for k in range(n_epi)])
    n_statics = n_eq + n_tau + n_in + 1
    row_groups = tuple(closure_places + [(nlp_mod.STATICS, k) for k in range(n_statics)] + [None] * n_epi)
    # N rows over mg, Nm rows over mg x 1 m (mg bound per problem: build_push_nlp)
    mg_rows = np.concatenate([np.zeros(n_kept, bool), np.ones(n_eq, bool), np.zeros(n_tau, bool),
                              np.ones(n_in + 1, bool), np.zeros(n_epi, bool)])
    scale = np.concatenate([np.ones(n_kept + n_eq), tmax, np.ones(n_in + 1 + n_epi)])
    n_extra = w.shape[0] + s.shape[0]
    lbx, ubx = nlp_mod.x_bounds(problem, n_extra)
    x = ca.vertcat(dq, w, s)
    solver = nlp_mod.compile_nlp("balanced_nlp" if balanced else "push_nlp", x, f, g, options, profile_file, p)
    notes = (f"statics NLP: {w.shape[0]} local wrench variables, {n_eq} balance equalities, "
             f"{n_in} cone/CoP rows ({spec.cone}), torques by torque_map",)
    if balanced:
        notes += (f"torque objective {problem.objective.name} with the push fixed at {PUSH_NOTE}", *ref.notes)
        init = ca.Function("extra_init", [sym.d, q, w, sym.p], [ref.variables_init])
        start = _BalancedStart(slices, init)
    else:
        start = _WrenchStart(slices)
    nlp = nlp_mod.PostureNLP(solver, problem.n_design, n, n_extra, lbx, ubx, lbg, ubg, row_names, row_groups,
                             start, ca.Function("constraints", [x, p], [g]), notes,
                             time.perf_counter() - t0, scale, sym.constant_rows, sym.constant_names,
                             ca.Function("program", [x, p], [f, g]))
    return nlp, mg_rows
