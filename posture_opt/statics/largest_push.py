"""The largest push at a posture, and the fixed forces' moment imbalance.

Largest push: the program of equilibrium.py with the push P free and maximized,

    maximize P = -d . sum_palms f_c   subject to balance, friction, CoP, torque limits,

a linear program (pyramid cones) or an SOCP (second-order cones). Its answer is the
supremum of the pushes the distribution program accepts (the feasible P form an interval), so
a bisection on the distribution program's feasibility reproduces it (:func:`push_bisection`,
the independent check used by the tests).
"""

from __future__ import annotations

import numpy as np

from .contacts import PostureData, net_wrench
from .equilibrium import Statics, StaticsResult


def largest_push(statics: Statics, data: PostureData, weight_N: float, drop=(), diagnose=True) -> StaticsResult:
    """The greatest push [N] along the spec's direction at this posture (``value`` and ``push_N``)."""
    return statics.solve(data, weight_N, None, "max_push", drop, diagnose)


def push_bisection(statics: Statics, data: PostureData, weight_N: float, lo: float, hi: float,
                   rtol: float = 1e-5, drop=()) -> float:
    """Bisection on feasibility of the distribution program: ``lo`` feasible, ``hi`` not.
    Returns the boundary to ``rtol * hi``. A solver answer other than optimal/infeasible raises."""

    def feasible(p: float) -> bool:
        r = statics.solve(data, weight_N, p, "feasibility", drop)
        if r.status not in ("optimal", "infeasible"):
            raise RuntimeError(f"feasibility at push {p:g} N: solver status {r.raw_status}")
        return r.status == "optimal"

    if not feasible(lo) or feasible(hi):
        raise ValueError(f"bisection needs a feasible lo ({lo:g} N) and an infeasible hi ({hi:g} N)")
    while hi - lo > rtol * max(abs(hi), 1.0):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def fixed_force_imbalance(problem, data: PostureData, weight_N: float) -> dict:
    """Net force [N] and moment about the COG [Nm] of the problem's fixed wrenches plus the
    weight. ``tipping_Nm`` = -moment_y: positive when the robot tips backward (top to -x)."""
    force, moment = net_wrench(data, problem.wrenches, weight_N)
    return {"net_force_N": force, "net_moment_Nm": moment, "tipping_backward_Nm": float(-moment[1]),
            "moment_norm_Nm": float(np.linalg.norm(moment))}
