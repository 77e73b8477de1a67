"""The package as users install it: shipped files found by name wherever a path is taken, the
wheel's package list and data mapping complete, a missing extra named in a clear message.

The wheel itself is built and installed in a fresh environment by .ci/run, which runs
``posture-opt solve paper-case1 --solver ipopt --json`` and ``posture-opt reproduce`` from an
empty folder; here the same lookups are checked in the source tree.
"""

from __future__ import annotations

import json
import sys
import tomllib

import pytest

import posture_opt as po
from posture_opt.cli import main
from posture_opt.config import shipped
from posture_opt.errors import InputError

from conftest import PROBLEMS, ROOT, SOLVERS

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_the_wheel_lists_every_package_and_maps_the_shipped_folders():
    tree = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "posture_opt").rglob("__init__.py")}
    listed = set(PYPROJECT["packages"])
    assert tree == {p for p in listed if not p.startswith("posture_opt._data")}
    mapped = PYPROJECT["package-dir"]
    assert {p for p in listed if p.startswith("posture_opt._data")} == set(mapped)
    for package, folder in mapped.items():
        assert (ROOT / folder).is_dir(), folder
        assert package in PYPROJECT["package-data"]
    assert (ROOT / "posture_opt" / "py.typed").is_file()


def test_shipped_names_are_the_repository_files():
    assert shipped.data_root() == ROOT
    assert shipped.names("problem") == sorted(p.stem for p in PROBLEMS.glob("*.yaml"))
    assert shipped.names("profile") == sorted(p.stem for p in SOLVERS.glob("*.yaml")) == po.shipped_profiles()
    assert "g1" in shipped.names("robot") and "humanoid18" in shipped.names("robot")


def test_a_problem_by_name_is_the_problem_by_path():
    by_name, by_path = po.load_problem("paper-case1"), po.load_problem(PROBLEMS / "paper-case1.yaml")
    assert by_name.path == by_path.path and by_name.name == by_path.name
    a, b = (p.evaluate(p.initial_design)["objective"] for p in (by_name, by_path))
    assert (a == b).all()


def test_an_unknown_name_lists_the_shipped_ones(capsys, tmp_path, monkeypatch):
    with pytest.raises(InputError) as err:
        po.load_problem("paper-case9")
    assert "paper-case1" in str(err.value) and "'paper-case9'" in str(err.value)
    monkeypatch.chdir(tmp_path)
    code, out, err_text = run(capsys, "solve", "paper-case1", "--solver", "no-such-profile")
    assert code == 2 and out == "" and "ga-tuned" in err_text and "'no-such-profile'" in err_text


def test_a_robot_by_name_in_a_problem_file(tmp_path):
    text = (PROBLEMS / "paper-case1.yaml").read_text(encoding="utf-8")
    assert "robot: robots/humanoid18.yaml" in text
    path = tmp_path / "elsewhere.yaml"
    path.write_text(text.replace("robot: robots/humanoid18.yaml", "robot: humanoid18"), encoding="utf-8")
    p = po.load_problem(path)
    assert p.robot.path.resolve() == (PROBLEMS / "robots" / "humanoid18.yaml").resolve()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("robot: robots/humanoid18.yaml", "robot: humanoid99"), encoding="utf-8")
    with pytest.raises(InputError) as err:
        po.load_problem(bad)
    assert "humanoid99" in str(err.value) and "g1" in str(err.value)


def test_solve_by_names_from_an_empty_folder(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = run(capsys, "solve", "paper-case1", "--solver", "ipopt", "--json")
    assert code == 0
    data = json.loads(out)
    api = po.solve(po.load_problem("paper-case1"), "ipopt", seed=0)
    assert data["status"] == api.status == "optimal"
    assert data["objective"]["value"] == api.objective_value
    assert list(tmp_path.iterdir()) == []


def test_a_missing_extra_is_named(monkeypatch):
    monkeypatch.setitem(sys.modules, "yourdfpy", None)  # import yourdfpy -> ModuleNotFoundError
    with pytest.raises(InputError) as err:
        po.load_problem(PROBLEMS / "g1-push-fixed.yaml")
    text = str(err.value)
    assert "'urdf' extra" in text and 'pip install "posture-opt[urdf]"' in text
