"""Contact models and the kinematic data of one posture, for the whole-body statics.

Conventions (every quantity in the world frame {I} unless its name says otherwise):

- A contact wrench ``w_c = (f_c, m_c)`` [N, Nm] is what the environment (ground, object) applies
  TO the robot, at the contact point ``p_c`` (the origin of the contact frame), exactly as the
  problem file's fixed ``force_N`` / ``moment_Nm``. ``W`` is (6, n_contacts), robot-contact order.
- Contact frame rotation ``R_world_c``: its +z axis is the contact normal ``n_c``, the direction in
  which the environment may push on the robot. A surface contact (``closure: surface``) takes it
  from ``problem.f('fk')`` at the posture (the closure makes it the target's). A point contact
  (``closure: point``) closes its position only: its link frame may turn anywhere, so its cone
  is about the environment's normal, the target frame's (the problem file's ``euler_xyz_deg``,
  ``problem.contacts[k].R_world``): the same frame a surface contact has once closed.
  Soles: flat frames, n = +z (the ground pushes up). Palms: the frame is pitched -90 deg, its z
  axis points back along the hand, n = -x (the object pushes the palm backwards).
  Local components ``f_c^local = R_world_c^T f_c`` (and the same for m) are in that frame.
- The push ``P`` [N] is the force the robot exerts on the object along the declared unit
  direction ``d`` (default +x, forward); by reaction the object applies ``-P d`` (plus any
  friction across ``d``) to the palms: ``P = -d . sum_{pushing contacts} f_c``. The pushing
  contacts are those of kind ``palm``.
- The weight ``mg`` [N] acts at the COG, along -z: without gravity (the paper's massless limbs)
  the body-frame origin ``pose[:3]`` with the problem's ``statics.weight_N``; under the
  problem's ``gravity`` the whole-body centre of mass ``problem.f('com')(pose, q)`` with the
  robot's weight M |g| (model/gravity.py), and the links' weights load the joints too:
  ``tau_gravity_Nm`` = problem.f('gravity_torques') joins every torque row below.
- Surface contacts (those with a support rectangle: the soles) carry a moment; the rectangle is
  centred on the contact point, its length along the frame's x, its width along y. Contacts
  without one (the paper's palms, and every ``closure: point`` contact, which may not have one)
  take a force only: m_c = 0, three unknowns, no CoP and no torsion.

Whole-body static equilibrium (the 6 floating-base rows; limbs are massless, MODEL.md)::

    sum_c f_c + (0, 0, -mg) = 0
    sum_c (m_c + (p_c - p_cog) x f_c) = 0          (moments about the COG)

and the joint rows give the torques ``tau = sum_c J_c^T w_c (+ tau_gravity) = JT @ vec(W)
(+ tau_gravity)``, JT = [J_1^T ... J_n^T] (n_joints x 6 n_contacts), J_c from
``problem.f('jacobians')``: the same mapping as ``problem.f('torque_map')`` and the fixed-force
``problem.f('torques')``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import InputError

CONES = ("pyramid", "soc")
TORSION_RADIUS_FACTOR = 2.0 / 3.0  # pure-torsion capacity of a uniformly pressed disc: (2/3) mu a f_n


@dataclass(frozen=True)
class ContactModel:
    """One contact's friction and support: mu >= 0; half sizes [m] of its rectangle, or None."""

    name: str
    kind: str
    mu: float
    half_length_m: float | None  # along the contact frame's x
    half_width_m: float | None  # along y
    pushes: bool  # the object acts here (the push is measured over these contacts)
    chain: tuple[int, ...]  # joint indices from the base to this contact: the columns J_c may fill
    closure: str = "surface"  # the robot file's: "point" closes the position only (normal: the target's)

    @property
    def surface(self) -> bool:
        return self.half_length_m is not None

    @property
    def torsion_radius_m(self) -> float:
        """|m_z| <= mu * r * f_n, r = (2/3) min(half sizes): the disc inscribed in the rectangle."""
        return TORSION_RADIUS_FACTOR * min(self.half_length_m, self.half_width_m)


@dataclass(frozen=True)
class StaticsSpec:
    """The contact set of one statics program: fixed per robot/contact set, shared by postures."""

    contacts: tuple[ContactModel, ...]
    push_direction: np.ndarray  # (3,) unit, world: the direction the robot pushes the object
    cone: str  # "pyramid" (inscribed 4-face, |f_t,i| <= mu/sqrt2 f_n) | "soc" (||f_t|| <= mu f_n)
    torsion: bool  # bound the surface contacts' torsion |m_z|
    gravity: bool = False  # the links' weights load the joints: PostureData.tau_gravity_Nm in the torque rows

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.contacts)


def statics_spec(problem, cone: str = "pyramid", push_direction=(1.0, 0.0, 0.0), mu: dict | None = None,
                 support: dict | None = None, torsion: bool = True) -> StaticsSpec:
    """The contact models of ``problem``. Friction: ``mu`` {contact name or kind: value} if given,
    else the problem file's ``friction_coefficient`` (no physics default lives in code: a
    contact with neither is an InputError naming the problem file's key). Support rectangles:
    ``support`` {name or kind: (length_m, width_m)} if given, else the robot file's; none: a
    point contact. Bad values raise InputError: negative mu, non-positive size, zero-length
    direction, unknown cone."""
    if cone not in CONES:
        raise InputError("command line", "cone", f"one of {list(CONES)}", repr(cone))
    d = unit_direction(push_direction)
    mu, support = dict(mu or {}), dict(support or {})
    known = {c.name for c in problem.robot.contacts} | {c.kind for c in problem.robot.contacts}
    for key in list(mu) + list(support):
        if key not in known:
            raise InputError("command line", str(key), f"a contact name or kind of the robot: {sorted(known)}",
                             repr(key))
    models = []
    for rc, target in zip(problem.robot.contacts, problem.contacts):
        m = mu.get(rc.name, mu.get(rc.kind))
        if m is None:
            m = target.friction_coefficient
        if m is None:
            raise InputError(str(problem.path), f"contacts.{rc.name}.friction_coefficient",
                             "a friction coefficient for the statics (or --mu-sole/--mu-palm)", "none given")
        if m is None or not math.isfinite(float(m)) or float(m) < 0:
            raise InputError("command line", f"friction coefficient of {rc.name}", "a number >= 0", repr(m))
        size = support.get(rc.name, support.get(rc.kind))
        if size is None and rc.support_length_m is not None:
            size = (rc.support_length_m, rc.support_width_m)
        if size is not None and rc.closure == "point":
            raise InputError("command line", f"support rectangle of {rc.name}",
                             "none (a point contact takes a force only: no moment, no centre of pressure)",
                             str(tuple(size)))
        if size is not None:
            size = tuple(float(s) for s in size)
            if len(size) != 2 or not all(math.isfinite(s) and s > 0 for s in size):
                raise InputError("command line", f"support rectangle of {rc.name}",
                                 "a positive length and width in m", str(size))
        models.append(ContactModel(rc.name, rc.kind, float(m), size[0] / 2 if size else None,
                                   size[1] / 2 if size else None, rc.kind == "palm", tuple(rc.chain),
                                   rc.closure))
    if not any(c.pushes for c in models):
        raise InputError(str(problem.path), "contacts", "at least one palm contact (where the object acts)",
                         "none")
    return StaticsSpec(tuple(models), d, cone, bool(torsion), getattr(problem, "gravity_mps2", None) is not None)


def unit_direction(push_direction, where: str = "command line") -> np.ndarray:
    """d / |d| (3,) of a push direction; a zero-length or non-finite one is an InputError."""
    d = np.asarray(push_direction, float).ravel()
    if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) < 1e-12:
        raise InputError(where, "push direction", "a finite 3-vector of non-zero length", str(d.tolist()))
    return d / np.linalg.norm(d)


def resolve_weight(problem, weight_N=None) -> float:
    """The body weight mg [N]: the given value, else the problem's own (``weight_N`` attribute,
    when the problem schema declares one); missing or non-positive is an InputError."""
    w = weight_N if weight_N is not None else getattr(problem, "weight_N", None)
    if w is None:
        raise InputError(str(problem.path), "weight_N", "a body weight in N (--weight)", "nothing")
    if not math.isfinite(float(w)) or float(w) <= 0:
        raise InputError("command line", "weight", "a positive weight in N", repr(w))
    return float(w)


@dataclass(frozen=True)
class PostureData:
    """Kinematics of one posture (numbers): the inputs of the statics programs.

    pose (6,) m/rad; q (n_joints,) rad; p_cog_m (3,); R_world_c (n_c, 3, 3) the contact frames'
    rotations (a point contact's: its target's, :func:`point_normal_frames`); p_world_c (n_c, 3) m;
    J_c (n_c, 6, n_joints) rows [linear; angular] at the contact point, world;
    tau_max_Nm (n_joints,); ik_ok: the IK reached every contact target (False: q is the IK's
    best effort and the contact frames are not where the problem puts them); tau_gravity_Nm
    (n_joints,) the links' weights' torques under gravity (p_cog_m is then the whole-body COM),
    None without.
    """

    pose: np.ndarray
    q: np.ndarray
    p_cog_m: np.ndarray
    R_world_c: np.ndarray
    p_world_c: np.ndarray
    J_c: np.ndarray
    tau_max_Nm: np.ndarray
    ik_ok: bool
    tau_gravity_Nm: np.ndarray | None = None

    @property
    def JT(self) -> np.ndarray:
        """(n_joints, 6 n_c) = [J_1^T ... J_n^T]: tau = JT @ W.T.ravel() (W columns stacked)."""
        return np.hstack([J.T for J in self.J_c])

    @property
    def grasp(self) -> np.ndarray:
        """(6, 6 n_c): G @ W.T.ravel() = [sum f; sum (m + (p_c - p_cog) x f)] (about the COG)."""
        blocks = []
        for p in self.p_world_c:
            G = np.eye(6)
            G[3:, :3] = skew(p - self.p_cog_m)
            blocks.append(G)
        return np.hstack(blocks)


def posture_data(problem, pose, q, ik_ok: bool = True) -> PostureData:
    """Evaluate ``fk`` and ``jacobians`` of the problem at (pose, q)."""
    pose = np.asarray(pose, float).ravel()
    q = np.asarray(q, float).ravel()
    T = problem.f("fk")(pose, q)
    J = problem.f("jacobians")(pose, q)
    T = [np.array(t) for t in (T if isinstance(T, (tuple, list)) else [T])]
    J = [np.array(j) for j in (J if isinstance(J, (tuple, list)) else [J])]
    R = np.array([t[:3, :3] for t in T])
    for k, R_target in point_normal_frames(problem):
        R[k] = R_target
    p_cog, tau_g = pose[:3].copy(), None
    if "com" in problem.functions:  # under gravity: the whole-body COM and the weights' torques
        p_cog = np.array(problem.f("com")(pose, q)).ravel()
        tau_g = np.array(problem.f("gravity_torques")(pose, q)).ravel()
    return PostureData(pose, q, p_cog, R, np.array([t[:3, 3] for t in T]),
                       np.array(J), problem.torque_max_Nm.astype(float), bool(ik_ok), tau_g)


class PostureBatch:
    """``fk`` and ``jacobians`` of many postures in ONE mapped CasADi call.

    One Function stacks, per posture, vec(T_world_c) for every contact then vec(J_c) (CasADi's
    vec is column-major), mapped over N postures (maps cached by N); __call__(poses (N, 6),
    qs (N, n)) -> N PostureData, the same numbers as :func:`posture_data` at each (pose, q)."""

    MAX_MAPS = 128  # distinct batch sizes kept (a GA's reachable count varies per generation)

    def __init__(self, problem):
        self.n_c, self.n = len(problem.robot.contacts), problem.robot.n_joints
        self.tau_max = problem.torque_max_Nm.astype(float)
        self.point_normals = point_normal_frames(problem)
        pose, q = ca.SX.sym("pose", 6), ca.SX.sym("q", self.n)
        T, J = problem.f("fk")(pose, q), problem.f("jacobians")(pose, q)
        T, J = (list(v) if isinstance(v, (tuple, list)) else [v] for v in (T, J))
        self.gravity = "com" in problem.functions  # then also the COM (3) and the weights' torques (n)
        extra = [problem.f("com")(pose, q), problem.f("gravity_torques")(pose, q)] if self.gravity else []
        self._fn = ca.Function("posture_stack", [pose, q], [ca.vertcat(*[ca.vec(t) for t in T + J], *extra)])
        self._maps: dict = {}

    def __call__(self, poses, qs, ik_ok: bool = True) -> list[PostureData]:
        poses, qs = np.atleast_2d(np.asarray(poses, float)), np.atleast_2d(np.asarray(qs, float))
        N = poses.shape[0]
        if N == 0:
            return []
        if N not in self._maps:
            if len(self._maps) >= self.MAX_MAPS:
                self._maps.clear()
            self._maps[N] = self._fn.map(N)
        out = np.array(self._maps[N](poses.T, qs.T)).T  # (N, 16 n_c + 6 n n_c)
        k, kj = 16 * self.n_c, 16 * self.n_c + 6 * self.n * self.n_c
        T = out[:, :k].reshape(N, self.n_c, 4, 4).transpose(0, 1, 3, 2)  # undo the column-major vec
        for c, R_target in self.point_normals:
            T[:, c, :3, :3] = R_target
        J = out[:, k:kj].reshape(N, self.n_c, self.n, 6).transpose(0, 1, 3, 2)
        cog = out[:, kj:kj + 3] if self.gravity else poses[:, :3]
        tau_g = out[:, kj + 3:] if self.gravity else [None] * N
        return [PostureData(poses[i].copy(), qs[i].copy(), cog[i].copy(), T[i, :, :3, :3].copy(),
                            T[i, :, :3, 3].copy(), J[i].copy(), self.tau_max, bool(ik_ok),
                            None if tau_g[i] is None else tau_g[i].copy()) for i in range(N)]


def point_normal_frames(problem) -> list[tuple[int, np.ndarray]]:
    """(contact index, R_world_target (3, 3)) of every point contact (``closure: point``): the frame
    whose +z is its normal in the statics. Its position closes, its orientation need not, so the
    frame is the environment's (the problem file's euler_xyz_deg), not the link's."""
    return [(k, np.array(t.R_world, float)) for k, (rc, t) in enumerate(zip(problem.robot.contacts, problem.contacts))
            if rc.closure == "point"]


def posture_at_design(problem, design) -> PostureData:
    """The posture of a design vector, joints from the problem's IK."""
    ev = problem.evaluate(design)
    return posture_data(problem, ev["pose"], ev["q"], ik_ok=bool(problem.violations(ev).kinematic_ok[0]))


def skew(v) -> np.ndarray:
    """[v]x with skew(a) @ b = a x b."""
    x, y, z = np.asarray(v, float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def torques_of(data: PostureData, W) -> np.ndarray:
    """Joint torques [Nm] (n_joints,) of world wrenches W (6, n_c): tau = sum_c J_c^T w_c
    (+ the weights' torques under gravity)."""
    tau = data.JT @ np.asarray(W, float).T.ravel()
    return tau if data.tau_gravity_Nm is None else tau + data.tau_gravity_Nm


def world_wrenches(spec: StaticsSpec, slices, datas, X) -> np.ndarray:
    """(M, 6, n_c) world wrenches of local ones X (M, n_x) at PostureData ``datas``:
    w_c = blockdiag(R_c, R_c) x_c (a point contact's 3 rows: its force only); ``slices``:
    rows.local_slices(spec)."""
    R = np.stack([d.R_world_c for d in datas])
    W = np.zeros((len(datas), 6, len(spec.contacts)))
    for k, sl in enumerate(slices):
        W[:, :3, k] = np.einsum("mij,mj->mi", R[:, k], X[:, sl.start:sl.start + 3])
        if sl.stop - sl.start == 6:
            W[:, 3:, k] = np.einsum("mij,mj->mi", R[:, k], X[:, sl.start + 3:sl.stop])
    return W


def batch_torques(datas, W) -> np.ndarray:
    """(M, n_joints) :func:`torques_of` of world wrenches W (M, 6, n_c) at PostureData ``datas``,
    all at once: tau = sum_c J_c^T w_c (+ the weights' torques under gravity)."""
    tau = np.einsum("mkij,mik->mj", np.stack([d.J_c for d in datas]), W)
    if datas and datas[0].tau_gravity_Nm is not None:
        tau = tau + np.stack([d.tau_gravity_Nm for d in datas])
    return tau


def net_wrench(data: PostureData, W, weight_N: float) -> tuple[np.ndarray, np.ndarray]:
    """Residual of the whole-body equilibrium: (net force [N], net moment about the COG [Nm]),
    contact wrenches W (6, n_c) plus the weight; both zero when the robot is balanced. A net
    moment with negative y component tips the robot backward (top towards -x)."""
    r = data.grasp @ np.asarray(W, float).T.ravel()
    return r[:3] + np.array([0.0, 0.0, -weight_N]), r[3:]


def push_of(spec: StaticsSpec, W) -> float:
    """P = -d . sum over pushing contacts of f_c [N]: the robot's push on the object along d."""
    W = np.asarray(W, float)
    f = sum(W[:3, k] for k, c in enumerate(spec.contacts) if c.pushes)
    return float(-spec.push_direction @ f)
