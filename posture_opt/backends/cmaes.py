"""The CMA-ES backend (Hansen's ``cma``): a covariance-matrix-adaptation evolution strategy with
IPOP or BIPOP restarts, each generation evaluated in ONE ``evaluate_batch`` call.

Maths. The search runs on the unit box: y in [0, 1]^n, design x = l + y (u - l) (SI), so that
``sigma0`` is a share of the box in every variable. Each generation samples lambda points
y_k ~ N(m, sigma^2 C), brought into [0, 1]^n by cma's ``BoundTransform`` (a smooth, piecewise
quadratic map: every evaluated point lies in the box) or, with ``bounds: penalty``, by cma's
``BoundPenalty`` (points outside are clipped and cma adds its own quadratic penalty to f). With
g = s F maximized (s = +1 maximize, -1 minimize) and the constraint layer's summed excesses
V_ik (kinematic groups) and V_tau (load groups) from ``v.penalty_parts()``, cma minimizes

    f_k = -g_k                                     k feasible (the layer's verdict)
    f_k = f_worst + 1 + w_ik V_ik + w_tau V_tau    k infeasible

with f_worst the largest f of the generation's feasible points (0 if none): Deb's
feasibility-first rules as a penalty. Every infeasible point ranks below every feasible one,
feasible points rank by their objective, infeasible ones by their weighted violation (their
objective is not used: where the IK fails it is no posture's). cma's updates use only the
ranks, so the offset changes nothing else. w_ik = ``penalty.ik_weight``, w_tau =
``penalty.torque_weight``.

Restarts (cma.fmin2): the first run has ``population`` points (cma's 4 + 3 ln n when null);
``ipop`` doubles it at each of ``restarts`` restarts; ``bipop`` interleaves those large runs
with small-population local runs of smaller sigma (BIPOP-CMA-ES), the small ones not counted
in ``restarts``. Every run starts at a point drawn uniformly in the box, the first at the
problem's initial design when ``start: initial``. A run ends on cma's own criteria (its
tolerances ``tol_x`` on the unit box, ``tol_fun`` on f); all runs together stop at
``max_evaluations`` (the last generation may pass it by at most a population).

The answer is the best point ever evaluated under Deb's order (feasible by g, else least V),
status ``feasible`` (a CMA-ES result is never ``optimal``). Seeded: cma draws from numpy's
global generator, which solve seeds with seed_state(seed) (any int, mod 2^32: seeds.py) and
gives back afterwards, so a seed reproduces the run bit for bit. History: one row per
generation, like the GA's (gen, evals, n_feasible, best_objective = the best feasible so far,
mean_objective of the generation's feasible points, min and mean violation V_ik + V_tau), plus
restart, popsize and sigma. Ctrl-C returns the best so far, ``interrupted=True``.
"""

from __future__ import annotations

import math
import time
import warnings
from contextlib import contextmanager
from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from ..config.validation import Strict
from .base import importable, search_result, sense_sign
from .ga_ops import deb_key
from .seeds import seed_state
from .unmet import UnmetTally

name = "cmaes"
certifies = False  # an evolution strategy's best is feasible, never a certificate

_STRICT = ConfigDict(**Strict.model_config) | {"strict": True}


class Penalty(Strict):
    """Weights of the violation measure that ranks infeasible points (module docstring)."""

    model_config = _STRICT
    torque_weight: float = Field(1.0, ge=0)  # w_tau, per unit of summed load-group excess
    ik_weight: float = Field(1.0, ge=0)  # w_ik, per unit of summed kinematic-group excess


class Options(Strict):
    """Everything a CMA-ES profile may set; unknown keys and wrong types are errors."""

    model_config = _STRICT
    population: int | None = Field(None, ge=2)  # lambda of the first run (None: cma's 4 + 3 ln n)
    sigma0: float = Field(0.25, gt=0, le=1)  # initial step, a share of the box in every variable
    max_evaluations: int = Field(5000, ge=1)  # over all runs
    restarts: int = Field(4, ge=0)  # IPOP restarts (BIPOP: large-population restarts)
    restart_strategy: Literal["ipop", "bipop"] = "ipop"
    bounds: Literal["transform", "penalty"] = "transform"  # cma's BoundTransform or BoundPenalty
    start: Literal["initial", "random"] = "random"  # where the first run starts
    tol_x: float = Field(1e-12, gt=0)  # cma's tolx, on the unit box
    tol_fun: float = Field(1e-12, ge=0)  # cma's tolfun and tolfunhist, on f
    penalty: Penalty = Penalty()


def available() -> bool:
    return importable("cma")


@contextmanager
def _seeded_numpy_global(seed: int):
    """cma draws from numpy's global generator: seed it (seeds.py) for the run, then give it back."""
    saved = np.random.get_state()
    np.random.seed(seed_state(seed))
    try:
        yield
    finally:
        np.random.set_state(saved)


class _Run:
    """The objective cma calls once per generation, the best so far and the history."""

    def __init__(self, problem, options: Options, sign: float):
        self.problem, self.options, self.sign = problem, options, sign
        self.span = problem.upper - problem.lower
        self.evaluations = 0
        self.best = None  # (Deb key, design)
        self.best_feasible = math.nan  # objective of the best feasible point so far
        self.tally = UnmetTally(problem)
        self.history: list[dict] = []
        self.restart = 0
        self.es = None

    def design(self, Y) -> np.ndarray:
        return self.problem.lower + np.clip(np.asarray(Y, float), 0.0, 1.0) * self.span

    def __call__(self, Y) -> list[float]:
        """f of a generation Y (lambda, n): one evaluate_batch call (module docstring)."""
        D = self.design(np.array(Y, float).reshape(len(Y), -1))
        out = self.problem.evaluate_batch(D)
        F = out["objective"][:, 0]
        v = self.problem.violations(out)
        v_ik, v_tau = (np.nan_to_num(a, nan=1.0, posinf=1.0) for a in v.penalty_parts())
        feasible = v.feasible & np.isfinite(F)
        V = self.options.penalty.ik_weight * v_ik + self.options.penalty.torque_weight * v_tau
        g = self.sign * F
        f_worst = float(np.max(-g[feasible])) if feasible.any() else 0.0
        f = np.where(feasible, -g, f_worst + 1.0 + V)
        self.evaluations += len(D)
        self.tally.add(out)
        k = int(np.argmax(np.where(feasible, g, -np.inf))) if feasible.any() else int(np.argmin(V))
        key = deb_key(float(g[k]), float(V[k]), bool(feasible[k]))
        if self.best is None or key > self.best[0]:
            self.best = (key, D[k].copy())
            if feasible[k]:
                self.best_feasible = float(F[k])
        viol = v_ik + v_tau
        Ff = F[feasible]
        es = self.es
        self.history.append({
            "gen": len(self.history), "evals": len(D), "n_feasible": int(feasible.sum()),
            "best_objective": self.best_feasible, "mean_objective": float(Ff.mean()) if Ff.size else math.nan,
            "min_violation": float(viol.min()), "mean_violation": float(viol.mean()),
            "restart": self.restart, "popsize": len(D), "sigma": float(es.sigma) if es is not None else math.nan})
        return f.tolist()

    def on_run_start(self, es):
        if self.es is not None:
            self.restart += 1
        self.es = es

    def unmet_message(self) -> str:
        parts = self.tally.parts("points")
        if not parts and self.tally.reachable == 0:
            parts = ["IK: no point reaches all contacts at once"]
        return "; ".join(parts)


def _cma_options(problem, options: Options) -> dict:
    import cma

    handler = cma.BoundTransform if options.bounds == "transform" else cma.BoundPenalty
    n = problem.n_design
    opts = {"bounds": [[0.0] * n, [1.0] * n], "BoundaryHandler": handler, "maxfevals": options.max_evaluations,
            "tolx": options.tol_x, "tolfun": options.tol_fun, "tolfunhist": options.tol_fun,
            "seed": math.nan,  # nan: cma leaves numpy's global generator as solve seeded it
            "verbose": -9, "verb_log": 0, "verb_disp": 0, "verb_filenameprefix": "", "CMA_elitist": False,
            "eval_final_mean": False}  # every evaluation is a generation's (one batch each)
    if options.population is not None:
        opts["popsize"] = options.population
    return opts


def solve(problem, profile, seed):
    """Run CMA-ES as ``profile.options`` say on ``problem``; the Result is recomputed by make_result."""
    import cma

    options: Options = profile.options
    sign = sense_sign(problem)
    run = _Run(problem, options, sign)
    y_init = (problem.initial_design - problem.lower) / run.span
    starts = {"n": 0}

    def x0():  # cma calls it once per run: the first at the initial design if asked, the others uniform
        starts["n"] += 1
        if starts["n"] == 1 and options.start == "initial":
            return np.clip(y_init, 0.0, 1.0)
        return np.random.uniform(0.0, 1.0, problem.n_design)

    interrupted = False
    t0 = time.perf_counter()
    es = None
    with _seeded_numpy_global(seed), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cma's notices (flat fitness, ...) go nowhere: the history says it
        try:
            _, es = cma.fmin2(None, x0, options.sigma0, _cma_options(problem, options), parallel_objective=run,
                              restarts=options.restarts, bipop=options.restart_strategy == "bipop",
                              init_callback=run.on_run_start)
        except KeyboardInterrupt:
            interrupted = True
    wall = time.perf_counter() - t0
    extra = {"runs": run.restart + 1 if run.history else 0, "options": options.model_dump(),
             "stop": {str(k): str(v) for k, v in es.stop(check=False).items()} if es is not None else {}}
    return search_result(problem, profile, best=run.best, interrupted=interrupted,
                         stopped=f"interrupted after {run.evaluations} evaluations",
                         done=f"{len(run.history)} generations in {extra['runs']} runs", unmet=run.unmet_message,
                         wall_time_s=wall, evaluations=run.evaluations, seed=seed, history=run.history, extra=extra)
