"""Loading a robot file into a :class:`~posture_opt.model.robot.Robot`: the project's YAML tree,
or a YAML wrapper around a URDF (model/urdf.py).

A YAML robot places joints by a translation only (``R_parent_joint`` = I); its masses are the
optional ``mass_kg``/``com_m`` and ``base_mass_kg``/``base_com_m``, fixed to the frame of the
joint that moves each link (or the base). Contact frames: ``offset_m`` and ``euler_xyz_deg`` (X-Y-Z
Euler angles, spatial.euler_xyz; config/rotation.py) in their parent joint's frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..config.robot_file import is_urdf_wrapper, load_robot_file
from ..config.yamlio import load_yaml
from ..errors import InputError
from . import spatial
from .robot import Contact, Joint, Link, Robot


def load_robot(path, planar_ik: bool = False) -> Robot:
    """The robot of a robot file: the project's YAML tree, or a YAML wrapper around a URDF
    (``urdf:`` and ``contacts:``, model/urdf.py). ``planar_ik``: refuse, with an InputError, a
    URDF robot whose limbs have rotated joint origins, which the planar IK (model/ik.py) cannot
    solve (off by default: problems on such robots take the numerical IK, problem/ik_choice.py)."""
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
