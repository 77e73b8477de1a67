"""NSGA-II on DEAP for a Pareto problem (``objectives:``): the non-dominated feasible set.

Maths. Design x in the box [l, u] (SI), real-coded as genes y in [0, 1]^n, x = l + y (u - l).
The problem's k objectives F_1..F_k (``problem.objectives``, each with its sense s_j: +1
maximize, -1 minimize) are all maximized as g_j = s_j F_j. With V(x) >= 0 the constraint layer's
summed excess (posture_opt/problem/constraints.py: penalty_parts, kinematic + load) and "feasible" its
verdict, Deb's constrained domination (Deb 2000; NSGA-II paper, section VI):

    a dominates b   if a is feasible and b is not,
                    or both are infeasible and V(a) < V(b),
                    or both are feasible and g(a) >= g(b) component-wise, > in one.

That order is put into DEAP's own machinery (``tools.selNSGA2`` sorts by ``Fitness.dominates``
and spreads by crowding distance on ``Fitness.values``) through the Fitness subclass below; an
infeasible individual's values are (-V, ..., -V), so crowding among infeasible ones spreads by
violation only.

Loop (Deb et al. 2002): generation 0 is N uniform genomes; each of G generations: N parents by
DEAP's ``selTournamentDCD`` (binary tournaments on rank, then crowding), pairs crossed with
probability Pc by DEAP's bounded SBX (``cxSimulatedBinaryBounded``, eta_c), every child mutated
by DEAP's bounded polynomial mutation (``mutPolynomialBounded``, eta_m, per gene probability Pm),
the N children evaluated in ONE ``evaluate_batch`` call, then ``selNSGA2`` keeps N of the 2N.
evaluations = N (G + 1). DEAP's operators draw from the global ``random``, seeded with
seed_state(seed) for the run and given back afterwards (ga.py), so a seed reproduces the run
bit for bit.

The push trade-off (posture_opt/statics/tradeoff.py: forces: equilibrium, the primary
max_push_force, torque kinds after it). The genome carries one more gene, the push share s in
[0, 1]: the individual is the posture x holding the push P = s F*(x), F*(x) its largest push, and
its objectives are (P, K_2(x, P), ...) (each K_j optimized over the wrenches that balance P), so
that the population spreads over the trade-off set of (posture, push level) and not over the
postures' largest pushes alone. Feasibility is the posture's (its constraint layer verdict, F* a
number >= 0) and the K_j programs solved; the front entries carry ``push_N``.

The Result: ``extra["front"]`` the final population's feasible non-dominated individuals
(duplicates dropped), each {design (file units), objectives (k values, recomputed by the
shared Functions)}, sorted best first in the primary objective; ``design`` the front point best
in the primary. Status ``feasible`` (a GA's front is never a certificate), or ``infeasible``
when no individual is feasible.
"""

from __future__ import annotations

import time

import numpy as np
from deap import base, tools
from pydantic import ConfigDict, Field, model_validator

from ..statics import tradeoff as push_tradeoff
from ..config.validation import Strict
from ..problem.views import design_dict
from .base import make_result
from .ga import _seeded_global_random
from .ga import available as ga_available
from .unmet import UnmetTally

name = "nsga2"
certifies = False

_STRICT = ConfigDict(**Strict.model_config) | {"strict": True}


class Options(Strict):
    """Everything an NSGA-II profile may set; unknown keys and wrong types are errors."""

    model_config = _STRICT
    population: int = Field(60, ge=4)  # a multiple of 4 (selTournamentDCD takes them four at a time)
    generations: int = Field(100, ge=1)
    cx_probability: float = Field(0.9, ge=0, le=1)
    cx_eta: float = Field(20.0, gt=0)
    mutation_probability: float = Field(0.34, ge=0, le=1)  # per gene
    mut_eta: float = Field(20.0, gt=0)
    progress: bool = False  # accepted for symmetry with the GA profiles; NSGA-II prints nothing

    @model_validator(mode="after")
    def _multiple_of_four(self):
        if self.population % 4:
            raise ValueError(f"population a multiple of 4 (DEAP's selTournamentDCD), found {self.population}")
        return self


available = ga_available  # DEAP's: the GA backend's check


class FitnessConstrained(base.Fitness):
    """Maximized objectives g (weights +1) under Deb's constrained domination (module docstring).

    ``feasible`` and ``violation`` travel with the values; equality and hashing include them, so
    that DEAP's sortNondominated (which groups individuals by fitness) never merges a feasible
    individual with an infeasible one of equal values."""

    weights = ()  # set per problem by _fitness_class
    feasible = False
    violation = np.inf

    def dominates(self, other, obj=slice(None)):
        if self.feasible != other.feasible:
            return bool(self.feasible)
        if not self.feasible:
            return self.violation < other.violation
        return super().dominates(other, obj)

    def __hash__(self):
        return hash((self.wvalues, self.feasible, self.violation))

    def __eq__(self, other):
        return (self.wvalues, self.feasible, self.violation) == (other.wvalues, other.feasible, other.violation)

    def __deepcopy__(self, memo):
        copy = super().__deepcopy__(memo)
        copy.feasible, copy.violation = self.feasible, self.violation
        return copy


def _fitness_class(k: int):
    return type("FitnessConstrained%d" % k, (FitnessConstrained,), {"weights": (1.0,) * k})


class Individual(list):
    """Genes in [0, 1] with a FitnessConstrained."""

    def __init__(self, genes=(), fitness_cls=FitnessConstrained):
        super().__init__(genes)
        self.fitness = fitness_cls()


def signs(problem) -> np.ndarray:
    """(k,) +1 for a maximized objective, -1 for a minimized one."""
    return np.array([1.0 if o.sense == "maximize" else -1.0 for o in problem.objectives])


def non_dominated(G: np.ndarray, tol=0.0) -> np.ndarray:
    """(N,) bool: rows of G (N, k), all maximized, that no other row dominates beyond tol (a
    number or one per objective): b dominates a when b >= a - tol everywhere and b > a + tol
    somewhere. Of rows equal within tol, the first is kept."""
    G = np.asarray(G, float)
    tol = np.broadcast_to(np.asarray(tol, float), G.shape[1:])
    keep = np.ones(len(G), bool)
    for i in range(len(G)):
        ge = np.all(G >= G[i] - tol, axis=1)
        gt = np.any(G > G[i] + tol, axis=1)
        same = np.all(np.abs(G - G[i]) <= tol, axis=1)
        same[i:] = False
        keep[i] = not np.any(ge & gt) and not np.any(same & keep)
    return keep


def front_tolerance(G: np.ndarray, share: float = 1e-6) -> np.ndarray:
    """(k,) a tolerance per objective: share of its range over G (at least share of its size)."""
    G = np.asarray(G, float)
    span = G.max(axis=0) - G.min(axis=0) if len(G) else np.zeros(G.shape[1])
    return share * np.maximum(span, np.abs(G).max(axis=0, initial=0.0) * 1e-3)


def front_entries(problem, designs: np.ndarray, objectives: np.ndarray, push_N=None) -> list[dict]:
    """The front's points as Result.extra["front"] entries, sorted best first in the primary; a push
    trade-off's entries (statics/tradeoff.py) also carry the push level ``push_N`` [N] they hold."""
    order = np.argsort(-signs(problem)[0] * objectives[:, 0], kind="stable")
    out = [{"design": design_dict(problem, designs[i]), "objectives": [float(v) for v in objectives[i]]}
           for i in order]
    if push_N is not None:
        for e, i in zip(out, order):
            e["push_N"] = float(push_N[i])
    return out


def push_levels(problem, out: dict, share) -> np.ndarray:
    """(N,) the push levels P = s F*(theta) [N] of the shares s (N,) at an evaluate_batch output
    (NaN where F* is not a number or negative)."""
    Fs = np.asarray(out["objectives"], float)[:, 0]
    return np.where(np.isfinite(Fs) & (Fs >= 0), np.asarray(share, float) * Fs, np.nan)


class _Run:
    def __init__(self, problem, options):
        self.problem, self.options = problem, options
        self.sign = signs(problem)
        self.push = push_tradeoff.applies(problem)  # the genome carries the push share s (a last gene)
        self.n_genes = problem.n_design + (1 if self.push else 0)
        self.fit_cls = _fitness_class(len(problem.objectives))
        self.lo, self.span = problem.lower, problem.upper - problem.lower
        self.evaluations = 0
        self.tally = UnmetTally(problem)
        self.logbook = tools.Logbook()
        self.logbook.header = ["gen", "evals", "n_feasible", "front_size"] + [f"best_{o.name}"
                                                                               for o in problem.objectives]

    def evaluate(self, pop):
        """ONE evaluate_batch call for the whole list; sets every fitness."""
        out, F = self.objectives(np.array(pop, float))
        v = self.problem.violations(out)
        ok = v.feasible
        V = np.add(*v.penalty_parts())
        G = F * self.sign
        ok = ok & np.all(np.isfinite(G), axis=1)
        for ind, g, f, viol in zip(pop, G, ok, V):
            ind.fitness.values = tuple(g) if f else (-float(viol),) * len(self.sign)
            ind.fitness.feasible, ind.fitness.violation = bool(f), (0.0 if f else float(viol))
        self.evaluations += len(pop)
        self.tally.add(out)

    def objectives(self, Y):
        """(evaluate_batch output, F (N, k)) of genomes Y (N, n_genes): the problem's objectives, or
        under a push trade-off (P, K_j(theta, P)) at P = s F*(theta), s the last gene."""
        n = self.problem.n_design
        out = self.problem.evaluate_batch(self.lo + Y[:, :n] * self.span)
        if not self.push:
            return out, np.asarray(out["objectives"], float)
        P = push_levels(self.problem, out, Y[:, n])
        F = np.full((len(Y), len(self.sign)), np.nan)
        fin = np.isfinite(P)
        if fin.any():
            F[fin] = push_tradeoff.tradeoff(self.problem).values(out["pose"][fin], out["q"][fin], P[fin])
        out["push_N"] = P
        return out, F

    def record(self, pop, gen, evals):
        feas = [ind for ind in pop if ind.fitness.feasible]
        first = tools.sortNondominated(feas, len(feas), first_front_only=True)[0] if feas else []
        best = {f"best_{o.name}": (max(ind.fitness.values[j] for ind in feas) * self.sign[j] if feas else np.nan)
                for j, o in enumerate(self.problem.objectives)}
        self.logbook.record(gen=gen, evals=evals, n_feasible=len(feas), front_size=len(first), **best)


def _toolbox(options) -> base.Toolbox:
    tb = base.Toolbox()
    tb.register("mate", tools.cxSimulatedBinaryBounded, eta=options.cx_eta, low=0.0, up=1.0)
    tb.register("mutate", tools.mutPolynomialBounded, eta=options.mut_eta, low=0.0, up=1.0,
                indpb=options.mutation_probability)
    tb.register("select", tools.selNSGA2)
    tb.register("parents", tools.selTournamentDCD)
    return tb


def _clone(ind: Individual, fit_cls) -> Individual:
    return Individual(ind, fit_cls)  # genes copied, fitness fresh (the child is evaluated anew)


def _generations(problem, options, run: _Run, rng) -> list:
    tb = _toolbox(options)
    N, n = options.population, run.n_genes
    pop = [Individual([rng.random() for _ in range(n)], run.fit_cls) for _ in range(N)]
    run.evaluate(pop)
    pop = tb.select(pop, N)  # assigns the crowding distances selTournamentDCD reads
    run.record(pop, 0, N)
    for gen in range(1, options.generations + 1):
        kids = [_clone(p, run.fit_cls) for p in tb.parents(pop, N)]
        for a, b in zip(kids[::2], kids[1::2]):
            if n > 1 and rng.random() < options.cx_probability:
                tb.mate(a, b)
        for k in kids:
            tb.mutate(k)
        run.evaluate(kids)
        pop = tb.select(pop + kids, N)
        run.record(pop, gen, N)
    return pop


def solve(problem, profile, seed):
    """NSGA-II of ``profile.options`` on a problem with ``objectives`` (module docstring)."""
    t0 = time.perf_counter()
    opts: Options = profile.options
    seed = int(seed)
    if len(getattr(problem, "objectives", ())) < 2:
        return make_result(problem, profile, design=None, status="failed", raw_status="not run",
                           message="NSGA-II needs a problem with objectives: (2 or 3 kinds)",
                           wall_time_s=time.perf_counter() - t0, evaluations=0, seed=seed)
    run = _Run(problem, opts)
    interrupted = False
    pop = None
    with _seeded_global_random(seed) as rng:
        try:
            pop = _generations(problem, opts, run, rng)
        except KeyboardInterrupt:
            interrupted = True
    history = [dict(row) for row in run.logbook]
    wall = time.perf_counter() - t0
    feas = [ind for ind in (pop or []) if ind.fitness.feasible]
    if not feas:
        parts = run.tally.parts("individuals")
        return make_result(problem, profile, design=None, status="infeasible", raw_status="no feasible individual",
                           message="; ".join(parts) or "no feasible individual", wall_time_s=wall,
                           evaluations=run.evaluations, seed=seed, interrupted=interrupted, history=history)
    Y = np.unique(np.array(feas, float), axis=0)
    D = run.lo + Y[:, :problem.n_design] * run.span
    out, F = run.objectives(Y)  # the front recomputed by the shared Functions
    ok = problem.violations(out).feasible & np.all(np.isfinite(F), axis=1)
    P = out["push_N"][ok] if run.push else None
    D, F = D[ok], F[ok]
    keep = non_dominated(F * run.sign, front_tolerance(F))
    D, F = D[keep], F[keep]
    front = front_entries(problem, D, F, None if P is None else P[keep])
    best = int(np.argmax(run.sign[0] * F[:, 0]))
    extra = {"front": front, "objectives": [o.name for o in problem.objectives],
             "population": opts.population, "generations": opts.generations}
    return make_result(problem, profile, design=D[best], status="feasible", raw_status="front",
                       message=f"{len(front)} non-dominated feasible points in the final population of "
                               f"{opts.population}", wall_time_s=time.perf_counter() - t0,
                       evaluations=run.evaluations, seed=seed, interrupted=interrupted, history=history,
                       extra=extra)


__all__ = ["Options", "solve", "available", "non_dominated", "front_tolerance", "front_entries", "signs",
           "push_levels"]
