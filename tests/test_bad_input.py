"""Every bad input: one clear message (file, key, line, expected, found), exit 2, no traceback."""

import json
import re
import subprocess
import sys

import pytest


from conftest import PROBLEMS, edit, run_cli




def test_initial_pose_evaluates(capsys):
    code, out, err = run_cli(capsys, "evaluate", PROBLEMS / "paper-initial.yaml", "--json")
    assert code == 0
    data = json.loads(out)
    assert set(data) == {"problem", "pose", "design", "ik_ok", "unreachable", "joints", "metrics", "objective",
                         "feasible", "violations"}
    import posture_opt as po

    problem = po.load_problem(PROBLEMS / "paper-initial.yaml")
    assert data == json.loads(json.dumps(po.evaluate(problem, problem.initial_design)))  # evaluate --json = po.evaluate
    assert data["pose"] == {"Px": 0.075, "Py": 0.0, "Pz": 0.75, "Rx_deg": 0.0, "Ry_deg": 0.0, "Rz_deg": 0.0}
    assert [j["number"] for j in data["joints"]] == list(range(1, 19))
    assert set(data["joints"][0]) == {"number", "name", "angle_deg", "torque_Nm", "torque_max_Nm"}
    assert set(data["metrics"]) == {"sum_torque_Nm", "sum_torque_ratio_pct", "min_remaining_torque_Nm", "sum_deviation"}


def test_objective_in_json_where_declared(capsys):
    code, out, _ = run_cli(capsys, "evaluate", PROBLEMS / "paper-case3.yaml", "--json", "--pose", "Px=0.05,Ry=-2")
    assert code == 0
    data = json.loads(out)
    assert data["objective"]["name"] == "min_remaining_torque" and data["objective"]["sense"] == "maximize"
    assert data["objective"]["value"] == pytest.approx(data["metrics"]["min_remaining_torque_Nm"])
    assert data["pose"]["Px"] == 0.05 and data["pose"]["Ry_deg"] == pytest.approx(-2)


CASES = [
    # id, file to edit (relative to problems/), old text, new text, expected message fragments
    ("malformed-yaml", "paper-initial.yaml", "constraints: [torque_limits, ik_exists]",
     "constraints: [torque_limits, ik_exists", ["paper-initial.yaml:", "well-formed YAML"]),
    ("unknown-key", "paper-initial.yaml", "robot: robots/humanoid18.yaml",
     "robot: robots/humanoid18.yaml\nsolver_bits: 16", ["paper-initial.yaml:8:", "solver_bits", "unknown key"]),
    ("wrong-type", "paper-initial.yaml", "Pz: {lower: 0.6,", "Pz: {lower: high,",
     ["body_pose.design.Pz.lower", "a number", "'high'"]),
    ("missing-robot-file", "paper-initial.yaml", "robot: robots/humanoid18.yaml", "robot: robots/nope.yaml",
     ["paper-initial.yaml:7:", "key 'robot'", "does not exist"]),
    ("bounds-upside-down", "paper-initial.yaml", "Px: {lower: 0.0,  upper: 0.15", "Px: {lower: 0.15,  upper: 0.0",
     ["body_pose.design.Px", "lower < upper", "upside down"]),
    ("negative-link-length", "robots/humanoid18.yaml", "parent: r_hip_pitch,   length_m: 0.25",
     "parent: r_hip_pitch,   length_m: -0.25", ["humanoid18.yaml:", "joints[3].length_m", "positive link length"]),
    ("parent-missing", "robots/humanoid18.yaml", "parent: r_knee_pitch,", "parent: r_kne_pitch,",
     ["humanoid18.yaml:", "joints[4].parent", "'r_kne_pitch', which does not exist"]),
    ("duplicate-key", "paper-initial.yaml", "name: paper-initial", "name: paper-initial\nname: again",
     ["duplicate key"]),
    ("unknown-objective", "paper-case1.yaml", "kind: rate_of_remaining_torque", "kind: happiness",
     ["objective.kind", "one of", "'happiness'"]),
    ("wrong-sense", "paper-case1.yaml", "sense: maximize", "sense: minimize", ["objective.sense", "'maximize'"]),
    ("unknown-contact", "paper-initial.yaml", "r_sole: {", "r_foot: {", ["contacts", "r_foot"]),
    ("infinite-bound", "paper-initial.yaml", "upper: 0.15", "upper: .inf",
     ["body_pose.design.Px.upper", "a finite number", "inf"]),
    ("nan-position", "paper-initial.yaml", "position_m: [0.0, -0.08, 0.0]", "position_m: [.nan, -0.08, 0.0]",
     ["contacts.r_sole.position_m[0]", "a finite number", "nan"]),
    ("infinite-torque-limit", "robots/humanoid18.yaml", "axis: [0, 0, 1],  torque_max_Nm: 57.8}",
     "axis: [0, 0, 1],  torque_max_Nm: .inf}", ["joints[0].torque_max_Nm", "a finite number"]),
    ("no-ik-constraint", "paper-initial.yaml", "constraints: [torque_limits, ik_exists]",
     "constraints: [torque_limits]", ["key 'constraints'", "ik_exists among the constraints"]),
    ("non-unit-axis", "robots/humanoid18.yaml",
     "name: r_hip_roll,     parent: r_hip_yaw,     origin_m: [0, 0, 0],           axis: [1, 0, 0]",
     "name: r_hip_roll,     parent: r_hip_yaw,     origin_m: [0, 0, 0],           axis: [2, 0, 0]",
     ["joints[1].axis", "unit axis"]),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_problem_or_robot_file(capsys, problem_copy, case):
    _, rel, old, new, fragments = case
    edit(problem_copy / rel, old, new)
    target = problem_copy / ("paper-case1.yaml" if "case1" in rel else "paper-initial.yaml")
    code, out, err = run_cli(capsys, "evaluate", target)
    assert code == 2
    assert err.startswith("error: ") and err.count("\n") == 1, err
    for frag in fragments:
        assert frag in err, (frag, err)
    code, _, err2 = run_cli(capsys, "validate", target)
    assert code == 2 and err2 == err


def test_line_numbers_point_at_the_key(capsys, problem_copy):
    edit(problem_copy / "paper-initial.yaml", "Pz: {lower: 0.6,", "Pz: {lower: high,")
    line = next(i for i, t in enumerate((problem_copy / "paper-initial.yaml").read_text().splitlines(), 1)
                if "lower: high" in t)
    _, _, err = run_cli(capsys, "evaluate", problem_copy / "paper-initial.yaml")
    assert f"paper-initial.yaml:{line}:" in err


@pytest.mark.parametrize("pose,fragments", [
    ("Px=0.2", ["--pose Px", "within the bounds [0, 0.15] m", "0.2"]),
    ("Ry=99", ["--pose Ry", "[-15, 15] deg"]),
    ("Qx=1", ["--pose Qx", "a design variable"]),
    ("Px=abc", ["--pose Px", "a number", "'abc'"]),
    ("Px0.1", ["NAME=VALUE"]),
], ids=["px-out-of-bounds", "ry-out-of-bounds", "unknown-var", "not-a-number", "no-equals"])
def test_bad_pose(capsys, pose, fragments):
    code, out, err = run_cli(capsys, "evaluate", PROBLEMS / "paper-initial.yaml", "--pose", pose)
    assert code == 2 and out == ""
    for frag in fragments:
        assert frag in err, (frag, err)


def test_out_of_reach_pose_names_the_limb(capsys):
    code, out, err = run_cli(capsys, "evaluate", PROBLEMS / "paper-initial.yaml", "--pose", "Px=0,Pz=0.8,Ry=-15",
                             "--json")
    assert code == 2
    data = json.loads(out)
    assert data["ik_ok"] is False and data["metrics"] is None
    assert all(j["torque_Nm"] is None for j in data["joints"])
    limbs = {u["limb"] for u in data["unreachable"]}
    assert "right_arm" in limbs and "left_arm" in limbs
    assert "not reachable" in err and "right_arm" in err and "out of reach" in err


def test_missing_problem_file(capsys, tmp_path):
    code, _, err = run_cli(capsys, "evaluate", tmp_path / "none.yaml")
    assert code == 2 and "none.yaml" in err and "no such file" in err


def test_validate_all_shipped_files(capsys):
    files = sorted(PROBLEMS.glob("*.yaml")) + [PROBLEMS / "robots" / "humanoid18.yaml"]
    code, out, err = run_cli(capsys, "validate", *files)
    assert code == 0, err
    assert out.count(": ok") == len(files)


def test_validate_unknown_kind(capsys, tmp_path):
    f = tmp_path / "x.yaml"
    f.write_text("hello: 1\n")
    code, _, err = run_cli(capsys, "validate", f)
    assert code == 2 and "robot (joints:), problem (body_pose:) or solver profile (backend:)" in err


def test_console_script_prints_no_traceback(problem_copy):
    edit(problem_copy / "paper-initial.yaml", "Pz: {lower: 0.6,", "Pz: {lower: high,")
    proc = subprocess.run([sys.executable, "-m", "posture_opt", "evaluate", str(problem_copy / "paper-initial.yaml")],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert re.match(r"error: .*paper-initial.yaml:\d+: key 'body_pose.design.Pz.lower'", proc.stderr)


def test_link_length_message_says_found_once(capsys, problem_copy):
    edit(problem_copy / "robots/humanoid18.yaml", "parent: r_hip_pitch,   length_m: 0.25",
         "parent: r_hip_pitch,   length_m: -0.25")
    _, _, err = run_cli(capsys, "evaluate", problem_copy / "paper-initial.yaml")
    assert err.count("found") == 1 and "expected a positive link length in m, found -0.25" in err


# ---- warnings: loads, but probably not what was meant (posture_opt/problem/warnings.py) -----------
def test_shipped_problems_have_no_warnings():
    from posture_opt.problem.warnings import problem_warnings
    from posture_opt.problem.build import load_problem

    for path in sorted(PROBLEMS.glob("*.yaml")):
        assert problem_warnings(load_problem(path)) == [], path


def test_warning_for_an_unreachable_initial_pose(problem_copy):
    from posture_opt.problem.warnings import problem_warnings
    from posture_opt.problem.build import load_problem

    path = problem_copy / "paper-case1.yaml"
    edit(path, "Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}",
         "Px: {lower: -0.60, upper: 0.15, unit: m, initial: -0.55}")
    warnings = problem_warnings(load_problem(path))
    line = next(i for i, t in enumerate(path.read_text().splitlines(), 1) if t.strip() == "design:")
    assert len(warnings) == 1, warnings
    w = warnings[0]
    assert w.startswith(f"{path}:{line}: key 'body_pose.design': the initial pose (Px=-0.55, Pz=0.75, Ry_deg=0)")
    assert "is not reachable" in w and "left_arm (l_palm): target out of reach" in w


def test_warning_for_a_force_ignored_under_equilibrium(problem_copy):
    from posture_opt.problem.warnings import problem_warnings
    from posture_opt.problem.build import load_problem

    path = problem_copy / "push-max.yaml"
    edit(path, "r_palm: {position_m: [0.5164213562, -0.20, 0.7085786438], euler_xyz_deg: [0, -90, 0],",
         "r_palm: {position_m: [0.5164213562, -0.20, 0.7085786438], euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0],")
    line = next(i for i, t in enumerate(path.read_text().splitlines(), 1) if "force_N: [-80" in t)
    warnings = problem_warnings(load_problem(path))
    assert warnings == [f"{path}:{line}: key 'contacts.r_palm.force_N': ignored under forces: equilibrium (the "
                        "contact forces are solved from statics); remove it, or set forces: fixed to use it"]
