"""A bank of small problems whose optimum is known by hand; every backend must find it."""

from pathlib import Path

import numpy as np
import pytest

from posture_opt.backends.registry import load_profile
from posture_opt.problem.build import load_problem
from posture_opt.solving.runner import run_profile

from conftest import SOLVERS

REF = Path(__file__).parent / "reference"


@pytest.fixture(scope="module")
def arm():
    return load_problem(REF / "arm3-push.yaml")


def test_hand_derived_optimum_evaluates_to_the_bound(arm):
    ev = arm.evaluate(np.array([0.1, 0.4]))
    assert arm.violations(ev).kinematic_ok[0]
    np.testing.assert_allclose(ev["tau_Nm"], 0, atol=1e-9)
    assert ev["objective"][0] == pytest.approx(50.0, abs=1e-9)
    np.testing.assert_allclose(np.degrees(ev["q"]), [90, 0, 0], atol=1e-6)


@pytest.mark.parametrize("profile", ["grid", "ipopt", "ga-tuned"])
def test_every_backend_finds_the_straight_arm(arm, profile):
    r = run_profile(arm, load_profile(SOLVERS / f"{profile}.yaml"), seed=0)
    assert r.found, r.message
    F0 = arm.evaluate(arm.initial_design)["objective"][0]
    assert (50.0 - r.objective_value) / (50.0 - F0) < 0.01
    np.testing.assert_allclose(r.design, [0.1, 0.4], atol=5e-3)
    assert r.max_violation <= 1e-8


# ---- leg3: standing on one leg; the optimum by hand, and with a binding torque limit --------
def knee_x_m(px):
    """x of the knee for the hip at (px, 0.5) and the ankle at (0, 0.1): the hand formula."""
    L = np.hypot(px, 0.4)
    h = np.sqrt(0.25**2 - (L / 2) ** 2)
    return px / 2 + 0.4 * h / L


def weak_knee_optimum():
    """Px* < 0 where the knee torque 100 |x_knee| is exactly 10 Nm, by bisection."""
    lo, hi = -0.1, 0.0  # knee_x(lo) < 0.1 < knee_x(hi) = 0.15
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if knee_x_m(mid) < 0.1 else (lo, mid)
    px = (lo + hi) / 2
    return px, 100 * abs(px) + 10.0


def test_leg_hand_formula_matches_the_model():
    p = load_problem(REF / "leg3-stand.yaml")
    for px in np.linspace(-0.1, 0.1, 21):
        ev = p.evaluate(np.array([px]))
        np.testing.assert_allclose(np.abs(ev["tau_Nm"]), [100 * abs(px), 100 * abs(knee_x_m(px)), 0], atol=1e-9)


LEG_CASES = {"leg3-stand": (0.0, 15.0), "leg3-stand-weak-knee": weak_knee_optimum()}


@pytest.mark.parametrize("profile", ["grid", "ipopt", "ga-tuned"])
@pytest.mark.parametrize("name", sorted(LEG_CASES))
def test_every_backend_finds_the_leg_optimum(name, profile):
    p = load_problem(REF / f"{name}.yaml")
    px_star, f_star = LEG_CASES[name]
    r = run_profile(p, load_profile(SOLVERS / f"{profile}.yaml"), seed=0)
    assert r.found, r.message
    assert r.max_violation <= 1e-8
    assert r.objective_value == pytest.approx(f_star, abs=0.05 if profile == "ga-tuned" else 1e-4)
    assert r.design[0] == pytest.approx(px_star, abs=5e-4 if profile == "ga-tuned" else 1e-5)
    if name.endswith("weak-knee"):  # the limit binds
        assert abs(r.tau_Nm[1]) == pytest.approx(10.0, abs=1e-3 if profile == "ga-tuned" else 1e-6)
