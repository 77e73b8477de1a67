"""Statics with cvxpy: equilibrium, cones and CoP checked in numpy from the problem's own ``fk``,
the largest push against a bisection, the one torque mapping, the paper's initial posture, bad
input, and the ``statics`` command."""

import argparse
import json

import numpy as np
import pytest

from posture_opt.commands import statics as statics_cmd
from posture_opt.errors import InputError
from posture_opt.problem.build import load_problem
from posture_opt.statics import (Statics, check_wrenches, fixed_force_imbalance, largest_push, posture_at_design,
                                 push_bisection, resolve_weight, statics_spec, torques_of)
from posture_opt.statics.settings import resolve_statics

from conftest import PROBLEMS

WEIGHT = 360.0
TOL = 1e-6  # equilibrium residuals [N, Nm]
TOL_BOUND = 1e-7 * WEIGHT  # cone and CoP bounds [N, Nm]: interior-point solutions sit ~1e-8 relative inside
CONES = ["pyramid", "soc"]


@pytest.fixture(scope="module")
def problem():
    return load_problem(PROBLEMS / "paper-initial.yaml")


@pytest.fixture(scope="module")
def solvers(problem):
    return {cone: Statics(statics_spec(problem, cone), problem.robot.n_joints) for cone in CONES}


@pytest.fixture(scope="module")
def postures(problem):
    """Random reachable postures within the bounds (fixed seed), and the initial one."""
    rng = np.random.default_rng(6)
    out = [posture_at_design(problem, problem.initial_design)]
    while len(out) < 6:
        d = posture_at_design(problem, problem.lower + (problem.upper - problem.lower) * rng.random(problem.n_design))
        if d.ik_ok:
            out.append(d)
    return out


def independent_violations(problem, spec, data, W, weight, push):
    """Worst violation of every constraint family, from problem.f('fk') and the robot file directly."""
    T = [np.array(t) for t in problem.f("fk")(data.pose, data.q)]
    p_cog = data.pose[:3]
    force = W[:3].sum(axis=1) + np.array([0.0, 0.0, -weight])
    moment = sum(W[3:, k] + np.cross(T[k][:3, 3] - p_cog, W[:3, k]) for k in range(W.shape[1]))
    viol = {"force": np.abs(force).max(), "moment": np.abs(moment).max()}
    pushed = sum(-W[0, k] for k, c in enumerate(problem.robot.contacts) if c.kind == "palm")  # d = +x
    viol["push"] = abs(pushed - push)
    fric, cop, uni, point = [], [], [], []
    for k, (rc, c) in enumerate(zip(problem.robot.contacts, spec.contacts)):
        R = T[k][:3, :3]
        f, m = R.T @ W[:3, k], R.T @ W[3:, k]
        uni.append(-f[2])
        ft = [abs(f[0]) - c.mu / np.sqrt(2) * f[2], abs(f[1]) - c.mu / np.sqrt(2) * f[2]] if spec.cone == "pyramid" \
            else [np.hypot(f[0], f[1]) - c.mu * f[2]]
        fric.append(max(ft))
        if rc.support_length_m is not None:
            cop.append(max(abs(m[0]) - rc.support_width_m / 2 * f[2], abs(m[1]) - rc.support_length_m / 2 * f[2]))
        else:
            point.append(np.abs(W[3:, k]).max())
    viol.update(unilateral=max(uni), friction=max(fric), cop=max(cop), point_moment=max(point))
    tau = np.array(problem.f("torque_map")(data.pose, data.q, W)).ravel()
    viol["torque"] = (np.abs(tau) / problem.torque_max_Nm).max() - 1.0
    return viol, tau


@pytest.mark.parametrize("objective", ["max_ratio", "sum_squares"])
@pytest.mark.parametrize("cone", CONES)
def test_distribution_satisfies_every_constraint(problem, solvers, postures, cone, objective):
    st = solvers[cone]
    for data in postures:
        top = largest_push(st, data, WEIGHT)
        assert top.status == "optimal", top.raw_status
        push = 0.6 * top.value
        r = st.distribute(data, WEIGHT, push, objective)
        assert r.status == "optimal", r.raw_status
        viol, tau = independent_violations(problem, st.spec, data, r.W_world, WEIGHT, push)
        for family, v in viol.items():
            assert v <= (TOL if family in ("force", "moment", "push") else TOL_BOUND), (family, v, data.pose)
        np.testing.assert_allclose(r.tau_Nm, tau, atol=1e-9)
        ratio = np.abs(tau) / problem.torque_max_Nm
        expected = ratio.max() if objective == "max_ratio" else (ratio ** 2).sum()
        assert r.value == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("cone", CONES)
def test_largest_push_agrees_with_bisection(problem, solvers, postures, cone):
    st = solvers[cone]
    for data in postures[:4]:
        top = largest_push(st, data, WEIGHT)
        assert top.status == "optimal"
        viol, _ = independent_violations(problem, st.spec, data, top.W_world, WEIGHT, top.value)
        assert max(viol["force"], viol["moment"]) <= TOL and max(viol.values()) <= TOL_BOUND, viol
        # independent bisection on the distribution program's feasibility
        lo, hi = 0.0, 2.0 * top.value + 10.0
        assert st.distribute(data, WEIGHT, lo, "feasibility").status == "optimal"
        assert st.distribute(data, WEIGHT, hi, "feasibility").status == "infeasible"
        while hi - lo > 1e-6 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if st.distribute(data, WEIGHT, mid, "feasibility").status == "optimal" else (lo, mid)
        assert top.value == pytest.approx(0.5 * (lo + hi), rel=1e-4)
    assert push_bisection(st, postures[0], WEIGHT, 0.0, 400.0) == pytest.approx(
        largest_push(st, postures[0], WEIGHT).value, rel=1e-4)


def test_pyramid_is_inside_the_cone(solvers, postures):
    for data in postures:
        inscribed, cone = largest_push(solvers["pyramid"], data, WEIGHT), largest_push(solvers["soc"], data, WEIGHT)
        assert inscribed.value <= cone.value + 1e-6


def test_one_torque_mapping(problem, solvers, postures):
    """The paper's fixed wrenches: the same torques through the statics code (torques_of and the
    cvxpy program's own J^T blocks) as through problem.f('torques')."""
    W = problem.wrenches
    for data in postures:
        tau_fixed = np.array(problem.f("torques")(data.pose, data.q)).ravel()
        np.testing.assert_allclose(torques_of(data, W), tau_fixed, atol=1e-10)
        for st in solvers.values():
            prog = st.program("max_ratio")
            prog.set_posture(data, WEIGHT, 0.0)
            prog.x.value = np.concatenate([
                np.concatenate([data.R_world_c[k].T @ W[:3, k], data.R_world_c[k].T @ W[3:, k]])[:sl.stop - sl.start]
                for k, sl in enumerate(prog.slices)])
            np.testing.assert_allclose(prog.ratio.value * problem.torque_max_Nm, tau_fixed, atol=1e-10)
            assert prog.push_expr.value == pytest.approx(160.0)
    tau0 = torques_of(postures[0], W)  # the initial posture: Table 2's torques of joints 3, 9, 13
    np.testing.assert_allclose(tau0[[2, 8, 12]], [30.5, -57.5, -11.3137085], atol=1e-6)


def test_initial_posture_imbalance_and_verdict(problem, solvers, postures):
    data = postures[0]
    imb = fixed_force_imbalance(problem, data, WEIGHT)
    # by hand from the file's contact points: r x f about the COG (0.075, 0, 0.75)
    cog = np.array([0.075, 0.0, 0.75])
    hand = sum(np.cross(np.array(t.position_m) - cog, t.force_N) for t in problem.contacts)
    np.testing.assert_allclose(imb["net_moment_Nm"], hand, atol=1e-9)
    np.testing.assert_allclose(imb["net_force_N"], 0.0, atol=1e-9)
    assert imb["tipping_backward_Nm"] == pytest.approx(113.3726, abs=1e-4)
    for cone, st in solvers.items():
        r = st.distribute(data, WEIGHT, 160.0, "max_ratio")
        assert r.status == "infeasible" and r.value is None and r.W_world is None and r.tau_Nm is None
        assert r.relaxations["torque_limits"] == "infeasible"
        assert set(r.binding) == {"friction", "cop", "balance"}
        statics_only = st.distribute(data, WEIGHT, 160.0, "feasibility", drop=("torque_limits",))
        assert statics_only.status == "infeasible"
    # the largest push: < 160 N with either cone; SOC below the hand bound of "all weight on the
    # right heel, palm friction fully downward": P = 63 / (0.708579 - 0.5 * 0.516421 - 0.05)
    assert largest_push(solvers["pyramid"], data, WEIGHT).value == pytest.approx(128.4035, abs=1e-3)
    soc = largest_push(solvers["soc"], data, WEIGHT).value
    assert soc == pytest.approx(157.0511, abs=1e-3) and soc <= 63 / (0.708579 - 0.5 * 0.516421 - 0.05)


@pytest.mark.parametrize("cone", CONES)
def test_frictionless_palms_match_hand_statics(problem, postures, cone):
    """Palms without friction push along -x only. Balance by hand: right foot's CoP at its heel
    and inner edge (x=-0.1, y=-0.03), left's at its heel and outer edge (0.05, 0.13): roll
    balance gives N_r = 0.13/0.16 * 360; pitch about the origin 27 + 0.1 N_r - 0.05 N_l = 0.708579 P."""
    st = Statics(statics_spec(problem, cone, mu={"palm": 0.0}), problem.robot.n_joints)
    n_r = 0.13 / 0.16 * WEIGHT
    hand = (27.0 + 0.1 * n_r - 0.05 * (WEIGHT - n_r)) / 0.7085786438
    assert largest_push(st, postures[0], WEIGHT).value == pytest.approx(hand, rel=1e-6)


def test_program_built_once_and_dpp(problem, solvers, postures):
    st = solvers["pyramid"]
    prog = st.program("max_push")
    assert st.program("max_push") is prog and prog.problem.is_dpp()
    a = largest_push(st, postures[1], WEIGHT).value
    b = largest_push(st, postures[2], WEIGHT).value
    assert st.program("max_push") is prog and a != pytest.approx(b)


def test_non_optimal_status_carries_no_number(problem, postures):
    st = Statics(statics_spec(problem), problem.robot.n_joints, solvers=("CLARABEL",),
                 solver_opts={"CLARABEL": {"max_iter": 1}})
    r = largest_push(st, postures[0], WEIGHT, diagnose=False)
    assert r.status == "failed" and r.raw_status != "optimal"
    assert r.value is None and r.push_N is None and r.W_world is None and r.tau_Nm is None


# ---- bad input -------------------------------------------------------------------------------

def test_bad_spec_values(problem):
    with pytest.raises(InputError, match="friction"):
        statics_spec(problem, mu={"sole": -0.1})
    with pytest.raises(InputError, match="support rectangle"):
        statics_spec(problem, support={"sole": (0.2, 0.0)})
    with pytest.raises(InputError, match="support rectangle"):
        statics_spec(problem, support={"l_sole": (-0.2, 0.1)})
    with pytest.raises(InputError, match="non-zero length"):
        statics_spec(problem, push_direction=(0, 0, 0))
    with pytest.raises(InputError, match="weight"):
        resolve_weight(problem, None)
    with pytest.raises(InputError, match="positive weight"):
        resolve_weight(problem, -1.0)


def edit(path, old, new):
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))


def test_bad_files(problem_copy):
    path = problem_copy / "paper-initial.yaml"
    edit(path, "force_N: [80, 0, 180], friction_coefficient: 0.6}",
         "force_N: [80, 0, 180], friction_coefficient: -0.5}")
    with pytest.raises(InputError, match="friction"):
        load_problem(path)
    robot = problem_copy / "robots" / "humanoid18.yaml"
    edit(robot, "{length_m: 0.20, width_m: 0.10}", "{length_m: 0.20, width_m: 0.0}")
    edit(path, ", friction_coefficient: -0.5}", ", friction_coefficient: 0.6}")
    with pytest.raises(InputError, match="width_m"):
        load_problem(path)


def run_statics(*argv):
    parser = argparse.ArgumentParser()
    statics_cmd.register(parser.add_subparsers())
    args = parser.parse_args(["statics", *map(str, argv)])
    return args.func(args)


@pytest.mark.parametrize("argv, match", [
    (["--mu-palm", "-0.2"], "friction"),
    (["--foot", "0.2,0"], "support rectangle"),
    (["--foot", "0.2"], "--foot"),
    (["--direction", "0,0,0"], "non-zero length"),
    (["--weight", "0"], "positive weight"),
    (["--push", "-5"], "push"),
], ids=["negative-mu", "zero-foot", "foot-one-number", "zero-direction", "zero-weight", "negative-push"])
def test_command_bad_arguments(argv, match):
    with pytest.raises(InputError, match=match):
        run_statics(PROBLEMS / "paper-initial.yaml", *argv)


def test_command_missing_weight(problem_copy):
    path = problem_copy / "paper-initial.yaml"
    for side in ("r_sole", "l_sole"):
        text = path.read_text()
        start = text.index(f"  {side}:")
        line = text[start:text.index("\n", start)]
        path.write_text(text.replace(line, line.replace("force_N: [80, 0, 180]", "force_N: [80, 0, 0]")))
    with pytest.raises(InputError, match="weight"):
        run_statics(path)


def test_command_json_at_initial_pose(capsys):
    assert run_statics(PROBLEMS / "paper-initial.yaml", "--json") == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["weight_N"] == 360.0 and doc["push_N"] == pytest.approx(160.0)
    assert doc["fixed_forces"]["tipping_backward_Nm"] == pytest.approx(113.3726, abs=1e-4)
    assert doc["balance_without_torque_limits"]["status"] == "infeasible"
    assert doc["distribution"]["status"] == "infeasible" and doc["distribution"]["value"] is None
    assert doc["largest_push"]["value"] == pytest.approx(128.4035, abs=1e-3)
    assert doc["largest_push_with_relaxed"]["torque_limits"]["push_N"] == pytest.approx(128.4035, abs=1e-3)


def test_command_feasible_push_text(capsys):
    assert run_statics(PROBLEMS / "paper-initial.yaml", "--push", "100", "--cone", "soc",
                       "--pose", "Px=0.1,Pz=0.7,Ry=-5") == 0
    out = capsys.readouterr().out
    assert "distributed wrenches (max_ratio) under 100 N: optimal" in out
    assert "largest torque ratio" in out and "fixed-force [Nm]" in out


def test_command_unreachable_pose(capsys):
    assert run_statics(PROBLEMS / "paper-initial.yaml", "--pose", "Px=0.15,Pz=0.8,Ry=15") == 2
    assert "not reachable" in capsys.readouterr().err


# ---- where the command's settings come from: flags, then the statics block, then fallbacks ----

def test_command_defaults_from_the_statics_block(capsys):
    """push-max declares weight, direction, cone and torsion but no push force: the command takes
    them from the file and analyses the largest push at the pose (just inside it), not 0 N."""
    assert run_statics(PROBLEMS / "push-max.yaml", "--json") == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["weight_N"] == WEIGHT and doc["settings_source"] == {
        "weight": "problem file", "push": "none declared", "direction": "problem file", "cone": "problem file",
        "torsion": "problem file"}
    top = doc["largest_push"]["value"]
    assert top == pytest.approx(128.4035, abs=1e-3)
    assert doc["push_N"] == pytest.approx(top * (1 - statics_cmd.DEFAULT_PUSH_MARGIN), rel=1e-12)
    assert doc["push_N"] > 100
    assert "largest push" in doc["push_source"]
    dist = doc["distribution"]
    assert dist["status"] == "optimal" and dist["push_N"] == pytest.approx(doc["push_N"], rel=1e-7)
    assert dist["check"]["moment_balance_Nm"] < TOL
    assert doc["fixed_forces"] is None and all(j["fixed_force_torque_Nm"] is None for j in dist["joints"])


def statics_block(problem_copy, block):
    path = problem_copy / "paper-initial.yaml"
    edit(path, "constraints: [torque_limits, ik_exists]", f"statics: {block}\nconstraints: [torque_limits, ik_exists]")
    return path


BLOCK = "{weight_N: 340, push: {direction: [0.8, 0.6, 0], force_N: 70}, friction_cone: soc, torsion: false}"


def test_command_statics_block_of_a_fixed_force_problem(capsys, problem_copy):
    """Every setting from the block; the analysis really uses them: its largest push is the one
    of a Statics built by hand with the block's cone, direction, torsion and weight."""
    path = statics_block(problem_copy, BLOCK)
    assert run_statics(path, "--json") == 0
    doc = json.loads(capsys.readouterr().out)
    assert (doc["weight_N"], doc["push_N"], doc["cone"], doc["torsion_bounded"]) == (340.0, 70.0, "soc", False)
    np.testing.assert_allclose(doc["push_direction"], [0.8, 0.6, 0.0], atol=1e-15)
    assert set(doc["settings_source"].values()) == {"problem file"}
    p = load_problem(path)
    st = Statics(statics_spec(p, "soc", (0.8, 0.6, 0.0), torsion=False), p.robot.n_joints)
    data = posture_at_design(p, p.initial_design)
    expected = largest_push(st, data, 340.0)
    assert expected.ok and doc["largest_push"]["value"] == pytest.approx(expected.value, rel=1e-9)
    assert expected.value != pytest.approx(largest_push(Statics(statics_spec(p), 18), data, 340.0).value, rel=1e-3)
    assert doc["distribution"]["status"] == st.distribute(data, 340.0, 70.0, "max_ratio").status == "optimal"


def test_command_flags_override_the_statics_block(capsys, problem_copy):
    path = statics_block(problem_copy, BLOCK)
    assert run_statics(path, "--json", "--weight", "360", "--push", "50", "--direction", "1,0,0", "--cone", "pyramid",
                       "--torsion") == 0
    doc = json.loads(capsys.readouterr().out)
    assert (doc["weight_N"], doc["push_N"], doc["cone"], doc["torsion_bounded"]) == (360.0, 50.0, "pyramid", True)
    assert doc["push_direction"] == [1.0, 0.0, 0.0] and set(doc["settings_source"].values()) == {"command line"}
    p = load_problem(path)
    ref = largest_push(Statics(statics_spec(p), 18), posture_at_design(p, p.initial_design), 360.0)
    assert doc["largest_push"]["value"] == pytest.approx(ref.value, rel=1e-9)
    assert run_statics(path, "--json", "--no-torsion", "--cone", "soc") == 0  # --no-torsion over a block's true
    assert json.loads(capsys.readouterr().out)["torsion_bounded"] is False


@pytest.mark.parametrize("block, weight, push, sources", [
    (None, 360.0, 160.0, ("carried by the fixed contact forces", "the fixed palm forces", "default")),
    # a block's unwritten keys take the schema's defaults (pyramid): still the block's values
    ("{push: {force_N: 90}}", 360.0, 90.0, ("carried by the fixed contact forces", "problem file", "problem file")),
    ("{weight_N: 300, friction_cone: soc}", 300.0, 160.0, ("problem file", "the fixed palm forces", "problem file")),
], ids=["no-block", "push-only", "weight-and-cone"])
def test_resolve_statics_fallbacks(problem_copy, block, weight, push, sources):
    """Fixed-force problems: what the block leaves out falls back to the fixed forces' load and push."""
    path = problem_copy / "paper-initial.yaml" if block is None else statics_block(problem_copy, block)
    cfg = resolve_statics(load_problem(path))
    assert (cfg.weight_N, cfg.push_N) == (weight, pytest.approx(push))
    assert (cfg.weight_source, cfg.push_source, cfg.sources["cone"]) == sources
    assert cfg.push_direction == (1.0, 0.0, 0.0) and cfg.torsion is True


def test_resolve_statics_equilibrium_problem():
    p = load_problem(PROBLEMS / "push-max.yaml")
    cfg = resolve_statics(p)
    assert cfg.push_N is None and cfg.push_source == "none declared" and cfg.weight_N == WEIGHT
    assert resolve_statics(p, push_N=12.0, cone="soc").push_N == 12.0
    with pytest.raises(InputError, match="non-zero length"):
        resolve_statics(p, push_direction=(0.0, 0.0, 0.0))


# ---- the fast path: Clarabel on the CasADi rows' data (lp.py), against Problem.solve ---------
# (its data against numpy rows, and the largest push at 300+ postures: tests/test_statics_lp.py)

@pytest.fixture(scope="module")
def references(problem):
    return {cone: Statics(statics_spec(problem, cone), problem.robot.n_joints, direct=False) for cone in CONES}


def same_result(spec, fast, ref, data, scale, push=None, drop=()):
    """Same status and value; the fast path's wrenches within every kept family of the program
    (check_wrenches) and its torques theirs. Wrenches are not compared with cvxpy's: the two
    paths state the program in different rows, and where its optimal wrenches are not unique
    (a distribution, a feasibility problem) the interior-point solvers end at different ones."""
    assert fast.status == ref.status and fast.path == "direct" and ref.path == "cvxpy", (fast, ref)
    if ref.ok:
        assert fast.value == pytest.approx(ref.value, rel=1e-6, abs=1e-9)
        v = check_wrenches(spec, data, fast.W_world, WEIGHT, push)
        assert v["force_balance_N"] < TOL and v.get("push_N", 0.0) < TOL and v["unilateral_N"] < TOL_BOUND
        assert "balance" in drop or v["moment_balance_Nm"] < TOL
        assert "friction" in drop or v["friction_N"] < TOL_BOUND
        assert "cop" in drop or v["cop_Nm"] < TOL_BOUND
        assert "torque_limits" in drop or v["torque_ratio_excess"] < 1e-7
        np.testing.assert_allclose(fast.tau_Nm, torques_of(data, fast.W_world), rtol=1e-12, atol=1e-9 * scale)
    else:
        assert fast.value is None and fast.W_world is None and fast.tau_Nm is None


@pytest.mark.parametrize("objective, push_share, drop", [
    ("max_push", None, ()), ("max_ratio", 0.6, ()), ("feasibility", 0.6, ()), ("feasibility", 1.5, ()),
    ("max_push", None, ("torque_limits",)), ("max_ratio", 1.2, ("cop",)),
], ids=["max_push", "max_ratio", "feasible", "infeasible", "max_push-no-limits", "max_ratio-no-cop"])
@pytest.mark.parametrize("cone", CONES)
def test_direct_path_equals_cvxpy(solvers, references, postures, cone, objective, push_share, drop):
    for data in postures:
        push = None if push_share is None else push_share * largest_push(references[cone], data, WEIGHT).value
        fast = solvers[cone].solve(data, WEIGHT, push, objective, drop)
        same_result(solvers[cone].spec, fast, references[cone].solve(data, WEIGHT, push, objective, drop), data, WEIGHT,
                    push, drop)
    if push_share == 1.5:
        assert fast.status == "infeasible"


def test_solve_batch_equals_solve(solvers, references, postures):
    for cone in CONES:
        batch = solvers[cone].solve_batch(postures, WEIGHT, None, "max_push")
        for data, fast in zip(postures, batch):
            same_result(solvers[cone].spec, fast, references[cone].solve(data, WEIGHT, None, "max_push"), data, WEIGHT)


def test_direct_non_optimal_is_never_a_number(problem, postures):
    """An iteration limit: the fast solver returns its status and no x; Statics then asks the
    reference path (same limit: user_limit too) and reports "failed" without numbers."""
    st = Statics(statics_spec(problem), problem.robot.n_joints, solvers=("CLARABEL",),
                 solver_opts={"CLARABEL": {"max_iter": 1}})
    raw, x, _ = next(st.fast_lp("max_push").solve_many(postures[:1], WEIGHT, None))
    assert raw == "user_limit" and x is None
    for r in st.solve_batch(postures[:3], WEIGHT, None, "max_push"):
        assert r.status == "failed" and r.raw_status == "user_limit" and r.path == "cvxpy"
        assert r.value is None and r.push_N is None and r.W_world is None and r.tau_Nm is None
    ok = Statics(statics_spec(problem), problem.robot.n_joints)
    fail = ok.solve(postures[0], WEIGHT, 1e4, "feasibility")  # far beyond the largest push
    assert (fail.status, fail.path, fail.value, fail.W_world) == ("infeasible", "direct", None, None)


def test_quadratic_objective_goes_through_cvxpy(solvers, references, postures):
    st = solvers["pyramid"]
    r = st.solve(postures[1], WEIGHT, 50.0, "sum_squares")
    assert r.path == "cvxpy" and not st.fast_lp("sum_squares").supported
    # both through Problem.solve; cvxpy's warm-started Clarabel keeps its first problem's scaling
    assert r.value == pytest.approx(references["pyramid"].solve(postures[1], WEIGHT, 50.0, "sum_squares").value,
                                    rel=1e-6)


def test_posture_batch_is_posture_data(problem, postures):
    from posture_opt.statics.contacts import PostureBatch, posture_data

    batch = PostureBatch(problem)([d.pose for d in postures], [d.q for d in postures])
    for d, b in zip(postures, batch):
        r = posture_data(problem, d.pose, d.q)
        for name in ("pose", "q", "p_cog_m", "R_world_c", "p_world_c", "J_c"):
            np.testing.assert_array_equal(getattr(b, name), getattr(r, name))


def test_no_friction_default_in_code(problem_copy):
    """The statics need the file's friction coefficients: none is invented in code."""
    path = problem_copy / "paper-initial.yaml"
    edit(path, "force_N: [-80, 0, 0],  friction_coefficient: 0.5}", "force_N: [-80, 0, 0]}")
    problem = load_problem(path)
    with pytest.raises(InputError) as exc:
        statics_spec(problem)
    assert "contacts.r_palm.friction_coefficient" in str(exc.value) and "paper-initial.yaml" in str(exc.value)
    spec = statics_spec(problem, mu={"palm": 0.4})  # or given on the command line
    assert spec is not None
