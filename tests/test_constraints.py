"""One feasibility verdict: every consumer of the constraint layer agrees with it, at random designs.

For every problem in problems/ and a bank of edge problems (a pull that palms cannot make, a
binding torque limit, an unreachable contact; designs exactly on the straight-arm edge added to
the paper problems' samples), at >= 1000 random designs each, these give the same feasible /
infeasible verdict as ``problem.feasible(problem.evaluate_batch(D))``:

    GA fitness       ga_ops.fitness_arrays(...)["feasible"] (penalty and feasibility-first)
    grid filter      grid._evaluate(...)["feasible"]
    IPOPT            the layer's verdict read from IPOPT's own g and bounds at x = (d, q_IK(d), s0)
                     (nlp.nlp_violations), plus the ik_reach group IPOPT leaves to closure
    Result           make_result(status "feasible") keeps the status (not downgraded)
    summary          posture_summary(...)["feasible"]
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from posture_opt.backends import ga, ga_ops, grid
from posture_opt.backends.ipopt import backend as ipopt, nlp
from posture_opt.backends.base import Profile, make_result
from posture_opt.backends.ipopt.equilibrium_nlp import build_push_nlp
from posture_opt.problem.build import load_problem
from posture_opt.problem.views import posture_summary

from conftest import PALM_XZ_M, PROBLEMS

N_RANDOM = 1000


def edit(path, old, new):
    text = path.read_text()
    assert old in text, (path, old)
    path.write_text(text.replace(old, new))


def _edge_problems(folder):
    """The edge bank, written into a copy of problems/: name -> problem file."""
    edit(folder / "push-max.yaml", "push: {direction: [1, 0, 0]}", "push: {direction: [-1, 0, 0]}")
    (folder / "pull.yaml").write_text((folder / "push-max.yaml").read_text().replace("name: push-max", "name: pull"))
    edit(folder / "push-max.yaml", "push: {direction: [-1, 0, 0]}", "push: {direction: [1, 0, 0]}")
    robot = folder / "robots" / "humanoid18.yaml"
    weak = folder / "robots" / "weak-hip.yaml"
    lines = [ln.replace("torque_max_Nm: 189.8,", "torque_max_Nm: 20,") if "name: l_hip_pitch," in ln else ln
             for ln in robot.read_text().splitlines(keepends=True)]
    weak.write_text("".join(lines))
    assert "torque_max_Nm: 20," in weak.read_text()
    case1 = (folder / "paper-case1.yaml").read_text()
    (folder / "weak-hip.yaml").write_text(case1.replace("robots/humanoid18.yaml", "robots/weak-hip.yaml"))
    far = case1.replace("r_palm: {position_m: [0.5164213562,", "r_palm: {position_m: [1.5164213562,")
    assert far != case1
    (folder / "unreachable.yaml").write_text(far)
    return {k: folder / f"{k}.yaml" for k in ("pull", "weak-hip", "unreachable")}


@pytest.fixture(scope="module")
def problems(tmp_path_factory):
    import shutil

    folder = tmp_path_factory.mktemp("edge") / "problems"
    shutil.copytree(PROBLEMS, folder)
    paths = {p.stem: p for p in sorted(PROBLEMS.glob("*.yaml"))} | _edge_problems(folder)
    return {name: load_problem(path) for name, path in paths.items()}


def _designs(p, seed=0):
    rng = np.random.default_rng(seed)
    D = rng.uniform(p.lower, p.upper, (N_RANDOM, p.n_design))
    names = [v.name for v in p.design]
    if names == ["Px", "Pz", "Ry"]:  # exactly on the straight-arm edge: both arms straight, horizontal
        ry = np.radians(np.linspace(-15, 9, 12))
        edge = np.column_stack([PALM_XZ_M[0] - 0.5 - 0.1 * np.sin(ry), PALM_XZ_M[1] - 0.1 * np.cos(ry), ry])
        inside = np.all((edge >= p.lower) & (edge <= p.upper), axis=1)
        D = np.vstack([D, edge[inside], p.initial_design])
    return D


def _ipopt_verdicts(p, D):
    opts = ipopt.Options()
    built = build_push_nlp(p, opts) if p.statics_objective else ipopt.build_nlp(p, opts)
    if isinstance(built, str):  # a constant closure row is off: no design is feasible for IPOPT
        return np.zeros(len(D), bool)
    out = []
    for d in D:
        ev = p.evaluate(d)
        s0 = np.array(built.extra_init(d, ev["q"])).ravel()
        v = nlp.nlp_violations(p, built, np.concatenate([d, ev["q"], s0]))
        reach = p.violations(ev).as_dict()["ik_reach"]  # the group IPOPT leaves to closure
        out.append(bool(v.feasible[0]) and reach is not None and reach <= p.tolerance)
    return np.array(out)


EVERY = sorted(p.stem for p in PROBLEMS.glob("*.yaml")) + ["pull", "weak-hip", "unreachable"]


@pytest.mark.parametrize("name", EVERY)
def test_every_consumer_gives_the_layers_verdict(problems, name):
    p = problems[name]
    D = _designs(p)
    ev = p.evaluate_batch(D)
    verdict = p.feasible(ev)
    assert len(D) >= N_RANDOM
    profile = Profile("check", "ga", "", ga.Options(progress=False))
    for i, d in enumerate(D[:: max(1, len(D) // 250)]):  # Result and summary: one evaluation each, a sample
        k = i * max(1, len(D) // 250)
        r = make_result(p, profile, design=d, status="feasible", raw_status="", wall_time_s=0.0, evaluations=1, seed=0)
        assert (r.status == "feasible") == verdict[k], (k, r.message)
        assert posture_summary(p, d)["feasible"] == verdict[k]
    if p.objective is None:  # the backends refuse a problem without an objective
        assert verdict.any()
        return
    for fitness, selection in (("penalty", "roulette"), ("feasibility_first", "tournament")):
        o = ga.Options(fitness=fitness, selection=selection, progress=False)
        fa = ga_ops.fitness_arrays(p, ev, 1.0 if p.objective.sense == "maximize" else -1.0, o)
        np.testing.assert_array_equal(fa["feasible"], verdict)
    np.testing.assert_array_equal(grid._evaluate(p, D, 400)["feasible"], verdict)
    np.testing.assert_array_equal(_ipopt_verdicts(p, D), verdict)
    if name == "unreachable":
        assert not verdict.any()
    elif name == "weak-hip":
        assert not verdict.any() and p.violations(ev).kinematic_ok.any()  # postures, never within the limit
    else:
        assert verdict.any() and not verdict.all()


def test_groups_and_units(problems):
    p = problems["paper-case1"]
    names = [g.name for g in p.constraint_groups]
    assert names == ["closure.r_sole", "closure.l_sole", "closure.r_palm", "closure.l_palm", "ik_reach",
                     "joint_limits", "design_bounds", "torque_limits"]
    assert [g.size for g in p.constraint_groups][:4] == [6] * 4 and p.tolerance == 1e-8
    push = problems["push-max"]
    assert [g.name for g in push.constraint_groups][-1] == "statics" and push.group("torque_limits") is None


def test_torque_group_is_the_ratio_excess(problems):
    """The torque_limits group's summed excess is sum_i max(0, |tau_i| / tau_max_i - 1), bit for bit."""
    p = problems["weak-hip"]
    D = _designs(p)[:200]
    ev = p.evaluate_batch(D)
    k = [g.name for g in p.constraint_groups].index("torque_limits")
    ref = np.sum(np.maximum(0.0, np.abs(ev["tau_Nm"]) / p.torque_max_Nm - 1.0), axis=1)
    np.testing.assert_array_equal(ev["excess"][:, k], ref)
    np.testing.assert_array_equal(ev["violation"][:, k], np.max(np.maximum(0.0, np.abs(ev["tau_Nm"]) / p.torque_max_Nm
                                                                             - 1.0), axis=1))


def test_nan_rows_are_not_met(problems):
    p = problems["paper-case1"]
    ev = p.evaluate(np.array([math.nan, 0.7, 0.0]))
    assert not p.feasible(ev)[0]


def test_pull_agrees_across_backends(problems):
    """The pull of issue 9: palms cannot pull, so the largest push is 0 wherever the robot
    balances; grid-coarse, IPOPT and ga-tuned agree on status and F within 1e-6 N."""
    from posture_opt.backends.registry import load_profile
    from posture_opt.solving.runner import run_profile

    from conftest import SOLVERS

    p = problems["pull"]
    results = [run_profile(p, load_profile(SOLVERS / f"{s}.yaml"), 0) for s in ("grid-coarse", "ipopt", "ga-tuned")]
    assert all(r.found for r in results), [(r.solver, r.status, r.message) for r in results]
    F = [r.objective_value for r in results]
    assert max(F) - min(F) <= 1e-6 and abs(F[0]) <= 1e-6, F


@pytest.mark.parametrize("name", ["paper-case1", "paper-case3", "push-max", "unreachable"])
def test_compiled_batch_equals_the_mapped_call(problems, name):
    """evaluate_batch (compiled, buffers) gives the bits of the mapped CasADi call it replaced."""
    p = problems[name]
    D = _designs(p)[:400]
    a, b = p.evaluate_batch(D), p.evaluate_batch_mapped(D)
    assert set(a) == set(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
