"""Gravity (model/gravity.py, the problem key ``gravity``) against Pinocchio, on the paper robot with
masses added and on the Unitree G1 of example-robot-data (problems/robots/g1.yaml).

Signs: the project's torques are those the forces ON the robot load the joints with, tau =
sum_c J_c^T w_c + sum_k J_k^T m_k g (tests/test_urdf.py for the contact part). Pinocchio's
generalized gravity G(q) = rnea(q, 0, 0) is the torque that holds the weights, so the project's
tau = sum_c J_c^T w_c - G(q) on the joints' velocity columns. With a free-flyer base at zero
velocity and acceleration, rnea's joint rows are those of the base held fixed at its pose (the
base's six rows are the wrench that would hold it): exactly the project's model, whose body pose
is given. The whole-body COM is pin.centerOfMass.
"""

import casadi as ca
import numpy as np
import pytest
import yaml

from posture_opt.cli import main
from posture_opt.errors import InputError
from posture_opt.model import gravity, spatial
from posture_opt.model.kinematics import forward_kinematics, jacobian_ad
from posture_opt.model.loading import load_robot
from posture_opt.problem.build import load_problem

from conftest import PROBLEMS
from test_urdf import N_CONFIGS, TOL, compare_with_pinocchio, pin_configuration, velocity_columns

pin = pytest.importorskip("pinocchio")

G1_WRAPPER = PROBLEMS / "robots" / "g1.yaml"


def with_masses(robot_yaml, out, rng):
    """The YAML robot with a mass and an off-axis centre of mass on every joint's link and on the base."""
    doc = yaml.safe_load(robot_yaml.read_text())
    doc["base_mass_kg"], doc["base_com_m"] = 12.0, [0.01, -0.02, 0.05]
    for j in doc["joints"]:
        j["mass_kg"] = float(np.round(rng.uniform(0.2, 3.0), 3))
        j["com_m"] = [float(x) for x in np.round(rng.uniform(-0.1, 0.1, 3), 4)]
    out.write_text(yaml.safe_dump(doc, sort_keys=False))
    return out


def project_functions(robot, g_world):
    """fk, jacobians, torque_map (with gravity) and com, from the modules build_functions uses."""
    pose, q = ca.SX.sym("pose", 6), ca.SX.sym("q", robot.n_joints)
    frames = forward_kinematics(robot, pose, q)
    names = [c.name for c in robot.contacts]
    W = ca.SX.sym("W", 6, len(names))
    jac = [jacobian_ad(robot, frames, c, q) for c in names]
    tau = sum((ca.mtimes(J.T, W[:, k]) for k, J in enumerate(jac)), ca.SX.zeros(robot.n_joints, 1))
    tau = tau + gravity.gravity_torques(robot, frames, q, g_world)
    return (ca.Function("fk", [pose, q], [frames.T_world_contact[c] for c in names]),
            ca.Function("jacobians", [pose, q], jac), ca.Function("torque_map", [pose, q, W], [tau]),
            ca.Function("com", [pose, q], [gravity.com_world(robot, frames)]))


def pinocchio_model(urdf_path, robot, contact_links=None):
    """Pinocchio's free-flyer model of a URDF, with the robot's contact frames added (on their
    URDF links, contact_links {name: (link, R_link_contact, offset)}; default: links named after
    the contacts, as export-urdf writes them)."""
    model = pin.buildModelFromUrdf(str(urdf_path), pin.JointModelFreeFlyer())
    ids = []
    for c in robot.contacts:
        if contact_links is None:
            ids.append(model.getFrameId(c.name))
            continue
        link, R, p = contact_links[c.name]
        f = model.frames[model.getFrameId(link)]
        ids.append(model.addFrame(pin.Frame(c.name, f.parentJoint, f.placement * pin.SE3(R, p), pin.OP_FRAME)))
    assert all(i < model.nframes for i in ids)
    return model, ids


def compare(model, robot, frame_ids, fk, jac, torque_map, com, g_world, rng, n=N_CONFIGS):
    """Max |error| of FK, Jacobians, torques with gravity, gravity torques and the COM (test_urdf's check)."""
    return compare_with_pinocchio(model, robot, frame_ids, fk, jac, torque_map, rng, n, com=com, g_world=g_world)


@pytest.fixture(scope="module")
def massive_paper(tmp_path_factory):
    """The paper robot with masses (a test-local YAML), exported by the CLI, and the initial
    problem on it under gravity: (robot YAML, URDF, problem)."""
    d = tmp_path_factory.mktemp("massive")
    robot_yaml = with_masses(PROBLEMS / "robots" / "humanoid18.yaml", d / "h-mass.yaml", np.random.default_rng(3))
    assert main(["export-urdf", str(robot_yaml), "--out", str(d / "h-mass.urdf"), "--wrapper",
                 str(d / "h-mass-urdf.yaml")]) == 0
    doc = yaml.safe_load((PROBLEMS / "paper-initial.yaml").read_text())
    doc["robot"], doc["gravity"] = "h-mass.yaml", True
    (d / "initial-gravity.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    return robot_yaml, d / "h-mass.urdf", load_problem(d / "initial-gravity.yaml")


def test_paper_robot_with_masses_matches_pinocchio(massive_paper):
    """The problem's own Functions (torque_map with gravity: true, com) against Pinocchio."""
    _, urdf_path, problem = massive_paper
    robot = problem.robot
    assert problem.gravity_mps2 == (0.0, 0.0, -9.81)
    model, ids = pinocchio_model(urdf_path, robot)
    assert pin.computeTotalMass(model) == pytest.approx(robot.mass_kg, abs=1e-12)
    f = problem.f
    worst = compare(model, robot, ids, f("fk"), f("jacobians"), f("torque_map"), f("com"), problem.gravity_mps2,
                    np.random.default_rng(11))
    print(f"paper robot with masses vs Pinocchio, gravity, {N_CONFIGS} configurations: {worst}")
    assert max(worst.values()) < TOL, worst


def test_a_tilted_gravity_vector_matches_pinocchio(massive_paper):
    robot_yaml, urdf_path, _ = massive_paper
    robot = load_robot(robot_yaml)
    g = (1.5, -2.0, -9.0)
    model, ids = pinocchio_model(urdf_path, robot)
    worst = compare(model, robot, ids, *project_functions(robot, g), g, np.random.default_rng(12), n=50)
    assert max(worst.values()) < TOL, worst


def test_gravity_enters_every_torque_function(massive_paper):
    """torques (fixed wrenches) and evaluate / evaluate_q = sum_c J_c^T w_c + tau_gravity."""
    _, _, problem = massive_paper
    ev = problem.evaluate(problem.initial_design)
    J = problem.f("jacobians")(ev["pose"], ev["q"])
    tau_contacts = sum(np.array(Jc).T @ problem.wrenches[:, k] for k, Jc in enumerate(J))
    tau_g = np.array(problem.f("gravity_torques")(ev["pose"], ev["q"])).ravel()
    assert np.abs(tau_g).max() > 1.0  # the weights load the joints
    np.testing.assert_allclose(ev["tau_Nm"], tau_contacts + tau_g, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.array(problem.f("torques")(ev["pose"], ev["q"])).ravel(), ev["tau_Nm"], atol=1e-12)
    np.testing.assert_allclose(problem.evaluate_q(problem.initial_design, ev["q"])["tau_Nm"], ev["tau_Nm"], atol=1e-12)


def test_the_weight_of_one_link_by_hand(tmp_path):
    """A single pitch joint holding a point mass 0.5 m out: |tau| = m g l cos(q) by hand."""
    text = (PROBLEMS / "robots" / "humanoid18.yaml").read_text()
    doc = yaml.safe_load(text)
    for j in doc["joints"]:
        if j["name"] == "r_shoulder_pitch":
            j["mass_kg"], j["com_m"] = 2.0, [0.0, 0.0, -0.5]
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    robot = load_robot(tmp_path / "r.yaml")
    _, _, tm, com = project_functions(robot, gravity.DEFAULT_GRAVITY_MPS2)
    k = robot.joint("r_shoulder_pitch").index
    for a in np.radians([0.0, 30.0, 90.0, -45.0]):
        q = np.zeros(robot.n_joints)
        q[k] = a
        tau = np.array(tm(np.zeros(6), q, np.zeros((6, 4)))).ravel()
        # axis -y; the arm swings forward for a > 0; its weight pulls it back down: tau = -m g l sin(a) about -y
        assert tau[k] == pytest.approx(-2.0 * 9.81 * 0.5 * np.sin(a), abs=1e-12)
        assert np.count_nonzero(tau) <= 1
        expected_com = np.array([0.0, -0.20, 0.10]) + 0.5 * np.array([np.sin(a), 0.0, -np.cos(a)])
        np.testing.assert_allclose(np.array(com(np.zeros(6), q)).ravel(), expected_com, atol=1e-12)


# ---- the Unitree G1 ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def g1():
    pytest.importorskip("yourdfpy")
    return load_robot(G1_WRAPPER, planar_ik=False)


def test_g1_loads_from_the_installed_package(g1):
    assert g1.name == "g1_29dof" and g1.base == "pelvis" and g1.n_joints == 29
    assert g1.mass_kg == pytest.approx(33.34114202, abs=1e-8)
    assert g1.urdf_path.name == "g1_29dof_rev_1_0.urdf" and "example-robot-data" in g1.urdf_path.as_posix()
    chains = {c.name: [g1.joints[i].name for i in c.chain] for c in g1.contacts}
    assert chains["r_sole"][0] == "right_hip_pitch_joint" and len(chains["r_sole"]) == 6
    assert chains["l_palm"][:3] == ["waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint"]
    assert len(chains["l_palm"]) == len(chains["r_palm"]) == 10


def test_g1_matches_pinocchio_with_gravity(g1):
    doc = yaml.safe_load(G1_WRAPPER.read_text())
    links = {c["name"]: (c["parent"], spatial.euler_xyz_np(*np.radians(c.get("euler_xyz_deg", [0, 0, 0]))),
                         np.array(c["origin_m"], float)) for c in doc["contacts"]}
    model, ids = pinocchio_model(g1.urdf_path, g1, links)
    assert model.nv == 6 + g1.n_joints
    assert pin.computeTotalMass(model) == pytest.approx(g1.mass_kg, abs=1e-12)
    np.testing.assert_array_equal(model.effortLimit[velocity_columns(model, g1)], g1.torque_max_Nm)
    g = gravity.DEFAULT_GRAVITY_MPS2
    worst = compare(model, g1, ids, *project_functions(g1, g), g, np.random.default_rng(29))
    print(f"G1 vs Pinocchio, gravity, {N_CONFIGS} configurations: {worst}")
    assert max(worst.values()) < TOL, worst


def test_g1_export_round_trip_keeps_the_masses(g1, tmp_path):
    """export-urdf of the G1 (its links merged per body, inertias by parallel axes) has Pinocchio's
    masses, COMs and inertias of the original."""
    assert main(["export-urdf", str(G1_WRAPPER), "--out", str(tmp_path / "g1.urdf")]) == 0
    a = pin.buildModelFromUrdf(str(g1.urdf_path), pin.JointModelFreeFlyer())
    b = pin.buildModelFromUrdf(str(tmp_path / "g1.urdf"), pin.JointModelFreeFlyer())
    for j in g1.joints:
        ia, ib = a.inertias[a.getJointId(j.name)], b.inertias[b.getJointId(j.name)]
        assert ib.mass == pytest.approx(ia.mass, abs=1e-12)
        np.testing.assert_allclose(ib.lever, ia.lever, atol=1e-12)
        np.testing.assert_allclose(ib.inertia, ia.inertia, atol=1e-12)


# ---- bad inputs -----------------------------------------------------------------------------------------
def write_problem(folder, **changes):
    doc = yaml.safe_load((PROBLEMS / "paper-initial.yaml").read_text())
    doc.update(changes)
    path = folder / "p.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def test_gravity_on_the_massless_paper_robot_is_an_input_error(problem_copy, capsys):
    path = write_problem(problem_copy, gravity=True)
    code = main(["evaluate", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "gravity" in err and "without any mass" in err and "humanoid18" in err


@pytest.mark.parametrize("value, found", [([0, 0, 0], "[0.0, 0.0, 0.0]"), ("down", "down")], ids=["zero", "string"])
def test_bad_gravity_values(problem_copy, capsys, value, found):
    code = main(["validate", str(write_problem(problem_copy, gravity=value))])
    err = capsys.readouterr().err
    assert code == 2 and "gravity" in err and found in err


def test_gravity_and_a_weight_is_an_input_error(massive_paper, capsys):
    robot_yaml, _, _ = massive_paper
    folder = robot_yaml.parent
    doc = yaml.safe_load((PROBLEMS / "push-max.yaml").read_text())
    doc["robot"], doc["gravity"] = robot_yaml.name, True
    (folder / "push-gravity.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(InputError) as exc:
        load_problem(folder / "push-gravity.yaml")
    assert exc.value.key == "statics.weight_N" and "under gravity" in str(exc.value)


def test_com_without_mass_is_an_input_error(tmp_path, capsys):
    doc = yaml.safe_load((PROBLEMS / "robots" / "humanoid18.yaml").read_text())
    doc["joints"][3]["com_m"] = [0, 0, -0.1]
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    code = main(["validate", str(tmp_path / "r.yaml")])
    err = capsys.readouterr().err
    assert code == 2 and "joints" in err and "mass_kg beside com_m" in err


def test_a_missing_package_names_the_extra(tmp_path, capsys):
    (tmp_path / "r.yaml").write_text("urdf: {package: no-such-robot-data, path: robots/x.urdf}\n"
                                     "contacts:\n  - {name: palm, limb: arm, kind: palm, parent: hand}\n")
    with pytest.raises(InputError) as exc:
        load_robot(tmp_path / "r.yaml", planar_ik=False)
    assert exc.value.key == "urdf.package" and "not installed" in str(exc.value)
    (tmp_path / "r.yaml").write_text("urdf: {package: example-robot-data, path: robots/nothing.urdf}\n"
                                     "contacts:\n  - {name: palm, limb: arm, kind: palm, parent: hand}\n")
    with pytest.raises(InputError) as exc:
        load_robot(tmp_path / "r.yaml", planar_ik=False)
    assert exc.value.key == "urdf.path" and "0 files" in str(exc.value)


# ---- whole-body statics under gravity ------------------------------------------------------------------
@pytest.fixture(scope="module")
def push_gravity(massive_paper):
    """push-max on the paper robot with masses, gravity: true and no weight_N (the robot's weight)."""
    robot_yaml, _, _ = massive_paper
    doc = yaml.safe_load((PROBLEMS / "push-max.yaml").read_text())
    doc["robot"], doc["gravity"] = robot_yaml.name, True
    del doc["statics"]["weight_N"]
    path = robot_yaml.parent / "push-max-gravity.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return load_problem(path)


def test_statics_use_the_robot_weight_at_its_com(massive_paper, push_gravity):
    """The largest push at the initial posture: its wrenches balance the robot's weight at
    Pinocchio's whole-body COM, its torques are Pinocchio's sum J^T w - G(q), within the limits;
    the cvxpy reference path gives the same push."""
    from posture_opt.statics import Statics, posture_at_design

    _, urdf_path, _ = massive_paper
    problem = push_gravity
    robot = problem.robot
    assert problem.weight_N == pytest.approx(robot.mass_kg * 9.81, rel=1e-15)
    data = posture_at_design(problem, problem.initial_design)
    assert data.ik_ok
    po = problem._push_objective()
    r = po.statics.solve(data, problem.weight_N, None, "max_push")
    assert r.ok and r.path == "direct" and r.value > 1.0, (r.status, r.value)
    ref = Statics(po.spec, robot.n_joints, direct=False).solve(data, problem.weight_N, None, "max_push")
    assert ref.ok and ref.value == pytest.approx(r.value, rel=1e-6)

    model, ids = pinocchio_model(urdf_path, robot)
    pdata = model.createData()
    x = pin_configuration(model, robot, data.pose, data.q)
    com = pin.centerOfMass(model, pdata, x)
    np.testing.assert_allclose(data.p_cog_m, com, atol=1e-12)
    pin.framesForwardKinematics(model, pdata, x)
    G = pin.computeGeneralizedGravity(model, pdata, x)
    tau_pin = -G
    force, moment = np.array([0.0, 0.0, -problem.weight_N]), np.zeros(3)
    for k, fid in enumerate(ids):
        J = pin.computeFrameJacobian(model, pdata, x, fid, pin.LOCAL_WORLD_ALIGNED)
        tau_pin = tau_pin + J.T @ r.W_world[:, k]
        p = pdata.oMf[fid].translation
        force += r.W_world[:3, k]
        moment += np.cross(p - com, r.W_world[:3, k]) + r.W_world[3:, k]
    cols = velocity_columns(model, robot)
    np.testing.assert_allclose(r.tau_Nm, tau_pin[cols], atol=1e-9)
    assert np.abs(force).max() < 1e-6 and np.abs(moment).max() < 1e-6, (force, moment)
    assert np.all(np.abs(r.tau_Nm) <= robot.torque_max_Nm * (1 + 1e-7))
    assert np.abs(data.tau_gravity_Nm).max() > 1.0  # the weights matter to the answer


def test_ipopt_push_under_gravity_is_the_statics_answer(push_gravity):
    """IPOPT's statics NLP (COM from problem.f('com'), torques by torque_map with the weights)
    ends where the per-posture LP (the same rows on the COM and the weights' torques) agrees."""
    import posture_opt as po

    res = po.solve(push_gravity, "ipopt", seed=0)
    assert res.status in ("optimal", "feasible"), res.status
    ev = push_gravity.evaluate(res.design)
    assert res.objective_value == pytest.approx(float(ev["objective"][0]), rel=1e-6)
    start = push_gravity.evaluate(push_gravity.initial_design)
    assert res.objective_value >= float(start["objective"][0]) - 1e-6


def test_balanced_torques_include_the_weights(massive_paper):
    """balanced-case1 on the paper robot with masses under gravity: the balanced objective's torques
    at its optimal wrenches are contacts.torques_of's (sum J^T w + the weights' torques), and its
    objective is the kind's value of those torques."""
    from posture_opt.statics import posture_at_design
    from posture_opt.statics.contacts import torques_of

    robot_yaml, _, _ = massive_paper
    doc = yaml.safe_load((PROBLEMS / "balanced-case1.yaml").read_text())
    doc["robot"], doc["gravity"] = robot_yaml.name, True
    doc["statics"].pop("weight_N", None)
    path = robot_yaml.parent / "balanced-case1-gravity.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    problem = load_problem(path)
    data = posture_at_design(problem, problem.initial_design)
    assert data.ik_ok and data.tau_gravity_Nm is not None and np.abs(data.tau_gravity_Nm).max() > 1.0
    bo = problem._push_objective()
    (ans,) = bo.solve([data])
    assert ans["status"] == "optimal", ans["status"]
    np.testing.assert_allclose(ans["tau_Nm"], torques_of(data, ans["W_world"]), atol=1e-12)
    tau_max = problem.torque_max_Nm
    assert ans["objective"] == pytest.approx(float(np.sum(1 - (ans["tau_Nm"] / tau_max) ** 2)), rel=1e-12)
