"""Contact chains of a robot: the rows each chain's joints move, whether a chain is square, and
how well conditioned each choice of joints to lock (or design) leaves a redundant one.

Chain C_c: the joints from the base to contact c (``Contact.chain``). Closure rows r_c: the
contact frame's position [m] and, for a surface contact, its orientation [rad], world frame
(6 rows; a point contact: 3), as the IK closes them (model/ik_numeric.py). For free joints
F within C_c (the chain's joints that are neither locked nor designed),

    rows_c(F) = { k : d r_c,k / d q_F is not zero }    (at generic postures: a zero of the geometry)
    square     |F| = |rows_c(F)|;  redundant by |F| - |rows_c(F)| > 0;  deficient if < 0

A joint in several chains is *shared*: the IK solves each chain alone, so a shared joint is
locked or designed (problem/ik_choice.py), and the chains are judged without it.

Conditioning at a joint posture q (n,) [rad]: the chain's geometric Jacobian at the contact
frame (model/kinematics.py ``jacobian_geometric``: linear velocity [m/rad], angular velocity
[rad/rad], world axes; at a closed posture it is the closure residual's Jacobian), restricted
to the rows and the free joints,

    J = d r_c,rows / d q_F (q),   sigma_min(J),   cond(J) = sigma_max / sigma_min

sigma_min is the slowest the contact frame can move in its worst direction per radian of joint
motion (0: singular, the IK cannot close every row near q). The chain is judged with the body at
the origin, upright (with all 6 rows, a turn of the body leaves the singular values as they are;
a planar chain's 3 rows are its plane's only while the body keeps the plane). A redundant
chain's *candidates* are the k-subsets L of F (k = |F| - |rows|) whose removal keeps every row
moved, ranked by sigma_min of J over F without L, largest first.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .kinematics import forward_kinematics, jacobian_geometric
from .robot import Robot

ROW_NAMES = ("x", "y", "z", "rot_x", "rot_y", "rot_z")
MAX_CANDIDATES = 5000  # k-subsets scored per chain; beyond, the chain is reported without candidates
GENERIC_SAMPLES = 3  # random postures that tell which rows a joint moves
ROW_TOL = 1e-9  # [m/rad, rad/rad] an entry below it at every sample is a zero of the geometry


@dataclass(frozen=True)
class Candidate:
    """A choice of joints to lock (or design) in a redundant chain, and the square rest's conditioning."""

    lock: tuple[int, ...]  # joint indices
    sigma_min: float  # [m/rad or rad/rad] smallest singular value of the rest's Jacobian
    cond: float  # sigma_max / sigma_min (inf when singular)


@dataclass(frozen=True)
class ChainReport:
    """One contact chain, judged with its shared joints (and any given locked ones) left out."""

    contact: str
    closure: str  # "surface" | "point"
    joints: tuple[int, ...]  # the whole chain, base to contact
    shared: dict = field(default_factory=dict)  # joint index -> the other contacts whose chains hold it
    free: tuple[int, ...] = ()  # the chain without shared and locked joints
    rows: tuple[int, ...] = ()  # closure rows the free joints move (indices into ROW_NAMES)
    sigma_min: float | None = None  # conditioning of the free joints (a square chain)
    cond: float | None = None
    candidates: tuple[Candidate, ...] = ()  # a redundant chain's choices, best first

    @property
    def extra(self) -> int:
        """Free joints beyond the rows they move (> 0 redundant, 0 square, < 0 deficient)."""
        return len(self.free) - len(self.rows)

    @property
    def status(self) -> str:
        return "square" if self.extra == 0 else "redundant" if self.extra > 0 else "deficient"


def shared_joints(robot: Robot) -> dict[int, tuple[str, ...]]:
    """{joint index: the contacts whose chains hold it} for every joint in more than one chain."""
    holders: dict[int, list[str]] = {}
    for c in robot.contacts:
        for i in c.chain:
            holders.setdefault(i, []).append(c.name)
    return {i: tuple(names) for i, names in holders.items() if len(names) > 1}


def jacobian_function(robot: Robot, contact: str) -> ca.Function:
    """(pose (6,) [m, rad], q (n,) [rad]) -> the contact's closure-row Jacobian (rows x n): the
    geometric columns [z_i x (p_c - p_i); z_i] (model/kinematics.py jacobian_geometric), world axes."""
    c = robot.contact(contact)
    pose, q = ca.SX.sym("pose", 6), ca.SX.sym("q", robot.n_joints)
    frames = forward_kinematics(robot, pose, q)
    J = jacobian_geometric(robot, frames, contact)[:c.n_closure_rows, :]
    return ca.Function(f"J_{contact}", [pose, q], [J], ["pose", "q"], [f"J_{contact}"])


def generic_postures(robot: Robot, count: int = GENERIC_SAMPLES, seed: int = 0) -> np.ndarray:
    """(count, n) [rad] joint postures drawn uniformly within the limits (+-pi without limits):
    a row a joint moves is moved at them (an exact 0 at every one is a zero of the geometry)."""
    rng = np.random.default_rng(seed)
    lo = np.array([j.limits_rad[0] if j.limits_rad else -np.pi for j in robot.joints])
    hi = np.array([j.limits_rad[1] if j.limits_rad else np.pi for j in robot.joints])
    return lo + (hi - lo) * rng.random((count, robot.n_joints))


def rows_by_joint(robot: Robot, contact: str, joints, pose=None) -> dict[int, frozenset[int]]:
    """{joint: the closure rows it moves}: the rows where its Jacobian column exceeds round-off
    (ROW_TOL) at one of generic_postures, the body at ``pose`` (default: the origin, upright)."""
    J_of = jacobian_function(robot, contact)
    pose = np.zeros(6) if pose is None else np.asarray(pose, float)
    big = np.zeros((robot.contact(contact).n_closure_rows, robot.n_joints))
    for q in generic_postures(robot):
        big = np.maximum(big, np.abs(np.array(J_of(pose, q))))
    return {i: frozenset(np.flatnonzero(big[:, i] > ROW_TOL).tolist()) for i in joints}


def conditioning(J: np.ndarray) -> tuple[float, float]:
    """(sigma_min, sigma_max / sigma_min) of a matrix (its min(m, n) singular values); (0, inf) when singular."""
    s = np.linalg.svd(np.asarray(J, float), compute_uv=False)
    if s.size == 0:
        return 0.0, float("inf")
    lo = float(s[-1])
    return lo, (float(s[0]) / lo if lo > 0 else float("inf"))


def candidates(J: np.ndarray, free, rows, moved: dict, limit: int = MAX_CANDIDATES) -> tuple[Candidate, ...]:
    """The k-subsets L of ``free`` (k = |free| - |rows|) whose removal keeps every row moved, each
    with the conditioning of J[rows, free without L], best (largest sigma_min) first; ties in
    chain order. J: the closure Jacobian (rows x n) at the posture; moved: rows_by_joint."""
    free, rows = tuple(free), tuple(rows)
    k = len(free) - len(rows)
    if k <= 0 or _n_subsets(len(free), k) > limit:
        return ()
    need = set(rows)
    out = []
    for lock in itertools.combinations(free, k):
        rest = [i for i in free if i not in lock]
        if set().union(*(moved[i] for i in rest)) != need:
            continue
        s_min, cond = conditioning(J[np.ix_(list(rows), rest)])
        out.append(Candidate(lock, s_min, cond))
    order = sorted(range(len(out)), key=lambda m: -out[m].sigma_min)  # stable: chain order among equals
    return tuple(out[m] for m in order)


def _n_subsets(n: int, k: int) -> int:
    from math import comb

    return comb(n, k)


def analyse_chains(robot: Robot, q: np.ndarray, locked=()) -> tuple[ChainReport, ...]:
    """Every contact chain at the joint posture q (n,) [rad]: its shared joints, the rows its
    other joints move, square or not, its conditioning, and a redundant chain's candidates.
    ``locked``: joint indices held at their q (left out of every chain, as shared ones are)."""
    q, locked = np.asarray(q, float), set(locked)
    shared = shared_joints(robot)
    out = []
    for c in robot.contacts:
        mine = {i: tuple(n for n in shared[i] if n != c.name) for i in c.chain if i in shared and i not in locked}
        free = tuple(i for i in c.chain if i not in mine and i not in locked)
        moved = rows_by_joint(robot, c.name, free)
        rows = tuple(sorted(set().union(*moved.values()))) if free else ()
        J = np.array(jacobian_function(robot, c.name)(np.zeros(6), q))
        report = ChainReport(c.name, c.closure, tuple(c.chain), mine, free, rows)
        if report.extra == 0 and free:
            s_min, cond = conditioning(J[np.ix_(list(rows), list(free))])
            report = ChainReport(c.name, c.closure, tuple(c.chain), mine, free, rows, s_min, cond)
        elif report.extra > 0:
            report = ChainReport(c.name, c.closure, tuple(c.chain), mine, free, rows,
                                 candidates=candidates(J, free, rows, moved))
        out.append(report)
    return tuple(out)


def leaf_links(robot: Robot) -> tuple[str, ...]:
    """The joints no other joint hangs from: where a tree ends (a URDF's hands, feet, head...)."""
    parents = {j.parent for j in robot.joints}
    return tuple(j.name for j in robot.joints if j.name not in parents)


def chain_to(robot: Robot, joint: str) -> tuple[int, ...]:
    """Joint indices from the base to ``joint`` (inclusive)."""
    by_name = {j.name: j for j in robot.joints}
    out, node = [], joint
    while node != robot.base:
        out.append(by_name[node].index)
        node = by_name[node].parent
    return tuple(reversed(out))
