"""The CMA-ES backend: the 0.1 % gap on the three paper cases, seeding, one batch per generation,
Deb's ranking through the constraint layer, the Backend contract."""

import dataclasses
import math

import numpy as np
import pytest

from posture_opt.backends import cmaes
from posture_opt.backends.base import gap, sense_sign
from posture_opt.backends.registry import get_backend, load_profile
from posture_opt.solving.runner import run_profile

from conftest import SOLVERS

F_STAR = {1: 17.9251450, 2: 0.05216174, 3: 57.8}  # the grid's certified optima (reports/paper)
GA_HISTORY_KEYS = {"gen", "evals", "n_feasible", "best_objective", "mean_objective", "min_violation",
                   "mean_violation"}


def with_options(profile, **update):
    return dataclasses.replace(profile, options=profile.options.model_copy(update=update))


@pytest.fixture(scope="module")
def profile():
    return load_profile(SOLVERS / "cmaes.yaml")


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_reaches_a_tenth_of_a_percent_at_four_of_five_seeds(paper_problems, profile, case):
    p = paper_problems[case]
    F0 = float(p.evaluate(p.initial_design)["objective"][0])
    gaps = []
    for seed in range(5):
        r = run_profile(p, profile, seed)
        assert r.status == "feasible" and not r.certified
        assert r.max_violation <= p.tolerance
        gaps.append(gap(p, r.objective_value, F_STAR[case], F0))
    assert sum(g <= 1e-3 for g in gaps) >= 4, gaps
    assert all(g >= -1e-6 for g in gaps), gaps  # nothing beats the certificate


def test_seed_reproduces_bit_for_bit_and_is_taken_mod_2_32(paper_problems, profile):
    p = paper_problems[2]
    quick = with_options(profile, max_evaluations=300)
    state = np.random.get_state()
    a, b = cmaes.solve(p, quick, 7), cmaes.solve(p, quick, 7 + 2**32)
    assert a.design.tobytes() == b.design.tobytes() and a.history == b.history
    c = cmaes.solve(p, quick, -1)
    assert c.design.tobytes() == cmaes.solve(p, quick, 2**32 - 1).design.tobytes()
    assert c.design.tobytes() != a.design.tobytes()
    after = np.random.get_state()
    assert after[0] == state[0] and np.array_equal(after[1], state[1]) and after[2:] == state[2:]  # given back


def test_one_batch_call_per_generation(paper_problems, profile, monkeypatch):
    p = paper_problems[1]
    sizes = []
    original = type(p).evaluate_batch

    def counted(self, D):
        sizes.append(len(D))
        return original(self, D)

    monkeypatch.setattr(type(p), "evaluate_batch", counted)
    r = cmaes.solve(p, with_options(profile, max_evaluations=400, restarts=2), 0)
    assert sizes == [h["evals"] for h in r.history]
    assert r.evaluations == sum(sizes) and 400 <= r.evaluations <= 400 + max(sizes)
    assert GA_HISTORY_KEYS <= set(r.history[0]) and [h["gen"] for h in r.history] == list(range(len(sizes)))
    best = np.array([h["best_objective"] for h in r.history])
    sign = sense_sign(p)
    ok = np.isfinite(best)
    assert np.all(np.diff(sign * best[ok]) >= 0)  # the best so far never worsens


def test_infeasible_points_rank_below_every_feasible_one(paper_problems, profile):
    """f from the constraint layer's verdict: feasible by objective, infeasible after them by violation."""
    p = paper_problems[3]
    run = cmaes._Run(p, profile.options, sense_sign(p))
    Y = np.random.default_rng(1).uniform(0, 1, (200, p.n_design))
    f = np.array(run(Y))
    ev = p.evaluate_batch(run.design(Y))
    v = p.violations(ev)
    feas = v.feasible & np.isfinite(ev["objective"][:, 0])
    assert 0 < feas.sum() < len(Y)
    assert f[~feas].min() > f[feas].max()
    np.testing.assert_array_equal(f[feas], -sense_sign(p) * ev["objective"][feas, 0])
    v_ik, v_tau = v.penalty_parts()
    V = np.nan_to_num(v_ik, nan=1.0, posinf=1.0) + np.nan_to_num(v_tau, nan=1.0, posinf=1.0)
    order = np.argsort(f[~feas], kind="stable")
    assert np.all(np.diff(V[~feas][order]) >= 0)


@pytest.mark.parametrize("update", [{"restart_strategy": "bipop"}, {"bounds": "penalty", "start": "initial"}],
                         ids=["bipop", "penalty-initial"])
def test_variants_stay_in_the_box_and_find_a_feasible_point(paper_problems, profile, update):
    p = paper_problems[1]
    r = cmaes.solve(p, with_options(profile, max_evaluations=500, **update), 3)
    assert r.status == "feasible"
    assert np.all(r.design >= p.lower) and np.all(r.design <= p.upper)


def test_registered_as_a_backend(profile):
    mod = get_backend("cmaes")
    assert mod.certifies is False and mod.available()
    assert profile.backend == "cmaes" and profile.options.sigma0 == pytest.approx(0.3)
    assert math.isfinite(profile.options.max_evaluations)
