"""Via points (the paper's eq. 9), the straight line unchanged without them, --to a compare results.json,
and reproduce's via trajectory and its one line per finished case."""

from __future__ import annotations

import csv
import hashlib
import json
import math
import re
import types
from pathlib import Path

import numpy as np
import pytest

from posture_opt.commands import reproduce
from posture_opt.commands import trajectory as cmd
from posture_opt.errors import InputError
from posture_opt.problem.build import load_problem
from posture_opt.trajectory import PROFILES, make_profile, plan_trajectory
from posture_opt.trajectory.profiles import time_of_progress
from posture_opt.trajectory.via import ViaPath, spline_coefficients

from test_trajectory import run_cmd  # the trajectory command, run in-process

ROOT = Path(__file__).resolve().parents[1]
CASE3 = ROOT / "problems" / "paper-case3.yaml"
TARGET = np.array([0.03, 0.61, math.radians(-1.0)])
TARGET_POSE = "Px=0.03,Pz=0.61,Ry=-1"
VIA = np.array([0.06, 0.71, math.radians(-4.0)])  # above the line: a curve the body can follow (all steps ok)
VIA_POSE = "Px=0.06,Pz=0.71,Ry=-4"
VIAS = [np.array([0.068, 0.74, math.radians(-1.0)]), np.array([0.05, 0.69, math.radians(-3.0)])]
# sha256 of trajectory.csv of `trajectory paper-case3.yaml --pose Px=0.03,Pz=0.61,Ry=-1` written by the code
# before via points existed (commit f04c170): the file is 10 significant digits, so machine-stable
STRAIGHT_CSV_SHA256 = "55111316be88b726ec54c113927f05241e9b2958be24789fec36e93ec906bcbf"


@pytest.fixture(scope="module")
def problem():
    return load_problem(CASE3)


def path_design_at(traj, t):
    """X(t) on the via path, at any time t [s]."""
    return traj.path.design(traj.profile.s(np.atleast_1d(t)))


# ---- the spline ------------------------------------------------------------------------------
def test_spline_through_points_is_c2_and_a_parabola_for_three_points():
    knots = np.array([0.0, 0.3, 1.0])
    pts = np.array([[0.0, 1.0], [1.0, 3.0], [2.0, 2.0]])
    c = spline_coefficients(knots, pts)
    assert np.allclose(c[:, 3], 0.0, atol=1e-12)  # one quadratic
    four = spline_coefficients(np.array([0, 0.2, 0.7, 1.0]), np.array([[0.0], [1.0], [-1.0], [2.0]]))
    for i in (1, 2):  # values, slopes and curvatures agree at the interior knots
        h = [0.2, 0.5][i - 1]
        left = four[i - 1]
        assert left[0] + left[1] * h + left[2] * h**2 + left[3] * h**3 == pytest.approx(four[i][0], abs=1e-12)
        assert left[1] + 2 * left[2] * h + 3 * left[3] * h**2 == pytest.approx(four[i][1], abs=1e-12)
        assert 2 * left[2] + 6 * left[3] * h == pytest.approx(2 * four[i][2], abs=1e-12)


def test_arc_length_parameterization_is_exact():
    path = ViaPath(np.array([[0.0, 0.0, 0.0], [0.05, 0.04, 0.1], [0.1, 0.0, -0.1]]), [0, 1])
    s = np.linspace(0, 1, 20001)
    X = path.design(s)
    polyline = np.sum(np.linalg.norm(np.diff(X[:, :2], axis=0), axis=1))
    assert polyline == pytest.approx(path.length_m, rel=1e-8)  # eq. 9 against the inscribed polyline
    speed = np.linalg.norm(path.design_rate(s)[:, :2], axis=1)
    assert np.max(np.abs(speed - path.length_m)) < 1e-12 * path.length_m  # |dp/ds| = L: s is the share of L


# ---- the via trajectory ----------------------------------------------------------------------
CASES = [(name, vias) for name in PROFILES for vias in ("one", "two")]


@pytest.mark.parametrize("name, vias", CASES, ids=[f"{n}-{v}" for n, v in CASES])
def test_passes_each_via_point_with_continuous_velocity(problem, name, vias):
    via = [VIA] if vias == "one" else VIAS
    prof = make_profile(name, 4.0)
    traj = plan_trajectory(problem, TARGET, prof, 0.2, via=via)
    assert len(traj.via_steps) == len(via)
    for n, (v, k) in enumerate(zip(via, traj.via_steps)):
        t_k = traj.t_s[k]
        assert t_k == time_of_progress(prof, traj.path.knot_progress[n + 1])
        assert np.max(np.abs(traj.design[k] - v)) < 1e-9  # the sampled step
        assert np.max(np.abs(path_design_at(traj, t_k)[0] - v)) < 1e-9  # the path at the via's time
        # velocity continuous: left and right difference quotients agree (to O(h X''))...
        h = 1e-5
        x0, xl, xr = (path_design_at(traj, t)[0] for t in (t_k, t_k - h, t_k + h))
        left, right = (x0 - xl) / h, (xr - x0) / h
        scale = np.max(np.abs(traj.pose_dot[k]))
        assert np.max(np.abs(left - right)) < 1e-4 * scale
        # ...and equal the analytic X' of the step (design rate times s'), as the two one-sided limits
        design_dot = traj.pose_dot[k][[d.index for d in problem.design]]
        assert np.max(np.abs(0.5 * (left + right) - design_dot)) < 1e-5 * scale
        assert traj.path.rate_jumps()[n] * traj.ds_dt[k] < 1e-12 * scale
        # the test can see a kink: a polyline through the same point turns its velocity by far more
        pts = [traj.design[0], *via, traj.design[-1]]
        d_in, d_out = pts[n + 1] - pts[n], pts[n + 2] - pts[n + 1]
        kink = d_out / np.linalg.norm(d_out[:2]) - d_in / np.linalg.norm(d_in[:2])
        assert np.max(np.abs(kink)) * traj.speed_m_s[k] > 1e3 * 1e-4 * scale
    assert traj.ok, traj.issues[:2]


def test_start_and_end_as_before(problem):
    prof = make_profile("trapezoid", 4.0)
    straight = plan_trajectory(problem, TARGET, prof, 0.2)
    curved = plan_trajectory(problem, TARGET, prof, 0.2, via=[VIA])
    for k in (0, -1):
        assert curved.t_s[k] == straight.t_s[k]
        assert curved.design[k].tobytes() == straight.design[k].tobytes()
        assert curved.q[k].tobytes() == straight.q[k].tobytes()
        assert curved.tau_Nm[k].tobytes() == straight.tau_Nm[k].tobytes()
        assert np.all(curved.pose_dot[k] == 0.0)  # the trapezoid starts and ends at rest, on any path
    assert curved.n_steps == straight.n_steps + 1  # the grid, and the via point's time put in
    assert set(np.round(straight.t_s, 12)) <= set(np.round(curved.t_s, 12))
    assert curved.path_length_m > straight.path_length_m  # a detour


def test_via_on_the_line_gives_the_line(problem):
    prof = make_profile("quintic", 4.0)
    straight = plan_trajectory(problem, TARGET, prof, 0.2)
    mid = 0.5 * (problem.initial_design + TARGET)  # the midpoint: passed at t = T/2, a grid time
    curved = plan_trajectory(problem, TARGET, prof, 0.2, via=[mid])
    assert curved.n_steps == straight.n_steps and curved.t_s[curved.via_steps[0]] == pytest.approx(2.0, abs=1e-12)
    for f in ("design", "pose_dot", "q", "q_dot", "tau_Nm"):
        assert np.max(np.abs(getattr(curved, f) - getattr(straight, f))) < 1e-10, f


def test_joint_velocities_match_finite_differences_on_the_curve(problem):
    prof = make_profile("quintic", 4.0)
    traj = plan_trajectory(problem, TARGET, prof, 0.2, via=[VIA])
    h = 1e-6
    for k in range(1, traj.n_steps - 1):
        qs = [problem.evaluate(path_design_at(traj, traj.t_s[k] + d)[0])["q"] for d in (-h, h)]
        assert np.max(np.abs((qs[1] - qs[0]) / (2 * h) - traj.q_dot[k])) < 1e-5


def test_bulge_past_the_bounds_is_marked(problem):
    via = np.array([0.07, 0.74, math.radians(14.0)])  # near the start in position, far in Ry: Ry overshoots 15 deg
    traj = plan_trajectory(problem, TARGET, make_profile("trapezoid"), 0.2, via=[via])
    assert any("design_bounds:Ry" in s for s in traj.status)
    issue = next(i for i in traj.issues if i["kind"] == "design_bounds")
    assert issue["value"] > 15.0 and issue["limit"] == pytest.approx(15.0) and "outside its bounds" in issue["message"]


# ---- without via points: bit for bit as before -----------------------------------------------
@pytest.mark.parametrize("name", PROFILES, ids=PROFILES)
def test_no_via_is_the_straight_line_bit_for_bit(problem, name):
    prof = make_profile(name, 4.0)
    a = plan_trajectory(problem, TARGET, prof, 0.2)
    b = plan_trajectory(problem, TARGET, prof, 0.2, via=[])
    start = problem.initial_design
    s = prof.s(a.t_s)
    s[0], s[-1] = 0.0, 1.0
    design = start[None, :] + s[:, None] * (TARGET - start)[None, :]
    design[0], design[-1] = start, TARGET
    pose_dot = prof.ds_dt(a.t_s)[:, None] * (problem.pose_of(TARGET) - problem.pose_of(start))[None, :]
    assert a.design.tobytes() == design.tobytes() and a.pose_dot.tobytes() == pose_dot.tobytes()
    for f in ("t_s", "design", "pose_dot", "q", "q_dot", "tau_Nm", "metrics", "closure_max"):
        assert getattr(a, f).tobytes() == getattr(b, f).tobytes(), f
    assert a.via_design is None and a.via_steps == () and a.path is None


def test_no_via_csv_as_before(tmp_path):
    out = tmp_path / "t"
    assert run_cmd(CASE3, "--pose", TARGET_POSE, "--no-figures", "--out", out) == 0
    digest = hashlib.sha256((out / "trajectory.csv").read_bytes()).hexdigest()
    assert digest == STRAIGHT_CSV_SHA256
    summary = json.loads((out / "summary.json").read_text())
    assert "via_points" not in summary and "path" not in summary


# ---- the command -----------------------------------------------------------------------------
def test_command_with_via_writes_and_reports(tmp_path, capsys):
    out = tmp_path / "v"
    assert run_cmd(CASE3, "--pose", TARGET_POSE, "--via", VIA_POSE, "--no-figures", "--out", out) == 0
    text = capsys.readouterr().out
    assert re.search(r"via point 1 \(Px=0\.06, Pz=0\.71, Ry_deg=-4\) at t = [\d.]+ s", text)
    summary = json.loads((out / "summary.json").read_text())
    (v,) = summary["via_points"]
    assert v["design"] == pytest.approx({"Px": 0.06, "Pz": 0.71, "Ry_deg": -4.0}, abs=1e-12)
    assert v["error_si"] < 1e-9 and v["velocity_jump_si"] < 1e-12 and "eq. 9" in summary["path"]
    with open(out / "trajectory.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    row = rows[1 + v["step"]]
    assert float(row[0]) == pytest.approx(v["time_s"], abs=1e-9)
    assert [float(x) for x in row[2:5]] == pytest.approx([0.06, 0.71, -4.0], abs=1e-9)


def test_two_via_points_in_order(tmp_path):
    out = tmp_path / "v2"
    assert run_cmd(CASE3, "--pose", TARGET_POSE, "--via", "Px=0.068,Pz=0.74,Ry=-1", "--via", "Px=0.05,Pz=0.69,Ry=-3",
                   "--no-figures", "--out", out) == 0
    vias = json.loads((out / "summary.json").read_text())["via_points"]
    assert [v["design"]["Px"] for v in vias] == pytest.approx([0.068, 0.05])
    assert vias[0]["time_s"] < vias[1]["time_s"]


@pytest.mark.parametrize("vias, key, found", [
    (["Pz=0.9"], "--via Pz", "0.9"),
    (["Px=0.05", "Ry=20"], "--via #2 Ry", "20"),
    (["Qx=1"], "--via Qx", "'Qx'"),
    (["Px=0.075,Pz=0.75,Ry=3"], "--via", "at the position of the start"),
], ids=["out-of-bounds", "second-out-of-bounds", "unknown-name", "at-the-start"])
def test_bad_via_is_input_error(tmp_path, capsys, vias, key, found):
    argv = [CASE3, "--pose", TARGET_POSE, "--no-figures", "--out", tmp_path / "x"]
    for v in vias:
        argv += ["--via", v]
    with pytest.raises(InputError) as err:
        run_cmd(*argv)
    assert err.value.key == key and found in err.value.found
    assert not (tmp_path / "x").exists()


# ---- --to a compare results.json -------------------------------------------------------------
def compare_doc(problem_name="paper-case3", best="ipopt"):
    def result(solver, status, design):
        return {"problem": problem_name, "solver": solver, "backend": solver, "status": status, "design": design}

    return {"problem": problem_name, "results": [
        result("ga-tuned", "feasible", {"Px": 0.03, "Pz": 0.61, "Ry_deg": -1.0}),
        result("ipopt", "optimal", {"Px": 0.04, "Pz": 0.62, "Ry_deg": -2.0}),
        result("grid", "infeasible", None),
    ], "comparison": {"best_solver": best}}


def write(tmp_path, doc, name="results.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def test_to_compare_results_best_and_chosen(problem, tmp_path):
    path = write(tmp_path, compare_doc())
    best = cmd.design_from_result(problem, str(path))
    assert best.tobytes() == cmd.parse_pose_arg(problem, "Px=0.04,Pz=0.62,Ry=-2").tobytes()
    chosen = cmd.design_from_result(problem, str(path), "ga-tuned")
    assert chosen.tobytes() == cmd.parse_pose_arg(problem, TARGET_POSE).tobytes()


def test_to_compare_results_through_the_command(tmp_path):
    path = write(tmp_path, compare_doc())
    assert run_cmd(CASE3, "--to", path, "--solver", "ga-tuned", "--no-figures", "--out", tmp_path / "a") == 0
    assert run_cmd(CASE3, "--pose", TARGET_POSE, "--no-figures", "--out", tmp_path / "b") == 0
    assert (tmp_path / "a" / "trajectory.csv").read_bytes() == (tmp_path / "b" / "trajectory.csv").read_bytes()


@pytest.mark.parametrize("solver, doc_change, key, found", [
    ("nope", {}, "--solver", "'nope'"),
    ("grid", {}, "results[2].status", "'infeasible'"),
    (None, {"comparison": {"best_solver": None}}, "comparison.best_solver", "none"),
    (None, {"problem": "paper-case1"}, "problem", "'paper-case1'"),
], ids=["unknown-solver", "infeasible-choice", "no-best", "other-problem"])
def test_bad_compare_choice(problem, tmp_path, solver, doc_change, key, found):
    path = write(tmp_path, {**compare_doc(), **doc_change})
    with pytest.raises(InputError) as err:
        cmd.design_from_result(problem, str(path), solver)
    assert err.value.key == key and found in err.value.found
    if key in ("--solver", "comparison.best_solver"):  # the message names the solvers the file has
        assert "ga-tuned (feasible), ipopt (optimal), grid (infeasible)" in err.value.expected


def test_unknown_solver_exits_2_naming_the_solvers(tmp_path, capsys):
    from posture_opt.cli import main

    path = write(tmp_path, compare_doc())
    assert main(["trajectory", str(CASE3), "--to", str(path), "--solver", "nope", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ga-tuned (feasible), ipopt (optimal), grid (infeasible)" in err
    assert not (tmp_path / "o").exists()


def test_solver_with_a_single_result_or_a_pose(problem, tmp_path):
    single = write(tmp_path, {"problem": "paper-case3", "solver": "ipopt", "status": "optimal",
                              "design": {"Px": 0.03, "Pz": 0.61, "Ry_deg": -1.0}}, "result.json")
    assert cmd.design_from_result(problem, str(single), "ipopt").tobytes() == \
        cmd.design_from_result(problem, str(single)).tobytes()
    with pytest.raises(InputError) as err:
        cmd.design_from_result(problem, str(single), "grid")
    assert err.value.key == "solver" and "'ipopt'" in err.value.found
    with pytest.raises(InputError) as err:
        run_cmd(CASE3, "--pose", TARGET_POSE, "--solver", "grid", "--out", tmp_path / "o")
    assert err.value.key == "--solver"


# ---- reproduce: the via trajectory and one line per finished case ----------------------------
def test_reproduce_via_trajectory(problem, tmp_path):
    from posture_opt.report import trajectory_section as report_trajectory
    from posture_opt.study.trajectories import VIA_LIFT_M

    rec = reproduce.via_trajectory(problem, TARGET, tmp_path)
    blocks, note = report_trajectory.blocks(problem, [rec]), report_trajectory.note(problem, rec)
    out = tmp_path / "trajectory-via"
    summary = json.loads((out / "summary.json").read_text())
    (v,) = summary["via_points"]
    mid = 0.5 * (problem.initial_design + TARGET)
    assert v["design"]["Pz"] == pytest.approx(mid[1] + VIA_LIFT_M, abs=1e-12)
    assert v["error_si"] < 1e-9 and summary["ok"]
    assert {"joint_states.json", "joint_trajectory.json", "snapshots.png", "profile.png"} <= set(summary["files"])
    # the figures its report section shows, no others (the joints figure and GIF are the straight line's only)
    assert sorted(p.name for p in out.glob("*.png")) == sorted(f"{s}.png" for s in report_trajectory.VIA_FIGURES)
    assert not (out / "side_view.gif").exists() and all(f in summary["files"] or f == "summary.json"
                                                         for f in (p.name for p in out.iterdir()))
    assert blocks[0].text == "Trajectory through a via point" and "via point" in note
    assert all((tmp_path / f"{b.stem}.png").exists() for b in blocks if hasattr(b, "stem"))


def fake_case(case, problem_path, solver_paths, seed, folder):
    """A stand-in worker (module level: the spawned processes import it): chatty results, no solving."""
    r = [types.SimpleNamespace(solver=Path(p).stem, status="optimal", wall_time_s=0.01 * i)
         for i, p in enumerate(solver_paths)]
    return r, 0.1


def test_parallel_cases_print_one_whole_line_each(tmp_path, capfd, monkeypatch):
    monkeypatch.setattr(reproduce, "_run_case_in_worker", fake_case)
    jobs_in = [(case, types.SimpleNamespace(path=f"p/{case}.yaml"),
                [types.SimpleNamespace(path=f"s/{s}.yaml") for s in reproduce.PROFILES], None)
               for case in reproduce.CASES]
    done = reproduce.run_all(jobs_in, 0, tmp_path, jobs=2)
    assert len(done) == 3
    lines = capfd.readouterr().err.splitlines()
    assert len(lines) == 3, lines
    pattern = r"\[[123]/3\] case[123] done in 0\.1 s: " + ", ".join(f"{s} optimal 0\\.0 s" for s in reproduce.PROFILES)
    assert all(re.fullmatch(pattern, line) for line in lines), lines
    assert sorted(line[1] for line in lines) == ["1", "2", "3"]
    assert sorted(re.search(r"case\d", line).group() for line in lines) == list(reproduce.CASES)
