"""The robot file: a kinematic tree of revolute joints and contact frames.

Frames: every joint frame is placed in its parent's frame by ``origin_m`` (or ``length_m``, a
shorthand for ``[0, 0, -length_m]``: at zero angles every limb hangs straight down, -z) and is
parallel to the parent frame at zero angle; the joint rotates about ``axis`` (a unit vector in
its own frame). Contacts are fixed frames on a joint's link, with an optional ``euler_xyz_deg``
(X-Y-Z Euler angles of the contact frame in that link frame, config/rotation.py). Every number is strict, finite and
within its quantity's range (quantities.py).

Masses (optional, for problems with ``gravity``): a joint's ``mass_kg`` is the mass of the link it
moves, ``com_m`` its centre of mass in the joint's frame (default the joint's origin); the base's
are ``base_mass_kg`` and ``base_com_m`` (in the base frame). A ``com_m`` without its mass is an
error; a robot without any mass has no weight (the paper's, whose limbs are massless).

Collision geometry (optional, model/collision.py): ``collision: false`` gives the robot none;
absent or a mapping, a YAML robot has capsules along its links (``capsule_radius_m``, default
0.03 m) and a URDF robot its links' ``<collision>`` elements (meshes fitted by capsules), and in
both ``links: {LINK: [shape, ...]}`` replaces a link's shapes (``[]``: none; a shape is
``{kind: sphere, centre_m, radius_m}`` or ``{kind: capsule, from_m, to_m, radius_m}`` in the
link's frame, a YAML robot's links named after their joint or the base) and ``ignore_pairs:
[[LINK, LINK], ...]`` lists pairs never checked; a URDF robot's ``srdf:`` names an SRDF whose
``disable_collisions`` are ignored too (a path relative to this file, or ``{package, path}``).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BeforeValidator, Field, field_validator, model_validator

from ..errors import InputError, short_repr
from .quantities import Angle_deg, Integer, Length_m, Mass_kg, PositiveLength_m, TorqueLimit_Nm, Vec3, vec2, vec3
from .rotation import EulerXYZ
from .validation import Strict, validate
from .yamlio import Document, load_yaml


class _Placed(Strict):
    """A frame placed in its parent by ``origin_m`` [m], or by ``length_m``, shorthand for
    [0, 0, -length_m] (a link hanging down); one of them or neither (at the parent's origin)."""

    origin_m: vec3(Length_m) | None = None
    length_m: Length_m | None = None

    @field_validator("length_m")
    @classmethod
    def _positive_length(cls, v):
        if v is not None and v <= 0:
            raise ValueError(f"a positive link length in m (found {v})")
        return v

    @model_validator(mode="after")
    def _one_offset(self):
        if self.origin_m is not None and self.length_m is not None:
            what = "a joint" if isinstance(self, JointSpec) else "a contact"
            raise ValueError(f"either origin_m or length_m for {what}, not both")
        return self

    @property
    def offset_m(self) -> tuple[float, float, float]:
        if self.length_m is not None:
            return (0.0, 0.0, -self.length_m)
        return self.origin_m or (0.0, 0.0, 0.0)


class JointSpec(_Placed):
    number: Integer = Field(ge=1)
    name: str
    parent: str
    axis: Vec3
    torque_max_Nm: TorqueLimit_Nm
    position_limits_deg: vec2(Angle_deg) | None = None
    mass_kg: Mass_kg | None = None  # the mass of the link this joint moves
    com_m: vec3(Length_m) | None = None  # its centre of mass in the joint's frame (default: the origin)

    @model_validator(mode="after")
    def _com_with_mass(self):
        if self.com_m is not None and self.mass_kg is None:
            raise ValueError("mass_kg beside com_m (a centre of mass without a mass)")
        return self

    @field_validator("axis")
    @classmethod
    def _unit_axis(cls, v):
        n = math.hypot(*v)  # no overflow for huge components
        if abs(n - 1.0) > 1e-9:
            raise ValueError(f"a unit axis vector (found norm {n:g})")
        return v

    @field_validator("position_limits_deg")
    @classmethod
    def _ordered(cls, v):
        if v is not None and not v[0] <= v[1]:
            raise ValueError(f"limits as [lower, upper] with lower <= upper (found {list(v)})")
        return v

class SupportRectangle(Strict):
    """A sole's support area in the contact frame: x along the foot, y across it [m]."""

    length_m: PositiveLength_m
    width_m: PositiveLength_m


class ContactSpec(_Placed, EulerXYZ):
    name: str
    limb: str
    kind: Literal["sole", "palm"]
    parent: str
    # surface: position and orientation closure (6 rows), a wrench, a support rectangle;
    # point: position closure only (3 rows), a force (no moment), a friction cone
    closure: Literal["surface", "point"] = "surface"
    support_rectangle: SupportRectangle | None = None

    @model_validator(mode="after")
    def _point_has_no_rectangle(self):
        if self.closure == "point" and self.support_rectangle is not None:
            raise ValueError("a point contact without support_rectangle (closure: point takes a force only: "
                             "no moment, no centre of pressure; a foot is closure: surface)")
        return self


class CollisionShape(Strict):
    """A collision shape in its link's frame [m]: a sphere (centre_m, radius_m) or a capsule (the
    segment from_m -> to_m, radius_m)."""

    kind: Literal["sphere", "capsule"]
    radius_m: PositiveLength_m
    centre_m: vec3(Length_m) | None = None
    from_m: vec3(Length_m) | None = None
    to_m: vec3(Length_m) | None = None

    @model_validator(mode="after")
    def _keys_of_kind(self):
        ends = (self.from_m is not None, self.to_m is not None)
        if self.kind == "sphere" and any(ends):
            raise ValueError("a sphere with centre_m and radius_m (from_m and to_m are a capsule's)")
        if self.kind == "capsule" and (not all(ends) or self.centre_m is not None):
            raise ValueError("a capsule with from_m, to_m and radius_m (no centre_m)")
        return self


def _flag_or_mapping(v):
    """``collision:`` false (no geometry: None), true (the defaults) or a mapping."""
    if v is True:
        return {}
    if v is False:
        return None
    if isinstance(v, dict):
        return v
    found = "an empty value (null)" if v is None else short_repr(v)
    raise ValueError(f"false (no collision geometry), true or a mapping (found {found})")


def _two_names(v):
    if isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(x, str) for x in v):
        return tuple(v)
    raise ValueError(f"a pair of link names, [LINK, LINK] (found {short_repr(v)})")


LinkPair = Annotated[tuple[str, str], BeforeValidator(_two_names)]


class CollisionSpec(Strict):
    """A robot file's ``collision:`` mapping (the module docstring)."""

    ignore_pairs: list[LinkPair] = []
    links: dict[str, list[CollisionShape]] = {}


class YamlCollisionSpec(CollisionSpec):
    capsule_radius_m: PositiveLength_m = 0.03


class RobotFile(Strict):
    name: str
    base: str = "body"
    base_mass_kg: Mass_kg | None = None  # the base's own mass (the trunk), at base_com_m
    base_com_m: vec3(Length_m) | None = None  # in the base frame (default: its origin, the body pose)
    joints: list[JointSpec] = Field(min_length=1)
    contacts: list[ContactSpec] = Field(min_length=1)
    collision: Annotated[YamlCollisionSpec | None, BeforeValidator(_flag_or_mapping)] = YamlCollisionSpec()

    @model_validator(mode="after")
    def _base_com_with_mass(self):
        if self.base_com_m is not None and self.base_mass_kg is None:
            raise ValueError("base_mass_kg beside base_com_m (a centre of mass without a mass)")
        return self


def load_robot_file(path) -> tuple[RobotFile, Document]:
    """Load and validate a robot file, including the tree's structure."""
    doc = load_yaml(path)
    robot = validate(RobotFile, doc)
    _check_tree(robot, doc)
    return robot, doc


def _check_tree(robot: RobotFile, doc: Document) -> None:
    """Names and numbers used once, parents that exist, no cycles: every problem found, at once."""
    errors: list[InputError] = []

    def err(key_path, expected, found):
        errors.append(doc.error(key_path, expected, found))

    names = {robot.base}
    numbers = set()
    for i, j in enumerate(robot.joints):
        if j.name in names:
            err(("joints", i, "name"), "a name used once", f"'{j.name}' again")
        if j.number in numbers:
            err(("joints", i, "number"), "a joint number used once", f"{j.number} again")
        names.add(j.name)
        numbers.add(j.number)
    expected_numbers = set(range(1, len(robot.joints) + 1))
    if numbers != expected_numbers and len(numbers) == len(robot.joints):
        err(("joints",), f"joint numbers 1..{len(robot.joints)}", f"{sorted(numbers)}")
    parent = {j.name: j.parent for j in robot.joints}
    for i, j in enumerate(robot.joints):
        if j.parent not in names:
            err(("joints", i, "parent"), f"the base '{robot.base}' or a declared joint",
                f"'{j.parent}', which does not exist")
        elif j.parent == j.name:
            err(("joints", i, "parent"), "another joint", "the joint itself")
    if not errors:  # cycles only in a tree whose names and parents are sound
        for i, j in enumerate(robot.joints):
            seen, node = set(), j.name
            while node != robot.base:
                if node in seen:
                    err(("joints", i, "parent"), "a tree (no cycles)", f"a cycle through '{j.name}'")
                    break
                seen.add(node)
                node = parent[node]
    cnames = set()
    for i, c in enumerate(robot.contacts):
        if c.name in cnames or c.name in names:
            err(("contacts", i, "name"), "a name used once", f"'{c.name}' again")
        cnames.add(c.name)
        if c.parent not in parent:
            err(("contacts", i, "parent"), "a declared joint", f"'{c.parent}', which does not exist")
    if errors:
        raise InputError.many(errors)


# ---- a URDF robot: the tree from the URDF, the contact frames from a YAML wrapper -----------------
class UrdfPackageRef(Strict):
    """A URDF shipped in an installed distribution: its name (as pip knows it) and the file's
    path below the distribution's data folder (for example-robot-data: share/example-robot-data/)."""

    package: str = Field(min_length=1)
    path: str = Field(min_length=1)


class UrdfCollisionSpec(CollisionSpec):
    srdf: Annotated[str, Field(min_length=1)] | UrdfPackageRef | None = None


class UrdfRobotFile(Strict):
    """A robot YAML that wraps a URDF (model/urdf.py reads the URDF).

    The URDF gives the kinematic tree, joint limits, effort (torque) limits and link masses; the
    wrapper gives what URDF lacks: the contact frames. ``urdf``: the URDF's path, relative to this
    file, or a file inside an installed Python distribution, ``{package: example-robot-data,
    path: robots/.../x.urdf}`` (its data files, found through importlib.metadata: no machine
    path); ``urdf:`` alone is a wrapper too, which ``posture-opt inspect`` reads to list the
    tree's ends, where contacts go. ``base``: the link at the body pose (default: the URDF's root
    link). ``name``: default the URDF's robot name. A contact's ``parent`` names a URDF link (any
    link: one hung on a fixed joint is folded into the moving link that carries it);
    ``origin_m``/``length_m`` and ``euler_xyz_deg`` place the contact frame in that link's frame,
    as in a YAML robot.
    """

    urdf: Annotated[str, Field(min_length=1)] | UrdfPackageRef
    name: str | None = None
    base: str | None = None
    # none yet: a wrapper that only names the URDF, for posture-opt inspect (a problem needs contacts)
    contacts: list[ContactSpec] = Field(default_factory=list)
    collision: Annotated[UrdfCollisionSpec | None, BeforeValidator(_flag_or_mapping)] = UrdfCollisionSpec()


def is_urdf_wrapper(doc: Document) -> bool:
    return isinstance(doc.data, dict) and "urdf" in doc.data


def load_urdf_wrapper(path) -> tuple[UrdfRobotFile, Document]:
    """Load and validate a URDF wrapper (not the URDF itself): contact names used once."""
    doc = load_yaml(path)
    spec = validate(UrdfRobotFile, doc)
    seen = set()
    for i, c in enumerate(spec.contacts):
        if c.name in seen:
            raise doc.error(("contacts", i, "name"), "a name used once", f"'{c.name}' again")
        seen.add(c.name)
    return spec, doc
