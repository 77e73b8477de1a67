"""Which constraints a set of designs never meets: the one diagnosis of an infeasible verdict.

From batch evaluations (``problem.evaluate_batch``: arrays (N, k)) of designs a backend tried
(the grid's cells, IPOPT's starts), counted per constraint:

    limb c reached      its reach margin, lateral offset and joint limits met (the per-limb split
                        of the constraint layer's kinematic groups: constraints.limb_reached)
    reachable design    the layer's kinematic groups met (every limb reached, contacts closed)
    limits met          the layer's verdict at a reachable design (its load groups: torque
                        limits where declared; for a statics objective the statics program's
                        violation, balance and friction included)
    joint i within      |tau_i| / tau_max_i - 1 within the tolerance at a reachable design with
                        finite torques (torques
                        elsewhere are not a posture's); not for a statics objective, whose
                        torques are the statics program's answer, within the limits by construction

A constraint unmet at every design is named, with the closest any design came: a limb's best
reach margin, a joint's least |tau_i| [Nm] against its limit. Designs are samples, so this
says where the samples fail, not that no design could meet the constraint.
"""

from __future__ import annotations

import numpy as np

from ..problem.constraints import limb_reached, torque_within


class UnmetTally:
    """Counts, over every design added, of where each IK and torque-limit constraint holds."""

    def __init__(self, problem):
        self.problem = problem
        self.torque_declared = "torque_limits" in problem.constraints
        self.statics = bool(problem.statics_objective)
        n_c, n_j = len(problem.robot.contacts), problem.robot.n_joints
        self.n = 0  # designs added
        self.limb_met = np.zeros(n_c, int)  # designs where the limb's IK works
        self.best_margin = np.full(n_c, -np.inf)  # best reach margin per limb
        self.reachable = 0  # designs where every limb's IK works
        self.torque_ok = np.zeros(n_j, int)  # reachable designs with |tau_i| <= tau_max_i
        self.all_torque_ok = 0  # reachable designs with torque_excess 0
        self.with_torques = 0  # reachable designs with finite torques (the per-joint counts' base)
        self.least_tau_Nm = np.full(n_j, np.inf)  # least |tau_i| over the reachable designs

    def add(self, ev: dict) -> None:
        """Count the designs of one ``evaluate_batch`` output."""
        ok = limb_reached(self.problem, ev)
        self.n += ok.shape[0]
        self.limb_met += ok.sum(axis=0)
        margin = np.where(np.isfinite(ev["reach_margin"]), ev["reach_margin"], -np.inf)  # NaN: a design of NaNs
        self.best_margin = np.maximum(self.best_margin, margin.max(axis=0, initial=-np.inf))
        v = self.problem.violations(ev)
        reach = v.kinematic_ok
        self.reachable += int(reach.sum())
        self.all_torque_ok += int(v.feasible[reach].sum())
        tau = np.abs(ev["tau_Nm"][reach])
        tau = tau[np.all(np.isfinite(tau), axis=1)]
        self.with_torques += tau.shape[0]
        self.torque_ok += torque_within(self.problem, tau).sum(axis=0)
        self.least_tau_Nm = np.minimum(self.least_tau_Nm, tau.min(axis=0, initial=np.inf))

    def parts(self, noun: str) -> list[str]:
        """The constraints no design met, one phrase each; [] when each was met somewhere.

        noun names the designs in the plural ('cells', 'starts')."""
        out = []
        for k, c in enumerate(self.problem.robot.contacts):
            if self.limb_met[k] == 0:
                out.append(f"IK of {c.name} ({c.limb}) fails at all {self.n} {noun} "
                           f"(best reach margin {self.best_margin[k]:.4g})")
        if self.reachable > 0 and self.all_torque_ok == 0 and self.statics:
            rows = "balance, friction" + (", torque limits" if self.torque_declared else "")
            out.append(f"the statics program ({rows}) has no solution at any of the {self.reachable} "
                       f"IK-feasible {noun}")
        elif self.torque_declared and self.reachable > 0 and self.all_torque_ok == 0:
            joints = [j for j in self.problem.robot.joints if self.with_torques and self.torque_ok[j.index] == 0]
            head = f"torque limits not met at any of the {self.reachable} IK-feasible {noun}"
            if joints:
                out.append(head + ": " + ", ".join(
                    f"joint {j.number} {j.name} needs {self.least_tau_Nm[j.index]:.4g} Nm > {j.torque_max_Nm:g} Nm"
                    for j in joints) + " (the least |tau| among them)")
            else:
                out.append(head + " (each exceeds some joint's limit, no joint's at all of them)")
        return out
