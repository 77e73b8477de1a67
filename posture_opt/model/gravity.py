"""The weight of the links: centres of mass, the whole-body COM and the gravity torques, in CasADi.

Each massive link k (``Robot.massive_links``: mass m_k [kg], centre of mass c_k in the frame of
the body b_k that moves it) sits in the world at

    p_k(pose, q) = T_world_{b_k}(pose, q) [c_k; 1]            (forward_kinematics' T_world_link)
    com(pose, q) = sum_k m_k p_k / M,   M = sum_k m_k          whole-body centre of mass [m]

Under gravity g (3,) [m/s^2, world; [0, 0, -9.81] for ``gravity: true``) the weight m_k g is one
more external force on the robot, at p_k. The project's torques are those the contact wrenches
w_c (applied TO the robot, contacts.py) load the joints with, tau = sum_c J_c^T w_c (eq. 5), so
the weights add in the same sign:

    tau_gravity(pose, q) = sum_k J_k^T (m_k g) = d/dq [ g . sum_k m_k p_k(pose, q) ]   (n,) [Nm]

with J_k = d p_k / d q the COM's linear Jacobian over the joints (the base pose held: the joints
between the base and link k carry its weight). It is one gradient of the scalar g . (M com):
one reverse sweep, not one Jacobian per link. Pinocchio's generalized gravity G(q) =
rnea(q, 0, 0) is the torque that HOLDS the weights, G = -sum_k J_k^T m_k g: its joint rows are
-tau_gravity (tests/test_gravity.py checks this, and com against pin.centerOfMass).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .kinematics import Frames
from .robot import Robot

STANDARD_GRAVITY_MPS2 = 9.81  # |g| of ``gravity: true`` (the and MODEL.md's value)
DEFAULT_GRAVITY_MPS2 = (0.0, 0.0, -STANDARD_GRAVITY_MPS2)


def link_com_world(robot: Robot, frames: Frames) -> list[tuple[float, ca.SX]]:
    """(m_k [kg], p_k (3,) world [m]) of every massive link."""
    out = []
    for lk in robot.massive_links:
        T = frames.T_world_link[lk.body]
        out.append((lk.mass_kg, ca.mtimes(T[:3, :3], ca.DM(lk.com_m)) + T[:3, 3]))
    return out


def first_moment_world(robot: Robot, frames: Frames) -> ca.SX:
    """sum_k m_k p_k (3,) [kg m]: the total mass times the whole-body COM."""
    return sum((m * p for m, p in link_com_world(robot, frames)), ca.SX.zeros(3, 1))


def com_world(robot: Robot, frames: Frames) -> ca.SX:
    """The whole-body centre of mass (3,) in the world [m]; the robot must have mass."""
    return first_moment_world(robot, frames) / robot.mass_kg


def gravity_torques(robot: Robot, frames: Frames, q, g_world_mps2) -> ca.SX:
    """tau_gravity (n,) [Nm] = sum_k J_k^T m_k g: the joint torques of the links' weights, in the
    sign of the contact torques sum_c J_c^T w_c (both forces act on the robot)."""
    g = ca.DM(np.asarray(g_world_mps2, float))
    return ca.gradient(ca.dot(g, first_moment_world(robot, frames)), q)


def weight_N(robot: Robot, g_world_mps2) -> float:
    """M |g| [N]: the robot's total weight."""
    return float(robot.mass_kg * np.linalg.norm(np.asarray(g_world_mps2, float)))
