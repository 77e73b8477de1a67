"""Pinocchio + coal on a URDF robot's own collision geometry: the independent check of
posture_opt/model/collision.py (its primitives must never be closer than coal says the meshes are).

Pinocchio reads the URDF with its collision elements into a GeometryModel (meshes as coal BVHs
of their triangles, primitives as coal's own shapes), places them at a posture (free-flyer base:
position, then the X-Y-Z Euler rotation as a quaternion, then the joint angles), and coal gives
per link pair the least distance over the two links' geometry objects:
- ``mesh``: coal's distance between the triangle meshes (BVHs): exact, 0 when they intersect
  (coal gives no depth for meshes), ~1.5 ms per pair;
- ``hull``: the distance between their convex hulls (GJK, EPA inside: negative by the depth),
  ~0.1 ms; hull(M) contains M, so hull <= mesh always: a primitive distance <= the hull distance
  is <= the mesh distance, and the containment check needs the slow mesh distance only where
  the hull one is not enough.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from posture_opt.model import spatial


def package_dirs(urdf_path: Path) -> list[str]:
    """Where Pinocchio looks for meshes: the folders holding the packages its package:// filenames
    name (a folder above the URDF), and the URDF's own folder (for relative filenames)."""
    names = set(re.findall(r'package://([^/"]+)/', Path(urdf_path).read_text()))
    above = [str(a.parent) for a in Path(urdf_path).resolve().parents if a.name in names]
    return above + [str(Path(urdf_path).resolve().parent)]


class CoalOracle:
    """One robot's Pinocchio model and collision GeometryModel, with coal distances per link pair."""

    def __init__(self, robot):
        import pinocchio as pin

        self.pin, self.robot = pin, robot
        self.model = pin.buildModelFromUrdf(str(robot.urdf_path), pin.JointModelFreeFlyer())
        self.geom = pin.buildGeomFromUrdf(self.model, str(robot.urdf_path), pin.GeometryType.COLLISION,
                                          package_dirs=package_dirs(robot.urdf_path))
        self.data, self.gdata = self.model.createData(), pin.GeometryData(self.geom)
        self.link_of = [self.model.frames[g.parentFrame].name for g in self.geom.geometryObjects]
        self.hulls = [self._hull(g.geometry) for g in self.geom.geometryObjects]

    @staticmethod
    def _hull(shape):
        if hasattr(shape, "buildConvexHull"):
            shape.buildConvexHull(True, "Qt")
            return shape.convex
        return shape  # a primitive is its own hull

    def configuration(self, pose, q) -> np.ndarray:
        """Pinocchio's q of the project's (pose [m, rad], q [rad], joint-number order)."""
        pin = self.pin
        x = pin.neutral(self.model)
        x[:3] = pose[:3]
        x[3:7] = pin.Quaternion(spatial.euler_xyz_np(*pose[3:])).coeffs()
        for j in self.robot.joints:
            x[self.model.joints[self.model.getJointId(j.name)].idx_q] = q[j.index]
        return x

    def place(self, pose, q) -> None:
        self.pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, self.configuration(pose, q))

    def _objects(self, link: str) -> list[int]:
        return [k for k, name in enumerate(self.link_of) if name == link]

    def _distance(self, shapes, i: int, j: int) -> float:
        import coal

        res = coal.DistanceResult()
        return float(coal.distance(shapes[i], self.gdata.oMg[i], shapes[j], self.gdata.oMg[j],
                                   coal.DistanceRequest(), res))

    def link_distance(self, pair, kind: str = "mesh") -> float:
        """The least coal distance between the two links' geometry objects at the placed posture [m]."""
        shapes = self.hulls if kind == "hull" else [g.geometry for g in self.geom.geometryObjects]
        return min(self._distance(shapes, i, j) for i in self._objects(pair[0]) for j in self._objects(pair[1]))

    def distances(self, pose, q, pairs, kind: str = "mesh") -> np.ndarray:
        """Per link pair, the coal distance at the posture (pose, q) [m]."""
        self.place(np.asarray(pose, float), np.asarray(q, float))
        return np.array([self.link_distance(p, kind) for p in pairs])
