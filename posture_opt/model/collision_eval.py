"""Distances of a robot's collision primitives (model/collision.py's RobotGeometry) at postures:
a numpy batch (N postures at once: the GA, CMA-ES, the grid) and CasADi SX expressions (IPOPT),
both through model/distance.py's formulas.

Frames: every primitive is fixed in its body's frame (the base, or the frame a joint moves:
``Frames.T_world_link[body]`` of model/robot.py). ``body_transforms_np`` is that forward
kinematics in numpy for a batch: T_world_base = [Rx(rx) Ry(ry) Rz(rz), P] of the pose
[Px, Py, Pz, Rx, Ry, Rz] (m, rad), T_world_joint = T_world_parent T_parent_joint Rot(axis, q_j)
(Rodrigues); T is (N, n_bodies, 4, 4) in ``geometry.bodies``' order. A primitive's world points
are a_world = R_world_body a_body + p_world_body (the same for b).

Outputs [m]: ``self_distances_*``: one signed distance per primitive pair (geometry.pair_i,
pair_j), in that order; ``link_distances_np``: per checked link pair, the least over its
primitive pairs; ``environment_distances_*``: per primitive and object (primitive-major).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from . import distance as dist
from . import spatial
from .kinematics import forward_kinematics


# ---- numpy forward kinematics of the bodies -----------------------------------------------------------
def _rotations(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rot(axis, angle) for a batch of angles (N,) -> (N, 3, 3) (Rodrigues)."""
    K = spatial.skew_np(axis)
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _euler_xyz(rpy: np.ndarray) -> np.ndarray:
    """Rx(rx) Ry(ry) Rz(rz) for (N, 3) angles -> (N, 3, 3)."""
    ex, ey, ez = np.eye(3)
    return _rotations(ex, rpy[:, 0]) @ _rotations(ey, rpy[:, 1]) @ _rotations(ez, rpy[:, 2])


def body_transforms_np(robot, bodies, pose: np.ndarray, q: np.ndarray) -> np.ndarray:
    """T_world_body (N, len(bodies), 4, 4) for poses (N, 6) [m, rad] and joint angles (N, n) [rad]."""
    pose, q = np.atleast_2d(np.asarray(pose, float)), np.atleast_2d(np.asarray(q, float))
    n = len(pose)
    T = {robot.base: np.zeros((n, 4, 4))}
    T[robot.base][:, :3, :3], T[robot.base][:, :3, 3], T[robot.base][:, 3, 3] = _euler_xyz(pose[:, 3:]), pose[:, :3], 1
    pending = list(robot.joints)
    while pending:  # a parent may come later in number order
        rest = [j for j in pending if j.parent not in T]
        for j in (j for j in pending if j.parent in T):
            T_pj = np.eye(4)
            T_pj[:3, :3], T_pj[:3, 3] = j.R_parent_joint, j.offset_m
            T_rot = np.zeros((n, 4, 4))
            T_rot[:, :3, :3], T_rot[:, 3, 3] = _rotations(np.asarray(j.axis, float), q[:, j.index]), 1.0
            T[j.name] = T[j.parent] @ T_pj @ T_rot
        pending = rest
    return np.stack([T[b] for b in bodies], axis=1)


# ---- world points ---------------------------------------------------------------------------------------
def world_points_np(geometry, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(a_world, b_world) of every primitive, each (N, n_primitives, 3)."""
    T_s = T[:, geometry.body_index]  # (N, S, 4, 4)
    R, p = T_s[:, :, :3, :3], T_s[:, :, :3, 3]
    return (np.einsum("nsij,sj->nsi", R, geometry.a_body) + p, np.einsum("nsij,sj->nsi", R, geometry.b_body) + p)


def world_points_sx(geometry, frames) -> tuple[list, list]:
    """(a_world, b_world) of every primitive as lists of 3x1 SX."""
    out_a, out_b = [], []
    for k, body in enumerate(geometry.body_of):
        T = frames.T_world_link[body]
        R, p = T[:3, :3], T[:3, 3]
        out_a.append(ca.mtimes(R, ca.DM(geometry.a_body[k])) + p)
        out_b.append(ca.mtimes(R, ca.DM(geometry.b_body[k])) + p)
    return out_a, out_b


def _components_np(X: np.ndarray, idx: np.ndarray) -> tuple:
    return (X[:, idx, 0], X[:, idx, 1], X[:, idx, 2])


def _components_sx(points: list, idx) -> tuple:
    return tuple(ca.vertcat(*[points[i][c] for i in idx]) for c in range(3))


# ---- self distances -------------------------------------------------------------------------------------
def _pair_kinds(geometry):
    """Indices of the primitive pairs by kind: both spheres, sphere-capsule (sphere first in the
    pair, geometry's order) and capsule-capsule."""
    si, sj = geometry.is_sphere[geometry.pair_i], geometry.is_sphere[geometry.pair_j]
    return np.flatnonzero(si & sj), np.flatnonzero(si & ~sj), np.flatnonzero(~si & ~sj)


def _self_formulas(o, get, radius, geometry):
    """[(pair indices, values)] for the three kinds, with get(which, idx) giving components."""
    ss, sc, cc = _pair_kinds(geometry)
    i, j = geometry.pair_i, geometry.pair_j
    out = []
    if len(ss):
        out.append((ss, dist.sphere_sphere(o, get("a", i[ss]), radius(i[ss]), get("a", j[ss]), radius(j[ss]))))
    if len(sc):
        out.append((sc, dist.sphere_capsule(o, get("a", i[sc]), radius(i[sc]), get("a", j[sc]), get("b", j[sc]),
                                            radius(j[sc]))))
    if len(cc):
        out.append((cc, dist.capsule_capsule(o, get("a", i[cc]), get("b", i[cc]), radius(i[cc]),
                                             get("a", j[cc]), get("b", j[cc]), radius(j[cc]))))
    return out


BLOCK = 32  # postures per numpy pass: the temporaries (BLOCK x pairs) stay in cache, twice as fast as one pass


def _blocked(fn):
    """fn over T in blocks of BLOCK postures, the results stacked: the same numbers, less memory traffic."""
    def run(geometry, T, *args):
        return np.concatenate([fn(geometry, T[k:k + BLOCK], *args) for k in range(0, max(len(T), 1), BLOCK)])

    run.__doc__ = fn.__doc__
    return run


@_blocked
def self_distances_np(geometry, T: np.ndarray) -> np.ndarray:
    """Signed distance of every primitive pair at each posture: (N, n_pairs) [m]."""
    A, B = world_points_np(geometry, T)
    out = np.empty((len(T), len(geometry.pair_i)))

    def get(which, idx):
        return _components_np(A if which == "a" else B, idx)

    def radius(idx):
        return geometry.radius_m[idx]

    for idx, values in _self_formulas(dist.NUMPY, get, radius, geometry):
        out[:, idx] = values
    return out


def self_distances_sx(geometry, frames) -> ca.SX:
    """The same as SX, one row per primitive pair."""
    A, B = world_points_sx(geometry, frames)
    rows = [None] * len(geometry.pair_i)

    def get(which, idx):
        return _components_sx(A if which == "a" else B, idx)

    def radius(idx):
        return ca.DM(geometry.radius_m[idx])

    for idx, values in _self_formulas(dist.CASADI, get, radius, geometry):
        for m, k in enumerate(idx):
            rows[k] = values[m]
    return ca.vertcat(*rows) if rows else ca.SX(0, 1)


def link_distances_np(geometry, T: np.ndarray) -> np.ndarray:
    """Per checked link pair (geometry.pairs), the least of its primitive pairs' distances (N, n_links)."""
    d = self_distances_np(geometry, T)
    out = np.full((len(T), len(geometry.pairs)), np.inf)
    np.minimum.at(out, (slice(None), geometry.pair_link), d)
    return out


# ---- the environment --------------------------------------------------------------------------------------
def _object_formula(o, a, b, r, sphere: bool, obj):
    if isinstance(obj, dist.HalfSpace):
        return dist.sphere_halfspace(o, a, r, obj) if sphere else dist.capsule_halfspace(o, a, b, r, obj)
    if isinstance(obj, dist.Box):
        return dist.sphere_box(o, a, r, obj) if sphere else dist.capsule_box(o, a, b, r, obj)
    raise TypeError(f"an environment object is a Box or a HalfSpace, not {type(obj).__name__}")


@_blocked
def environment_distances_np(geometry, T: np.ndarray, objects) -> np.ndarray:
    """Signed distance of every primitive to every object: (N, n_primitives, n_objects) [m]."""
    A, B = world_points_np(geometry, T)
    out = np.empty((len(T), len(geometry.body_of), len(objects)))
    for sphere in (True, False):
        idx = np.flatnonzero(geometry.is_sphere == sphere)
        if len(idx):
            a, b, r = _components_np(A, idx), _components_np(B, idx), geometry.radius_m[idx]
            for k, obj in enumerate(objects):
                out[:, idx, k] = _object_formula(dist.NUMPY, a, b, r, sphere, obj)
    return out


def environment_distances_sx(geometry, frames, objects) -> ca.SX:
    """The same as SX, primitive-major: row s * n_objects + k."""
    A, B = world_points_sx(geometry, frames)
    rows = [None] * (len(geometry.body_of) * len(objects))
    for sphere in (True, False):
        idx = np.flatnonzero(geometry.is_sphere == sphere)
        if len(idx):
            a, b, r = _components_sx(A, idx), _components_sx(B, idx), ca.DM(geometry.radius_m[idx])
            for k, obj in enumerate(objects):
                values = _object_formula(dist.CASADI, a, b, r, sphere, obj)
                for m, s in enumerate(idx):
                    rows[s * len(objects) + k] = values[m]
    return ca.vertcat(*rows) if rows else ca.SX(0, 1)


def distance_function(robot, geometry, objects=()) -> ca.Function:
    """collision_distances(pose, q) -> (d_self_m, d_env_m): the SX expressions above as a Function."""
    pose, q = ca.SX.sym("pose", 6), ca.SX.sym("q", robot.n_joints)
    frames = forward_kinematics(robot, pose, q)
    return ca.Function("collision_distances", [pose, q],
                       [self_distances_sx(geometry, frames), environment_distances_sx(geometry, frames, objects)],
                       ["pose", "q"], ["d_self_m", "d_env_m"])
