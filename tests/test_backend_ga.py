"""The DEAP GA backend: profiles, reproducibility, gaps against an independent optimum, failure paths.

The reference optimum F* is computed here independently of the GA: a uniform grid over the
design box through ``evaluate_batch`` and a shrinking-box zoom around the best feasible cells
(case 1's optimum is a vertex of the Pz and Ry bounds and the arms' reach boundary, case 2's
lies on the Ry bound); case 3's F* = 57.8 Nm follows from the hip-yaw joints, whose torque is
zero in every pose (so F <= their tau_max), and the straight horizontal arms that attain it.
"""

from __future__ import annotations

import random
from pathlib import Path

import numpy as np
import pytest
from deap import tools

from posture_opt.backends import ga, ga_ops
from posture_opt.backends.base import Profile, gap, sense_sign
from posture_opt.backends.registry import load_profile
from posture_opt.errors import InputError
from posture_opt.problem.build import load_problem
from posture_opt.problem.types import PostureProblem

from conftest import fake_violations

ROOT = Path(__file__).resolve().parents[1]
CASES = (1, 2, 3)
HISTORY_KEYS = {"gen", "evals", "n_feasible", "best_objective", "mean_objective", "best_fitness", "mean_fitness",
                "min_violation", "mean_violation"}


@pytest.fixture(scope="module")
def problems(paper_problems):
    return paper_problems  # conftest's: the three paper cases keyed 1, 2, 3


@pytest.fixture(scope="module")
def paper():
    return load_profile(ROOT / "solvers/sga-paper.yaml")


@pytest.fixture(scope="module")
def tuned():
    return load_profile(ROOT / "solvers/ga-tuned.yaml")


def small(profile, **changes) -> Profile:
    """The profile with some options changed (a short run), validated again."""
    data = profile.options.model_dump() | {"progress": False} | changes
    return Profile(profile.name, "ga", "", ga.Options.model_validate(data))


# ---- an independent reference optimum ------------------------------------------------------------
def _signed_feasible(problem, D):
    out = problem.evaluate_batch(D)
    g = sense_sign(problem) * out["objective"][:, 0]
    return np.where(problem.feasible(out), g, -np.inf)


def _box(lo, hi, n):
    axes = [np.linspace(a, b, n) for a, b in zip(lo, hi)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(lo))


def reference_optimum(problem, n=25, starts=3, iters=35, m=9, shrink=0.6) -> float:
    """Best feasible F: an n^3 grid, then from the best cells a box of m^3 points shrinking by 0.6."""
    lo, hi = problem.lower, problem.upper
    D = _box(lo, hi, n)
    g = _signed_feasible(problem, D)
    best = -np.inf
    for i in np.argsort(-g)[:starts]:
        c, gc, w = D[i], g[i], (hi - lo) / (n - 1)
        for _ in range(iters):
            D2 = _box(np.maximum(lo, c - w), np.minimum(hi, c + w), m)
            g2 = _signed_feasible(problem, D2)
            j = int(np.argmax(g2))
            if g2[j] >= gc:
                c, gc = D2[j], g2[j]
            w = w * shrink
        best = max(best, gc)
    return float(sense_sign(problem) * best)


def case3_optimum(problem) -> float:
    """min_i (tau_max_i - |tau_i|) <= tau_max of a joint whose torque is always 0 (hip yaw);
    attained with both arms straight and horizontal at the palms' height (zero arm torque)."""
    rng = np.random.default_rng(1)
    out = problem.evaluate_batch(problem.lower + rng.random((500, 3)) * (problem.upper - problem.lower))
    idle = np.all(out["tau_Nm"] == 0, axis=0)
    bound = float(problem.torque_max_Nm[idle].min())
    zero = np.zeros(problem.robot.n_joints)
    palm = np.array(problem.f("fk")(np.zeros(6), zero)[2])[:3, 3]  # r_palm with every limb hanging down
    shoulder = np.array(problem.f("joint_frames")(np.zeros(6), zero)[12])[:3, 3]  # r_shoulder_pitch
    reach = np.linalg.norm(palm - shoulder)
    target = problem.contacts[2].position_m
    straight = np.array([target[0] - reach - shoulder[0], target[2] - shoulder[2], 0.0])
    ev = problem.evaluate(straight)
    assert problem.feasible(ev)[0]
    assert float(ev["objective"][0]) == pytest.approx(bound, abs=1e-9)
    return bound


@pytest.fixture(scope="module")
def optimum(problems):
    return {1: reference_optimum(problems[1]), 2: reference_optimum(problems[2]),
            3: case3_optimum(problems[3])}


def initial_value(problem) -> float:
    return float(problem.evaluate(problem.initial_design)["objective"][0])


# ---- profiles ------------------------------------------------------------------------------------
def test_paper_profile_is_table_3(paper):
    o = paper.options
    assert paper.backend == "ga"
    assert (o.population, o.generations, o.cx_probability, o.mutation_probability) == (100, 300, 0.8, 0.01)
    assert (o.coding, o.bits_per_variable, o.selection, o.crossover, o.mutation, o.elitism) == (
        "binary", 16, "roulette", "one_point", "flip_bit", "paper")


def test_tuned_profile_loads(tuned):
    o = tuned.options
    assert (o.coding, o.selection, o.crossover, o.mutation, o.fitness, o.elitism) == (
        "real", "tournament", "sbx", "polynomial", "feasibility_first", "elites")
    assert o.population * (o.generations + 1) <= 20_000


@pytest.mark.parametrize("line, key", [
    ("populaton: 10", "options.populaton"),
    ("population: many", "options.population"),
    ("population: 10.5", "options.population"),
    ("selection: wheel", "options.selection"),
    ("penalty: {floor: 0}", "options.penalty.floor"),
    ("penalty: {weight: 3}", "options.penalty.weight"),
    ("crossover: sbx", "options"),  # sbx on a binary coding
    ("mut_eta_final: 200.0", "options"),  # a mutation index schedule on a binary coding
    ("mut_eta_final: 0", "options.mut_eta_final"),
], ids=["unknown-key", "not-int", "float-for-int", "bad-choice", "nonpositive", "unknown-nested", "inconsistent",
        "eta-final-binary", "eta-final-nonpositive"])
def test_bad_option_is_input_error(tmp_path, line, key):
    path = tmp_path / "bad.yaml"
    path.write_text(f"name: bad\nbackend: ga\noptions:\n  {line}\n")
    with pytest.raises(InputError) as info:
        load_profile(path)
    assert info.value.key == key
    assert info.value.file == str(path) and info.value.line in (3, 4)


# ---- operators and fitness -----------------------------------------------------------------------
def test_roulette_picks_what_deap_picks():
    rng = random.Random(1)
    pop = [ga_ops.Individual([i]) for i in range(100)]
    for ind in pop:
        ind.fitness.values = (rng.random() + 0.01,)
    random.seed(5)
    expected = tools.selRoulette(pop, 100)
    random.seed(5)
    assert all(a is b for a, b in zip(ga_ops.selRoulette(pop, 100), expected))


def test_decode_binary_and_real():
    lo, hi = np.array([0.0, -1.0]), np.array([1.0, 3.0])
    binary = ga.Options(bits_per_variable=3)
    D = ga_ops.decode([[0, 0, 0, 1, 1, 1], [1, 0, 0, 0, 1, 1]], lo, hi, binary)
    assert np.allclose(D, [[0.0, 3.0], [4 / 7, -1.0 + 4 * 3 / 7]])
    real = ga.Options(coding="real", crossover="sbx", mutation="polynomial")
    assert np.allclose(ga_ops.decode([[0.25, 0.5]], lo, hi, real), [[0.25, 1.0]])


def _fake_out(problem, F, v_ik, v_tau):
    return {"objective": np.asarray(F, float)[:, None]} | fake_violations(problem, v_ik, v_tau)


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["maximize", "minimize"])
def test_penalty_fitness_positive_and_ordered(sign, paper_problems):
    o = ga.Options()
    p = paper_problems[1 if sign > 0 else 2]
    # ok, torque over the limit, IK failed, IK failed worse, a larger objective
    out = _fake_out(p, [2.0, 2.0, 2.0, 2.0, 3.0], [0, 0, 0.1, 0.2, 0], [0, 0.5, 0, 0, 0])
    fa = ga_ops.fitness_arrays(p, out, sign, o)
    f = np.array([v[0] for v in fa["values"]])
    assert np.all(f > 0)
    merit = 2.0 if sign > 0 else 1 / 3.0
    assert f[0] == pytest.approx(merit) and f[1] == pytest.approx(merit / (1 + 10 * 0.5))
    assert f[3] < f[2] <= o.penalty.floor < f[1]
    assert (f[4] > f[0]) == (sign > 0)
    assert fa["feasible"].tolist() == [True, False, False, False, True]


def test_feasibility_first_is_lexicographic(paper_problems):
    o = ga.Options(coding="real", crossover="sbx", mutation="polynomial", selection="tournament",
                   fitness="feasibility_first")
    p = paper_problems[1]
    fa = ga_ops.fitness_arrays(p, _fake_out(p, [1.0, 9.0, 9.0, 0.5], [0, 0.1, 0.01, 0], [0, 0, 0, 0]), 1.0, o)
    fits = []
    for v in fa["values"]:
        fit = ga_ops.FitnessLex()
        fit.values = v
        fits.append(fit)
    assert fits[0] > fits[3] > fits[2] > fits[1]  # feasible by F, then infeasible by least violation


# ---- runs ----------------------------------------------------------------------------------------
def test_same_seed_same_design_bit_for_bit(problems, paper):
    prof = small(paper, population=30, generations=20)
    state = random.getstate()
    a = ga.solve(problems[1], prof, 7)
    b = ga.solve(problems[1], prof, 7)
    assert random.getstate() == state  # the caller's global random is given back
    assert a.design.tobytes() == b.design.tobytes() and a.history == b.history
    c = ga.solve(problems[1], prof, 8)
    assert c.found and c.seed == 8 and c.design.tobytes() != a.design.tobytes()


def test_negative_seed_is_its_own_seed_mod_2_32(problems, paper):
    """Any int seeds the run, taken mod 2^32 (seeds.py): -1 is 2^32 - 1, not 1 (Python's
    random.seed would take |seed|), and the global random is seeded with exactly that."""
    prof = small(paper, population=10, generations=3)
    a, b = ga.solve(problems[1], prof, -1), ga.solve(problems[1], prof, 2**32 - 1)
    assert a.seed == -1 and a.design.tobytes() == b.design.tobytes() and a.history == b.history
    assert ga.solve(problems[1], prof, 1).design.tobytes() != a.design.tobytes()
    with ga._seeded_global_random(-1) as rng:
        x = rng.random()
    random.seed(2**32 - 1)
    assert x == random.random()


def test_no_seed_reports_the_one_drawn(problems, paper):
    """The one seed rule (run_profile): None draws a seed, recorded in the Result, that replays the run."""
    from posture_opt.solving.runner import run_profile

    r = run_profile(problems[2], small(paper, population=10, generations=2), None)
    assert isinstance(r.seed, int)
    again = run_profile(problems[2], small(paper, population=10, generations=2), r.seed)
    assert again.design.tobytes() == r.design.tobytes()


@pytest.mark.parametrize("case", CASES, ids=[f"case{c}" for c in CASES])
def test_tuned_gap_below_one_percent(problems, tuned, optimum, case):
    p = problems[case]
    r = ga.solve(p, small(tuned), 0)
    assert r.status == "feasible" and not r.interrupted and r.max_violation <= 1e-8
    g = gap(p, sense_sign(p) * r.objective_value, sense_sign(p) * optimum[case], sense_sign(p) * initial_value(p))
    assert g < 0.01, (r.objective_value, optimum[case])
    assert g > -1e-4  # not better than the reference beyond its own accuracy
    best = sense_sign(p) * np.array([row["best_objective"] for row in r.history])
    assert np.all(np.diff(best[np.isfinite(best)]) >= 0)  # elites: the best feasible never lost


@pytest.mark.parametrize("case", CASES, ids=[f"case{c}" for c in CASES])
def test_paper_ga_feasible_and_better_than_initial(problems, paper, case):
    p = problems[case]
    r = ga.solve(p, small(paper), 0)
    assert r.status == "feasible" and r.backend == "ga" and r.evaluations == 100 * 301
    assert sense_sign(p) * (r.objective_value - initial_value(p)) > 0
    assert r.objective_value == pytest.approx(float(p.evaluate(r.design)["objective"][0]), abs=1e-12)
    assert np.all(r.design >= p.lower) and np.all(r.design <= p.upper)
    assert [row["gen"] for row in r.history] == list(range(301))
    assert all(set(row) == HISTORY_KEYS and row["evals"] == 100 for row in r.history)
    assert all(0 <= row["n_feasible"] <= 100 for row in r.history)
    best_ever = max(sense_sign(p) * row["best_objective"] for row in r.history if row["n_feasible"])
    assert sense_sign(p) * r.objective_value == pytest.approx(best_ever, abs=1e-9)


@pytest.mark.parametrize("which, case, pop, gens", [("paper", 1, 24, 9), ("tuned", 2, 16, 7)],
                         ids=["binary", "real-coding"])
def test_population_evaluated_in_one_batch_per_generation(problems, paper, tuned, monkeypatch, which, case, pop,
                                                          gens):
    sizes = []
    original = PostureProblem.evaluate_batch

    def counting(self, designs):
        sizes.append(len(designs))
        return original(self, designs)

    monkeypatch.setattr(PostureProblem, "evaluate_batch", counting)
    r = ga.solve(problems[case], small(paper if which == "paper" else tuned, population=pop, generations=gens), 0)
    assert sizes == [pop] * (gens + 1) and r.evaluations == pop * (gens + 1) and r.status == "feasible"


def test_ctrl_c_returns_best_so_far(problems, paper, monkeypatch):
    calls = []
    original = PostureProblem.evaluate_batch

    def interrupting(self, designs):
        calls.append(1)
        if len(calls) == 6:  # during generation 5
            raise KeyboardInterrupt
        return original(self, designs)

    monkeypatch.setattr(PostureProblem, "evaluate_batch", interrupting)
    r = ga.solve(problems[3], small(paper, population=40, generations=50), 0)
    assert r.interrupted and r.raw_status == "interrupted"
    assert "interrupted at generation 5" in r.message
    assert r.status == "feasible" and r.design is not None and r.evaluations == 5 * 40
    assert len(r.history) == 5 and r.extra["generations_completed"] == 4


def _variant(tmp_path, replace: dict) -> Path:
    text = (ROOT / "problems/paper-case1.yaml").read_text()
    text = text.replace("robot: robots/humanoid18.yaml", f"robot: {ROOT / 'problems/robots/humanoid18.yaml'}")
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "variant.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("replace, words", [
    ({"Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}":
      "Px: {lower: -0.60, upper: -0.50, unit: m, initial: -0.55}"}, ["IK", "r_palm", "l_palm"]),
    ({"force_N: [80, 0, 180]": "force_N: [800, 0, 1800]"}, ["torque limits"]),
], ids=["palms-out-of-reach", "torques-over-limits"])
def test_infeasible_problem_ends_infeasible(tmp_path, paper, replace, words):
    p = load_problem(_variant(tmp_path, replace))
    r = ga.solve(p, small(paper, population=20, generations=5), 0)
    assert r.status == "infeasible" and not r.found and r.max_violation > 0
    assert all(w in r.message for w in words), r.message
    assert r.design is not None and len(r.history) == 6


class _Stream:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


@pytest.mark.parametrize("tty, enabled, shown", [(True, True, True), (False, True, False), (True, False, False)],
                         ids=["terminal", "pipe", "disabled"])
def test_progress_only_on_a_terminal(tty, enabled, shown):
    stream = _Stream(tty)
    bar = ga_ops.Progress(10, enabled, stream)
    for gen in (1, 10):
        bar.update(gen, 57.5, 40)
    bar.close()
    assert bool(stream.text) == shown
    if shown:
        assert stream.text.startswith("\r") and "gen 10/10" in stream.text and stream.text.endswith("\n")


# ---- the two loops: DEAP for binary coding (bit-identical to before), arrays for real coding ----------
def _reference_ga():
    """BASE_REV's ga.py / ga_ops.py (before the vectorized real coding), loaded from git by the benchmark."""
    import importlib.util
    import shutil
    import subprocess

    if shutil.which("git") is None or subprocess.run(["git", "-C", str(ROOT), "cat-file", "-e", "f04c170"],
                                                     capture_output=True).returncode != 0:
        pytest.skip("needs the repository's history (git)")
    spec = importlib.util.spec_from_file_location("bench_speed", ROOT / "benchmarks/bench_speed.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench.reference_ga()


@pytest.mark.parametrize("case", CASES, ids=[f"case{c}" for c in CASES])
def test_paper_ga_is_bit_identical_to_before(problems, paper, case):
    """sga-paper (DEAP's operators, global random) gives the same design bytes and history as the
    GA before the vectorized real coding, at seeds 0-2."""
    ref = _reference_ga()
    prof = small(paper)
    for seed in (0, 1, 2):
        a, b = ga.solve(problems[case], prof, seed), ref.solve(problems[case], prof, seed)
        assert a.design.tobytes() == b.design.tobytes() and a.objective_value == b.objective_value
        assert a.history == b.history


def test_real_coding_draws_from_its_own_generator(problems, tuned):
    """The vectorized loop: the same seed gives the same bytes, seeds are taken mod 2^32, neither
    the global random nor numpy's global generator is touched."""
    prof = small(tuned, population=20, generations=10)
    state, np_state = random.getstate(), np.random.get_state()
    a, b = ga.solve(problems[3], prof, 5), ga.solve(problems[3], prof, 5 + 2**32)
    assert random.getstate() == state and np.random.get_state()[1].tobytes() == np_state[1].tobytes()
    assert a.design.tobytes() == b.design.tobytes() and a.history == b.history
    assert ga.solve(problems[3], prof, -1).design.tobytes() == ga.solve(problems[3], prof, 2**32 - 1).design.tobytes()
    assert ga.solve(problems[3], prof, 6).design.tobytes() != a.design.tobytes()
    assert [row["gen"] for row in a.history] == list(range(11)) and all(set(r) == HISTORY_KEYS for r in a.history)




@pytest.mark.parametrize("elitism", ["paper", "elites", "none"])
@pytest.mark.parametrize("selection, fitness", [("tournament", "feasibility_first"), ("roulette", "penalty")],
                         ids=["tournament", "roulette"])
def test_real_coding_every_option(problems, tuned, elitism, selection, fitness):
    r = ga.solve(problems[1], small(tuned, population=20, generations=15, elitism=elitism, selection=selection,
                                    fitness=fitness), 1)
    assert r.found and np.all(r.design >= problems[1].lower) and np.all(r.design <= problems[1].upper)
    if elitism != "none":
        best = np.array([row["best_objective"] for row in r.history])
        assert np.all(np.diff(best[np.isfinite(best)]) >= 0)  # the best survives (case 1 maximizes)


def test_mutation_index_schedule(problems, tuned, monkeypatch):
    """mut_eta_final: eta_g geometric from mut_eta (generation 1) to mut_eta_final (generation G),
    the index each generation's mutation is called with; without it, mut_eta throughout."""
    prof = small(tuned, population=10, generations=5, mut_eta=100.0, mut_eta_final=400.0)
    expected = [100.0 * 4.0 ** ((g - 1) / 4) for g in range(1, 6)]  # 100, 141.4, 200, 282.8, 400
    assert [ga.mut_eta(prof.options, g) for g in range(1, 6)] == pytest.approx(expected, rel=1e-15)
    assert expected[2] == pytest.approx(200.0) and expected[-1] == pytest.approx(400.0)
    seen = []
    real = ga_ops.mut_polynomial_bounded
    monkeypatch.setattr(ga_ops, "mut_polynomial_bounded",
                        lambda rng, Y, p, eta: seen.append(eta) or real(rng, Y, p, eta))
    ga.solve(problems[1], prof, 0)
    assert seen == pytest.approx(expected, rel=1e-15)
    seen.clear()
    ga.solve(problems[1], small(tuned, population=10, generations=5, mut_eta=100.0, mut_eta_final=None), 0)
    assert seen == [100.0] * 5


def test_key_ranks_order_as_deap_fitness():
    rng = np.random.default_rng(0)
    W = np.column_stack([-rng.integers(0, 3, 200) * 0.5, rng.integers(0, 5, 200) * 0.25])
    r = ga_ops.key_ranks(W)
    for i, j in rng.integers(0, 200, (500, 2)):
        fi, fj = ga_ops.FitnessLex(tuple(W[i])), ga_ops.FitnessLex(tuple(W[j]))
        assert (r[i] < r[j]) == (fi < fj) and (r[i] == r[j]) == (fi.wvalues == fj.wvalues)
    asp = ga_ops.sel_tournament(np.random.default_rng(1), r, 50, 200)  # 200 aspirants: near the best
    assert np.mean(r[asp] >= np.quantile(r, 0.9)) > 0.9


def test_sbx_and_polynomial_mutation_as_deap_in_distribution():
    """The vectorized operators against DEAP's, on the same parents: the same means and spreads
    (40,000 draws each), children in [0, 1], SBX preserving the parents' sum where not clipped."""
    parents = np.array([[0.3, 0.9, 0.02], [0.35, 0.5, 0.03]])
    K = 40_000
    random.seed(3)
    ref = []
    for _ in range(K):
        a, b = list(parents[0]), list(parents[1])
        if random.random() < 0.9:
            tools.cxSimulatedBinaryBounded(a, b, eta=50.0, low=0.0, up=1.0)
        ref.append(a + b)
    ref = np.array(ref)
    got = ga_ops.cx_sbx_bounded(np.random.default_rng(3), np.tile(parents, (K, 1)), 0.9, 50.0).reshape(K, 6)
    assert got.min() >= 0 and got.max() <= 1
    np.testing.assert_allclose(got.mean(0), ref.mean(0), atol=3e-3)
    np.testing.assert_allclose(got.std(0), ref.std(0), rtol=0.03)
    inner = np.all((got > 0) & (got < 1), axis=1)
    np.testing.assert_allclose(got[inner, :3] + got[inner, 3:], parents.sum(0) * np.ones((inner.sum(), 3)), atol=1e-12)
    x = [0.3, 0.999, 0.001]
    ref = []
    for _ in range(K):
        y = list(x)
        tools.mutPolynomialBounded(y, eta=100.0, low=0.0, up=1.0, indpb=0.34)
        ref.append(y)
    ref = np.array(ref)
    got = ga_ops.mut_polynomial_bounded(np.random.default_rng(4), np.tile(x, (K, 1)), 0.34, 100.0)
    assert got.min() >= 0 and got.max() <= 1
    np.testing.assert_allclose((got != x).mean(0), (ref != x).mean(0), atol=0.015)
    np.testing.assert_allclose(got.mean(0), ref.mean(0), atol=2e-4)
    np.testing.assert_allclose(got.std(0), ref.std(0), rtol=0.05)
    np.testing.assert_array_equal(ga_ops.mut_polynomial_bounded(np.random.default_rng(0), got, 0.0, 20.0), got)
