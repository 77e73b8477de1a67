"""The real humanoid pushing (issue 10, item 5): the Unitree G1 of example-robot-data in
problems/g1-push-fixed.yaml (fixed forces, rate of remaining torque) and problems/g1-push-max.yaml
(forces from equilibrium, the largest push), and their committed reports in reports/g1-push/.

Checks: the problems load with square chains and a seed that closes every contact; the committed
answers re-evaluate to their recorded objectives with the problems as they are now, and IPOPT and
ga-tuned agree within 0.5 % of the improvement over the initial posture; Pinocchio's torques
(gravity and the contact wrenches, rnea and frame Jacobians) equal the reports' at every answer to
1e-9; one short live GA run; the side view of a URDF tree; the IK seed's nominal posture.
"""

import json

import matplotlib
import numpy as np
import pytest
import yaml

import posture_opt as po
from posture_opt.backends import ga
from posture_opt.backends.base import Profile
from posture_opt.model import ik_numeric, spatial
from posture_opt.model.loading import load_robot
from posture_opt.plotting.side_view import draw_posture, shared_palm_joints

from conftest import PROBLEMS

ROOT = PROBLEMS.parent
REPORTS = ROOT / "reports" / "g1-push"
CASES = {"fixed": "g1-push-fixed.yaml", "max": "g1-push-max.yaml"}
AGREEMENT_SHARE = 0.005  # of the improvement over the initial posture (the "within 0.5 %")
LOCKED = {"waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint", "left_wrist_roll_joint",
          "right_wrist_roll_joint"}


@pytest.fixture(scope="module")
def problems():
    try:
        return {k: po.load_problem(PROBLEMS / f) for k, f in CASES.items()}
    except po.InputError as exc:  # example-robot-data (the robots extra) not installed
        pytest.skip(str(exc))


def results(case):
    return json.loads((REPORTS / case / "results.json").read_text())


def by_solver(doc):
    return {r["solver"]: r for r in doc["results"]}


def test_problems_are_square_and_seeded(problems):
    for p in problems.values():
        assert p.ik_method == "numerical" and p.ik.seed_open == ()
        assert {p.robot.joints[i].name for i in p.ik.locked} == LOCKED
        for ch in p.ik.chains:  # every contact a surface contact: 6 free joints for 6 rows
            assert ch.closure == "surface" and len(ch.free) == 6, ch
        ev = p.evaluate(p.initial_design)
        assert p.violations(ev).kinematic_ok[0]
        q = np.ravel(ev["q"])
        for side in ("left", "right"):  # knees bent forward (the nominal start's branch)
            assert np.degrees(q[p.robot.joint(f"{side}_knee_joint").index]) > 40


def test_nominal_start_bends_a_joint_whose_zero_is_near_a_limit():
    """0 stays where it lies well inside (>= 10 % of the range from each limit); else the middle:
    the paper robot's knees and elbows (0 at a limit) as before, the G1's knees ([-5, 165] deg) at 80."""
    paper = load_robot(PROBLEMS / "robots" / "humanoid18.yaml")
    old_rule = [0.0 if j.limits_rad is None or j.limits_rad[0] < 0 < j.limits_rad[1] else 0.5 * sum(j.limits_rad)
                for j in paper.joints]
    np.testing.assert_array_equal(ik_numeric.nominal_q(paper), old_rule)
    g1 = load_robot(PROBLEMS / "robots" / "g1.yaml")
    q = np.degrees(ik_numeric.nominal_q(g1))
    bent = {j.name: q[j.index] for j in g1.joints if q[j.index] != 0}
    assert set(bent) == {"left_knee_joint", "right_knee_joint"}
    for name, angle in bent.items():  # the middle of the URDF's limits (-0.087267, 2.8798 rad): 80 deg
        assert angle == pytest.approx(np.degrees(0.5 * sum(g1.joint(name).limits_rad)), abs=1e-12)
        assert angle == pytest.approx(80.0, abs=1e-3)


@pytest.mark.parametrize("case", list(CASES))
def test_committed_answers_reevaluate_and_agree(problems, case):
    """Each committed answer's objective, re-evaluated now at its design, equals the recorded one,
    and IPOPT and ga-tuned agree within 0.5 % of the improvement over the initial posture."""
    p, doc = problems[case], results(case)
    assert doc["problem_file"] == f"problems/{CASES[case]}"
    F0 = float(p.evaluate(p.initial_design)["objective"].ravel()[0])
    assert F0 == pytest.approx(doc["initial"]["objective"], rel=1e-9)
    values = {}
    for name, r in by_solver(doc).items():
        d = p.design_from_file_units([r["design"][v.report_name] for v in p.design])
        ev = p.evaluate(d)
        assert p.feasible(ev)[0], name
        values[name] = float(ev["objective"].ravel()[0])
        assert values[name] == pytest.approx(r["objective"]["value"], rel=1e-9, abs=1e-9), name
    best = max(values.values())
    improvement = best - F0
    assert improvement > 1e-3 * abs(best)  # the optimum is worth finding
    share = abs(values["ipopt"] - values["ga-tuned"]) / improvement
    print(f"{case}: F0 {F0:.9g}, best {best:.9g}, IPOPT {values['ipopt']:.9g}, ga-tuned {values['ga-tuned']:.9g}, "
          f"disagreement {100 * share:.3g} % of the improvement")
    assert share <= AGREEMENT_SHARE


def test_reports_say_which_joints_bind():
    fixed = (REPORTS / "fixed" / "report.md").read_text()
    assert "no joint at its torque limit" in fixed and "wrist_yaw_joint" in fixed.split("**How sure")[0]
    top = (REPORTS / "max" / "report.md").read_text().split("**How sure")[0]
    assert "wrist_yaw_joint" in top and "torque limit" in top


def _pinocchio_torques(problem, pin, pose, q, W):
    """sum_c J_c^T w_c - G(q) on the joints' velocity columns, by Pinocchio (free-flyer G1, the
    contact frames added on their URDF links)."""
    from test_gravity import G1_WRAPPER, pinocchio_model
    from test_urdf import pin_configuration, velocity_columns

    doc = yaml.safe_load(G1_WRAPPER.read_text())
    links = {c["name"]: (c["parent"], spatial.euler_xyz_np(*np.radians(c.get("euler_xyz_deg", [0, 0, 0]))),
                         np.array(c["origin_m"], float)) for c in doc["contacts"]}
    model, ids = pinocchio_model(problem.robot.urdf_path, problem.robot, links)
    model.gravity.linear = np.asarray(problem.gravity_mps2, float)
    data = model.createData()
    x = pin_configuration(model, problem.robot, pose, q)
    pin.forwardKinematics(model, data, x)
    pin.updateFramePlacements(model, data)
    tau = -pin.computeGeneralizedGravity(model, data, x)
    for k, fid in enumerate(ids):
        tau += pin.computeFrameJacobian(model, data, x, fid, pin.LOCAL_WORLD_ALIGNED).T @ W[:, k]
    return tau[velocity_columns(model, problem.robot)]


def _answer_wrenches_and_torques(problem, r):
    """(6, n_contacts) world wrenches of a committed answer and the torques the report gives for
    them: the fixed forces and the answer's joint torques, or its largest push's (results.json)."""
    if problem.push_objective:
        push = r["statics"]["push"]
        return np.asarray(push["wrenches_world"], float).T, np.asarray(push["torques_Nm"], float)
    return np.asarray(problem.wrenches, float), np.array([j["torque_Nm"] for j in r["joints"]])


@pytest.mark.parametrize("case", list(CASES))
def test_pinocchio_agrees_at_the_optima(problems, case):
    pin = pytest.importorskip("pinocchio")
    p = problems[case]
    worst = 0.0
    for name, r in by_solver(results(case)).items():
        pose = np.array([r["pose"][k] for k in ("Px", "Py", "Pz")] +
                        [np.radians(r["pose"][k]) for k in ("Rx_deg", "Ry_deg", "Rz_deg")])
        q = np.radians([j["angle_deg"] for j in r["joints"]])
        W, tau_report = _answer_wrenches_and_torques(p, r)
        tau_pin = _pinocchio_torques(p, pin, pose, q, W)
        tau_project = np.array(p.f("torque_map")(pose, q, W)).ravel()
        worst = max(worst, np.abs(tau_project - tau_pin).max(), np.abs(tau_report - tau_pin).max())
    print(f"{case}: Pinocchio against the project at the reports' answers: {worst:.2e} Nm")
    assert worst <= 1e-9


def test_a_short_ga_run_improves_on_the_initial_posture(problems):
    """A live solve on a small budget (the committed reports hold the full runs): feasible, and
    better than the initial posture."""
    p = problems["fixed"]
    tuned = po.load_profile("ga-tuned")
    profile = Profile("ga-short", "ga", "", ga.Options.model_validate(
        tuned.options.model_dump() | {"population": 20, "generations": 15, "progress": False}))
    r = po.solve(p, profile, seed=0)
    assert r.status == "feasible"
    assert r.objective_value > float(p.evaluate(p.initial_design)["objective"].ravel()[0])


def test_side_view_draws_the_g1_tree(problems):
    """The waist (shared by both palms' chains) is trunk, each arm starts at its shoulder pitch
    joint, the trunk runs from the hips' mean through the pelvis and the waist to the shoulders'
    mean, and the circle is the whole-body COM."""
    p = problems["fixed"]
    assert [p.robot.joints[i].name for i in shared_palm_joints(p.robot)] == [
        "waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint"]
    ev = p.evaluate(p.initial_design)
    pose, q = ev["pose"].ravel(), ev["q"].ravel()
    ax = matplotlib.figure.Figure().add_subplot()
    art = draw_posture(ax, p, pose, q, label="initial")
    joints = np.array([np.array(T)[[0, 2], 3] for T in p.f("joint_frames")(pose, q)])
    for c in p.robot.contacts:
        x, z = art["limbs"][c.name].get_data()
        first = "shoulder_pitch" if c.kind == "palm" else "hip_pitch"
        side = "left" if c.limb.startswith("left") else "right"
        np.testing.assert_allclose([x[0], z[0]], joints[p.robot.joint(f"{side}_{first}_joint").index], atol=1e-12)
    tx, tz = art["trunk"].get_data()
    hips = np.mean([joints[p.robot.joint(f"{s}_hip_pitch_joint").index] for s in ("left", "right")], axis=0)
    shoulders = np.mean([joints[p.robot.joint(f"{s}_shoulder_pitch_joint").index] for s in ("left", "right")], axis=0)
    np.testing.assert_allclose([tx[0], tz[0]], hips, atol=1e-12)
    np.testing.assert_allclose([tx[-1], tz[-1]], shoulders, atol=1e-12)
    assert any(abs(a - pose[0]) < 1e-12 and abs(b - pose[2]) < 1e-12 for a, b in zip(tx, tz))  # the pelvis
    com = np.array(p.f("com")(pose, q)).ravel()
    cx, cz = art["cog"].get_data()
    assert (float(cx[0]), float(cz[0])) == pytest.approx((com[0], com[2]), abs=1e-12)
    assert abs(com[0] - pose[0]) > 0.03  # the COM is not the pelvis origin: the circle moved
