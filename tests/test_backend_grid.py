"""The grid backend: the certificate for the three cases, cross-checked live against IPOPT.

The grid runs at a modest resolution here (24 per variable, 13,824 cells) to keep the tests
short; solvers/grid.yaml's 100^3 gives the same optima (the benchmark runs it). Case 3's
optimum set is known by hand: the shoulder, at (Px + 0.1 sin Ry, Pz + 0.1 cos Ry), 0.5 m
behind the palm at its height, a one-parameter curve in Ry (Px >= 0 cuts it at
sin Ry <= 0.0164 / 0.1, Ry <= 9.44 deg).
"""

import dataclasses
import math

import numpy as np
import pytest

from posture_opt.backends import grid
from posture_opt.backends.base import gap, sense_sign
from posture_opt.backends.registry import load_profile
from posture_opt.backends.unmet import UnmetTally
from posture_opt.errors import InputError
from posture_opt.problem.build import load_problem
from posture_opt.solving.runner import run_profile

from conftest import PALM_XZ_M, PAPER_CASES, SOLVERS, case3_curve_residual, fake_violations

CASES = PAPER_CASES
RES = 24
PALM = PALM_XZ_M
ARM_JOINTS = list(range(12, 18))
ELBOWS = [13, 16]


def with_options(profile, **update):
    return dataclasses.replace(profile, options=profile.options.model_copy(update=update))





@pytest.fixture(scope="module")
def profile():
    return with_options(load_profile(SOLVERS / "grid.yaml"), resolution=RES)


@pytest.fixture(scope="module")
def results(paper_problems, profile):
    return {c: run_profile(p, profile, seed=0) for c, p in paper_problems.items()}


@pytest.fixture(scope="module")
def ipopt_results(paper_problems):
    prof = load_profile(SOLVERS / "ipopt.yaml")
    return {c: run_profile(p, prof, seed=0) for c, p in paper_problems.items()}


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_grid_and_ipopt_agree(paper_problems, results, ipopt_results, case):
    p, r, ri = paper_problems[case], results[case], ipopt_results[case]
    assert r.status == "optimal" and ri.status == "optimal"
    sign = sense_sign(p)
    F0 = p.evaluate(p.initial_design)["objective"][0]
    best = max(r.objective_value, ri.objective_value, key=lambda F: sign * F)
    if case == 3:
        assert sign * best <= 57.8 + 1e-9  # the bound by hand
        best = 57.8
    assert 0 <= gap(p, r.objective_value, best, F0) < 1e-3
    assert 0 <= gap(p, ri.objective_value, best, F0) < 1e-3
    for res in (r, ri):
        assert res.closure_residual < 1e-8
        assert res.max_violation <= p.tolerance and all(v <= p.tolerance for v in res.violations.values())
        assert np.all(np.abs(res.tau_Nm) <= p.torque_max_Nm)
    if case in (1, 2):  # a unique optimum: the same design
        np.testing.assert_allclose(r.design, ri.design, atol=1e-6)


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_grid_extra_describes_the_search(paper_problems, results, case):
    p, e = paper_problems[case], results[case].extra
    assert e["resolution"] == [RES] * 3
    assert e["cells_evaluated"] == RES**3
    assert 0 < e["feasible_cells"] <= e["reachable_cells"] <= RES**3
    assert e["spacing"]["Px"] == pytest.approx(0.15 / (RES - 1))
    assert e["spacing"]["Ry_deg"] == pytest.approx(30 / (RES - 1))
    assert e["refinement"]["iterations"] > 0 and e["refinement"]["branches"] == 8
    sign = sense_sign(p)
    assert sign * results[case].objective_value >= sign * e["best_coarse"]["objective"]  # the polish only improves
    assert results[case].evaluations == RES**3 + e["refinement"]["evaluations"]
    near = e["near_optimal"]
    assert near["polished_branches"]["count"] >= 1
    assert near["tolerance"] == pytest.approx(1e-3 * abs(results[case].objective_value
                                                         - p.evaluate(p.initial_design)["objective"][0]))


def test_coarse_grid_matches_one_pose_at_a_time(paper_problems):
    """The batched chunks (two here) against the single-pose evaluate, cell by cell."""
    p = paper_problems[2]
    axes = [np.linspace(v.lower, v.upper, 4) for v in p.design]
    co = grid._coarse(p, axes, chunk=40)
    cells = grid._cells(axes, np.arange(64))
    for k in range(64):
        ev = p.evaluate(cells[k])
        assert co["F"][k] == pytest.approx(ev["objective"][0], rel=1e-12)
        assert co["feasible"][k] == p.feasible(ev)[0]
    np.testing.assert_array_equal(cells[5], [axes[0][0], axes[1][1], axes[2][1]])  # C order, last fastest


def test_case3_optimum_set_is_the_curve(results):
    """The polished branches spread along the one-parameter set of optima, F = 57.8 on it."""
    e = results[3].extra
    near = e["near_optimal"]["polished_branches"]
    assert near["count"] >= 6
    assert near["spread"]["Ry_deg"] > 15.0
    assert near["max"]["Ry_deg"] <= math.degrees(math.asin((PALM[0] - 0.5) / 0.1)) + 1e-6  # Px >= 0 ends it
    for b in e["polished"]:
        if b["objective"] >= 57.8 - e["near_optimal"]["tolerance"]:
            d = b["design"]
            np.testing.assert_allclose(case3_curve_residual(d["Px"], d["Pz"], math.radians(d["Ry_deg"])), 0.0,
                                       atol=2e-4)
            assert b["objective"] == pytest.approx(57.8, abs=1e-3)


def test_case3_arms_near_straight(results):
    r = results[3]
    np.testing.assert_allclose(np.degrees(r.q[ELBOWS]), 0.0, atol=0.5)
    np.testing.assert_allclose(r.tau_Nm[ARM_JOINTS], 0.0, atol=1e-3)
    assert r.metrics[2] == pytest.approx(57.8, abs=1e-3)  # min remaining torque


def _edited_case1(problem_copy, name, edits):
    text = (problem_copy / "paper-case1.yaml").read_text()
    for old, new in edits:
        assert old in text
        text = text.replace(old, new)
    (problem_copy / name).write_text(text)
    return load_problem(problem_copy / name)


def test_palms_out_of_reach_names_the_limbs(problem_copy, profile):
    p = _edited_case1(problem_copy, "reach.yaml", [("Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}",
                                                     "Px: {lower: -0.60, upper: -0.50, unit: m, initial: -0.55}")])
    r = run_profile(p, with_options(profile, resolution=10), 0)
    assert r.status == "infeasible" and not r.found
    for c in ("r_palm", "l_palm"):
        assert f"IK of {c}" in r.message
    assert r.extra["feasible_cells"] == 0 and r.extra["reachable_cells"] == 0
    assert r.design is not None and r.max_violation > 0  # the least violating cell, for the report


def test_torque_limits_unmeetable_names_the_joints(problem_copy, profile):
    p = _edited_case1(problem_copy, "force.yaml",
                      [("[80, 0, 180]", "[8000, 0, 18000]"), ("[-80, 0, 0]", "[-8000, 0, 0]")])
    r = run_profile(p, with_options(profile, resolution=10), 0)
    assert r.status == "infeasible"
    assert "IK of" not in r.message
    # cross-check the named joints: over the limit at every reachable cell of the same grid, each
    # with the least |tau| over those cells
    axes = [np.linspace(v.lower, v.upper, 10) for v in p.design]
    ev = p.evaluate_batch(grid._cells(axes, np.arange(1000)))
    reach = p.violations(ev).kinematic_ok
    assert f"torque limits not met at any of the {int(reach.sum())} IK-feasible cells: " in r.message
    over_everywhere = np.all(np.abs(ev["tau_Nm"][reach]) > p.torque_max_Nm, axis=0)
    named = [j for j in p.robot.joints if f"joint {j.number} {j.name} " in r.message]
    assert named and [j.index for j in named] == list(np.flatnonzero(over_everywhere))
    for j in named:
        need = np.min(np.abs(ev["tau_Nm"][reach, j.index]))
        assert f"joint {j.number} {j.name} needs {need:.4g} Nm > {j.torque_max_Nm:g} Nm" in r.message


def test_more_design_variables_than_allowed_is_refused(paper_problems, profile):
    with pytest.raises(InputError) as exc:
        grid.solve(paper_problems[1], with_options(profile, max_design_variables=2), 0)
    assert exc.value.key == "options.max_design_variables"


def test_bad_resolution_list_is_an_input_error(paper_problems, profile):
    with pytest.raises(InputError) as exc:
        grid.solve(paper_problems[1], with_options(profile, resolution=[10, 10]), 0)
    assert exc.value.key == "options.resolution"


def _grid_profile(tmp_path, resolution: str):
    text = (SOLVERS / "grid.yaml").read_text()
    lines = text.splitlines()
    k = [ln.startswith("  resolution:") for ln in lines].index(True)
    lines[k] = f"  resolution: {resolution}"
    path = tmp_path / "res.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path, k + 1


@pytest.mark.parametrize("resolution", ["1", "0", "-3", "[5, 1, 4]", "[]"], ids=["one", "zero", "negative",
                                                                           "one-in-list", "empty-list"])
def test_resolution_below_two_is_refused_at_load(tmp_path, resolution):
    path, line = _grid_profile(tmp_path, resolution)
    with pytest.raises(InputError) as exc:
        load_profile(path)
    assert exc.value.key == "options.resolution" and exc.value.line == line
    assert ">= 2" in exc.value.expected and exc.value.found == resolution


def test_resolution_of_wrong_length_is_an_input_error_at_solve(tmp_path, paper_problems):
    """The length depends on the problem: the profile loads, solve refuses it, naming file and line
    (run_profile lets it through as bad input, not a failed result)."""
    path, line = _grid_profile(tmp_path, "[5, 5]")
    prof = load_profile(path)
    with pytest.raises(InputError) as exc:
        run_profile(paper_problems[1], prof, 0)
    assert (exc.value.file, exc.value.key, exc.value.line) == (str(path), "options.resolution", line)
    assert "a list of 3" in exc.value.expected and "(Px, Pz, Ry)" in exc.value.expected


def test_resolution_per_variable(paper_problems, profile):
    r = grid.solve(paper_problems[2], with_options(profile, resolution=[6, 5, 4], iterations=2, top_k=2), 0)
    assert r.extra["resolution"] == [6, 5, 4] and r.extra["cells_evaluated"] == 120


def test_unknown_profile_option_names_the_key(tmp_path):
    path = tmp_path / "bad-grid.yaml"
    text = (SOLVERS / "grid.yaml").read_text()
    assert "\n  resolution:" in text
    path.write_text(text.replace("\n  resolution:", "\n  resolutoin:"))
    with pytest.raises(InputError) as exc:
        load_profile(path)
    assert "resolutoin" in str(exc.value) and exc.value.line is not None


def _fake_batch(p, tau_rows, ik_violation):
    """An evaluate_batch-shaped dict: every limb reached unless ik_violation > 0, the given torques."""
    tau = np.array(tau_rows, float)
    n, nc = tau.shape[0], len(p.robot.contacts)
    ikv = np.array(ik_violation, float)
    excess = np.nanmax(np.maximum(0, np.abs(tau) / p.torque_max_Nm - 1), axis=1)
    load = np.where(np.isnan(tau).any(axis=1), 1.0, excess)
    return {"reach_margin": np.where(ikv[:, None] > 0, -0.1, 0.2) * np.ones((n, nc)),
            "lateral_error_m": np.zeros((n, nc)), "limit_excess_rad": np.zeros((n, nc)), "tau_Nm": tau,
            **fake_violations(p, ikv, load)}


def test_unmet_tally_names_joints_over_at_every_reachable_design(paper_problems):
    """unmet.py (shared by grid, IPOPT, GA): per-joint least |tau| over the IK-feasible designs
    only; rows of NaN torques count as not within the limits but name no joint."""
    p = paper_problems[1]
    tmax = p.torque_max_Nm
    ok = 0.5 * tmax
    over3 = ok.copy()
    over3[2] = 1.5 * tmax[2]
    over3b = ok.copy()
    over3b[2] = 1.2 * tmax[2]  # joint 3 over at both reachable rows: named, with the smaller |tau|
    nan = np.full_like(ok, np.nan)
    t = UnmetTally(p)
    t.add(_fake_batch(p, [over3, over3b, ok * 0.1, nan], [0, 0, 1.0, 0]))  # row 2: IK fails (its torques ignored)
    assert (t.n, t.reachable, t.with_torques, t.all_torque_ok) == (4, 3, 2, 0)
    (part,) = t.parts("cells")
    j = p.robot.joints[2]
    assert part == (f"torque limits not met at any of the 3 IK-feasible cells: joint {j.number} {j.name} needs "
                    f"{1.2 * tmax[2]:.4g} Nm > {j.torque_max_Nm:g} Nm (the least |tau| among them)")
    t.add(_fake_batch(p, [ok], [0]))  # one design within every limit: nothing unmet
    assert t.parts("cells") == []


def _polish_reference():
    """The polish before it was batched and memoized (benchmarks/bench_speed.py keeps it verbatim)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_speed", SOLVERS.parent / "benchmarks/bench_speed.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench._polish_reference


@pytest.mark.parametrize("problem_name, solver", [("paper-case1", "grid"), ("paper-case2", "grid"),
                                                  ("paper-case3", "grid"), ("push-max", "grid-coarse")],
                         ids=["case1", "case2", "case3", "push-max"])
def test_polish_is_bit_identical_to_the_unbatched_one(problem_name, solver):
    """The memoized, batched polish against the reference (one call per iteration and bisection
    step, every revisit evaluated again): the same centers, values, steps and iterations, bit for
    bit, from the same coarse grid of the committed profile, for 1, 2 and 5 bisection steps per call."""
    p = load_problem(SOLVERS.parent / "problems" / f"{problem_name}.yaml")
    prof = load_profile(SOLVERS / f"{solver}.yaml")
    o, sign = prof.options, sense_sign(p)
    res = grid._resolution(p, prof)
    axes = [np.linspace(v.lower, v.upper, k) for v, k in zip(p.design, res)]
    co = grid._coarse(p, axes, o.chunk_size)
    g = np.where(co["feasible"], sign * co["F"], -np.inf)
    idx = grid._pick_centers(g, tuple(res), o.top_k, o.separation)
    args = (p, grid._cells(axes, idx), g[idx], (p.upper - p.lower) / (res - 1))
    old = _polish_reference()(*args, o, sign)
    for k in (1, 2, 5):  # bisection steps per call: speculative batches, the same answer
        new = grid._polish(*args, o.model_copy(update={"bisection_batch": k}), sign)
        for a, b in zip(new[:3], old[:3]):
            assert a.tobytes() == b.tobytes()
        assert new[3] == old[3] > 0
        if k == 1:
            assert 0 < new[4] < old[4]  # sequential bisection: distinct points only


def test_memo_looks_up_what_it_evaluated(paper_problems):
    p = paper_problems[1]
    memo = grid._Memo(p, chunk=7)
    D = p.lower + np.random.default_rng(0).random((10, 3)) * (p.upper - p.lower)
    F, ok = memo(np.concatenate([D, D[:4]])[None])  # (1, 14, 3): four repeats within the call
    assert F.shape == (1, 14) and memo.evaluations == 10
    ref = grid._evaluate(p, D, 100)
    np.testing.assert_array_equal(F[0, :10], ref["F"])
    np.testing.assert_array_equal(ok[0, 10:], ref["feasible"][:4])
    F2, _ = memo(D[::-1])
    assert memo.evaluations == 10 and F2.tobytes() == ref["F"][::-1].tobytes()
