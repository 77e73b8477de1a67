"""Robot tools (issue 21, item 2): inspect, targets (and its flat fit), redundancy: auto, the
unreachable messages that name the joint, validate's closed initial posture, and the one rotation
convention (euler_xyz_deg). Cross-checks: Pinocchio's Jacobians for inspect's singular values,
the problem's own IK for the targets printed, the frozen joints.locked line for redundancy: auto.
"""

import json
import math

import numpy as np
import pytest
import yaml

from posture_opt.cli import main
from posture_opt.model import chains, ik_numeric, placement, spatial
from posture_opt.model.loading import load_robot

from conftest import PROBLEMS, edit, run_cli

G1 = PROBLEMS / "robots" / "g1.yaml"
PAPER = PROBLEMS / "robots" / "humanoid18.yaml"




def simple_humanoid_urdf():
    import importlib.metadata as metadata

    dist = metadata.distribution("example-robot-data")
    return next(dist.locate_file(f) for f in dist.files if str(f).endswith("urdf/simple_humanoid.urdf"))


@pytest.fixture(scope="module")
def g1_robot():
    return load_robot(G1)


# ---- inspect ---------------------------------------------------------------------------------------
def test_inspect_paper_robot_text(capsys):
    code, out, err = run_cli(capsys, "inspect", PAPER)
    assert code == 0 and err == ""
    assert "18 joints, 4 contact frames; no masses" in out
    assert out.count("square: 3 joints for the 3 rows they move (x z rot_y)") == 2  # the pitch-only arms
    assert out.count("square: 6 joints for the 6 rows they move (x y z rot_x rot_y rot_z)") == 2
    assert "r_knee_pitch=-75" in out  # the IK's start: mid-range where 0 is a limit


def test_inspect_g1_json_against_pinocchio(capsys, g1_robot):
    """The arms: the waist shared, 7 joints for 6 rows, 7 candidates; every candidate's sigma_min is
    that of Pinocchio's LOCAL_WORLD_ALIGNED Jacobian at the palm point, restricted to the rest."""
    pin = pytest.importorskip("pinocchio")
    from test_gravity import pinocchio_model
    from test_urdf import pin_configuration, velocity_columns

    code, out, _ = run_cli(capsys, "inspect", G1, "--q", "left_elbow_joint=40,right_elbow_joint=40", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["mass_kg"] == pytest.approx(33.3411, abs=1e-4) and len(d["joints"]) == 29
    by = {c["contact"]: c for c in d["chains"]}
    assert by["r_sole"]["status"] == "square" and by["l_sole"]["status"] == "square"
    arm = by["r_palm"]
    assert set(arm["shared"]) == {"waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint"}
    assert arm["status"] == "redundant" and arm["extra"] == 1 and len(arm["candidates"]) == 7
    sig = [c["sigma_min"] for c in arm["candidates"]]
    assert sig == sorted(sig, reverse=True) and sig[-1] < 0.1 * sig[0]  # one lock leaves it nearly singular

    robot = g1_robot
    doc = yaml.safe_load(G1.read_text())
    links = {c["name"]: (c["parent"], spatial.euler_xyz_np(*np.radians(c.get("euler_xyz_deg", [0, 0, 0]))),
                         np.array(c["origin_m"], float)) for c in doc["contacts"]}
    model, ids = pinocchio_model(robot.urdf_path, robot, links)
    data = model.createData()
    q = np.radians([d["posture_deg"][j.name] for j in robot.joints])
    x = pin_configuration(model, robot, np.zeros(6), q)
    pin.computeJointJacobians(model, data, x)
    pin.updateFramePlacements(model, data)
    k = [c.name for c in robot.contacts].index("r_palm")
    J = pin.getFrameJacobian(model, data, ids[k], pin.LOCAL_WORLD_ALIGNED)[:, velocity_columns(model, robot)]
    names = [j.name for j in robot.joints]
    for cand in arm["candidates"]:
        rest = [names.index(n) for n in arm["free"] if n not in cand["lock"]]
        s = np.linalg.svd(J[:, rest], compute_uv=False)
        assert cand["sigma_min"] == pytest.approx(s[-1], rel=1e-9, abs=1e-12), cand


def test_inspect_problem_holds_its_locked_joints(capsys):
    code, out, _ = run_cli(capsys, "inspect", PROBLEMS / "g1-push-fixed.yaml", "--json")
    assert code == 0
    d = json.loads(out)
    assert len(d["held"]) == 5 and all(c["status"] == "square" and not c["shared"] for c in d["chains"])


def test_inspect_bare_urdf_lists_its_ends(capsys):
    code, out, _ = run_cli(capsys, "inspect", simple_humanoid_urdf(), "--json")
    assert code == 0
    d = json.loads(out)
    assert d["contacts"] == [] and len(d["joints"]) == 29
    ends = {lf["joint"]: lf for lf in d["leaves"]}
    assert set(ends) == {"RLEG_ANKLE_R", "LLEG_ANKLE_R", "RARM_WRIST_R", "LARM_WRIST_R"}
    assert ends["RARM_WRIST_R"]["links"] == ["r_wrist"] and len(ends["RARM_WRIST_R"]["chain"]) == 10


@pytest.mark.parametrize("argv, fragments", [
    (["inspect", "nowhere.yaml"], ["nowhere.yaml", "expected an existing robot file, found no such file"]),
    (["inspect", PROBLEMS.parent / "solvers" / "ipopt.yaml"], ["ipopt.yaml", "expected"]),
    (["inspect", PAPER, "--q", "r_knee=3"], ["key '--q r_knee'", "a joint of robot"]),
    (["inspect", PAPER, "--q", "r_knee_pitch=30"], ["key '--q r_knee_pitch'", "position limits", "found 30 deg"]),
    (["inspect", PAPER, "--q", "r_knee_pitch"], ["NAME=VALUE"]),
    (["inspect", PAPER, "--q", "r_knee_pitch=nan"], ["a finite number"]),
], ids=["missing", "a-profile", "unknown-joint", "outside-limits", "no-value", "nan"])
def test_inspect_bad_inputs(capsys, argv, fragments):
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == "" and "Traceback" not in err and err.startswith("error: ")
    for f in fragments:
        assert f in err, (f, err)


def test_chains_rows_and_candidates_by_hand():
    """A pitch-only arm moves x, z and rot_y only (exact zeros elsewhere); a 3-joint planar chain
    for 2 position rows (a point contact) has 3 candidates, each with the 2x2 determinant's sigma."""
    robot = load_robot(PAPER)
    arm = robot.contact("r_palm").chain
    moved = chains.rows_by_joint(robot, "r_palm", arm)
    assert all(moved[i] == frozenset({0, 2, 4}) for i in arm)
    J = np.array([[1.0, 2.0, 0.5], [0.0, 1.0, 3.0]])
    Jfull = np.zeros((2, robot.n_joints))
    Jfull[:, list(arm)] = J
    cands = chains.candidates(Jfull, arm, (0, 1), {i: frozenset({0, 1}) for i in arm})
    assert len(cands) == 3
    for c in cands:
        rest = [arm.index(i) for i in arm if i not in c.lock]
        assert c.sigma_min == pytest.approx(np.linalg.svd(J[:, rest], compute_uv=False)[-1], rel=1e-12)
    assert [c.sigma_min for c in cands] == sorted((c.sigma_min for c in cands), reverse=True)


# ---- targets ---------------------------------------------------------------------------------------
def test_targets_close_the_problems_ik(capsys, problem_copy):
    """The frames printed at a posture, pasted into a problem at that pose, give back the posture."""
    q_deg = {"r_hip_pitch": -20, "r_knee_pitch": -40, "r_ankle_pitch": 20, "l_hip_pitch": 20, "l_knee_pitch": 40,
             "l_ankle_pitch": -20, "r_shoulder_pitch": -60, "r_elbow_pitch": 30, "l_shoulder_pitch": 60,
             "l_elbow_pitch": -30}
    q_arg = ",".join(f"{k}={v}" for k, v in q_deg.items())
    code, out, _ = run_cli(capsys, "targets", PAPER, "--pose", "Px=0.05,Pz=0.72,Ry=3", "--q", q_arg, "--json")
    assert code == 0
    frames = json.loads(out)["contacts"]
    code, text, _ = run_cli(capsys, "targets", PAPER, "--pose", "Px=0.05,Pz=0.72,Ry=3", "--q", q_arg)
    pasted = yaml.safe_load(text)["contacts"]  # the YAML lines parse, rounded to 0.1 mm and 0.01 deg
    for name, f in frames.items():
        assert pasted[name]["position_m"] == pytest.approx(f["position_m"], abs=5e-5)
        assert pasted[name]["euler_xyz_deg"] == pytest.approx(f["euler_xyz_deg"], abs=5e-3)
        R = spatial.euler_xyz_np(*np.radians(f["euler_xyz_deg"]))
        np.testing.assert_allclose(R, f["R_world"], atol=1e-12)  # the convention: R = Rx Ry Rz
    path = problem_copy / "paper-initial.yaml"
    doc = yaml.safe_load(path.read_text())
    doc["body_pose"]["design"]["Px"]["initial"] = 0.05
    doc["body_pose"]["design"]["Pz"]["initial"] = 0.72
    doc["body_pose"]["design"]["Ry"]["initial"] = 3
    for name, f in frames.items():
        doc["contacts"][name].update(position_m=f["position_m"], euler_xyz_deg=f["euler_xyz_deg"])
    path.write_text(yaml.safe_dump(doc))
    code, out, err = run_cli(capsys, "evaluate", path, "--json")
    assert code == 0, err
    got = {j["name"]: j["angle_deg"] for j in json.loads(out)["joints"]}
    for name, value in q_deg.items():
        assert got[name] == pytest.approx(value, abs=1e-7)


def test_euler_xyz_readable_round_trips():
    rng = np.random.default_rng(4)
    for _ in range(200):
        R = spatial.euler_xyz_np(*rng.uniform(-np.pi, np.pi, 3))
        np.testing.assert_allclose(spatial.euler_xyz_np(*np.radians(placement.euler_xyz_deg(R))), R, atol=1e-12)
    # a palm flat on a wall (z along -x): (0, -90, c), the turn about the normal in c
    R = spatial.euler_xyz_np(0.0, -np.pi / 2, np.radians(-150))
    assert placement.euler_xyz_deg(R) == pytest.approx([0.0, -90.0, -150.0], abs=1e-9)


@pytest.fixture(scope="module")
def g1_fit(tmp_path_factory):
    """The G1's palms fitted flat on the box face x = 0.34 m at (0.34, -+0.15, 0.80), the soles on
    the ground at (0, -+0.1185, 0), from the G1 problem's initial pose, locked joints held."""
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["targets", str(PROBLEMS / "g1-push-fixed.yaml"), "--q", "left_knee_joint=55,right_knee_joint=55",
                     "--fit-plane", "x=0.34", "--at", "r_palm=0.34,-0.15,0.80", "--at", "l_palm=0.34,0.15,0.80",
                     "--fit-plane", "r_sole,l_sole:z=0", "--at", "r_sole=0,-0.1185,0", "--at", "l_sole=0,0.1185,0",
                     "--json"])
    assert code == 0
    return json.loads(out.getvalue())


def test_fit_lays_the_palms_flat_within_limits(g1_fit, g1_robot):
    d = g1_fit
    palm = d["contacts"]["r_palm"]
    assert palm["position_m"] == pytest.approx([0.34, -0.15, 0.80], abs=1e-9)
    assert np.asarray(palm["R_world"])[:, 2] == pytest.approx([-1.0, 0.0, 0.0], abs=1e-9)  # +z from the box to the body
    sole = d["contacts"]["l_sole"]
    assert sole["position_m"] == pytest.approx([0.0, 0.1185, 0.0], abs=1e-9)
    assert np.asarray(sole["R_world"])[:, 2] == pytest.approx([0.0, 0.0, 1.0], abs=1e-9)
    assert d["fit"]["violation"] <= 1e-9 and min(d["fit"]["limit_margin_deg"].values()) > 0
    for name in ("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint", "right_wrist_roll_joint"):
        assert d["q_deg"][name] == 0.0 and name not in d["fit"]["moved"]  # the problem's locked joints, held
    # nearly the mirror: the left palm's turn is the right's reflected in the x-z plane, to 0.01 deg (the
    # URDF's left shoulder sits 10 um off the right's mirror image)
    np.testing.assert_allclose(d["contacts"]["l_palm"]["euler_xyz_deg"][2], -palm["euler_xyz_deg"][2], atol=1e-2)


def test_fitted_targets_make_a_problem_whose_initial_posture_closes(g1_fit, problem_copy, capsys):
    path = problem_copy / "g1-push-fixed.yaml"
    doc = yaml.safe_load(path.read_text())
    for name, f in g1_fit["contacts"].items():
        doc["contacts"][name].update(position_m=f["position_m"], euler_xyz_deg=f["euler_xyz_deg"])
    path.write_text(yaml.safe_dump(doc))
    code, out, err = run_cli(capsys, "validate", path)
    assert code == 0 and "ok (problem)" in out, err


@pytest.mark.parametrize("argv, fragments", [
    (["--fit-plane", "q=1"], ["key '--fit-plane'", "AXIS x, y or z"]),
    (["--fit-plane", "x=abc"], ["key '--fit-plane x'", "a number"]),
    (["--fit-plane", "r_hand:x=0.4"], ["contacts of robot", "'r_hand'"]),
    (["--at", "r_palm=0.4,0,0.9"], ["key '--at'", "--fit-plane beside --at"]),
    (["--fit-plane", "x=0.4", "--at", "r_palm=0.3,0,0.9"], ["key '--at r_palm'", "on its plane x = 0.4 m"]),
    (["--fit-plane", "x=0.4", "--at", "r_palm=0.4,0"], ["key '--at r_palm'", "three numbers"]),
    (["--fit-plane", "x=0"], ["the body origin lies on the plane x = 0 m"]),
    (["--fit-plane", "x=0.4", "--hold", "elbow"], ["key '--hold elbow'", "a joint of robot"]),
    (["--pose", "Pq=1"], ["key '--pose Pq'", "a body-pose component"]),
    (["--pose", "Rx=400"], ["key '--pose Rx'", "|value| <= 360 deg"]),
], ids=["axis", "value", "contact", "at-alone", "at-off-plane", "at-short", "on-plane", "hold", "pose-key",
        "pose-range"])
def test_targets_bad_inputs(capsys, argv, fragments):
    code, out, err = run_cli(capsys, "targets", PAPER, "--pose", "Pz=0.7", *argv)
    assert code == 2 and out == "" and "Traceback" not in err and err.startswith("error: ")
    for f in fragments:
        assert f in err, (f, err)


def test_targets_of_a_robot_without_contacts(capsys):
    code, _, err = run_cli(capsys, "targets", simple_humanoid_urdf())
    assert code == 2 and "expected a robot with contact frames" in err


def test_a_plane_out_of_reach_exits_3(capsys):
    code, out, err = run_cli(capsys, "targets", PAPER, "--pose", "Pz=0.7", "--fit-plane", "x=3")
    assert code == 3 and out == "" and "Traceback" not in err
    assert "no posture within the joint limits lays r_palm, l_palm flat on the plane" in err and "off the plane" in err


# ---- redundancy: auto ------------------------------------------------------------------------------
def _g1_auto(folder):
    path = folder / "g1-push-fixed.yaml"
    edit(path, "joints:\n  locked: {waist_yaw_joint: 0, waist_roll_joint: 0, waist_pitch_joint: 0, "
               "left_wrist_roll_joint: 0,\n           right_wrist_roll_joint: 0}", "redundancy: auto")
    return path


def test_redundancy_auto_on_the_g1(problem_copy, capsys):
    """No locked joint in the file: auto locks the waist (shared) and one joint per arm, mirror
    images; validate says so, and the joints.locked line it prints is bit for bit the same problem."""
    from posture_opt.problem.build import load_problem

    path = _g1_auto(problem_copy)
    code, out, err = run_cli(capsys, "validate", path)
    assert code == 0, err
    notes = [line.strip()[len("note: "):] for line in out.splitlines() if line.strip().startswith("note: ")]
    assert len(notes) == 4 and "waist_yaw_joint at 0 deg" in notes[0] and "each in several contact chains" in notes[0]
    assert "contact 'r_palm' had 7 free joints for 6 closure rows" in notes[1]
    assert "sample designs reachable" in notes[1]
    keep = notes[-1].split("replace redundancy: auto by ")[1]
    locked = yaml.safe_load(keep)["joints"]["locked"]
    arm = {k: v for k, v in locked.items() if not k.startswith("waist")}
    assert len(locked) == 5 and len(arm) == 2
    right = next(k for k in arm if k.startswith("right_"))
    assert arm["left_" + right[len("right_"):]] == -arm[right]  # the mirror
    auto = load_problem(path)
    frozen_path = problem_copy / "g1-frozen.yaml"
    frozen_path.write_text(path.read_text().replace("redundancy: auto", keep))
    frozen = load_problem(frozen_path)
    assert np.array_equal(auto.ik.q_fix, frozen.ik.q_fix) and np.array_equal(auto.ik.seed_q, frozen.ik.seed_q)
    d = np.array([0.05, 0.70, np.radians(5.0)])
    a, b = auto.evaluate(d), frozen.evaluate(d)
    assert all(np.array_equal(np.asarray(a[k]), np.asarray(b[k])) for k in a)


def test_redundancy_auto_locks_nothing_on_square_chains(problem_copy, capsys):
    from posture_opt.problem.build import load_problem

    path = problem_copy / "paper-case1.yaml"
    plain = load_problem(path)
    path.write_text(path.read_text() + "\nredundancy: auto\n")
    auto = load_problem(path)
    assert auto.ik.auto is not None and auto.ik.auto.locked_rad == {}
    assert np.array_equal(plain.ik.q_fix, auto.ik.q_fix)
    code, out, _ = run_cli(capsys, "validate", path)
    assert code == 0 and "redundancy: auto locked nothing" in out


def test_redundancy_bad_inputs(problem_copy, capsys):
    path = problem_copy / "g1-manual.yaml"
    path.write_text((problem_copy / "g1-push-fixed.yaml").read_text().replace("ik: numerical",
                                                                              "ik: numerical\nredundancy: manual"))
    code, _, err = run_cli(capsys, "validate", path)
    assert code == 2 and "key 'redundancy'" in err and "'auto'" in err and "Traceback" not in err
    path = _g1_auto(problem_copy)
    edit(path, "r_palm: {position_m: [0.34, -0.15, 0.80]", "r_palm: {position_m: [0.94, -0.15, 0.80]")
    code, _, err = run_cli(capsys, "validate", path)
    assert code == 2 and "key 'redundancy'" in err and "contact 'r_palm'" in err and "does not reach" in err


# ---- unreachable messages, validate's initial posture ------------------------------------------------
def test_unreachable_names_the_joint_its_limit_and_the_angle(capsys, problem_copy):
    path = problem_copy / "paper-initial.yaml"
    edit(path, "Px: {lower: 0.0,", "Px: {lower: -0.3,")
    edit(path, "Pz: {lower: 0.6,", "Pz: {lower: 0.4,")
    code, out, err = run_cli(capsys, "evaluate", path, "--pose", "Px=-0.3,Pz=0.4,Ry=0", "--json")
    assert code == 2
    d = json.loads(out)
    reason = next(u["reason"] for u in d["unreachable"] if u["contact"] == "r_sole")
    angle = next(j["angle_deg"] for j in d["joints"] if j["name"] == "r_hip_pitch")
    assert reason == (f"joint 'r_hip_pitch' asked for {angle:.4g} deg, past its upper limit 120 deg by "
                      f"{angle - 120:.4g} deg")
    assert all(j["angle_deg"] is not None for j in d["joints"])  # where the IK stopped
    assert all(j["torque_Nm"] is None for j in d["joints"]) and d["metrics"] is None
    assert "right_leg (r_sole): joint 'r_hip_pitch' asked for" in err


def test_validate_refuses_an_unclosed_initial_posture_numerical(capsys, problem_copy):
    path = problem_copy / "g1-push-fixed.yaml"
    edit(path, "Pz: {lower: 0.64, upper: 0.78, unit: m, initial: 0.72}",
         "Pz: {lower: 0.60, upper: 0.78, unit: m, initial: 0.60}")
    code, out, err = run_cli(capsys, "validate", path)
    assert code == 2 and out == "" and "key 'body_pose.design'" in err and "initial pose" in err
    assert "ankle_pitch_joint' asked for" in err and "past its lower limit -50 deg" in err


# ---- the rotation convention -----------------------------------------------------------------------
def test_rpy_deg_is_refused_by_name(capsys, problem_copy):
    path = problem_copy / "paper-case1.yaml"
    edit(path, "euler_xyz_deg:", "rpy_deg:")
    code, _, err = run_cli(capsys, "validate", path)
    assert code == 2 and "key 'contacts.r_sole.rpy_deg'" in err
    assert "expected euler_xyz_deg (renamed from rpy_deg, same numbers: X-Y-Z Euler angles" in err
    wrapper = problem_copy / "robots" / "g1.yaml"
    edit(wrapper, "euler_xyz_deg: [90, 0, 0]", "rpy_deg: [90, 0, 0]")
    code, _, err = run_cli(capsys, "validate", wrapper)
    assert code == 2 and "key 'contacts[2].rpy_deg'" in err and "expected euler_xyz_deg (renamed" in err


def test_one_convention_for_pose_and_targets(g1_robot):
    """A body turned by (Rx, Ry, Rz) and a target written with the same three numbers are the same
    rotation: R = Rx Ry Rz, scipy's intrinsic 'XYZ' (not URDF's rpy, extrinsic 'xyz')."""
    from scipy.spatial.transform import Rotation

    a = np.radians([20.0, -35.0, 50.0])
    pose = np.concatenate([np.zeros(3), a])
    R_body = np.array(spatial.pose_transform(pose)[:3, :3], float)
    np.testing.assert_allclose(R_body, Rotation.from_euler("XYZ", a).as_matrix(), atol=1e-15)
    assert not np.allclose(R_body, Rotation.from_euler("xyz", a).as_matrix(), atol=1e-3)
    T = placement.contact_frames(g1_robot, pose, ik_numeric.nominal_q(g1_robot))
    T0 = placement.contact_frames(g1_robot, np.zeros(6), ik_numeric.nominal_q(g1_robot))
    for name in T:
        np.testing.assert_allclose(T[name][:3, :3], R_body @ T0[name][:3, :3], atol=1e-12)
    assert math.isclose(placement.euler_xyz_deg(R_body)[1], -35.0, abs_tol=1e-9)


def test_simple_humanoid_wrapper_and_what_inspect_shows_of_its_urdf(capsys):
    """The shipped wrapper's contacts load (mirror-image palms), the waist serves both arms, and the
    URDF's left-side limits sit one joint down the chain from the right's, as its header says."""
    code, out, _ = run_cli(capsys, "inspect", PROBLEMS / "robots" / "simple_humanoid.yaml", "--json")
    assert code == 0
    d = json.loads(out)
    assert [c["name"] for c in d["contacts"]] == ["r_sole", "l_sole", "r_palm", "l_palm"]
    assert d["mass_kg"] == pytest.approx(130.8, abs=1e-9)
    arm = next(c for c in d["chains"] if c["contact"] == "r_palm")
    assert set(arm["shared"]) == {"WAIST_P", "WAIST_R", "CHEST"} and arm["extra"] == 1
    lim = {j["name"]: j["limits_deg"] for j in d["joints"]}
    assert lim["LLEG_KNEE"] == pytest.approx(lim["RLEG_HIP_Y"])
    assert lim["LLEG_HIP_P"] == pytest.approx(lim["RLEG_HIP_R"])
    assert lim["LARM_ELBOW"] == pytest.approx(lim["RARM_SHOULDER_Y"])
