"""Choosing within an optimal set (issue 11 item 4): a problem's ``tie_break`` secondary objective.

Where the optimum is a set (push-max: every posture near the front bound holds the same push,
whatever its height and pitch), solvers return different postures of the same value. A problem
may declare ``tie_break: {kind: K, tolerance: t}`` (t > 0 in the objective's unit); the optimal
set is then

    S = { feasible d : s F(d) >= s F_ref - t }          s the objective's sense (+1 maximize)

and every backend's answer is the design of S with the least secondary value T:

    upright        T(d) = sqrt(Rx^2 + Ry^2) [deg]   the body's tilt from vertical (the pose's roll and pitch)
    least_motion   T(d) = ||q(d) - q(d_0)||_2 [deg] the joint motion from the initial posture d_0 (the IK's q)

The same second stage runs after every backend (run_profile), so that the answers are
comparable: they depend on the backend only through F_ref, not through where its search ended.

    1. candidates: a scrambled Sobol sample of the design box (scipy.stats.qmc, SAMPLE_SIZE
       designs, seed fixed: the same for every backend) and the backend's answer, evaluated in
       one batch; F_ref = the best F among them (at least the backend's own).
    2. S's extent: each design variable's range over the candidates in S (the report's
       "Optimal set" line), and their count.
    3. starts: the N_STARTS candidates of S with the least T; polish: scipy's COBYLA from each,
       on the design scaled to S's bounding box, minimizing T subject to s F >= s F_ref - t and
       the constraint layer's summed violation <= 0 (within its tolerance). The answer is the
       least T among the starts and their polished designs that the constraint layer finds
       feasible within t of F_ref.

The Result keeps its status (a local optimum stays one; the grid's certificate is of F*, the
answer within t of it) and records ``extra["tie_break"]``: kind, tolerance, F_ref, the
backend's own answer (design, F, T), the chosen one, the set's extent.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

SAMPLE_SIZE = 4096  # a power of two (Sobol)
SAMPLE_SEED = 0
N_STARTS = 8  # the polish starts: the set's sample points of least T
KINDS = {"upright": "the most upright body (least tilt sqrt(Rx^2 + Ry^2) of the pose)",
         "least_motion": "the least joint motion from the initial posture (||q - q_initial||)"}


@dataclass(frozen=True)
class TieBreak:
    kind: str  # a key of KINDS
    tolerance: float  # in the objective's unit

    @property
    def description(self) -> str:
        return KINDS[self.kind]


def secondary(problem, out: dict) -> np.ndarray:
    """(N,) T [deg] of an evaluate_batch output (the module docstring's kinds)."""
    tb = problem.tie_break
    if tb.kind == "upright":
        pose = np.atleast_2d(out["pose"])
        return np.degrees(np.hypot(pose[:, 3], pose[:, 4]))
    q0 = np.asarray(problem.evaluate(problem.initial_design)["q"], float)
    return np.degrees(np.linalg.norm(np.atleast_2d(out["q"]) - q0, axis=1))


def _sample(problem) -> np.ndarray:
    from scipy.stats import qmc

    u = qmc.Sobol(problem.n_design, scramble=True, seed=SAMPLE_SEED).random(SAMPLE_SIZE)
    return problem.lower + u * (problem.upper - problem.lower)


def _scores(problem, D):
    """(F, feasible, V, T) of designs D (N, n_design), one batch."""
    out = problem.evaluate_batch(D)
    v = problem.violations(out)
    F = np.asarray(out["objective"], float).reshape(len(D), -1)[:, 0]
    ok = v.feasible & np.isfinite(F)
    return F, ok, np.add(*v.penalty_parts()), secondary(problem, out)


def _polish(problem, start, floor, s, box):
    """COBYLA from ``start`` (module docstring, step 3), the design scaled to the set's bounding
    box ``box`` = (lo, hi) (its trust region then starts at 5 % of the set, not of the design box,
    which a thin set is much smaller than): (design, evaluations)."""
    from scipy.optimize import minimize

    lo = box[0]
    span = np.maximum(box[1] - box[0], 1e-6 * (problem.upper - problem.lower))
    b_lo, b_hi = (problem.lower - lo) / span, (problem.upper - lo) / span
    cache = {}

    def at(y):
        key = tuple(np.round(y, 15))
        if key not in cache:
            F, ok, V, T = _scores(problem, np.clip(lo + y * span, problem.lower, problem.upper)[None, :])
            cache[key] = (F[0], V[0], T[0])
        return cache[key]

    def margin(y):  # s F - floor, in the objective's unit; -1e6 where F is no number
        F = at(y)[0]
        return s * F - floor if np.isfinite(F) else -1e6

    cons = [{"type": "ineq", "fun": margin}, {"type": "ineq", "fun": lambda y: -at(y)[1] if np.isfinite(at(y)[1])
                                               else -1e6}]
    y0 = (start - lo) / span
    res = minimize(lambda y: at(y)[2], y0, method="COBYLA", constraints=cons, bounds=list(zip(b_lo, b_hi)),
                   options={"rhobeg": 0.05, "tol": 1e-7, "maxiter": 1000})
    return np.clip(lo + res.x * span, problem.lower, problem.upper), len(cache)


def apply(problem, result):
    """The Result of ``result``'s backend with its answer replaced by the tie-break's choice
    (module docstring); ``result`` as it is when the problem has no tie-break or no answer."""
    from .backends.base import Profile, make_result
    from .summary import design_dict

    tb = getattr(problem, "tie_break", None)
    if tb is None or not result.found:
        return result
    t0 = time.perf_counter()
    s = 1.0 if problem.objective.sense == "maximize" else -1.0
    own = np.asarray(result.design, float)
    D = np.vstack([own[None, :], _sample(problem)])
    F, ok, _, T = _scores(problem, D)
    F_own = float(result.objective_value)
    F_ref = s * max(s * F_own, float(np.max(s * F[ok]))) if ok.any() else F_own
    floor = s * F_ref - tb.tolerance
    inset = ok & (s * F >= floor)
    inset[0] = inset[0] or (s * F_own >= floor)
    idx = np.flatnonzero(inset)
    Dset = D[idx] if idx.size else own[None, :]
    samp = idx[idx > 0]  # the sample's points of S: the starts and the scaling, the same for every backend
    starts = D[samp[np.argsort(T[samp], kind="stable")[:N_STARTS]]] if samp.size else own[None, :]
    box = (D[samp].min(axis=0), D[samp].max(axis=0)) if samp.size else (own, own)
    best, n_polish = None, 0
    for start in starts:  # each start's polish; the least T that stays in the set
        polished, n = _polish(problem, start, floor, s, box)
        n_polish += n
        Fp, okp, _, Tp = _scores(problem, np.vstack([start, polished]))
        for d, f, o, t in zip((start, polished), Fp, okp, Tp):
            if o and s * f >= floor and (best is None or t < best[1]):
                best = (d, t, d is polished)
    chosen = best[0] if best is not None else own
    Fc, _, _, Tc = _scores(problem, chosen[None, :])
    Dset = np.vstack([Dset, chosen[None, :]])
    info = {"kind": tb.kind, "tolerance": tb.tolerance, "F_ref": F_ref, "description": tb.description,
            "unit": "deg", "own": {"design": design_dict(problem, own), "objective": F_own, "secondary": float(T[0])},
            "chosen": {"design": design_dict(problem, chosen), "objective": float(Fc[0]), "secondary": float(Tc[0]),
                       "polished": bool(best is not None and best[2])},
            "optimal_set": {"count": int(idx.size), "sample_size": SAMPLE_SIZE,
                            "min": design_dict(problem, Dset.min(axis=0)),
                            "max": design_dict(problem, Dset.max(axis=0))},
            "time_s": time.perf_counter() - t0}
    prof = Profile(result.solver, result.backend, "", None)
    msg = (result.message + "; " if result.message else "") + (
        f"tie-break {tb.kind}: the least {'tilt' if tb.kind == 'upright' else 'joint motion'} "
        f"({Tc[0]:.4g} deg) within {tb.tolerance:g} of F_ref")
    new = make_result(problem, prof, design=chosen, status=result.status, raw_status=result.raw_status, message=msg,
                      wall_time_s=result.wall_time_s + info["time_s"],
                      evaluations=result.evaluations + len(D) + n_polish + 3, seed=result.seed,
                      interrupted=result.interrupted, history=result.history,
                      extra=dict(result.extra or {}) | {"tie_break": info})
    return replace(new, certified=result.certified)


__all__ = ["TieBreak", "KINDS", "secondary", "apply", "SAMPLE_SIZE"]
