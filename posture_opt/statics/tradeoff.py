"""The push trade-off of a Pareto problem whose primary is the largest push (issue 11).

A problem with ``forces: equilibrium`` and ``objectives: [max_push_force, K_2, ...]`` (K_j torque
kinds convex in the wrenches, posture_opt/statics/balanced.py) asks: how much of kind K_j can a
posture keep while it holds a push P? At a posture theta = (pose, q) with largest push
F*(theta) (statics/design.py), and a push level P in [0, F*(theta)] [N],

    K_j(theta, P) = the optimum of K_j over the contact wrenches that balance the weight and
                    the push P, within friction, CoP, torsion and the torque limits
                    (balanced.py's program of K_j with push_N = P: an LP or QP)

Each K_j optimizes its own wrenches at that push. The trade-off is the set of the pairs
(P, K_2(theta, P), ...) over postures theta and push levels 0 <= P <= F*(theta); its front is
the non-dominated part: for min_remaining_torque, at each push the most torque margin any posture
keeps while holding it. It is single-level: the eps-constraint NLP over (posture, q, wrenches,
push) traces the same set (backends/ipopt/eps.py), and NSGA-II carries the push as a gene
(backends/nsga2.py: P = s F*(theta), s in [0, 1]).

A posture evaluated alone (``problem.evaluate*``) has objectives (F*(theta), K_j(theta,
F*(theta))): the lexicographic point, K_j at its largest push (:func:`at_push` with P = F*).

``at_push`` returns NaN where the program is not solved to optimality (a push above F*(theta)
by more than Clarabel's tolerance, a solver failure): such a point is not on any front.
"""

from __future__ import annotations

import copy

import numpy as np

from .balanced import BalancedProgram, objective_function
from .contacts import PostureBatch
from .contacts import batch_torques, world_wrenches
from .rows import local_slices


def applies(problem) -> bool:
    """The problem's objectives are the largest push first, then torque kinds, under equilibrium."""
    objs = getattr(problem, "objectives", ())
    return (len(objs) > 1 and problem.forces == "equilibrium" and bool(objs[0].kind.statics)
            and all(not o.kind.statics for o in objs[1:]))


class PushTradeoff:
    """The programs K_j(theta, P) of one problem family (built once, shared by with_params copies:
    the weight and the push direction are data of each solve, bound per problem by :meth:`bound`)."""

    def __init__(self, problem):
        po = problem._push_objective()
        self.spec, self.weight_N, self.tau_max = po.spec, po.weight_N, po.tau_max
        limits = "torque_limits" in problem.constraints
        kinds = [o.kind for o in problem.objectives[1:]]
        self.programs = [BalancedProgram(self.spec, problem.robot.n_joints, k.name, limits) for k in kinds]
        self.functions = [objective_function(k, self.tau_max) for k in kinds]
        self.slices = local_slices(self.spec)
        self._postures = PostureBatch(problem)

    def bound(self, problem) -> "PushTradeoff":
        """These programs with ``problem``'s weight and push direction (nothing built)."""
        po = problem._push_objective()
        new = copy.copy(self)
        new.spec, new.weight_N = po.spec, po.weight_N
        return new

    def values(self, poses, qs, push_N) -> np.ndarray:
        """(N, k): the push P and every K_j(theta, P) at rows poses (N, 6), qs (N, n), push_N (N,)."""
        push = np.asarray(push_N, float).ravel()
        out = np.full((push.size, 1 + len(self.programs)), np.nan)
        out[:, 0] = push
        rows = np.flatnonzero(np.isfinite(push) & (push >= 0))
        if rows.size == 0:
            return out
        datas = self._postures(np.atleast_2d(poses)[rows], np.atleast_2d(qs)[rows])
        for j, (prog, fn) in enumerate(zip(self.programs, self.functions)):
            for i, d in zip(rows, datas):
                args = ([d], self.weight_N, float(push[i]), self.spec.push_direction)
                raw, x, _ = next(prog.solve_many(*args))
                if raw != "optimal":  # once more on a fresh solver (solve_many dropped the old one)
                    raw, x, _ = next(prog.solve_many(*args))
                if raw == "optimal":
                    W = world_wrenches(self.spec, self.slices, [d], x[None, :])
                    out[i, 1 + j] = float(fn(batch_torques([d], W)[0]))
        return out


def tradeoff(problem) -> PushTradeoff:
    """The problem's PushTradeoff: its programs shared by its with_params copies, bound to its
    weight and push direction."""
    if problem.workspace.push_tradeoff is None:
        mu = tuple(c.friction_coefficient for c in problem.contacts)
        st = problem.statics
        key = ("push-tradeoff", st.friction_cone, st.torsion, mu, tuple(o.name for o in problem.objectives),
               "torque_limits" in problem.constraints)
        problem.workspace.push_tradeoff = problem.compiled.solver(key, lambda: PushTradeoff(problem)).bound(problem)
    return problem.workspace.push_tradeoff


def at_push(problem, designs, qs, push_N) -> np.ndarray:
    """(N, k) objectives (P, K_2(theta, P), ...) at designs (N, n_design) SI, joint angles qs (N, n)
    and push levels push_N (N,) [N]."""
    D = np.atleast_2d(np.asarray(designs, float))
    poses = np.array([problem.pose_of(d) for d in D])
    return tradeoff(problem).values(poses, np.atleast_2d(np.asarray(qs, float)), push_N)


__all__ = ["applies", "PushTradeoff", "tradeoff", "at_push"]
