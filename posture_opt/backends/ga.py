"""The genetic-algorithm backend on DEAP: the paper's simple GA and a tuned variant.

Maths. Design x in the box [l, u] (SI), objective F(x) with sense s (+1 maximize, -1 minimize),
g = s F always maximized. From one batch evaluation of the population (``evaluate_batch``):

    V_ik(x)  >= 0   the constraint layer's summed excess of its kinematic groups (closure [m,
                    rad], reach margin, joint limits [rad], box; posture_opt/problem/constraints.py)
    V_tau(x) >= 0   the summed excess of its load groups (sum_i max(0, |tau_i| / tau_max_i - 1),
                    or the statics violation under forces: equilibrium)

A posture is "IK ok" when the layer's kinematic groups are met, feasible when all groups are
(both within the problem's tolerance): the GA compares no violation with a number itself.

``fitness: penalty`` (the paper's penalty formulation; its form is not in the paper, chosen here):

    m(F)  = max(F - L, eps)                   maximize, L the kind's declared lower bound (0 here)
    m(F)  = 1 / (1 + max(F - L, 0))           minimize
    (a kind without a bound: ga_ops.merit's phi, which assumes no sign of F)
    f(x)  = m(F) / (1 + w_tau V_tau)          if the IK solves
    f(x)  = eps / (1 + w_ik V_ik)             if it does not

f > 0 everywhere, so roulette selection (probability f_k / sum f) is defined; the torque
penalty is multiplicative (scale-free in F); an IK failure gets a fitness at most eps, below
every posture the IK reaches, since its torques and F are not those of a posture at all.
eps = ``penalty.floor``, w_tau = ``penalty.torque_weight``, w_ik = ``penalty.ik_weight``.

``fitness: feasibility_first`` (Deb's rules, for tournaments): the DEAP fitness is the pair

    (-V, g if feasible else 0),   V = w_ik V_ik + w_tau V_tau (0 when feasible),

compared lexicographically: a feasible individual beats an infeasible one, two feasible ones
compare by g, two infeasible ones by V.

Loop (written here: DEAP's eaSimple has no elitism). Generation 0 is a uniform random
population of N; each of the G following generations: select N (roulette or tournament),
pair neighbours and cross each pair with probability Pc (one-point, or bounded SBX on the
[0, 1] real genes), mutate every child gene-wise with probability Pm per bit/gene (bit flip,
or bounded polynomial, its index eta_g at generation g: mut_eta, or with mut_eta_final the
geometric eta_g = mut_eta (mut_eta_final / mut_eta)^((g - 1) / (G - 1))), evaluate the whole
population in ONE ``evaluate_batch`` call, then:

    elitism paper   if no child is as fit as the previous generation's best, that best replaces
                    the weakest child (the paper's rule)
    elitism elites  the n_elites best parents replace the n_elites weakest children
    elitism none    nothing

evaluations = N (G + 1). The DEAP logbook (Result.history) has one row per generation g = 0..G
over the population that survives it (elites included): gen, evals, n_feasible,
best_objective and mean_objective (of its feasible individuals, NaN if none), best_fitness and
mean_fitness, min_violation and mean_violation (V_ik + V_tau). The returned design is the best
individual ever evaluated under
Deb's order (feasible by g, else least V): with elitism it is the final elite.

Two implementations of that loop. ``coding: binary`` (the paper's GA) runs on DEAP individuals
with DEAP's operators, which draw from the global ``random`` module; solve seeds it from
``seed`` (any int, taken mod 2^32: seeds.py) and restores the caller's state afterwards.
``coding: real`` runs on arrays, the whole population at once (ga_ops' vectorized tournament or
roulette, bounded SBX and polynomial mutation: DEAP's formulas), drawing from a numpy Generator
seeded with seed_state(seed); its runs are not DEAP's draw for draw, only in distribution.
Either way a seed reproduces the run bit for bit. Ctrl-C returns the best so far,
``interrupted=True``. Status ``feasible`` or ``infeasible`` (never ``optimal``).
"""

from __future__ import annotations

import random
import time
from contextlib import contextmanager
from typing import Literal

import numpy as np
from deap import base, tools
from pydantic import ConfigDict, Field, model_validator

from ..config.validation import Strict
from . import ga_ops as ops
from .base import importable, search_result, sense_sign
from .seeds import seed_state
from .unmet import UnmetTally

name = "ga"
MAX_EVALUATIONS = 100_000_000  # a run's designs at most (a day of the paper GA's evaluations)
certifies = False  # a GA's best is feasible, never a certificate

_STRICT = ConfigDict(**Strict.model_config) | {"strict": True}


class Penalty(Strict):
    """Constants of the penalty / violation measure (see the module docstring)."""

    model_config = _STRICT
    torque_weight: float = Field(10.0, ge=0)  # w_tau, per unit of summed torque-ratio excess
    ik_weight: float = Field(100.0, ge=0)  # w_ik, per unit of IK violation
    floor: float = Field(1e-6, gt=0)  # eps: smallest fitness; IK failures sit at or below it


class Options(Strict):
    """Everything a GA profile may set; unknown keys and wrong types are errors."""

    model_config = _STRICT
    # resource limits: a run evaluates population x (generations + 1) designs, at most MAX_EVALUATIONS
    population: int = Field(100, ge=2, le=1_000_000)
    generations: int = Field(300, ge=1, le=10_000_000)  # bred after the random generation 0
    coding: Literal["binary", "real"] = "binary"
    bits_per_variable: int = Field(16, ge=2, le=30)  # binary coding only
    selection: Literal["roulette", "tournament"] = "roulette"
    tournament_size: int = Field(3, ge=2)
    crossover: Literal["one_point", "sbx"] = "one_point"
    cx_probability: float = Field(0.8, ge=0, le=1)  # Pc, per pair
    cx_eta: float = Field(15.0, gt=0)  # SBX distribution index
    mutation: Literal["flip_bit", "polynomial"] = "flip_bit"
    mutation_probability: float = Field(0.01, ge=0, le=1)  # Pm, per bit (flip_bit) or per gene
    mut_eta: float = Field(20.0, gt=0)  # polynomial-mutation distribution index (at generation 1)
    # the index at the last generation (coding real): it moves from mut_eta to this geometrically over
    # the generations (ga.mut_eta), coarse steps early and fine ones late; None: mut_eta throughout
    mut_eta_final: float | None = Field(None, gt=0)
    fitness: Literal["penalty", "feasibility_first"] = "penalty"
    penalty: Penalty = Penalty()
    elitism: Literal["paper", "elites", "none"] = "paper"
    n_elites: int = Field(1, ge=1)  # elitism: elites
    progress: bool = True  # progress bar on stderr when it is a terminal

    @model_validator(mode="after")
    def _consistent(self):
        n = self.population * (self.generations + 1)
        if n > MAX_EVALUATIONS:
            raise ValueError(f"population x (generations + 1) at most {MAX_EVALUATIONS:.0e} evaluations (found "
                             f"{self.population} x {self.generations + 1} = {n:.3g})")
        if self.coding == "binary" and (self.crossover == "sbx" or self.mutation == "polynomial"):
            raise ValueError("crossover one_point and mutation flip_bit with coding binary "
                             "(sbx and polynomial act on real genes)")
        if self.coding == "real" and self.mutation == "flip_bit":
            raise ValueError("mutation polynomial with coding real (flip_bit acts on bits)")
        if self.mut_eta_final is not None and self.coding != "real":
            raise ValueError("mut_eta_final with coding real (the binary coding's flip_bit has no index)")
        if self.selection == "roulette" and self.fitness != "penalty":
            raise ValueError("fitness penalty with selection roulette (roulette needs one positive value)")
        if self.elitism == "elites" and self.n_elites >= self.population:
            raise ValueError(f"n_elites below population ({self.population})")
        return self


def available() -> bool:
    return importable("deap")


@contextmanager
def _seeded_global_random(seed: int):
    """DEAP's operators use the global ``random``: seed it (seeds.py: seed mod 2^32) for the run, then give it back."""
    saved = random.getstate()
    random.seed(seed_state(seed))
    try:
        yield random
    finally:
        random.setstate(saved)


def _toolbox(options) -> base.Toolbox:
    tb = base.Toolbox()
    if options.selection == "roulette":
        tb.register("select", ops.selRoulette)  # DEAP's, O(k log N)
    else:
        tb.register("select", tools.selTournament, tournsize=options.tournament_size)
    if options.crossover == "one_point":
        tb.register("mate", tools.cxOnePoint)
    else:
        tb.register("mate", tools.cxSimulatedBinaryBounded, eta=options.cx_eta, low=0.0, up=1.0)
    if options.mutation == "flip_bit":
        tb.register("mutate", tools.mutFlipBit, indpb=options.mutation_probability)
    else:
        tb.register("mutate", tools.mutPolynomialBounded, eta=options.mut_eta, low=0.0, up=1.0,
                    indpb=options.mutation_probability)
    return tb


def _vary(tb, parents, options, rng):
    """Clone the selected parents, cross neighbour pairs with probability Pc, mutate every child."""
    kids = [ops.clone(p) for p in parents]
    for a, b in zip(kids[::2], kids[1::2]):
        if len(a) > 1 and rng.random() < options.cx_probability:
            tb.mate(a, b)
    for k in kids:
        tb.mutate(k)
    return kids


class _Run:
    """State of one GA run: the population, the best so far, what was ever met, the logbook."""

    def __init__(self, problem, options, sign):
        self.problem, self.options, self.sign = problem, options, sign
        self.fit_cls = ops.FitnessScalar if options.fitness == "penalty" else ops.FitnessLex
        self.evaluations = 0
        self.best = None  # (key, design)
        self.tally = UnmetTally(problem)  # which constraints no individual met (unmet.py, shared with grid, IPOPT)
        self.logbook = tools.Logbook()
        self.logbook.header = ["gen", "evals", "n_feasible", "best_objective", "mean_objective",
                               "best_fitness", "mean_fitness", "min_violation", "mean_violation"]

    def evaluate(self, pop):
        """One evaluate_batch call for the whole population; sets every fitness and measure."""
        fa = self.evaluate_designs(ops.decode(pop, self.problem.lower, self.problem.upper, self.options))
        ops.set_fitness(pop, fa["values"])
        ops.set_measures(pop, fa)

    def evaluate_designs(self, D, tuples: bool = True) -> dict:
        """One evaluate_batch call for designs D (N, n); the fitness arrays, the best so far kept."""
        out = self.problem.evaluate_batch(D)
        fa = ops.fitness_arrays(self.problem, out, self.sign, self.options, tuples)
        self.evaluations += len(D)
        viol = fa["v_ik"] + fa["v_tau"]
        k = int(np.argmax(np.where(fa["feasible"], fa["g"], -np.inf))) if fa["feasible"].any() else int(np.argmin(viol))
        key = ops.deb_key(float(fa["g"][k]), float(viol[k]), bool(fa["feasible"][k]))
        if self.best is None or key > self.best[0]:
            self.best = (key, D[k].copy())
        self.tally.add(out)
        return fa

    def record(self, pop, gen: int, evals: int):
        self.logbook.record(**ops.generation_record(gen, evals, pop, self.sign))

    def unmet_message(self) -> str:
        """Which constraints no evaluated individual met."""
        parts = self.tally.parts("individuals")
        if not parts and self.tally.reachable == 0:
            parts = ["IK: no individual reaches all contacts at once"]
        return "; ".join(parts)


def _elitism(options, parents, kids):
    # Fitness objects compare by their wvalues tuples (DEAP's base.Fitness): the same order, in C
    if options.elitism == "paper":
        champion = max(parents, key=ops.wkey)
        best = champion.fitness.wvalues
        if not any(k.fitness.wvalues >= best for k in kids):
            worst = min(range(len(kids)), key=lambda i: kids[i].fitness.wvalues)
            kids[worst] = ops.clone(champion)
    elif options.elitism == "elites":
        elites = tools.selBest(parents, options.n_elites)
        order = sorted(range(len(kids)), key=lambda i: kids[i].fitness.wvalues)
        for slot, e in zip(order, elites):
            kids[slot] = ops.clone(e)
    return kids


class _Population:
    """A real-coded population as arrays: genomes Y (N, n) in [0, 1] and, per individual, the
    fitness keys W (N, 2), objective F, violation V_ik + V_tau, feasibility and logged scalar."""

    FIELDS = ("Y", "W", "F", "viol", "ok", "scalar")

    def __init__(self, Y, fa):
        self.Y, self.W, self.F = Y, fa["W"], fa["F"]
        self.viol, self.ok, self.scalar = fa["v_ik"] + fa["v_tau"], fa["feasible"], fa["scalar"]

    def take(self, dst: np.ndarray, src: "_Population", idx: np.ndarray):
        """Individuals src[idx] replace self[dst]."""
        for f in self.FIELDS:
            getattr(self, f)[dst] = getattr(src, f)[idx]


def _elitism_arrays(options, parents: _Population, kids: _Population) -> _Population:
    """_elitism on arrays (the same rules, under the same lexicographic order of the keys)."""
    if options.elitism == "none":
        return kids
    r = ops.key_ranks(np.vstack([parents.W, kids.W]))
    rp, rk = r[:len(parents.W)], r[len(parents.W):]
    if options.elitism == "paper":
        champion = int(np.argmax(rp))
        if not np.any(rk >= rp[champion]):
            kids.take(np.array([int(np.argmin(rk))]), parents, np.array([champion]))
    else:
        elites = np.argsort(-rp, kind="stable")[:options.n_elites]
        slots = np.argsort(rk, kind="stable")[:len(elites)]
        kids.take(slots, parents, elites)
    return kids


def mut_eta(options, gen: int) -> float:
    """The polynomial mutation's distribution index at generation gen (1..G): mut_eta, or with
    mut_eta_final eta_g = mut_eta (mut_eta_final / mut_eta)^((g - 1) / (G - 1))."""
    if options.mut_eta_final is None or options.generations == 1:
        return options.mut_eta
    t = (gen - 1) / (options.generations - 1)
    return options.mut_eta * (options.mut_eta_final / options.mut_eta) ** t


def _generations_real(problem, options, run: _Run, rng: np.random.Generator, progress) -> int:
    """The loop of the module docstring on arrays (coding real), numpy's generator drawing;
    returns the last generation started."""
    lo, span = problem.lower, problem.upper - problem.lower
    N, n = options.population, problem.n_design

    def evaluated(Y):
        return _Population(Y, run.evaluate_designs(lo + Y * span, tuples=False))

    def record(pop, gen, evals):
        run.logbook.record(**ops.record_arrays(gen, evals, pop.F, pop.viol, pop.ok, pop.scalar, run.sign))

    pop = evaluated(rng.random((N, n)))
    record(pop, 0, N)
    gen = 0
    for gen in range(1, options.generations + 1):
        if options.selection == "roulette":
            idx = ops.sel_roulette(rng, pop.W[:, 0], N)
        else:
            idx = ops.sel_tournament(rng, ops.key_ranks(pop.W), N, options.tournament_size)
        Y = ops.cx_sbx_bounded(rng, pop.Y[idx], options.cx_probability, options.cx_eta) if n > 1 else pop.Y[idx]
        Y = ops.mut_polynomial_bounded(rng, Y, options.mutation_probability, mut_eta(options, gen))
        pop = _elitism_arrays(options, pop, evaluated(Y))
        record(pop, gen, N)
        row = run.logbook[-1]
        progress.update(gen, row["best_objective"], row["n_feasible"])
    return gen


def _generations_deap(problem, options, run: _Run, rng, progress) -> int:
    """The loop of the module docstring on DEAP individuals and operators (coding binary), the
    global ``random`` drawing; returns the last generation started."""
    tb = _toolbox(options)
    pop = [ops.Individual(ops.random_genome(rng, problem.n_design, options), run.fit_cls)
           for _ in range(options.population)]
    run.evaluate(pop)
    run.record(pop, 0, len(pop))
    gen = 0
    for gen in range(1, options.generations + 1):
        kids = _vary(tb, tb.select(pop, len(pop)), options, rng)
        run.evaluate(kids)
        pop = _elitism(options, pop, kids)
        run.record(pop, gen, len(kids))
        row = run.logbook[-1]
        progress.update(gen, row["best_objective"], row["n_feasible"])
    return gen


def solve(problem, profile, seed):
    """Run the GA of ``profile.options`` on ``problem``; the Result is recomputed by make_result."""
    options = profile.options
    sign = sense_sign(problem)
    run = _Run(problem, options, sign)
    progress = ops.Progress(options.generations, options.progress)
    gen, interrupted = 0, False
    t0 = time.perf_counter()
    try:
        if options.coding == "real":
            gen = _generations_real(problem, options, run, np.random.default_rng(seed_state(seed)), progress)
        else:
            with _seeded_global_random(seed) as rng:
                gen = _generations_deap(problem, options, run, rng, progress)
    except KeyboardInterrupt:
        interrupted = True
        gen = len(run.logbook)
    finally:
        progress.close()
    wall = time.perf_counter() - t0
    done = len(run.logbook) - 1  # generations completed after generation 0
    extra = {"generations_completed": max(done, 0), "options": options.model_dump()}
    return search_result(problem, profile, best=run.best, interrupted=interrupted,
                         stopped=f"interrupted at generation {gen} of {options.generations}",
                         done=f"{done} generations", unmet=run.unmet_message, wall_time_s=wall,
                         evaluations=run.evaluations, seed=seed, history=[dict(r) for r in run.logbook], extra=extra,
                         what="individual")
