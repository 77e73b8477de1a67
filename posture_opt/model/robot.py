"""The robot as a kinematic tree, and its forward kinematics and Jacobians in CasADi.

``Robot`` is the fixed model (numbers only); ``forward_kinematics(robot, pose, q)`` builds the
symbolic frames for any pose (6,) and joint vector q (n,) in rad, joint-number order.
Frames: ``T_world_<joint>`` is the joint frame in the world; its rotation axis in the world is
``R_world_<joint> @ axis``. Contact frames ``T_world_<contact>``.

A joint sits in its parent's frame at the fixed transform ``T_parent_joint = [R_parent_joint,
offset_m]`` and turns about its axis: ``T_world_child = T_world_parent T_parent_joint Rot(axis, q)``.
Robot files in the project's YAML place joints by a translation only (``R_parent_joint`` = I, the
same expressions as before rotations existed); a URDF robot (model/urdf.py) may rotate them
(its joint origins' ``rpy``). ``links`` holds the masses and centres of mass (a URDF's
inertials, a YAML robot's optional ``mass_kg``/``com_m`` and ``base_mass_kg``/``base_com_m``),
each fixed to the frame of the joint that moves it (``T_world_link[joint]``, after the joint's
rotation) or of the base: the gravity terms of model/gravity.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from ..config.robot_file import is_urdf_wrapper, load_robot_file
from ..config.yamlio import load_yaml
from ..errors import InputError
from . import spatial


@dataclass(frozen=True)
class Joint:
    index: int  # 0-based, = number - 1
    number: int
    name: str
    parent: str  # base name or joint name
    offset_m: np.ndarray  # joint origin in the parent frame at zero angles
    axis: np.ndarray  # unit axis in the joint frame
    torque_max_Nm: float
    limits_rad: tuple[float, float] | None
    R_parent_joint: np.ndarray = field(default_factory=lambda: np.eye(3))  # joint frame's rotation in the parent

    @property
    def rotates_origin(self) -> bool:
        """Whether the joint frame is rotated in its parent (never in a YAML robot)."""
        return not np.array_equal(self.R_parent_joint, np.eye(3))


@dataclass(frozen=True)
class Link:
    """A URDF link's mass, fixed to the frame of ``body`` (the joint that moves it, or the base).

    com_m: centre of mass in the body frame [m]; inertia_kgm2: inertia about the centre of mass,
    in the body frame's axes [kg m^2].
    """

    name: str
    body: str
    mass_kg: float
    com_m: np.ndarray
    inertia_kgm2: np.ndarray


@dataclass(frozen=True)
class Contact:
    name: str
    limb: str
    kind: str  # "sole" | "palm"
    parent: str  # joint name
    offset_m: np.ndarray
    R_link_contact: np.ndarray  # fixed rotation of the contact frame in its link frame
    rpy_link_contact_rad: np.ndarray
    chain: tuple[int, ...]  # joint indices from the base to this contact
    support_length_m: float | None
    support_width_m: float | None
    closure: str = "surface"  # "surface": 6 closure rows and a wrench; "point": 3 rows and a force

    @property
    def n_closure_rows(self) -> int:
        return 3 if self.closure == "point" else 6


@dataclass(frozen=True)
class Robot:
    name: str
    path: Path
    base: str
    joints: tuple[Joint, ...]
    contacts: tuple[Contact, ...]
    links: tuple[Link, ...] = ()  # masses: the gravity terms (model/gravity.py); none in the paper robot
    urdf_path: Path | None = None  # the URDF file of a URDF robot (path is then its wrapper YAML)

    @property
    def mass_kg(self) -> float:
        return float(sum(lk.mass_kg for lk in self.links))

    @property
    def massive_links(self) -> tuple[Link, ...]:
        """The links with a positive mass (those gravity acts on)."""
        return tuple(lk for lk in self.links if lk.mass_kg > 0)

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def torque_max_Nm(self) -> np.ndarray:
        return np.array([j.torque_max_Nm for j in self.joints])

    def joint(self, name: str) -> Joint:
        return next(j for j in self.joints if j.name == name)

    def contact(self, name: str) -> Contact:
        return next(c for c in self.contacts if c.name == name)

    def limb_of_joint(self, index: int) -> str | None:
        for c in self.contacts:
            if index in c.chain:
                return c.limb
        return None


def load_robot(path, planar_ik: bool = False) -> Robot:
    """The robot of a robot file: the project's YAML tree, or a YAML wrapper around a URDF
    (``urdf:`` and ``contacts:``, model/urdf.py). ``planar_ik``: refuse, with an InputError, a
    URDF robot whose limbs have rotated joint origins, which the planar IK (model/ik.py) cannot
    solve (off by default: problems on such robots take the numerical IK, ik_choice.py)."""
    if Path(path).suffix.lower() == ".urdf":
        raise InputError(str(path), "", "a robot YAML file; a URDF is named by a wrapper YAML that adds the contact "
                         "frames a URDF lacks (urdf: FILE.urdf, contacts: [...]; README, 'Bring your own URDF')",
                         "a .urdf file")
    if is_urdf_wrapper(load_yaml(path)):
        from .urdf import load_urdf_robot  # yourdfpy and lxml: only for URDF robots

        return load_urdf_robot(path, planar_ik=planar_ik)
    spec, _doc = load_robot_file(path)
    by_name = {}
    joints = []
    for js in sorted(spec.joints, key=lambda j: j.number):
        lim = None
        if js.position_limits_deg is not None:
            lim = (float(np.radians(js.position_limits_deg[0])), float(np.radians(js.position_limits_deg[1])))
        j = Joint(js.number - 1, js.number, js.name, js.parent, np.array(js.offset_m, float),
                  np.array(js.axis, float), float(js.torque_max_Nm), lim)
        joints.append(j)
        by_name[j.name] = j
    zero_inertia = np.zeros((3, 3))
    links = [Link(spec.base, spec.base, float(spec.base_mass_kg), np.array(spec.base_com_m or (0.0, 0.0, 0.0), float),
                  zero_inertia)] if spec.base_mass_kg is not None else []
    links += [Link(f"{js.name}_link", js.name, float(js.mass_kg), np.array(js.com_m or (0.0, 0.0, 0.0), float),
                   zero_inertia) for js in sorted(spec.joints, key=lambda j: j.number) if js.mass_kg is not None]
    contacts = []
    for cs in spec.contacts:
        chain, node = [], cs.parent
        while node != spec.base:
            chain.append(by_name[node].index)
            node = by_name[node].parent
        rpy = np.radians(np.array(cs.euler_xyz_deg, float))
        R = np.array(spatial.euler_xyz(*rpy)).astype(float)
        sr = cs.support_rectangle
        contacts.append(Contact(cs.name, cs.limb, cs.kind, cs.parent, np.array(cs.offset_m, float), R, rpy,
                                tuple(reversed(chain)), sr.length_m if sr else None, sr.width_m if sr else None,
                                cs.closure))
    return Robot(spec.name, Path(path), spec.base, tuple(joints), tuple(contacts), tuple(links))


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
