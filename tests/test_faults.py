"""Faults from outside (issue 14): SIGTERM, a full disk, Ctrl-C inside solvers, a mount point.

Each ends in one message and the documented exit status (1 output not written, 2 bad input,
130 Ctrl-C, 143 SIGTERM), with no stage folder or temporary file left and an earlier report
untouched.
"""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from posture_opt.cli import main

from conftest import PROBLEMS, SOLVERS

CASE1 = str(PROBLEMS / "paper-case1.yaml")


def _quick_ga(tmp_path) -> str:
    path = tmp_path / "ga-quick.yaml"
    path.write_text("name: ga-quick\nbackend: ga\noptions: {population: 10, generations: 3, progress: false}\n")
    return str(path)


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir()
                  if ".stage-" in p.name or ".old-" in p.name or p.name.endswith(".tmp"))


def test_sigterm_during_compare_cleans_up_and_exits_143(tmp_path):
    out = tmp_path / "rep"
    env = os.environ | {"MPLBACKEND": "Agg"}
    slow = tmp_path / "grid-slow.yaml"
    slow.write_text("name: grid-slow\nbackend: grid\noptions: {resolution: 120}\n")  # 1.7 M cells: seconds
    proc = subprocess.Popen([sys.executable, "-m", "posture_opt.cli", "compare", CASE1, "--solver", str(slow),
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    t0 = time.time()
    while time.time() - t0 < 60 and not any(".stage-" in p.name for p in tmp_path.iterdir()):
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    code = proc.wait(60)
    err = proc.stderr.read().decode()
    assert code == 143 and "terminated" in err and "Traceback" not in err, err[-1500:]
    assert _leftovers(tmp_path) == [] and not out.exists()


def test_full_disk_during_solve_out(tmp_path, capsys, monkeypatch):
    real = Path.write_text

    def full(self, *a, **k):
        if self.name.endswith(".tmp"):
            real(self, "partial", encoding="utf-8")  # some bytes made it, then the disk filled
            raise OSError(errno.ENOSPC, "No space left on device", str(self))
        return real(self, *a, **k)

    monkeypatch.setattr(Path, "write_text", full)
    code = main(["solve", CASE1, "--solver", _quick_ga(tmp_path), "--out", str(tmp_path / "res")])
    err = capsys.readouterr().err
    assert code == 1 and "No space left on device" in err and "Traceback" not in err
    assert _leftovers(tmp_path / "res") == [] and not (tmp_path / "res" / "result.json").exists()


def test_full_disk_during_compare_keeps_the_earlier_report(tmp_path, capsys, monkeypatch):
    out = tmp_path / "rep"
    assert main(["compare", CASE1, "--solver", _quick_ga(tmp_path), "--out", str(out)]) == 0
    before = (out / "report.md").read_bytes()
    import posture_opt.report.case as case

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", "report.html")

    monkeypatch.setattr(case, "write_case_report", full)
    capsys.readouterr()
    code = main(["compare", CASE1, "--solver", _quick_ga(tmp_path), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and "No space left on device" in err and "Traceback" not in err
    assert (out / "report.md").read_bytes() == before and _leftovers(tmp_path) == []


def test_ctrl_c_in_the_ga_stops_compare_and_keeps_the_earlier_report(tmp_path, capsys, monkeypatch):
    out = tmp_path / "rep"
    ga = _quick_ga(tmp_path)
    assert main(["compare", CASE1, "--solver", ga, "--out", str(out)]) == 0
    before = (out / "report.md").read_bytes()
    from posture_opt.backends import ga as ga_mod

    def interrupted(self, pop):
        if self.evaluations > 0:
            raise KeyboardInterrupt  # Ctrl-C after generation 0: the GA keeps its best so far
        return real(self, pop)

    real = ga_mod._Run.evaluate
    monkeypatch.setattr(ga_mod._Run, "evaluate", interrupted)
    capsys.readouterr()
    code = main(["compare", CASE1, "--solver", ga, "--solver", str(SOLVERS / "ipopt.yaml"), "--out", str(out)])
    assert code == 130 and "interrupted" in capsys.readouterr().err
    assert (out / "report.md").read_bytes() == before and _leftovers(tmp_path) == []
    # solve keeps its own best so far, labelled, and still exits 130
    code = main(["solve", CASE1, "--solver", ga, "--json"])
    out_text = capsys.readouterr().out
    assert code == 130 and '"interrupted": true' in out_text


def test_ctrl_c_inside_a_casadi_call_is_an_interruption(monkeypatch):
    """CasADi turns Ctrl-C into a SystemError whose context is the KeyboardInterrupt: not a
    'failed' row of the report but an interruption."""
    from posture_opt.api import load_problem, load_profile
    from posture_opt.backends import grid
    from posture_opt.solving.runner import run_profile

    def casadi_like(*a, **k):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt:
            raise SystemError("<built-in function Function_call> returned a result with an exception set")

    monkeypatch.setattr(grid, "_coarse", casadi_like)
    with pytest.raises(KeyboardInterrupt):
        run_profile(load_problem(CASE1), load_profile("grid-coarse"), 0)


def test_out_on_a_mount_point_is_refused_before_solving(tmp_path, capsys, monkeypatch):
    target = tmp_path / "volume"
    target.mkdir()
    real = os.path.ismount
    monkeypatch.setattr(os.path, "ismount", lambda p: Path(p) == target or real(p))
    import posture_opt.study.run as study

    monkeypatch.setattr(study, "run_comparison", lambda *a, **k: pytest.fail("solved before checking --out"))
    code = main(["compare", CASE1, "--solver", _quick_ga(tmp_path), "--out", str(target)])
    err = capsys.readouterr().err
    assert code == 2 and "mount point" in err and str(target / "report") in err


@pytest.mark.parametrize("flag", ["--mu-sole", "--mu-palm"])
def test_statics_friction_flags_are_named(capsys, flag):
    code = main(["statics", str(PROBLEMS / "push-max.yaml"), flag, "-1"])
    err = capsys.readouterr().err
    assert code == 2 and f"key '{flag}'" in err and "found -1.0" in err


def test_resource_limits_of_profiles(tmp_path, capsys):
    """A population of 10^12 or a grid of 10^15 cells is bad input (exit 2), not an out-of-memory run."""
    ga = tmp_path / "huge-ga.yaml"
    ga.write_text("name: huge\nbackend: ga\noptions: {population: 1000000, generations: 1000000}\n")
    assert main(["validate", str(ga)]) == 2 and "evaluations" in capsys.readouterr().err
    grid = tmp_path / "huge-grid.yaml"
    grid.write_text("name: huge\nbackend: grid\noptions: {resolution: 100000}\n")
    assert main(["solve", CASE1, "--solver", str(grid)]) == 2
    assert "1e+09 cells" in capsys.readouterr().err


def test_a_long_grid_says_so_before_it_starts(capsys, monkeypatch):
    from posture_opt.backends import grid

    monkeypatch.setattr(grid, "_coarse", lambda *a, **k: (_ for _ in ()).throw(KeyboardInterrupt))
    with pytest.raises(KeyboardInterrupt):
        from posture_opt.api import load_problem, load_profile
        from posture_opt.solving.runner import run_profile

        run_profile(load_problem(PROBLEMS / "push-max.yaml"), load_profile("grid"), 0)
    assert "each a statics program: about" in capsys.readouterr().err


def test_ctrl_c_while_the_cli_imports_is_exit_130(monkeypatch, capsys):
    """The console script (posture_opt._entry.run) turns a Ctrl-C during the CLI's own import into 130."""
    import builtins

    from posture_opt import _entry

    real = builtins.__import__

    def interrupted(name, *a, **k):
        if name == "cli" or name.endswith(".cli"):
            raise KeyboardInterrupt
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", interrupted)
    with pytest.raises(SystemExit) as exc:
        _entry.run()
    assert exc.value.code == 130 and "interrupted" in capsys.readouterr().err


def test_full_disk_during_trajectory(tmp_path, capsys, monkeypatch):
    """ENOSPC while the trajectory's files are written: one message, exit 1, no stage folder left."""
    import posture_opt.trajectory.exports as exports

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", "joint_states.json")

    monkeypatch.setattr(exports, "write_exports", full)
    out = tmp_path / "traj"
    case3 = str(PROBLEMS / "paper-case3.yaml")
    code = main(["trajectory", case3, "--pose", "Px=0.03,Pz=0.65,Ry=-5", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and "No space left on device" in err and "Traceback" not in err
    assert _leftovers(tmp_path) == [] and not out.exists()


def test_validate_refuses_an_unreachable_initial_pose(problem_copy, capsys):
    """validate: a problem that loads but starts from an unreachable pose is an error (exit 2), in words."""
    path = problem_copy / "paper-case1.yaml"
    text = path.read_text()
    old = "Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}"
    assert old in text
    path.write_text(text.replace(old, "Px: {lower: -0.60, upper: 0.15, unit: m, initial: -0.55}"))
    code = main(["validate", str(path)])
    out, err = capsys.readouterr()
    assert code == 2 and "ok (problem)" not in out and "Traceback" not in err
    assert err.startswith(f"error: {path}:") and "key 'body_pose.design'" in err
    assert "the initial pose (Px=-0.55, Pz=0.75, Ry_deg=0) is not reachable" in err and "left_arm (l_palm)" in err
