"""Named joint angles as design variables (joints.design): the waist of humanoid19-waist.

Cross-checks: a designed waist evaluates as the same problem with the waist locked at that
angle (the locked-joint path, problem/ik_choice.py); IPOPT's q entry equals its design variable; IPOPT,
the grid and the GA find the same optimum. Refusals (exit 2): a joint designed and locked, an
unknown joint, bounds outside the joint's limits. And with_params of a numerical-IK problem: the
verdicts of a problem file written with the new values (the IK's seed solved again).
"""

import shutil

import numpy as np
import pytest
import yaml

import posture_opt as po
from posture_opt.cli import main

from conftest import PROBLEMS

WAIST = PROBLEMS / "paper-case1-waist.yaml"


@pytest.fixture(scope="module")
def waist():
    return po.load_problem(WAIST)


def _write(tmp_path, data, name="p.yaml"):
    (tmp_path / "robots").mkdir(exist_ok=True)
    for f in ("humanoid18.yaml", "humanoid19-waist.yaml"):
        shutil.copy(PROBLEMS / "robots" / f, tmp_path / "robots" / f)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_designed_joint_is_a_design_variable(waist):
    v = waist.design[-1]
    assert (v.name, v.kind, v.index, v.unit) == ("waist_pitch", "joint", None, "deg")
    assert waist.robot.joints[v.joint].name == "waist_pitch"
    assert waist.ik_method == "numerical" and v.joint in waist.ik.designed and v.joint not in waist.ik.locked
    ev = waist.evaluate(np.array([0.1, 0.7, np.radians(12.0)]))
    assert ev["q"][v.joint] == np.radians(12.0)
    np.testing.assert_array_equal(ev["pose"], [0.1, 0, 0.7, 0, 0, 0])  # the joint does not enter the pose


@pytest.mark.parametrize("angle_deg", [-20.0, 0.0, 17.5])
def test_designed_equals_locked_at_the_same_angle(tmp_path, waist, angle_deg):
    """200 random (Px, Pz) at a waist angle: designed and locked give the same verdict, q and torques."""
    data = yaml.safe_load(WAIST.read_text())
    data["joints"] = {"locked": {"waist_pitch": angle_deg}}
    locked = po.load_problem(_write(tmp_path, data))
    rng = np.random.default_rng(3)
    D2 = locked.lower + rng.random((200, 2)) * (locked.upper - locked.lower)
    D3 = np.column_stack([D2, np.full(200, np.radians(angle_deg))])
    a, b = waist.evaluate_batch(D3), locked.evaluate_batch(D2)
    ok_a, ok_b = waist.violations(a).feasible, locked.violations(b).feasible
    assert ok_a.sum() >= 20
    np.testing.assert_array_equal(ok_a, ok_b)
    # the locked problem's LM starts from its seed at that angle, the designed one's from the seed at
    # 0 deg: the same answer to the LM's convergence (measured: 6e-8 rad near a straight arm; at 0 deg
    # the same seed and bit-identical)
    tol_q = 0.0 if angle_deg == 0.0 else 1e-6
    assert np.max(np.abs(a["q"][ok_a] - b["q"][ok_a])) <= tol_q
    assert np.max(np.abs(a["tau_Nm"][ok_a] - b["tau_Nm"][ok_a])) <= 1e3 * tol_q
    np.testing.assert_allclose(a["objective"][ok_a], b["objective"][ok_a], atol=1e3 * tol_q)


def test_design_bounds_cover_the_joint(waist):
    ev = waist.evaluate_batch(np.array([[0.1, 0.7, np.radians(35.0)], [0.1, 0.7, np.radians(10.0)]]))
    k = [g.name for g in waist.constraint_groups].index("design_bounds")
    assert ev["violation"][0, k] == pytest.approx(np.radians(5.0), abs=1e-12)
    assert ev["violation"][1, k] == 0.0


@pytest.fixture(scope="module")
def solved(waist):
    return {s: po.solve(waist, s, seed=0) for s in ("ipopt", "grid-coarse", "ga-tuned")}


@pytest.mark.parametrize("solver", ["grid-coarse", "ga-tuned"])
def test_three_solvers_same_optimum(waist, solved, solver):
    """Measured: IPOPT 18.9001969, grid and GA within 2e-11 of it; Px at 0.15 m, waist at -30 deg."""
    a, b = solved["ipopt"], solved[solver]
    assert a.status == "optimal" and b.status in ("optimal", "feasible")
    assert abs(a.objective_value - b.objective_value) <= 1e-8
    np.testing.assert_allclose(b.design, a.design, atol=1e-5)
    assert a.objective_value > waist.evaluate(waist.initial_design)["objective"][0] + 0.1


def test_ipopt_joint_entry_is_its_design_variable(waist, solved):
    r = solved["ipopt"]
    j = waist.design[-1].joint
    assert abs(r.q[j] - r.design[-1]) <= 1e-9
    ev = waist.evaluate(r.design)  # the IK at IPOPT's design: the same joint angles
    assert np.max(np.abs(ev["q"] - r.q)) <= 1e-8


BAD = [
    ("designed-and-locked", lambda j: j.update(locked={"waist_pitch": 0.0}),
     ["p.yaml", "joints", "either locked or designed", "waist_pitch"]),
    ("unknown", lambda j: j["design"].update(waist_yaw=j["design"].pop("waist_pitch")),
     ["p.yaml:", "joints.design.waist_yaw", "a joint of robot 'humanoid19-waist'", "'waist_yaw'"]),
    ("outside-limits", lambda j: j["design"]["waist_pitch"].update(lower=-40),
     ["p.yaml:", "joints.design.waist_pitch", "within the joint's position limits [-30, 30] deg", "[-40, 30] deg"]),
    ("metres", lambda j: j["design"]["waist_pitch"].update(unit="m"),
     ["p.yaml:", "joints.design.waist_pitch.unit", "deg"]),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_bad_joint_design_is_exit_2(tmp_path, capsys, case):
    _, edit, words = case
    data = yaml.safe_load(WAIST.read_text())
    edit(data["joints"])
    code = main(["validate", str(_write(tmp_path, data))])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


def test_with_params_gives_the_file_verdict(tmp_path):
    """case1-box with ik: numerical, the box moved to (0.6, 0.95) m: with_params and a file written
    with those values agree on every verdict (measured before the fix: 11 of 400 designs differed,
    the IK seeded at the first build's targets)."""
    data = yaml.safe_load((PROBLEMS / "case1-box.yaml").read_text())
    data["ik"] = "numerical"
    first = po.load_problem(_write(tmp_path, data, "a.yaml"))
    data["params"] = {"box_distance_m": 0.6, "box_height_m": 0.95}
    fresh = po.load_problem(_write(tmp_path, data, "b.yaml"))
    moved = first.with_params(box_distance_m=0.6, box_height_m=0.95)
    rng = np.random.default_rng(1)
    D = first.lower + rng.random((400, 3)) * (first.upper - first.lower)
    a, b = fresh.evaluate_batch(D), moved.evaluate_batch(D)
    np.testing.assert_array_equal(fresh.ik.seed_q, moved.ik.seed_q)
    np.testing.assert_array_equal(fresh.violations(a).feasible, moved.violations(b).feasible)
    np.testing.assert_array_equal(a["q"], b["q"])
    again = first.with_params(box_distance_m=0.6, box_height_m=0.95)  # the family's compiled IK at that seed
    assert again.functions is moved.functions


def test_trajectory_moves_the_designed_joint(waist):
    """A trajectory to a design with the waist at -20 deg: the waist's q follows the design path and
    its q_dot the path's rate; q_dot of every joint matches a central difference of q."""
    from posture_opt.trajectory import make_profile, plan_trajectory

    target = np.array([0.12, 0.7, np.radians(-20.0)])
    traj = plan_trajectory(waist, target, make_profile(), 0.05)
    j = waist.design[-1].joint
    np.testing.assert_allclose(traj.q[:, j], traj.design[:, -1], atol=1e-15)
    assert traj.q[0, j] == 0.0 and traj.q[-1, j] == pytest.approx(np.radians(-20.0), abs=1e-15)
    dt = np.diff(traj.t_s)  # central differences: exact but at the profile's kinks
    fd = (traj.q[2:] - traj.q[:-2]) / (dt[1:] + dt[:-1])[:, None]
    mid = 0.5 * (traj.q_dot[2:] + traj.q_dot[:-2])
    assert np.max(np.abs(traj.q_dot[1:-1, j] - (traj.design[2:, -1] - traj.design[:-2, -1])
                         / (dt[1:] + dt[:-1]))) <= 2e-2 * np.max(np.abs(traj.q_dot[:, j]))
    assert np.max(np.abs(fd - mid)) <= 5e-2 * np.max(np.abs(traj.q_dot))
