"""The statics numbers of a comparison report (issue 6), as JSON-ready dicts.

At every posture of a report (the initial design and each solver's answer), with the paper's
fixed contact forces W0 (a fixed-force problem: the report's own, or, for a statics objective,
the sibling file that carries them):

    statics_summary(problem, design)   fixed-force torques tau0 = sum_c J_c^T w0_c [Nm]; moment
                                       imbalance of W0 plus the weight about the COG [Nm]; whether
                                       wrenches within the cones and feet balance the weight under
                                       the paper's push P0 (torque limits aside), the binding
                                       families if not; the least max-ratio equilibrium at P0;
                                       the largest push P* [N]   (posture_opt/statics/overview.py)
    fixed_max_ratio                    max_i |tau0_i| / tau_max_i                         [-]
    held                               the least max-ratio wrenches balancing the weight and the
                                       push P_eq = min(P0, P* (1 - HELD_MARGIN)): P0 where the
                                       posture holds it, else (just under) the largest push it
                                       holds (P0 = 160 N is beyond every posture of the paper's
                                       cases; at P* itself the feasible set is degenerate and the
                                       interior-point solver reports it inaccurate): push_N, basis,
                                       status, max_ratio, torques_Nm, wrenches_world (n_contacts
                                       rows of [f; m], world, on the robot; None unless optimal)

For a statics objective (``max_push_force``) each posture also gets ``push``: the largest push
under the problem's OWN statics settings (its friction, cones, weight), its status, the
maximizing wrenches (world, on the robot) and their torques, and the largest push with each
constraint family relaxed in turn (``relaxed``; ``limited_by``: the families whose relaxation
raises it by more than PUSH_TOL_N).
"""

from __future__ import annotations

import numpy as np

from ..statics import FAMILIES, Statics, largest_push, posture_at_design, posture_data, statics_spec, statics_summary

HELD_MARGIN = 1e-6  # P_eq = P* (1 - HELD_MARGIN) when P* < P0: exactly at P* the program is degenerate
PUSH_TOL_N = 1e-4  # pushes within this [N] are the same push (the LP's interior-point tolerance is ~1e-6 N)


def statics_of(problem) -> Statics:
    """The Statics object statics_summary would build for ``problem`` (reused across postures)."""
    s = problem.statics
    cone, direction, torsion = ("pyramid", (1.0, 0.0, 0.0), True) if s is None else (
        s.friction_cone, s.push_direction, s.torsion)
    return Statics(statics_spec(problem, cone, direction, torsion=torsion), problem.robot.n_joints)


def _list(x):
    return None if x is None else np.asarray(x, float).tolist()


def fixed_force_block(fp, design, st: Statics) -> dict:
    """statics_summary of a fixed-force problem ``fp`` at ``design``, plus fixed_max_ratio and held."""
    s = statics_summary(fp, design, st)
    tau_max = fp.torque_max_Nm
    s["cog_x_m"] = float(fp.pose_of(design)[0])
    s["fixed_max_ratio"] = float(np.max(np.abs(np.asarray(s["fixed_torques_Nm"])) / tau_max))
    P0, Pstar = s["push_N"], s["largest_push_N"]
    eq = s["equilibrium"]
    if eq["status"] == "optimal":
        held = {"push_N": P0, "basis": "paper_push", "status": "optimal", "max_ratio": eq["max_ratio"],
                "torques_Nm": eq["torques_Nm"], "wrenches_world": eq["wrenches_world"]}
    elif Pstar is not None:
        push = min(P0, Pstar * (1.0 - HELD_MARGIN))
        r = st.distribute(posture_at_design(fp, design), s["weight_N"], push, "max_ratio", diagnose=False)
        held = {"push_N": push, "basis": "paper_push" if push == P0 else "largest_push", "status": r.status,
                "max_ratio": r.value if r.ok else None, "torques_Nm": _list(r.tau_Nm) if r.ok else None,
                "wrenches_world": r.W_world.T.tolist() if r.ok else None}
    else:
        held = {"push_N": None, "basis": None, "status": s["largest_push_status"], "max_ratio": None,
                "torques_Nm": None, "wrenches_world": None}
    s["held"] = held
    return s


def push_block(problem, design, st: Statics, relax: bool = True) -> dict:
    """The largest push at ``design`` under the statics settings of ``problem`` (forces: equilibrium);
    relax: also with each constraint family relaxed in turn (4 more programs)."""
    ev = problem.evaluate(design)
    ik_ok = bool(problem.violations(ev).kinematic_ok[0])  # a posture at all (the problem's verdict)
    out = {"ik_ok": ik_ok, "weight_N": float(problem.weight_N), "largest_push_N": None,
           "largest_push_status": "ik_fails",
           "wrenches_world": None, "torques_Nm": None, "max_ratio": None, "relaxed": {}, "limited_by": []}
    if not ik_ok:
        return out
    data = posture_data(problem, ev["pose"], ev["q"], ik_ok=True)
    lp = largest_push(st, data, out["weight_N"], diagnose=False)
    out["largest_push_status"] = lp.status
    if lp.ok:
        out.update(largest_push_N=lp.value, wrenches_world=lp.W_world.T.tolist(), torques_Nm=_list(lp.tau_Nm),
                   max_ratio=float(np.max(lp.ratio)))
    for f in FAMILIES if relax else ():
        r = largest_push(st, data, out["weight_N"], drop=(f,), diagnose=False)
        out["relaxed"][f] = {"status": r.status, "push_N": r.value if r.ok else None}
        gain = r.status == "unbounded" or (r.ok and lp.ok and r.value > lp.value + PUSH_TOL_N)
        if gain:
            out["limited_by"].append(f)
    return out


def posture_list(c) -> list[tuple[str, object, np.ndarray | None]]:
    """[(label, result or None, design or None)]: the initial posture, then every result (design
    None where the result has no feasible answer)."""
    p = c.problem
    out = [("initial posture", None, p.initial_design)]
    for r in c.results:
        out.append((r.solver, r, np.asarray(r.design, float) if r.found and r.design is not None else None))
    return out
