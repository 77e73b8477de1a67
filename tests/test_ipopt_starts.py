"""IPOPT's global starts (posture_opt/backends/ipopt/starts.py, issue 11 item 1).

F* of the paper's cases: tests/test_backend_ipopt.py (grid-certified 1, 2; by hand 3).
F* of tests/reference/thin-basin.yaml: 0.0756634340335, the grid backend with solvers/grid.yaml
(40^3 + 8 polished branches) and again at resolution 80 (80^3, same polish): both
0.07566343403352 at (Px, Pz, Ry) = (0.046445 m, 0.600 m, -15 deg), two bounds
(test_thin_basin_optimum_is_the_grids re-runs the 40^3 grid). Its local optimum, where every
uniform start ends: 0.0781094 at (0.056 m, 0.6239 m, -15 deg).

Measured (seeds 0-9, default profile): the paper cases reach F* at every seed both ways; on
thin-basin uniform starts reach it at none, sampled starts at all. Without the side starts
(max_side_pairs 0) the sample alone reached it at 7 of 10 seeds; with IPOPT's default
bound_push (1e-2, 10 mm in Pz: the strip's width) at 9 of 10.
"""

import dataclasses

import numpy as np
import pytest

from posture_opt.backends import grid
from posture_opt.backends.ipopt import backend as ipopt
from posture_opt.backends.ipopt import starts as st
from posture_opt.backends.base import gap
from posture_opt.backends.registry import load_profile
from posture_opt.problem.build import load_problem
from posture_opt.study.comparison import build_comparison

from conftest import PAPER_CASES, PROBLEMS, ROOT, SOLVERS

F_STAR = {1: 17.9251450, 2: 0.05216174, 3: 57.8, "thin-basin": 0.0756634340335}
F_LOCAL_THIN = 0.0781094
SHOULDERS = [12, 15]  # r_shoulder_pitch, l_shoulder_pitch (0-based)
SEEDS = range(10)  # the sweeps take about 15 s in all: in the default run


@pytest.fixture(scope="module")
def problems():
    out = {c: load_problem(PROBLEMS / f"{n}.yaml") for c, n in PAPER_CASES.items()}
    out["thin-basin"] = load_problem(ROOT / "tests" / "reference" / "thin-basin.yaml")
    return out


@pytest.fixture(scope="module")
def profile():
    return load_profile(SOLVERS / "ipopt.yaml")


def with_options(profile, **update):
    return dataclasses.replace(profile, options=profile.options.model_copy(update=update))


def solve(problem, profile, seed):
    return ipopt.solve(problem, profile, seed)


def gap_to_star(problem, key, value):
    return gap(problem, value, F_STAR[key], problem.evaluate(problem.initial_design)["objective"][0])


def test_default_profile_samples(profile):
    o = profile.options
    assert o.starts_from == "sample" and o.sample_size >= 1000 and o.max_side_pairs > 0
    assert ipopt.Options().starts_from == "uniform"  # a profile that does not say keeps the old rule


# ---- the plan ------------------------------------------------------------------------------------
def test_plan_keeps_initial_and_explicit_starts_and_is_seeded(problems, profile):
    p = problems["thin-basin"]
    opts = profile.options.model_copy(update={"starts": [[0.05, 0.7, -8.0]]})
    a, b = ipopt.start_plan(p, opts, 7), ipopt.start_plan(p, opts, 7)
    c = ipopt.start_plan(p, opts, 8)
    np.testing.assert_array_equal(np.array(a.designs), np.array(b.designs))
    assert not np.allclose(np.array(a.designs[1:5]), np.array(c.designs[1:5]))
    np.testing.assert_array_equal(a.designs[0], p.initial_design)
    assert a.origins[0] == "initial design" and a.origins[-1] == "profile starts[0]"
    np.testing.assert_allclose(a.designs[-1], p.design_from_file_units([0.05, 0.7, -8.0]))
    assert len(a.designs) == len(a.origins) == opts.n_starts + 2 * a.sample["side_pairs"] + 1
    assert all(o.startswith("sample point") for o in a.origins[1:opts.n_starts])
    for d in a.designs:
        assert np.all(p.lower <= d) and np.all(d <= p.upper)
    assert a.sample["size"] == opts.sample_size and 0 < a.sample["feasible"] <= opts.sample_size
    # the sampled starts: the best feasible points, spread at least min_distance apart
    D = np.array(a.designs[1:opts.n_starts])
    U = (D - p.lower) / (p.upper - p.lower)
    dist = np.linalg.norm(U[:, None] - U[None], axis=2)[np.triu_indices(len(U), 1)]
    assert dist.min() >= opts.min_distance
    ev = p.evaluate_batch(D)
    assert p.violations(ev).feasible.all()


def test_sampled_best_start_is_the_best_sample_point(problems, profile):
    p, o = problems[2], profile.options
    D = st.box_sample(p, o.sample_size, 3, o.sample_method)
    order, ok, ev = st.rank_sample(p, D)
    F = ev["objective"].ravel()
    assert ok[order[0]] and F[order[0]] == F[ok].min()  # minimized: the least feasible F first
    np.testing.assert_array_equal(ipopt.start_plan(p, o, 3).designs[1], D[order[0]])


@pytest.mark.parametrize("method", ["lhs", "sobol"])
def test_box_sample_fills_the_box(problems, method):
    p = problems[1]
    D = st.box_sample(p, 512, 0, method)
    U = (D - p.lower) / (p.upper - p.lower)
    assert D.shape == (512, 3) and U.min() >= 0 and U.max() < 1
    for k in range(3):  # every tenth of every axis holds about a tenth of the points
        counts = np.histogram(U[:, k], bins=10, range=(0, 1))[0]
        assert counts.min() >= 40 and counts.max() <= 62


def test_spread_pick_skips_close_points_then_fills_in():
    U = np.array([[0.0, 0.0], [0.05, 0.0], [0.5, 0.5], [0.52, 0.5], [1.0, 1.0]])
    assert st.spread_pick(U, np.arange(5), 3, 0.2) == [0, 2, 4]
    assert st.spread_pick(U, np.arange(5), 4, 0.2) == [0, 2, 4, 1]  # too few far apart: the next best
    assert st.spread_pick(U, np.array([3, 2, 1, 0, 4]), 2, 0.2) == [3, 1]


def test_side_starts_straddle_a_near_zero_shoulder_torque(problems, profile):
    """At Pz = 0.611 m, Ry = -15 deg the shoulder-pitch torques of thin-basin are near zero: the
    side pair puts them clearly positive in one start and negative in the other."""
    p, o = problems["thin-basin"], profile.options
    d0 = p.design_from_file_units([0.08, 0.611, -15.0])
    tau0 = p.evaluate(d0)["tau_Nm"]
    assert np.all(np.abs(tau0[SHOULDERS]) < o.zero_torque_share * p.torque_max_Nm[SHOULDERS])
    pairs = st.side_starts(p, [(0, d0)], o.zero_torque_share, 1)
    assert len(pairs) == 2
    (dp, op), (dm, om) = pairs
    j = next(j for j in SHOULDERS if p.robot.joints[j].name in op)
    assert op.endswith(f"{p.robot.joints[j].name} + (was {tau0[j]:.3g})") and " - (" in om
    tp, tm = p.evaluate(dp)["tau_Nm"][j], p.evaluate(dm)["tau_Nm"][j]
    bar = 0.2 * o.zero_torque_share * p.torque_max_Nm[j]  # clearly off zero (a bound may stop the full step)
    assert tp > bar and tm < -bar
    width = p.upper - p.lower
    for d in (dp, dm):
        assert np.all(d >= p.lower + st.SIDE_MARGIN * width - 1e-15)
        assert np.all(d <= p.upper - st.SIDE_MARGIN * width + 1e-15)


def test_no_side_starts_without_abs(problems):
    """Case 1's objective is sum (1 - (tau / tau_max)^2): no |.|, no ridge, no side starts."""
    assert st.abs_arguments(problems[1]) is None
    assert st.side_starts(problems[1], [(0, problems[1].initial_design)], 0.5, 4) == []


# ---- the answers ---------------------------------------------------------------------------------
def _sweep(problem, profile, seeds):
    return {s: solve(problem, profile, s) for s in seeds}


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_paper_cases_reach_the_certified_optimum(problems, profile, case):
    p = problems[case]
    for s, r in _sweep(p, profile, SEEDS).items():
        assert r.status == "optimal", (s, r.message)
        assert abs(gap_to_star(p, case, r.objective_value)) < 1e-3, (s, r.objective_value)
        assert p.violations(p.evaluate_q(r.design, r.q)).feasible[0]


def test_thin_basin_sampled_starts_reach_it_uniform_ones_miss_it(problems, profile):
    p, seeds = problems["thin-basin"], SEEDS
    sampled = _sweep(p, profile, seeds)
    uniform = _sweep(p, with_options(profile, starts_from="uniform"), seeds)
    for s in seeds:
        assert abs(gap_to_star(p, "thin-basin", sampled[s].objective_value)) < 1e-3, (s, sampled[s].extra["starts"])
        assert sampled[s].design[1] == pytest.approx(p.lower[1], abs=1e-6)  # on the Pz bound
        tau = sampled[s].tau_Nm[SHOULDERS]
        assert tau[0] > 0 > tau[1]  # on the ridge's side where the right shoulder's torque is positive
        origin = sampled[s].extra["starts"][sampled[s].extra["best_start"]]["origin"]
        assert origin.startswith(("sample point", "side of start")), origin
    missed = [s for s in seeds if gap_to_star(p, "thin-basin", uniform[s].objective_value) > 1e-3]
    assert missed, "uniform starts reached the thin basin at every seed: the test cannot fail"
    for s in missed:
        assert uniform[s].objective_value == pytest.approx(F_LOCAL_THIN, rel=1e-5)


def test_starts_record_their_origin_and_the_sample_its_cost(problems, profile):
    r = solve(problems[2], profile, 0)
    assert [s["origin"] for s in r.extra["starts"]][0] == "initial design"
    assert all(s["origin"] for s in r.extra["starts"])
    info = r.extra["start_sample"]
    assert info["starts_from"] == "sample" and info["size"] == profile.options.sample_size
    assert 0 <= info["evaluation_time_s"] < r.wall_time_s
    ru = solve(problems[2], with_options(profile, starts_from="uniform"), 0)
    assert [s["origin"] for s in ru.extra["starts"]][1:] == [f"uniform draw {i}" for i in range(4)]


# ---- the certificate and the report --------------------------------------------------------------
@pytest.fixture(scope="module")
def thin_grid(problems):
    p = problems["thin-basin"]
    r = grid.solve(p, load_profile(SOLVERS / "grid.yaml"), 0)
    return dataclasses.replace(r, certified=grid.certifies and r.status == "optimal")


def test_thin_basin_optimum_is_the_grids(problems, thin_grid):
    p = problems["thin-basin"]
    assert thin_grid.status == "optimal" and thin_grid.certified
    assert thin_grid.objective_value == pytest.approx(F_STAR["thin-basin"], abs=1e-10)
    np.testing.assert_allclose(p.design_in_file_units(thin_grid.design), [0.046445, 0.6, -15.0], atol=1e-5)


def test_comparison_says_when_ipopt_missed_the_certificate(problems, profile, thin_grid):
    p = problems["thin-basin"]
    missed = solve(p, with_options(profile, starts_from="uniform"), 0)
    c = build_comparison(p, [missed, thin_grid])
    assert c.best_certified
    assert any("stopped at a local optimum" in n and "missed the global optimum" in n for n in c.notes), c.notes
    reached = solve(p, profile, 0)
    c = build_comparison(p, [reached, thin_grid])
    assert not any("missed the global optimum" in n for n in c.notes), c.notes
