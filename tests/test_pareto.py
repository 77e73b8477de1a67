"""Pareto fronts (issue 11 item 3): NSGA-II (backends/nsga2.py) and the IPOPT epsilon-constraint
(backends/ipopt/eps.py) on the two Pareto problems, and the report's hypervolume (study/fronts.py).

Checked on CI-cheap profiles: every front point non-dominated within a tolerance among its own
front and feasible by the constraint layer; the front's end points within 1 % of the
single-objective optima (IPOPT's multi-start on each objective alone, the eps-constraint's
anchors); the GA front's hypervolume within 2 % of the IPOPT front's (reference point: the worst
value of each objective over both fronts).

pareto-push-margin is the push trade-off of posture_opt/statics/tradeoff.py: a point is a posture
holding a push P <= F*(theta), objectives (P, the most margin of wrenches balancing P). Its
margin programs are checked against an independent computation: a bisection on the cvxpy
distribution program's feasibility with the torque limits lowered by the margin.
"""

from __future__ import annotations

import dataclasses

from pathlib import Path

import numpy as np
import pytest

from posture_opt.statics import tradeoff as push_tradeoff
from posture_opt.backends.ipopt import eps as ipopt_eps
from posture_opt.backends import nsga2
from posture_opt.backends.base import Profile
from posture_opt.backends.registry import get_backend, load_profile
from posture_opt.problem.build import load_problem
from posture_opt.study import fronts as pareto

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ("pareto-case1-case3", "pareto-push-margin")


def _cases():
    return [pytest.param(n, id=n) for n in PROBLEMS]


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name in PROBLEMS:
        p = load_problem(ROOT / "problems" / f"{name}.yaml")
        small = {"population": 100, "generations": 200} if name == "pareto-case1-case3" else \
            {"population": 60, "generations": 60}
        ga_opts = load_profile(ROOT / "solvers/nsga2.yaml").options.model_copy(update=small)
        eps_opts = load_profile(ROOT / "solvers/ipopt-eps.yaml").options.model_copy(update={"n_points": 21})
        rg = nsga2.solve(p, Profile("nsga2-ci", "nsga2", "", ga_opts), 0)
        re_ = ipopt_eps.solve(p, Profile("ipopt-eps-ci", "ipopt_eps", "", eps_opts), 0)
        out[name] = (p, rg, re_)
    return out


def _F(r):
    return np.array([e["objectives"] for e in r.extra["front"]], float)


def test_registry_and_profiles():
    for path, backend in (("solvers/nsga2.yaml", "nsga2"), ("solvers/ipopt-eps.yaml", "ipopt_eps")):
        prof = load_profile(ROOT / path)
        assert prof.backend == backend
        assert get_backend(backend).certifies is False


def test_non_dominated_helper():
    G = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 0.5], [0.4, 0.4], [0.5, 0.5 - 1e-12]])
    assert nsga2.non_dominated(G, 1e-9).tolist() == [True, True, True, False, False]


def test_hypervolume_by_hand():
    p = load_problem(ROOT / "problems/pareto-case1-case3.yaml")  # both maximized
    F = np.array([[3.0, 1.0], [1.0, 3.0], [2.0, 2.0]])
    assert pareto.hypervolume(p, F, np.array([0.0, 0.0])) == pytest.approx(3 + 2 + 1)


@pytest.mark.parametrize("name", _cases())
def test_fronts_feasible_and_non_dominated(runs, name):
    p, rg, re_ = runs[name]
    for r in (rg, re_):
        assert r.found and r.certified is False
        assert r.status in (("feasible",) if r.backend == "nsga2" else ("optimal", "feasible"))
        F = _F(r)
        assert len(F) >= 2  # push-margin: its eps front is the flat top of the largest push and one more
        s = nsga2.signs(p)
        assert nsga2.non_dominated(F * s, nsga2.front_tolerance(F)).all()
        D = np.array([p.design_from_file_units([e["design"][v.report_name] for v in p.design])
                      for e in r.extra["front"]])
        ev = p.evaluate_batch(D)
        assert p.violations(ev).feasible.all()
        F_again = ev["objectives"]
        if push_tradeoff.applies(p):  # each point at its own push level, at most the posture's largest push
            P = np.array([e["push_N"] for e in r.extra["front"]])
            assert np.all(P >= 0) and np.all(P <= ev["objectives"][:, 0] * (1 + 1e-9) + 1e-9)
            F_again = push_tradeoff.at_push(p, D, ev["q"], P)
        np.testing.assert_allclose(F_again, F, rtol=1e-6, atol=1e-6)  # IK vs IPOPT's q: same values
        assert np.all(np.diff(s[0] * F[:, 0]) <= 1e-12)  # sorted best first in the primary
        # the Result's value is its design's own (a posture alone: at its largest push F* >= the point's P)
        assert r.objective_value == pytest.approx(ev["objectives"][0, 0], rel=1e-6)
        assert r.objective_value >= F[0, 0] * (1 - 1e-9) - 1e-9


@pytest.mark.parametrize("name", _cases())
def test_primary_end_within_one_percent(runs, name):
    p, rg, re_ = runs[name]
    A = re_.extra["anchors"]["primary"]["objectives"][0]
    for r in (rg, re_):
        assert abs(_F(r)[:, 0].max() - A) <= 0.01 * abs(A)


@pytest.mark.parametrize("name", _cases())
def test_second_end_within_one_percent(runs, name):
    p, rg, re_ = runs[name]
    B = re_.extra["anchors"]["second"]["value"]
    for r in (rg, re_):
        assert abs(_F(r)[:, 1].max() - B) <= 0.01 * abs(B)


@pytest.mark.parametrize("name", _cases())
def test_hypervolumes_within_two_percent(runs, name):
    p, rg, re_ = runs[name]
    Fg, Fe = _F(rg), _F(re_)
    ref = pareto.reference_point(p, [Fg, Fe])
    hg, he = pareto.hypervolume(p, Fg, ref), pareto.hypervolume(p, Fe, ref)
    assert he > 0 and abs(hg / he - 1) <= 0.02


def test_nsga2_seeded_bit_for_bit():
    p = load_problem(ROOT / "problems/pareto-case1-case3.yaml")
    opts = nsga2.Options(population=16, generations=5)
    a, b = (nsga2.solve(p, Profile("n", "nsga2", "", opts), -3) for _ in range(2))
    c = nsga2.solve(p, Profile("n", "nsga2", "", opts), 2**32 - 3)
    assert a.extra["front"] == b.extra["front"] == c.extra["front"]
    assert a.evaluations == 16 * 6


def test_constrained_domination():
    fit = nsga2._fitness_class(2)
    a, b, c = fit(), fit(), fit()
    a.values, a.feasible, a.violation = (0.0, 0.0), True, 0.0
    b.values, b.feasible, b.violation = (5.0, 5.0), False, 1.0  # better values, infeasible
    c.values, c.feasible, c.violation = (9.0, 9.0), False, 2.0
    assert a.dominates(b) and not b.dominates(a)
    assert b.dominates(c) and not c.dominates(b)


def test_single_objective_problem():
    p = load_problem(ROOT / "problems/pareto-case1-case3.yaml")
    s = ipopt_eps.single_objective_problem(p, "min_remaining_torque")
    assert s.objective.name == "min_remaining_torque" and len(s.objectives) == 1


def _margin_by_bisection(statics, data, weight_N, push_N, hi):
    """The largest m < hi (hi below min tau_max) with wrenches balancing push_N within
    |tau_i| <= tau_max_i - m (cvxpy's feasibility program, bisection to 1e-6 Nm): the trade-off's
    margin, computed independently."""
    lo = 0.0

    def feasible(m):
        d = dataclasses.replace(data, tau_max_Nm=data.tau_max_Nm - m)
        return statics.solve(d, weight_N, push_N, "feasibility").status == "optimal"

    assert feasible(lo)
    if feasible(hi):  # the kind's bound min tau_max (a joint of the smallest limit unloaded)
        return hi
    while hi - lo > 1e-6:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def test_push_tradeoff_margin_against_bisection():
    from posture_opt.statics.contacts import posture_data
    from posture_opt.statics.equilibrium import Statics

    p = load_problem(ROOT / "problems/pareto-push-margin.yaml")
    assert push_tradeoff.applies(p)
    assert not push_tradeoff.applies(load_problem(ROOT / "problems/pareto-case1-case3.yaml"))
    po = p._push_objective()
    cvx = Statics(po.spec, p.robot.n_joints, direct=False)  # cvxpy, not the Clarabel data path
    D = np.array([p.design_from_file_units(v) for v in ([0.15, 0.6, 15.0], [0.09, 0.74, 1.3])])
    ev = p.evaluate_batch(D)
    for i in range(len(D)):
        Fs = float(ev["objectives"][i, 0])
        for share in (0.0, 0.6, 1.0):
            P = share * Fs
            got = push_tradeoff.at_push(p, D[i:i + 1], ev["q"][i:i + 1], [P])[0]
            assert got[0] == P
            data = posture_data(p, ev["pose"][i], ev["q"][i])
            m = _margin_by_bisection(cvx, data, p.weight_N, P * (1 - 1e-9), float(p.torque_max_Nm.min()) - 1e-7)
            assert got[1] == pytest.approx(m, abs=1e-5)
        # a posture alone is taken at its largest push
        assert ev["objectives"][i, 1] == pytest.approx(got[1], abs=1e-9)
    # above the largest push the program is infeasible: no value
    assert np.isnan(push_tradeoff.at_push(p, D[:1], ev["q"][:1], [ev["objectives"][0, 0] * 1.01])[0, 1])
