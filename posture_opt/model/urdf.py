"""URDF robots: a URDF (wrapped by a YAML file that adds the contact frames) into the project's
``Robot``, and a ``Robot`` out as URDF.

Parser: yourdfpy (``yourdfpy.URDF.load`` without meshes or scene graph). It keeps the document
as written: every link with its inertial, fixed joints as joints, each origin as a 4x4 transform,
limits as given. Pinocchio's parser (pin, urdfdom inside) was tried too and is the *test oracle*
instead (tests/test_urdf.py): it merges fixed joints and their links' inertias by itself (the
per-link masses are gone), makes a continuous joint a 2-coordinate (cos, sin) joint, reports a bad
file as "does not contain a valid URDF model" with the reason only printed by urdfdom on stderr,
and brings ~100 MB of compiled wheels. yourdfpy is lax where Pinocchio is strict (broken XML goes
to a recovering parser; a joint's parent link is not checked), so this module parses the XML
strictly with lxml first (syntax errors with their line) and checks the structure itself
(``_check_structure``): every error is an InputError naming the file, the element and its line.

URDF -> Robot (frames as URDF defines them):
    T_parentlink_joint = [R, xyz],  R = Rz(yaw) Ry(pitch) Rx(roll) of the origin's rpy
    T_parentlink_childlink = T_parentlink_joint Rot(axis, q)        (axis in the joint frame)
- revolute and continuous joints become Joints (torque limit = effort limit; position limits
  = lower/upper for revolute, none for continuous), numbered in the URDF's document order;
- fixed joints are merged: a link hung on fixed joints belongs to the moving joint (or the base)
  above them, and the fixed transforms fold into the origins of the joints below and into the
  contact frames placed on it (T_body_link = product of the fixed origins);
- prismatic, planar and floating joints in the tree are InputErrors; the base link (the URDF's
  root, or ``base:``) takes the body pose: a root above it may hang it on fixed or floating
  joints only (a "world" link), which are dropped;
- links' masses, centres of mass and inertias are kept (``Robot.links``, in their body's frame).

Robot -> URDF: the base link, one link per joint (``<joint>_link``), revolute joints (continuous
where the joint has no position limits) with origin xyz/rpy, axis and limits (effort = torque
limit; velocity: a placeholder, the model is static), and each contact frame as a fixed child
link named after the contact (joint ``<contact>_frame``), and an ``<inertial>`` on each link with
mass (the links fixed to one body merged: masses add, inertias by parallel axes). Meshes are
never read or written.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config.robot_file import load_urdf_wrapper
from ..config.yamlio import regular_file_problem
from ..errors import InputError, import_extra
from . import spatial
from .robot import Contact, Joint, Link, Robot

MAX_URDF_BYTES = 10_000_000  # real URDFs carry visual and collision blocks: 10 MB, not YAML's 1 MB
MAX_LENGTH_M = 100.0  # the YAML robots' range for lengths (config/quantities.py)
MAX_EFFORT_NM = 1e6
MOVING = ("revolute", "continuous")
VELOCITY_PLACEHOLDER = 1000.0  # rad/s, written by the exporter: URDF wants one, the static model has none


@dataclass(frozen=True)
class UrdfDoc:
    """A parsed URDF: yourdfpy's robot and the line of every link and joint element."""

    path: Path
    model: object  # yourdfpy.Robot
    lines: dict  # ("link" | "joint", name) -> 1-based line

    def error(self, kind: str, name: str, expected: str, found: str) -> InputError:
        return InputError(str(self.path), xpath(kind, name), expected, found, self.lines.get((kind, name)))


def xpath(kind: str, name) -> str:
    """The key of a URDF element in messages: an XPath, ``joint[@name="elbow"]``."""
    return f'{kind}[@name="{name}"]'


def read_urdf(path) -> UrdfDoc:
    """Read and check a URDF file; every failure an InputError with the file and element."""
    path = Path(path)
    what = regular_file_problem(path)
    if what is not None:
        raise InputError(str(path), "", "an existing URDF file" if what == "no such file" else "a URDF file", what)
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_URDF_BYTES + 1)
    except OSError as exc:
        raise InputError(str(path), "", "a readable file", exc.strerror or str(exc)) from None
    if len(data) > MAX_URDF_BYTES:
        raise InputError(str(path), "", f"a URDF of at most {MAX_URDF_BYTES:,} bytes", "a larger file")
    etree = import_extra("lxml.etree", "urdf", str(path))
    parser = etree.XMLParser(resolve_entities=False, no_network=True, remove_blank_text=True)
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as exc:
        raise InputError(str(path), "", "well-formed XML", exc.msg, exc.lineno) from None
    if root.getroottree().docinfo.internalDTD is not None:
        raise InputError(str(path), "", "a URDF without a DTD (entities are not expanded)", "a DOCTYPE", 1)
    if root.tag != "robot":
        raise InputError(str(path), "", "a <robot> element at the top", f"<{root.tag}>", root.sourceline)
    lines = _check_structure(path, root)
    yourdfpy = import_extra("yourdfpy", "urdf", str(path))
    try:
        urdf = yourdfpy.URDF.load(io.BytesIO(data), build_scene_graph=False, build_collision_scene_graph=False,
                                  load_meshes=False, load_collision_meshes=False)
    except Exception as exc:  # the checks above leave yourdfpy nothing to fail on: a message, never a traceback
        raise InputError(str(path), "", "a URDF that yourdfpy can read", f"{type(exc).__name__}: {exc}") from None
    return UrdfDoc(path, urdf.robot, lines)


def _numbers(text, n: int) -> bool:
    try:
        vals = [float(x) for x in text.split()]
    except ValueError:
        return False
    return len(vals) == n and all(math.isfinite(v) for v in vals)


def _check_structure(path: Path, root) -> dict:
    """What yourdfpy takes on trust: names, parent and child links, numbers; lines by element."""
    errors, lines = [], {}

    def err(elem, key, expected, found):
        errors.append(InputError(str(path), key, expected, found, elem.sourceline))

    for kind in ("link", "joint"):
        for i, e in enumerate(root.findall(kind)):
            name = e.get("name")
            if not name:
                err(e, f"{kind}[{i + 1}]", f"a <{kind}> with a name", "no name attribute")
            elif (kind, name) in lines:
                err(e, xpath(kind, name), f"a {kind} name used once", f"'{name}' again")
            else:
                lines[(kind, name)] = e.sourceline
    links = {n for k, n in lines if k == "link"}
    for e in root.findall("joint"):
        key = xpath("joint", e.get("name"))
        if e.get("type") is None:
            err(e, key, "a type attribute", "none")
        for side in ("parent", "child"):
            s = e.find(side)
            if s is None or not s.get("link"):
                err(e, key, f"a <{side} link=...> element", "none")
            elif s.get("link") not in links:
                err(s, f"{key}/{side}/@link", "the name of a <link> of the file",
                    f"'{s.get('link')}', which does not exist")
        for tag, attrs in (("origin", ("xyz", "rpy")), ("axis", ("xyz",))):
            s = e.find(tag)
            for a in attrs:
                if s is not None and s.get(a) is not None and not _numbers(s.get(a), 3):
                    err(s, f"{key}/{tag}/@{a}", "three finite numbers", repr(s.get(a)))
        lim = e.find("limit")
        for a in ("lower", "upper", "effort", "velocity"):
            if lim is not None and lim.get(a) is not None and not _numbers(lim.get(a), 1):
                err(lim, f"{key}/limit/@{a}", "a finite number", repr(lim.get(a)))
    for e in root.findall("link"):
        inertial = e.find("inertial")
        if inertial is None:
            continue
        key = xpath("link", e.get("name")) + "/inertial"
        m, o, inertia = inertial.find("mass"), inertial.find("origin"), inertial.find("inertia")
        if m is not None and not (_numbers(m.get("value", "0"), 1) and float(m.get("value", "0")) >= 0):
            err(m, f"{key}/mass/@value", "a mass >= 0 [kg]", repr(m.get("value")))
        for a in ("xyz", "rpy"):
            if o is not None and o.get(a) is not None and not _numbers(o.get(a), 3):
                err(o, f"{key}/origin/@{a}", "three finite numbers", repr(o.get(a)))
        for a in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            if inertia is not None and not _numbers(inertia.get(a, "0"), 1):
                err(inertia, f"{key}/inertia/@{a}", "a finite number", repr(inertia.get(a)))
    if errors:
        raise InputError.many(errors)
    return lines


def _origin(T) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) of a 4x4 origin (identity when absent); R exactly I for rpy 0."""
    if T is None:
        return np.eye(3), np.zeros(3)
    T = np.asarray(T, float)
    R = T[:3, :3]
    return (np.eye(3) if np.array_equal(R, np.eye(3)) else R.copy()), T[:3, 3].copy()


def _compose(Ra, pa, Rb, pb):
    """(Ra, pa) (Rb, pb); exact when the first is the identity (no 1.0 * x + 0.0 * y rounding)."""
    if np.array_equal(Ra, np.eye(3)):
        return (Rb.copy(), pa + pb) if np.any(pa) else (Rb.copy(), pb.copy())
    return Ra @ Rb, pa + Ra @ pb


def robot_from_urdf(urdf: UrdfDoc, contacts, base: str | None = None, name: str | None = None,
                    wrapper=None) -> Robot:
    """The Robot of a read URDF and the contact specs (config.robot_file.ContactSpec) on its links.

    wrapper: the wrapper's (path, Document), for the contacts' messages (file, key, line).
    """
    m = urdf.model
    joints_by_child = {j.child: j for j in m.joints}
    children: dict[str, list] = {}
    for j in m.joints:
        if j.child in joints_by_child and joints_by_child[j.child] is not j:
            raise urdf.error("joint", j.name, "a tree (one parent joint per link)",
                             f"link '{j.child}' also the child of joint '{joints_by_child[j.child].name}'")
        children.setdefault(j.parent, []).append(j)
    roots = [lk.name for lk in m.links if lk.name not in joints_by_child]
    if len(roots) != 1:
        raise InputError(str(urdf.path), "robot", "a tree with one root link",
                         f"root links {roots}" if roots else "no root link (a cycle)")
    base = base or roots[0]
    if ("link", base) not in urdf.lines:
        where = (wrapper[1].error(("base",), "a link of the URDF", f"'{base}', which does not exist")
                 if wrapper else InputError(str(urdf.path), "base", "a link", f"'{base}'"))
        raise where
    node = base  # the links above the base: a world link hanging it on fixed or floating joints only
    while node in joints_by_child:
        j = joints_by_child[node]
        if j.type not in ("fixed", "floating") or len(children.get(j.parent, [])) > 1:
            raise urdf.error("joint", j.name, f"only fixed or floating joints above the base link '{base}', each "
                             "with one child (the body pose places the base)", f"a {j.type} joint" if j.type not in
                             ("fixed", "floating") else f"link '{j.parent}' with other children")
        node = j.parent

    # walk the base's subtree: each link's body (moving joint or base) and its transform in that body
    place = {base: (base, np.eye(3), np.zeros(3))}
    moving, order = {}, {j.name: k for k, j in enumerate(m.joints)}
    stack = [base]
    while stack:
        link = stack.pop()
        body, R_b, p_b = place[link]
        for j in children.get(link, []):
            R_o, p_o = _origin(j.origin)
            R_j, p_j = _compose(R_b, p_b, R_o, p_o)
            if j.type == "fixed":
                place[j.child] = (body, R_j, p_j)
            elif j.type in MOVING:
                moving[j.name] = _joint(urdf, j, body, R_j, p_j)
                place[j.child] = (j.name, np.eye(3), np.zeros(3))
            else:
                raise urdf.error("joint", j.name, "a revolute, continuous or fixed joint (the model has revolute "
                                 "joints only)", f"a {j.type} joint")
            stack.append(j.child)
    above = set()
    node = base
    while node in joints_by_child:
        node = joints_by_child[node].parent
        above.add(node)
    stray = [lk.name for lk in m.links if lk.name not in place and lk.name not in above]
    if stray:  # only a cycle leaves links out of the one root's tree
        raise urdf.error("link", stray[0], "a link of the tree under the root link", "a link on a cycle of joints")
    names = sorted(moving, key=order.get)
    if base in moving:
        raise urdf.error("joint", base, f"a joint name other than the base link's '{base}'", "the same name")
    joints = tuple(Joint(k, k + 1, *moving[n][:-1], R_parent_joint=moving[n][-1]) for k, n in enumerate(names))
    index = {j.name: j.index for j in joints}
    parent_of = {j.name: j.parent for j in joints}
    return Robot(name or m.name, wrapper[0] if wrapper else urdf.path, base, joints,
                 _contacts(urdf, contacts, place, index, parent_of, base, wrapper), _links(m, place), urdf.path)


def _joint(urdf: UrdfDoc, j, parent: str, R, p) -> tuple:
    """Joint's fields after index and number: (name, parent, offset, axis, torque max, limits, R)."""
    axis = np.asarray(j.axis, float)
    norm = float(np.linalg.norm(axis))
    if not norm > 1e-9:
        raise urdf.error("joint", j.name, "a non-zero axis", str(list(axis)))
    if np.any(np.abs(p) > MAX_LENGTH_M):
        raise urdf.error("joint", j.name, f"an origin within {MAX_LENGTH_M:g} m of its parent", str(list(p)))
    lim = j.limit
    effort = None if lim is None else lim.effort
    if effort is None or not 0 < effort <= MAX_EFFORT_NM:
        raise urdf.error("joint", j.name, f"<limit effort=...> in (0, {MAX_EFFORT_NM:g}] Nm (the torque limit)",
                         "no limit element" if lim is None else f"effort {effort}")
    limits = None
    if j.type == "revolute":
        if lim.lower is None or lim.upper is None or not lim.lower <= lim.upper:
            raise urdf.error("joint", j.name, "a revolute joint's <limit lower=... upper=...> with lower <= upper",
                             f"lower {lim.lower}, upper {lim.upper}")
        limits = (float(lim.lower), float(lim.upper))
    axis = axis if abs(norm - 1.0) < 1e-15 else axis / norm
    return j.name, parent, p, axis, float(effort), limits, R


def _contacts(urdf, specs, place, index, parent_of, base, wrapper) -> tuple:
    out, errors = [], []
    for i, cs in enumerate(specs):
        if cs.parent not in place:
            found = (f"'{cs.parent}', which is not a link of {urdf.path.name}" if ("link", cs.parent) not in urdf.lines
                     else f"'{cs.parent}', which is not under the base link '{base}'")
            key = ("contacts", i, "parent")
            errors.append(wrapper[1].error(key, "a link of the URDF", found) if wrapper
                          else InputError(str(urdf.path), f"contacts[{i}].parent", "a link of the URDF", found))
            continue
        if cs.name in index or cs.name == base:
            errors.append(wrapper[1].error(("contacts", i, "name"), "a name no joint or the base has",
                                           f"'{cs.name}'") if wrapper else
                          InputError(str(urdf.path), f"contacts[{i}].name", "a name of its own", f"'{cs.name}'"))
            continue
        body, R_bl, p_bl = place[cs.parent]
        rpy = np.radians(np.array(cs.euler_xyz_deg, float))
        R_lc = np.array(spatial.euler_xyz(*rpy)).astype(float)
        R, p = _compose(R_bl, p_bl, R_lc, np.array(cs.offset_m, float))
        if not np.array_equal(R_bl, np.eye(3)):
            rpy = spatial.euler_xyz_from_matrix_np(R)
        chain, node = [], body
        while node != base:
            chain.append(index[node])
            node = parent_of[node]
        sr = cs.support_rectangle
        out.append(Contact(cs.name, cs.limb, cs.kind, body, p, R, rpy, tuple(reversed(chain)),
                           sr.length_m if sr else None, sr.width_m if sr else None, cs.closure))
    if errors:
        raise InputError.many(errors)
    return tuple(out)


def _links(m, place) -> tuple:
    """Each link of the base's subtree with an inertial: its mass, centre of mass and inertia in its body frame."""
    out = []
    for lk in m.links:
        if lk.name not in place or lk.inertial is None:
            continue
        body, R_bl, p_bl = place[lk.name]
        R_o, p_o = _origin(lk.inertial.origin)
        R, com = _compose(R_bl, p_bl, R_o, p_o)
        inertia = np.zeros((3, 3)) if lk.inertial.inertia is None else np.asarray(lk.inertial.inertia, float)
        mass = 0.0 if lk.inertial.mass is None else float(lk.inertial.mass)
        out.append(Link(lk.name, body, mass, com, R @ inertia @ R.T))
    return tuple(out)


def planar_ik_misfit(robot: Robot, urdf: UrdfDoc) -> InputError | None:
    """Why the planar IK (model/ik.py) cannot take this URDF robot as it stands, or None.

    ik.py reads each limb's joints by their translation offsets and axes: a joint origin rotated
    in its parent (rpy not 0) on a limb is outside what it can solve, and it would say nothing.
    """
    on_limbs = {i for c in robot.contacts for i in c.chain}
    for j in robot.joints:
        if j.index in on_limbs and j.rotates_origin:
            rpy = np.round(np.degrees(spatial.rpy_urdf_from_matrix_np(j.R_parent_joint)), 6) + 0.0  # no -0
            return urdf.error("joint", j.name, "joint origins without rotation on the limbs (the planar IK of eq. 2 "
                              "solves pitch joints, axis +-y, placed by translations; fixed joints above it count "
                              "too); problems on other robots take the numerical IK (ik: numerical)",
                              f"a rotated origin, rpy {rpy.tolist()} deg in its parent joint's frame")
    return None


EXTRAS = {"example-robot-data": "robots"}  # the project's extra that installs a distribution of robot files


def package_file(doc, ref) -> Path:
    """The file ``ref.path`` of the installed distribution ``ref.package`` (UrdfPackageRef): the one
    file of the distribution's record whose path ends with it (example-robot-data installs its
    robots under cmeel.prefix/share/example-robot-data/). A distribution that is not installed,
    or no such file in it, is an InputError naming the wrapper's key."""
    import importlib.metadata as metadata

    try:
        dist = metadata.distribution(ref.package)
    except metadata.PackageNotFoundError:
        extra = EXTRAS.get(ref.package)
        how = f'pip install "posture-opt[{extra}]"' if extra else f"pip install {ref.package}"
        raise doc.error(("urdf", "package"), f"an installed Python distribution ({how})",
                        f"'{ref.package}', which is not installed") from None
    want = "/" + ref.path.strip("/")
    hits = [f for f in (dist.files or ()) if ("/" + f.as_posix()).endswith(want)]
    if len(hits) != 1:
        raise doc.error(("urdf", "path"), f"the path of one file of {ref.package} {dist.version}",
                        f"'{ref.path}': {len(hits)} files of the distribution end with it")
    return Path(dist.locate_file(hits[0])).resolve()


def load_urdf_robot(path, planar_ik: bool = False) -> Robot:
    """The Robot of a URDF wrapper YAML (config.robot_file.UrdfRobotFile) and the URDF it names
    (a path relative to the wrapper, or a file of an installed distribution)."""
    spec, doc = load_urdf_wrapper(path)
    if isinstance(spec.urdf, str):
        urdf_path = (Path(path).parent / spec.urdf).resolve()
        if not urdf_path.exists():
            raise doc.error(("urdf",), "a path to an existing URDF file (relative to this file)",
                            f"'{spec.urdf}' -> {urdf_path}, which does not exist")
    else:
        urdf_path = package_file(doc, spec.urdf)
    urdf = read_urdf(urdf_path)
    robot = robot_from_urdf(urdf, spec.contacts, spec.base, spec.name, (Path(path), doc))
    if planar_ik:
        misfit = planar_ik_misfit(robot, urdf)
        if misfit is not None:
            raise misfit
    return robot


# ---- Robot -> URDF ------------------------------------------------------------------------------------
def _num(x: float) -> str:
    """Shortest text that reads back as the same float (repr; whole numbers without ".0", 0 for +-0)."""
    x = float(x)
    if x == 0:
        return "0"
    return str(int(x)) if x.is_integer() and abs(x) < 1e15 else repr(x)


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def link_name(joint: Joint) -> str:
    return f"{joint.name}_link"


def body_inertials(robot: Robot) -> dict:
    """{body (base or joint name): (mass [kg], com (3,), inertia about the com (3, 3))}: the links
    fixed to each body merged (masses add, the com is their mean, inertias by parallel axes)."""
    out = {}
    for body in {lk.body for lk in robot.links}:
        mine = [lk for lk in robot.links if lk.body == body]
        m = sum(lk.mass_kg for lk in mine)
        if not m > 0:
            continue
        com = sum(lk.mass_kg * lk.com_m for lk in mine) / m
        inertia = sum(lk.inertia_kgm2 + lk.mass_kg * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
                      for lk in mine for r in [lk.com_m - com])
        out[body] = (float(m), com, inertia)
    return out


def _inertial(link, inertial) -> None:
    """A link's <inertial> (origin at the com, axes of the link), when it has mass."""
    if inertial is None:
        return
    from xml.etree import ElementTree as ET

    m, com, inertia = inertial
    e = ET.SubElement(link, "inertial")
    ET.SubElement(e, "origin", xyz=_vec(com), rpy="0 0 0")
    ET.SubElement(e, "mass", value=_num(m))
    names = {"ixx": (0, 0), "ixy": (0, 1), "ixz": (0, 2), "iyy": (1, 1), "iyz": (1, 2), "izz": (2, 2)}
    ET.SubElement(e, "inertia", {k: _num(inertia[i, j]) for k, (i, j) in names.items()})


def robot_to_urdf(robot: Robot, source: str = "") -> str:
    """The robot as URDF text (see the module docstring for the naming)."""
    from xml.etree import ElementTree as ET

    root = ET.Element("robot", name=robot.name)
    root.append(ET.Comment(
        f" exported by posture-opt export-urdf{' from ' + source if source else ''}. Link <joint>_link is moved by "
        "joint <joint>; each contact frame is a fixed child link named after the contact. effort = the torque limit "
        f"[Nm]; velocity {VELOCITY_PLACEHOLDER:g} is a placeholder (the model is static, it has no velocity limits). "
        "Contact limbs, kinds and support rectangles are not URDF: see the wrapper YAML. "))
    body_link = {robot.base: robot.base, **{j.name: link_name(j) for j in robot.joints}}
    for c in robot.contacts:
        if c.name in body_link.values():
            raise InputError(str(robot.path), f"contacts.{c.name}", "a contact name that no exported link has",
                             f"the link '{c.name}' of the base or a joint")
    mass = body_inertials(robot)
    _inertial(ET.SubElement(root, "link", name=robot.base), mass.get(robot.base))
    for j in robot.joints:
        _inertial(ET.SubElement(root, "link", name=link_name(j)), mass.get(j.name))
        e = ET.SubElement(root, "joint", name=j.name, type="continuous" if j.limits_rad is None else "revolute")
        ET.SubElement(e, "parent", link=body_link[j.parent])
        ET.SubElement(e, "child", link=link_name(j))
        ET.SubElement(e, "origin", xyz=_vec(j.offset_m), rpy=_vec(spatial.rpy_urdf_from_matrix_np(j.R_parent_joint)
                                                                    if j.rotates_origin else (0, 0, 0)))
        ET.SubElement(e, "axis", xyz=_vec(j.axis))
        limit = {"effort": _num(j.torque_max_Nm), "velocity": _num(VELOCITY_PLACEHOLDER)}
        if j.limits_rad is not None:
            limit = {"lower": _num(j.limits_rad[0]), "upper": _num(j.limits_rad[1]), **limit}
        ET.SubElement(e, "limit", limit)
    for c in robot.contacts:
        ET.SubElement(root, "link", name=c.name)
        e = ET.SubElement(root, "joint", name=f"{c.name}_frame", type="fixed")
        ET.SubElement(e, "parent", link=body_link[c.parent])
        ET.SubElement(e, "child", link=c.name)
        rotated = not np.array_equal(c.R_link_contact, np.eye(3))
        ET.SubElement(e, "origin", xyz=_vec(c.offset_m),
                      rpy=_vec(spatial.rpy_urdf_from_matrix_np(c.R_link_contact) if rotated else (0, 0, 0)))
    ET.indent(root, "  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def wrapper_yaml(robot: Robot, urdf_ref: str, source: str = "") -> str:
    """The wrapper YAML for robot_to_urdf's file: the contacts on their exported links."""
    lines = [f"# The robot {robot.name} from a URDF{' exported from ' + source if source else ''} by posture-opt "
             "export-urdf:", "# the tree, limits and masses from the URDF; the contact frames, which URDF lacks, here "
             "(each on", "# the fixed link named after it, so no offset: the URDF's fixed joint places it).",
             f"name: {robot.name}", f"urdf: {urdf_ref}", f"base: {robot.base}", "contacts:"]
    for c in robot.contacts:
        item = f"  - {{name: {c.name}, limb: {c.limb}, kind: {c.kind}, parent: {c.name}"
        if c.closure != "surface":
            item += f", closure: {c.closure}"
        if c.support_length_m is not None:
            item += f", support_rectangle: {{length_m: {_num(c.support_length_m)}, width_m: {_num(c.support_width_m)}}}"
        lines.append(item + "}")
    return "\n".join(lines) + "\n"
