"""The trajectory at every time step: poses, IK joint angles, exact joint velocities, torques.

With the design path X(t) = X_B + s(t) (X_T - X_B) (profiles.py) and pose p(t) = pose_of(X(t)):

    q(t)     = IK(p(t))                                 the problem's ``ik`` Function
    q'(t)    = (dq/dp)(p(t)) p'(t),  p'(t) = s'(t) (p_T - p_B)     exact: dq/dp is CasADi's
               Jacobian of the ``ik`` output, built once by calling ``ik`` on an SX symbol
    tau(t)   = torques(p(t), q(t))  [Nm] under the problem's fixed forces; the four metrics
    r(t)     = closure(p(t), q(t))  residual of every contact (position m, rotation rad)

All steps go through one mapped call per Function. A step is marked when the IK cannot reach a
limb (``posture_opt.problem.views.unreachable_limbs``, the one test: a reach margin below minus the problem's tolerance,
a lateral mismatch, a joint past its position limit) or a torque passes its limit
|tau_i| > tau_max_i; ``issues`` names the time, limb or joint and value.
At an unreachable step q is the IK's clamped answer (its limb misses the contact: the closure
residual shows by how much), the torques are those of that q, and q_dot is NaN.
At a reachable step where a limb is exactly straight (|reach margin| within the tolerance, as at case
3's optimum) dq/dp is infinite (or, on the clamped side of the acos, a spurious 0) while p' may
vanish, and the product is undefined: there that limb's joints take the
one-sided limit, the difference quotient of the exact IK angles over a short h (>= 1e-7 T, see
``_one_sided_q_dot``) towards the inside of the time interval (the elbow of a straight-line
approach arrives at the singular posture with a finite, non-zero speed, which this shows rather than hides).

Via points (``via=``, the paper's eq. 9): the path is ``via.ViaPath``, a cubic spline in the design
space through start, via points and target, timed by its arc length, X(t) = C(lam(s(t))) and
X'(t) = (dX/ds) s'(t), continuous at the via points; the samples are the time grid with each via
point's time t_k (s(t_k) = its share of the arc length) put in (replacing a grid time within
VIA_SNAP of a step). A spline may bulge past the design bounds between the points: such a step is
marked ``design_bounds:<variable>``. Without via points the straight line above, as it always was.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from ..problem.constraints import is_met, torque_within
from ..problem.views import unreachable_limbs
from .profiles import VelocityProfile, time_grid, time_of_progress

SNAPSHOT_EVERY_S = 0.8  # the paper's Fig. 11: every 4 steps of 0.2 s
VIA_SNAP = 1e-6  # share of dt: a grid time this close to a via point's time becomes that time


@dataclass(frozen=True)
class Trajectory:
    """Arrays have one row a time step (N rows); SI units (m, rad, s, Nm)."""

    problem: str
    profile: VelocityProfile
    t_s: np.ndarray  # (N,)
    s: np.ndarray  # (N,) progress in [0, 1]
    ds_dt: np.ndarray  # (N,) [1/s]
    d2s_dt2: np.ndarray  # (N,) [1/s^2]
    design: np.ndarray  # (N, n_design) SI
    pose: np.ndarray  # (N, 6) m, rad
    pose_dot: np.ndarray  # (N, 6) m/s, rad/s
    path_length_m: float  # L, the (x, y, z) distance start -> target (eq. 8)
    distance_m: np.ndarray  # (N,) s L
    speed_m_s: np.ndarray  # (N,) s' L
    q: np.ndarray  # (N, n_joints) rad
    q_dot: np.ndarray  # (N, n_joints) rad/s; NaN at unreachable steps
    tau_Nm: np.ndarray  # (N, n_joints)
    metrics: np.ndarray  # (N, 4), METRIC_NAMES order
    closure_max: np.ndarray  # (N,) max |residual| over every contact [m, rad]
    status: tuple  # (N,) "ok" or the step's problems, e.g. "unreachable:right_arm;torque_limit:r_knee_pitch"
    issues: tuple = field(default_factory=tuple)  # dicts: time_s, kind, limb, joint, value, limit, message
    via_design: np.ndarray | None = None  # (m, n_design) SI, the via points (None: the straight line)
    via_steps: tuple = ()  # (m,) the step of each via point (t_s[via_steps[k]] is its time)
    path: object = None  # the via.ViaPath (None: the straight line)

    @property
    def ok(self) -> bool:
        return not self.issues

    @property
    def ok_steps(self) -> np.ndarray:
        return np.array([s == "ok" for s in self.status])

    @property
    def n_steps(self) -> int:
        return len(self.t_s)

    def snapshot_indices(self, every_s: float = SNAPSHOT_EVERY_S) -> list[int]:
        """Steps nearest to 0, every_s, 2 every_s, ... <= T (the last step always included)."""
        T = self.t_s[-1]
        marks = every_s * np.arange(int(math.floor(T / every_s + 1e-9)) + 1)
        idx = sorted({int(np.argmin(np.abs(self.t_s - m))) for m in marks} | {self.n_steps - 1})
        return idx


def ik_velocity_function(problem) -> ca.Function:
    """``ik_dot(pose, pose_dot, q_design, q_design_dot) -> (q, q_dot)``: q_dot = (dq/dpose) pose_dot
    + (dq/dq_design) q_design_dot, by CasADi AD (q_design: the designed joint angles, joints.design;
    a designed joint moves from its initial to its target value as the design path does)."""
    pose = ca.SX.sym("pose", 6)
    pose_dot = ca.SX.sym("pose_dot", 6)
    nj = len(problem.joint_design)
    qd, qd_dot = ca.SX.sym("q_design", nj), ca.SX.sym("q_design_dot", nj)
    q = problem.f("ik")(pose, qd)[0]
    q_dot = ca.mtimes(ca.jacobian(q, pose), pose_dot) + (ca.mtimes(ca.jacobian(q, qd), qd_dot) if nj else 0)
    return ca.Function("ik_dot", [pose, pose_dot, qd, qd_dot], [q, q_dot],
                       ["pose", "pose_dot", "q_design", "q_design_dot"], ["q", "q_dot"])


ONE_SIDED_MIN_DS = 1e-8  # the one-sided quotient moves s by at least this (about the rounding of a straight limb)


def _one_sided_q_dot(problem, profile, design_of_s, t_k, q_k) -> np.ndarray:
    """The limit of q'(t) at a singular step, from the exact IK at t_k -/+ h (see the module doc).

    h starts at 1e-7 T and grows tenfold (to 1e-2 T at most) until |s(t_k + h) - s(t_k)| >=
    ONE_SIDED_MIN_DS: where s' = 0 (the ends of the trapezoid and quintic) s moves only by O(h^2),
    and a shorter h would stay within the rounding of the straight limb (margins within the tolerance),
    where the angles do not move at all.

    Near the singular posture the straight limb's angle goes as sqrt(delta s) (acos(1 - x) ~
    sqrt(2 x)), so the limit depends on how s leaves the step: finite where s' = 0 and s'' != 0
    (the trapezoid's ends: delta s ~ tau^2), 0 where s' = s'' = 0 (the quintic's ends: ~ tau^3,
    returned exactly), infinite where s' != 0 (the linear profile's ends, or mid-path), where the
    quotient is only a large finite stand-in.
    """
    T = profile.duration_s
    tk = np.array([t_k])
    if abs(float(profile.ds_dt(tk)[0])) * T < 1e-12 and abs(float(profile.d2s_dt2(tk)[0])) * T**2 < 1e-12:
        return np.zeros_like(q_k)
    sign = -1.0 if t_k > T / 2 else 1.0
    s_k = float(profile.s(np.array([t_k]))[0])
    h = 1e-7 * T
    while True:
        s_h = float(profile.s(np.array([t_k + sign * h]))[0])
        if abs(s_h - s_k) >= ONE_SIDED_MIN_DS or h >= 1e-2 * T:
            break
        h *= 10.0
    q_h = problem.evaluate(design_of_s(s_h))["q"]
    return (q_h - q_k) / (sign * h)


def plan_trajectory(problem, target_design, profile: VelocityProfile, dt_s: float, start_design=None,
                    via=None) -> Trajectory:
    """Sample the trajectory start -> target every dt_s (and at the end, and at each via point).

    target_design, start_design: (n_design,) SI; the start defaults to the problem's initial
    design. via: (m, n_design) SI via points in order, or None / empty for the straight line.
    Raises InputError for a bad time step (time_grid) or via points with no arc-length timing.
    """
    t = time_grid(profile.duration_s, dt_s)
    start = problem.initial_design if start_design is None else np.asarray(start_design, float)
    target = np.asarray(target_design, float)
    via = None if via is None or len(via) == 0 else np.atleast_2d(np.asarray(via, float))
    if via is not None:
        return _plan_via(problem, start, target, via, profile, t, float(dt_s))
    s, sd, sdd = profile.s(t), profile.ds_dt(t), profile.d2s_dt2(t)
    s[0], s[-1] = 0.0, 1.0  # the ends exactly, whatever the rounding of the profile's formula
    design = start[None, :] + s[:, None] * (target - start)[None, :]
    design[0], design[-1] = start, target
    pose_B, pose_T = problem.pose_of(start), problem.pose_of(target)
    pose = np.array([problem.pose_of(d) for d in design])
    pose_dot = sd[:, None] * (pose_T - pose_B)[None, :]
    L = float(np.linalg.norm(pose_T[:3] - pose_B[:3]))
    design_dot = sd[:, None] * (target - start)[None, :]
    return _sample(problem, profile, t, s, sd, sdd, design, pose, pose_dot, L,
                   lambda s_h: start + s_h * (target - start), design_dot)


def _plan_via(problem, start, target, via, profile, t, dt_s) -> Trajectory:
    from .via import ViaPath

    names = [v.report_name for v in problem.design]
    position = [k for k, v in enumerate(problem.design) if v.joint is None and v.index < 3]
    path = ViaPath(np.vstack([start, via, target]), position, names)
    t = np.array(t, float)
    via_steps = []
    for s_k in path.knot_progress[1:-1]:
        t_k = time_of_progress(profile, float(s_k))
        near = int(np.argmin(np.abs(t - t_k)))
        if abs(t[near] - t_k) <= VIA_SNAP * dt_s and 0 < near < len(t) - 1:
            t[near] = t_k
        else:
            t = np.sort(np.append(t, t_k))
        via_steps.append(t_k)
    via_steps = tuple(int(np.flatnonzero(t == t_k)[0]) for t_k in via_steps)
    s, sd, sdd = profile.s(t), profile.ds_dt(t), profile.d2s_dt2(t)
    s[0], s[-1] = 0.0, 1.0
    design = path.design(s)
    design[0], design[-1] = start, target
    design_dot = sd[:, None] * path.design_rate(s)
    pose = np.array([problem.pose_of(d) for d in design])
    pose_dot = np.zeros_like(pose)
    for k, v in enumerate(problem.design):
        if v.joint is None:  # a designed joint's rate enters the IK's q_design_dot (_sample)
            pose_dot[:, v.index] = design_dot[:, k]

    def design_of_s(s_h):
        return path.design(np.array([s_h]))[0]

    traj = _sample(problem, profile, t, s, sd, sdd, design, pose, pose_dot, path.length_m, design_of_s, design_dot)
    status, issues = list(traj.status), list(traj.issues)
    lo, hi = problem.lower, problem.upper
    for k in range(len(t)):  # a spline may bulge past the box between the points
        for i, v in enumerate(problem.design):
            excess = max(lo[i] - design[k, i], design[k, i] - hi[i])
            if excess > problem.tolerance:
                bound = lo[i] if design[k, i] < lo[i] else hi[i]
                status[k] = ("" if status[k] == "ok" else status[k] + ";") + f"design_bounds:{v.name}"
                issues.append({"time_s": float(t[k]), "kind": "design_bounds", "limb": None, "joint": None,
                               "value": v.to_file_units(design[k, i]), "limit": v.to_file_units(bound),
                               "message": f"t = {t[k]:.3f} s: {v.report_name} = {v.to_file_units(design[k, i]):.6g} "
                                          f"{v.unit} outside its bounds [{v.to_file_units(lo[i]):g}, "
                                          f"{v.to_file_units(hi[i]):g}] (the curve through the via points "
                                          f"bulges past them)"})
    issues.sort(key=lambda x: x["time_s"])
    return replace(traj, status=tuple(status), issues=tuple(issues), via_design=np.array(via),
                   via_steps=via_steps, path=path)


def _sample(problem, profile, t, s, sd, sdd, design, pose, pose_dot, L, design_of_s, design_dot) -> Trajectory:
    """IK, exact joint velocities, torques, closure and the step marks at the sampled poses."""
    n = len(t)
    ev = problem.evaluate_batch(design)
    q_fn = ik_velocity_function(problem).map(n)
    jd = list(problem.joint_design)
    q, q_dot = (np.array(a).T for a in q_fn(pose.T, pose_dot.T, design[:, jd].T, design_dot[:, jd].T))
    closure = np.array(problem.f("closure").map(n)(pose.T, q.T)).T
    closure_max = np.max(np.abs(closure), axis=1)

    status, issues = [], []
    tau_max = problem.torque_max_Nm
    limits_declared = "torque_limits" in problem.constraints  # the problem's constraints decide
    robot = problem.robot
    for k in range(n):
        marks = []
        row = {key: ev[key][k] for key in ("reach_margin", "lateral_error_m", "limit_excess_rad")} | {"q": q[k]}
        for u in unreachable_limbs(problem, row):
            marks.append(f"unreachable:{u['limb']}")
            margin = float(row["reach_margin"][[c.name for c in robot.contacts].index(u["contact"])])
            issues.append({"time_s": float(t[k]), "kind": "unreachable", "limb": u["limb"], "joint": None,
                           "value": margin, "limit": -problem.tolerance,
                           "message": f"t = {t[k]:.3f} s: IK cannot reach {u['limb']} ({u['contact']}): {u['reason']}"})
        reachable = not marks
        within = torque_within(problem, ev["tau_Nm"][k][None, :])[0]
        for i in np.flatnonzero(~within) if reachable and limits_declared else []:
            j = robot.joints[i]
            marks.append(f"torque_limit:{j.name}")
            issues.append({"time_s": float(t[k]), "kind": "torque_limit", "limb": robot.limb_of_joint(i),
                           "joint": j.name, "value": float(ev["tau_Nm"][k][i]), "limit": float(tau_max[i]),
                           "message": f"t = {t[k]:.3f} s: joint {j.number} {j.name} torque {ev['tau_Nm'][k][i]:.4f} Nm "
                                      f"exceeds its limit {tau_max[i]:g} Nm"})
        status.append(";".join(marks) if marks else "ok")
        if not reachable:  # dq/dpose does not exist where the IK clamps: no joint velocity
            q_dot[k] = np.nan
        else:  # a straight limb (|margin| within the tolerance): its joints take the one-sided limit
            singular = {i for c, m in zip(robot.contacts, row["reach_margin"]) if is_met(problem, abs(m))
                        for i in c.chain} if getattr(problem, "ik_method", "planar") == "planar" else set()
            singular |= {int(i) for i in np.flatnonzero(~np.isfinite(q_dot[k]))}
            if singular:
                idx = sorted(singular)
                q_dot[k][idx] = _one_sided_q_dot(problem, profile, design_of_s, t[k], q[k])[idx]
    return Trajectory(problem.name, profile, t, s, sd, sdd, design, pose, pose_dot, L, s * L, sd * L, ev["q"], q_dot,
                      ev["tau_Nm"], ev["metrics"], closure_max, tuple(status), tuple(issues))
