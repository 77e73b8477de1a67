"""The IPOPT backend: optima of the paper's three cases, the reformulations, failure paths.

Reference values: F_initial from Table 2's posture; F* of cases 1 and 2 certified by the grid
backend at 100^3 + polish (tests/test_backend_grid.py re-checks the agreement live at a modest
resolution); case 3's F* = 57.8 Nm exactly, by hand: the hip-yaw torques vanish under these
forces (limit 57.8), so min (tau_max - |tau|) <= 57.8, reached with both arms straight and
horizontal, the shoulder at the palm's height 0.5 m behind it.
"""

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from posture_opt.backends.ipopt import backend as ipopt, check as ipopt_check
from posture_opt.backends.base import gap
from posture_opt.backends.registry import load_profile
from posture_opt.backends.ipopt.smooth import SmoothOps
from posture_opt.cli import main
from posture_opt.errors import InputError
from posture_opt.model.objectives import EXACT, OBJECTIVES
from posture_opt.problem.build import load_problem
from posture_opt.solving.runner import run_profile

from conftest import PALM_XZ_M, PAPER_CASES, SOLVERS, case3_curve_residual

CASES = PAPER_CASES
F_INITIAL = {1: 17.7973, 2: 0.0900448, 3: 46.4863}
F_STAR = {1: 17.925145, 2: 0.05216174, 3: 57.8}  # grid-certified (1, 2), by hand (3)
PALM = PALM_XZ_M
ARM_JOINTS = list(range(12, 18))  # 0-based indices of joints 13..18
ELBOWS = [13, 16]





@pytest.fixture(scope="module")
def profile():
    return load_profile(SOLVERS / "ipopt.yaml")


@pytest.fixture(scope="module")
def results(paper_problems, profile):
    return {c: run_profile(p, profile, seed=0) for c, p in paper_problems.items()}


def with_options(profile, **update):
    return dataclasses.replace(profile, options=profile.options.model_copy(update=update))


def test_available():
    assert ipopt.available()


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_initial_objective(paper_problems, case):
    p = paper_problems[case]
    assert p.evaluate(p.initial_design)["objective"][0] == pytest.approx(F_INITIAL[case], rel=2e-6)


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_optimum_certified_and_feasible(paper_problems, results, case):
    p, r = paper_problems[case], results[case]
    assert r.status == "optimal", r.message
    assert r.raw_status == "Solve_Succeeded"
    F0 = p.evaluate(p.initial_design)["objective"][0]
    assert abs(gap(p, r.objective_value, F_STAR[case], F0)) < 1e-3
    assert r.closure_residual < 1e-8
    assert r.max_violation <= 1e-8  # the problem files' default tolerance
    assert np.all(np.abs(r.tau_Nm) <= p.torque_max_Nm + 1e-9)
    assert np.all(p.lower <= r.design) and np.all(r.design <= p.upper)
    # every start converged to the same value (or the same optimal set) on these cases (a side
    # start from outside the reach of the IK may end at IPOPT's acceptable level: feasible)
    assert all(s["raw_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level") for s in r.extra["starts"])
    ok = [s for s in r.extra["starts"] if s["status"] in ("optimal", "feasible") and s["feasible"]]
    assert len(ok) >= len(r.extra["starts"]) - 1
    assert r.extra["near_best_starts"]["count"] == len(ok)


@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_closure_cross_checked_by_forward_kinematics(paper_problems, results, case):
    """Independent of the closure Function: the FK contact frames against the targets."""
    p, r = paper_problems[case], results[case]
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
    np.testing.assert_allclose(case3_curve_residual(*r.design), 0.0, atol=1e-5)


def test_case3_starts_trace_the_set_of_optima(results):
    """Different starts land at different points of the one-parameter optimal curve."""
    starts = results[3].extra["starts"]
    ry = []
    for s in starts:
        d = s["design"]
        design = (d["Px"], d["Pz"], math.radians(d["Ry_deg"]))
        np.testing.assert_allclose(case3_curve_residual(*design), 0.0, atol=1e-5)
        assert s["objective"] == pytest.approx(57.8, abs=1e-6)
        ry.append(d["Ry_deg"])
    assert max(ry) - min(ry) > 5.0
    near = results[3].extra["near_best_starts"]
    assert near["max"]["Ry_deg"] - near["min"]["Ry_deg"] == pytest.approx(max(ry) - min(ry))


def test_reformulations(paper_problems, results):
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
def test_smooth_objective_matches_exact(paper_problems, kind):
    """At random torques, the reformulated objective (with s at its exact value) is the exact one
    within the smoothing: eps per |.| (its effect on a std is at most eps / tau_max)."""
    tau = ca.SX.sym("tau", 18)
    tau_max = ca.DM(paper_problems[1].torque_max_Nm)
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


def test_seeded_starts_are_reproducible(paper_problems, profile):
    a = ipopt.start_designs(paper_problems[1], profile.options, 7)
    b = ipopt.start_designs(paper_problems[1], profile.options, 7)
    c = ipopt.start_designs(paper_problems[1], profile.options, 8)
    assert len(a) == profile.options.n_starts
    np.testing.assert_array_equal(a[0], paper_problems[1].initial_design)
    np.testing.assert_array_equal(np.array(a), np.array(b))
    assert not np.allclose(np.array(a[1:]), np.array(c[1:]))
    for d in a:
        assert np.all(paper_problems[1].lower <= d) and np.all(d <= paper_problems[1].upper)


def test_a_failing_start_is_recorded_and_the_others_go_on(paper_problems, profile, monkeypatch):
    real = ipopt._start_q

    def breaks_at_the_first_profile_start(problem, d0, q):
        if abs(d0[2] - math.radians(-5.0)) < 1e-12:
            raise RuntimeError("a start that breaks")
        return real(problem, d0, q)

    monkeypatch.setattr(ipopt, "_start_q", breaks_at_the_first_profile_start)
    r = run_profile(paper_problems[1],
                    with_options(profile, n_starts=2, starts=[[0.05, 0.7, -5.0], [0.1, 0.7, 5.0]]), 0)
    starts = r.extra["starts"]
    assert len(starts) == 4
    bad = starts[2]
    assert bad["status"] == "failed" and bad["raw_status"].startswith("exception") and bad["objective"] is None
    assert starts[3]["x0"]["Ry_deg"] == pytest.approx(5.0)
    assert r.status == "optimal"
    assert r.objective_value == pytest.approx(F_STAR[1], abs=1e-5)
    for s in starts:
        assert {"x0", "raw_status", "status", "objective", "time_s", "iterations"} <= set(s)


def test_every_start_failing_is_a_failed_result(paper_problems, profile):
    r = run_profile(paper_problems[3],
                    with_options(profile, n_starts=2, ipopt={**profile.options.ipopt, "max_iter": 1}), 0)
    assert r.status == "failed"
    assert r.raw_status == "Maximum_Iterations_Exceeded"
    assert len(r.extra["starts"]) >= 2  # the initial design, a sampled start, side starts across near-zero torques
    assert {s["raw_status"] for s in r.extra["starts"]} == {"Maximum_Iterations_Exceeded"}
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


def _profile_with(tmp_path, line: str, name="bad-ipopt.yaml"):
    """solvers/ipopt.yaml with ``line`` added to its ipopt block (replacing the key's own line); (path, its line)."""
    key = line.split(":")[0]
    lines = [ln for ln in (SOLVERS / "ipopt.yaml").read_text().splitlines() if not ln.startswith(f"    {key}:")]
    at = lines.index("  ipopt:                         # any IPOPT option, passed through as ipopt.<key>") + 1
    lines.insert(at, f"    {line}")
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path, at + 1


HSL = ipopt_check.probe({"ipopt.linear_solver": "ma57", "ipopt.sb": "yes", "ipopt.print_level": 0,
                               "print_time": False}) is None


@pytest.mark.parametrize("line, found", [
    ("no_such_option: 1", "unknown key 'no_such_option'"),
    pytest.param("linear_solver: ma57", "'ma57': IPOPT cannot use it", marks=pytest.mark.skipif(
        HSL, reason="this IPOPT loads HSL: ma57 is a valid choice here")),
    ("linear_solver: no_such_solver", "not a valid setting of linear_solver (IPOPT allows ma27, ma57"),
    ("mu_strategy: bogus", "IPOPT allows monotone, adaptive"),
    ("tol: -1", "-1: not a valid setting of tol (IPOPT allows 0 < value <= +inf)"),
    ("tol: abc", "wrong type"),
    ("print_level: 13", "0 <= value <= 12"),
], ids=["unknown-key", "ma57-without-hsl", "unknown-linear-solver", "bad-string", "out-of-range", "wrong-type",
        "print-level"])
def test_ipopt_option_refused_at_load_names_key_and_line(tmp_path, line, found):
    """IPOPT itself checks the options when the profile is loaded (so `validate` catches them):
    an InputError naming options.ipopt.<key> at its line, not a failed solve."""
    path, lineno = _profile_with(tmp_path, line)
    key = line.split(":")[0]
    with pytest.raises(InputError) as exc:
        load_profile(path)
    assert exc.value.key == f"options.ipopt.{key}"
    assert exc.value.line == lineno and path.read_text().splitlines()[lineno - 1] == f"    {line}"
    assert found in exc.value.found, exc.value.found
    assert main(["validate", str(path)]) == 2


def test_accepted_ipopt_options_load(tmp_path):
    for line in ("max_iter: 0", "linear_solver: mumps", "hessian_approximation: limited-memory"):
        path, _ = _profile_with(tmp_path, line)
        assert load_profile(path).options.ipopt[line.split(":")[0]] is not None
    assert main(["validate", *map(str, sorted(SOLVERS.glob("*.yaml")))]) == 0


def test_ipopt_option_refused_at_solve_when_built_in_code(paper_problems, profile):
    """A profile changed after load_profile (or built in code) is checked again by solve."""
    bad = with_options(profile, ipopt={**profile.options.ipopt, "linear_solver": "no_such_solver"})
    with pytest.raises(InputError) as exc:
        run_profile(paper_problems[1], bad, 0)
    assert exc.value.key == "options.ipopt.linear_solver" and exc.value.file == str(profile.path)


def test_start_of_wrong_length_is_an_input_error_at_solve(tmp_path, paper_problems):
    text = (SOLVERS / "ipopt.yaml").read_text()
    path = tmp_path / "short-start.yaml"
    path.write_text(text.replace("  starts: []", "  starts: [[0.05, 0.7]]"))
    prof = load_profile(path)  # the problem decides the length: loads
    with pytest.raises(InputError) as exc:
        run_profile(paper_problems[1], prof, 0)
    assert exc.value.key == "options.starts[0]" and exc.value.file == str(path)
    assert exc.value.line == [ln.startswith("  starts: []") for ln in text.splitlines()].index(True) + 1
    assert "3 values" in exc.value.expected and "Ry in [-15, 15] deg" in exc.value.expected
    path.write_text(text.replace("  starts: []", "  starts: [[0.05, 0.7, 40.0]]"))  # Ry outside its bounds
    with pytest.raises(InputError, match="inside the design box"):
        run_profile(paper_problems[1], load_profile(path), 0)
    path.write_text(text.replace("  starts: []", "  starts: [[.nan, 0.7, 1.0]]"))
    with pytest.raises(InputError, match="finite number"):  # refused when the profile loads
        load_profile(path)
    path.write_text(text.replace("  starts: []", "  starts: [[0.05, 0.7, 1.0], [0.05, 0.7]]"))
    with pytest.raises(InputError) as exc:  # ragged: wrong for every problem, caught at load
        load_profile(path)
    assert exc.value.key == "options.starts" and "one length" in exc.value.expected


# ---- seeds ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("starts_from", ["sample", "uniform"])
def test_any_int_seeds_the_starts_modulo_2_32(paper_problems, profile, starts_from):
    """Seeds are taken mod 2^32 (seeds.py): a negative seed is valid, -5 and 2^32 - 5 draw the
    same starts, -5 and 5 different ones; uniform starts are numpy's default_rng(seed mod 2^32) draws."""
    opts = profile.options.model_copy(update={"starts_from": starts_from})
    a = np.array(ipopt.start_designs(paper_problems[1], opts, -5))
    np.testing.assert_array_equal(a, np.array(ipopt.start_designs(paper_problems[1], opts, 2**32 - 5)))
    assert not np.allclose(a[1:], np.array(ipopt.start_designs(paper_problems[1], opts, 5))[1:])
    if starts_from == "sample":
        return
    p1 = paper_problems[1]
    np.testing.assert_array_equal(a[1:], [p1.lower + u * (p1.upper - p1.lower)
                                          for u in np.random.default_rng(2**32 - 5).random((4, 3))])


def _small_profiles():
    from posture_opt.backends import ga, grid
    from posture_opt.backends.base import Profile

    return {"ipopt": Profile("t-ipopt", "ipopt", "", ipopt.Options(n_starts=2)),
            "ga": Profile("t-ga", "ga", "", ga.Options(population=8, generations=2, progress=False)),
            "grid": Profile("t-grid", "grid", "", grid.Options(resolution=4, top_k=1, iterations=1))}


@pytest.mark.parametrize("backend", ["ipopt", "ga", "grid"], ids=["ipopt", "ga", "grid"])
def test_every_backend_takes_a_negative_seed(paper_problems, backend):
    prof = _small_profiles()[backend]
    a, b = run_profile(paper_problems[1], prof, -5), run_profile(paper_problems[1], prof, -5)
    assert a.found and a.seed == -5, a.message
    assert a.design.tobytes() == b.design.tobytes()
    c = run_profile(paper_problems[1], prof, 2**32 - 5)  # the same seed mod 2^32: the same run
    assert c.design.tobytes() == a.design.tobytes()


# ---- statuses and messages -----------------------------------------------------------------------
def test_iteration_limit_at_a_feasible_start_is_feasible(paper_problems, profile):
    """max_iter 0 returns each start as it is: the IK-feasible ones are feasible points, reported
    as such with IPOPT's raw status, not as 'no feasible point'."""
    p = paper_problems[1]
    r = run_profile(p, with_options(profile, ipopt={**profile.options.ipopt, "max_iter": 0}), 0)
    assert r.status == "feasible" and r.raw_status == "Maximum_Iterations_Exceeded"
    assert r.message.startswith("stopped: Maximum_Iterations_Exceeded at a feasible point; best feasible start")
    assert r.max_violation <= p.tolerance
    designs = ipopt.start_designs(p, profile.options, 0)
    ev = [p.evaluate(d) for d in designs]
    ok = [k for k, e in enumerate(ev) if p.feasible(e)[0]]
    best = max(ok, key=lambda k: ev[k]["objective"][0])  # maximized: the best IK-feasible start
    assert r.extra["best_start"] == best and f"best feasible start {best} " in r.message
    np.testing.assert_allclose(r.design, designs[best], atol=1e-12)
    assert r.objective_value == pytest.approx(ev[best]["objective"][0], rel=1e-9)


def weaken_left_hip_pitch(problem_copy, limit="20"):
    """Joint 9 (l_hip_pitch) of the copied robot file gets a torque limit of ``limit`` Nm."""
    robot = problem_copy / "robots" / "humanoid18.yaml"
    lines = robot.read_text().splitlines(keepends=True)
    k = [i for i, ln in enumerate(lines) if "name: l_hip_pitch," in ln]
    assert len(k) == 1 and "torque_max_Nm: 189.8," in lines[k[0]]
    lines[k[0]] = lines[k[0]].replace("torque_max_Nm: 189.8,", f"torque_max_Nm: {limit},")
    robot.write_text("".join(lines))


def test_unmeetable_torque_limit_is_named_like_the_grid(problem_copy, profile):
    """Only l_hip_pitch's limit (cut to 20 Nm) is unmeetable: IPOPT's message names that joint and
    the least |tau| it needs at the IK-feasible starts (recomputed here), as the grid does."""
    weaken_left_hip_pitch(problem_copy)
    p = load_problem(problem_copy / "paper-case1.yaml")
    r = run_profile(p, profile, 0)
    assert r.status == "infeasible", r.message
    designs = ipopt.start_designs(p, profile.options, 0)
    ev = [p.evaluate(d) for d in designs]
    reach = [e for e in ev if p.violations(e).kinematic_ok[0]]
    need = min(abs(e["tau_Nm"][8]) for e in reach)
    assert need > 20
    assert (f"torque limits not met at any of the {len(reach)} IK-feasible starts: "
            f"joint 9 l_hip_pitch needs {need:.4g} Nm > 20 Nm") in r.message, r.message
    assert r.message.index("l_hip_pitch") < r.message.index("least violation")  # before IPOPT's end point
    assert len(r.extra["unmet_at_starts"]) == 1 and r.extra["unmet_at_starts"][0] in r.message
    rg = run_profile(p, _small_profiles()["grid"], 0)
    assert rg.status == "infeasible" and "joint 9 l_hip_pitch needs" in rg.message
    assert "IK of" not in r.message and "IK of" not in rg.message


def test_undeclared_torque_limits_are_not_constraints(problem_copy, profile):
    """Without torque_limits in the problem's constraints, a limit that would bind (l_hip_pitch cut
    to 20 Nm: infeasible above) is no constraint: IPOPT leaves its rows out, and IPOPT and the
    grid agree on the same optimum, one needing more than 20 Nm there."""
    from posture_opt.backends import grid

    weaken_left_hip_pitch(problem_copy)
    src = problem_copy / "paper-case1.yaml"
    src.write_text(src.read_text().replace("constraints: [torque_limits, ik_exists]", "constraints: [ik_exists]"))
    p = load_problem(src)
    assert p.constraints == ("ik_exists",)
    ri = run_profile(p, profile, 0)
    rg = run_profile(p, dataclasses.replace(load_profile(SOLVERS / "grid.yaml"),
                                            options=grid.Options(resolution=24, top_k=4)), 0)
    assert ri.status == "optimal" and rg.status == "optimal", (ri.message, rg.message)
    assert ri.extra["n_constraints"] == 18  # the kept closure rows only: no torque rows
    F0 = p.evaluate(p.initial_design)["objective"][0]
    best = max(ri.objective_value, rg.objective_value)
    assert 0 <= gap(p, ri.objective_value, best, F0) < 1e-3 and 0 <= gap(p, rg.objective_value, best, F0) < 1e-3
    for r in (ri, rg):
        assert r.max_violation <= p.tolerance
        assert abs(r.tau_Nm[8]) > 20  # the undeclared limit is exceeded at the optimum
