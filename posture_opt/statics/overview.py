"""Statics of one posture of a FIXED-force problem, for reports: :func:`statics_summary`.

At the design's posture (joints from the analytic IK):

- ``fixed_torques_Nm``: tau = sum_c J_c^T w_c of the problem's fixed wrenches (the paper's model);
- ``imbalance``: net force [N] and moment about the COG [Nm] of those wrenches plus the weight
  (``tipping_backward_Nm`` = -moment_y > 0: the robot tips backward);
- ``balance_feasible``: whether any wrenches within the friction cones and the feet balance the
  weight under the paper's push P0 (torque limits aside), with the binding families if not;
- ``equilibrium``: the wrenches balancing weight and P0 with the least max torque ratio,
  their torques and max ratio (status and None numbers when not optimal);
- ``largest_push_N``: the largest push within balance, friction, CoP and torque limits.

Settings from :func:`posture_opt.statics.settings.resolve_statics` (no caller overrides):
weight the problem's ``statics.weight_N``, else the vertical load its fixed forces carry
(360 N in the paper's files); push P0 ``statics.push.force_N``, else that of the fixed palm
forces (160 N); cones, direction, torsion from the statics block, else pyramid, +x, bounded.
"""

from __future__ import annotations

import numpy as np

from .contacts import posture_at_design, push_of, statics_spec
from .equilibrium import Statics
from .largest_push import fixed_force_imbalance, largest_push
from .settings import resolve_statics


def statics_summary(problem, design, statics: Statics | None = None) -> dict:
    """The statics of ``design`` (n_design,) for a fixed-force ``problem``; plain floats/lists
    (JSON-ready), None where a solve is not optimal (its status says why). ``statics``: a
    :class:`Statics` to reuse across calls (built from the problem when None)."""
    cfg = resolve_statics(problem)
    cone = cfg.cone
    spec = statics_spec(problem, cone, cfg.push_direction, torsion=cfg.torsion)
    st = statics or Statics(spec, problem.robot.n_joints)
    weight, weight_source = cfg.weight_N, cfg.weight_source
    push = cfg.push_N if cfg.push_N is not None else push_of(spec, problem.wrenches)
    data = posture_at_design(problem, design)
    ev = problem.evaluate(design)
    out = {"weight_N": weight, "weight_source": weight_source, "push_N": push,
           "push_direction": list(spec.push_direction),
           "cone": cone, "ik_ok": data.ik_ok, "fixed_torques_Nm": np.asarray(ev["tau_Nm"], float).tolist()}
    imb = fixed_force_imbalance(problem, data, weight)
    out["imbalance"] = {"net_force_N": imb["net_force_N"].tolist(), "net_moment_Nm": imb["net_moment_Nm"].tolist(),
                        "tipping_backward_Nm": imb["tipping_backward_Nm"], "moment_norm_Nm": imb["moment_norm_Nm"]}
    bal = st.distribute(data, weight, push, "feasibility", drop=("torque_limits",))
    out["balance_feasible"] = bal.ok
    out["balance_status"] = bal.status
    out["balance_binding"] = bal.binding
    eq = st.distribute(data, weight, push, "max_ratio")
    out["equilibrium"] = {"status": eq.status, "binding": eq.binding,
                          "torques_Nm": eq.tau_Nm.tolist() if eq.ok else None,
                          "max_ratio": eq.value if eq.ok else None,
                          "wrenches_world": eq.W_world.T.tolist() if eq.ok else None}
    lp = largest_push(st, data, weight)
    out["largest_push_N"] = lp.value if lp.ok else None
    out["largest_push_status"] = lp.status
    return out
