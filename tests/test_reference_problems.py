"""A bank of small problems whose optimum is known by hand; every backend must find it."""

from pathlib import Path

import numpy as np
import pytest

from posture_opt.backends.registry import load_profile
from posture_opt.problem import load_problem
from posture_opt.solve import run_profile

from conftest import SOLVERS

REF = Path(__file__).parent / "reference"


@pytest.fixture(scope="module")
def arm():
    return load_problem(REF / "arm3-push.yaml")


def test_hand_derived_optimum_evaluates_to_the_bound(arm):
    ev = arm.evaluate(np.array([0.1, 0.4]))
    assert ev["ik_violation"][0] == 0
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
