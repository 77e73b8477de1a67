"""The statics objectives of a design, for ``evaluate*``: the largest push at each posture
(PushObjective), or a torque objective with the wrenches that optimize it (BalancedObjective).

For a problem with ``forces: equilibrium`` and the objective kind ``max_push_force``
(posture_opt/model/objectives.py), the objective at a posture (pose, q) is

    P*(pose, q) = max { -d . sum_palms f_c : W balances the weight mg at the COG, friction,
                        unilateral normals, CoP in the soles, |tau(W)| <= tau_max }   [N]

(the ``max_push`` program of equilibrium.py, parametrized once, one re-solve per posture), and
the joint torques reported are those of the maximizing wrenches, tau = sum_c J_c^T w_c.

The point's ``statics`` constraint group (posture_opt/problem/constraints.py) holds the statics
violation ``v``, dimensionless, >= 0 (its columns of the outputs ``violation`` and ``excess``):

    v = 0                     P* >= 0: the posture holds some push >= 0
    v = -P* / mg              P* < 0: it can only hold a pull
    v = max_i |tau_i|/tau_max_i - 1 of the least-loading balance at P = 0 without torque limits,
                              when the program is infeasible but balance without the limits is not
    v = 1                     when no wrenches within friction and the feet balance it at all
    v = inf                   a solver status other than optimal/infeasible (objective NaN)

The objective is NaN wherever P* is not a number (IK failure, infeasible, solver failure).
At points that are no posture (IK-failing rows) the program is not solved: torques NaN,
the statics group NaN ("not evaluated", which the verdict counts as not met).

A torque objective under ``forces: equilibrium`` (BalancedObjective, issue 11 item 2): the
objective at a posture is F* of balanced.py's convex program (the wrenches that optimize F,
balancing mg and the push P = statics.push.force_N within friction, CoP and torque limits), its
torques those of the optimal wrenches, and the same statics violation with the push fixed:

    v = 0                     the program is feasible (some wrenches balance the push)
    v = max_i |tau_i|/tau_max_i - 1 of the least-loading balance at P = force_N without torque
                              limits, when only the limits make it infeasible
    v = 1, v = inf            as above (no balance at all; a solver status not definite)
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np

from .balanced import BalancedProgram, objective_function
from .contacts import PostureBatch, PostureData, batch_torques, statics_spec, unit_direction, world_wrenches
from .equilibrium import Statics
from .lp import DEFINITE
from .rows import local_slices

NO_BALANCE_VIOLATION = 1.0


class PushObjective:
    """The largest-push evaluator of one problem family (built once, shared by with_params copies).

    Its compiled parts (the statics programs, the posture batch) depend on the contact set,
    friction, cone and torsion only; the weight, the push size and direction are data of each
    solve, given by :meth:`bound` (one problem's values, nothing built).

    A batch (``fill``) takes the kinematics of all its reachable postures in one mapped CasADi
    call (contacts.PostureBatch) and the largest-push programs' data all at once
    (Statics.solve_batch: the fast path of lp.py, the LP data of every posture in one mapped
    CasADi call), then solves one program per posture (Clarabel)."""

    def __init__(self, problem):
        s = problem.statics
        self.spec = statics_spec(problem, s.friction_cone, s.push_direction, torsion=s.torsion)
        self.statics = Statics(self.spec, problem.robot.n_joints)
        self.weight_N = float(problem.weight_N)
        self.tau_max = problem.torque_max_Nm.astype(float)
        self._postures = PostureBatch(problem)
        self._metrics = problem.f("metrics")
        self._group_index = [g.name for g in problem.constraint_groups].index("statics")

    def bound(self, problem) -> "PushObjective":
        """This evaluator with ``problem``'s weight and push direction (its programs shared)."""
        new = copy.copy(self)
        new.spec = replace(self.spec, push_direction=unit_direction(problem.statics.push_direction, str(problem.path)))
        new.statics = self.statics.rebound(new.spec)
        new.weight_N = float(problem.weight_N)
        return new

    def at_data(self, data: PostureData) -> dict:
        """P* and its torques at one posture: objective [N], tau_Nm (n,), violation, status."""
        return self._answer(data, self.statics.solve(data, self.weight_N, None, "max_push"))

    def many(self, poses, qs) -> list[dict]:
        """:meth:`at_data` at each row of poses (N, 6), qs (N, n), batched."""
        datas = self._postures(poses, qs)
        return [self._answer(d, r) for d, r in zip(datas, self.statics.solve_batch(datas, self.weight_N, None,
                                                                                      "max_push"))]

    def _answer(self, data: PostureData, r) -> dict:
        """The answer dict of one largest-push result: objective, tau_Nm, W_world (6, n_c: the
        wrenches whose torques tau_Nm are, world, on the robot; None without), violation, status."""
        if r.ok:
            v = max(0.0, -r.value / self.weight_N)
            return {"objective": r.value, "tau_Nm": r.tau_Nm, "W_world": r.W_world, "violation": v,
                    "status": "optimal"}
        nan = np.full(self.tau_max.shape, np.nan)
        if r.status != "infeasible":
            return {"objective": np.nan, "tau_Nm": nan, "W_world": None, "violation": np.inf, "status": r.status}
        relaxed = self.statics.solve(data, self.weight_N, 0.0, "max_ratio", drop=("torque_limits",))
        if relaxed.ok:
            return {"objective": np.nan, "tau_Nm": relaxed.tau_Nm, "W_world": relaxed.W_world,
                    "violation": max(relaxed.value - 1.0, 1e-12), "status": "infeasible"}
        if relaxed.status == "infeasible":
            return {"objective": np.nan, "tau_Nm": nan, "W_world": None, "violation": NO_BALANCE_VIOLATION,
                    "status": "infeasible"}
        return {"objective": np.nan, "tau_Nm": nan, "W_world": None, "violation": np.inf, "status": relaxed.status}

    def fill(self, out: dict, ik_ok: np.ndarray, q=None) -> dict:
        """Replace objective, tau_Nm, metrics and the statics group's violation and excess of an
        evaluate(_batch) / evaluate_q output (arrays (N, k)) by their statics values, solved at
        the rows where ``ik_ok``; q (N, n) the joint angles where the output has none."""
        pose, q = np.atleast_2d(out["pose"]), np.atleast_2d(out["q"] if q is None else q)
        N, n = q.shape
        obj = np.full((N, 1), np.nan)
        tau = np.full((N, n), np.nan)
        viol = np.full(N, np.nan)
        rows = np.flatnonzero(ik_ok)
        for i, r in zip(rows, self.many(pose[rows], q[rows])):
            obj[i, 0], tau[i], viol[i] = r["objective"], r["tau_Nm"], r["violation"]
        met = np.full((N, out["metrics"].shape[1]), np.nan)
        fin = np.all(np.isfinite(tau), axis=1)
        if fin.any():
            met[fin] = np.array(self._metrics.map(int(fin.sum()))(tau[fin].T)).T
        k = self._group_index
        violation, excess = np.array(out["violation"], float), np.array(out["excess"], float)
        violation[:, k], excess[:, k] = viol, viol
        out.update(objective=obj, tau_Nm=tau, metrics=met, violation=violation, excess=excess)
        return out


class BalancedObjective(PushObjective):
    """A torque objective under forces: equilibrium (one problem, built once, cached by it).

    A batch takes the kinematics of its postures in one mapped call (PostureBatch), the
    programs' data in one mapped call (balanced.BalancedProgram), then one Clarabel solve per
    posture; the postures where the program is infeasible get their violation from one batch of
    relaxed least-loading programs (the fast path of equilibrium.Statics). ``fill`` is
    PushObjective's; answers also carry ``W_world`` (6, n_c), the optimal world wrenches."""

    def __init__(self, problem):
        super().__init__(problem)
        self.kind = problem.objective.kind
        self.push_N = float(problem.statics.push_force_N)
        self.limits = "torque_limits" in problem.constraints
        self.program = BalancedProgram(self.spec, problem.robot.n_joints, self.kind.name, self.limits)
        self.slices = local_slices(self.spec)
        self._objective = objective_function(self.kind, self.tau_max)
        self._objective_maps: dict = {}

    def bound(self, problem) -> "BalancedObjective":
        new = super().bound(problem)
        new.push_N = float(problem.statics.push_force_N)
        return new

    def at_data(self, data: PostureData) -> dict:
        return self.solve([data])[0]

    def many(self, poses, qs) -> list[dict]:
        """The answer at each row of poses (N, 6), qs (N, n): one program each, data batched."""
        return self.solve(self._postures(poses, qs))

    def solve(self, datas) -> list[dict]:
        """The answers (dicts as :meth:`at`'s, with W_world) at PostureData ``datas``."""
        if not datas:
            return []
        d = self.spec.push_direction
        answers = list(self.program.solve_many(datas, self.weight_N, self.push_N, d))
        for i, (raw, _, _) in enumerate(answers):
            if raw not in DEFINITE:  # once more on a fresh solver (solve_many dropped the old one)
                answers[i] = next(self.program.solve_many([datas[i]], self.weight_N, self.push_N, d))
        nan = np.full(self.tau_max.shape, np.nan)
        out = [{"objective": np.nan, "tau_Nm": nan, "W_world": None, "violation": np.inf, "status": raw}
               for raw, _, _ in answers]
        ok = [i for i, (raw, _, _) in enumerate(answers) if raw == "optimal"]
        if ok:
            ok_datas = [datas[i] for i in ok]
            W = world_wrenches(self.spec, self.slices, ok_datas, np.stack([answers[i][1] for i in ok]))
            tau = batch_torques(ok_datas, W)
            F = self._F(tau)
            for j, i in enumerate(ok):
                out[i].update(objective=float(F[j]), tau_Nm=tau[j], W_world=W[j], violation=0.0, status="optimal")
        bad = [i for i, (raw, _, _) in enumerate(answers) if raw == "infeasible"]
        relaxed = self.statics.solve_batch([datas[i] for i in bad], self.weight_N, self.push_N, "max_ratio",
                                           drop=("torque_limits",))
        for i, r in zip(bad, relaxed):
            if r.ok:
                out[i].update(tau_Nm=r.tau_Nm, W_world=r.W_world, violation=max(r.value - 1.0, 1e-12))
            elif r.status == "infeasible":
                out[i].update(violation=NO_BALANCE_VIOLATION)
            else:
                out[i].update(status=r.status)
        return out

    def _F(self, tau) -> np.ndarray:
        """F (M,) of torques (M, n): the kind's exact expression, one mapped call."""
        M = tau.shape[0]
        if M not in self._objective_maps:
            if len(self._objective_maps) >= 128:
                self._objective_maps.clear()
            self._objective_maps[M] = self._objective.map(M)
        return np.array(self._objective_maps[M](tau.T)).ravel()


__all__ = ["PushObjective", "BalancedObjective", "NO_BALANCE_VIOLATION", "world_wrenches"]
