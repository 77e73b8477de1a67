"""The push's size and direction (and the weight) as problem parameters (issue 12).

They are inputs of the compiled statics Functions (statics/lp.py, balanced.py) and entries of
the statics NLPs' ``p`` (backends/ipopt/equilibrium_nlp.py), and data of the push trade-off's programs
(statics/tradeoff.py), so ``problem.with_params`` of any of them compiles nothing: every compile is
counted here. The answers (IPOPT, the grid) equal, to 1e-9,
those of the problem written with the values themselves; the LP's largest push along a new
direction equals cvxpy's reference program built for that direction.
"""

from __future__ import annotations

import collections
import copy

import numpy as np
import pytest
import yaml

import posture_opt as po
from posture_opt.backends import grid
from posture_opt.backends.ipopt import backend as ipopt, nlp
from posture_opt.backends.base import Profile
from posture_opt.statics import balanced, lp
from posture_opt.statics.contacts import posture_data, statics_spec
from posture_opt.statics.equilibrium import Statics

from conftest import PROBLEMS

# the push-box problem (palms on a box; max_push_force) with the direction and the weight as
# parameters, and balanced case 1 (a torque objective with the push fixed) with the push size
# and direction as parameters; the defaults are the files' values
PUSH_PARAMS = {"push_dir_x": 1.0, "push_dir_z": 0.0, "weight": 360.0}
BALANCED_PARAMS = {"push": 120.0, "push_dir_x": 1.0, "push_dir_z": 0.0}
PUSH_VALUES = [{"push_dir_z": 0.15}, {"push_dir_x": 0.9, "push_dir_z": -0.1, "weight": 380.0},
               {"box_height_m": 0.74, "push_dir_z": 0.05}]
BALANCED_VALUES = [{"push": 100.0}, {"push": 135.0, "push_dir_z": 0.1}]


def problem_dict(name: str, params: dict) -> dict:
    data = yaml.safe_load((PROBLEMS / f"{name}.yaml").read_text())
    data["params"] = dict(data.get("params") or {}) | params
    push = data["statics"]["push"]
    push["direction"] = ["$push_dir_x", 0, "$push_dir_z"]
    if "push" in params:
        push["force_N"] = "$push"
    if "weight" in params:
        data["statics"]["weight_N"] = "$weight"
    return data


def written(data: dict, values: dict) -> dict:
    """The dict with every $name replaced by its value (values over the defaults), no params."""
    current = dict(data["params"]) | values
    out = copy.deepcopy(data)
    del out["params"]

    def sub(node):
        if isinstance(node, dict):
            return {k: sub(v) for k, v in node.items()}
        if isinstance(node, list):
            return [sub(v) for v in node]
        return current[node[1:]] if isinstance(node, str) and node.startswith("$") else node

    return sub(out)


def small(module, **options) -> Profile:
    return Profile(f"test-{module.name}", module.name, "", module.Options(**options))


PROFILES = {"ipopt": lambda: small(ipopt, n_starts=3, starts_from="sample", statics_sample_size=64),
            "grid": lambda: small(grid, resolution=7, top_k=2, points=3, iterations=12, boundary_lines=1)}


@pytest.fixture
def compiles(monkeypatch):
    """Counts of every compile of a statics program's Function and of every IPOPT NLP (by name)."""
    counts = collections.Counter()

    def count(module, fn_name, key):
        real = getattr(module, fn_name)

        def counted(*a, **k):
            counts[key(a)] += 1
            return real(*a, **k)

        monkeypatch.setattr(module, fn_name, counted)

    count(nlp, "compile_nlp", lambda a: a[0])
    count(lp, "lp_function", lambda a: f"statics_lp_{a[2]}")
    count(balanced, "program_function", lambda a: f"balanced_{a[2]}")
    return counts


CASES = {"push-box": (PUSH_PARAMS, PUSH_VALUES, "push_nlp"),
         "balanced-case1": (BALANCED_PARAMS, BALANCED_VALUES, "balanced_nlp")}


@pytest.mark.parametrize("name", sorted(CASES))
def test_push_params_compile_nothing_and_match_written_problems(compiles, name):
    params, values, nlp_name = CASES[name]
    data = problem_dict(name, params)
    base = po.problem_from_dict(data, base_dir=PROBLEMS)
    profiles = {k: make() for k, make in PROFILES.items()}
    first = {k: po.solve(base, prof, seed=0) for k, prof in profiles.items()}
    assert all(r.found for r in first.values()), {k: r.message for k, r in first.items()}
    before = dict(compiles)
    assert before[nlp_name] == 1 and sum(v for k, v in before.items() if k != nlp_name) >= 1, before
    shared = base._push_objective()
    moved = [base.with_params(**v) for v in values]
    answers = [{k: po.solve(p, prof, seed=0) for k, prof in profiles.items()} for p in moved]
    assert dict(compiles) == before  # no Function and no NLP compiled again
    for p in moved:  # the same programs, bound to other values
        assert p._push_objective().statics._fast is shared.statics._fast
        assert getattr(p._push_objective(), "program", None) is getattr(shared, "program", None)
        assert "push_direction" in next(iter(shared.statics._fast.values())).fn.name_in()
    for v, p, got in zip(values, moved, answers):
        ref_problem = po.problem_from_dict(written(data, v), base_dir=PROBLEMS)
        assert p.statics == ref_problem.statics, v
        for k, prof in profiles.items():
            ref = po.solve(ref_problem, prof, seed=0)
            assert got[k].status == ref.status and got[k].found, (v, k, got[k].message, ref.message)
            assert got[k].objective_value == pytest.approx(ref.objective_value, abs=1e-9, rel=1e-9), (v, k)
            # the parameters matter: not the base problem's answer
            assert abs(got[k].objective_value - first[k].objective_value) > 1e-3, (v, k)
            np.testing.assert_allclose(got[k].violations["statics"], ref.violations["statics"], atol=1e-12)


def test_lp_push_along_a_new_direction_equals_the_reference_program():
    """The LP (direction an input of its compiled Function) against cvxpy's program built for the
    spec of that direction, at the initial posture and a moved one."""
    base = po.problem_from_dict(problem_dict("push-box", PUSH_PARAMS), base_dir=PROBLEMS)
    for v in ({"push_dir_z": 0.3}, {"push_dir_x": 0.8, "push_dir_z": -0.2, "weight": 400.0}):
        p = base.with_params(**v)
        d = np.array([v.get("push_dir_x", 1.0), 0.0, v["push_dir_z"]])
        spec = statics_spec(p, push_direction=d)
        np.testing.assert_allclose(p._push_objective().spec.push_direction, d / np.linalg.norm(d), atol=1e-15)
        reference = Statics(spec, p.robot.n_joints, direct=False)
        for design in (p.initial_design, p.initial_design + np.array([0.03, -0.05, 0.1])):
            ev = p.evaluate(design)
            data = posture_data(p, ev["pose"], ev["q"])
            ref = reference.solve(data, v.get("weight", 360.0), None, "max_push")
            assert ref.path == "cvxpy" and ref.ok
            assert ev["objective"][0] == pytest.approx(ref.value, abs=1e-6, rel=1e-7), v


def test_resolver_and_sweep_over_a_push_param(compiles, tmp_path):
    """A Resolver over the push direction re-uses its NLP and answers as cold solves; a sweep
    worker's points re-use theirs (solve_point, in this process), and a sweep on the local
    cluster gives the answers of separate solves."""
    from posture_opt.solving.resolve import Resolver
    from posture_opt.study.sweep_run import parse_param, run_sweep, solve_point

    data = problem_dict("push-box", PUSH_PARAMS)
    data["robot"] = str(PROBLEMS / data["robot"])
    path = tmp_path / "push-dir.yaml"
    path.write_text(yaml.safe_dump(data))
    prof_path = tmp_path / "quick.yaml"
    prof_path.write_text("name: quick\nbackend: ipopt\noptions: {n_starts: 2, statics_sample_size: 64}\n")
    base = po.load_problem(path)
    prof = po.load_profile(prof_path)

    R = Resolver(base, prof, seed=0)
    R.resolve(push_dir_z=0.0)
    R.resolve(push_dir_z=0.01)  # the warm NLP compiled (once) here
    before = dict(compiles)
    for z in (0.02, 0.04, 0.06):
        warm = R.resolve(push_dir_z=z)
        cold = po.solve(base.with_params(push_dir_z=z), prof, seed=0)
        assert warm.found and cold.found, (z, warm.message, cold.message)
        assert warm.objective_value == pytest.approx(cold.objective_value, rel=1e-6, abs=1e-9), z
    assert dict(compiles) == before and R.fallbacks == 0

    rows = [solve_point(str(path), str(prof_path), {"push_dir_z": z}, 1) for z in (0.0, 0.1, 0.2)]
    in_worker = compiles["push_nlp"] - before["push_nlp"]
    assert in_worker == 1, compiles  # the worker's own load of the file, then none per point
    done = run_sweep(path, prof_path, [parse_param("push_dir_z=0.0:0.2:3")], tmp_path / "s", seed=1, workers=2)
    assert len(done) == 3
    for k, row in done.items():
        assert row["status"] == rows[k]["status"] == "optimal", row["message"]
        assert row["objective"] == pytest.approx(rows[k]["objective"], abs=1e-9, rel=1e-9), k
    assert rows[0]["objective"] != pytest.approx(rows[2]["objective"], abs=1e-3)


@pytest.mark.parametrize("values, fragment", [
    ({"push_dir_x": 0.0, "push_dir_z": 0.0}, "push_dir_x = 0 (component 0), push_dir_z = 0 (component 2)"),
    ({"push_dir_x": float("inf")}, "finite"),
    ({"weight": -5.0}, "statics.weight_N"),
], ids=["zero-direction", "infinite-component", "negative-weight"])
def test_bad_push_values_are_input_errors(values, fragment):
    base = po.problem_from_dict(problem_dict("push-box", PUSH_PARAMS), base_dir=PROBLEMS)
    with pytest.raises(po.InputError) as err:
        base.with_params(**values)
    assert fragment in str(err.value)
    bad = problem_dict("push-box", PUSH_PARAMS | {"push_dir_x": 0.0})
    with pytest.raises(po.InputError, match="push_dir_x = 0"):
        po.problem_from_dict(bad | {"statics": bad["statics"] | {"push": {"direction": ["$push_dir_x", 0, 0]}}},
                             base_dir=PROBLEMS)


def test_push_tradeoff_programs_are_shared_and_answer_as_written():
    """pareto-push-margin (the push trade-off, statics/tradeoff.py) with the direction as a parameter:
    a new direction re-uses the K_j programs and gives the written problem's objectives."""
    from posture_opt.statics import tradeoff as push_tradeoff

    data = problem_dict("pareto-push-margin", {"push_dir_x": 1.0, "push_dir_z": 0.0})
    base = po.problem_from_dict(data, base_dir=PROBLEMS)
    v = {"push_dir_z": 0.2}
    moved = base.with_params(**v)
    ref = po.problem_from_dict(written(data, v), base_dir=PROBLEMS)
    assert push_tradeoff.tradeoff(moved).programs is push_tradeoff.tradeoff(base).programs
    D = np.stack([base.initial_design, base.initial_design + np.array([0.03, -0.05, 0.1])])
    got, want, before = (p.evaluate_batch(D)["objectives"] for p in (moved, ref, base))
    assert np.all(np.isfinite(got)) and np.abs(got - before).max() > 1e-3
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)
