"""Push-max (issue 6, phase 2): the forces/statics schema and its errors, the max_push_force
objective through evaluate / evaluate_batch / evaluate_q against the statics module, the CasADi
statics rows against the cvxpy solution and check_wrenches, statics_summary at the paper's
initial posture, and GA / IPOPT / grid agreeing on push-max (small profiles)."""

import json

import numpy as np
import pytest

from posture_opt.backends import ga, grid
from posture_opt.backends.ipopt import backend as ipopt, nlp
from posture_opt.backends.base import Profile, gap
from posture_opt.cli import main
from posture_opt.problem.build import load_problem
from posture_opt.statics import (Statics, check_wrenches, fixed_force_imbalance, largest_push, posture_at_design,
                                 statics_spec, statics_summary)
from posture_opt.statics.rows import local_slices, rows_function

from conftest import PROBLEMS

WEIGHT = 360.0
PUSH_INITIAL_N = 128.40351  # largest push at the paper's initial posture, pyramid cones (phase 1)


@pytest.fixture(scope="module")
def push_problem():
    return load_problem(PROBLEMS / "push-max.yaml")


@pytest.fixture(scope="module")
def initial_fixed():
    return load_problem(PROBLEMS / "paper-initial.yaml")


def edit(path, old, new):
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))


ERRORS = [
    # id, file (relative to problems/), old, new, problem loaded, message fragments
    ("weight-missing", "push-max.yaml", "  weight_N: 360\n", "", "push-max.yaml",
     ["push-max.yaml:", "statics.weight_N", "required by forces: equilibrium", "nothing"]),
    ("statics-block-missing", "push-max.yaml", "statics:\n  weight_N: 360\n  push: {direction: [1, 0, 0]}\n"
     "  friction_cone: pyramid\n  torsion: true\n", "", "push-max.yaml", ["statics.weight_N", "nothing"]),
    ("zero-push-direction", "push-max.yaml", "direction: [1, 0, 0]", "direction: [0, 0, 0]", "push-max.yaml",
     ["push-max.yaml:", "statics.push.direction", "non-zero length"]),
    ("negative-weight", "push-max.yaml", "weight_N: 360", "weight_N: -360", "push-max.yaml",
     ["statics.weight_N", "(0, 1e6] N", "-360"]),
    ("unknown-cone", "push-max.yaml", "friction_cone: pyramid", "friction_cone: cube", "push-max.yaml",
     ["statics.friction_cone", "pyramid", "'cube'"]),
    ("negative-friction", "push-max.yaml", "euler_xyz_deg: [0, 0, 0],   friction_coefficient: 0.6",
     "euler_xyz_deg: [0, 0, 0],   friction_coefficient: -0.6", "push-max.yaml",
     ["push-max.yaml:", "contacts.r_sole.friction_coefficient", "[0, 10]", "-0.6"]),
    ("zero-foot-length", "robots/humanoid18.yaml", "support_rectangle: {length_m: 0.20,",
     "support_rectangle: {length_m: 0.0,", "push-max.yaml",
     ["humanoid18.yaml:", "support_rectangle.length_m", "(0, 100] m", "found 0"]),
    ("negative-foot-width", "robots/humanoid18.yaml", "width_m: 0.10}}", "width_m: -0.10}}", "push-max.yaml",
     ["humanoid18.yaml:", "support_rectangle.width_m", "(0, 100] m", "found -0.1"]),
    ("push-objective-with-fixed-forces", "paper-initial.yaml", "constraints: [torque_limits, ik_exists]",
     "objective: {kind: max_push_force}\nconstraints: [torque_limits, ik_exists]", "paper-initial.yaml",
     ["paper-initial.yaml:", "objective.kind", "forces: equilibrium", "forces: fixed"]),
    ("torque-objective-under-equilibrium", "push-max.yaml", "kind: max_push_force, sense: maximize",
     "kind: rate_of_remaining_torque, sense: maximize", "push-max.yaml",
     ["objective.kind", "max_push_force under forces: equilibrium"]),
    ("unknown-forces-mode", "push-max.yaml", "forces: equilibrium", "forces: solved", "push-max.yaml",
     ["push-max.yaml:", "key 'forces'", "'solved'"]),
]


@pytest.mark.parametrize("case", ERRORS, ids=[c[0] for c in ERRORS])
def test_schema_errors(capsys, problem_copy, case):
    _, rel, old, new, target, fragments = case
    edit(problem_copy / rel, old, new)
    code = main(["validate", str(problem_copy / target)])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    for frag in fragments:
        assert frag in err, (frag, err)


def test_schema_values(push_problem, initial_fixed):
    assert push_problem.forces == "equilibrium" and push_problem.weight_N == WEIGHT
    st = push_problem.statics
    assert st.push_direction == (1.0, 0.0, 0.0) and st.friction_cone == "pyramid" and st.torsion
    assert push_problem.objective.kind.statics and push_problem.objective.kind.expr is None
    assert initial_fixed.forces == "fixed" and initial_fixed.statics is None and initial_fixed.weight_N is None
    with pytest.raises(Exception):
        push_problem.statics.weight_N = 1.0  # frozen


def test_statics_block_with_fixed_forces(problem_copy):
    """A fixed-force problem may carry a statics block, for reporting only: evaluate is unchanged."""
    f = problem_copy / "paper-initial.yaml"
    edit(f, "constraints: [torque_limits, ik_exists]", "statics: {weight_N: 350, push: {direction: [2, 0, 0], "
         "force_N: 150}, friction_cone: soc}\nconstraints: [torque_limits, ik_exists]")
    p = load_problem(f)
    ref = load_problem(PROBLEMS / "paper-initial.yaml")
    assert p.weight_N == 350 and p.statics.push_direction == (1.0, 0.0, 0.0) and p.statics.push_force_N == 150
    np.testing.assert_array_equal(p.evaluate(p.initial_design)["tau_Nm"], ref.evaluate(ref.initial_design)["tau_Nm"])


def test_evaluate_is_the_largest_push(push_problem, initial_fixed):
    ev = push_problem.evaluate(push_problem.initial_design)
    spec = statics_spec(initial_fixed, "pyramid")
    ref = largest_push(Statics(spec, 18), posture_at_design(initial_fixed, initial_fixed.initial_design), WEIGHT)
    assert ref.ok and ref.value == pytest.approx(PUSH_INITIAL_N, abs=1e-4)
    assert ev["objective"][0] == pytest.approx(ref.value, rel=1e-7)
    assert push_problem.violations(ev).as_dict()["statics"] == 0 and push_problem.feasible(ev)[0]
    # the torques reported are the maximizing wrenches' torques, within the limits
    assert np.all(np.abs(ev["tau_Nm"]) <= push_problem.torque_max_Nm * (1 + 1e-7))
    np.testing.assert_allclose(ev["metrics"][0], np.abs(ev["tau_Nm"]).sum(), rtol=1e-12)


def test_batch_matches_single_and_ik_failures(push_problem):
    rng = np.random.default_rng(3)
    D = push_problem.lower + (push_problem.upper - push_problem.lower) * rng.random((6, 3))
    D = np.vstack([D, [0.0, 0.8, np.radians(-15)]])  # out of reach (test_bad_input: both arms)
    b = push_problem.evaluate_batch(D)
    for i, d in enumerate(D):
        e = push_problem.evaluate(d)
        ve, vb = push_problem.violations(e), push_problem.violations(b).row(i)
        np.testing.assert_array_equal(ve.values, vb.values)
        if not ve.kinematic_ok[0]:
            assert np.isnan(e["objective"][0]) and np.isnan(b["objective"][i, 0])
            assert vb.as_dict()["statics"] is None  # not evaluated where the IK fails
        else:
            assert b["objective"][i, 0] == pytest.approx(e["objective"][0], rel=1e-7)
            q = push_problem.evaluate(d)["q"]
            assert push_problem.evaluate_q(d, q)["objective"][0] == pytest.approx(e["objective"][0], rel=1e-7)
    assert np.isnan(b["objective"][-1, 0]) and not push_problem.violations(b).kinematic_ok[-1]


def test_fixed_force_path_has_no_statics(initial_fixed):
    initial_fixed.evaluate_batch(np.tile(initial_fixed.initial_design, (3, 1)))
    assert initial_fixed.group("statics") is None and initial_fixed.workspace.statics_objective is None


@pytest.mark.parametrize("cone", ["pyramid", "soc"])
def test_casadi_rows_agree_with_cvxpy(initial_fixed, cone):
    """The CasADi rows (IPOPT) at the cvxpy optimum: balance 0, every row >= 0, the same push and
    the same torques through torque_map; at random wrenches their worst rows match check_wrenches."""
    p = initial_fixed
    spec = statics_spec(p, cone)
    st = Statics(spec, 18)
    fn = rows_function(spec, 4, WEIGHT)
    slices = local_slices(spec)
    rng = np.random.default_rng(11)
    n_checked = 0
    while n_checked < 4:
        data = posture_at_design(p, p.lower + (p.upper - p.lower) * rng.random(3))
        if not data.ik_ok:
            continue
        n_checked += 1
        r = largest_push(st, data, WEIGHT)
        assert r.ok
        x = np.zeros(slices[-1].stop)
        for k, sl in enumerate(slices):
            R = data.R_world_c[k]
            x[sl.start:sl.start + 3] = R.T @ r.W_world[:3, k]
            if sl.stop - sl.start == 6:
                x[sl.start + 3:sl.stop] = R.T @ r.W_world[3:, k]
        T = [np.array(t) for t in p.f("fk")(data.pose, data.q)]
        W, eq, ineq, push = (np.array(v) for v in fn(*T, data.pose[:3], x))
        np.testing.assert_allclose(W, r.W_world, atol=1e-9)
        assert np.abs(eq).max() < 1e-6
        assert ineq.min() > -1e-5 * (WEIGHT if cone == "pyramid" else WEIGHT ** 2)
        assert push.item() == pytest.approx(r.value, rel=1e-9)
        tau = np.array(p.f("torque_map")(data.pose, data.q, W)).ravel()
        np.testing.assert_allclose(tau, r.tau_Nm, atol=1e-9)
        # random wrenches: the unilateral row and (pyramid) the friction rows' worst = check_wrenches
        xr = rng.normal(0, 50, x.size)
        for sl in slices:
            xr[sl.start + 2] = abs(xr[sl.start + 2]) + 100
        Wr, _, ineq_r, _ = (np.array(v) for v in fn(*T, data.pose[:3], xr))
        chk = check_wrenches(spec, data, Wr, WEIGHT)
        names = fn_names(spec)
        fric = [v for v, nm in zip(ineq_r.ravel(), names) if "friction" in nm]
        if cone == "pyramid":
            assert -min(fric) == pytest.approx(chk["friction_N"], rel=1e-9)
        cop = [v for v, nm in zip(ineq_r.ravel(), names) if "cop" in nm]
        assert -min(cop) == pytest.approx(chk["cop_Nm"], rel=1e-9)


def fn_names(spec):
    import casadi as ca

    from posture_opt.statics.rows import statics_rows

    x = ca.SX.sym("x", local_slices(spec)[-1].stop)
    return statics_rows(spec, [ca.DM.eye(4)] * len(spec.contacts), np.zeros(3), x, WEIGHT).ineq_names


def test_statics_summary_at_the_initial_posture(initial_fixed):
    p = initial_fixed
    s = statics_summary(p, p.initial_design)
    data = posture_at_design(p, p.initial_design)
    imb = fixed_force_imbalance(p, data, WEIGHT)
    assert s["weight_N"] == WEIGHT and s["push_N"] == pytest.approx(160.0)
    assert s["imbalance"]["tipping_backward_Nm"] == pytest.approx(imb["tipping_backward_Nm"])
    # the paper's 160 N at 0.7086 m height about the COG at 0.75 m, soles' 160 N x at 0.75 m below it
    assert s["imbalance"]["tipping_backward_Nm"] == pytest.approx(113.3726, abs=1e-3)
    np.testing.assert_allclose(s["fixed_torques_Nm"], p.evaluate(p.initial_design)["tau_Nm"])
    assert s["balance_feasible"] is False and s["equilibrium"]["status"] == "infeasible"  # 160 N > 128.4 N
    assert s["largest_push_N"] == pytest.approx(PUSH_INITIAL_N, abs=1e-4)
    json.dumps(s)  # JSON-ready


def test_statics_summary_equilibrium_torques_when_feasible(problem_copy):
    f = problem_copy / "paper-initial.yaml"
    edit(f, "constraints: [torque_limits, ik_exists]", "statics: {weight_N: 360, push: {force_N: 100}}\n"
         "constraints: [torque_limits, ik_exists]")
    p = load_problem(f)
    s = statics_summary(p, p.initial_design)
    assert s["push_N"] == 100 and s["balance_feasible"] and s["equilibrium"]["status"] == "optimal"
    tau = np.array(s["equilibrium"]["torques_Nm"])
    W = np.array(s["equilibrium"]["wrenches_world"]).T
    data = posture_at_design(p, p.initial_design)
    chk = check_wrenches(statics_spec(p), data, W, 360.0, 100.0)
    assert chk["moment_balance_Nm"] < 1e-6 and chk["force_balance_N"] < 1e-6
    np.testing.assert_allclose(tau, np.array(p.f("torque_map")(data.pose, data.q, W)).ravel(), atol=1e-9)
    assert s["equilibrium"]["max_ratio"] == pytest.approx(np.max(np.abs(tau) / p.torque_max_Nm), rel=1e-9)


def _profile(module, **options):
    return Profile(f"test-{module.name}", module.name, "", module.Options(**options))


@pytest.fixture(scope="module")
def backend_results(push_problem):
    p = push_problem
    return {
        "ga": ga.solve(p, _profile(ga, population=16, generations=12, coding="real", selection="tournament",
                                   crossover="sbx", mutation="polynomial", mutation_probability=0.34,
                                   fitness="feasibility_first", elitism="elites", n_elites=2, progress=False), 5),
        "ipopt": ipopt.solve(p, _profile(ipopt, n_starts=2), 0),
        "grid": grid.solve(p, _profile(grid, resolution=5, top_k=1, points=3, iterations=8, boundary_lines=0), 0),
    }


def test_backends_agree_on_push_max(push_problem, backend_results):
    r = backend_results
    for name, res in r.items():
        assert res.found, (name, res.status, res.message)
        assert res.max_violation <= 1e-8
    best = max(res.objective_value for res in r.values())
    assert best > 179.0  # the plateau value, ~40 % above the initial posture's 128.4 N
    # the share of the possible improvement each misses (issue 3's measure), F_initial at the initial design
    F0 = push_problem.evaluate(push_problem.initial_design)["objective"][0]
    assert F0 == pytest.approx(PUSH_INITIAL_N, abs=1e-4)
    for name, tol in (("ipopt", 1e-3), ("grid", 1e-3), ("ga", 1e-2)):
        assert 0 <= gap(push_problem, r[name].objective_value, best, F0) < tol, (name, r[name].objective_value, best)
    # every answer's objective is the statics module's largest push at its posture
    for res in r.values():
        ev = push_problem.evaluate(res.design)
        assert ev["objective"][0] == pytest.approx(res.objective_value, rel=1e-6)


def test_push_nlp_keeps_the_same_closure_rows(push_problem, problem_copy):
    """One closure-row rule for both IPOPT NLPs: the push NLP keeps the torque NLP's 18 rows
    (in the same order, at the head of g), and an off-plane palm target stops both before IPOPT."""
    from posture_opt.backends.ipopt.equilibrium_nlp import build_push_nlp

    opts = ipopt.Options()
    torque = ipopt.build_nlp(load_problem(PROBLEMS / "paper-case1.yaml"), opts)
    push = build_push_nlp(push_problem, opts)
    kept = [r for r in torque.row_names if "." in r]
    assert len(kept) == 18 and "r_palm.y" not in kept and list(push.row_names[:18]) == kept
    np.testing.assert_array_equal(nlp.joint_bounds(push_problem)[0], push.lbx[3:21])
    for name in ("push-max.yaml", "paper-case1.yaml"):
        edit(problem_copy / name, "r_palm: {position_m: [0.5164213562, -0.20,",
             "r_palm: {position_m: [0.5164213562, -0.25,")
    for msg in (build_push_nlp(load_problem(problem_copy / "push-max.yaml"), opts),
                ipopt.build_nlp(load_problem(problem_copy / "paper-case1.yaml"), opts)):
        assert isinstance(msg, str) and "r_palm.y = 0.05" in msg and "r_palm.x" not in msg
