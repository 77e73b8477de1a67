"""Trajectory: profiles, the straight-line plan, exact joint velocities, and the command's files."""

from __future__ import annotations

import argparse
import csv
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from posture_opt.commands import trajectory as cmd
from posture_opt.errors import InputError
from posture_opt.problem.build import load_problem
from posture_opt.trajectory import PROFILES, make_profile, plan_trajectory, time_grid

ROOT = Path(__file__).resolve().parents[1]
CASE3 = ROOT / "problems" / "paper-case3.yaml"
TARGET_POSE = "Px=0.03,Pz=0.61,Ry=-1"  # case-3-like: lower, slightly back, arms near straight
TARGET = np.array([0.03, 0.61, math.radians(-1.0)])
UNREACHABLE_POSE = "Px=0.15,Pz=0.8,Ry=15"  # the legs run out of reach past t = 2.6 s


@pytest.fixture(scope="module")
def problem():
    return load_problem(CASE3)


def run_cmd(*argv):
    parser = argparse.ArgumentParser()
    cmd.register(parser.add_subparsers())
    args = parser.parse_args(["trajectory", *map(str, argv)])
    return args.func(args)


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


# ---- profiles ---------------------------------------------------------------------------------
@pytest.mark.parametrize("name", PROFILES, ids=PROFILES)
def test_profile_ends_monotone_and_exact_derivatives(name):
    T = 4.0
    prof = make_profile(name, T)
    t = np.linspace(0, T, 4001)
    s, sd, sdd = prof.s(t), prof.ds_dt(t), prof.d2s_dt2(t)
    assert s[0] == 0.0 and abs(s[-1] - 1.0) < 1e-15
    assert np.all(np.diff(s) > 0)  # strictly increasing progress
    h = 1e-6
    ti = t[1:-1]
    # 1e-7: at the trapezoid's phase changes (s'' jumps by c / t_a) the central difference errs by ~h c / (4 t_a)
    assert np.max(np.abs((prof.s(ti + h) - prof.s(ti - h)) / (2 * h) - sd[1:-1])) < 1e-7
    if name != "trapezoid":  # the trapezoid's s'' jumps at the phase changes, by design
        assert np.max(np.abs((prof.ds_dt(ti + h) - prof.ds_dt(ti - h)) / (2 * h) - sdd[1:-1])) < 1e-6
    assert abs(np.max(sd) - prof.peak_rate) < 1e-12
    if name == "linear":
        assert np.allclose(sd, 1 / T, atol=0, rtol=1e-15)  # eq. 7: constant speed, jumps at the ends
    else:
        assert sd[0] == 0.0 and abs(sd[-1]) < 1e-15
    if name == "quintic":
        assert sdd[0] == 0.0 and abs(sdd[-1]) < 1e-15


@pytest.mark.parametrize("share", [0.1, 0.25, 0.5], ids=["a0.1", "a0.25", "triangular"])
def test_trapezoid_phases(share):
    T = 4.0
    prof = make_profile("trapezoid", T, share)
    ta = share * T
    c = 1 / (T - ta)
    assert prof.ds_dt(ta) == pytest.approx(c) and prof.ds_dt(T / 2) == pytest.approx(c)
    assert prof.d2s_dt2(0.5 * ta) == pytest.approx(c / ta) and prof.d2s_dt2(T - 0.5 * ta) == pytest.approx(-c / ta)
    assert prof.s(ta) == pytest.approx(0.5 * c * ta)  # area under the ramp


def test_time_grid_paper_setting_and_uneven_step():
    t = time_grid(4.0, 0.2)
    assert len(t) == 21 and t[-1] == 4.0 and np.allclose(np.diff(t), 0.2)
    t = time_grid(1.0, 0.3)  # the end is never skipped; the last interval is shorter
    assert np.allclose(t, [0, 0.3, 0.6, 0.9, 1.0])
    assert np.allclose(time_grid(1.0, 1.0), [0, 1])


@pytest.mark.parametrize("duration, dt, key", [(0, 0.2, "--duration"), (-4, 0.2, "--duration"),
                                               (math.nan, 0.2, "--duration"), (4, 0, "--dt"), (4, -0.2, "--dt"),
                                               (4, 5, "--dt"), (4, math.inf, "--dt")],
                         ids=["T=0", "T<0", "T=nan", "dt=0", "dt<0", "dt>T", "dt=inf"])
def test_bad_duration_or_step(duration, dt, key):
    with pytest.raises(InputError) as err:
        time_grid(duration, dt)
    assert err.value.key == key


@pytest.mark.parametrize("kw", [{"name": "cubic"}, {"accel_share": 0.0}, {"accel_share": 0.6}],
                         ids=["bad-name", "share=0", "share>0.5"])
def test_bad_profile_settings(kw):
    with pytest.raises(InputError):
        make_profile(**{"name": "trapezoid", **kw})


# ---- the plan ---------------------------------------------------------------------------------
@pytest.mark.parametrize("name", PROFILES, ids=PROFILES)
def test_plan_hits_ends_closes_contacts_and_progresses(problem, name):
    traj = plan_trajectory(problem, TARGET, make_profile(name), 0.2)
    start = problem.initial_design
    assert traj.ok and traj.n_steps == 21
    assert np.array_equal(traj.design[0], start) and np.array_equal(traj.design[-1], TARGET)
    assert np.array_equal(traj.pose[-1], problem.pose_of(TARGET))
    L = math.hypot(TARGET[0] - start[0], TARGET[1] - start[1])
    assert traj.path_length_m == pytest.approx(L, rel=1e-15)
    assert traj.distance_m[0] == 0.0 and traj.distance_m[-1] == pytest.approx(L, rel=1e-15)
    assert np.all(np.diff(traj.distance_m) > 0)
    if name != "linear":
        assert traj.speed_m_s[0] == 0.0 and abs(traj.speed_m_s[-1]) < 1e-15
    # every step on the straight line (x, z) and Ry on the same profile
    u = (traj.design - start) / (TARGET - start)
    assert np.allclose(u, traj.s[:, None], atol=1e-14)
    assert np.max(traj.closure_max) < 1e-9
    # independent closure: the problem's fk at each step against the contact targets
    fk = problem.f("fk")
    for k in (0, 7, 20):
        for T_c, c in zip(fk(traj.pose[k], traj.q[k]), problem.contacts):
            assert np.linalg.norm(np.array(T_c)[:3, 3] - c.position_m) < 1e-9
    # q, tau and metrics are the problem's own evaluation at each step's design
    ev = problem.evaluate_batch(traj.design)
    assert np.array_equal(traj.q, ev["q"]) and np.array_equal(traj.tau_Nm, ev["tau_Nm"])


@pytest.mark.parametrize("name", PROFILES, ids=PROFILES)
def test_joint_velocities_match_finite_differences_of_the_ik(problem, name):
    """q_dot = (dq/dpose) pose_dot against a central difference (h = 1e-6 s) of the IK along s(t)."""
    prof = make_profile(name)
    traj = plan_trajectory(problem, TARGET, prof, 0.2)
    start = problem.initial_design
    h = 1e-6

    def q_at(t):
        d = start[None, :] + prof.s(t)[:, None] * (TARGET - start)[None, :]
        return problem.evaluate_batch(d)["q"]

    t = traj.t_s[1:-1]  # interior steps: the central difference needs both sides
    fd = (q_at(t + h) - q_at(t - h)) / (2 * h)
    assert np.max(np.abs(fd - traj.q_dot[1:-1])) < 1e-6
    assert np.max(np.abs(traj.q_dot)) > 0.1  # the check is not vacuous [rad/s]
    if name != "linear":
        assert np.max(np.abs(traj.q_dot[[0, -1]])) < 1e-14  # at rest at both ends


def test_snapshots_every_0_8_s(problem):
    traj = plan_trajectory(problem, TARGET, make_profile(), 0.2)
    assert [traj.t_s[i] for i in traj.snapshot_indices()] == pytest.approx([0, 0.8, 1.6, 2.4, 3.2, 4.0])


# ---- the command ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("traj") / "case3"
    status = run_cmd(CASE3, "--pose", TARGET_POSE, "--out", out)
    return status, out


def test_paper_setting_writes_csv_figures_and_gif(paper_run):
    from PIL import Image

    status, out = paper_run
    assert status == 0
    header, rows = read_csv(out / "trajectory.csv")
    assert len(rows) == 21
    for col in ("t_s", "Px_m", "Pz_m", "Ry_deg", "distance_m", "speed_m_s", "q3_r_hip_pitch_deg",
                "qdot3_r_hip_pitch_deg_s", "tau3_r_hip_pitch_Nm", "ratio3_r_hip_pitch_pct", "status"):
        assert col in header, col
    assert sum(h.startswith("q") and h.endswith("_deg") for h in header) == 18
    assert sum(h.startswith("tau") and h.endswith("_Nm") for h in header) == 18
    col = {h: i for i, h in enumerate(header)}
    assert [float(r[col["t_s"]]) for r in rows] == pytest.approx(np.arange(21) * 0.2)
    assert {r[col["status"]] for r in rows} == {"ok"}
    last = rows[-1]
    assert float(last[col["Px_m"]]) == pytest.approx(0.03, abs=1e-12)
    assert float(last[col["Ry_deg"]]) == pytest.approx(-1.0, abs=1e-9)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ok"] and summary["steps"] == 21
    assert summary["snapshot_times_s"] == pytest.approx([0, 0.8, 1.6, 2.4, 3.2, 4.0])
    assert summary["max_closure_residual"] < 1e-9
    for stem in ("profile", "snapshots", "joints"):
        assert (out / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert ET.parse(out / f"{stem}.svg").getroot().tag == "{http://www.w3.org/2000/svg}svg"
    with Image.open(out / "side_view.gif") as gif:
        assert gif.n_frames == 21 and gif.info["duration"] == 200  # real time: 0.2 s a frame
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # no temp dir left behind


def test_target_from_result_json_equals_pose(problem, paper_run, tmp_path):
    result = tmp_path / "result.json"
    result.write_text(json.dumps({"problem": "paper-case3", "status": "feasible",
                                  "design": {"Px": 0.03, "Pz": 0.61, "Ry_deg": -1.0}}))
    out = tmp_path / "from_json"
    assert run_cmd(CASE3, "--to", result, "--out", out, "--no-figures") == 0
    assert (out / "trajectory.csv").read_text() == (paper_run[1] / "trajectory.csv").read_text()


GOOD = {"problem": "paper-case3", "status": "optimal", "design": {"Px": 0.03, "Pz": 0.61, "Ry_deg": -1.0}}


@pytest.mark.parametrize("change, key, found", [
    ({"problem": "other"}, "problem", "'other'"),
    ({"problem": None}, "problem", "None"),
    ({"status": "infeasible"}, "status", "'infeasible'"),
    ({"status": "failed", "design": None}, "status", "'failed'"),
    ({"design": None}, "design", "None"),
    ({"design": {"Px": 0.03, "Pz": 0.61}}, "design.Ry_deg", "keys ['Px', 'Pz']"),
    ({"design": {**GOOD["design"], "Qx": 0.1}}, "design.Qx", "unknown key ['Qx']"),
    ({"design": {"Px": 0.03, "Pz": 0.9, "Ry_deg": 0}}, "design.Pz", "0.9"),
    ({"design": {"Px": True, "Pz": 0.61, "Ry_deg": 0}}, "design.Px", "True"),
], ids=["other-problem", "no-problem", "infeasible", "failed", "no-design", "missing-var", "extra-var",
        "out-of-bounds", "bool"])
def test_bad_result_json(tmp_path, change, key, found):
    result = tmp_path / "result.json"
    result.write_text(json.dumps({**GOOD, **change}))
    with pytest.raises(InputError) as err:
        run_cmd(CASE3, "--to", result, "--out", tmp_path / "x")
    assert (err.value.file, err.value.key) == (str(result), key) and found in err.value.found
    assert not (tmp_path / "x").exists() and [p.name for p in tmp_path.iterdir()] == ["result.json"]


def test_missing_keys_in_result_json(tmp_path):
    result = tmp_path / "result.json"
    result.write_text(json.dumps({"design": GOOD["design"]}))  # a hand-made file: not a result of this problem
    with pytest.raises(InputError) as err:
        run_cmd(CASE3, "--to", result, "--out", tmp_path / "x")
    assert (err.value.key, err.value.found) == ("problem", "no problem key")
    result.write_text(json.dumps({"problem": "paper-case3", "design": GOOD["design"]}))
    with pytest.raises(InputError) as err:
        run_cmd(CASE3, "--to", result, "--out", tmp_path / "x")
    assert (err.value.key, err.value.found) == ("status", "no status key")


@pytest.mark.parametrize("text, line", [('{\n  "problem": "paper-case3",\n  "status": optimal\n}\n', 3),
                                        ("[1, 2]\n", None), ("", 1)], ids=["bad-value-line-3", "a-list", "empty"])
def test_malformed_result_json(tmp_path, text, line):
    result = tmp_path / "result.json"
    result.write_text(text)
    with pytest.raises(InputError) as err:
        run_cmd(CASE3, "--to", result, "--out", tmp_path / "x")
    assert err.value.file == str(result) and err.value.line == line


@pytest.mark.parametrize("extra", [["--duration", "0"], ["--dt", "-0.2"], ["--dt", "5"], ["--dt", "1e-6"]],
                         ids=["T=0", "dt<0", "dt>T", "too-many-steps"])
def test_bad_timing_is_input_error(tmp_path, extra, monkeypatch):
    monkeypatch.setattr("posture_opt.trajectory.plan.plan_trajectory", _no_planning)  # run() imports it when called
    with pytest.raises(InputError):
        run_cmd(CASE3, "--pose", TARGET_POSE, "--out", tmp_path / "x", *extra)
    assert list(tmp_path.iterdir()) == []


def test_step_count_capped():
    from posture_opt.trajectory.profiles import MAX_STEPS

    assert len(time_grid(4.0, 4.0 / MAX_STEPS)) == MAX_STEPS + 1  # the cap itself is allowed
    with pytest.raises(InputError) as err:
        time_grid(4.0, 1e-6)
    assert err.value.key == "--dt" and "duration / dt = 4 s / 1e-06 s = 4e+06 steps; at most 100000" in err.value.found


# ---- the output folder ------------------------------------------------------------------------
def _no_planning(*a, **k):
    raise AssertionError("planned before the output folder was checked")


def test_folder_of_other_files_refused_before_planning(tmp_path, monkeypatch):
    monkeypatch.setattr("posture_opt.trajectory.plan.plan_trajectory", _no_planning)  # run() imports it when called
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.txt").write_text("x")
    with pytest.raises(InputError) as err:
        run_cmd(CASE3, "--pose", "Px=0.1", "--no-figures", "--out", precious)
    assert err.value.key == "--out" and "refusing to replace it" in err.value.found
    assert [p.name for p in precious.iterdir()] == ["thesis.txt"] and (precious / "thesis.txt").read_text() == "x"
    assert [p.name for p in tmp_path.iterdir()] == ["precious"]  # no stage left beside it
    (tmp_path / "afile").write_text("y")
    with pytest.raises(InputError) as err:
        run_cmd(CASE3, "--pose", "Px=0.1", "--no-figures", "--out", tmp_path / "afile")
    assert "is not a folder" in err.value.found and (tmp_path / "afile").read_text() == "y"


@pytest.mark.parametrize("out, earlier", [(".", False), (".", True), ("..", True)],
                         ids=["dot-of-other-files", "dot-an-earlier-output", "dot-dot"])
def test_working_folder_refused_without_traceback(tmp_path, monkeypatch, capsys, out, earlier):
    from posture_opt import cli
    from posture_opt.report.atomic import MARKER

    monkeypatch.setattr("posture_opt.trajectory.plan.plan_trajectory", _no_planning)  # run() imports it when called
    here = tmp_path / "work" / "here"
    here.mkdir(parents=True)
    (here / (MARKER if earlier else "notes.txt")).write_text("x")
    monkeypatch.chdir(here)
    assert cli.main(["trajectory", str(CASE3), "--pose", "Px=0.1", "--no-figures", "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: command line: key '--out'") and "Traceback" not in err
    assert "working folder" in err
    assert sorted(p.name for p in here.iterdir()) == [MARKER if earlier else "notes.txt"]
    assert [p.name for p in here.parent.iterdir()] == ["here"]  # no ..old-* / ..stage-* folders


def test_earlier_output_replaced_as_a_whole(tmp_path):
    from posture_opt.report.atomic import MARKER

    out = tmp_path / "run"
    assert run_cmd(CASE3, "--pose", TARGET_POSE, "--no-figures", "--out", out) == 0
    assert (out / MARKER).exists()
    (out / "stale.txt").write_text("left by hand inside an earlier output")
    assert run_cmd(CASE3, "--pose", "Px=0.1", "--no-figures", "--out", out) == 0
    from posture_opt.trajectory.exports import FILES

    names = {p.name for p in out.iterdir()} - {".gitignore"}  # report.atomic's own file, where it writes one
    assert names == {MARKER, "trajectory.csv", "summary.json", *FILES}  # stale.txt gone
    assert [p.name for p in tmp_path.iterdir()] == ["run"]


def test_unreachable_step_reported_and_written(tmp_path, capsys):
    out = tmp_path / "bad"
    out.mkdir()  # an empty folder is (re)placed
    assert run_cmd(CASE3, "--pose", UNREACHABLE_POSE, "--out", out, "--no-figures") == 3
    err = capsys.readouterr().err
    assert "t = 2.800 s: IK cannot reach right_leg (r_sole)" in err
    assert "reach margin -0.007893" in err
    header, rows = read_csv(out / "trajectory.csv")
    assert len(rows) == 21
    status = [r[header.index("status")] for r in rows]
    assert status[:14] == ["ok"] * 14 and status[14] == "unreachable:right_leg"
    assert status[-1] == "unreachable:right_leg;unreachable:left_leg"
    summary = json.loads((out / "summary.json").read_text())
    assert not summary["ok"] and summary["failed_steps"] == 7
    first = summary["issues"][0]
    assert (first["time_s"], first["kind"], first["limb"]) == (pytest.approx(2.8), "unreachable", "right_leg")
    assert first["value"] == pytest.approx(-0.007893, abs=1e-6)


def test_torque_limit_step_reported(tmp_path, capsys):
    """A robot whose left hip pitch is limited to 50 Nm: the initial posture's -57.5 Nm passes it."""
    robot_src = (ROOT / "problems" / "robots" / "humanoid18.yaml").read_text()
    line = next(ln for ln in robot_src.splitlines() if "name: l_hip_pitch" in ln)
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "humanoid18.yaml").write_text(
        robot_src.replace(line, line.replace("torque_max_Nm: 189.8", "torque_max_Nm: 50.0")))
    problem_path = tmp_path / "case3-weak-hip.yaml"
    problem_path.write_text(CASE3.read_text())
    out = tmp_path / "weak"
    assert run_cmd(problem_path, "--pose", TARGET_POSE, "--out", out, "--no-figures") == 3
    err = capsys.readouterr().err
    assert "t = 0.000 s: joint 9 l_hip_pitch torque -57.5000 Nm exceeds its limit 50 Nm" in err
    summary = json.loads((out / "summary.json").read_text())
    kinds = {(i["kind"], i["joint"], i["limb"]) for i in summary["issues"]}
    assert kinds == {("torque_limit", "l_hip_pitch", "left_leg")}
    assert summary["failed_steps"] == 21  # |tau_9| stays above 50 Nm all the way (28 % of 189.8 = 53 Nm)
    # a problem that does not declare torque limits as constraints: the same torques are no failure
    problem_path.write_text(CASE3.read_text().replace("constraints: [torque_limits, ik_exists]",
                                                      "constraints: [ik_exists]"))
    capsys.readouterr()
    assert run_cmd(problem_path, "--pose", TARGET_POSE, "--out", tmp_path / "free", "--no-figures") == 0


def test_singular_target_has_finite_joint_speeds():
    """Case 3's optimum has the arms exactly straight (reach margin 0): dq/dp is infinite there,
    yet the approach has a finite joint speed, the one-sided limit of the exact IK angles."""
    from conftest import PROBLEMS

    p = load_problem(PROBLEMS / "paper-case3.yaml")
    # a straight-arm pose: shoulder at the palm's height, 0.5 m behind it
    ry = math.radians(4.0)
    target = np.array([0.5164213562 - 0.5 - 0.1 * math.sin(ry), 0.7085786438 - 0.1 * math.cos(ry), ry])
    assert p.evaluate(target)["reach_margin"][2] == pytest.approx(0.0, abs=1e-12)
    tr = plan_trajectory(p, target, make_profile("trapezoid", 4.0), 0.2)
    assert tr.ok and np.all(np.isfinite(tr.q_dot))
    # against a backward difference of the exact angles just before the end
    h = 1e-6
    s_h = float(make_profile("trapezoid", 4.0).s(np.array([4.0 - h]))[0])
    q_h = p.evaluate(p.initial_design + s_h * (target - p.initial_design))["q"]
    np.testing.assert_allclose(tr.q_dot[-1], (tr.q[-1] - q_h) / h, atol=1e-3)
    assert abs(tr.q_dot[-1][13]) > 0.1  # the right elbow arrives moving


def _straight_arm_target(dx_m: float = 0.0) -> np.ndarray:
    """Both arms straight at the end (shoulder at the palm's height, 0.5 m behind it), moved by dx."""
    ry = math.radians(4.0)
    return np.array([0.5164213562 - 0.5 - 0.1 * math.sin(ry) + dx_m, 0.7085786438 - 0.1 * math.cos(ry), ry])


@pytest.mark.parametrize("dx, reached", [(-1e-10, True), (1e-10, True), (-3e-9, False)],
                         ids=["margin=-1e-9:reached", "margin=+1e-9", "margin=-3e-8:not-reached"])
def test_reach_tolerance_is_summarys(problem, dx, reached):
    """Straight arms moved by dx leave a reach margin of about 10 per m of dx: the plan marks a
    step exactly when summary.unreachable_limbs does (reach margin below minus the problem's
    tolerance), and at a reached straight end the elbows take the one-sided limit, not the
    clamped IK's 0."""
    from posture_opt.problem.views import unreachable_limbs

    target = _straight_arm_target(dx)
    ev = problem.evaluate(target)
    arms = ev["reach_margin"][2:]
    assert np.all(np.abs(arms) < 5 * problem.tolerance) and (np.min(arms) < 0) == (dx < 0)  # the case is as meant
    assert (not unreachable_limbs(problem, ev)) == reached
    tr = plan_trajectory(problem, target, make_profile("trapezoid", 4.0), 0.2)
    assert (tr.status[-1] == "ok") == reached
    if reached:
        exact = plan_trajectory(problem, _straight_arm_target(0.0), make_profile("trapezoid", 4.0), 0.2)
        assert abs(exact.q_dot[-1][13]) > 0.4  # the right elbow arrives moving (see the next test)
        # not the clamped IK's 0: the one-sided limit, which at a straight limb goes as
        # sqrt(distance to straightness), so 1e-10 m off the exact end moves it by up to ~25 %
        np.testing.assert_allclose(tr.q_dot[-1], exact.q_dot[-1], rtol=0.25, atol=1e-9)
        assert abs(tr.q_dot[-1][13]) > 0.3
    else:
        assert tr.status[-1] == "unreachable:right_arm;unreachable:left_arm" and np.all(np.isnan(tr.q_dot[-1]))


def test_singular_end_of_the_quintic_is_at_rest(problem):
    """s' = s'' = 0 at the quintic's end: the straight elbow's angle goes as (T - t)^(3/2), speed -> 0."""
    tr = plan_trajectory(problem, _straight_arm_target(), make_profile("quintic", 4.0), 0.2)
    assert tr.ok and np.array_equal(tr.q_dot[-1], np.zeros(18))
    h = 1e-3  # the backward quotient shrinks like sqrt(h)
    s_h = float(make_profile("quintic", 4.0).s(np.array([4.0 - h]))[0])
    q_h = problem.evaluate(problem.initial_design + s_h * (_straight_arm_target() - problem.initial_design))["q"]
    assert abs((tr.q[-1][13] - q_h[13]) / h) < 0.05


# ---- figures ----------------------------------------------------------------------------------
def test_figures_are_byte_stable(problem, paper_run, tmp_path):
    """A second write of the same trajectory gives the same bytes (no SVG date, fixed ids): the
    reproduce report's trajectory folder only changes when the trajectory does."""
    from posture_opt.plotting.trajectory_plots import write_figures

    traj = plan_trajectory(problem, TARGET, make_profile(), 0.2)
    names = write_figures(tmp_path, problem, traj)
    assert len(names) == 7
    for name in names:
        assert (tmp_path / name).read_bytes() == (paper_run[1] / name).read_bytes(), name
    svg = (tmp_path / "joints.svg").read_text()
    assert "<dc:date>" not in svg and "<dc:format>image/svg+xml</dc:format>" in svg


def test_save_figure_shared_by_the_report(tmp_path):
    """report.figures.save is plotting.save.save_figure (the one stable-SVG setting)."""
    from matplotlib.figure import Figure

    from posture_opt.plotting.save import save_figure
    from posture_opt.report import case_figures as report_figs

    def fig():
        f = Figure(figsize=(2, 2))
        f.subplots().plot([0, 1], [1, 0], "o-")
        return f

    a = report_figs.save(fig(), tmp_path / "a", "figures/x")
    b = save_figure(fig(), tmp_path / "b", "figures/x", dpi=110)
    assert [p.relative_to(tmp_path / "a") for p in a] == [Path("figures/x.png"), Path("figures/x.svg")]
    for pa, pb in zip(a, b):
        assert pa.read_bytes() == pb.read_bytes()
    assert "<dc:date>" not in a[1].read_text()


class _Steps:
    """What gif_frames reads of a Trajectory: the time steps."""

    def __init__(self, duration_s, dt_s):
        self.t_s = time_grid(duration_s, dt_s)
        self.n_steps = len(self.t_s)


@pytest.mark.parametrize("T, dt, frames, frame_s", [(4.0, 0.2, 21, 0.2), (4.0, 0.04, 101, 0.04),
                                                  (4.0, 0.002, 101, 0.04),
                                                  (4.0, 4e-5, 101, 0.04), (1.0, 0.3, 5, 0.3), (100.0, 0.04, 229, 0.44)],
                         ids=["paper", "25fps", "dt=2ms", "max-steps", "uneven", "long"])
def test_gif_frames_real_time_and_capped(T, dt, frames, frame_s):
    from posture_opt.plotting.trajectory_plots import GIF_MAX_FRAMES, gif_frames

    steps = _Steps(T, dt)
    idx, seconds = gif_frames(steps)
    assert len(idx) == frames <= GIF_MAX_FRAMES + 1 and seconds == pytest.approx(frame_s)
    assert idx[0] == 0 and idx[-1] == steps.n_steps - 1 and np.all(np.diff(idx) > 0)
    stride = idx[1] - idx[0]
    assert np.all(np.diff(idx)[:-1] == stride)  # evenly spaced but for the last (always shown)


def test_gif_of_small_steps_is_subsampled(problem, tmp_path):
    from PIL import Image

    from posture_opt.plotting.trajectory_plots import write_gif

    traj = plan_trajectory(problem, TARGET, make_profile("trapezoid", 0.4), 0.01)  # 41 steps of 10 ms
    assert write_gif(tmp_path / "v.gif", problem, traj) == 11
    with Image.open(tmp_path / "v.gif") as gif:
        assert gif.n_frames == 11 and gif.info["duration"] == 40  # every 4th step, still real time
