"""The shapes of a scene's bodies (model/scene.py), each in its own frame [m]:

    Mesh(path, scale)          the file's vertices, each axis times scale
    Sphere(radius_m)           centred at the origin
    Box(size_m)                centred, edges along the axes
    Cylinder(radius_m, length_m), Capsule(radius_m, length_m)
                               axis z, centred: the segment z in [-length/2, length/2] swept by the
                               radius (flat ends for the cylinder, as in URDF; round for the capsule)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True, eq=False)
class Mesh:
    path: Path
    scale: tuple = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class Sphere:
    radius_m: float


@dataclass(frozen=True)
class Box:
    size_m: tuple  # (x, y, z) edge lengths


@dataclass(frozen=True)
class Cylinder:
    radius_m: float
    length_m: float


@dataclass(frozen=True)
class Capsule:
    radius_m: float
    length_m: float


SHAPES = (Mesh, Sphere, Box, Cylinder, Capsule)
