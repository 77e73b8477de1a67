"""The symbolic model: Table 2, Jacobians, IK closure, batch evaluation, cross-checked
against independent numpy computations."""

import casadi as ca
import numpy as np
import pytest
import yaml

from posture_opt.model.kinematics import forward_kinematics, jacobian_geometric
from posture_opt.problem.views import posture_summary

from conftest import PROBLEMS

# MODEL.md, Table 2 (the reproduction target): angle [deg], torque [Nm] by joint number
TABLE2 = {
    3: (14.6965, 30.5000), 4: (-48.3177, -0.2621), 5: (33.6212, 8.0000),
    9: (-33.6212, -57.5000), 10: (48.3177, -15.9292), 11: (-14.6965, -8.0000),
    13: (45.0, -11.3137), 14: (45.0, 0.0), 15: (0.0, 0.0),
    16: (-45.0, 11.3137), 17: (-45.0, 0.0), 18: (0.0, 0.0),
    1: (0, 0), 2: (0, 0), 6: (0, 0), 7: (0, 0), 8: (0, 0), 12: (0, 0),
}


def test_table2_angles_and_torques(initial_problem):
    s = posture_summary(initial_problem, initial_problem.initial_design)
    assert s["ik_ok"]
    for j in s["joints"]:
        angle, torque = TABLE2[j["number"]]
        assert j["angle_deg"] == pytest.approx(angle, abs=1e-3), j["name"]
        assert j["torque_Nm"] == pytest.approx(torque, abs=1e-3), j["name"]


def test_table2_metrics(initial_problem):
    m = posture_summary(initial_problem, initial_problem.initial_design)["metrics"]
    assert round(m["sum_torque_Nm"], 4) == 142.8187
    assert round(m["sum_torque_ratio_pct"], 2) == 101.05
    assert round(m["min_remaining_torque_Nm"], 2) == 46.49
    assert round(m["sum_deviation"], 4) == 0.1459


def test_reference_block_matches_model(initial_problem):
    ref = initial_problem.reference
    s = posture_summary(initial_problem, initial_problem.initial_design)
    for j in s["joints"]:
        assert j["angle_deg"] == pytest.approx(ref.joint_angles_deg[j["number"]], abs=1e-3)
        assert j["torque_Nm"] == pytest.approx(ref.joint_torques_Nm[j["number"]], abs=1e-3)


def random_reachable_designs(problem, n, seed):
    rng = np.random.default_rng(seed)
    D = rng.uniform(problem.lower, problem.upper, size=(4 * n, problem.n_design))
    ev = problem.evaluate_batch(D)
    ok = problem.violations(ev).kinematic_ok
    assert ok.sum() >= n, "too few reachable poses in the box"
    return D[ok][:n]


# ---- an independent numpy forward kinematics, written from MODEL.md's geometry -----------
def _rot(axis, a):
    axis = np.asarray(axis, float)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def numpy_fk(robot_yaml, pose, q):
    """World position of every contact, walking the YAML tree directly."""
    spec = yaml.safe_load(open(robot_yaml))
    joints = {j["name"]: j for j in spec["joints"]}
    Rx, Ry, Rz = pose[3:]
    R_body = _rot([1, 0, 0], Rx) @ _rot([0, 1, 0], Ry) @ _rot([0, 0, 1], Rz)

    def frame(name):
        if name == spec["base"]:
            return R_body, np.asarray(pose[:3], float)
        j = joints[name]
        R_p, p_p = frame(j["parent"])
        off = j.get("origin_m") or [0, 0, -j["length_m"]]
        p = p_p + R_p @ np.asarray(off, float)
        return R_p @ _rot(j["axis"], q[j["number"] - 1]), p

    out = {}
    for c in spec["contacts"]:
        R, p = frame(c["parent"])
        off = c.get("origin_m") or [0, 0, -c["length_m"]]
        out[c["name"]] = p + R @ np.asarray(off, float)
    return out


def test_fk_matches_independent_numpy(initial_problem):
    rng = np.random.default_rng(1)
    robot_yaml = PROBLEMS / "robots" / "humanoid18.yaml"
    for _ in range(20):
        pose = np.concatenate([rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.5, 0.5, 3)])
        q = rng.uniform(-1.5, 1.5, 18)
        Ts = initial_problem.f("fk")(pose, q)
        ref = numpy_fk(robot_yaml, pose, q)
        for c, T in zip(initial_problem.robot.contacts, Ts):
            np.testing.assert_allclose(np.array(T)[:3, 3], ref[c.name], atol=1e-12)


def test_ad_jacobian_equals_geometric_columns(initial_problem):
    """At random general configurations (any pose, any q), AD == z_i x (p_e - p_i), z_i."""
    robot = initial_problem.robot
    pose = ca.SX.sym("pose", 6)
    q = ca.SX.sym("q", robot.n_joints)
    frames = forward_kinematics(robot, pose, q)
    geo = ca.Function("geo", [pose, q], [jacobian_geometric(robot, frames, c.name) for c in robot.contacts])
    ad = initial_problem.f("jacobians")
    rng = np.random.default_rng(2)
    for _ in range(50):
        p = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.uniform(-np.pi, np.pi, 3)])
        qq = rng.uniform(-np.pi, np.pi, robot.n_joints)
        for J_ad, J_geo in zip(ad(p, qq), geo(p, qq)):
            np.testing.assert_allclose(np.array(J_ad), np.array(J_geo), atol=1e-12)


def test_jacobian_against_finite_differences(initial_problem):
    rng = np.random.default_rng(3)
    fk = initial_problem.f("fk")
    for _ in range(5):
        p = rng.uniform(-0.3, 0.3, 6)
        qq = rng.uniform(-1.0, 1.0, 18)
        Js = initial_problem.f("jacobians")(p, qq)
        h = 1e-6
        for k, J in enumerate(Js):
            J = np.array(J)
            for i in range(18):
                dq = np.zeros(18)
                dq[i] = h
                dp = (np.array(fk(p, qq + dq)[k])[:3, 3] - np.array(fk(p, qq - dq)[k])[:3, 3]) / (2 * h)
                np.testing.assert_allclose(J[:3, i], dp, atol=1e-7)


@pytest.mark.parametrize("name", ["paper-initial", "paper-case1", "paper-case3"])
def test_fk_of_ik_closes_every_contact(name):
    from posture_opt.problem.build import load_problem

    problem = load_problem(PROBLEMS / f"{name}.yaml")
    D = random_reachable_designs(problem, 200, seed=4)
    for d in D:
        ev = problem.evaluate(d)
        res = np.array(problem.f("closure")(ev["pose"], ev["q"])).ravel()
        assert np.max(np.abs(res)) < 1e-9


def test_batch_equals_single(initial_problem):
    rng = np.random.default_rng(5)
    D = rng.uniform(initial_problem.lower, initial_problem.upper, size=(257, 3))
    batch = initial_problem.evaluate_batch(D)
    for i in range(0, 257, 16):
        one = initial_problem.evaluate(D[i])
        for key, val in one.items():
            np.testing.assert_allclose(batch[key][i], val, rtol=0, atol=0, equal_nan=True, err_msg=key)


def test_torques_are_jacobian_transpose_wrench(initial_problem):
    """tau = sum_c J_c^T w_c, recomputed with numpy from the Jacobians."""
    D = random_reachable_designs(initial_problem, 10, seed=6)
    for d in D:
        ev = initial_problem.evaluate(d)
        Js = initial_problem.f("jacobians")(ev["pose"], ev["q"])
        W = initial_problem.wrenches
        tau = sum(np.array(J).T @ W[:, k] for k, J in enumerate(Js))
        np.testing.assert_allclose(ev["tau_Nm"], tau, atol=1e-12)


def test_unreachable_pose_reported_not_nan(initial_problem):
    # body far back and low, leaning back: the palms cannot be reached
    s = posture_summary(initial_problem, np.array([0.0, 0.8, np.radians(-15)]))
    assert not s["ik_ok"]
    assert {u["limb"] for u in s["unreachable"]} >= {"right_arm", "left_arm"}
    assert s["metrics"] is None and all(j["torque_Nm"] is None for j in s["joints"])


def test_planar_forces_leave_roll_and_yaw_joints_unloaded(initial_problem):
    D = random_reachable_designs(initial_problem, 50, seed=7)
    ev = initial_problem.evaluate_batch(D)
    for idx in (0, 1, 5, 6, 7, 11):
        assert np.all(np.abs(ev["tau_Nm"][:, idx]) < 1e-12)


def test_undeclared_torque_limits_are_not_constraints(problem_copy):
    """Without torque_limits in the problem's constraints, torque excess is no violation."""
    from posture_opt.backends.base import violation_at
    from posture_opt.problem.build import load_problem

    path = problem_copy / "paper-initial.yaml"
    text = path.read_text()
    # forces x10: the initial posture then exceeds several limits
    text = text.replace("force_N: [80, 0, 180]", "force_N: [800, 0, 1800]").replace("force_N: [-80, 0, 0]",
                                                                                     "force_N: [-800, 0, 0]")
    path.write_text(text)
    with_limits = load_problem(path)
    ev = with_limits.evaluate(with_limits.initial_design)
    v = with_limits.violations(ev)
    assert v.as_dict()["torque_limits"] > 0 and not v.feasible[0]
    assert violation_at(with_limits, with_limits.initial_design)["max_violation"] > 1
    path.write_text(text.replace("constraints: [torque_limits, ik_exists]", "constraints: [ik_exists]"))
    without = load_problem(path)
    ev2 = without.evaluate(without.initial_design)
    assert "torque_limits" not in without.violations(ev2).as_dict() and without.feasible(ev2)[0]
    assert without.feasible(without.evaluate_q(without.initial_design, ev2["q"]))[0]
    np.testing.assert_array_equal(ev2["tau_Nm"], ev["tau_Nm"])
    assert violation_at(without, without.initial_design)["max_violation"] < 1e-12


# ---- joints with a fixed rotation R_parent_joint (URDF origins): the YAML robot's numbers unchanged --------
# Table 2 as the model computed it before joints could be rotated (float.hex of q and tau at the initial pose)
TABLE2_Q_HEX = ['0x0.0p+0', '0x0.0p+0', '0x1.06a89c8de95ecp-2', '-0x1.afc558afce35bp-1', '0x1.2c710a68d9865p-1',
                '0x0.0p+0', '0x0.0p+0', '0x0.0p+0', '-0x1.2c710a68d9864p-1', '0x1.afc558afce35bp-1',
                '-0x1.06a89c8de95eep-2', '0x0.0p+0', '0x1.921fb541feacep-1', '0x1.921fb549bb685p-1',
                '-0x1.9a39200000000p-32', '-0x1.921fb541feacep-1', '-0x1.921fb549bb685p-1', '0x1.9a39200000000p-32']
TABLE2_TAU_HEX = ['0x0.0p+0', '0x0.0p+0', '0x1.e7ffffffffffep+4', '-0x1.0c6a2aa387040p-2', '0x1.0000000000000p+3',
                  '0x0.0p+0', '0x0.0p+0', '0x0.0p+0', '-0x1.cbffffffffffep+5', '-0x1.fdbc09558691ap+3',
                  '-0x1.ffffffffffffep+2', '0x0.0p+0', '-0x1.6a09e6665983cp+3', '0x1.9a39140000000p-28',
                  '-0x1.0000000000000p-50', '0x1.6a09e6665983cp+3', '-0x1.9a39140000000p-28', '0x1.0000000000000p-50']


def test_table2_bit_identical_to_before_rotations(initial_problem):
    ev = initial_problem.evaluate(initial_problem.initial_design)
    assert [float(x).hex() for x in np.ravel(ev["q"])] == TABLE2_Q_HEX
    assert [float(x).hex() for x in np.ravel(ev["tau_Nm"])] == TABLE2_TAU_HEX
    assert not any(j.rotates_origin for j in initial_problem.robot.joints)


def _fk_translation_only(robot, pose, q):
    """forward_kinematics as it was before R_parent_joint (a frozen copy): contact frames only,
    each joint's world frame found by walking its parent chain (memoized), not in one pass."""
    from posture_opt.model import spatial

    by_name = {j.name: j for j in robot.joints}
    T_world = {robot.base: spatial.pose_transform(pose)}

    def frame(name):
        if name not in T_world:
            j = by_name[name]
            T_at = ca.mtimes(frame(j.parent), spatial.translation(j.offset_m))
            T_rot = spatial.homogeneous(spatial.rot_axis(j.axis, q[j.index]), ca.DM.zeros(3, 1))
            T_world[name] = ca.mtimes(T_at, T_rot)
        return T_world[name]

    return [ca.mtimes(frame(c.parent), spatial.homogeneous(ca.DM(c.R_link_contact), ca.DM(c.offset_m)))
            for c in robot.contacts]


def test_fk_bit_identical_to_the_translation_only_code(initial_problem):
    robot = initial_problem.robot
    pose, q = ca.SX.sym("pose", 6), ca.SX.sym("q", robot.n_joints)
    before = ca.Function("before", [pose, q], _fk_translation_only(robot, pose, q))
    now = initial_problem.f("fk")
    rng = np.random.default_rng(12)
    for _ in range(200):
        p = np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-np.pi, np.pi, 3)])
        qq = rng.uniform(-np.pi, np.pi, robot.n_joints)
        for a, b in zip(before(p, qq), now(p, qq)):
            np.testing.assert_array_equal(np.array(a), np.array(b))


def test_rotated_joint_origin_in_fk():
    """A joint frame rotated in its parent: T = T_parent [R, offset] Rot(axis, q), against numpy."""
    import dataclasses

    from posture_opt.model import spatial
    from posture_opt.model.loading import load_robot

    robot = load_robot(PROBLEMS / "robots" / "humanoid18.yaml")
    R = spatial.euler_xyz_np(0.3, -0.2, 0.5)
    joints = list(robot.joints)
    joints[12] = dataclasses.replace(joints[12], R_parent_joint=R)  # the right shoulder
    rotated = dataclasses.replace(robot, joints=tuple(joints))
    pose, q = ca.SX.sym("pose", 6), ca.SX.sym("q", 18)
    fk = ca.Function("fk", [pose, q], [forward_kinematics(rotated, pose, q).T_world_contact["r_palm"]])
    rng = np.random.default_rng(13)
    for _ in range(20):
        p = np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-np.pi, np.pi, 3)])
        qq = rng.uniform(-np.pi, np.pi, 18)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = spatial.euler_xyz_np(*p[3:]), p[:3]
        for i, Rj in ((12, R), (13, np.eye(3)), (14, np.eye(3))):
            j = rotated.joints[i]
            A = np.eye(4)
            A[:3, :3], A[:3, 3] = Rj @ _rot(j.axis, qq[i]), j.offset_m
            T = T @ A
        c = rotated.contact("r_palm")
        T = T @ np.block([[c.R_link_contact, c.offset_m[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]])
        np.testing.assert_allclose(np.array(fk(p, qq)), T, atol=1e-13)
