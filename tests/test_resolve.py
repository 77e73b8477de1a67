"""The warm-started re-solve (posture_opt/solving/resolve.py) against cold multi-start solves."""

from __future__ import annotations

import numpy as np
import pytest

import posture_opt as po
from posture_opt.solving.resolve import Resolver

from conftest import PROBLEMS


def box_path(k: int) -> dict:
    """A box moving a few mm per step (the benchmark's path, shorter)."""
    return {"box_distance_m": 0.5164213562 + 0.004 * np.sin(k / 7),
            "box_height_m": 0.7085786438 + 0.006 * np.cos(k / 5)}


def test_warm_answers_equal_cold_solves_on_20_steps():
    p = po.load_problem(PROBLEMS / "case1-box.yaml")
    prof = po.load_profile("ipopt")
    R = Resolver(p, prof, seed=0)
    for k in range(20):
        warm = R.resolve(**box_path(k))
        cold = po.solve(p.with_params(**box_path(k)), prof, seed=0)
        assert warm.found and cold.found, (k, warm.message, cold.message)
        assert warm.objective_value == pytest.approx(cold.objective_value, rel=1e-6, abs=1e-9), k
        np.testing.assert_allclose(warm.design, cold.design, atol=1e-4)  # case 1: one optimum
    assert R.steps == 20 and R.fallbacks <= 3


def test_resolver_needs_ipopt_and_reports_bad_params():
    p = po.load_problem(PROBLEMS / "case1-box.yaml")
    with pytest.raises(po.InputError, match="IPOPT"):
        Resolver(p, "ga-tuned")
    R = Resolver(p)
    with pytest.raises(po.InputError, match="box_width"):
        R.resolve(box_width=1.0)
