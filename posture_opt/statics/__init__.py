"""Whole-body statics with cvxpy: contact wrenches from equilibrium, and the largest push.

contacts.py: conventions, contact models (friction, support rectangles), posture data from the
problem's ``fk`` / ``jacobians`` (one posture, or a batch in one mapped call); equilibrium.py: the
parametrized distribution program and its diagnosis; direct.py: Clarabel called directly on
cvxpy's once-compiled data (the per-posture fast path); settings.py: where a statics analysis
takes weight, push, direction, cone and torsion from; push.py: the largest push and the fixed
forces' moment imbalance; design.py: the max_push_force objective of a design (problem.evaluate*); rows.py: the same
constraints as CasADi rows (IPOPT); summary.py: statics_summary for reports.
"""

from .contacts import (PostureBatch, PostureData, StaticsSpec, net_wrench, posture_at_design, posture_data,
                       push_of, resolve_weight, statics_spec, torques_of)
from .equilibrium import FAMILIES, Statics, StaticsResult, check_wrenches
from .push import fixed_force_imbalance, largest_push, push_bisection
from .settings import ResolvedStatics, resolve_statics
from .summary import statics_summary

__all__ = ["PostureBatch", "PostureData", "StaticsSpec", "Statics", "StaticsResult", "FAMILIES", "check_wrenches",
           "net_wrench", "ResolvedStatics", "resolve_statics", "posture_at_design", "posture_data", "push_of", "resolve_weight", "statics_spec", "torques_of",
           "fixed_force_imbalance", "largest_push", "push_bisection", "statics_summary"]
