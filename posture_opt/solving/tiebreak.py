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
    2. starts: the N_STARTS sample points of S with the least T, then, where S holds fewer (a
       thin set: case 3's tube), the sample's feasible points of best F (IPOPT starts outside S
       as well as in it); the backend's own answer only where none of these ends in S.
    3. polish: IPOPT on the set (solving/tiebreak_nlp.py: the solver NLP's rows, closure, statics with
       the wrenches as variables, torque and joint limits, plus s F >= floor, floor = s F_ref -
       t + FLOOR_MARGIN t), minimizing T^2 from each start. The answer is the least T among the
       starts and their polished designs that the constraint layer finds feasible within t of
       F_ref (F recomputed: the LP's push, the exact min). Every start reaches the same least T on
       push-max-least-motion (63.6126 deg, the COBYLA polish of the first version stopped at 64.69
       where the push drops off at the Px edge; benchmarks/bench_tiebreak.py, reports/bench/tiebreak.md);
       its stated accuracy is SECONDARY_TOL_DEG (tests/test_tiebreak.py: an independent uniform
       sample of S and a differential_evolution run do not beat it by more).
    4. S's extent: each design variable's range over the sample's points of S, the answers, and
       the least and largest value over S by IPOPT from the choice (the report's "Optimal set"
       line); and what the tie-break leaves free: the same ranges over the designs of S within
       SECONDARY_TOL_DEG of the least T (a direction T does not see: the height, under
       ``upright``, where the set is flat in it).

The Result keeps its status (a local optimum stays one; the grid's certificate is of F*, the
answer within t of it) and records ``extra["tie_break"]``: kind, tolerance, F_ref, the
backend's own answer (design, F, T), the chosen one, each polish run, the set's extent and
what is left free.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..problem.types import TIE_BREAK_KINDS as KINDS
from . import tiebreak_nlp as tnlp

SAMPLE_SIZE = 4096  # a power of two (Sobol)
SAMPLE_SEED = 0
N_STARTS = 8  # the polish starts: the set's sample points of least T
FLOOR_MARGIN = 1e-3  # share of the tolerance the NLP keeps inside S (its push rows and the LP agree to ~1e-9)
SECONDARY_TOL_DEG = 1e-3  # the choice's stated accuracy in T, and the width of what step 4 calls free


def secondary(problem, out: dict, q_initial=None) -> np.ndarray:
    """(N,) T [deg] of an evaluate_batch output (the module docstring's kinds); ``q_initial``: the
    initial posture's joint angles (evaluated here when not given)."""
    tb = problem.tie_break
    if tb.kind == "upright":
        pose = np.atleast_2d(out["pose"])
        return np.degrees(np.hypot(pose[:, 3], pose[:, 4]))
    q0 = initial_q(problem) if q_initial is None else q_initial
    return np.degrees(np.linalg.norm(np.atleast_2d(out["q"]) - q0, axis=1))


def initial_q(problem) -> np.ndarray:
    return np.asarray(problem.evaluate(problem.initial_design)["q"], float)


def _sample(problem) -> np.ndarray:
    from scipy.stats import qmc

    u = qmc.Sobol(problem.n_design, scramble=True, seed=SAMPLE_SEED).random(SAMPLE_SIZE)
    return problem.lower + u * (problem.upper - problem.lower)


def _scores(problem, D, q_initial=None):
    """(F, feasible, V, T) of designs D (N, n_design), one batch."""
    out = problem.evaluate_batch(D)
    v = problem.violations(out)
    F = np.asarray(out["objective"], float).reshape(len(D), -1)[:, 0]
    ok = v.feasible & np.isfinite(F)
    return F, ok, np.add(*v.penalty_parts()), secondary(problem, out, q_initial)


def apply(problem, result):
    """The Result of ``result``'s backend with its answer replaced by the tie-break's choice
    (module docstring); ``result`` as it is when the problem has no tie-break or no answer."""
    from ..backends.base import Profile, make_result, sense_sign
    from ..problem.views import design_dict

    tb = getattr(problem, "tie_break", None)
    if tb is None or not result.found:
        return result
    t0 = time.perf_counter()
    s = sense_sign(problem)
    q_initial = initial_q(problem)
    own = np.asarray(result.design, float)
    D = np.vstack([own[None, :], _sample(problem)])
    F, ok, _, T = _scores(problem, D, q_initial)
    F_own = float(result.objective_value)
    F_ref = s * max(s * F_own, float(np.max(s * F[ok]))) if ok.any() else F_own
    floor = s * F_ref - tb.tolerance
    inset = ok & (s * F >= floor)
    inset[0] = inset[0] or (s * F_own >= floor)
    idx = np.flatnonzero(inset)
    Dset = D[idx] if idx.size else own[None, :]
    # the starts, the same for every backend (they depend on it only through F_ref): the sample's points of S
    # of least T, then, where S holds fewer (a thin set the sample misses), its feasible points of best F
    samp = idx[idx > 0]
    near = np.flatnonzero(ok & ~inset)
    near = near[near > 0][np.argsort(-s * F[near[near > 0]], kind="stable")]
    order = np.concatenate([samp[np.argsort(T[samp], kind="stable")], near])[:N_STARTS]
    starts = D[order] if order.size else own[None, :]
    sn = tnlp.set_nlp(problem)
    floor_nlp = floor + FLOOR_MARGIN * tb.tolerance
    best, n_polish, runs = None, 0, []
    for k, start in enumerate(list(starts) + [own]):  # each start's polish; the least T that stays in S
        if k == len(starts) and any(r["in_set"] for r in runs):
            break  # the backend's own answer starts a polish only where no sample start ended in S
        x, raw, iters = tnlp.choose(problem, sn, tnlp.start_x(problem, sn, start, q_initial), q_initial,
                                    floor_nlp) if sn is not None else (None, "no NLP", 0)
        n_polish += iters
        cand = [(start, None)] + ([(x[:problem.n_design], x)] if x is not None else [])
        Fp, okp, _, Tp = _scores(problem, np.array([c[0] for c in cand]), q_initial)
        runs.append({"raw_status": raw, "iterations": iters, "start_secondary": float(Tp[0]),
                     "secondary": float(Tp[-1]) if x is not None else None,
                     "in_set": bool(x is not None and okp[-1] and s * Fp[-1] >= floor)})
        for (d, xd), f, o, t in zip(cand, Fp, okp, Tp):
            if o and s * f >= floor and (best is None or t < best[1]):
                best = (d, t, xd)
    chosen = best[0] if best is not None else own
    Fc, _, _, Tc = _scores(problem, chosen[None, :], q_initial)
    free, n_free = _ends(problem, sn, best, q_initial, floor, floor_nlp, s, best[1] + SECONDARY_TOL_DEG
                         if best is not None else 0.0)
    whole, n_whole = _ends(problem, sn, best, q_initial, floor, floor_nlp, s, np.inf)
    n_free += n_whole
    Dset = np.vstack([Dset, chosen[None, :]] + ([problem.design_from_file_units(list(whole[k].values()))[None, :]
                                                 for k in ("min", "max")] if whole else []))
    info = {"kind": tb.kind, "tolerance": tb.tolerance, "F_ref": F_ref, "description": tb.description,
            "unit": "deg", "secondary_tolerance": SECONDARY_TOL_DEG,
            "own": {"design": design_dict(problem, own), "objective": F_own, "secondary": float(T[0])},
            "chosen": {"design": design_dict(problem, chosen), "objective": float(Fc[0]), "secondary": float(Tc[0]),
                       "polished": bool(best is not None and best[2] is not None)},
            "polish": runs, "free": free,
            "optimal_set": {"count": int(idx.size), "sample_size": SAMPLE_SIZE,
                            "extent_solves": whole["confirmed"] if whole else 0,
                            "min": design_dict(problem, Dset.min(axis=0)),
                            "max": design_dict(problem, Dset.max(axis=0))},
            "time_s": time.perf_counter() - t0}
    prof = Profile(result.solver, result.backend, "", None)
    msg = (result.message + "; " if result.message else "") + (
        f"tie-break {tb.kind}: the least {'tilt' if tb.kind == 'upright' else 'joint motion'} "
        f"({Tc[0]:.4g} deg) within {tb.tolerance:g} of F_ref")
    new = make_result(problem, prof, design=chosen, status=result.status, raw_status=result.raw_status, message=msg,
                      wall_time_s=result.wall_time_s + info["time_s"],
                      evaluations=result.evaluations + len(D) + n_polish + n_free + 3, seed=result.seed,
                      interrupted=result.interrupted, history=result.history,
                      extra=dict(result.extra or {}) | {"tie_break": info})
    return replace(new, certified=result.certified)


def _ends(problem, sn, best, q_initial, floor, floor_nlp, s, T_max):
    """Each design variable's least and largest value over the designs of S with T <= T_max (deg;
    inf: all of S), by the extent NLPs from the chosen x, every end the constraint layer confirms:
    ({"min", "max", "confirmed", "solves"}, iterations), or (None, 0) without an NLP answer."""
    from ..problem.views import design_dict

    if sn is None or best is None or best[2] is None:
        return None, 0
    T2_max = float(np.radians(T_max)) ** 2 if np.isfinite(T_max) else 1e6
    runs = tnlp.extent(problem, sn, best[2], q_initial, floor_nlp, T2_max)
    ends = [x[:problem.n_design] for x, _, _ in runs if x is not None]
    lo, hi = best[0].copy(), best[0].copy()
    confirmed = 0
    if ends:
        F, ok, _, T = _scores(problem, np.array(ends), q_initial)
        for d, f, o, t in zip(ends, F, ok, T):
            if o and s * f >= floor and t <= T_max + 1e-9:
                lo, hi, confirmed = np.minimum(lo, d), np.maximum(hi, d), confirmed + 1
    return ({"min": design_dict(problem, lo), "max": design_dict(problem, hi), "confirmed": confirmed,
             "solves": len(runs)}, sum(r[2] for r in runs))


__all__ = ["KINDS", "secondary", "apply", "SAMPLE_SIZE"]
