"""The Python API refuses bad input with InputError, as documented (never OverflowError,
ValueError, AttributeError, RecursionError, or NaN torques returned as an answer)."""

from __future__ import annotations

import numpy as np
import pytest

import posture_opt as po
from posture_opt.errors import InputError

from conftest import PROBLEMS


@pytest.fixture(scope="module")
def case1():
    return po.load_problem(PROBLEMS / "paper-case1.yaml")


@pytest.fixture(scope="module")
def push_box():
    return po.load_problem(PROBLEMS / "push-box.yaml")


def _deep(n: int) -> dict:
    d: dict = {}
    for _ in range(n):
        d = {"x": d}
    return d


@pytest.mark.parametrize("call, where", [
    (lambda p: p.with_params(box_height_m=10**400), "params.box_height_m"),
    (lambda p: p.with_params(box_height_m="0.8"), "params.box_height_m"),
    (lambda p: p.with_params(box_height_m=float("nan")), "params.box_height_m"),
], ids=["huge-int", "string", "nan"])
def test_with_params_bad_values(push_box, call, where):
    with pytest.raises(InputError) as err:
        call(push_box)
    assert err.value.key == where


@pytest.mark.parametrize("pose, key", [
    ({"Px": "abc"}, "Px"), ({"Px": float("nan")}, "Px"), ({"Px": 10.0}, "Px"), ({"Pz": 10**400}, "Pz"),
    ({"Rx": 1.0}, "Rx"), (np.array([np.nan, 0.7, 0.0]), "Px"), (np.array([0.0, 0.7]), "design"),
    ("abc", "design"),
], ids=["string", "nan", "outside", "huge", "unknown", "nan-vector", "short-vector", "text"])
def test_evaluate_bad_poses(case1, pose, key):
    with pytest.raises(InputError) as err:
        po.evaluate(case1, pose)
    assert err.value.key == key


def test_evaluate_inside_the_box_is_finite(case1):
    s = po.evaluate(case1, {"Px": 0.05})
    assert s["ik_ok"] and all(np.isfinite(j["torque_Nm"]) for j in s["joints"])


@pytest.mark.parametrize("seed", ["abc", 1.5, True], ids=["string", "float", "bool"])
def test_solve_bad_seed(case1, seed):
    with pytest.raises(InputError) as err:
        po.solve(case1, "grid-coarse", seed=seed)
    assert err.value.file == "seed"


def test_solve_takes_a_path_or_a_name_and_refuses_anything_else(tmp_path, case1):
    with pytest.raises(InputError) as err:
        po.solve(str(tmp_path / "a" / "path.yaml"), "ipopt")
    assert "path.yaml" in err.value.file
    with pytest.raises(InputError):
        po.solve(42, "ipopt")
    assert po.evaluate("paper-case1", case1.initial_design)["objective"] == po.evaluate(case1, case1.initial_design)[
        "objective"]


@pytest.mark.parametrize("arg", [None, 3.5, ["problems/paper-case1.yaml"]], ids=["none", "float", "list"])
def test_load_problem_refuses_non_paths(arg):
    with pytest.raises(InputError):
        po.load_problem(arg)


def test_a_5000_deep_dict_is_refused():
    with pytest.raises(InputError) as err:
        po.problem_from_dict(_deep(5000))
    assert "nesting" in err.value.expected


def test_resolver_needs_ipopt(case1):
    with pytest.raises(InputError) as err:
        po.Resolver(case1, "ga-tuned")
    assert err.value.key == "backend" and "'ga'" in err.value.found
    with pytest.raises(InputError):
        po.Resolver(case1, "ipopt", seed="x")


def test_result_reads_short_and_by_name(case1):
    r = po.solve(case1, "ipopt", seed=0)
    text = repr(r)
    assert len(text) < 300 and "status='optimal'" in text and "Px:" in text, text
    assert r.__doc__ and "STATUSES" in r.__doc__
    d = r.to_dict()
    assert d == r.to_json(case1) and d["status"] == "optimal"
    joints = r.joints
    assert list(joints) == [j.name for j in case1.robot.joints]
    first = case1.robot.joints[0]
    assert joints[first.name]["angle_deg"] == pytest.approx(np.degrees(r.q[first.index]))
    assert joints[first.name]["torque_Nm"] == r.tau_Nm[first.index]
