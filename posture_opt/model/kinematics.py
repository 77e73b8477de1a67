"""Forward kinematics and Jacobians of a :class:`~posture_opt.model.robot.Robot` in CasADi.

``forward_kinematics(robot, pose, q)`` builds the symbolic frames for any pose (6,) and joint
vector q (n,) in rad, joint-number order. Frames: ``T_world_<joint>`` is the joint frame in the
world; its rotation axis in the world is ``R_world_<joint> @ axis``. Contact frames
``T_world_<contact>``. A joint turns about its axis at its fixed transform in its parent:
``T_world_child = T_world_parent T_parent_joint Rot(axis, q)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

from . import spatial
from .robot import Robot


@dataclass(frozen=True)
class Frames:
    """Symbolic world frames of one configuration."""

    T_world_joint: tuple  # one 4x4 per joint, joint-number order
    T_world_contact: dict  # contact name -> 4x4
    axis_world: tuple  # one 3-vector per joint
    T_world_link: dict = field(default_factory=dict)  # base or joint name -> 4x4 of the frame it moves (after q)


def forward_kinematics(robot: Robot, pose, q) -> Frames:
    """Frames for pose = [Px, Py, Pz, Rx, Ry, Rz] (m, rad) and joint angles q (rad)."""
    T_world_body = spatial.pose_transform(pose)
    T_world = {robot.base: T_world_body}
    T_joint = [None] * robot.n_joints
    axes = [None] * robot.n_joints
    # joints are stored in number order, but a parent may have a larger number: resolve lazily
    pending = list(robot.joints)
    while pending:
        rest = []
        for j in pending:
            if j.parent not in T_world:
                rest.append(j)
                continue
            if j.rotates_origin:
                T_parent_joint0 = spatial.homogeneous(ca.DM(j.R_parent_joint), ca.DM(j.offset_m))
            else:  # the YAML robots' expressions, bit for bit
                T_parent_joint0 = spatial.translation(j.offset_m)
            T_at = ca.mtimes(T_world[j.parent], T_parent_joint0)
            axes[j.index] = ca.mtimes(T_at[:3, :3], ca.DM(j.axis))
            T_rot = spatial.homogeneous(spatial.rot_axis(j.axis, q[j.index]), ca.DM.zeros(3, 1))
            T_joint[j.index] = T_at  # joint frame before its own rotation: origin and axis
            T_world[j.name] = ca.mtimes(T_at, T_rot)
        pending = rest
    T_contact = {}
    for c in robot.contacts:
        T_link_contact = spatial.homogeneous(ca.DM(c.R_link_contact), ca.DM(c.offset_m))
        T_contact[c.name] = ca.mtimes(T_world[c.parent], T_link_contact)
    return Frames(tuple(T_joint), T_contact, tuple(axes), T_world)


def jacobian_ad(robot: Robot, frames: Frames, contact: str, q) -> ca.SX:
    """6 x n geometric Jacobian of a contact frame by algorithmic differentiation.

    Rows: linear velocity of the contact point, then angular velocity, both in the world frame:
    J_v = d p / d q, and column i of J_w = vee(dR/dq_i R^T).
    """
    T = frames.T_world_contact[contact]
    p, R = T[:3, 3], T[:3, :3]
    J_v = ca.jacobian(p, q)
    dR = ca.jacobian(ca.vec(R), q)  # 9 x n, column-major vec
    cols = []
    for i in range(q.shape[0]):
        dRi = ca.reshape(dR[:, i], 3, 3)
        cols.append(spatial.vee(ca.mtimes(dRi, R.T)))
    J_w = ca.horzcat(*cols)
    return ca.vertcat(J_v, J_w)


def jacobian_geometric(robot: Robot, frames: Frames, contact: str) -> ca.SX:
    """6 x n Jacobian from the column formula [z_i x (p_e - p_i); z_i] over the contact's chain."""
    c = robot.contact(contact)
    p_e = frames.T_world_contact[contact][:3, 3]
    cols = []
    for j in robot.joints:
        if j.index in c.chain:
            z = frames.axis_world[j.index]
            p_i = frames.T_world_joint[j.index][:3, 3]
            cols.append(ca.vertcat(ca.cross(z, p_e - p_i), z))
        else:
            cols.append(ca.SX.zeros(6, 1))
    return ca.horzcat(*cols)
