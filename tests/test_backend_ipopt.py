"""The IPOPT backend: optima of the paper's three cases, the reformulations, failure paths.

Reference values: F_initial from Table 2's posture; F* of cases 1 and 2 certified by the grid
backend at 100^3 + polish (tests/test_backend_grid.py re-checks the agreement live at a modest
resolution); case 3's F* = 57.8 Nm exactly, by hand: the hip-yaw torques vanish under these
forces (limit 57.8), so min (tau_max - |tau|) <= 57.8, reached with both arms straight and
horizontal, the shoulder at the palm's height 0.5 m behind it.
"""

import math
import shutil

import casadi as ca
import numpy as np
import pytest

from posture_opt.backends import ipopt
from posture_opt.backends.base import FEASIBILITY_TOL, gap
from posture_opt.backends.registry import load_profile
from posture_opt.backends.smooth import SmoothOps
from posture_opt.errors import InputError
from posture_opt.model.objectives import EXACT, OBJECTIVES
from posture_opt.problem import load_problem
from posture_opt.solve import run_profile

from conftest import PROBLEMS, SOLVERS

CASES = {1: "paper-case1", 2: "paper-case2", 3: "paper-case3"}
F_INITIAL = {1: 17.7973, 2: 0.0900448, 3: 46.4863}
F_STAR = {1: 17.925145, 2: 0.05216174, 3: 57.8}  # grid-certified (1, 2), by hand (3)
PALM = np.array([0.5164213562, 0.7085786438])  # palm target (x, z) [m]
ARM_JOINTS = list(range(12, 18))  # 0-based indices of joints 13..18
ELBOWS = [13, 16]


def case3_curve_residual(design):
    """Shoulder (Px + 0.1 sin Ry, Pz + 0.1 cos Ry) minus its place 0.5 m behind the palm [m]."""
    px, pz, ry = design
    return np.array([px + 0.1 * math.sin(ry) - (PALM[0] - 0.5), pz + 0.1 * math.cos(ry) - PALM[1]])


@pytest.fixture(scope="module")
def problems():
    return {c: load_problem(PROBLEMS / f"{n}.yaml") for c, n in CASES.items()}


@pytest.fixture(scope="module")
def profile():
    return load_profile(SOLVERS / "ipopt.yaml")


@pytest.fixture(scope="module")
def results(problems, profile):
    return {c: run_profile(p, profile, seed=0) for c, p in problems.items()}


def with_options(profile, **update):
    import dataclasses

    return dataclasses.replace(profile, options=profile.options.model_copy(update=update))


def test_available():
    assert ipopt.available()


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_initial_objective(problems, case):
    p = problems[case]
    assert p.evaluate(p.initial_design)["objective"][0] == pytest.approx(F_INITIAL[case], rel=2e-6)


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_optimum_certified_and_feasible(problems, results, case):
    p, r = problems[case], results[case]
    assert r.status == "optimal", r.message
    assert r.raw_status == "Solve_Succeeded"
    F0 = p.evaluate(p.initial_design)["objective"][0]
    assert abs(gap(p, r.objective_value, F_STAR[case], F0)) < 1e-3
    assert r.closure_residual < 1e-8
    assert r.max_violation <= FEASIBILITY_TOL
    assert np.all(np.abs(r.tau_Nm) <= p.torque_max_Nm + 1e-9)
    assert np.all(p.lower <= r.design) and np.all(r.design <= p.upper)
    # every start converged to the same value (or the same optimal set) on these cases
    assert all(s["raw_status"] == "Solve_Succeeded" for s in r.extra["starts"])
    assert r.extra["near_best_starts"]["count"] == len(r.extra["starts"])


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_closure_cross_checked_by_forward_kinematics(problems, results, case):
    """Independent of the closure Function: the FK contact frames against the targets."""
    p, r = problems[case], results[case]
    frames = p.f("fk")(p.pose_of(r.design), r.q)
    for T, target in zip(frames, p.contacts):
        T = np.array(T)
        assert np.max(np.abs(T[:3, 3] - target.position_m)) < 1e-8
        assert np.max(np.abs(T[:3, :3] - target.R_world)) < 1e-8
    # and the joint limits (the knee/elbow branch) hold
    for j in p.robot.joints:
        if j.limits_rad:
            assert j.limits_rad[0] <= r.q[j.index] <= j.limits_rad[1]


def test_case1_and_case2_lean_back_to_the_bound(results):
    """Under this model both lean the body back to the Ry bound (the paper's GA: about -8 deg)."""
    for case in (1, 2):
        assert math.degrees(results[case].design[2]) == pytest.approx(-15.0, abs=1e-5)
    assert results[1].design[1] == pytest.approx(0.6, abs=1e-6)  # case 1 also at the lowest Pz


def test_case3_arms_straight_and_horizontal(results):
    r = results[3]
    assert r.objective_value == pytest.approx(57.8, abs=1e-6)
    np.testing.assert_allclose(np.degrees(r.q[ELBOWS]), 0.0, atol=0.05)
    np.testing.assert_allclose(r.tau_Nm[ARM_JOINTS], 0.0, atol=1e-4)
    np.testing.assert_allclose(r.tau_Nm[[0, 6]], 0.0, atol=1e-12)  # hip yaw: identically zero
    np.testing.assert_allclose(case3_curve_residual(r.design), 0.0, atol=1e-5)


def test_case3_starts_trace_the_set_of_optima(results):
    """Different starts land at different points of the one-parameter optimal curve."""
    starts = results[3].extra["starts"]
    ry = []
    for s in starts:
        d = s["design"]
        design = (d["Px"], d["Pz"], math.radians(d["Ry_deg"]))
        np.testing.assert_allclose(case3_curve_residual(design), 0.0, atol=1e-5)
        assert s["objective"] == pytest.approx(57.8, abs=1e-6)
        ry.append(d["Ry_deg"])
    assert max(ry) - min(ry) > 5.0
    near = results[3].extra["near_best_starts"]
    assert near["max"]["Ry_deg"] - near["min"]["Ry_deg"] == pytest.approx(max(ry) - min(ry))


def test_reformulations(problems, results):
    """Case 3: every |tau| split into exact +-tau epigraph rows; case 2: smoothed; case 1: none."""
    assert results[1].extra["reformulation"] == []
    assert results[2].extra["reformulation"] == ["18 |x| smoothed as sqrt(x^2 + eps^2), eps = 1e-06"]
    assert results[3].extra["reformulation"] == ["18 epigraph rows c - |x| split exactly into c - x, c + x"]
    # 3 design + 18 q (+ s); closure keeps 18 of 24 rows (the arms' y, roll, yaw are constants)
    assert results[1].extra["n_variables"] == 21 and results[3].extra["n_variables"] == 22
    assert len(results[1].extra["closure_rows_kept"]) == 18
    assert "r_palm.y" not in results[1].extra["closure_rows_kept"]
    assert results[3].extra["n_constraints"] == 18 + 18 + 36


TORQUE_KINDS = sorted(k for k, v in OBJECTIVES.items() if getattr(v, "expr", None) is not None)


@pytest.mark.parametrize("kind", TORQUE_KINDS, ids=TORQUE_KINDS)
def test_smooth_objective_matches_exact(problems, kind):
    """At random torques, the reformulated objective (with s at its exact value) is the exact one
    within the smoothing: eps per |.| (its effect on a std is at most eps / tau_max)."""
    tau = ca.SX.sym("tau", 18)
    tau_max = ca.DM(problems[1].torque_max_Nm)
    k = OBJECTIVES[kind]
    ops = SmoothOps(1e-6, 1e-3)
    ref = ops.finish(k.expr(tau, tau_max, ops), 1.0 if k.sense == "maximize" else -1.0)
    f = ca.Function("f", [tau], [ref.variables_init, k.expr(tau, tau_max, EXACT)])
    g = ca.Function("g", [tau, ref.variables], [ref.objective, ref.rows])
    rng = np.random.default_rng(3)
    sign = 1.0 if k.sense == "maximize" else -1.0
    for _ in range(5):
        t = rng.normal(0, 30, 18)
        s0, exact = (np.array(v).ravel() for v in f(t))
        val, rows = (np.array(v).ravel() for v in g(t, s0))
        assert val[0] == pytest.approx(sign * exact[0], abs=2e-5)
        assert np.all(rows >= -1e-12)  # s at min_k v_k satisfies every epigraph row


def test_seeded_starts_are_reproducible(problems, profile):
    a = ipopt.start_designs(problems[1], profile.options, 7)
    b = ipopt.start_designs(problems[1], profile.options, 7)
    c = ipopt.start_designs(problems[1], profile.options, 8)
    assert len(a) == profile.options.n_starts
    np.testing.assert_array_equal(a[0], problems[1].initial_design)
    np.testing.assert_array_equal(np.array(a), np.array(b))
    assert not np.allclose(np.array(a[1:]), np.array(c[1:]))
    for d in a:
        assert np.all(problems[1].lower <= d) and np.all(d <= problems[1].upper)


def test_a_failing_start_is_recorded_and_the_others_go_on(problems, profile):
    r = run_profile(problems[1], with_options(profile, n_starts=2, starts=[[float("nan")] * 3, [0.1, 0.7, 5.0]]), 0)
    starts = r.extra["starts"]
    assert len(starts) == 4
    bad = starts[2]
    assert bad["status"] == "failed" and bad["raw_status"] != "Solve_Succeeded" and bad["objective"] is None
    assert all(math.isnan(v) for v in bad["x0"].values())
    assert starts[3]["x0"]["Ry_deg"] == pytest.approx(5.0)
    assert r.status == "optimal"
    assert r.objective_value == pytest.approx(F_STAR[1], abs=1e-5)
    for s in starts:
        assert {"x0", "raw_status", "status", "objective", "time_s", "iterations"} <= set(s)


def test_every_start_failing_is_a_failed_result(problems, profile):
    r = run_profile(problems[3], with_options(profile, n_starts=2, ipopt={**profile.options.ipopt, "max_iter": 1}), 0)
    assert r.status == "failed"
    assert r.raw_status == "Maximum_Iterations_Exceeded"
    assert [s["raw_status"] for s in r.extra["starts"]] == ["Maximum_Iterations_Exceeded"] * 2
    assert "no start reached a feasible point" in r.message


def _edited_case1(problem_copy, name, old, new):
    src = problem_copy / "paper-case1.yaml"
    text = src.read_text()
    assert old in text
    dst = problem_copy / name
    dst.write_text(text.replace(old, new))
    return load_problem(dst)


def test_palms_out_of_reach_is_infeasible(problem_copy, profile):
    p = _edited_case1(problem_copy, "reach.yaml", "Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}",
                      "Px: {lower: -0.60, upper: -0.50, unit: m, initial: -0.55}")
    r = run_profile(p, profile, 0)
    assert r.status == "infeasible"
    assert r.raw_status == "Infeasible_Problem_Detected"
    assert "r_palm.x" in r.message and "l_palm.x" in r.message
    assert r.max_violation > 0.1


def test_torque_limits_out_of_reach_is_infeasible(problem_copy, profile):
    src = problem_copy / "paper-case1.yaml"
    text = src.read_text().replace("[80, 0, 180]", "[8000, 0, 18000]").replace("[-80, 0, 0]", "[-8000, 0, 0]")
    (problem_copy / "force.yaml").write_text(text)
    r = run_profile(load_problem(problem_copy / "force.yaml"), profile, 0)
    assert r.status == "infeasible"
    assert r.raw_status == "Infeasible_Problem_Detected"
    assert not r.found


def test_constant_closure_row_off_is_infeasible_without_running(problem_copy, profile):
    """A palm target off the shoulder's plane: no variable moves a palm's y."""
    p = _edited_case1(problem_copy, "lateral.yaml", "r_palm: {position_m: [0.5164213562, -0.20,",
                      "r_palm: {position_m: [0.5164213562, -0.25,")
    r = run_profile(p, profile, 0)
    assert r.status == "infeasible" and r.raw_status == "not run"
    assert "r_palm.y = 0.05" in r.message


def test_unknown_profile_option_names_the_key(tmp_path):
    text = (SOLVERS / "ipopt.yaml").read_text().replace("  n_starts: 5", "  n_startz: 5")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as exc:
        load_profile(path)
    assert "n_startz" in str(exc.value) and exc.value.line is not None


def test_unknown_ipopt_option_names_the_key(tmp_path, problems):
    path = tmp_path / "bad-ipopt.yaml"
    shutil.copy(SOLVERS / "ipopt.yaml", path)
    path.write_text(path.read_text().replace("    max_iter: 500", "    max_iter: 500\n    no_such_option: 1"))
    prof = load_profile(path)
    with pytest.raises(InputError) as exc:
        run_profile(problems[1], prof, 0)
    assert exc.value.key == "options.ipopt.no_such_option"
    assert exc.value.line == path.read_text().splitlines().index("    no_such_option: 1") + 1
