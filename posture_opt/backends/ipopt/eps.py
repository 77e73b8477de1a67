"""The epsilon-constraint method on IPOPT: a Pareto problem's front traced point by point.

Maths. For a problem with objectives F_1 (the primary, sense s_1) and F_2 (s_2 = +1: the
second kind must be ``min_remaining_torque``, min_i (tau_max_i - |tau_i|) [Nm]), point j solves

    maximize    s_1 F_1(d, q, s)                      the primary, as backend.py / equilibrium_nlp.py state it
    subject to  F_2 >= eps_j                          i.e. |tau_i| <= tau_max_i - eps_j for every joint,
                the rows of the compiled NLP          (closure, statics, ...) unchanged

The second constraint is the torque-limit rows' bounds tightened from +-tau_max to
+-(tau_max - eps_j): the compiled NLP of backend.py (fixed forces) or equilibrium_nlp.py (forces:
equilibrium), bound to the problem (nlp.bind), with lbg / ubg changed per point; nothing is
compiled again. Other second kinds are refused with a ``failed`` Result naming the one supported.

    eps_1 = F_2 at the primary's optimum A        (backends/ipopt/backend.py's multi-start on the problem)
    eps_n = F_2* the second objective's optimum B (the same multi-start on the single-objective
                                                   problem: the problem file with ``objective:`` the
                                                   second kind and no ``objectives:``; under forces:
                                                   equilibrium with statics.push.force_N 0, i.e. the
                                                   largest margin with no push), less 1e-9 relative
    eps_j       evenly spaced between, j = 1..n_points

After each point, when its recomputed F_2 already exceeds the next eps, the remaining eps values
are spaced evenly again from that F_2 to eps_n (a flat top of the primary, where several eps give
one point, then costs one solve, not several).

Point 1 starts from A's (d, q, s); each next point from the previous answer: its primal x and
IPOPT's multipliers, with IPOPT's warm-start options (nlp.py's WARM). A warm solve that ends
neither converged nor feasible is repeated cold from the same x. Every point is recomputed by the
shared Functions (``evaluate_q`` at its (d, q): the problem's own ``objectives``, feasibility by
the constraint layer); the front is the recomputed feasible points (A and B among them) that no
other one dominates, sorted best first in the primary.

The push trade-off (forces: equilibrium, primary max_push_force: posture_opt/statics/tradeoff.py).
The NLP's variables are (d, q, wrenches) and its push P is the wrenches' own, so point j solves
max P s.t. the wrenches balance P with |tau_i| <= tau_max_i - eps_j: a point (P, >= eps_j) of the
trade-off set {(P, K_2(theta, P)) : 0 <= P <= F*(theta)}. It is recomputed at its push level
P = min(P_nlp, F*(theta)) (F* by the LP: the min guards IPOPT's tolerance above it) as
(P, K_2(theta, P)), K_2 by balanced.py's LP (>= the NLP's margin: the LP optimizes the wrenches
at that push); the front entries carry ``push_N``. A is recomputed at its largest push F*(theta_A)
(the margin of its lexicographic point), B at push 0 (the single-objective problem's push). For
min_remaining_torque B is the kind's bound min_i tau_max_i when a joint of the smallest limit
can be unloaded (the humanoid: 57.8 Nm), so no push keeps more margin than B.

Status ``optimal`` only if every point (and both anchors) converged, else ``feasible``; certifies
False (each point is a local optimum).
"""

from __future__ import annotations

import copy
import time

import numpy as np
from pydantic import Field

from . import backend as ipopt
from ...statics import tradeoff as push_tradeoff
from ..base import Profile, make_result, violation_at
from .equilibrium_nlp import build_push_nlp
from .nlp import WARM
from ..nsga2 import front_entries, front_tolerance, non_dominated, signs
from ...problem.views import design_dict

name = "ipopt_eps"
certifies = False
SUPPORTED_SECOND = ("min_remaining_torque",)
EPS_END_SHARE = 1e-9  # eps_n = F_2* (1 - share): the last point feasible despite rounding


class Options(ipopt.Options):
    """ipopt.py's options (the anchors' multi-start, IPOPT's settings) and the sweep's own."""

    n_points: int = Field(11, ge=2, le=1000)  # eps values from A's F_2 to F_2*, both included
    warm_start: bool = True  # each point from the previous one's primal and multipliers


check_options = ipopt.check_options
available = ipopt.available


def single_objective_problem(problem, kind_name: str):
    """The problem file with ``objective: {kind: kind_name}`` and no ``objectives:`` (its parameter
    values kept); under forces: equilibrium a torque kind gets statics.push.force_N 0 when the file
    has none (the loader needs the push a torque objective's wrenches balance)."""
    from ...config.yamlio import Document, load_yaml
    from ...problem.build import build_problem

    src = problem.compiled.source if problem.compiled.source is not None else load_yaml(problem.path)
    data = copy.deepcopy(src.data)
    data.pop("objectives", None)
    data["objective"] = {"kind": kind_name}
    if problem.forces == "equilibrium":
        push = data.setdefault("statics", {}).setdefault("push", {})
        push.setdefault("force_N", 0.0)
    return build_problem(Document(src.path, data), problem.param_dict)


def _ipopt_profile(profile: Profile) -> Profile:
    fields = {k: v for k, v in profile.options.model_dump().items() if k in ipopt.Options.model_fields}
    return Profile(profile.name, "ipopt", profile.description, ipopt.Options.model_validate(fields), profile.path)


def _nlp(problem, options, pfile):
    return build_push_nlp(problem, options, pfile) if problem.statics_objective else ipopt.build_nlp(problem, options,
                                                                                                        pfile)


def _largest_push(problem, d, q) -> float:
    """F*(theta) [N] at (d, q): the largest push, by the LP (statics/design.py)."""
    return float(problem.evaluate_q(d, q)["objectives"][0])


def _objectives(problem, d, q, push) -> np.ndarray:
    """(k,) the objectives at (d, q): the problem's own, or (push None aside) the push trade-off's
    (P, K_j(theta, P)) at the push level P (statics/tradeoff.py)."""
    if push is None:
        return np.asarray(problem.evaluate_q(d, q)["objectives"], float).ravel()
    return push_tradeoff.at_push(problem, d[None, :], q[None, :], [push])[0]


def _failed(problem, profile, t0, seed, message):
    return make_result(problem, profile, design=None, status="failed", raw_status="not run", message=message,
                       wall_time_s=time.perf_counter() - t0, evaluations=0, seed=seed)


def solve(problem, profile: Profile, seed: int):
    t0 = time.perf_counter()
    opts: Options = profile.options
    seed = int(seed)
    objs = getattr(problem, "objectives", ())
    if len(objs) != 2:
        return _failed(problem, profile, t0, seed, f"the epsilon-constraint needs 2 objectives (found {len(objs)})")
    if objs[1].name not in SUPPORTED_SECOND:
        return _failed(problem, profile, t0, seed, f"second objective {objs[1].name}: the epsilon-constraint supports "
                       + ", ".join(SUPPORTED_SECOND) + " (the torque-limit rows tightened)")
    pfile = str(profile.path) if profile.path else profile.name
    ip = _ipopt_profile(profile)
    rA = ipopt.solve(problem, ip, seed)  # the primary's optimum
    single = single_objective_problem(problem, objs[1].name)
    rB = ipopt.solve(single, ip, seed)  # the second objective's optimum
    evaluations = rA.evaluations + rB.evaluations
    if not (rA.found and rB.found):
        bad = rA if not rA.found else rB
        return make_result(problem, profile, design=None, status="infeasible" if bad.status == "infeasible"
                           else "failed", raw_status=bad.raw_status, message=f"an anchor failed: {bad.message}",
                           wall_time_s=time.perf_counter() - t0, evaluations=evaluations, seed=seed)
    nlp_opts = opts.model_copy(update={"ipopt": dict(opts.ipopt) | WARM}) if opts.warm_start else opts
    nlp = _nlp(problem, _ipopt_profile(Profile(profile.name, "ipopt_eps", "", nlp_opts)).options, pfile)
    cold = _nlp(problem, ip.options, pfile)
    if isinstance(nlp, str):
        return _failed(problem, profile, t0, seed, nlp)
    rows = np.array([i for i, r in enumerate(nlp.row_names) if r.startswith("tau ")], int)
    if rows.size == 0:
        return _failed(problem, profile, t0, seed, "no torque-limit rows to tighten (the problem declares no "
                       "torque_limits)")
    tmax = nlp.ubg[rows]
    F2_A = float(problem.evaluate_q(rA.design, rA.q)["objectives"][1])
    F2_B = float(rB.objective_value)
    eps = np.linspace(F2_A, F2_B * (1 - EPS_END_SHARE), opts.n_points)
    n = (nlp.n_design, nlp.n_design + nlp.n_q)
    x = np.concatenate([rA.design, rA.q, np.array(nlp.extra_init(rA.design, rA.q)).ravel()])
    lam = None
    trade = push_tradeoff.applies(problem)
    points, all_converged = [], rA.status == "optimal" and rB.status == "optimal"
    for j in range(len(eps)):
        e = eps[j]
        lbg, ubg = nlp.lbg.copy(), nlp.ubg.copy()
        bound = np.maximum(tmax - e, 0.0)
        lbg[rows], ubg[rows] = -bound, bound
        t1 = time.perf_counter()
        tries = [(nlp, lam)] if lam is not None else []
        tries.append((cold, None))
        for solver_nlp, lam0 in tries:
            kw = {"x0": x, "lbx": nlp.lbx, "ubx": nlp.ubx, "lbg": lbg, "ubg": ubg}
            if lam0 is not None:
                kw.update(lam_x0=lam0[0], lam_g0=lam0[1])
            sol = solver_nlp.solver(**kw)
            st = solver_nlp.solver.stats()
            raw = st.get("return_status", "unknown")
            evaluations += int(st.get("n_call_nlp_f", st.get("iter_count", 0)))
            xs = np.clip(np.array(sol["x"]).ravel(), nlp.lbx, nlp.ubx)
            v = violation_at(problem, xs[:n[0]], xs[n[0]:n[1]])
            if raw in ("Solve_Succeeded", "Solved_To_Acceptable_Level") and v["feasible"]:
                break
        d, q = xs[:n[0]], xs[n[0]:n[1]]
        ok = raw in ("Solve_Succeeded", "Solved_To_Acceptable_Level") and v["feasible"]
        all_converged &= raw == "Solve_Succeeded" and v["feasible"]
        rec = {"eps": float(e), "raw_status": raw, "feasible": bool(v["feasible"]), "time_s": time.perf_counter() - t1,
               "nlp_primary": float(-np.array(sol["f"]).item()) * signs(problem)[0], "design": design_dict(problem, d)}
        if ok:
            push = min(rec["nlp_primary"], _largest_push(problem, d, q)) if trade else None
            F = _objectives(problem, d, q, push)
            rec["objectives"] = F.tolist()
            if trade:
                rec["push_N"] = push
            x, lam = xs, (np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel())
            rec["_dqp"] = (d, q, push)
            if j + 1 < len(eps) and F[1] > eps[j + 1]:  # the point already met the next eps: respace the rest
                eps[j + 1:] = np.linspace(F[1], eps[-1], len(eps) - j)[1:]
        points.append(rec)
    # the anchors join the candidates: A's primary optimum (at its largest push), B's design (at no push)
    cands = [(rA.design, rA.q, _largest_push(problem, rA.design, rA.q) if trade else None)]
    cands += [p.pop("_dqp") for p in points if "_dqp" in p]
    evB = problem.evaluate(rB.design)
    if problem.violations(evB).feasible[0]:
        cands.append((rB.design, evB["q"], 0.0 if trade else None))
    F = np.array([_objectives(problem, d, q, push) for d, q, push in cands])
    D = np.array([d for d, _, _ in cands])
    Q = np.array([q for _, q, _ in cands])
    P = np.array([np.nan if push is None else push for _, _, push in cands])
    fin = np.all(np.isfinite(F), axis=1)
    D, Q, F, P = D[fin], Q[fin], F[fin], P[fin]
    keep = non_dominated(F * signs(problem), front_tolerance(F))
    D, Q, F, P = D[keep], Q[keep], F[keep], P[keep]
    front = front_entries(problem, D, F, P if trade else None)
    best = int(np.argmax(signs(problem)[0] * F[:, 0]))
    extra = {"front": front, "objectives": [o.name for o in objs], "points": points,
             "anchors": {"primary": {"solver_status": rA.status, "objectives": [float(v) for v in
                                                                                 problem.evaluate_q(rA.design, rA.q)
                                                                                 ["objectives"]],
                                     "design": design_dict(problem, rA.design)},
                         "second": {"problem": single.name, "objective": objs[1].name, "value": F2_B,
                                    "solver_status": rB.status, "design": design_dict(problem, rB.design)}},
             "n_points": opts.n_points}
    n_ok = sum("objectives" in p for p in points)
    return make_result(problem, profile, design=D[best], q=Q[best],
                       status="optimal" if all_converged else "feasible",
                       raw_status="all points converged" if all_converged else "some points did not converge",
                       message=f"epsilon-constraint: {n_ok}/{len(points)} points feasible, front of {len(front)}",
                       wall_time_s=time.perf_counter() - t0, evaluations=evaluations, seed=seed, extra=extra)
