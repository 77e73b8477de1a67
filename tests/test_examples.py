"""Every script of examples/ runs, each in a subprocess from an empty temporary folder (so that
only the installed package and its shipped problems serve it), and prints its check; the
README's quickstart is examples/quickstart.py, and its printed output is the README's."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
README = (ROOT / "README.md").read_text()


def run(script: str, cwd: Path) -> list[str]:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, str(EXAMPLES / script)], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout.splitlines()


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(
        ["quickstart.py", *(s for s, _ in CHECKED)])


CHECKED = [("sweep_parameter.py", "check: the default height gives paper-case1's optimum: True"),
           ("resolver_loop.py", "check: warm and cold answers agree to 1e-6: True"),
           ("urdf_robot.py", "check: the URDF robot gives the YAML robot's torques: True")]


@pytest.mark.parametrize("script, check", CHECKED, ids=[s for s, _ in CHECKED])
def test_example_prints_its_check(tmp_path, script, check):
    assert run(script, tmp_path)[-1] == check


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def without_wall_time(line: str) -> str:
    return re.sub(r"wall_time_s=[0-9.e+-]+", "wall_time_s=...", line)


def test_quickstart_is_the_readmes_and_prints_its_output(tmp_path):
    code = (EXAMPLES / "quickstart.py").read_text()
    assert blocks("python")[0] in code  # the README's block, verbatim, is the script's body
    assert len(blocks("python")[0].strip().splitlines()) <= 10
    printed = [without_wall_time(x) for x in blocks("text")[0].strip().splitlines()]
    assert [without_wall_time(x) for x in run("quickstart.py", tmp_path)] == printed
