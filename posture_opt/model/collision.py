"""A robot's collision geometry: swept-sphere primitives (spheres and capsules) fixed to its
bodies, and the link pairs to check.

Primitives, each in its body's frame (the base, or the frame a joint moves; a URDF link on fixed
joints belongs to the moving link above it, T_body_link the product of the fixed origins):
- URDF robots, each ``<collision>`` element (model/collision_urdf.py) in T_body_shape =
  T_body_link T_link_shape: a sphere as it is; a capsule (radius r, length L along the shape's z)
  as it is; a cylinder (r, L) by the capsule of least excess that contains it, found by hand:
  a capsule on the axis with half-segment h and radius sqrt(r^2 + (L/2 - h)^2) reaches beyond the
  cylinder by that radius - r sideways and by h + radius - L/2 along the axis; the two are equal at
  h = L/2 - r (radius r sqrt 2) when L/2 > r, else the sphere h = 0 (radius sqrt(r^2 + L^2/4));
  a box and a mesh by the capsules of model/collision_fit.py (a mesh's fit cached by its hash);
- YAML robots, capsules along the links: on each body, one from its origin to each child joint's
  origin and to each contact frame's origin on it (where that is not the origin itself), of the
  file's ``collision.capsule_radius_m``; a link is named after its body (the base or the joint);
- any robot file's ``collision.links`` replaces a link's primitives with its own (in the link's
  frame); ``collision: false``: no geometry (``robot_geometry`` returns None).

Pairs (links with primitives): every pair of links minus those on one body, minus adjacent ones
(one's body is the joint whose parent body is the other's), minus the file's ``ignore_pairs`` and
the SRDF's ``disable_collisions``, minus those already in contact at the zero posture (q = 0:
their least primitive distance <= 0), which ``excluded`` lists with that distance so that a
report can say which. Distances: model/collision_eval.py.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np

from ..config.robot_file import is_urdf_wrapper, load_robot_file, load_urdf_wrapper
from ..config.yamlio import load_yaml
from ..errors import InputError
from . import collision_eval, collision_fit, collision_urdf


@dataclass(frozen=True)
class Primitive:
    """A sphere (a == b) or capsule on ``link``, fixed in ``body``'s frame: segment a -> b and
    radius [m]; ``source`` says where it comes from (for reports)."""

    link: str
    body: str
    a_m: tuple[float, float, float]
    b_m: tuple[float, float, float]
    radius_m: float
    source: str

    @property
    def is_sphere(self) -> bool:
        return self.a_m == self.b_m


@dataclass(frozen=True)
class ExcludedPair:
    """A link pair not checked: why ('same body', 'adjacent', 'ignored', 'srdf', 'in contact at
    zero') and, for the last, the least distance at the zero posture [m]."""

    links: tuple[str, str]
    reason: str
    distance_m: float | None = None


@dataclass(frozen=True, eq=False)
class RobotGeometry:
    """The primitives, the checked link pairs and the primitive pairs they hold, as arrays."""

    robot: str
    bodies: tuple[str, ...]  # the order of T_world_body in collision_eval
    primitives: tuple[Primitive, ...]
    pairs: tuple[tuple[str, str], ...]
    excluded: tuple[ExcludedPair, ...]
    pair_i: np.ndarray  # (P,) primitive indices of each primitive pair
    pair_j: np.ndarray
    pair_link: np.ndarray  # (P,) index into pairs

    @property
    def body_of(self) -> tuple[str, ...]:
        return tuple(p.body for p in self.primitives)

    @property
    def body_index(self) -> np.ndarray:
        return np.array([self.bodies.index(p.body) for p in self.primitives], int)

    @property
    def a_body(self) -> np.ndarray:
        return np.array([p.a_m for p in self.primitives], float).reshape(-1, 3)

    @property
    def b_body(self) -> np.ndarray:
        return np.array([p.b_m for p in self.primitives], float).reshape(-1, 3)

    @property
    def radius_m(self) -> np.ndarray:
        return np.array([p.radius_m for p in self.primitives], float)

    @property
    def is_sphere(self) -> np.ndarray:
        return np.array([p.is_sphere for p in self.primitives], bool)

    @property
    def links(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(p.link for p in self.primitives))


# ---- primitives in a body frame ---------------------------------------------------------------------
def _point(T: np.ndarray, x) -> tuple[float, float, float]:
    return tuple(float(v) for v in T[:3, :3] @ np.asarray(x, float) + T[:3, 3])


def _placed(link, body, T_body_shape, a, b, r, source) -> Primitive:
    return Primitive(link, body, _point(T_body_shape, a), _point(T_body_shape, b), float(r), source)


def cylinder_capsule(r: float, length: float) -> tuple[float, float]:
    """(half-segment h, radius) of the capsule of least excess holding a cylinder (module docstring)."""
    if length / 2 > r:
        return length / 2 - r, r * 2 ** 0.5
    return 0.0, (r * r + length * length / 4) ** 0.5


def _box_fits(size) -> tuple:
    import trimesh

    return tuple(p.fit for p in collision_fit.fit_mesh(trimesh.creation.box(extents=size)))


def _element_primitives(c: collision_urdf.UrdfCollision, body: str, T_body_link: np.ndarray) -> list[Primitive]:
    """One <collision> element's primitives in its body's frame (module docstring)."""
    T = T_body_link @ c.T_link_shape
    z = np.array([0.0, 0.0, 1.0])
    if c.kind == "sphere":
        return [_placed(c.link, body, T, (0, 0, 0), (0, 0, 0), c.radius_m, "sphere")]
    if c.kind == "capsule":
        return [_placed(c.link, body, T, -c.length_m / 2 * z, c.length_m / 2 * z, c.radius_m, "capsule")]
    if c.kind == "cylinder":
        h, r = cylinder_capsule(c.radius_m, c.length_m)
        return [_placed(c.link, body, T, -h * z, h * z, r, "cylinder")]
    fits = _box_fits(c.size_m) if c.kind == "box" else _mesh_fits(c)
    source = "box" if c.kind == "box" else f"mesh {c.mesh_path.name}"
    return [_placed(c.link, body, T, f.a_m, f.b_m, f.radius_m, source) for f in fits]


def _mesh_fits(c: collision_urdf.UrdfCollision) -> tuple:
    try:
        return collision_fit.mesh_primitives(c.mesh_path, c.scale)
    except (collision_fit.MeshReadError, OSError) as exc:
        raise InputError(str(c.mesh_path), "", "a mesh file trimesh can read (STL, OBJ, PLY; DAE with pycollada)",
                         str(exc)) from None


def urdf_primitives(robot, placements) -> list[Primitive]:
    """The primitives of every <collision> element of the base's subtree."""
    out = []
    for c in collision_urdf.read_collisions(robot.urdf_path):
        if c.link in placements:  # links above the base (a world link) go with it
            body, T_body_link = placements[c.link]
            out += _element_primitives(c, body, T_body_link)
    return out


def yaml_primitives(robot, radius_m: float) -> list[Primitive]:
    """Capsules along a YAML robot's links (module docstring)."""
    ends: dict[str, list] = {robot.base: []}
    for j in robot.joints:
        ends.setdefault(j.name, [])
        ends.setdefault(j.parent, []).append(np.asarray(j.offset_m, float))
    for c in robot.contacts:
        ends.setdefault(c.parent, []).append(np.asarray(c.offset_m, float))
    return [Primitive(body, body, (0.0, 0.0, 0.0), tuple(map(float, e)), float(radius_m), "along the link")
            for body, es in ends.items() for e in es if np.any(e != 0)]


def override(primitives: list[Primitive], spec, doc, placements) -> list[Primitive]:
    """The file's ``collision.links`` in place of those links' primitives (shapes in the link frame)."""
    if not spec.links:
        return primitives
    errors = [doc.error(("collision", "links", name), "the name of a link of the robot", f"'{name}', which it lacks")
              for name in spec.links if name not in placements]
    if errors:
        raise InputError.many(errors)
    out = [p for p in primitives if p.link not in spec.links]
    for link, shapes in spec.links.items():
        body, T = placements[link]
        for s in shapes:
            centre = s.centre_m or (0.0, 0.0, 0.0)
            a, b = (centre, centre) if s.kind == "sphere" else (s.from_m, s.to_m)
            out.append(_placed(link, body, T, a, b, s.radius_m, "robot file"))
    return out


# ---- pairs ------------------------------------------------------------------------------------------------
def _pair(a: str, b: str) -> tuple[str, str]:
    return (a, b) if a <= b else (b, a)


def _structural(robot, primitives, ignored, srdf) -> tuple[list, list]:
    """(candidate link pairs, excluded pairs) before the zero-posture test."""
    body = {p.link: p.body for p in primitives}
    adjacent = {_pair(j.parent, j.name) for j in robot.joints}
    ignored, srdf = {_pair(*p) for p in ignored}, {_pair(*p) for p in srdf}
    keep, excluded = [], []
    for la, lb in combinations(sorted(body), 2):
        reason = ("same body" if body[la] == body[lb] else "adjacent" if _pair(body[la], body[lb]) in adjacent
                  else "ignored" if (la, lb) in ignored else "srdf" if (la, lb) in srdf else None)
        if reason:
            excluded.append(ExcludedPair((la, lb), reason))
        else:
            keep.append((la, lb))
    return keep, excluded


def _primitive_pairs(primitives, pairs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every primitive pair of the link pairs: (i, j, link pair index), spheres first in a pair."""
    by_link: dict[str, list[int]] = {}
    for k, p in enumerate(primitives):
        by_link.setdefault(p.link, []).append(k)
    rows = []
    for n, (la, lb) in enumerate(pairs):
        for i in by_link[la]:
            for j in by_link[lb]:
                first, second = (j, i) if primitives[j].is_sphere and not primitives[i].is_sphere else (i, j)
                rows.append((first, second, n))
    arr = np.array(rows, int).reshape(-1, 3)
    return arr[:, 0], arr[:, 1], arr[:, 2]


def _geometry(robot, primitives, pairs, excluded) -> RobotGeometry:
    bodies = (robot.base, *(j.name for j in robot.joints))
    i, j, n = _primitive_pairs(primitives, pairs)
    return RobotGeometry(robot.name, bodies, tuple(primitives), tuple(pairs), tuple(excluded), i, j, n)


def build_geometry(robot, primitives, ignored=(), srdf=()) -> RobotGeometry:
    """The geometry of these primitives with the pairs of the module docstring."""
    pairs, excluded = _structural(robot, primitives, ignored, srdf)
    trial = _geometry(robot, primitives, pairs, excluded)
    zero = np.zeros((1, 6)), np.zeros((1, robot.n_joints))
    d0 = collision_eval.link_distances_np(trial, collision_eval.body_transforms_np(robot, trial.bodies, *zero))[0]
    touching = [ExcludedPair(p, "in contact at zero", float(d)) for p, d in zip(pairs, d0) if d <= 0]
    kept = [p for p, d in zip(pairs, d0) if d > 0]
    return _geometry(robot, primitives, kept, excluded + touching)


# ---- a robot's geometry from its files ----------------------------------------------------------------
def _ignored(spec, doc, links) -> tuple:
    errors = [doc.error(("collision", "ignore_pairs", k), "two links of the robot", f"'{x}', which it lacks")
              for k, pair in enumerate(spec.ignore_pairs) for x in pair if x not in links]
    if errors:
        raise InputError.many(errors)
    return tuple(spec.ignore_pairs)


def _srdf(robot, spec, doc) -> tuple:
    """The SRDF's pairs: the file's ``collision.srdf`` or the robot's own."""
    ref = spec.srdf
    if ref is None:
        path = collision_urdf.default_srdf(robot.urdf_path)
    elif isinstance(ref, str):
        path = (Path(robot.path).parent / ref).resolve()
        if not path.is_file():
            raise doc.error(("collision", "srdf"), "an SRDF file (a path relative to this file)", f"'{ref}' -> {path}, "
                            "which does not exist")
    else:
        from .urdf import package_file

        path = package_file(_Keyed(doc, "collision"), ref)
    return () if path is None else collision_urdf.srdf_pairs(path, collision_urdf.link_names(robot.urdf_path))


class _Keyed:
    """A Document whose error keys sit under a prefix (package_file names ('urdf', 'path'))."""

    def __init__(self, doc, *prefix):
        self.doc, self.prefix = doc, prefix

    def error(self, key, expected, found):
        return self.doc.error((*self.prefix, "srdf", *key[1:]), expected, found)


def robot_geometry(robot) -> RobotGeometry | None:
    """The robot's collision geometry from its files (module docstring); None for ``collision: false``."""
    urdf = is_urdf_wrapper(load_yaml(robot.path))
    spec, doc = load_urdf_wrapper(robot.path) if urdf else load_robot_file(robot.path)
    spec = spec.collision
    if spec is None:
        return None
    if urdf:
        from .link_geometry import link_placements
        from .urdf import read_urdf

        placements = link_placements(read_urdf(robot.urdf_path), robot.base)
        primitives, srdf = urdf_primitives(robot, placements), _srdf(robot, spec, doc)
    else:
        placements = {b: (b, np.eye(4)) for b in (robot.base, *(j.name for j in robot.joints))}
        primitives, srdf = yaml_primitives(robot, spec.capsule_radius_m), ()
    primitives = override(primitives, spec, doc, placements)
    return build_geometry(robot, primitives, _ignored(spec, doc, placements), srdf)
