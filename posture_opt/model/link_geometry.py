"""The links' geometry in their bodies' frames: a URDF's ``<visual>`` or ``<collision>`` elements,
or capsules along the links of any robot (the paper robot has no other geometry).

A body is the base or a moving joint (model/robot.py). A URDF link hung on fixed joints belongs to
the body above them (model/urdf.py merges them), at

    T_body_link = T_origin(fixed joint 1) ... T_origin(fixed joint k)      (4x4, from the body down)

and a link that is a moving joint's child is that joint's body frame itself (T_body_link = I).
Each element gives ``T_link_shape`` = its ``<origin>`` and a shape of model/shapes.py: box, sphere,
cylinder, or a mesh file with its ``scale``. A mesh's ``filename`` is resolved as ROS does:
``package://NAME/rest`` under a folder NAME that holds the URDF (example-robot-data installs its
robots under .../share/example-robot-data/robots/), else under NAME in a folder of
ROS_PACKAGE_PATH or an AMENT_PREFIX_PATH's share/; ``file://`` absolute; a plain path relative to
the URDF's folder. A mesh that is not found is an InputError naming the URDF, the element and its
line.

Capsules (``capsule_elements``), in each body's frame: one from the body's origin to each child
joint's origin and to each contact point on it (segments shorter than 1 mm dropped); the base's
children are covered instead by the trunk, the box bounding the base origin and its children's
origins, padded by the radius; a sole with a support rectangle gets a 2 cm thick plate of that
rectangle, its underside on the contact frame's x-y plane.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import InputError
from .robot import Robot
from .shapes import Box, Capsule, Cylinder, Mesh, Sphere

MIN_SEGMENT_M = 1e-3
SOLE_PLATE_M = 0.02


@dataclass(frozen=True, eq=False)
class Element:
    """One shape of one link: T_world_shape = T_world_body[body] @ T_body_link @ T_link_shape."""

    link: str
    body: str
    T_body_link: np.ndarray
    shape: object
    T_link_shape: np.ndarray


def _T(R=None, p=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


# ---- URDF elements ------------------------------------------------------------------------------
def link_placements(urdf, base: str) -> dict:
    """{link: (body, T_body_link (4, 4))} for every link of the base's subtree (yourdfpy's robot)."""
    children: dict = {}
    for j in urdf.model.joints:
        children.setdefault(j.parent, []).append(j)
    place = {base: (base, np.eye(4))}
    stack = [base]
    while stack:
        link = stack.pop()
        body, T_body_link = place[link]
        for j in children.get(link, []):
            T_origin = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
            place[j.child] = (body, T_body_link @ T_origin) if j.type == "fixed" else (j.name, np.eye(4))
            stack.append(j.child)
    return place


def resolve_mesh(urdf_path: Path, filename: str) -> Path | None:
    """The file a URDF mesh ``filename`` names (see the module docstring), or None if none exists."""
    if filename.startswith("file://"):
        path = Path(filename[len("file://"):])
        return path if path.is_file() else None
    if not filename.startswith("package://"):
        path = Path(filename) if os.path.isabs(filename) else urdf_path.parent / filename
        return path if path.is_file() else None
    package, _, rest = filename[len("package://"):].partition("/")
    roots = [parent for parent in urdf_path.resolve().parents if parent.name == package]
    for var, sub in (("ROS_PACKAGE_PATH", ""), ("AMENT_PREFIX_PATH", "share")):
        roots += [Path(d) / sub / package for d in os.environ.get(var, "").split(os.pathsep) if d]
    for root in roots:
        path = root / rest
        if path.is_file():
            return path
    return None


def _scale(mesh) -> tuple:
    s = mesh.scale
    if s is None:
        return (1.0, 1.0, 1.0)
    s = np.broadcast_to(np.asarray(s, float), (3,))
    return tuple(float(v) for v in s)


def _shape(urdf, link: str, key: str, geometry):
    """The scene shape of a yourdfpy Geometry; None for a geometry the scene has no shape for."""
    if geometry is None:
        return None
    if geometry.box is not None:
        return Box(tuple(float(v) for v in geometry.box.size))
    if geometry.sphere is not None:
        return Sphere(float(geometry.sphere.radius))
    if geometry.cylinder is not None:
        return Cylinder(float(geometry.cylinder.radius), float(geometry.cylinder.length))
    if geometry.mesh is not None:
        path = resolve_mesh(urdf.path, geometry.mesh.filename)
        if path is None:
            raise InputError(str(urdf.path), f'link[@name="{link}"]/{key}/geometry/mesh/@filename',
                             "a mesh file that exists (package://NAME/... under a folder NAME above the URDF, "
                             "in ROS_PACKAGE_PATH or AMENT_PREFIX_PATH; or a path relative to the URDF)",
                             f"'{geometry.mesh.filename}', which was not found", urdf.lines.get(("link", link)))
        return Mesh(path, _scale(geometry.mesh))
    return None


@lru_cache(maxsize=8)
def _read(urdf_path: str, mtime_ns: int):
    from .urdf import read_urdf

    return read_urdf(urdf_path)


def urdf_elements(robot: Robot, kind: str = "visual") -> tuple:
    """Every ``<visual>`` (kind "visual") or ``<collision>`` element of the robot's URDF links under
    its base, as Elements (document order); an InputError if the URDF has none of that kind."""
    path = Path(robot.urdf_path)
    urdf = _read(str(path), path.stat().st_mtime_ns)
    place = link_placements(urdf, robot.base)
    out, errors = [], []
    for lk in urdf.model.links:
        if lk.name not in place:
            continue
        body, T_body_link = place[lk.name]
        for i, el in enumerate(lk.visuals if kind == "visual" else lk.collisions):
            try:
                shape = _shape(urdf, lk.name, f"{kind}[{i + 1}]", el.geometry)
            except InputError as exc:
                errors.append(exc)
                continue
            if shape is not None:
                T_link_shape = np.eye(4) if el.origin is None else np.asarray(el.origin, float)
                out.append(Element(lk.name, body, T_body_link, shape, T_link_shape))
    if errors:
        raise InputError.many(errors)
    if not out:
        raise InputError(str(path), "robot", f"<{kind}> elements on the links (the 3D view draws them)",
                         f"no <{kind}> element with a box, sphere, cylinder or mesh")
    return tuple(out)


# ---- capsules along the links -------------------------------------------------------------------
def segment_capsule(a, b, radius_m: float):
    """(Capsule, T_frame_shape) of the segment a -> b (3,) in one frame: z along b - a, centred."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    length = float(np.linalg.norm(d))
    z = d / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return Capsule(float(radius_m), length), _T(np.column_stack([x, np.cross(z, x), z]), 0.5 * (a + b))


def _segments(robot: Robot) -> dict:
    """{body: [end points (3,) in the body frame]}: child joint origins, then contact points."""
    ends: dict = {}
    for j in robot.joints:
        ends.setdefault(j.parent, []).append(np.asarray(j.offset_m, float))
    for c in robot.contacts:
        ends.setdefault(c.parent, []).append(np.asarray(c.offset_m, float))
    return ends


def capsule_elements(robot: Robot, radius_m: float) -> tuple:
    """Capsules of ``radius_m`` along the links, the trunk box and the sole plates (module docstring)."""
    if not radius_m > 0:
        raise InputError("scene", "capsule_radius_m", "a radius > 0 [m]", f"{radius_m}")
    out = []
    for body, ends in _segments(robot).items():
        link = robot.base if body == robot.base else f"{body}_link"
        if body == robot.base:
            pts = np.vstack([np.zeros(3), *ends])
            lo, hi = pts.min(axis=0) - radius_m, pts.max(axis=0) + radius_m
            out.append(Element(link, body, np.eye(4), Box(tuple(float(v) for v in hi - lo)), _T(p=0.5 * (lo + hi))))
            continue
        for end in ends:
            if np.linalg.norm(end) >= MIN_SEGMENT_M:
                shape, T = segment_capsule(np.zeros(3), end, radius_m)
                out.append(Element(link, body, np.eye(4), shape, T))
    for c in robot.contacts:
        if c.kind == "sole" and c.support_length_m:
            T_link_contact = _T(c.R_link_contact, c.offset_m)
            plate = Box((float(c.support_length_m), float(c.support_width_m), SOLE_PLATE_M))
            out.append(Element(f"{c.name}_sole", c.parent, np.eye(4), plate,
                               T_link_contact @ _T(p=(0.0, 0.0, 0.5 * SOLE_PLATE_M))))
    return tuple(out)
