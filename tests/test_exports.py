"""The ROS-shaped exports of a trajectory (names, units, order) and ``posture-opt --version``."""

from __future__ import annotations

import argparse
import csv
import json
import math
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest

from posture_opt.commands import trajectory as cmd
from posture_opt.problem.build import load_problem
from posture_opt.trajectory.exports import FILES, duration, joint_states_header

ROOT = Path(__file__).resolve().parents[1]
CASE3 = ROOT / "problems" / "paper-case3.yaml"
TARGET_POSE = "Px=0.03,Pz=0.61,Ry=-1"
UNREACHABLE_POSE = "Px=0.15,Pz=0.8,Ry=15"  # the legs run out of reach past t = 2.6 s


def run_cmd(*argv):
    parser = argparse.ArgumentParser()
    cmd.register(parser.add_subparsers())
    args = parser.parse_args(["trajectory", *map(str, argv)])
    return args.func(args)


@pytest.fixture(scope="module")
def problem():
    return load_problem(CASE3)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One trajectory with a via point, without figures: its folder and files read back."""
    out = tmp_path_factory.mktemp("exports") / "t"
    assert run_cmd(CASE3, "--pose", TARGET_POSE, "--via", "Px=0.06,Pz=0.71,Ry=-4", "--no-figures", "--out", out) == 0
    with open(out / "trajectory.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    with open(out / "joint_states.csv", newline="") as fh:
        js_rows = list(csv.reader(fh))
    return {"out": out, "csv": (rows[0], rows[1:]), "js_csv": (js_rows[0], js_rows[1:]),
            "states": json.loads((out / "joint_states.json").read_text()),
            "traj": json.loads((out / "joint_trajectory.json").read_text()),
            "summary": json.loads((out / "summary.json").read_text())}


def robot_names():
    """The joint names in robot order (numbers 1..18), read from the robot file itself."""
    import yaml

    doc = yaml.safe_load((ROOT / "problems" / "robots" / "humanoid18.yaml").read_text())
    joints = sorted(doc["joints"], key=lambda j: j["number"])
    return [j["name"] for j in joints]


def column(csv_data, name):
    header, rows = csv_data
    i = header.index(name)
    return np.array([float(r[i]) for r in rows])


def test_files_written_beside_the_others(run):
    assert set(FILES) <= set(run["summary"]["files"])
    assert all((run["out"] / f).is_file() for f in FILES)


def test_names_are_the_robots_in_robot_order(problem, run):
    names = robot_names()
    assert len(names) == 18 and names[0] == "r_hip_yaw" and names[-1] == "l_wrist_pitch"
    assert [j.name for j in problem.robot.joints] == names
    assert all(m["name"] == names for m in run["states"]["messages"])
    assert run["traj"]["joint_names"] == names
    header = run["js_csv"][0]
    assert header == joint_states_header(problem)
    assert header[1:19] == [f"position[{n}]_rad" for n in names]
    assert header[19:37] == [f"velocity[{n}]_rad_s" for n in names]
    assert header[37:55] == [f"effort[{n}]_Nm" for n in names] and header[-1] == "status"


def test_units_rad_rad_s_nm_against_the_degree_csv(problem, run):
    """position [rad] = radians(q deg), velocity [rad/s] = radians(qdot deg/s), effort [Nm] = tau, per joint."""
    js = problem.robot.joints
    msgs = run["states"]["messages"]
    assert run["states"]["units"] == {"position": "rad", "velocity": "rad/s", "effort": "Nm", "stamp": "s"}
    for i, j in enumerate(js):
        q_deg = column(run["csv"], f"q{j.number}_{j.name}_deg")
        qd_deg = column(run["csv"], f"qdot{j.number}_{j.name}_deg_s")
        tau = column(run["csv"], f"tau{j.number}_{j.name}_Nm")
        pos = np.array([m["position"][i] for m in msgs])
        vel = np.array([m["velocity"][i] for m in msgs])
        eff = np.array([m["effort"][i] for m in msgs])
        assert np.allclose(pos, np.radians(q_deg), rtol=1e-9, atol=1e-12), j.name
        assert np.allclose(vel, np.radians(qd_deg), rtol=1e-9, atol=1e-12), j.name
        assert np.allclose(eff, tau, rtol=1e-9, atol=1e-9), j.name
    moving = [i for i, j in enumerate(js) if np.ptp([m["position"][i] for m in msgs]) > 0.1]
    assert moving  # some joint turns by more than 0.1 rad (5.7 deg): radians, not degrees
    assert max(abs(p) for m in msgs for p in m["position"]) < 2 * math.pi


def test_order_of_steps_and_the_three_files_agree(run):
    msgs, points = run["states"]["messages"], run["traj"]["points"]
    t = column(run["csv"], "t_s")
    stamps = np.array([m["header"]["stamp"] for m in msgs])
    assert np.all(np.diff(stamps) > 0) and np.allclose(stamps, t, atol=1e-9) and stamps[0] == 0.0
    assert len(points) == len(msgs) == len(t)
    for m, p in zip(msgs, points):
        tf = p["time_from_start"]
        assert isinstance(tf["sec"], int) and 0 <= tf["nanosec"] < 10**9
        assert tf["sec"] + 1e-9 * tf["nanosec"] == pytest.approx(m["header"]["stamp"], abs=1e-9)
        assert p["positions"] == m["position"] and p["velocities"] == m["velocity"] and p["effort"] == m["effort"]
        assert p["accelerations"] == []
    header, rows = run["js_csv"]
    for m, r in zip(msgs, rows):  # the CSV holds the JSON's numbers exactly (shortest round-trip form)
        assert [float(x) for x in r[1:19]] == m["position"] and [float(x) for x in r[37:55]] == m["effort"]
        assert [float(x) for x in r[19:37]] == m["velocity"] and float(r[0]) == m["header"]["stamp"]
    assert run["states"]["status"] == run["traj"]["status"] == [r[-1] for r in rows]


def test_unreachable_steps_have_no_velocities(tmp_path):
    out = tmp_path / "u"
    assert run_cmd(CASE3, "--pose", UNREACHABLE_POSE, "--no-figures", "--out", out) == 3
    states = json.loads((out / "joint_states.json").read_text())
    traj = json.loads((out / "joint_trajectory.json").read_text())
    bad = [k for k, s in enumerate(states["status"]) if s != "ok"]
    assert bad and all(states["messages"][k]["velocity"] == [] for k in bad)
    assert all(traj["points"][k]["velocities"] == [] for k in bad)
    assert all(len(states["messages"][k]["velocity"]) == 18 for k in range(len(states["status"])) if k not in bad)
    with open(out / "joint_states.csv", newline="") as fh:
        rows = list(csv.reader(fh))[1:]
    assert all(math.isnan(float(rows[k][19])) for k in bad)


@pytest.mark.parametrize("t, sec, nanosec", [(0.0, 0, 0), (0.2, 0, 200_000_000), (1.4100000004, 1, 410_000_000),
                                             (3.9999999999, 4, 0), (4.0, 4, 0)],
                         ids=["zero", "step", "rounded", "carry", "end"])
def test_duration(t, sec, nanosec):
    assert duration(t) == {"sec": sec, "nanosec": nanosec}


def test_version_prints_the_package_version():
    out = subprocess.run([sys.executable, "-m", "posture_opt", "--version"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"posture-opt {version('posture-opt')}"
