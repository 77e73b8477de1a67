"""Whole-body statics with cvxpy: contact wrenches from equilibrium, and the largest push.

contacts.py: conventions, contact models (friction, support rectangles), posture data from the
problem's ``fk`` / ``jacobians``; equilibrium.py: the parametrized distribution program and its
diagnosis; push.py: the largest push and the fixed forces' moment imbalance;
design.py: the max_push_force objective of a design (problem.evaluate*); rows.py: the same
constraints as CasADi rows (IPOPT); summary.py: statics_summary for reports.
"""

from .contacts import (PostureData, StaticsSpec, net_wrench, posture_at_design, posture_data, push_of,
                       resolve_weight, statics_spec, torques_of)
from .equilibrium import FAMILIES, Statics, StaticsResult, check_wrenches
from .push import fixed_force_imbalance, largest_push, push_bisection
from .summary import statics_summary

__all__ = ["PostureData", "StaticsSpec", "Statics", "StaticsResult", "FAMILIES", "check_wrenches", "net_wrench",
           "posture_at_design", "posture_data", "push_of", "resolve_weight", "statics_spec", "torques_of",
           "fixed_force_imbalance", "largest_push", "push_bisection", "statics_summary"]
