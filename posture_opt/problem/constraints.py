"""The problem's constraints, declared once as named groups of rows: the one feasibility verdict.

Each group k holds rows g_k(d, q) of the design d and the joint angles q with bounds
lb_k <= g_k <= ub_k, one unit, and the problem's tolerance. For one point (d, q):

    excess_kj   = max(0, lb_kj - g_kj, g_kj - ub_kj)      (+inf where g_kj is NaN)
    violation_k = max_j excess_kj      the group's violation, in the group's unit (0 when met)
    sum_k       = sum_j excess_kj      its summed excess (the GA's penalty measure)
    feasible    = violation_k <= tolerance for every group k

The groups (``declare``), in this order:

    closure.<contact>  6 rows  position error [m] (x, y, z) and rotation error [rad] of the
                               contact frame against its target (a point contact: the 3 position
                               rows); = 0. Evaluated at q = IK(d), or at an explicit q (IPOPT's
                               answer, trajectories)
    ik_reach           1/limb  planar IK: reach margin 1 - |cos gamma| of its middle joint
                               (dimensionless); numerical IK: minus the largest closure residual its
                               LM left (m, rad), so that "IK exists" = it converged to the
                               tolerance; >= 0. Depends on d only, so it is the same in both
                               evaluations; IPOPT leaves it out (closure implies it: a margin of
                               -t leaves the clamped IK a residual of about t L1 L2 / |d| m)
    joint_limits       1/joint q_j [rad] within its position limits (joints that have limits);
                               IPOPT takes them as bounds on q
    design_bounds      1/var   d_i [m, rad] within the box; IPOPT takes them as bounds on d
    torque_limits      1/joint tau_i / tau_max_i (dimensionless) within [-1, 1], i.e.
                               |tau_i| / tau_max_i - 1 <= 0 (only where the problem declares
                               ``torque_limits``); IPOPT's rows as they stand
    statics            1 row   the statics violation v >= 0 of posture_opt/statics/design.py
                               (dimensionless: a share of mg, or a torque-ratio excess), <= 0;
                               only under ``forces: equilibrium``. It is the value of a convex
                               program, filled in numerically; IPOPT states the same program's
                               rows over the wrenches (posture_opt/statics/rows.py)

``kinematic`` groups (closure, reach, joint limits, box) say whether d is a posture at all;
``load`` groups (torque limits, statics) whether it carries its loads. Tolerance: the problem
file's ``tolerance`` (default 1e-8), one number for every group, which are all normalized
(m, rad, ratios of order one). Where the contacts are open by more than CONTACT_OPEN_M the
torques of a point mean nothing: :meth:`Violations.contacts_closed` says so for reports.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

CLOSURE_COMPONENTS = ("x", "y", "z", "rot_x", "rot_y", "rot_z")
CONTACT_OPEN_M = 1e-6  # above this closure residual a point's torques are not a posture's
KINEMATIC, LOAD = "kinematic", "load"


@dataclass(frozen=True)
class ConstraintGroup:
    """One named group of rows lower <= g <= upper (numpy (m,), +-inf where unbounded)."""

    name: str
    unit: str
    kind: str  # KINEMATIC or LOAD
    rows: tuple[str, ...]  # one name per row
    lower: np.ndarray
    upper: np.ndarray
    in_nlp: bool  # IPOPT's g takes these rows as they stand (else: bounds on x, or implied)
    description: str

    @property
    def size(self) -> int:
        return len(self.rows)


def declare(problem_parts, ik_method: str = "planar") -> tuple[ConstraintGroup, ...]:
    """The groups of a problem, from its parts (robot, design, contacts, declared constraints,
    forces) and its IK ("planar" or "numerical"): see the module docstring."""
    robot, design, contacts, declared, forces = problem_parts
    groups = []
    for c in contacts:
        k = robot.contact(c.name).n_closure_rows  # 3 (point: position) or 6 (surface: and rotation)
        unit, what = ("m", f"contact point {c.name} on its target (position m)") if k == 3 else (
            "m, rad", f"contact frame {c.name} on its target (position m, rotation rad)")
        groups.append(ConstraintGroup(f"closure.{c.name}", unit, KINEMATIC,
                                      tuple(f"{c.name}.{x}" for x in CLOSURE_COMPONENTS[:k]),
                                      np.zeros(k), np.zeros(k), True, what))
    limbs = [c.limb for c in robot.contacts]
    unit, what = ("m, rad", "the numerical IK closes each limb's contact: its row is minus the largest closure "
                  "residual it left, >= 0 within the tolerance") if ik_method == "numerical" else (
        "1", "the planar IK reaches each limb's target: 1 - |cos| of its middle joint >= 0")
    groups.append(ConstraintGroup("ik_reach", unit, KINEMATIC, tuple(f"reach {limb}" for limb in limbs),
                                  np.zeros(len(limbs)), np.full(len(limbs), np.inf), False, what))
    limited = [j for j in robot.joints if j.limits_rad is not None]
    if limited:
        groups.append(ConstraintGroup("joint_limits", "rad", KINEMATIC, tuple(f"q {j.name}" for j in limited),
                                      np.array([j.limits_rad[0] for j in limited]),
                                      np.array([j.limits_rad[1] for j in limited]), False,
                                      "joint angles within their position limits"))
    groups.append(ConstraintGroup("design_bounds", "m, rad", KINEMATIC, tuple(v.name for v in design),
                                  np.array([v.lower for v in design]), np.array([v.upper for v in design]), False,
                                  "design variables within their bounds"))
    if "torque_limits" in declared and forces != "equilibrium":  # under equilibrium: inside the statics program
        groups.append(ConstraintGroup("torque_limits", "1", LOAD, tuple(f"tau {j.name}" for j in robot.joints),
                                      -np.ones(robot.n_joints), np.ones(robot.n_joints), True,
                                      "joint torques within their limits: |tau| / tau_max <= 1"))
    if forces == "equilibrium":
        groups.append(ConstraintGroup("statics", "1", LOAD, ("statics violation",), np.array([-np.inf]),
                                      np.zeros(1), False,
                                      "balance, friction, centres of pressure and torque limits hold (with some "
                                      "push >= 0 for the largest push, with the problem's push for a torque "
                                      "objective): the statics program's violation v"))
    return tuple(groups)


def limited_joint_indices(robot) -> list[int]:
    return [j.index for j in robot.joints if j.limits_rad is not None]


def group_rows(groups, robot, *, design, closure, reach_margin, q, tau_ratio) -> list:
    """The rows of every group as CasADi expressions (statics: a NaN placeholder, filled later)."""
    rows = []
    lim = limited_joint_indices(robot)
    k_closure = 0
    for g in groups:
        if g.name.startswith("closure."):  # 6 rows (surface contact) or 3 (point contact)
            rows.append(closure[k_closure:k_closure + g.size])
            k_closure += g.size
        elif g.name == "ik_reach":
            rows.append(reach_margin)
        elif g.name == "joint_limits":
            rows.append(ca.vertcat(*[q[i] for i in lim]))
        elif g.name == "design_bounds":
            rows.append(design)
        elif g.name == "torque_limits":
            rows.append(tau_ratio)
        elif g.name == "statics":
            rows.append(ca.SX(np.nan))
        else:  # pragma: no cover - declare() and this function list the same names
            raise KeyError(g.name)
    return rows


def measure(groups, rows, bounds=None) -> tuple[ca.SX, ca.SX]:
    """(violation (n_groups,), summed excess (n_groups,)) as CasADi expressions of the rows;
    ``bounds``: {group name: (lower, upper)} expressions replacing a group's numbers (parameters)."""
    viol, total = [], []
    bounds = bounds or {}
    for g, r in zip(groups, rows):
        lo, hi = bounds.get(g.name, (ca.DM(g.lower), ca.DM(g.upper)))
        e = ca.fmax(0, ca.fmax(lo - r, r - hi))
        e = ca.if_else(r != r, np.inf, e)  # a NaN row is not met (fmax would drop the NaN)
        viol.append(ca.mmax(e))
        total.append(ca.sum1(e))
    return ca.vertcat(*viol), ca.vertcat(*total)


@dataclass(frozen=True)
class Violations:
    """Group violations at N points: ``values`` (N, n_groups) worst row excess per group in the
    group's unit, ``sums`` (N, n_groups) summed excess; NaN where a group was not evaluated
    (the statics program at a point that is no posture), which counts as not met."""

    groups: tuple[ConstraintGroup, ...]
    values: np.ndarray
    sums: np.ndarray
    tolerance: float

    @classmethod
    def of(cls, problem, ev: dict) -> "Violations":
        """From an ``evaluate`` / ``evaluate_batch`` / ``evaluate_q`` output (1-D or (N, k))."""
        return cls(problem.constraint_groups, np.atleast_2d(ev["violation"]), np.atleast_2d(ev["excess"]),
                   problem.tolerance)

    @classmethod
    def from_rows(cls, problem, rows: dict) -> "Violations":
        """From row values per group name ({name: (N, m) or (m,)}) of groups other code evaluated
        (IPOPT's g and x): the same measure as the compiled one, in numpy."""
        groups = tuple(g for g in problem.constraint_groups if g.name in rows)
        vals, sums = [], []
        for g in groups:
            e = row_excess(g, rows[g.name])
            vals.append(e.max(axis=1, initial=0.0))
            sums.append(e.sum(axis=1))
        return cls(groups, np.column_stack(vals), np.column_stack(sums), problem.tolerance)

    # ---- verdicts ----------------------------------------------------------------------------
    def _mask(self, kind=None, prefix=None) -> np.ndarray:
        return np.array([(kind is None or g.kind == kind) and (prefix is None or g.name.startswith(prefix))
                         for g in self.groups], bool)

    def _met(self, mask) -> np.ndarray:
        v = self.values[:, mask]
        return np.all(v <= self.tolerance, axis=1)  # NaN compares False: not met

    @property
    def feasible(self) -> np.ndarray:
        """(N,) bool: every group within the tolerance."""
        return self._met(np.ones(len(self.groups), bool))

    @property
    def kinematic_ok(self) -> np.ndarray:
        """(N,) bool: the point is a posture (closure, reach, joint limits, box)."""
        return self._met(self._mask(KINEMATIC))

    @property
    def contacts_closed(self) -> np.ndarray:
        """(N,) bool: every contact closed within CONTACT_OPEN_M (its torques are a posture's)."""
        v = self.values[:, self._mask(prefix="closure.")]
        return np.all(v <= CONTACT_OPEN_M, axis=1)

    @property
    def worst(self) -> np.ndarray:
        """(N,) the largest group violation (NaN counted as inf)."""
        return np.nan_to_num(self.values, nan=np.inf).max(axis=1)

    def closure_residual(self) -> np.ndarray:
        """(N,) the largest closure row [m or rad]."""
        return np.nan_to_num(self.values[:, self._mask(prefix="closure.")], nan=np.inf).max(axis=1)

    def penalty_parts(self) -> tuple[np.ndarray, np.ndarray]:
        """(V_kinematic, V_load), (N,) each: summed excess of the kinematic and of the load groups,
        groups not evaluated counted 0 (the GA's penalty measures)."""
        s = np.nan_to_num(self.sums, nan=0.0)
        return s[:, self._mask(KINEMATIC)].sum(axis=1), s[:, self._mask(LOAD)].sum(axis=1)

    def unmet(self, i: int = 0) -> list[str]:
        """Names of the groups point i does not meet."""
        return [g.name for g, v in zip(self.groups, self.values[i]) if not v <= self.tolerance]

    def as_dict(self, i: int = 0) -> dict:
        """{group: violation} of point i: None where not evaluated or not a number (a NaN row, a
        statics program that did not solve), so that JSON never holds inf or NaN."""
        return {g.name: (float(v) if np.isfinite(v) else None) for g, v in zip(self.groups, self.values[i])}

    def row(self, i: int) -> "Violations":
        return Violations(self.groups, self.values[i:i + 1], self.sums[i:i + 1], self.tolerance)


def row_excess(group: ConstraintGroup, values) -> np.ndarray:
    """(N, m) excess of row values over the group's bounds (inf where NaN). ``values`` is
    (N, m) or (m,) for all the group's rows, or a pair (values, row indices) for some of them
    (IPOPT keeps only the closure rows its variables move)."""
    index = slice(None)
    if isinstance(values, tuple):
        values, index = values
    r = np.atleast_2d(np.asarray(values, float))
    with np.errstate(invalid="ignore"):
        e = np.maximum(0.0, np.maximum(group.lower[index] - r, r - group.upper[index]))
    e[np.isnan(r)] = np.inf
    return e


def unmet_rows(problem, rows: dict) -> list[str]:
    """'row name (excess)' of every row beyond the tolerance, for rows as in Violations.from_rows
    (one point)."""
    out = []
    for g in problem.constraint_groups:
        if g.name not in rows:
            continue
        values = rows[g.name]
        names = np.array(g.rows)[values[1]] if isinstance(values, tuple) else g.rows
        e = row_excess(g, values)[0]
        out += [f"{nm} ({x:.3g})" for nm, x in zip(names, e) if not x <= problem.tolerance]
    return out


def limb_reached(problem, ev: dict) -> np.ndarray:
    """(N, n_contacts) bool: the planar IK reaches that limb's contact within its joint limits
    and the lateral offset matches (the per-limb split of the kinematic groups, for diagnoses)."""
    tol = problem.tolerance
    margin = np.atleast_2d(ev["reach_margin"])
    lateral = np.atleast_2d(ev["lateral_error_m"])
    excess = np.atleast_2d(ev["limit_excess_rad"])
    return (margin >= -tol) & (np.abs(lateral) <= tol) & (excess <= tol)


def limb_reasons(problem, ev: dict, i: int = 0) -> list[tuple[int, list[str]]]:
    """Per limb k not reached at point i: the reasons, in words (reach, lateral, limits)."""
    tol = problem.tolerance
    out = []
    for k in range(len(problem.robot.contacts)):
        m = float(np.atleast_2d(ev["reach_margin"])[i, k])
        lat = float(np.atleast_2d(ev["lateral_error_m"])[i, k])
        ex = float(np.atleast_2d(ev["limit_excess_rad"])[i, k])
        reasons = []
        if not m >= -tol:
            reasons.append(f"the numerical IK did not close the contact (residual {-m:.4g})"
                           if getattr(problem, "ik_method", "planar") == "numerical"
                           else f"target out of reach (reach margin {m:.4g})")
        if not abs(lat) <= tol:
            reasons.append(f"lateral mismatch {lat:.4g} m")
        if not ex <= tol:
            reasons.append(limit_reason(problem.robot, k, np.atleast_2d(ev["q"])[i], tol) if "q" in ev
                           else f"a joint {np.degrees(ex):.4g} deg past its position limit")
        if reasons:
            out.append((k, reasons))
    return out


def limit_reason(robot, k: int, q: np.ndarray, tol: float) -> str:
    """The joint of contact k's chain furthest past a position limit at the IK's angles q (n,)
    [rad], in words: its name, the angle the IK asks of it, the limit it passes, and by how much."""
    worst = None
    for i in robot.contacts[k].chain:
        lim = robot.joints[i].limits_rad
        if lim is None:
            continue
        over, side = max((lim[0] - q[i], "lower"), (q[i] - lim[1], "upper"))
        if over > tol and (worst is None or over > worst[0]):
            worst = (over, i, side, lim[0] if side == "lower" else lim[1])
    if worst is None:
        return "a joint past its position limit"
    over, i, side, bound = worst
    return (f"joint '{robot.joints[i].name}' asked for {np.degrees(q[i]):.4g} deg, past its {side} limit "
            f"{np.degrees(bound):.4g} deg by {np.degrees(over):.4g} deg")


def torque_within(problem, tau_Nm: np.ndarray) -> np.ndarray:
    """(N, n) bool: |tau_i| / tau_max_i - 1 within the tolerance, per joint (diagnoses)."""
    return np.abs(tau_Nm) / problem.torque_max_Nm - 1.0 <= problem.tolerance


def is_met(problem, violation: float) -> bool:
    """One violation value (a group's, or a worst) within the problem's tolerance."""
    return bool(violation <= problem.tolerance)
