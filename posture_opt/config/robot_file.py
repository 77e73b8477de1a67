"""The robot file: a kinematic tree of revolute joints and contact frames.

Frames: every joint frame is placed in its parent's frame by ``origin_m`` (or ``length_m``, a
shorthand for ``[0, 0, -length_m]``: at zero angles every limb hangs straight down, -z) and is
parallel to the parent frame at zero angle; the joint rotates about ``axis`` (a unit vector in
its own frame). Contacts are fixed frames on a joint's link, with an optional ``rpy_deg``
(X-Y-Z Euler angles of the contact frame in that link frame).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from .validate import Strict, validate
from .yamlio import Document, load_yaml

Vec3 = tuple[float, float, float]


def _offset(origin_m, length_m, what: str):
    if origin_m is not None and length_m is not None:
        raise ValueError(f"either origin_m or length_m for {what}, not both")


class JointSpec(Strict):
    number: int = Field(ge=1)
    name: str
    parent: str
    axis: Vec3
    torque_max_Nm: float = Field(gt=0)
    origin_m: Vec3 | None = None
    length_m: float | None = None
    position_limits_deg: tuple[float, float] | None = None

    @field_validator("length_m")
    @classmethod
    def _positive_length(cls, v):
        if v is not None and v <= 0:
            raise ValueError(f"a positive link length in m (found {v})")
        return v

    @field_validator("axis")
    @classmethod
    def _unit_axis(cls, v):
        n = float(np.linalg.norm(v))
        if abs(n - 1.0) > 1e-9:
            raise ValueError(f"a unit axis vector (found norm {n:g})")
        return v

    @field_validator("position_limits_deg")
    @classmethod
    def _ordered(cls, v):
        if v is not None and not v[0] <= v[1]:
            raise ValueError(f"limits as [lower, upper] with lower <= upper (found {list(v)})")
        return v

    @model_validator(mode="after")
    def _one_offset(self):
        _offset(self.origin_m, self.length_m, "a joint")
        return self

    @property
    def offset_m(self) -> Vec3:
        if self.length_m is not None:
            return (0.0, 0.0, -self.length_m)
        return self.origin_m or (0.0, 0.0, 0.0)


class SupportRectangle(Strict):
    """A sole's support area in the contact frame: x along the foot, y across it [m]."""

    length_m: float = Field(gt=0)
    width_m: float = Field(gt=0)


class ContactSpec(Strict):
    name: str
    limb: str
    kind: Literal["sole", "palm"]
    parent: str
    origin_m: Vec3 | None = None
    length_m: float | None = None
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)
    support_rectangle: SupportRectangle | None = None

    @field_validator("length_m")
    @classmethod
    def _positive_length(cls, v):
        if v is not None and v <= 0:
            raise ValueError(f"a positive link length in m (found {v})")
        return v

    @model_validator(mode="after")
    def _one_offset(self):
        _offset(self.origin_m, self.length_m, "a contact")
        return self

    @property
    def offset_m(self) -> Vec3:
        if self.length_m is not None:
            return (0.0, 0.0, -self.length_m)
        return self.origin_m or (0.0, 0.0, 0.0)


class RobotFile(Strict):
    name: str
    base: str = "body"
    joints: list[JointSpec] = Field(min_length=1)
    contacts: list[ContactSpec] = Field(min_length=1)


def load_robot_file(path) -> tuple[RobotFile, Document]:
    """Load and validate a robot file, including the tree's structure."""
    doc = load_yaml(path)
    robot = validate(RobotFile, doc)
    _check_tree(robot, doc)
    return robot, doc


def _check_tree(robot: RobotFile, doc: Document) -> None:
    names = {robot.base}
    numbers = set()
    for i, j in enumerate(robot.joints):
        if j.name in names:
            raise doc.error(("joints", i, "name"), "a name used once", f"'{j.name}' again")
        if j.number in numbers:
            raise doc.error(("joints", i, "number"), "a joint number used once", f"{j.number} again")
        names.add(j.name)
        numbers.add(j.number)
    expected_numbers = set(range(1, len(robot.joints) + 1))
    if numbers != expected_numbers:
        raise doc.error(("joints",), f"joint numbers 1..{len(robot.joints)}", f"{sorted(numbers)}")
    for i, j in enumerate(robot.joints):
        if j.parent not in names:
            raise doc.error(("joints", i, "parent"), f"the base '{robot.base}' or a declared joint",
                            f"'{j.parent}', which does not exist")
        if j.parent == j.name:
            raise doc.error(("joints", i, "parent"), "another joint", "the joint itself")
    parent = {j.name: j.parent for j in robot.joints}
    for i, j in enumerate(robot.joints):
        seen, node = set(), j.name
        while node != robot.base:
            if node in seen:
                raise doc.error(("joints", i, "parent"), "a tree (no cycles)", f"a cycle through '{j.name}'")
            seen.add(node)
            node = parent[node]
    cnames = set()
    for i, c in enumerate(robot.contacts):
        if c.name in cnames or c.name in names:
            raise doc.error(("contacts", i, "name"), "a name used once", f"'{c.name}' again")
        cnames.add(c.name)
        if c.parent not in parent:
            raise doc.error(("contacts", i, "parent"), "a declared joint", f"'{c.parent}', which does not exist")
