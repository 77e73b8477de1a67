"""Whole-body statics with cvxpy: contact wrenches from equilibrium, and the largest push.

contacts.py: conventions, contact models (friction, support rectangles), posture data from the
problem's ``fk`` / ``jacobians`` (one posture, or a batch in one mapped call); equilibrium.py: the
parametrized cvxpy program (the reference, and the path of quadratic objectives), its diagnosis,
and ``Statics``, which solves per posture; rows.py: the same constraints as CasADi rows (for
IPOPT's push NLP and for the fast path); lp.py: the fast path of the linear-objective programs,
their data A, b, c read off the rows' Jacobian for a batch of postures in one mapped CasADi
call, each posture solved through Clarabel's own API; settings.py: where a statics analysis
takes weight, push, direction, cone and torsion from; push.py: the largest push and the fixed
forces' moment imbalance; design.py: the max_push_force objective of a design
(problem.evaluate*); summary.py: statics_summary for reports.
"""

from .contacts import (PostureBatch, PostureData, StaticsSpec, net_wrench, posture_at_design, posture_data,
                       push_of, resolve_weight, statics_spec, torques_of)
from .equilibrium import FAMILIES, Statics, StaticsResult, check_wrenches
from .largest_push import fixed_force_imbalance, largest_push, push_bisection
from .settings import ResolvedStatics, resolve_statics
from .overview import statics_summary

__all__ = ["PostureBatch", "PostureData", "StaticsSpec", "Statics", "StaticsResult", "FAMILIES", "check_wrenches",
           "net_wrench", "ResolvedStatics", "resolve_statics", "posture_at_design", "posture_data", "push_of",
           "resolve_weight", "statics_spec", "torques_of",
           "fixed_force_imbalance", "largest_push", "push_bisection", "statics_summary"]
