"""Triangles of a scene's shapes (model/scene.py), for the 3D views.

Library: trimesh (already installed with yourdfpy, which depends on it): it reads STL, OBJ and
(with pycollada) DAE files, and makes the primitives' triangle meshes. A mesh with more than
``max_faces`` triangles is decimated by quadric error (trimesh's ``simplify_quadric_decimation``,
the fast-simplification package underneath): the G1's visual meshes hold 290,000 triangles, more
than a painter's-algorithm still can sort or a report page should carry; at 2,000 per link the
shapes stay recognisable (a link's silhouette moves by well under a millimetre).

    shape_triangles(shape, max_faces) -> (V (n, 3) [m] in the shape frame, F (m, 3) int vertex indices)
    world_triangles(body, max_faces)  -> (V in the world, F)                V_world = R V + p, (R, p) = T_world_shape

Primitives: a sphere is an icosphere (320 faces), a box its 12 triangles, a cylinder 24-sided, a
capsule a 16 x 12 UV capsule, all with the scene's conventions (centred, axis z).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..model.shapes import Box, Capsule, Cylinder, Mesh, Sphere

MAX_FACES = 2000


@lru_cache(maxsize=256)
def _mesh_file(path: str, mtime_ns: int, scale: tuple, max_faces: int):
    import trimesh

    mesh = trimesh.load(path, force="mesh")
    if len(mesh.faces) > max_faces:
        mesh = mesh.simplify_quadric_decimation(face_count=max_faces)
    V = np.asarray(mesh.vertices, float) * np.asarray(scale, float)
    F = np.asarray(mesh.faces, np.int64)
    V.setflags(write=False)
    F.setflags(write=False)
    return V, F


@lru_cache(maxsize=256)
def _primitive(kind: str, dims: tuple):
    import trimesh

    if kind == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=dims[0])
    elif kind == "box":
        mesh = trimesh.creation.box(extents=dims)
    elif kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=dims[0], height=dims[1], sections=24)
    else:  # capsule: trimesh's height is the distance between the two sphere centres, as the scene's length
        mesh = trimesh.creation.capsule(height=dims[1], radius=dims[0], count=[16, 12])
    V, F = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    V.setflags(write=False)
    F.setflags(write=False)
    return V, F


def shape_triangles(shape, max_faces: int = MAX_FACES):
    """(V, F) of a shape in its own frame (module docstring)."""
    if isinstance(shape, Mesh):
        from pathlib import Path

        path = Path(shape.path)
        return _mesh_file(str(path), path.stat().st_mtime_ns, tuple(shape.scale), int(max_faces))
    if isinstance(shape, Sphere):
        return _primitive("sphere", (float(shape.radius_m),))
    if isinstance(shape, Box):
        return _primitive("box", tuple(float(v) for v in shape.size_m))
    if isinstance(shape, Cylinder):
        return _primitive("cylinder", (float(shape.radius_m), float(shape.length_m)))
    if isinstance(shape, Capsule):
        return _primitive("capsule", (float(shape.radius_m), float(shape.length_m)))
    raise TypeError(f"not a scene shape: {shape!r}")


def world_triangles(body, max_faces: int = MAX_FACES):
    """(V_world (n, 3) [m], F (m, 3)) of a Body at its placement."""
    V, F = shape_triangles(body.shape, max_faces)
    T = body.T_world_shape
    return V @ T[:3, :3].T + T[:3, 3], F


def box_corners(size_m, T_world_box) -> np.ndarray:
    """(8, 3) world corners of a box of edge lengths size_m centred at T_world_box."""
    half = 0.5 * np.asarray(size_m, float)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    return (signs * half) @ np.asarray(T_world_box)[:3, :3].T + np.asarray(T_world_box)[:3, 3]


def scene_bounds(scene, max_faces: int = MAX_FACES) -> tuple[np.ndarray, np.ndarray]:
    """(lo (3,), hi (3,)) world bounds [m] of the bodies, boxes and marked points."""
    pts = [world_triangles(b, max_faces)[0] for b in scene.bodies]
    pts += [box_corners(bx.size_m, bx.T_world_box) for bx in scene.boxes]
    pts += [np.vstack([p.p_a_world_m, p.p_b_world_m]) for p in scene.pairs]
    allp = np.vstack(pts)
    return allp.min(axis=0), allp.max(axis=0)
