import math
import shutil
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
SOLVERS = ROOT / "solvers"


@pytest.fixture(scope="session")
def initial_problem():
    from posture_opt.problem.build import load_problem

    return load_problem(PROBLEMS / "paper-initial.yaml")


@pytest.fixture
def problem_copy(tmp_path):
    """Copy problems/ (with robots/) into tmp_path; returns the folder, for editing files."""
    dst = tmp_path / "problems"
    shutil.copytree(PROBLEMS, dst)
    return dst


PAPER_CASES = {1: "paper-case1", 2: "paper-case2", 3: "paper-case3"}
PALM_XZ_M = np.array([0.5164213562, 0.7085786438])  # the palms' target (x, z) in the paper's problems


def case3_curve_residual(px_m, pz_m, ry_rad):
    """Case 3's optimum set: the shoulder (Px + 0.1 sin Ry, Pz + 0.1 cos Ry) 0.5 m behind the
    palm at its height (both arms straight and horizontal); the residual [m] is zero on it."""
    return np.array([px_m + 0.1 * math.sin(ry_rad) - (PALM_XZ_M[0] - 0.5),
                     pz_m + 0.1 * math.cos(ry_rad) - PALM_XZ_M[1]])


@pytest.fixture(scope="module")
def paper_problems():
    """The three paper cases, loaded once per test module, keyed 1, 2, 3."""
    from posture_opt.problem.build import load_problem

    return {c: load_problem(PROBLEMS / f"{n}.yaml") for c, n in PAPER_CASES.items()}


def fake_violations(problem, v_kinematic, v_load) -> dict:
    """``violation`` and ``excess`` columns of an evaluate_batch-shaped dict: v_kinematic (N,) in
    the ik_reach group, v_load (N,) in the load group (torque_limits or statics), 0 elsewhere."""
    names = [g.name for g in problem.constraint_groups]
    load = "torque_limits" if "torque_limits" in names else "statics"
    V = np.zeros((len(v_kinematic), len(names)))
    V[:, names.index("ik_reach")] = v_kinematic
    V[:, names.index(load)] = v_load
    return {"violation": V, "excess": V.copy()}


def run_cli(capsys, *argv):
    """(exit code, stdout, stderr) of the command line run in this process."""
    from posture_opt.cli import main

    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def edit(path, old, new):
    """Replace the first ``old`` of a file by ``new`` (the text must be there)."""
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))
