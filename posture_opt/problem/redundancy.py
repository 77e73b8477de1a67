"""``redundancy: auto``: which joints a problem locks so that every contact chain is square.

The rule, after the file's own ``joints.locked`` and ``joints.design`` (never overridden):

1. A joint in more than one contact chain (a waist serving both arms) is locked at its nominal
   angle (ik_numeric.nominal_q: 0, or mid-range where 0 lies within 10 % of a limit): the IK
   solves each chain alone.
2. A chain with k more free joints F than the closure rows R they and the design variables move
   (ik_choice.py) is closed at the initial pose with all of F free, nearest mid-range:

       q0 = argmin sum_i ((q_i - mid_i) / (upper_i - lower_i))^2   subject to r_c(q) = 0, limits

   (the classic joint-limit-avoidance criterion; IPOPT from the IK's seed search), and every
   k-subset L of F whose removal leaves R moved is scored: L locked at its q0 angles (rounded to
   0.01 deg), the square chain F \\ L solved at each sample design by the IK's 30
   Levenberg-Marquardt steps from q0 (as the problem's IK will), and the score is the pair
   (how many samples it closes within the joint limits, the least smallest singular value of its
   closure Jacobian J[R, F \\ L] over those samples; model/chains.py), compared in that order:
   the lock that keeps most of the design box reachable, then the best conditioned (ties: the first
   in chain order, base to contact). The samples: every design whose variables are each at its
   lower bound, initial value or upper bound (3^m designs; with more than GRID_VARIABLES design
   variables, the initial design and the 2m that move one variable to a bound).

The choice is a plain ``joints.locked`` (``AutoChoice.locked_deg``): ``notes`` says which joints,
at which angles and why, and ``validate`` prints it; to keep it, write the angles under
``joints.locked`` (or a joint under ``joints.design`` to make it a design variable instead).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..model import chains, ik_numeric
from ..model.kinematics import forward_kinematics
from ..model.robot import Robot

LOCK_DIGITS = 2  # locked angles are rounded to 0.01 deg, so that the note's numbers are the ones used
GRID_VARIABLES = 4  # up to this many design variables the samples are the box's 3^m grid


@dataclass(frozen=True)
class AutoChoice:
    """The joints ``redundancy: auto`` locks: {joint index: angle [rad]} and the sentences that say why."""

    locked_rad: dict
    notes: tuple[str, ...]

    def locked_deg(self, robot: Robot) -> dict:
        return {robot.joints[i].name: float(np.degrees(v)) for i, v in sorted(self.locked_rad.items())}


class NoChoice(Exception):
    """A redundant chain no choice of locked joints closes at the samples (message: why)."""


def choose(robot: Robot, design, fixed_pose, targets, q_fix, held, tolerance: float) -> AutoChoice:
    """The rule of the module docstring. design: the problem's DesignVars; fixed_pose (6,) [m, rad]
    (the designed components at their initial values); targets: ContactTargets; q_fix (n,) [rad]:
    the file's locked and designed joints' values; held: their indices."""
    nominal = ik_numeric.nominal_q(robot)
    q_fix = np.array(q_fix, float)
    locked, notes = {}, []
    shared = {i: names for i, names in chains.shared_joints(robot).items() if i not in held}
    for i in shared:
        locked[i] = _rounded(nominal[i])
    if shared:
        notes.append("locked " + ", ".join(f"{robot.joints[i].name} at {_deg(locked[i])} deg" for i in shared)
                     + ": each in several contact chains (" + "; ".join(
                         f"{robot.joints[i].name}: {', '.join(n)}" for i, n in shared.items())
                     + "), and the IK solves one chain at a time")
    q_fix[list(locked)] = list(locked.values())
    samples = _samples(design, fixed_pose, q_fix)
    by_name = {t.name: t for t in targets}
    for c in robot.contacts:
        free = tuple(i for i in c.chain if i not in held and i not in locked)
        moved, by_design = _moved_rows(robot, c, by_name[c.name], free, design, fixed_pose, q_fix)
        rows = tuple(sorted(set().union(by_design, *moved.values())))
        if len(free) <= len(rows):
            continue
        lock, note = _best_lock(robot, c, by_name[c.name], free, (rows, moved, by_design), samples, nominal,
                                tolerance)
        locked.update(lock)
        q_fix[list(lock)] = list(lock.values())
        notes.append(note)
    return AutoChoice(locked, tuple(notes))


def _rounded(angle_rad: float) -> float:
    """The angle rounded to LOCK_DIGITS decimals of a degree: the float a file's "80.89" gives."""
    return float(np.radians(round(float(np.degrees(angle_rad)), LOCK_DIGITS)))


def _deg(angle_rad: float) -> str:
    return f"{round(float(np.degrees(angle_rad)), 2) + 0.0:g}"


def _samples(design, fixed_pose, q_fix) -> list[tuple[np.ndarray, np.ndarray]]:
    """(pose (6,), q_fix (n,)) of the initial design, then the box's grid (or axis extremes)."""
    initial = np.array([v.initial for v in design], float)
    if len(design) <= GRID_VARIABLES:
        levels = [sorted({v.lower, v.initial, v.upper}) for v in design]
        points = [np.array(c, float) for c in itertools.product(*levels) if not np.array_equal(c, initial)]
    else:
        points = []
        for k, v in enumerate(design):
            for bound in (v.lower, v.upper):
                d = initial.copy()
                d[k] = bound
                points.append(d)
    out = []
    for d in [initial] + points:
        pose, q = np.array(fixed_pose, float), np.array(q_fix, float)
        for k, v in enumerate(design):
            if v.joint is None:
                pose[v.index] = d[k]
            else:
                q[v.joint] = d[k]
        out.append((pose, q))
    return out


def _moved_rows(robot, contact, target, free, design, fixed_pose, q_fix):
    """({free joint: closure rows it moves}, the rows the design moves), structurally as ik_choice's
    square check counts them (the residual at the target, the design symbolic)."""
    d = ca.SX.sym("design", len(design))
    x = ca.SX.sym("x", len(free))
    q = [ca.SX(float(v)) for v in q_fix]
    pose = [ca.SX(float(v)) for v in fixed_pose]
    for k, v in enumerate(design):
        if v.joint is None:
            pose[v.index] = d[k]
        else:
            q[v.joint] = d[k]
    for k, i in enumerate(free):
        q[i] = x[k]
    T = forward_kinematics(robot, ca.vertcat(*pose), ca.vertcat(*q)).T_world_contact[contact.name]
    r = ik_numeric.closure_residual(T, target.position_m, target.R_world, contact.closure)
    rows_x = ca.jacobian(r, x).sparsity().get_triplet() if free else ([], [])
    rows_d = set(ca.jacobian(r, d).sparsity().get_triplet()[0]) if len(design) else set()
    moved = {i: frozenset(int(row) for row, col in zip(*rows_x) if col == k) for k, i in enumerate(free)}
    return moved, frozenset(int(row) for row in rows_d)


def _best_lock(robot, contact, target, free, structure, samples, nominal, tolerance):
    """({joint: angle [rad]} of the best-scored lock set of a redundant chain, the note).
    structure: (the rows to close, {joint: rows it moves}, the rows the design moves)."""
    rows, moved, by_design = structure
    name = contact.name
    q0 = _initial_posture(robot, contact, target, free, samples[0], nominal, tolerance)
    J_of = chains.jacobian_function(robot, name)
    k = len(free) - len(rows)
    scored = []
    for lock in itertools.combinations(free, k):
        rest = tuple(i for i in free if i not in lock)
        if set().union(by_design, *(moved[i] for i in rest)) != set(rows):
            continue
        values = {i: _rounded(q0[i]) for i in lock}
        scored.append((_score(robot, contact, target, rest, rows, values, samples, q0, J_of, tolerance), lock,
                       values))
    if not scored or max(sc[0] for sc, _, _ in scored) == 0:
        raise NoChoice(f"contact '{name}': no {k} of its free joints "
                       f"({', '.join(robot.joints[i].name for i in free)}) leave a chain that closes within the joint "
                       "limits at the initial pose or the design box's samples")
    order = sorted(range(len(scored)), key=lambda m: (-scored[m][0][0], -scored[m][0][1]))
    best = scored[order[0]]
    runner = scored[order[1]] if len(order) > 1 else None
    locked = ", ".join(f"{robot.joints[i].name} at {_deg(v)} deg" for i, v in best[2].items())
    note = (f"locked {locked} (the initial posture's angle{'s' if k > 1 else ''}): contact '{name}' had "
            f"{len(free)} free joints for {len(rows)} closure rows; of {len(scored)} choices it keeps "
            f"{_score_text(best[0], len(samples))}")
    if runner is not None:
        note += f"; next {', '.join(robot.joints[i].name for i in runner[1])}: {_score_text(runner[0], len(samples))}"
    return best[2], note


def _score_text(score, n: int) -> str:
    closed, sigma = score
    return f"{closed} of {n} sample designs reachable, least sigma_min {sigma:.3g} there"


def _initial_posture(robot, contact, target, free, sample0, nominal, tolerance) -> np.ndarray:
    """(n,) [rad] the redundant chain closed at the initial pose nearest mid-range (module
    docstring): the IK's seed search (a continuation from the nominal posture,
    ik_numeric.solve_seed), then IPOPT from there (the search alone drifts along the chain's free
    direction: mirrored arms end apart)."""
    pose0, qf0 = sample0
    start = np.where(np.isin(np.arange(robot.n_joints), free), nominal, qf0)
    chain = ik_numeric.ChainIK(contact.name, free, contact.closure)
    q_lm, open_ = ik_numeric.solve_seed(robot, [chain], pose0, {contact.name: (target.position_m, target.R_world)},
                                        qf0, start, tolerance)
    if open_:
        raise NoChoice(f"contact '{contact.name}': its chain does not reach the target at the initial pose even with "
                       f"its {len(free)} free joints, so no choice of joints to lock can be judged there")
    x = ca.SX.sym("x", len(free))
    q = [ca.SX(float(v)) for v in qf0]
    for k, i in enumerate(free):
        q[i] = x[k]
    T = forward_kinematics(robot, ca.DM(pose0), ca.vertcat(*q)).T_world_contact[contact.name]
    r = ik_numeric.closure_residual(T, target.position_m, target.R_world, contact.closure)
    lo = np.array([robot.joints[i].limits_rad[0] if robot.joints[i].limits_rad else -2 * np.pi for i in free])
    hi = np.array([robot.joints[i].limits_rad[1] if robot.joints[i].limits_rad else 2 * np.pi for i in free])
    f = ca.sumsqr((x - ca.DM((lo + hi) / 2)) / ca.DM(hi - lo))
    solver = ca.nlpsol("nearest_closed", "ipopt", {"x": x, "f": f, "g": r},
                       {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-14})
    sol = solver(x0=np.clip(q_lm[list(free)], lo, hi), lbx=lo, ubx=hi, lbg=0, ubg=0)
    if not float(np.max(np.abs(np.array(sol["g"])))) <= tolerance:
        return q_lm  # the search's answer, closed, if IPOPT does not close it nearer
    q0 = np.array(qf0, float)
    q0[list(free)] = np.array(sol["x"]).ravel()
    return q0


def _score(robot, contact, target, rest, rows, values, samples, q0, J_of, tolerance) -> tuple[int, float]:
    """(the samples where the chain's IK closes within the joint limits, the least sigma_min of
    J[rows, rest] at them; 0 if none), the lock set at ``values``: the IK's ITERATIONS LM steps
    from q0 at every sample at once (the step Function mapped over them), as the problem's IK does."""
    step = ik_numeric.step_function(robot, ik_numeric.ChainIK(contact.name, rest, contact.closure)).map(len(samples))
    poses = np.stack([pose for pose, _ in samples], axis=1)
    q_fix = np.stack([qf for _, qf in samples], axis=1)
    for i, v in values.items():
        q_fix[i, :] = v
    x = np.repeat(q0[list(rest)][:, None], len(samples), axis=1)
    lam = np.full((1, len(samples)), ik_numeric.LAMBDA0)
    for _ in range(ik_numeric.ITERATIONS):
        x, lam, _res = step(x, lam, poses, q_fix, target.position_m, target.R_world)
    res = np.array(step(x, lam, poses, q_fix, target.position_m, target.R_world)[2]).ravel()
    x = np.array(x)
    closed, worst = 0, np.inf
    for m, (pose, _) in enumerate(samples):
        q = q_fix[:, m].copy()
        q[list(rest)] = np.arctan2(np.sin(x[:, m]), np.cos(x[:, m]))
        if not res[m] <= tolerance or not _within_limits(robot, rest, q):
            continue
        closed += 1
        worst = min(worst, chains.conditioning(np.array(J_of(pose, q))[np.ix_(list(rows), list(rest))])[0])
    return closed, (float(worst) if closed else 0.0)


def _within_limits(robot, joints, q) -> bool:
    return all(robot.joints[i].limits_rad is None
               or robot.joints[i].limits_rad[0] <= q[i] <= robot.joints[i].limits_rad[1] for i in joints)
