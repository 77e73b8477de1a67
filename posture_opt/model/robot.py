"""The robot as a kinematic tree (numbers only): joints, links, contact frames (kinematics.py: its FK).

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

import numpy as np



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
