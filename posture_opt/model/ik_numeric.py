"""A numerical IK for any tree: Levenberg-Marquardt on each contact chain's closure residual, in CasADi.

For a body pose P (6,) and contact c with free joints x_c (m_c,) of its chain (the chain's joints
that are neither locked nor design variables; every other joint holds its given value q_fix):

    r_c(x)   = [p_c(P, q) - p_c*;  rot_err(R_c*, R_c(P, q))]      6 rows (surface) or 3 (point)
    J_c      = d r_c / d x                                          (rows x m_c), by AD
    delta    = -(J_c^T J_c + lambda I)^-1 J_c^T r_c                 the damped least-squares step
    accept x + delta where |r_c(x + delta)|^2 < |r_c(x)|^2 (lambda / 3), else keep x (lambda * 4)

from the seed x_c^0 (the joint angles of the problem's initial posture, ``seed_q``), ITERATIONS
steps unrolled into one SX expression (about 1,200 instructions a step and chain: 150,000 for the
paper robot's four limbs), so that the IK is part of the ``evaluate`` Function and one mapped or compiled call
(``evaluate_batch``, fastcall.compiled_batch) serves a population or a grid slab. The free angles
are wrapped into (-pi, pi] at the end. Chains must not share a free joint (problem/build.py checks it), so
each chain is solved on its own.

Outputs, shaped as the planar IK's (model/ik.py) so that the constraint layer reads either:

    q                (n,)          the joint angles
    reach_margin     (n_contacts,) -max_k |r_c,k| at the answer: 0 when the chain closed exactly;
                                   the ik_reach group (lower bound 0) reads the residual as its
                                   excess, so "IK exists" = converged to the problem's tolerance
    lateral_error_m  (n_contacts,) 0 (a planar-IK notion)
    limit_excess_rad (n_contacts,) the largest excess of a free joint over its position limits
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import spatial
from .robot import Robot
from .kinematics import forward_kinematics

# LM steps per chain. 12 close every reachable pose of bench_ik.py's boxes to the tolerance, but near a
# straight limb (a singular chain) convergence is linear: 16 left paper-case1's grid answer an arm
# residual of 7e-10 and joint angles 4e-5 rad off the planar IK's; 30 agree to ~1e-14 there.
ITERATIONS = 30
SEED_STAGES, SEED_STEPS = 20, 10  # the seed's continuation from the nominal posture (once, at load)
SEED_ITERATIONS = 100  # and its steps at the initial pose's targets
LAMBDA0 = 1e-3
LAMBDA_MIN, LAMBDA_MAX = 1e-12, 1e8


@dataclass(frozen=True)
class ChainIK:
    """One contact's LM problem: its free joints (robot indices) and closure kind."""

    contact: str
    free: tuple[int, ...]
    closure: str  # "surface" (6 rows) | "point" (3 rows)


NOMINAL_MARGIN = 0.1  # of a joint's range: 0 closer than this to a limit is no start (nominal_q)


def nominal_q(robot: Robot) -> np.ndarray:
    """(n,) [rad] the nominal posture a seed search starts from: 0 where 0 lies inside a joint's
    limits by at least NOMINAL_MARGIN of its range (or it has none), else the middle of its limits:
    a knee limited to [-150, 0] deg starts bent at -75, on the side its limits allow, and so does the
    G1's knee limited to [-5, 165] deg (at 80), whose straight, singular zero would let the first LM
    step bend it either way (a sole behind the hip then closed on the backward-bent branch)."""
    q = np.zeros(robot.n_joints)
    for j in robot.joints:
        if j.limits_rad is None:
            continue
        lo, hi = j.limits_rad
        margin = NOMINAL_MARGIN * (hi - lo)
        if not lo + margin <= 0.0 <= hi - margin:
            q[j.index] = 0.5 * (lo + hi)
    return q


def closure_residual(T_world_c, position_m, R_world, closure: str):
    """r_c: position error [m] and, for a surface contact, rotation error [rad] (world frame)."""
    r_p = T_world_c[:3, 3] - position_m
    if closure == "point":
        return r_p
    R = R_world if isinstance(R_world, (ca.SX, ca.MX)) else ca.DM(R_world)
    return ca.vertcat(r_p, spatial.rotation_error(R, T_world_c[:3, :3]))


def _residual_expr(robot: Robot, chain: ChainIK, x, pose, q_fix, target, R_world):
    """r_c at the free angles x, every other joint at q_fix."""
    q = [q_fix[i] for i in range(robot.n_joints)]
    for k, i in enumerate(chain.free):
        q[i] = x[k]
    T = forward_kinematics(robot, pose, ca.vertcat(*q)).T_world_contact[chain.contact]
    return closure_residual(T, target, R_world, chain.closure)


def step_function(robot: Robot, chain: ChainIK) -> ca.Function:
    """One LM step of a chain: (x, lambda, pose, q_fix, position_m, R_world) -> (x', lambda', |r(x)|_inf)."""
    n, m = robot.n_joints, len(chain.free)
    x, lam = ca.SX.sym("x", m), ca.SX.sym("lambda")
    pose, q_fix, target = ca.SX.sym("pose", 6), ca.SX.sym("q_fix", n), ca.SX.sym("position_m", 3)
    R_world = ca.SX.sym("R_world", 3, 3)

    def residual(xv):
        return _residual_expr(robot, chain, xv, pose, q_fix, target, R_world)

    r = residual(x)
    J = ca.jacobian(r, x)
    delta = -ca.solve(ca.mtimes(J.T, J) + lam * ca.SX.eye(m), ca.mtimes(J.T, r))
    x_try = x + delta
    better = ca.sumsqr(residual(x_try)) < ca.sumsqr(r)
    x_next = ca.if_else(better, x_try, x)
    lam_next = ca.if_else(better, ca.fmax(lam / 3, LAMBDA_MIN), ca.fmin(lam * 4, LAMBDA_MAX))
    return ca.Function(f"ik_step_{chain.contact}", [x, lam, pose, q_fix, target, R_world],
                       [x_next, lam_next, ca.mmax(ca.fabs(r))],
                       ["x", "lambda", "pose", "q_fix", "position_m", "R_world"], ["x_next", "lambda_next", "residual"])


def _wrap(a):
    return ca.atan2(ca.sin(a), ca.cos(a))


def numeric_ik(robot: Robot, chains, pose, targets, q_fix: np.ndarray, seed_q: np.ndarray,
               iterations: int = ITERATIONS):
    """Joint angles for a body pose: the LM of every chain, unrolled.

    pose: SX (6,); targets: contact name -> (position (3,) SX or numbers, R_world (3, 3));
    q_fix (n,): the values of the joints no chain solves (locked ones, or 0), numbers or an SX
    vector (designed joint angles enter as symbols: fixed numbers of each chain's LM, as locked
    joints); seed_q (n,): the start of the free joints. Returns q, reach_margin,
    lateral_error_m, limit_excess_rad as model/ik.py's planar_ik does (see the module docstring).
    """
    q_fix_dm = q_fix if isinstance(q_fix, ca.SX) else ca.DM(np.asarray(q_fix, float))
    q = [ca.SX(q_fix_dm[i]) for i in range(robot.n_joints)]
    margins, excess = [], []
    for ch in chains:
        position, R_world = targets[ch.contact]
        step = step_function(robot, ch)
        x, lam, R = ca.DM(seed_q[list(ch.free)]), ca.SX(LAMBDA0), ca.DM(R_world)
        for _ in range(iterations):
            x, lam, _res = step(x, lam, pose, q_fix_dm, position, R)
        res = ca.mmax(ca.fabs(_residual_expr(robot, ch, x, pose, q_fix_dm, position, R)))  # at the answer
        ex = ca.SX(0)
        for k, i in enumerate(ch.free):
            th = _wrap(x[k])
            q[i] = th
            lim = robot.joints[i].limits_rad
            if lim is not None:
                ex = ca.fmax(ex, ca.fmax(lim[0] - th, th - lim[1]))
        margins.append(-res)
        excess.append(ex)
    return (ca.vertcat(*q), ca.vertcat(*margins), ca.SX.zeros(len(chains)), ca.vertcat(*excess))


def solve_seed(robot: Robot, chains, pose0: np.ndarray, targets_num: dict, q_fix: np.ndarray,
               start_q: np.ndarray, tolerance: float) -> tuple[np.ndarray, list]:
    """The joint angles at the initial pose pose0 (numbers), from start_q: (q (n,), the contacts
    it did not close to ``tolerance``). The numerical IK starts every design from it.

    A continuation, since start_q may be far from the answer: the target moves from where start_q
    puts the contact to the real one in SEED_STAGES stages (position on the line, rotation along
    the geodesic, scipy's Slerp), SEED_STEPS LM steps each, then SEED_ITERATIONS at the target.
    """
    from scipy.spatial.transform import Rotation, Slerp

    q = np.array(q_fix, float)
    open_contacts = []
    pose = ca.SX.sym("pose", 6)
    qs = ca.SX.sym("q", robot.n_joints)
    fk = ca.Function("fk", [pose, qs], [ca.vertcat(*[forward_kinematics(robot, pose, qs).T_world_contact[ch.contact]
                                                     for ch in chains])])
    T_all = np.array(fk(pose0, start_q))
    for k, ch in enumerate(chains):
        position, R_world = targets_num[ch.contact]
        T0 = T_all[4 * k:4 * k + 4]
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([T0[:3, :3], np.asarray(R_world, float)])))
        step = step_function(robot, ch)
        x, lam = np.asarray(start_q, float)[list(ch.free)], LAMBDA0
        schedule = [(s, SEED_STEPS) for s in np.linspace(0.0, 1.0, SEED_STAGES + 1)[1:]] + [(1.0, SEED_ITERATIONS)]
        for s, steps in schedule:
            p_s = (1 - s) * T0[:3, 3] + s * np.asarray(position, float)
            R_s = slerp([s]).as_matrix()[0] if s < 1 else np.asarray(R_world, float)
            for _ in range(steps):
                x, lam, res = step(x, lam, pose0, q_fix, p_s, R_s)
                x, lam = np.array(x).ravel(), float(lam)
        res = float(step(x, lam, pose0, q_fix, position, R_world)[2])
        if not res <= tolerance:
            open_contacts.append(ch.contact)
        q[list(ch.free)] = np.arctan2(np.sin(x), np.cos(x))
    return q, open_contacts
