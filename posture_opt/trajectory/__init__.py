"""Trajectory from a start body pose to a target along a straight line (the paper's Section III.2).

``profiles``: normalized progress s(t) in [0, 1] with its exact derivatives; ``plan``: the
poses, IK joint angles, exact joint velocities, torques and metrics at every time step;
``io``: the CSV, the summary and the atomic output directory; ``figures``: the profile, snapshot,
joint and torque-ratio figures and the animated side view.
"""

from .plan import Trajectory, plan_trajectory
from .profiles import PROFILES, make_profile, time_grid

__all__ = ["Trajectory", "plan_trajectory", "PROFILES", "make_profile", "time_grid"]
