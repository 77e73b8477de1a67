"""URDF in and out (model/urdf.py, posture-opt export-urdf), cross-checked against Pinocchio.

Frames: the project's contact Jacobian is the world-frame geometric one, 6 x n, [linear velocity
of the contact point; angular velocity], both in world axes, over the joints. That is Pinocchio's
``computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)`` of the contact frame (velocity of the frame's
origin and angular velocity, in axes parallel to the world), restricted to the joints' velocity
columns (``idx_v``; the free-flyer's six columns are the base's). Torques tau = sum_c J_c^T F_c,
F_c = [f; m] in the world at the contact point, are the same columns of Pinocchio's J^T F.
Free base: the project's pose (P, X-Y-Z Euler angles) is Pinocchio's free-flyer configuration
(P, quaternion of R = Rx Ry Rz, as (x, y, z, w)). A continuous joint is Pinocchio's 2-coordinate
(cos q, sin q) joint.
"""

import json
import shutil

import casadi as ca
import numpy as np
import pytest

from posture_opt.cli import main
from posture_opt.model import spatial
from posture_opt.model.kinematics import forward_kinematics, jacobian_ad
from posture_opt.model.loading import load_robot

from conftest import PROBLEMS

pin = pytest.importorskip("pinocchio")

N_CONFIGS = 250
TOL = 1e-9


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The paper robot exported by the CLI: (folder, URDF path, wrapper path)."""
    d = tmp_path_factory.mktemp("export")
    code = main(["export-urdf", str(PROBLEMS / "robots" / "humanoid18.yaml"), "--out", str(d / "h.urdf"),
                 "--wrapper", str(d / "h.yaml")])
    assert code == 0
    return d, d / "h.urdf", d / "h.yaml"


def random_pose(rng):
    return np.concatenate([rng.uniform(-0.5, 0.5, 3), rng.uniform(-np.pi, np.pi, 3)])


def pin_configuration(model, robot, pose, q):
    """Pinocchio's q for the project's (pose, q): free-flyer (P, quaternion xyzw), then the joints."""
    x = pin.neutral(model)
    x[:3] = pose[:3]
    x[3:7] = pin.Quaternion(spatial.euler_xyz_np(*pose[3:])).coeffs()
    for j in robot.joints:
        jm = model.joints[model.getJointId(j.name)]
        if jm.nq == 2:  # continuous: (cos, sin)
            x[jm.idx_q:jm.idx_q + 2] = np.cos(q[j.index]), np.sin(q[j.index])
        else:
            x[jm.idx_q] = q[j.index]
    return x


def velocity_columns(model, robot):
    return [model.joints[model.getJointId(j.name)].idx_v for j in robot.joints]


def compare_with_pinocchio(model, robot, frame_ids, fk, jac, torque_map, rng, n=N_CONFIGS, com=None, g_world=None):
    """Max |error| of FK (4x4), Jacobians and torques over n random configurations (free base pose,
    every joint in [-pi, pi]). With ``g_world`` (and the project's ``com`` Function): the torques
    include Pinocchio's generalized gravity (its joint rows: a base held at the pose), and the gravity
    torques alone and the whole-body COM are compared too (tests/test_gravity.py)."""
    gravity = g_world is not None
    if gravity:
        model.gravity.linear = np.asarray(g_world, float)
    data = model.createData()
    cols = velocity_columns(model, robot)
    worst = dict.fromkeys(("fk", "jacobian", "torque") + (("gravity", "com") if gravity else ()), 0.0)
    for _ in range(n):
        pose = random_pose(rng)
        q = rng.uniform(-np.pi, np.pi, robot.n_joints)
        W = rng.uniform(-100, 100, (6, len(frame_ids)))
        x = pin_configuration(model, robot, pose, q)
        pin.forwardKinematics(model, data, x)
        pin.updateFramePlacements(model, data)
        G = pin.computeGeneralizedGravity(model, data, x) if gravity else None
        tau_pin = -G.copy() if gravity else np.zeros(model.nv)
        Ts, Js = fk(pose, q), jac(pose, q)
        for k, fid in enumerate(frame_ids):
            worst["fk"] = max(worst["fk"], np.abs(np.array(Ts[k]) - data.oMf[fid].homogeneous).max())
            J_pin = pin.computeFrameJacobian(model, data, x, fid, pin.LOCAL_WORLD_ALIGNED)
            worst["jacobian"] = max(worst["jacobian"], np.abs(np.array(Js[k]) - J_pin[:, cols]).max())
            tau_pin += J_pin.T @ W[:, k]
        tau = np.array(torque_map(pose, q, W)).ravel()
        worst["torque"] = max(worst["torque"], np.abs(tau - tau_pin[cols]).max())
        if gravity:
            tau_g = np.array(torque_map(pose, q, np.zeros_like(W))).ravel()
            worst["gravity"] = max(worst["gravity"], np.abs(tau_g + G[cols]).max())
            com_pin = pin.centerOfMass(model, data, x)
            worst["com"] = max(worst["com"], np.abs(np.array(com(pose, q)).ravel() - com_pin).max())
    return worst


# ---- the exported paper robot in Pinocchio against the project's Functions ------------------------------
def test_exported_paper_robot_matches_pinocchio(exported, initial_problem):
    _, urdf_path, _ = exported
    robot = initial_problem.robot
    model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
    assert model.nv == 6 + robot.n_joints
    np.testing.assert_array_equal(model.effortLimit[velocity_columns(model, robot)], robot.torque_max_Nm)
    for j in robot.joints:
        jm = model.joints[model.getJointId(j.name)]
        if j.limits_rad is not None:
            assert (model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]) == j.limits_rad
    frame_ids = [model.getFrameId(c.name) for c in robot.contacts]
    assert all(fid < model.nframes for fid in frame_ids)
    f = initial_problem.f
    worst = compare_with_pinocchio(model, robot, frame_ids, f("fk"), f("jacobians"), f("torque_map"),
                                   np.random.default_rng(10))
    print(f"paper robot vs Pinocchio over {N_CONFIGS} configurations: {worst}")
    assert max(worst.values()) < TOL, worst


# ---- a general URDF (rotated origins, any axes, fixed joints, continuous) in and against Pinocchio -----
def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_urdf(rng) -> tuple[str, list]:
    """A 3-limb tree with rotated origins, random axes, fixed joints inside the limbs and a world
    root on a fixed joint; returns (URDF text, contacts as wrapper items)."""
    f = " ".join
    out = ['<?xml version="1.0"?>', '<robot name="random">', '<link name="world"/>',
           '<link name="pelvis"><inertial><origin xyz="0 0 0.05"/><mass value="3.0"/>'
           '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>',
           '<joint name="world_pelvis" type="fixed"><parent link="world"/><child link="pelvis"/></joint>']
    contacts = []
    for limb in range(3):
        parent = "pelvis"
        for k in range(4):
            link = f"l{limb}_{k}"
            fixed = k == 2
            xyz = f(repr(float(x)) for x in rng.uniform(-0.3, 0.3, 3))
            rpy = f(repr(float(x)) for x in rng.uniform(-np.pi, np.pi, 3))
            kind = "fixed" if fixed else ("continuous" if k == 1 else "revolute")
            out.append(f'<link name="{link}"><inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="1.5"/>'
                       '<inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>')
            j = f'<joint name="j{limb}_{k}" type="{kind}"><parent link="{parent}"/><child link="{link}"/>' \
                f'<origin xyz="{xyz}" rpy="{rpy}"/>'
            if not fixed:
                j += f'<axis xyz="{f(repr(float(x)) for x in _unit(rng))}"/><limit lower="-3" upper="3" effort="50" ' \
                     'velocity="1"/>'
            out.append(j + "</joint>")
            parent = link
        # one contact on the last (moving) link, one on the fixed link inside the limb
        for on in (f"l{limb}_3", f"l{limb}_2"):
            contacts.append({"name": f"c_{on}", "limb": f"limb{limb}", "kind": "palm", "parent": on,
                             "origin_m": rng.uniform(-0.2, 0.2, 3).tolist(),
                             "euler_xyz_deg": rng.uniform(-170, 170, 3).tolist()})
    return "\n".join(out + ["</robot>"]) + "\n", contacts


def write_wrapper(folder, urdf_text, contacts, name="r.yaml", base="pelvis"):
    import yaml

    (folder / "r.urdf").write_text(urdf_text)
    doc = {"urdf": "r.urdf", "contacts": contacts}
    if base:
        doc["base"] = base
    (folder / name).write_text(yaml.safe_dump(doc, sort_keys=False))
    return folder / name


@pytest.mark.parametrize("seed", [0, 1, 2], ids=lambda s: f"seed{s}")
def test_general_urdf_matches_pinocchio(tmp_path, seed):
    rng = np.random.default_rng(seed)
    text, contacts = random_urdf(rng)
    robot = load_robot(write_wrapper(tmp_path, text, contacts), planar_ik=False)
    assert robot.n_joints == 9 and robot.base == "pelvis" and any(j.rotates_origin for j in robot.joints)
    assert len(robot.links) == 13 and robot.mass_kg == pytest.approx(3.0 + 12 * 1.5)
    pose, q = ca.SX.sym("pose", 6), ca.SX.sym("q", robot.n_joints)
    frames = forward_kinematics(robot, pose, q)
    names = [c.name for c in robot.contacts]
    W = ca.SX.sym("W", 6, len(names))
    jac = [jacobian_ad(robot, frames, c, q) for c in names]
    fk = ca.Function("fk", [pose, q], [frames.T_world_contact[c] for c in names])
    jf = ca.Function("jacobians", [pose, q], jac)
    tm = ca.Function("torque_map", [pose, q, W], [sum(ca.mtimes(J.T, W[:, k]) for k, J in enumerate(jac))])

    model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    frame_ids = []
    for c in contacts:  # the wrapper's contact frames, added to Pinocchio's model on their links
        link = model.frames[model.getFrameId(c["parent"])]
        R = spatial.euler_xyz_np(*np.radians(c["euler_xyz_deg"]))
        placement = link.placement * pin.SE3(R, np.array(c["origin_m"]))
        frame_ids.append(model.addFrame(pin.Frame(c["name"], link.parentJoint, placement, pin.OP_FRAME)))
    worst = compare_with_pinocchio(model, robot, frame_ids, fk, jf, tm, rng, n=80)
    print(f"random URDF (seed {seed}) vs Pinocchio over 80 configurations: {worst}")
    assert max(worst.values()) < TOL, worst

    # masses: Pinocchio merges the fixed link into its parent body; compare per body (mass, first moment)
    for j in robot.joints:
        inertia = model.inertias[model.getJointId(j.name)]
        mine = [lk for lk in robot.links if lk.body == j.name]
        assert sum(lk.mass_kg for lk in mine) == pytest.approx(inertia.mass, abs=1e-12)
        first = sum(lk.mass_kg * lk.com_m for lk in mine)
        np.testing.assert_allclose(first, inertia.mass * inertia.lever, atol=1e-12)


def test_continuous_joint_has_no_position_limits(tmp_path):
    text, contacts = random_urdf(np.random.default_rng(4))
    robot = load_robot(write_wrapper(tmp_path, text, contacts), planar_ik=False)
    assert robot.joint("j0_1").limits_rad is None and robot.joint("j0_0").limits_rad == (-3.0, 3.0)
    assert robot.joint("j0_0").torque_max_Nm == 50.0


# ---- the paper robot from its URDF: Table 2 and the paper cases, to the last bit ------------------------
def test_committed_urdf_is_the_export(exported):
    _, urdf_path, wrapper = exported
    assert (PROBLEMS / "robots" / "humanoid18.urdf").read_text() == urdf_path.read_text()
    committed = (PROBLEMS / "robots" / "humanoid18-urdf.yaml").read_text()
    assert committed == wrapper.read_text().replace("urdf: h.urdf", "urdf: humanoid18.urdf")


def urdf_copy(problem_folder, name):
    path = problem_folder / f"{name}-urdf.yaml"
    text = (problem_folder / f"{name}.yaml").read_text()
    assert "robot: robots/humanoid18.yaml" in text
    path.write_text(text.replace("robot: robots/humanoid18.yaml", "robot: robots/humanoid18-urdf.yaml"))
    return path


def test_table2_from_the_urdf_robot(capsys, problem_copy):
    code, yaml_out, _ = run_cli(capsys, "evaluate", problem_copy / "paper-initial.yaml", "--json")
    assert code == 0
    code, urdf_out, _ = run_cli(capsys, "evaluate", urdf_copy(problem_copy, "paper-initial"), "--json")
    assert code == 0
    a, b = json.loads(yaml_out), json.loads(urdf_out)
    for ja, jb in zip(a["joints"], b["joints"]):
        assert ja["name"] == jb["name"] and ja["torque_max_Nm"] == jb["torque_max_Nm"]
        assert abs(ja["angle_deg"] - jb["angle_deg"]) <= 1e-12 and abs(ja["torque_Nm"] - jb["torque_Nm"]) <= 1e-12
    for k in a["metrics"]:
        assert abs(a["metrics"][k] - b["metrics"][k]) <= 1e-12
    assert round(b["metrics"]["sum_torque_Nm"], 4) == 142.8187
    assert yaml_out == urdf_out  # in fact bit for bit


@pytest.mark.parametrize("name", ["paper-case1", "paper-case2", "paper-case3"])
def test_paper_cases_with_the_urdf_robot(problem_copy, name):
    from posture_opt.problem.build import load_problem

    yaml_p = load_problem(problem_copy / f"{name}.yaml")
    urdf_p = load_problem(urdf_copy(problem_copy, name))
    assert urdf_p.robot.urdf_path is not None and yaml_p.robot.urdf_path is None
    D = np.random.default_rng(11).uniform(yaml_p.lower, yaml_p.upper, size=(1000, yaml_p.n_design))
    a, b = yaml_p.evaluate_batch(D), urdf_p.evaluate_batch(D)
    assert set(a) == set(b)
    for key in a:
        np.testing.assert_allclose(b[key], a[key], rtol=0, atol=1e-12, equal_nan=True, err_msg=key)


# ---- bad URDFs and wrappers: one InputError with file and element, exit 2 through validate -------------
GOOD = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper"/>
  <link name="lower"/>
  <link name="hand"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="0" upper="2.5" effort="40" velocity="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="lower"/><child link="hand"/>
    <origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="30" velocity="1"/></joint>
</robot>
"""
WRAPPER = "urdf: arm.urdf\ncontacts:\n  - {name: palm, limb: arm, kind: palm, parent: hand, length_m: 0.1}\n"

BAD = [
    # id, replace in the URDF (old, new) or None, replace in the wrapper or None, message fragments
    ("missing-urdf", None, ("urdf: arm.urdf", "urdf: nope.urdf"), ["w.yaml:1:", "key 'urdf'", "does not exist"]),
    ("xml-error", ("</robot>", ""), None, ["arm.urdf:", "well-formed XML"]),
    ("parent-link-missing", ('<parent link="upper"/>', '<parent link="uper"/>'), None,
     ["arm.urdf:9:", 'joint[@name="elbow"]/parent/@link', "'uper', which does not exist"]),
    ("contact-on-missing-link", None, ("parent: hand", "parent: paw"),
     ["w.yaml:3:", "contacts[0].parent", "'paw', which is not a link of arm.urdf"]),
    ("prismatic", ('name="elbow" type="revolute"', 'name="elbow" type="prismatic"'), None,
     ["arm.urdf:9:", 'joint[@name="elbow"]', "revolute, continuous or fixed", "prismatic"]),
    ("floating-inside", ('name="elbow" type="revolute"', 'name="elbow" type="floating"'), None,
     ['joint[@name="elbow"]', "floating"]),
    ("no-effort", ('effort="40" ', ""), None, ['joint[@name="elbow"]', "torque limit", "effort None"]),
    ("revolute-without-limits", ('lower="0" upper="2.5" ', ""), None, ['joint[@name="elbow"]', "lower <= upper"]),
    ("bad-number", ('xyz="0 0 -0.3"/><axis', 'xyz="0 0 oops"/><axis'), None,
     ["arm.urdf:10:", 'joint[@name="elbow"]/origin/@xyz', "three finite numbers"]),
    ("not-a-robot", ("<robot name=\"arm\">", "<robt name=\"arm\">"), None, ["arm.urdf:", "well-formed XML"]),
    ("duplicate-link", ('<link name="hand"/>', '<link name="hand"/><link name="hand"/>'), None,
     ['link[@name="hand"]', "used once"]),
    ("unknown-wrapper-key", None, ("urdf: arm.urdf", "urdf: arm.urdf\nmeshes: yes"), ["w.yaml:2:", "meshes"]),
    ("base-missing", None, ("urdf: arm.urdf", "urdf: arm.urdf\nbase: pelvis"), ["w.yaml:2:", "key 'base'"]),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_urdf_is_one_clear_error(tmp_path, capsys, case):
    _, urdf_edit, wrapper_edit, fragments = case
    urdf, wrapper = GOOD, WRAPPER
    if urdf_edit:
        assert urdf_edit[0] in urdf
        urdf = urdf.replace(urdf_edit[0], urdf_edit[1], 1)
    if wrapper_edit:
        wrapper = wrapper.replace(*wrapper_edit)
    (tmp_path / "arm.urdf").write_text(urdf)
    (tmp_path / "w.yaml").write_text(wrapper)
    code, _, err = run_cli(capsys, "validate", tmp_path / "w.yaml")
    assert code == 2 and "Traceback" not in err
    first = err.splitlines()[0]
    for fragment in fragments:
        assert fragment in first, (fragment, first)


def test_good_arm_validates_and_plans(tmp_path, capsys):
    (tmp_path / "arm.urdf").write_text(GOOD)
    (tmp_path / "w.yaml").write_text(WRAPPER)
    code, out, _ = run_cli(capsys, "validate", tmp_path / "w.yaml")
    assert code == 0 and "ok (robot)" in out
    robot = load_robot(tmp_path / "w.yaml")
    assert [j.number for j in robot.joints] == [1, 2, 3] and robot.contact("palm").chain == (0, 1, 2)


def test_rotated_origin_arm_validates(tmp_path, capsys):
    """A rotated joint origin is outside the planar IK, not outside the tool: problems on such a
    robot take the numerical IK (tests/test_ik_numeric.py)."""
    rotated = GOOD.replace('<origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="0"',
                           '<origin xyz="0 0 -0.3" rpy="0.1 0 0"/><axis xyz="0 1 0"/><limit lower="0"', 1)
    assert rotated != GOOD
    (tmp_path / "arm.urdf").write_text(rotated)
    (tmp_path / "w.yaml").write_text(WRAPPER)
    code, out, _ = run_cli(capsys, "validate", tmp_path / "w.yaml")
    assert code == 0 and "ok (robot)" in out
    assert load_robot(tmp_path / "w.yaml").joint("elbow").rotates_origin


def test_problem_naming_a_bare_urdf_says_to_wrap_it(problem_copy, capsys):
    shutil.copy(problem_copy / "robots" / "humanoid18.urdf", problem_copy / "robots" / "bare.urdf")
    path = problem_copy / "bare.yaml"
    path.write_text((problem_copy / "paper-initial.yaml").read_text().replace("robots/humanoid18.yaml",
                                                                              "robots/bare.urdf"))
    code, _, err = run_cli(capsys, "evaluate", path)
    assert code == 2 and "bare.urdf" in err and "wrapper YAML" in err and "Traceback" not in err


def test_wrapper_on_a_world_link_drops_it(tmp_path):
    text, contacts = random_urdf(np.random.default_rng(5))
    with_base = load_robot(write_wrapper(tmp_path, text, contacts), planar_ik=False)
    bad = write_wrapper(tmp_path, text, contacts, name="root.yaml", base=None)  # root 'world' as the base
    from_root = load_robot(bad, planar_ik=False)
    assert from_root.base == "world" and with_base.base == "pelvis"
    assert [j.parent for j in from_root.joints if j.parent in ("world", "pelvis")] == ["world"] * 3


def test_export_cli_writes_what_pinocchio_reads(exported):
    _, urdf_path, wrapper = exported
    text = urdf_path.read_text()
    assert text.startswith('<?xml version="1.0"?>') and "package://" not in text
    model = pin.buildModelFromUrdf(str(urdf_path))
    assert model.nv == 18 and sum(1 for f in model.frames if f.name in ("r_sole", "l_sole", "r_palm", "l_palm")) == 4
    assert "urdf: h.urdf" in wrapper.read_text()


def test_every_bad_joint_at_once(tmp_path, capsys):
    urdf = GOOD.replace('<parent link="upper"/>', '<parent link="uper"/>').replace('effort="30" ', 'effort="x" ')
    (tmp_path / "arm.urdf").write_text(urdf)
    (tmp_path / "w.yaml").write_text(WRAPPER)
    code, _, err = run_cli(capsys, "validate", tmp_path / "w.yaml")
    assert code == 2
    assert "'uper', which does not exist" in err and 'joint[@name="wrist"]/limit/@effort' in err


def test_euler_and_rpy_conversions_round_trip():
    rng = np.random.default_rng(14)
    for k in range(500):
        a = rng.uniform(-np.pi, np.pi, 3)
        if k % 10 == 0:
            a[1] = np.pi / 2 * rng.choice([-1, 1])  # gimbal lock
        R = spatial.euler_xyz_np(*a)
        np.testing.assert_allclose(R, np.array(spatial.euler_xyz(*a)), atol=1e-15)
        np.testing.assert_allclose(spatial.euler_xyz_np(*spatial.euler_xyz_from_matrix_np(R)), R, atol=1e-14)
        R = spatial.rpy_urdf_np(*a)
        np.testing.assert_allclose(spatial.rpy_urdf_np(*spatial.rpy_urdf_from_matrix_np(R)), R, atol=1e-14)
    # URDF's rpy is about fixed axes (Rz Ry Rx); the project's Euler angles about moving ones (Rx Ry Rz)
    np.testing.assert_allclose(spatial.rpy_urdf_np(0.1, 0.2, 0.3),
                               spatial.euler_xyz_np(0, 0, 0.3) @ spatial.euler_xyz_np(0, 0.2, 0)
                               @ spatial.euler_xyz_np(0.1, 0, 0), atol=1e-15)


def test_export_round_trip_is_the_same_robot(exported):
    yaml_robot = load_robot(PROBLEMS / "robots" / "humanoid18.yaml")
    urdf_robot = load_robot(exported[2])
    assert urdf_robot.urdf_path == exported[1] and urdf_robot.links == ()
    for a, b in zip(yaml_robot.joints, urdf_robot.joints, strict=True):
        assert (a.index, a.number, a.name, a.parent, a.torque_max_Nm, a.limits_rad) == \
               (b.index, b.number, b.name, b.parent, b.torque_max_Nm, b.limits_rad)
        assert np.array_equal(a.offset_m, b.offset_m) and np.array_equal(a.axis, b.axis) and not b.rotates_origin
    for a, b in zip(yaml_robot.contacts, urdf_robot.contacts, strict=True):
        assert (a.name, a.limb, a.kind, a.parent, a.chain, a.support_length_m, a.support_width_m) == \
               (b.name, b.limb, b.kind, b.parent, b.chain, b.support_length_m, b.support_width_m)
        for x, y in ((a.offset_m, b.offset_m), (a.R_link_contact, b.R_link_contact),
                     (a.rpy_link_contact_rad, b.rpy_link_contact_rad)):
            assert np.array_equal(x, y)
