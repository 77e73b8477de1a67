"""Contact frames at a posture, and the posture nearest a given one that lays contacts flat on planes.

Frames: ``T_world_c`` of every contact at a body pose (6,) [m, rad] and joint angles q (n,)
[rad] (model/kinematics.py forward_kinematics), written as a problem file's targets: ``position_m``
and ``euler_xyz_deg`` (X-Y-Z Euler angles, config/rotation.py).

A contact frame's +z is the direction the environment pushes on the robot there (a sole's is up,
a palm's into the palm): the normal of the surface it rests on, pointing out of that surface.
Laying contact c flat on the plane {p : p_a = v} (a = x, y or z) means

    p_c,a = v                      (or p_c = p*, a point on the plane, given)
    z_c = s e_a,  s = sign(P_a - v)    (the normal points from the plane to the body origin P)

and the *fit* is the posture nearest q0 that does it for every fitted contact at once (shared
joints agree), within the joint limits:

    minimize_x   || x - x0 ||^2          x: the angles of the joints in the fitted chains [rad],
    subject to   the rows above for each fitted contact         the held joints at q0
                 lower <= x <= upper

the orientation rows as z_c,b = 0 for the two axes b != a, with s z_c,a >= 1/2 (the right side;
the two equalities fix z_c up to that sign). IPOPT through CasADi (nlpsol), from x0 clipped to
the limits: a local answer, the one reached from q0.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import spatial
from .kinematics import forward_kinematics
from .robot import Robot

AXES = "xyz"
FIT_TOLERANCE = 1e-9  # [m, -] largest row violation of an accepted fit
GIMBAL = 1e-6  # |cos ry| below it: ry = +-90 deg, the turn put in rz (rx = 0)


@dataclass(frozen=True)
class Plane:
    """The plane {p : p[axis] = value_m} (axis 0, 1, 2 for x, y, z), and the contacts laid on it."""

    axis: int
    value_m: float
    contacts: tuple[str, ...]


@dataclass(frozen=True)
class Fit:
    """The fitted posture: q (n,) [rad], IPOPT's status, the largest row violation, and the
    distance ||x - x0|| [rad] of the fitted joints from the start posture."""

    q: np.ndarray
    status: str
    violation: float
    distance_rad: float
    joints: tuple[int, ...]  # the joints the fit moved

    @property
    def ok(self) -> bool:
        return self.violation <= FIT_TOLERANCE


def contact_frames(robot: Robot, pose, q) -> dict[str, np.ndarray]:
    """{contact: T_world_c (4, 4)} at a body pose (6,) [m, rad] and joint angles q (n,) [rad]."""
    frames = forward_kinematics(robot, ca.DM(np.asarray(pose, float)), ca.DM(np.asarray(q, float)))
    return {name: np.array(ca.evalf(T), float) for name, T in frames.T_world_contact.items()}


def euler_xyz_deg(R) -> np.ndarray:
    """(a, b, c) [deg] with R = Rx(a) Ry(b) Rz(c), b in [-90, 90]; at b = +-90 deg (within GIMBAL)
    a = 0 and the turn about the frame's axis is c (a palm flat on a wall: (0, -90, c))."""
    R = np.asarray(R, float)
    cy = np.hypot(R[0, 0], R[0, 1])
    if cy > GIMBAL:
        return np.degrees(spatial.euler_xyz_from_matrix_np(R))
    # R = Ry(+-90) Rz(c): row 1 of Ry is (0, 1, 0), so R[1, :] = (sin c, cos c, 0)
    return np.degrees([0.0, np.sign(R[0, 2]) * np.pi / 2, np.arctan2(R[1, 0], R[1, 1])])


def plane_normal(plane: Plane, pose) -> np.ndarray:
    """The unit normal of the plane pointing at the body origin (world); ValueError on the plane."""
    side = float(np.asarray(pose, float)[plane.axis]) - plane.value_m
    if side == 0.0:
        raise ValueError(f"the body origin lies on the plane {AXES[plane.axis]} = {plane.value_m:g} m: "
                         "no side to face")
    n = np.zeros(3)
    n[plane.axis] = np.sign(side)
    return n


def fit_flat(robot: Robot, pose, q0, planes, points=None, held=()) -> Fit:
    """The posture nearest q0 (n,) [rad] laying every plane's contacts flat on it (module docstring).

    pose (6,) [m, rad]: the body pose; planes: Plane tuples; points: {contact: p* (3,) [m]} to
    pin a fitted contact's position (on its plane); held: joint indices kept at q0. ValueError
    for a contact named twice or a body origin on a plane.
    """
    points = dict(points or {})
    fitted = [c for pl in planes for c in pl.contacts]
    if len(set(fitted)) != len(fitted):
        raise ValueError("each contact on one plane")
    q0 = np.asarray(q0, float)
    moving = sorted({i for c in fitted for i in robot.contact(c).chain} - set(held))
    x = ca.SX.sym("x", len(moving))
    q = [ca.SX(float(v)) for v in q0]
    for k, i in enumerate(moving):
        q[i] = x[k]
    frames = forward_kinematics(robot, ca.DM(np.asarray(pose, float)), ca.vertcat(*q))
    g, lbg, ubg = [], [], []
    for pl in planes:
        n = plane_normal(pl, pose)
        for c in pl.contacts:
            T = frames.T_world_contact[c]
            p, z = T[:3, 3], T[:3, 2]
            equal = ca.vertcat(p - ca.DM(points[c]) if c in points else p[pl.axis] - pl.value_m,
                               *[z[b] for b in range(3) if b != pl.axis])
            g += [equal, float(n[pl.axis]) * z[pl.axis]]  # on the plane, flat; facing the body
            lbg += [0.0] * equal.shape[0] + [0.5]
            ubg += [0.0] * equal.shape[0] + [np.inf]
    g = ca.vertcat(*g)
    lo, hi = _bounds(robot, moving)
    x0 = np.clip(q0[moving], lo, hi)
    f = ca.sumsqr(x - ca.DM(q0[moving]))
    solver = ca.nlpsol("fit_flat", "ipopt", {"x": x, "f": f, "g": g},
                       {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-12,
                        "ipopt.constr_viol_tol": 1e-12, "ipopt.max_iter": 1000})
    sol = solver(x0=x0, lbx=lo, ubx=hi, lbg=lbg, ubg=ubg)
    x_opt = np.array(sol["x"]).ravel()
    g_opt = np.array(sol["g"]).ravel()
    viol = max(np.max(np.maximum(np.asarray(lbg) - g_opt, g_opt - np.asarray(ubg)), initial=0.0),
               np.max(np.maximum(lo - x_opt, x_opt - hi), initial=0.0))
    q_fit = q0.copy()
    q_fit[moving] = x_opt
    return Fit(q_fit, str(solver.stats()["return_status"]), float(viol), float(np.linalg.norm(x_opt - q0[moving])),
               tuple(moving))


def _bounds(robot: Robot, joints) -> tuple[np.ndarray, np.ndarray]:
    """The joints' position limits [rad] (+-2 pi for a continuous joint)."""
    lo = np.array([robot.joints[i].limits_rad[0] if robot.joints[i].limits_rad else -2 * np.pi for i in joints])
    hi = np.array([robot.joints[i].limits_rad[1] if robot.joints[i].limits_rad else 2 * np.pi for i in joints])
    return lo, hi
