"""The tie-break's second stage as NLPs on the backend NLP's own rows (posture_opt/solving/tiebreak.py).

With x = (d, q, w, s) and the rows lbg <= g(x) <= ubg of the IPOPT backend's NLP for the problem
(backends/ipopt/backend.py; backends/ipopt/equilibrium_nlp.py under a statics objective: the contact wrenches w
beside d and q, so that the push is a function of (pose, q, w)), and f(x) = -sign F(x) its
objective (sign = +1 to maximize; the exact epigraph form of a min), the set is the rows plus

    sign F(x) >= floor                       floor = sign F_ref - tolerance (+ a small margin)

and the two programs over it are

    choose   minimize   T2(x)                T2 = Rx^2 + Ry^2 [rad^2] (upright: the tilt squared,
             s.t.       the set's rows            smooth at 0) or ||q - q_initial||^2 [rad^2]
    extent   minimize   c . d                c = +-e_k: the least and largest d_k ...
             s.t.       the set's rows,      ... among the designs whose secondary is within
                        T2(x) <= T2_max          T2_max = (T* + secondary tolerance)^2 of the least

``choose`` gives the answer; ``extent`` what the tie-break leaves free (a flat direction of T
within the set: push-max's height under ``upright``). The bounds are the backend NLP's (design
box, joint limits); IPOPT with the options below, the problem's parameters as the NLP's p.
Both are compiled once per problem family (shared by with_params copies).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

IPOPT_OPTIONS = {"tol": 1e-10, "constr_viol_tol": 1e-10, "max_iter": 300, "bound_relax_factor": 0.0,
                 "mu_strategy": "adaptive", "bound_push": 1e-4, "bound_frac": 1e-4}


@dataclass(frozen=True)
class SetNLP:
    """The compiled programs (module docstring) and the bound backend NLP whose rows they reuse."""

    choose: object  # nlpsol; p = (the backend NLP's p, q_initial, floor)
    extent: object  # nlpsol; p = (the backend NLP's p, q_initial, floor, c, T2_max)
    base: object  # backends.nlp.PostureNLP bound to the problem: bounds, rows, start values of w and s

    @property
    def n_design(self) -> int:
        return self.base.n_design


def set_nlp(problem) -> SetNLP | None:
    """The programs for ``problem`` (its ``tie_break.kind``), or None where the backend NLP cannot
    be built (closure rows no variable moves are off)."""
    from ..backends.ipopt.backend import Options, build_nlp
    from ..backends.ipopt.equilibrium_nlp import build_push_nlp

    opts = Options(ipopt=IPOPT_OPTIONS)
    build = build_push_nlp if problem.statics_objective else build_nlp
    base = build(problem, opts, "tie_break")
    if isinstance(base, str):
        return None
    kind = problem.tie_break.kind
    key = ("tie-break-nlp", kind, problem.objective.name, repr(problem.statics), tuple(problem.constraints),
           tuple(problem.fixed_pose))
    choose, extent = problem.compiled.solver(key, lambda: _compile(problem, base, kind, opts))
    return SetNLP(choose, extent, base)


def _compile(problem, base, kind: str, opts):
    import casadi as ca

    from ..backends.ipopt.nlp import compile_nlp

    x, p = ca.SX.sym("x", base.lbx.size), ca.SX.sym("p", base.program.size1_in(1))
    q_initial, floor = ca.SX.sym("q_initial", base.n_q), ca.SX.sym("floor")
    c, T2_max = ca.SX.sym("c", base.n_design), ca.SX.sym("T2_max")
    f, g = base.program(x, p)
    d, q = x[:base.n_design], x[base.n_design:base.n_design + base.n_q]
    if kind == "upright":
        pose = problem.pose_expr(d)
        T2 = pose[3] ** 2 + pose[4] ** 2
    else:
        T2 = ca.sumsqr(q - q_initial)
    in_set = ca.vertcat(g, -f - floor)
    choose = compile_nlp(f"tie_break_{kind}", x, T2, in_set, opts, "tie_break", ca.vertcat(p, q_initial, floor))
    extent = compile_nlp(f"tie_break_{kind}_extent", x, ca.dot(c, d), ca.vertcat(in_set, T2_max - T2), opts,
                         "tie_break", ca.vertcat(p, q_initial, floor, c, T2_max))
    return choose, extent


def start_x(problem, sn: SetNLP, design, q_initial) -> np.ndarray:
    """x at a design (SI): q the IK's where it reaches (else q_initial), clipped to the joint
    limits; w and s the backend NLP's own start values there."""
    b = sn.base
    q_lo, q_hi = b.lbx[b.n_design:b.n_design + b.n_q], b.ubx[b.n_design:b.n_design + b.n_q]
    ev = problem.evaluate(design)
    q0 = np.clip(ev["q"] if problem.violations(ev).kinematic_ok[0] else q_initial, q_lo, q_hi)
    return np.concatenate([design, q0, np.array(b.extra_init(design, q0)).ravel()])


def _run(solver, sn: SetNLP, x0, p, extra_rows: int):
    b = sn.base
    lbg = np.concatenate([b.lbg, np.zeros(1 + extra_rows)])
    ubg = np.concatenate([b.ubg, np.full(1 + extra_rows, np.inf)])
    try:
        sol = solver(x0=x0, p=p, lbx=b.lbx, ubx=b.ubx, lbg=lbg, ubg=ubg)
    except RuntimeError as exc:  # one start's breakdown: the others go on
        return None, f"exception: {str(exc).strip()[-120:]}", 0
    st = solver.stats()
    x = np.clip(np.array(sol["x"]).ravel(), b.lbx, b.ubx)
    return (x if np.all(np.isfinite(x)) else None), st.get("return_status", "unknown"), int(st.get("iter_count", 0))


def choose(problem, sn: SetNLP, x0, q_initial, floor: float):
    """IPOPT's ``choose`` from x0: (x or None, raw status, iterations)."""
    p = np.concatenate([np.asarray(sn.base.p_values, float), q_initial, [floor]])
    return _run(sn.choose, sn, x0, p, 0)


def extent(problem, sn: SetNLP, x0, q_initial, floor: float, T2_max: float):
    """IPOPT's ``extent`` from x0 for each design variable, least then largest: a list of
    (x or None, raw status, iterations), 2 n_design long."""
    base_p = np.concatenate([np.asarray(sn.base.p_values, float), q_initial, [floor]])
    runs = []
    for k in range(sn.n_design):
        for sign in (1.0, -1.0):
            c = np.zeros(sn.n_design)
            c[k] = sign
            runs.append(_run(sn.extent, sn, x0, np.concatenate([base_p, c, [T2_max]]), 1))
    return runs


__all__ = ["SetNLP", "set_nlp", "start_x", "choose", "extent", "IPOPT_OPTIONS"]
