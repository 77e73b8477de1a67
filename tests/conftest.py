import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"
SOLVERS = ROOT / "solvers"


@pytest.fixture(scope="session")
def initial_problem():
    from posture_opt.problem import load_problem

    return load_problem(PROBLEMS / "paper-initial.yaml")


@pytest.fixture
def problem_copy(tmp_path):
    """Copy problems/ (with robots/) into tmp_path; returns the folder, for editing files."""
    dst = tmp_path / "problems"
    shutil.copytree(PROBLEMS, dst)
    return dst
