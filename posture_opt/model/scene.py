"""A robot at a posture as a 3D scene: what the 3D views draw (plotting/scene3d.py stills,
plotting/scene_html.py the interactive page), in plain numbers.

Frames and units: the world (x forward, y left, z up), metres. A ``Body`` is one geometry element
of one link:

    T_world_shape = T_world_link @ T_link_shape

where ``T_world_link`` is the link frame at the posture and ``T_link_shape`` the element's own
placement in it (a URDF ``<visual>``/``<collision>`` ``<origin>``); the shape (mesh, sphere, box,
cylinder, capsule: model/shapes.py, re-exported here) lies in its own frame.

Link frames come from the project's own kinematics: ``forward_kinematics(robot, pose, q)`` gives
``T_world_body`` for the base and every moving joint's child link, and a URDF link fixed to a body
adds its fixed chain, ``T_world_link = T_world_body @ T_body_link`` (model/link_geometry.py). The
environment: boxes (``EnvBox``: centre and axes ``T_world_box``, edge lengths) and the ground,
the plane z = ``ground_z_m`` (None: none drawn). ``MarkedPair``: two world points joined by a line
and a label (a closest pair and its signed distance, negative inside).

Builders: :func:`robot_scene` (a robot, a pose (6,) m/rad and joint angles q (n,) rad, robot joint
order) and :func:`problem_scene` (a problem and a design: its pose, the IK's q, its ground and the
pushed object).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import InputError
from . import link_geometry
from .robot import Robot
from .kinematics import forward_kinematics
from .shapes import SHAPES, Box, Capsule, Cylinder, Mesh, Sphere

GEOMETRIES = ("visual", "collision", "capsules")
CAPSULE_RADIUS_M = 0.035  # the paper robot's links as capsules: 7 cm thick limbs on 0.2-0.25 m links
OBJECT_DEPTH_M = 0.12  # the pushed object's depth behind its face (the side view's block, side_view.py)
OBJECT_MARGIN_M = 0.15  # how far the object reaches beyond the palms, sideways and above

COLORS = {"left": (0.33, 0.53, 0.85), "right": (0.92, 0.55, 0.22), "trunk": (0.70, 0.71, 0.73)}
BOX_COLOR = (0.62, 0.50, 0.36)


def _eye():
    return np.eye(4)


@dataclass(frozen=True, eq=False)
class Body:
    """One geometry element of one link, placed at the posture (see the module docstring)."""

    link: str
    T_world_link: np.ndarray
    shape: object  # one of SHAPES (model/shapes.py)
    T_link_shape: np.ndarray = field(default_factory=_eye)
    side: str = "trunk"  # "left" | "right" | "trunk": which limb moves it (the colour key)
    color: tuple = COLORS["trunk"]  # RGB in [0, 1]

    @property
    def T_world_shape(self) -> np.ndarray:
        return self.T_world_link @ self.T_link_shape


@dataclass(frozen=True, eq=False)
class EnvBox:
    name: str
    T_world_box: np.ndarray  # centre and axes
    size_m: tuple
    color: tuple = BOX_COLOR


@dataclass(frozen=True, eq=False)
class MarkedPair:
    """Two world points [m] drawn joined, with a label; distance_m signed (negative: inside)."""

    label: str
    p_a_world_m: np.ndarray
    p_b_world_m: np.ndarray
    distance_m: float | None = None

    @property
    def text(self) -> str:
        return self.label if self.distance_m is None else f"{self.label}: {1e3 * self.distance_m:+.1f} mm"


@dataclass(frozen=True, eq=False)
class Scene:
    name: str
    bodies: tuple
    boxes: tuple = ()
    pairs: tuple = ()
    ground_z_m: float | None = 0.0
    geometry: str = "visual"  # where the bodies came from: GEOMETRIES

    def with_pairs(self, pairs) -> "Scene":
        return Scene(self.name, self.bodies, self.boxes, tuple(pairs), self.ground_z_m, self.geometry)


def body_frames(robot: Robot, pose, q) -> dict:
    """{base or joint name: T_world_body (4, 4)} from forward_kinematics at pose (6,) m/rad, q (n,) rad.

    A joint's body frame is its frame after its own rotation, which is the URDF child link's frame.
    """
    pose = np.asarray(pose, float).ravel()
    q = np.asarray(q, float).ravel()
    if pose.size != 6 or q.size != robot.n_joints:
        raise ValueError(f"pose (6,) and q ({robot.n_joints},) expected, got {pose.shape} and {q.shape}")
    frames = forward_kinematics(robot, ca.DM(pose), ca.DM(q))
    return {name: np.array(ca.DM(T)) for name, T in frames.T_world_link.items()}


def body_sides(robot: Robot) -> dict:
    """{base or joint name: "left" | "right" | "trunk"}: the side of the one limb whose chains hold
    the body; a body on no chain, or on chains of both sides (a waist), is the trunk."""
    sides = {robot.base: "trunk"}
    for j in robot.joints:
        limbs = {c.limb for c in robot.contacts if j.index in c.chain}
        found = {"left" if limb.lower().startswith("l") else "right" for limb in limbs}
        sides[j.name] = found.pop() if len(found) == 1 else "trunk"
    for j in robot.joints:  # a joint on no chain (a head) takes its parent's side
        if not any(j.index in c.chain for c in robot.contacts) and j.parent in sides:
            sides[j.name] = sides[j.parent]
    return sides


def robot_scene(robot: Robot, pose, q, *, geometry: str | None = None, capsule_radius_m: float = CAPSULE_RADIUS_M,
                boxes=(), pairs=(), ground_z_m: float | None = 0.0, name: str | None = None) -> Scene:
    """The robot at pose (6,) m/rad and q (n,) rad as a Scene.

    geometry: "visual" or "collision" (a URDF robot's elements, meshes resolved to files) or
    "capsules" (a capsule of ``capsule_radius_m`` along every link, model/link_geometry.py); None:
    "visual" for a URDF robot, "capsules" for a YAML robot.
    """
    if geometry is None:
        geometry = "visual" if robot.urdf_path is not None else "capsules"
    if geometry not in GEOMETRIES:
        raise InputError("scene", "geometry", f"one of {', '.join(GEOMETRIES)}", repr(geometry))
    T_world_body = body_frames(robot, pose, q)
    sides = body_sides(robot)
    if geometry == "capsules":
        elements = link_geometry.capsule_elements(robot, capsule_radius_m)
    else:
        if robot.urdf_path is None:
            raise InputError(str(robot.path), "", f"a URDF robot for {geometry} geometry (a YAML robot has none: "
                             "geometry 'capsules')", "a YAML robot")
        elements = link_geometry.urdf_elements(robot, geometry)
    bodies = tuple(Body(e.link, T_world_body[e.body] @ e.T_body_link, e.shape, e.T_link_shape, sides[e.body],
                        COLORS[sides[e.body]]) for e in elements)
    return Scene(name or robot.name, bodies, tuple(boxes), tuple(pairs), ground_z_m, geometry)


def pushed_object(problem) -> EnvBox | None:
    """The object the palms push, as a box: its face through the palm targets, facing along the
    targets' mean z axis (the direction the object pushes on the hand), OBJECT_DEPTH_M deep, from
    the ground to OBJECT_MARGIN_M above the highest palm and OBJECT_MARGIN_M beyond the palms
    sideways. None when the problem has no palm contact."""
    palms = [t for c, t in zip(problem.robot.contacts, problem.contacts) if c.kind == "palm"]
    if not palms:
        return None
    n = np.mean([t.R_world[:, 2] for t in palms], axis=0)  # out of the face, towards the robot
    n[2] = 0.0
    if not np.linalg.norm(n) > 1e-9:
        return None
    x = -n / np.linalg.norm(n)  # into the object
    z = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    P = np.array([t.position_m for t in palms])
    face = float(np.mean(P @ x))
    ys = P @ y
    ground = ground_height(problem) or 0.0
    top = float(np.max(P[:, 2])) + OBJECT_MARGIN_M
    size = (OBJECT_DEPTH_M, float(np.ptp(ys)) + 2 * OBJECT_MARGIN_M, top - ground)
    centre = (face + 0.5 * OBJECT_DEPTH_M) * x + float(np.mean([ys.min(), ys.max()])) * y + 0.5 * (top + ground) * z
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = centre
    return EnvBox("pushed object", T, size)


def ground_height(problem) -> float | None:
    """The ground's height [m]: the lowest sole target's z (as the side view draws it); None without soles."""
    soles = [t for c, t in zip(problem.robot.contacts, problem.contacts) if c.kind == "sole"]
    return min(float(t.position_m[2]) for t in soles) if soles else None


def problem_scene(problem, design, *, q=None, geometry: str | None = None, pairs=(), boxes=None,
                  capsule_radius_m: float = CAPSULE_RADIUS_M, name: str | None = None) -> Scene:
    """The problem's robot at a design (n_design,) SI: pose ``problem.pose_of(design)``, joint angles
    q (n,) rad (default: the problem's IK at the design, ``problem.evaluate(design)['q']``), the
    ground under the soles, and ``boxes`` (default: the pushed object, :func:`pushed_object`)."""
    design = np.asarray(design, float).ravel()
    pose = problem.pose_of(design)
    if q is None:
        q = np.asarray(problem.evaluate(design)["q"], float).ravel()
    if boxes is None:
        box = pushed_object(problem)
        boxes = () if box is None else (box,)
    return robot_scene(problem.robot, pose, q, geometry=geometry, capsule_radius_m=capsule_radius_m, boxes=boxes,
                       pairs=pairs, ground_z_m=ground_height(problem), name=name or problem.name)


__all__ = ["Scene", "Body", "EnvBox", "MarkedPair", "Mesh", "Sphere", "Box", "Cylinder", "Capsule", "robot_scene",
           "problem_scene", "pushed_object", "ground_height", "body_frames", "body_sides", "GEOMETRIES", "SHAPES"]
