"""IPOPT's starts: where each local solve begins, and why (``Result.extra['starts'][k]['origin']``).

Why a sample: IPOPT ends in the basin it starts in. Where a joint torque tau_i passes through
zero inside the box, an objective that rewards |tau_i| (a minimized std of the ratios
x_i = |tau_i| / tau_max_i rewards a larger mean) has a ridge along tau_i = 0, and the box splits
into basins; the global one can be a thin strip along a bound, which uniform draws rarely hit.

``starts_from: sample`` (the profile's option) takes, with u the box-normalized design
(u = (d - lower) / (upper - lower), in [0, 1]^n):

1. one batched evaluation (``problem.evaluate_batch``, one mapped call) of ``sample_size``
   (``statics_sample_size`` where the objective solves a convex program per design) points of
   a Latin hypercube (or a scrambled Sobol sequence) in the box, seeded by the run's
   seed (mod 2^32); each point ranked by the constraint layer: feasible points
   (``problem.violations(ev).feasible``) by sign * F best first, then the rest by their worst
   violation, least first;
2. the n_starts - 1 starts picked greedily in that order: the next start is the best-ranked
   point at least ``min_distance`` (Euclidean, in u) from every start picked so far, so that
   the starts spread over distinct basins rather than crowding the best one (when too few
   points are far enough apart, the remaining best-ranked points fill in);
3. a pair of starts on either side of a ridge: at a start where an argument x_j of the
   objective's |.| (``ops.abs``; for the paper's kinds x_j = tau_j) is near zero,
   |x_j| < ``zero_torque_share`` * s_j (s_j = sum_i |dx_j/dtau_i| tau_max_i, i.e. tau_max_j for
   x_j = tau_j), the design is moved along the gradient of x_j through the IK,
   g = dx_j/dd (CasADi: ``ik``, ``torques`` at ``pose_expr(d)``), to x_j = +c s_j and to
   x_j = -c s_j (c = zero_torque_share; a Newton step along g, clipped to the box, repeated
   up to 4 times), so that one start lies clearly on each side. A side whose sign is not
   reached (a torque the design cannot move, a bound in the way) is left out. At most
   ``max_side_pairs`` pairs in all, the best-ranked starts' nearest-zero arguments first.

``starts_from: uniform`` is the old rule: n_starts - 1 uniform draws in the box
(numpy default_rng(seed mod 2^32)). Either way the problem's initial design is start 0 and the
profile's explicit ``starts`` come last.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ...model.objectives import ExactOps
from ..seeds import seed_state


@dataclass(frozen=True)
class StartPlan:
    """The starts (SI designs), where each came from (one phrase each), and the sample's record."""

    designs: list
    origins: list
    sample: dict = field(default_factory=dict)


SIDE_MARGIN = 0.005  # side starts stay this share of the box inside its bounds: IPOPT moves a start off a bound


class _AbsRecorder(ExactOps):
    """An ``ops`` for kind.expr with the exact algebra that records every ``abs`` argument."""

    def __init__(self):
        self.args = []

    def abs(self, x):
        self.args.append(ca.vec(ca.SX(x)))
        return ca.fabs(x)


def uniform_starts(problem, n: int, seed: int) -> list[np.ndarray]:
    """n uniform draws in the design box (numpy default_rng(seed mod 2^32)): the old rule."""
    rng = np.random.default_rng(seed_state(seed))
    lo, hi = problem.lower, problem.upper
    return [lo + rng.random(problem.n_design) * (hi - lo) for _ in range(n)]


def box_sample(problem, size: int, seed: int, method: str = "lhs") -> np.ndarray:
    """(size, n_design) points in the design box, seeded by seed mod 2^32: a Latin hypercube
    (numpy: each axis cut into ``size`` equal strata, one point in each, the strata paired at
    random) or a scrambled Sobol sequence (scipy, the first ``size`` points of the next power of
    2; importing scipy.stats costs about 1 s per process)."""
    rng = np.random.default_rng(seed_state(seed))
    n = problem.n_design
    if method == "sobol":
        from scipy.stats import qmc

        u = qmc.Sobol(n, scramble=True, rng=rng).random_base2(max(0, math.ceil(math.log2(size))))[:size]
    else:
        u = (np.argsort(rng.random((size, n)), axis=0) + rng.random((size, n))) / size
    return problem.lower + u * (problem.upper - problem.lower)


def rank_sample(problem, D: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict]:
    """(order, feasible, ev): indices of D best first (feasible by sign * F, then the rest by
    worst violation), the layer's feasibility per point, and the batch evaluation."""
    ev = problem.evaluate_batch(D)
    v = problem.violations(ev)
    ok = np.asarray(v.feasible, bool)
    sign = 1.0 if problem.objective is None or problem.objective.sense == "maximize" else -1.0
    F = np.zeros(len(D)) if problem.objective is None else np.asarray(ev["objective"], float).reshape(len(D))
    merit = np.where(ok & np.isfinite(F), sign * F, -np.inf)
    worst = np.nan_to_num(np.asarray(v.worst, float).reshape(len(D)), nan=np.inf)
    feas = np.flatnonzero(np.isfinite(merit))
    rest = np.flatnonzero(~np.isfinite(merit))
    order = np.concatenate([feas[np.argsort(-merit[feas], kind="stable")],
                            rest[np.argsort(worst[rest], kind="stable")]])
    return order, ok, ev


def spread_pick(U: np.ndarray, order: np.ndarray, n: int, min_distance: float) -> list[int]:
    """Greedy: up to n indices in ``order``, each at least min_distance (Euclidean, rows of U)
    from those picked before; then the best-ranked others fill in if too few are far enough."""
    picked: list[int] = []
    for i in order:
        if len(picked) == n:
            break
        if not picked or np.min(np.linalg.norm(U[picked] - U[i], axis=1)) >= min_distance:
            picked.append(int(i))
    for i in order:
        if len(picked) == n:
            break
        if int(i) not in picked:
            picked.append(int(i))
    return picked


def abs_arguments(problem):
    """A Function d -> (x (m,), dx/dd (m, n_design), scale s (m,)) of the objective's |.|
    arguments through the analytic IK, or None when the objective has no torque expression or no |.|."""
    kind = None if problem.objective is None else problem.objective.kind
    if kind is None or getattr(kind, "expr", None) is None:
        return None
    tau = ca.SX.sym("tau", problem.robot.n_joints)
    tau_max = problem.torque_max_Nm
    rec = _AbsRecorder()
    kind.expr(tau, ca.DM(tau_max), rec)
    if not rec.args:
        return None
    x_tau = ca.vertcat(*rec.args)
    scale = np.array(ca.Function("s", [tau], [ca.mtimes(ca.fabs(ca.jacobian(x_tau, tau)), ca.DM(tau_max))])(
        np.zeros(tau.shape[0]))).ravel()
    d = ca.SX.sym("design", problem.n_design)
    pose = problem.pose_expr(d)
    q = problem.f("ik")(pose, problem.joint_design_of(d))[0]
    x = ca.substitute(x_tau, tau, problem.f("torques")(pose, q))
    return ca.Function("abs_arguments", [d], [x, ca.jacobian(x, d)]), scale


def _side(fn, d0, j, target, lo, hi, steps=4):
    """Newton steps along dx_j/dd from d0 toward x_j = target, clipped to the box; the design
    when x_j ends on target's side, else None."""
    d = d0.copy()
    for _ in range(steps):
        x, J = (np.array(v) for v in fn(d))
        xj, g = float(x.ravel()[j]), J[j].ravel()
        if not (np.isfinite(xj) and np.all(np.isfinite(g))):
            return None
        if xj * target > 0 and abs(xj) >= 0.5 * abs(target):
            return d
        gg = float(g @ g)
        if gg == 0.0:
            return None
        d = np.clip(d + (target - xj) / gg * g, lo, hi)
    x = float(np.array(fn(d)[0]).ravel()[j])
    return d if np.isfinite(x) and x * target > 0 else None


def side_starts(problem, bases, share: float, max_pairs: int):
    """[(design, origin)] pairs on both sides of every near-zero |.| argument at the base starts
    (bases: [(k, design)], best first), at most max_pairs pairs."""
    made = abs_arguments(problem)
    if made is None or max_pairs <= 0:
        return []
    fn, scale = made
    width = problem.upper - problem.lower
    lo, hi = problem.lower + SIDE_MARGIN * width, problem.upper - SIDE_MARGIN * width
    names = [j.name for j in problem.robot.joints]
    out, pairs = [], 0
    seen = [d for _, d in bases]

    def known(d):  # a design already among the starts (mirror joints give the same pair)
        return any(np.all(np.abs(d - e) <= 1e-9 * np.maximum(width, 1.0)) for e in seen)
    for k, d0 in bases:
        x = np.array(fn(d0)[0]).ravel()
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.abs(x) / scale
        for j in np.argsort(rel, kind="stable"):
            if pairs >= max_pairs:
                return out
            if not (np.isfinite(rel[j]) and rel[j] < share):
                break
            sides = [(s, _side(fn, d0, j, s * share * scale[j], lo, hi)) for s in (1.0, -1.0)]
            if any(d is None for _, d in sides):
                continue  # a torque the design cannot move to both signs here (e.g. identically zero)
            if all(known(d) for _, d in sides):
                continue
            seen += [d for _, d in sides]
            what = names[j] if len(x) == len(names) else f"|.| argument {j}"
            out += [(d, f"side of start {k}: {what} {'+' if s > 0 else '-'} (was {x[j]:.3g})") for s, d in sides]
            pairs += 1
    return out


def plan_starts(problem, options, seed: int, profile_starts: list) -> StartPlan:
    """The starts of one solve (see the module docstring): the initial design, the sampled or
    uniform ones, the side pairs, then ``profile_starts`` (SI designs, already checked)."""
    designs, origins = [problem.initial_design], ["initial design"]
    n = options.n_starts - 1
    info: dict = {"starts_from": options.starts_from}
    if options.starts_from == "uniform":
        designs += uniform_starts(problem, n, seed)
        origins += [f"uniform draw {i}" for i in range(n)]
    else:
        t0 = time.perf_counter()
        size = options.statics_sample_size if problem.statics_objective else options.sample_size
        D = box_sample(problem, size, seed, options.sample_method)
        t_sample = time.perf_counter()
        order, ok, _ = rank_sample(problem, D)
        U = (D - problem.lower) / np.where(problem.upper > problem.lower, problem.upper - problem.lower, 1.0)
        picked = spread_pick(U, order, n, options.min_distance)
        rank = {int(i): r for r, i in enumerate(order)}
        t_eval = time.perf_counter()
        designs += [D[i] for i in picked]
        origins += [f"sample point {i}, rank {rank[i]} of {len(D)}" + ("" if ok[i] else " (infeasible)")
                    for i in picked]
        pairs = side_starts(problem, list(enumerate(designs)), options.zero_torque_share, options.max_side_pairs)
        designs += [d for d, _ in pairs]
        origins += [o for _, o in pairs]
        info.update({"method": options.sample_method, "size": int(len(D)), "feasible": int(ok.sum()),
                     "draw_time_s": t_sample - t0, "evaluation_time_s": t_eval - t_sample,
                     "side_time_s": time.perf_counter() - t_eval, "side_pairs": len(pairs) // 2})
    designs += list(profile_starts)
    origins += [f"profile starts[{i}]" for i in range(len(profile_starts))]
    return StartPlan(designs, origins, info)
