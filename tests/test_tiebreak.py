"""Choosing within an optimal set (issue 11 item 4, posture_opt/solving/tiebreak.py).

problems/push-max-least-motion.yaml is push-max (its optimum a set: every posture near the front
bound holds the same push, whatever Pz and Ry) with ``tie_break: {kind: least_motion,
tolerance: 0.001}``. IPOPT and the tuned GA end at different postures of the set; after the
tie-break's second stage they return the same posture. The choice is cross-checked against an
independent uniform sample of the set: no sampled posture within the tolerance moves less by
more than the choice's stated accuracy (tiebreak.SECONDARY_TOL_DEG).

problems/paper-case3-upright.yaml is case 3 (its optimum a thin tube through Px, Pz and Ry) with
``tie_break: {kind: upright, tolerance: 0.01}``: IPOPT and the grid end at different postures of
the tube and return the one upright posture on it (Ry = 0).
"""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from posture_opt.solving import tiebreak
from posture_opt.backends.base import Profile
from posture_opt.backends.registry import load_profile
from posture_opt.cli import main
from posture_opt.problem.build import load_problem
from posture_opt.report.answer import set_words
from posture_opt.solving.runner import run_profile

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems/push-max-least-motion.yaml"


def _ci_profiles():
    ip = load_profile(ROOT / "solvers/ipopt.yaml")
    ga = load_profile(ROOT / "solvers/ga-tuned.yaml")
    ga = Profile(ga.name, ga.backend, ga.description, ga.options.model_copy(update={"population": 40,
                                                                                    "generations": 30}), ga.path)
    return ip, ga


@pytest.fixture(scope="module")
def answers():
    p = load_problem(PROBLEM)
    return p, [run_profile(p, prof, 0) for prof in _ci_profiles()]


def _design(p, d: dict) -> np.ndarray:
    return np.array([d[v.report_name] for v in p.design])


def test_two_backends_return_one_posture(answers):
    p, (r_ip, r_ga) = answers
    t_ip, t_ga = r_ip.extra["tie_break"], r_ga.extra["tie_break"]
    own_ip, own_ga = _design(p, t_ip["own"]["design"]), _design(p, t_ga["own"]["design"])
    # without the tie-break the backends' answers differ (in Pz and Ry: the set is flat there) ...
    assert np.max(np.abs(own_ip - own_ga)[1:]) > 1e-3
    assert t_ip["own"]["objective"] == pytest.approx(t_ga["own"]["objective"], abs=1e-3)
    # ... with it they are one posture (file units: m and deg)
    np.testing.assert_allclose(_design(p, r_ip.design_file_units), _design(p, r_ga.design_file_units), atol=1e-6)
    for r, t in ((r_ip, t_ip), (r_ga, t_ga)):
        assert r.found and r.objective_value >= t["F_ref"] - p.tie_break.tolerance
        assert t["chosen"]["secondary"] <= t["own"]["secondary"] + 1e-12
        assert r.objective_value == pytest.approx(t["chosen"]["objective"], abs=1e-9)
        assert "tie-break least_motion" in r.message
    assert r_ip.status == "optimal" and r_ga.status == "feasible"  # the backends' own statuses kept


def test_choice_against_an_independent_sample(answers):
    p, (r_ip, _) = answers
    t = r_ip.extra["tie_break"]
    rng = np.random.default_rng(12345)
    lo = _design(p, t["optimal_set"]["min"])
    hi = _design(p, t["optimal_set"]["max"])
    D = np.array([p.design_from_file_units(x) for x in lo + rng.random((3000, 3)) * (hi - lo)])
    out = p.evaluate_batch(D)
    F = out["objective"][:, 0]
    ok = p.violations(out).feasible & (F >= t["F_ref"] - p.tie_break.tolerance)
    assert ok.sum() > 50
    q0 = p.evaluate(p.initial_design)["q"]
    motion = np.degrees(np.linalg.norm(out["q"][ok] - q0, axis=1))  # ||q - q_initial||, by hand
    assert t["chosen"]["secondary"] <= motion.min() + tiebreak.SECONDARY_TOL_DEG
    # every polish start (the sample's points of least motion in the set) reaches the same least value
    ends = [r["secondary"] for r in t["polish"] if r["in_set"]]
    assert len(ends) == tiebreak.N_STARTS
    assert max(ends) - t["chosen"]["secondary"] < tiebreak.SECONDARY_TOL_DEG


def test_choice_against_differential_evolution(answers):
    """scipy's differential_evolution on the design alone, the set as its constraint (the LP's push
    and the constraint layer's violation at each design): an independent global method, no better."""
    from scipy.optimize import NonlinearConstraint, differential_evolution

    p, (r_ip, _) = answers
    t = r_ip.extra["tie_break"]
    lo, hi = _design(p, t["optimal_set"]["min"]), _design(p, t["optimal_set"]["max"])
    q0 = p.evaluate(p.initial_design)["q"]

    cache = {}

    def at(x):  # (F, 0 where the constraint layer finds it feasible else 1, motion [deg]), by hand
        key = tuple(x)
        if key not in cache:
            out = p.evaluate_batch(p.design_from_file_units(x)[None, :])
            ok = bool(p.violations(out).feasible[0])
            cache[key] = (out["objective"][0, 0], 0.0 if ok else 1.0, np.degrees(np.linalg.norm(out["q"][0] - q0)))
        return cache[key]

    floor = t["F_ref"] - p.tie_break.tolerance
    cons = [NonlinearConstraint(lambda x: at(x)[0] - floor, 0, np.inf),
            NonlinearConstraint(lambda x: at(x)[1], -np.inf, 0)]
    de = differential_evolution(lambda x: at(x)[2], list(zip(lo, hi)), constraints=cons, seed=1, maxiter=60,
                                popsize=10, tol=1e-10, polish=False)
    F, viol, motion = at(de.x)
    assert F >= floor and viol == 0
    assert t["chosen"]["secondary"] <= motion + tiebreak.SECONDARY_TOL_DEG


UPRIGHT = ROOT / "problems/paper-case3-upright.yaml"


@pytest.fixture(scope="module")
def upright_answers():
    p = load_problem(UPRIGHT)
    return p, [run_profile(p, load_profile(ROOT / f"solvers/{n}.yaml"), 0) for n in ("ipopt", "grid")]


def test_upright_two_backends_return_one_posture(upright_answers):
    p, (r_ip, r_gr) = upright_answers
    t_ip, t_gr = r_ip.extra["tie_break"], r_gr.extra["tie_break"]
    own_ip, own_gr = _design(p, t_ip["own"]["design"]), _design(p, t_gr["own"]["design"])
    # the backends' own answers: two postures of case 3's optimal tube, apart in Ry by more than a degree
    assert abs(own_ip[2] - own_gr[2]) > 1.0
    assert t_ip["own"]["objective"] == pytest.approx(t_gr["own"]["objective"], abs=1e-6)
    # after the tie-break: one posture (file units m, deg), upright (|Ry| = the tilt: Rx is fixed at 0)
    np.testing.assert_allclose(_design(p, r_ip.design_file_units), _design(p, r_gr.design_file_units), atol=1e-6)
    for r, t in ((r_ip, t_ip), (r_gr, t_gr)):
        assert r.found and r.objective_value >= t["F_ref"] - p.tie_break.tolerance
        assert abs(r.design_file_units["Ry_deg"]) == pytest.approx(t["chosen"]["secondary"], abs=1e-12)
        assert t["chosen"]["secondary"] < 1e-6
        assert "tie-break upright" in r.message
    assert r_gr.certified and r_ip.status == "optimal"  # the backends' own statuses kept


def test_upright_set_extent_against_the_grid(upright_answers):
    """The set's extent (the sample misses the thin tube: its extent comes from the extent NLPs)
    holds the grid's own polished branches within 0.01 Nm of F* (an independent search)."""
    p, (r_ip, r_gr) = upright_answers
    os_ = r_ip.extra["tie_break"]["optimal_set"]
    assert os_["extent_solves"] == 2 * p.n_design
    lo, hi = _design(p, os_["min"]), _design(p, os_["max"])
    br = r_gr.extra["near_optimal"]["polished_branches"]
    b_lo, b_hi = _design(p, br["min"]), _design(p, br["max"])
    eps = np.array([1e-4, 1e-4, 0.01])  # m, m, deg
    assert np.all(lo <= b_lo + eps) and np.all(hi >= b_hi - eps), (lo, hi, b_lo, b_hi)
    assert hi[0] - lo[0] > 0.04 and hi[2] - lo[2] > 20  # a tube across Px and Ry


def test_upright_leaves_little_free(upright_answers):
    """What the tie-break leaves free: within 0.001 deg of the least tilt the tube's cross-section,
    under 0.01 mm in Px and 0.5 mm in Pz, each end confirmed by the constraint layer."""
    p, (r_ip, _) = upright_answers
    free = r_ip.extra["tie_break"]["free"]
    lo, hi = _design(p, free["min"]), _design(p, free["max"])
    assert free["confirmed"] == free["solves"] == 2 * p.n_design
    assert hi[0] - lo[0] < 1e-5 and hi[1] - lo[1] < 5e-4 and hi[2] - lo[2] < 2.01 * tiebreak.SECONDARY_TOL_DEG
    # an independent check of the cross-section: a dense line through the choice along Pz at its Px and Ry
    c = _design(p, r_ip.extra["tie_break"]["chosen"]["design"])
    D = np.array([p.design_from_file_units([c[0], z, c[2]]) for z in np.linspace(c[1] - 2e-3, c[1] + 2e-3, 801)])
    out = p.evaluate_batch(D)
    ok = p.violations(out).feasible & (out["objective"][:, 0] >= r_ip.extra["tie_break"]["F_ref"] - 0.01)
    z = D[ok, 1]  # SI: m
    assert ok.any() and z.min() >= lo[1] - 1e-5 and z.max() <= hi[1] + 1e-5


def test_committed_upright_report_states_the_set_first():
    text = (ROOT / "reports/paper-case3-upright/report.md").read_text()
    lines = [x for x in text.splitlines() if x.startswith("- **")]
    assert lines[0].startswith("- **Optimal set:** a set, not one posture: the postures within 0.01 Nm of F*")
    assert "the tie-break `upright`" in lines[0] and "what it leaves free" in lines[0]


def test_optimal_set_extent(answers):
    p, (r_ip, _) = answers
    t = r_ip.extra["tie_break"]
    lo, hi = _design(p, t["optimal_set"]["min"]), _design(p, t["optimal_set"]["max"])
    # the largest push is flat over Pz and Ry near the front bound of Px (push-max's optimum set)
    assert hi[0] == pytest.approx(0.15, abs=1e-3) and lo[0] > 0.14
    assert hi[1] - lo[1] > 0.1 and hi[2] - lo[2] > 20
    assert t["optimal_set"]["count"] > 50


def test_secondary_kinds_by_hand():
    p = load_problem(PROBLEM)
    D = np.array([p.initial_design, p.design_from_file_units([0.12, 0.7, -9.0])])
    out = p.evaluate_batch(D)
    assert tiebreak.secondary(p, out)[0] == 0.0
    up = type(p.tie_break)("upright", 1.0)
    from dataclasses import replace

    pu = replace(p, tie_break=up)
    np.testing.assert_allclose(tiebreak.secondary(pu, out), [0.0, 9.0], atol=1e-12)


def test_optimal_set_words(answers):
    p, results = answers
    c = SimpleNamespace(problem=p, results=results)
    s = set_words(c, None)
    assert s.startswith("a set, not one posture: the postures within 0.001 N of F* spread over Px from")
    assert "the tie-break `least_motion`" in s and "`ipopt`" in s and "`ga-tuned`" in s


def test_committed_report_states_the_set_first():
    text = (ROOT / "reports/push-max-least-motion/report.md").read_text()
    lines = [x for x in text.splitlines() if x.startswith("- **")]
    assert lines[0].startswith("- **Optimal set:** a set, not one posture: the postures within 0.001 N of F*")


BAD = [
    ("kind", "tie_break: {kind: least_motion, tolerance: 0.001}", "tie_break: {kind: sideways, tolerance: 0.001}",
     ["key 'tie_break.kind'", "'upright'", "'least_motion'", "sideways"]),
    ("zero-tolerance", "tolerance: 0.001}", "tolerance: 0}", ["key 'tie_break.tolerance'", "a number > 0"]),
    ("string-tolerance", "tolerance: 0.001}", "tolerance: \"0.5\"}", ["key 'tie_break.tolerance'"]),
    ("bool-tolerance", "tolerance: 0.001}", "tolerance: yes}", ["key 'tie_break.tolerance'"]),
    ("missing-tolerance", "{kind: least_motion, tolerance: 0.001}", "{kind: least_motion}",
     ["key 'tie_break.tolerance'"]),
    ("unknown-key", "tolerance: 0.001}", "tolerance: 0.001, among: all}", ["tie_break.among"]),
    ("pareto", "objective: {kind: max_push_force, sense: maximize}",
     "objectives: [{kind: max_push_force}, {kind: min_remaining_torque}]",
     ["key 'tie_break'", "a tie-break of a single objective", "max_push_force, min_remaining_torque"]),
]


@pytest.mark.parametrize("case", BAD, ids=[b[0] for b in BAD])
def test_bad_tie_break(capsys, problem_copy, case):
    _, old, new, fragments = case
    path = problem_copy / "push-max-least-motion.yaml"
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: ") and "Traceback" not in err, err
    assert re.search(r"push-max-least-motion\.yaml:\d+: ", err), err  # the file and the line
    for f in fragments:
        assert f in err, (f, err)
