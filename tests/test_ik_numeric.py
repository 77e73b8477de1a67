"""The numerical IK (model/ik_numeric.py) and the IK choice (problem/ik_choice.py).

Cross-checks: the analytic planar IK of model/ik.py on the paper robot (>= 500 random reachable
poses, 1e-9 rad), an independent numpy forward kinematics on a non-planar robot (the test-local
6-DOF-arm humanoid24, tests/reference/), and the three solvers' optima against the planar problem's.
Refusals: a non-square chain, a forced planar IK that does not fit, a locked joint that is not a joint.
"""

import shutil

import numpy as np
import pytest
import yaml

import posture_opt as po
from posture_opt.cli import main

from conftest import PROBLEMS
from test_model import _rot  # the independent numpy rotation of test_model's FK

REFERENCE = PROBLEMS.parent / "tests" / "reference"


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def planar_and_numeric():
    planar = po.load_problem(PROBLEMS / "paper-case1.yaml")
    numeric = po.load_problem(PROBLEMS / "paper-case1-numerical-ik.yaml")
    return planar, numeric


def test_dispatch(planar_and_numeric):
    planar, numeric = planar_and_numeric
    assert planar.ik_method == "planar" and numeric.ik_method == "numerical"
    assert numeric.ik.seed_open == ()  # the seed search closed every contact at the initial pose


def test_numeric_equals_planar_at_500_reachable_poses(planar_and_numeric):
    """1000 random designs in Table 3's box (numpy seed 7): the same verdict everywhere, and at
    every pose the planar IK reaches within the joint limits, the same joint angles to 1e-9 rad."""
    planar, numeric = planar_and_numeric
    rng = np.random.default_rng(7)
    D = planar.lower + rng.random((1000, 3)) * (planar.upper - planar.lower)
    a, b = planar.evaluate_batch(D), numeric.evaluate_batch(D)
    ok_a = planar.violations(a).kinematic_ok
    ok_b = numeric.violations(b).kinematic_ok
    assert ok_a.sum() >= 500
    np.testing.assert_array_equal(ok_a, ok_b)
    assert np.max(np.abs(a["q"][ok_a] - b["q"][ok_a])) <= 1e-9
    assert np.max(np.abs(a["tau_Nm"][ok_a] - b["tau_Nm"][ok_a])) <= 1e-9


def numpy_contact_frames(robot_yaml, pose, q):
    """(R, p) of every contact in the world, walking the YAML tree (translations only, no contact rpy)."""
    spec = yaml.safe_load(open(robot_yaml))
    joints = {j["name"]: j for j in spec["joints"]}
    R_body = _rot([1, 0, 0], pose[3]) @ _rot([0, 1, 0], pose[4]) @ _rot([0, 0, 1], pose[5])

    def frame(name):
        if name == spec["base"]:
            return R_body, np.asarray(pose[:3], float)
        j = joints[name]
        R_p, p_p = frame(j["parent"])
        off = j.get("origin_m") or [0, 0, -j["length_m"]]
        return R_p @ _rot(j["axis"], q[j["number"] - 1]), p_p + R_p @ np.asarray(off, float)

    out = {}
    for c in spec["contacts"]:
        R, p = frame(c["parent"])
        out[c["name"]] = (R, p + R @ np.asarray([0, 0, -c["length_m"]], float))
    return out


def test_non_planar_robot_closes_where_it_reports_success():
    """humanoid24 with the body rolling and yawing: wherever the layer says the design is a posture,
    an independent numpy FK puts every contact frame on its target within the problem's tolerance."""
    p = po.load_problem(REFERENCE / "humanoid24-lean.yaml")
    assert p.ik_method == "numerical"
    rng = np.random.default_rng(3)
    D = p.lower + rng.random((300, p.n_design)) * (p.upper - p.lower)
    ev = p.evaluate_batch(D)
    ok = p.violations(ev).kinematic_ok
    assert ok.sum() >= 100
    for k in np.flatnonzero(ok):
        frames = numpy_contact_frames(REFERENCE / "humanoid24.yaml", ev["pose"][k], ev["q"][k])
        for t in p.contacts:
            R, pos = frames[t.name]
            assert np.max(np.abs(pos - t.position_m)) <= p.tolerance
            assert np.max(np.abs(R - t.R_world)) <= p.tolerance  # humanoid24's contact frames: no rpy


@pytest.mark.parametrize("solver", ["ipopt", "grid-coarse", "ga-tuned"])
def test_forced_numerical_gives_the_planar_optimum(planar_and_numeric, solver):
    """paper-case1 with ik: numerical: the same optimum (measured: IPOPT 5.7e-13, grid < 1e-14). The GA
    follows its own path once the two IKs' last-bit differences (~1e-13 rad) change one selection: its
    answers then differ as two GA runs do (measured 5.1e-8 of 17.93, 3e-9 relative), so it gets a GA's
    tolerance: 1e-7 relative and 1e-4 in the design."""
    planar, numeric = planar_and_numeric
    a, b = po.solve(planar, solver, seed=0), po.solve(numeric, solver, seed=0)
    assert a.status == b.status and b.status in ("optimal", "feasible")
    stochastic = solver.startswith("ga")
    assert abs(a.objective_value - b.objective_value) <= (1e-7 * abs(a.objective_value) if stochastic else 1e-9)
    np.testing.assert_allclose(b.design, a.design, atol=1e-4 if stochastic else 1e-8)


def _problem(tmp_path, base: str, edit) -> str:
    for f in ("humanoid18.yaml",):
        (tmp_path / "robots").mkdir(exist_ok=True)
        shutil.copy(PROBLEMS / "robots" / f, tmp_path / "robots" / f)
    data = yaml.safe_load(open(PROBLEMS / base))
    edit(data)
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


NON_SQUARE = [
    ("locked-hip-yaw", lambda d: d.update(joints={"locked": {"r_hip_yaw": 0}}),
     ["p.yaml", "joints", "contact 'r_sole'", "5 free joints", "'r_hip_roll'", "6 rows"]),
    ("rolling-body", lambda d: (d["body_pose"]["fixed"].pop("Rx"),
                                d["body_pose"]["design"].update(Rx={"lower": -5, "upper": 5, "unit": "deg",
                                                                    "initial": 0})),
     ["contact 'r_palm'", "3 free joints", "['r_shoulder_pitch', 'r_elbow_pitch', 'r_wrist_pitch']",
      "6 rows", "'rot_x'"]),
]


@pytest.mark.parametrize("case", NON_SQUARE, ids=[c[0] for c in NON_SQUARE])
def test_non_square_chain_is_exit_2(tmp_path, capsys, case):
    _, edit, fragments = case
    code, _, err = run_cli(capsys, "validate", _problem(tmp_path, "paper-case1.yaml", edit))
    assert code == 2 and "Traceback" not in err
    first = err.splitlines()[0]
    for fragment in fragments:
        assert fragment in first, (fragment, first)


def test_forced_planar_that_does_not_fit_is_exit_2(tmp_path, capsys):
    shutil.copy(REFERENCE / "humanoid24.yaml", tmp_path / "humanoid24.yaml")
    text = (REFERENCE / "humanoid24-lean.yaml").read_text().replace("robot: humanoid24.yaml",
                                                                     "robot: humanoid24.yaml\nik: planar")
    (tmp_path / "p.yaml").write_text(text)
    code, _, err = run_cli(capsys, "validate", tmp_path / "p.yaml")
    assert code == 2 and "Traceback" not in err
    first = err.splitlines()[0]
    assert "p.yaml:5:" in first and "key 'ik'" in first and "planar IK" in first and "Rx moving" in first


def test_unknown_locked_joint_is_exit_2(tmp_path, capsys):
    path = _problem(tmp_path, "paper-case1.yaml", lambda d: d.update(joints={"locked": {"waist": 0}}))
    code, _, err = run_cli(capsys, "validate", path)
    assert code == 2 and "Traceback" not in err
    assert "joints.locked.waist" in err and "a joint of robot 'humanoid18'" in err


def test_locked_joint_holds_its_value():
    """humanoid24 with its added arm joints locked at 0 and Rx, Rz fixed at 0 is the paper robot:
    square again (3 pitch joints for the palm's x, z, rot_y rows), the planar IK fits, and the
    numerical one gives its angles with the locked joints exactly at their values."""
    data = yaml.safe_load(open(REFERENCE / "humanoid24-lean.yaml"))
    for k in ("Rx", "Rz"):
        data["body_pose"]["design"].pop(k)
        data["body_pose"]["fixed"][k] = 0.0
    data["joints"] = {"locked": {"r_shoulder_roll": 0, "l_shoulder_roll": 0, "r_shoulder_yaw": 0,
                                 "l_shoulder_yaw": 0, "r_wrist_roll": 0, "l_wrist_roll": 0}}
    p = po.problem_from_dict(data, base_dir=REFERENCE)
    assert p.ik_method == "planar"  # locked at 0, off the pitch joints: the planar IK fits again
    data["ik"] = "numerical"
    pn = po.problem_from_dict(data, base_dir=REFERENCE)
    locked = [p.robot.joint(n).index for n in data["joints"]["locked"]]
    assert set(locked) <= set(pn.ik.locked)
    ev_p, ev_n = p.evaluate(p.initial_design), pn.evaluate(pn.initial_design)
    assert np.all(ev_n["q"][locked] == 0.0)
    assert np.max(np.abs(ev_p["q"] - ev_n["q"])) <= 1e-9


def test_point_contacts_close_3_rows_and_take_a_force(tmp_path):
    """The paper robot with point palms (wrists locked at 0: the arm's 2 free pitch joints meet the
    2 position rows they move, x and z): closure groups of 3 rows, the numerical IK closes them, and
    the arm torques are J_v^T f by central differences of the independent numpy FK."""
    robot = (PROBLEMS / "robots" / "humanoid18.yaml").read_text()
    robot = robot.replace("kind: palm, parent: r_wrist_pitch,", "kind: palm, closure: point, parent: r_wrist_pitch,")
    robot = robot.replace("kind: palm, parent: l_wrist_pitch,", "kind: palm, closure: point, parent: l_wrist_pitch,")
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "h.yaml").write_text(robot)
    data = yaml.safe_load(open(PROBLEMS / "paper-case1.yaml"))
    data["robot"] = "robots/h.yaml"
    data["joints"] = {"locked": {"r_wrist_pitch": 0, "l_wrist_pitch": 0}}
    data["contacts"]["r_palm"]["position_m"] = [0.45, -0.2, 0.70]  # a wrist at 0 reaches elsewhere
    data["contacts"]["l_palm"]["position_m"] = [0.45, 0.2, 0.70]
    p = po.problem_from_dict(data, base_dir=tmp_path)
    assert p.ik_method == "numerical"
    assert p.group("closure.r_palm").rows == ("r_palm.x", "r_palm.y", "r_palm.z")
    assert p.group("closure.r_sole").size == 6
    ev = p.evaluate(p.initial_design)
    assert p.violations(ev).kinematic_ok[0], p.violations(ev).unmet()
    q, pose = ev["q"], ev["pose"]
    assert q[p.robot.joint("r_wrist_pitch").index] == 0.0
    f = p.contacts[2].force_N  # r_palm
    for j in ("r_shoulder_pitch", "r_elbow_pitch"):
        i, h = p.robot.joint(j).index, 1e-6
        dq = np.zeros_like(q)
        dq[i] = h
        plus = numpy_contact_frames(tmp_path / "robots" / "h.yaml", pose, q + dq)["r_palm"][1]
        minus = numpy_contact_frames(tmp_path / "robots" / "h.yaml", pose, q - dq)["r_palm"][1]
        assert ev["tau_Nm"][i] == pytest.approx(float((plus - minus) / (2 * h) @ f), abs=1e-6)


def test_point_contact_refuses_a_moment(tmp_path):
    robot = (PROBLEMS / "robots" / "humanoid18.yaml").read_text().replace(
        "kind: palm, parent: r_wrist_pitch,", "kind: palm, closure: point, parent: r_wrist_pitch,")
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "h.yaml").write_text(robot)
    data = yaml.safe_load(open(PROBLEMS / "paper-case1.yaml"))
    data["robot"] = "robots/h.yaml"
    data["contacts"]["r_palm"]["moment_Nm"] = [0, 1, 0]
    with pytest.raises(po.InputError, match=r"contacts.r_palm.moment_Nm.*no moment at point contact 'r_palm'"):
        po.problem_from_dict(data, base_dir=tmp_path)


def test_g1_closes_where_it_reports_success():
    """The real humanoid (Unitree G1, example-robot-data; tests/reference/g1-stance.yaml): wherever the
    layer says a random design is a posture, Pinocchio's FK puts every contact frame on its target
    within the problem's tolerance (position m, rotation matrix entries)."""
    pin = pytest.importorskip("pinocchio")
    from test_gravity import G1_WRAPPER, pinocchio_model
    from test_urdf import pin_configuration

    from posture_opt.model import spatial

    try:
        p = po.load_problem(REFERENCE / "g1-stance.yaml")
    except po.InputError as exc:  # example-robot-data (the robots extra) not installed
        pytest.skip(str(exc))
    doc = yaml.safe_load(G1_WRAPPER.read_text())
    links = {c["name"]: (c["parent"], spatial.euler_xyz_np(*np.radians(c.get("euler_xyz_deg", [0, 0, 0]))),
                         np.array(c["origin_m"], float)) for c in doc["contacts"]}
    model, ids = pinocchio_model(p.robot.urdf_path, p.robot, links)
    data = model.createData()
    rng = np.random.default_rng(5)
    D = p.lower + rng.random((200, p.n_design)) * (p.upper - p.lower)
    ev = p.evaluate_batch(D)
    ok = p.violations(ev).kinematic_ok
    assert ok.sum() >= 100
    for k in np.flatnonzero(ok):
        pin.framesForwardKinematics(model, data, pin_configuration(model, p.robot, ev["pose"][k], ev["q"][k]))
        for t, fid in zip(p.contacts, ids):
            M = data.oMf[fid]
            assert np.max(np.abs(M.translation - t.position_m)) <= p.tolerance
            assert np.max(np.abs(M.rotation - t.R_world)) <= p.tolerance


def test_g1_shared_waist_and_a_locked_angle_off_its_limits_are_exit_2(tmp_path, capsys):
    """The G1's waist serves both arms: free, it is refused by name; so is a locked angle past its limits."""
    text = (REFERENCE / "g1-stance.yaml").read_text().replace(
        "robot: ../../problems/robots/g1.yaml", f"robot: {PROBLEMS / 'robots' / 'g1.yaml'}")
    try:
        po.load_problem(REFERENCE / "g1-stance.yaml")
    except po.InputError as exc:  # example-robot-data (the robots extra) not installed
        pytest.skip(str(exc))
    (tmp_path / "shared.yaml").write_text(text.replace("waist_yaw_joint: 0, ", ""))
    code, _, err = run_cli(capsys, "validate", tmp_path / "shared.yaml")
    assert code == 2 and "Traceback" not in err
    assert "shared.yaml:" in err
    assert "joint 'waist_yaw_joint' free in the chains of contacts 'r_palm' and 'l_palm'" in err
    (tmp_path / "off.yaml").write_text(text.replace("waist_roll_joint: 0,", "waist_roll_joint: 40,"))
    code, _, err = run_cli(capsys, "validate", tmp_path / "off.yaml")
    assert code == 2 and "Traceback" not in err
    assert "off.yaml:11:" in err and "joints.locked.waist_roll_joint" in err and "found 40" in err
