"""Which IK closes a problem's contacts, its locked joints, and the check that every chain is square.

For each contact c with chain joints C_c (base to contact), a joint is

    locked   named under the problem's ``joints.locked`` (its value in deg), or outside every
             contact chain and not named (locked at 0: it carries no contact, and a free angle
             that no row determines would leave IPOPT's problem singular)
    designed named under ``joints.design``: a design variable, which the IK takes as given (a
             fixed number of each chain's LM, as a locked joint) and IPOPT holds equal to its
             design variable (backends/ipopt/nlp.py)
    free     every other joint of a chain: the IK solves it

The IK is square: for every contact, the free joints F_c of its chain number exactly the closure
rows they and the design variables d move,

    rows_c = { k : d r_c,k / d (x_F_c, d) is not structurally zero },   |rows_c| = |F_c|

(r_c: 6 rows for a surface contact, 3 for a point one; a row nothing moves is a constant, which
the fixed pose meets or not: the paper's pitch-only arms leave a palm's y, roll and yaw rows
constant, so 3 free joints meet 3 rows). No free joint may serve two contacts. Otherwise the
problem does not load (InputError naming the contact, its free joints and its rows).

Method (the problem's ``ik``): ``planar`` is the analytic IK of model/ik.py, the fast path where
it fits (three pitch joints per limb placed by translations, surface contacts, Rx = Rz = 0 fixed,
pitch-only targets, no locked limb joint off 0); ``numerical`` is model/ik_numeric.py's LM,
seeded by the joint angles of the initial posture (LM from ik_numeric.nominal_q); ``auto``
(default) takes planar where it fits, else numerical.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import InputError
from ..model import ik as ik_mod
from ..model import ik_numeric
from ..model.robot import Robot
from ..model.kinematics import forward_kinematics

ROW_NAMES = ("x", "y", "z", "rot_x", "rot_y", "rot_z")


@dataclass(frozen=True)
class IKSetup:
    method: str  # "planar" | "numerical"
    plans: tuple  # model/ik.py LimbIK per contact (planar), else ()
    chains: tuple  # ik_numeric.ChainIK per contact
    q_fix: np.ndarray  # (n,) [rad] values of the locked joints (0 at free ones)
    locked: tuple[int, ...]  # indices of the locked joints
    seed_q: np.ndarray = field(repr=False)  # (n,) [rad] the numerical IK's start (the initial posture)
    seed_open: tuple[str, ...] = ()  # contacts the seed search did not close at the initial pose
    designed: tuple[int, ...] = ()  # indices of the designed joints, in design order (q_fix: their initial values)
    auto: object = None  # redundancy.AutoChoice under redundancy: auto (its locks are in locked and q_fix), else None


def choose_ik(doc, spec, robot: Robot, design, fixed_pose, targets, pose_expr) -> IKSetup:
    """The problem's IK (see the module docstring); every refusal is an InputError of the file."""
    names = {j.name: j for j in robot.joints}
    q_fix = np.zeros(robot.n_joints)
    locked = set()
    for name, value in spec.joints.locked.items():
        if name not in names:
            raise doc.error(("joints", "locked", name), f"a joint of robot '{robot.name}'", f"'{name}'")
        lim = names[name].limits_rad
        if lim is not None and not lim[0] <= np.radians(value) <= lim[1]:
            raise doc.error(("joints", "locked", name), f"an angle within the joint's position limits "
                            f"[{np.degrees(lim[0]):.6g}, {np.degrees(lim[1]):.6g}] deg", f"{value} deg")
        q_fix[names[name].index] = np.radians(value)
        locked.add(names[name].index)
    designed = tuple(v.joint for v in design if v.joint is not None)
    for v in design:
        if v.joint is not None:
            q_fix[v.joint] = v.initial
    in_chains = {i for c in robot.contacts for i in c.chain}
    locked |= {j.index for j in robot.joints if j.index not in in_chains and j.index not in designed}
    auto = None
    if spec.redundancy == "auto":
        auto = _auto_locks(doc, spec, robot, design, fixed_pose, targets, q_fix, locked | set(designed))
        q_fix[list(auto.locked_rad)] = list(auto.locked_rad.values())
        locked |= set(auto.locked_rad)
    chains, owner = [], {}
    for c in robot.contacts:
        free = tuple(i for i in c.chain if i not in locked and i not in designed)
        for i in free:
            if i in owner:
                raise doc.error(("joints",), "each free joint in one contact chain (lock a shared joint under "
                                "joints.locked or design it under joints.design: the IK solves each chain alone)",
                                f"joint '{robot.joints[i].name}' free in the chains of contacts '{owner[i]}' and "
                                f"'{c.name}'")
            owner[i] = c.name
        chains.append(ik_numeric.ChainIK(c.name, free, c.closure))
    _check_square(doc, robot, chains, targets, design, pose_expr, q_fix)

    misfit = _planar_misfit(robot, spec, fixed_pose, design, targets, locked, q_fix)
    method = spec.ik
    if method == "planar" and misfit:
        raise doc.error(("ik",), "a robot and problem the analytic planar IK fits (or ik: numerical / auto)",
                        misfit)
    if method == "auto":
        method = "numerical" if misfit else "planar"
    plans = ik_mod.limb_ik_plan(robot) if method == "planar" else ()
    seed, open_contacts = q_fix.copy(), ()
    if method == "numerical":
        start = np.where(np.isin(np.arange(robot.n_joints), sorted(locked | set(designed))), q_fix,
                         ik_numeric.nominal_q(robot))
        seed, open_contacts = ik_numeric.solve_seed(
            robot, chains, np.asarray(fixed_pose, float), {t.name: (t.position_m, t.R_world) for t in targets},
            q_fix, start, float(spec.tolerance))
    return IKSetup(method, plans, tuple(chains), q_fix, tuple(sorted(locked)), seed, tuple(open_contacts), designed,
                   auto)


def _auto_locks(doc, spec, robot, design, fixed_pose, targets, q_fix, held):
    """``redundancy: auto``'s locked joints (redundancy.py); a chain it cannot square: an InputError."""
    from . import redundancy

    try:
        return redundancy.choose(robot, design, fixed_pose, targets, q_fix, held, float(spec.tolerance))
    except redundancy.NoChoice as exc:
        raise doc.error(("redundancy",), "a problem whose redundant chains some choice of locked joints closes "
                        "(or joints.locked / joints.design chosen by hand: posture-opt inspect lists candidates)",
                        str(exc)) from None


def _check_square(doc, robot: Robot, chains, targets, design, pose_expr, q_fix) -> None:
    d = ca.SX.sym("design", len(design))
    q = ca.SX.sym("q", robot.n_joints)
    free = {i for ch in chains for i in ch.free}
    q_at = [q[i] if i in free else ca.SX(float(q_fix[i])) for i in range(robot.n_joints)]
    for k, v in enumerate(design):
        if v.joint is not None:  # a designed joint: its design variable moves the rows it moves
            q_at[v.joint] = d[k]
    frames = forward_kinematics(robot, pose_expr(d), ca.vertcat(*q_at))  # locked joints as numbers: their rows fold
    by_name = {t.name: t for t in targets}
    for ch in chains:
        t = by_name[ch.contact]
        r = ik_numeric.closure_residual(frames.T_world_contact[ch.contact], t.position_m, t.R_world, ch.closure)
        moved = ca.vertcat(q[list(ch.free)], d) if ch.free else d
        rows = sorted(set(ca.jacobian(r, moved).sparsity().get_triplet()[0]))
        if len(rows) != len(ch.free):
            free = [robot.joints[i].name for i in ch.free]
            raise InputError(
                str(doc.path), "joints",
                f"a square IK for contact '{ch.contact}' ({ch.closure} contact: {r.shape[0]} closure rows): as many "
                "free joints in its chain as the closure rows they and the design variables move (lock joints "
                "under joints.locked, design them under joints.design, or change the design variables or the "
                "contact's closure)",
                f"{len(free)} free joints {free} for {len(rows)} rows {[ROW_NAMES[k] for k in rows]}",
                doc.line(("joints",)) if "joints" in doc.data else None)


def _planar_misfit(robot: Robot, spec, fixed_pose, design, targets, locked, q_fix) -> str:
    """Why the analytic planar IK cannot solve this problem ('' when it can)."""
    try:
        plans = ik_mod.limb_ik_plan(robot)
    except ik_mod.PlanarIKUnavailable as exc:
        return str(exc)
    pitch = {i for plan in plans for i in plan.pitch}
    on_limbs = {i for c in robot.contacts for i in c.chain}
    rotated = [robot.joints[i].name for i in sorted(on_limbs) if robot.joints[i].rotates_origin]
    if rotated:
        return f"joints with rotated origins on the limbs ({', '.join(rotated)}): the planar IK solves translations"
    point = [c.name for c in robot.contacts if c.closure == "point"]
    if point:
        return f"point contacts ({', '.join(point)}): the planar IK closes surface contacts"
    moving = {v.name for v in design}
    on_limb = [v.name for v in design if v.joint is not None and v.joint in on_limbs]
    if on_limb:
        return f"designed limb joints ({', '.join(on_limb)}): the planar IK solves every limb joint"
    for key, k in (("Rx", 3), ("Rz", 5)):
        if key in moving or abs(fixed_pose[k]) > 0:
            return f"{key} moving or non-zero: the planar IK moves the body in x, z and pitch only"
    for t in targets:
        if abs(t.rpy_rad[0]) > 1e-12 or abs(t.rpy_rad[2]) > 1e-12:
            return f"contact '{t.name}' targeted with roll or yaw: the planar IK needs pitch-only targets"
    bad = [robot.joints[i].name for i in sorted(locked & on_limbs) if i in pitch or q_fix[i] != 0]
    if bad:
        return f"limb joints locked off the planar IK's values ({', '.join(bad)})"
    return ""
