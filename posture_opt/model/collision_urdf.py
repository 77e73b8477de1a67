"""A URDF's collision geometry as written: each link's ``<collision>`` elements (their origin in
the link frame and their geometry), the files their meshes name, and an SRDF's
``disable_collisions``.

Frames: a collision element's ``<origin xyz rpy>`` places its geometry in its link's frame,
T_link_shape = [Rz(yaw) Ry(pitch) Rx(roll), xyz] (URDF's convention); a cylinder's or capsule's
axis is the shape frame's z, its length along it centred on the origin (``<capsule>`` is not URDF
1.0 but Drake and Gazebo read it so: the cylinder between the two half-spheres; read here, though
model/urdf.py's parser, yourdfpy, refuses a URDF holding one: "Unknown tag: capsule").

Mesh files (``<mesh filename=... scale=...>``), the first that exists of:
- ``package://PKG/REST``: REST under a folder named PKG above the URDF (a ROS package holding its
  urdf/ folder: example-robot-data's robots/ sit under share/example-robot-data/), under
  ROS_PACKAGE_PATH's folders, or the file of the installed Python distribution PKG whose path
  ends with REST (as model/urdf.py finds a wrapper's URDF);
- ``file://PATH`` and absolute paths as they are; other paths relative to the URDF's folder.
A mesh found nowhere is an InputError naming the URDF, the element, its line and the places
looked at.

SRDF: a robot's own, where it ships one (``<urdf stem>.srdf`` beside the URDF or in a sibling
srdf/ folder) or the wrapper's ``collision.srdf``; each ``<disable_collisions link1 link2>`` is a
pair not to check. A pair naming a link the URDF lacks is an InputError.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from . import spatial

KINDS = ("sphere", "cylinder", "capsule", "box", "mesh")


@dataclass(frozen=True)
class UrdfCollision:
    """One ``<collision>`` element: its link, its pose in the link frame, its geometry's numbers
    [m] (radius, length, size; a mesh's file and scale) and where it is written (key, line)."""

    link: str
    kind: str
    T_link_shape: np.ndarray
    radius_m: float | None = None
    length_m: float | None = None
    size_m: tuple | None = None
    mesh_path: Path | None = None
    scale: tuple = (1.0, 1.0, 1.0)
    key: str = ""
    line: int | None = None


def _parse(path: Path):
    from lxml import etree

    parser = etree.XMLParser(resolve_entities=False, no_network=True, remove_blank_text=True)
    try:
        return etree.parse(str(path), parser).getroot()
    except (OSError, etree.XMLSyntaxError) as exc:
        raise InputError(str(path), "", "a readable XML file", str(exc), getattr(exc, "lineno", None)) from None


def _numbers(text, n: int, positive: bool = False):
    """n finite numbers (positive ones when asked) from an attribute's text, or None."""
    try:
        vals = [float(x) for x in (text or "").split()]
    except ValueError:
        return None
    ok = len(vals) == n and all(math.isfinite(v) and (v > 0 or not positive) for v in vals)
    return vals if ok else None


class _Reader:
    """Reads one URDF's collision elements, gathering every error before raising them at once."""

    def __init__(self, path: Path):
        self.path, self.errors = path, []

    def err(self, elem, key, expected, found):
        self.errors.append(InputError(str(self.path), key, expected, found, elem.sourceline))

    def origin(self, elem, key) -> np.ndarray:
        T = np.eye(4)
        o = elem.find("origin")
        if o is None:
            return T
        xyz, rpy = _numbers(o.get("xyz", "0 0 0"), 3), _numbers(o.get("rpy", "0 0 0"), 3)
        if xyz is None or rpy is None:
            self.err(o, f"{key}/origin", "xyz and rpy of three finite numbers each", repr(dict(o.attrib)))
            return T
        T[:3, :3], T[:3, 3] = spatial.rpy_urdf_np(*rpy), xyz
        return T

    def number(self, g, attr, key, n=1):
        vals = _numbers(g.get(attr), n, positive=True)
        if vals is None:
            self.err(g, f"{key}/@{attr}", f"{n} positive finite number{'s' if n > 1 else ''} [m]", repr(g.get(attr)))
            return None
        return tuple(vals) if n > 1 else vals[0]

    def element(self, link: str, i: int, c) -> UrdfCollision | None:
        key = f'link[@name="{link}"]/collision[{i + 1}]'
        geometry = c.find("geometry")
        shapes = [] if geometry is None else [g for g in geometry if isinstance(g.tag, str)]
        if len(shapes) != 1 or shapes[0].tag not in KINDS:
            found = "no <geometry>" if geometry is None else (f"<{shapes[0].tag}>" if shapes else "an empty one")
            self.err(c, f"{key}/geometry", f"a <geometry> holding one of {', '.join(KINDS)}", found)
            return None
        g, T = shapes[0], self.origin(c, key)
        gkey = f"{key}/geometry/{g.tag}"
        out = UrdfCollision(link, g.tag, T, key=gkey, line=g.sourceline)
        if g.tag in ("sphere", "cylinder", "capsule"):
            out = _replace(out, radius_m=self.number(g, "radius", gkey))
        if g.tag in ("cylinder", "capsule"):
            out = _replace(out, length_m=self.number(g, "length", gkey))
        if g.tag == "box":
            out = _replace(out, size_m=self.number(g, "size", gkey, 3))
        if g.tag == "mesh":
            out = self.mesh(g, gkey, out)
        return out

    def mesh(self, g, key, out: UrdfCollision) -> UrdfCollision:
        scale = _numbers(g.get("scale", "1 1 1"), 3)
        if scale is None or not all(s != 0 for s in scale):
            self.err(g, f"{key}/@scale", "three non-zero finite numbers", repr(g.get("scale")))
            scale = (1.0, 1.0, 1.0)
        name = g.get("filename")
        found, tried = mesh_file(name or "", self.path)
        where = (f"looked at {', '.join(tried)}" if tried
                 else "no folder or installed distribution of its package holds it")
        if found is None:
            self.err(g, f"{key}/@filename", "a mesh file (STL, OBJ, DAE, ...) that exists: package://PKG/... under "
                     "a folder PKG above the URDF or in the installed distribution PKG, or a path from the "
                     "URDF's folder (or collision: false in the robot file, for no collision geometry)",
                     f"{name!r}: no such file ({where})")
        return _replace(out, mesh_path=found, scale=tuple(scale))


def _replace(c: UrdfCollision, **kw) -> UrdfCollision:
    from dataclasses import replace

    return replace(c, **kw)


def read_collisions(urdf_path: Path) -> tuple[UrdfCollision, ...]:
    """Every link's ``<collision>`` elements, in document order; all bad ones at once."""
    reader = _Reader(Path(urdf_path))
    out = []
    for link in _parse(Path(urdf_path)).findall("link"):
        for i, c in enumerate(link.findall("collision")):
            got = reader.element(link.get("name"), i, c)
            if got is not None:
                out.append(got)
    if reader.errors:
        raise InputError.many(reader.errors)
    return tuple(out)


# ---- mesh files --------------------------------------------------------------------------------------
def _distribution_file(package: str, rest: str) -> Path | None:
    """The file of the installed distribution ``package`` whose path ends with ``rest``, if one."""
    import importlib.metadata as metadata

    try:
        dist = metadata.distribution(package)
    except (metadata.PackageNotFoundError, ValueError):
        return None
    want = "/" + rest.strip("/")
    hits = [f for f in (dist.files or ()) if ("/" + f.as_posix()).endswith(want)]
    return Path(dist.locate_file(hits[0])) if len(hits) == 1 else None


def _package_candidates(package: str, rest: str, urdf_path: Path) -> list[Path]:
    roots = [p for p in Path(urdf_path).resolve().parents if p.name == package]
    for entry in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        roots += [Path(entry) / package] + ([Path(entry)] if Path(entry).name == package else [])
    out = [r / rest for r in roots]
    dist = _distribution_file(package, rest)
    return out + ([dist] if dist is not None else [])


def mesh_file(filename: str, urdf_path: Path) -> tuple[Path | None, list[str]]:
    """(the mesh file a URDF's filename names, or None; the places looked at) (module docstring)."""
    if not filename:
        return None, []
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://"):].partition("/")
        candidates = _package_candidates(package, rest, urdf_path) if package and rest else []
    elif filename.startswith("file://"):
        candidates = [Path(filename[len("file://"):])]
    else:
        candidates = [Path(urdf_path).parent / filename]
    for c in candidates:
        if c.is_file():
            return c.resolve(), []
    return None, [str(c) for c in candidates]


# ---- SRDF ---------------------------------------------------------------------------------------------
def default_srdf(urdf_path: Path) -> Path | None:
    """The robot's own SRDF: <stem>.srdf beside the URDF or in a sibling srdf/ folder."""
    urdf_path = Path(urdf_path)
    for c in (urdf_path.with_suffix(".srdf"), urdf_path.parent.parent / "srdf" / f"{urdf_path.stem}.srdf"):
        if c.is_file():
            return c
    return None


def srdf_pairs(srdf_path: Path, links) -> tuple[tuple[str, str], ...]:
    """The SRDF's ``disable_collisions`` pairs; a link not among ``links`` is an InputError."""
    errors, out = [], []
    for i, e in enumerate(_parse(Path(srdf_path)).findall("disable_collisions")):
        pair = (e.get("link1"), e.get("link2"))
        bad = [x for x in pair if x not in links]
        if bad:
            errors.append(InputError(str(srdf_path), f"disable_collisions[{i + 1}]", "link1 and link2 naming links "
                                     "of the URDF", f"{bad[0]!r}, which it lacks", e.sourceline))
        else:
            out.append(pair)
    if errors:
        raise InputError.many(errors)
    return tuple(out)


def link_names(urdf_path: Path) -> tuple[str, ...]:
    return tuple(e.get("name") for e in _parse(Path(urdf_path)).findall("link"))
