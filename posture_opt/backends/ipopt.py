"""The IPOPT backend (through CasADi): the posture problem as one smooth NLP, multi-started.

Variables x = (d, q, s): the design d (the moving pose components, SI), the joint angles
q (n = 18, rad) and the epigraph variables s of the objective's reformulation (smooth.py).
With pose(d) the body pose (the fixed components substituted as numbers), g = sign * F the
smooth objective (sign = +1 to maximize, -1 to minimize):

    minimize    -g(tau(pose(d), q), s)
    subject to  r_kept(pose(d), q) = 0                      kinematic closure (problem's ``closure``)
                -tau_max <= tau(pose(d), q) <= tau_max      torque limits (problem's ``torques``), only
                                                            where the problem's constraints declare them
                rows(tau, s) >= 0                           epigraph rows of the reformulation
                lower <= d <= upper,  q_lo <= q <= q_hi     design bounds, joint position limits

Closure instead of the analytic IK: the straight-arm singularity (reach margin 0) is an
ordinary point here. The knee and elbow limits fix the IK branch. Of the 24 closure rows
(6 per contact: position error [m], rotation error), those whose Jacobian row with respect to
(d, q) is structurally zero are constants once the fixed pose is substituted (pitch-only arms
cannot move a palm's y, roll or yaw): they are dropped, after checking their value is ~0
(else no pose meets them: ``infeasible`` without running IPOPT). Keeping them would leave more
equalities than variables (IPOPT: TOO_FEW_DEGREES_OF_FREEDOM). :func:`kept_closure_rows` does
this for both NLPs (this one and ipopt_push.py's), :func:`joint_bounds` gives both their q box.

The NLP is built once per solve as ``{x, f, g}``, bounds given at call time, and the one
compiled solver is reused for every start: the problem's initial design, then n_starts - 1
designs drawn uniformly in the box (numpy Generator seeded by ``seed`` mod 2^32: seeds.py, any
int), then the profile's ``starts``. The profile's ``ipopt`` options are tried by IPOPT itself
first (ipopt_check.py, at load and again at solve): one it refuses is an InputError. Each
start's q is the analytic IK there when it exists, else the IK at the initial design; s starts
at its exact value. IPOPT's return status maps to ours: Solve_Succeeded ->
optimal, Solved_To_Acceptable_Level -> ``acceptable_status`` (feasible by default),
Infeasible_Problem_Detected -> infeasible, anything else (or an exception) -> failed. A failing
start is recorded in ``extra['starts']`` and the others go on; the result is the best start
whose recomputed answer (make_result, from (d, q)) is feasible. When no start converged, the
best start that stopped at a feasible point anyway (Maximum_Iterations_Exceeded, ...) gives a
``feasible`` result saying so. When no start ends feasible, the message names the constraints
the IK-feasible starts miss (unmet.py, shared with the grid: e.g. a joint whose torque limit
no start meets) before the rows IPOPT's least violating end point misses.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass
from typing import Any, Literal

import casadi as ca
import numpy as np
from pydantic import Field, field_validator

from ..config.validate import Strict
from ..config.yamlio import load_yaml
from ..errors import InputError
from .base import FEASIBILITY_TOL, Profile, make_result, sense_sign, violation_at
from .ipopt_check import refused_options
from .ipopt_push import build_push_nlp
from .registry import profile_error
from .seeds import seed_state
from .smooth import SmoothOps
from .unmet import UnmetTally

name = "ipopt"

CLOSURE_COMPONENTS = ("x", "y", "z", "rot_x", "rot_y", "rot_z")
STATUS_MAP = {"Solve_Succeeded": "optimal", "Infeasible_Problem_Detected": "infeasible"}
DEFAULT_IPOPT = {"tol": 1e-10, "constr_viol_tol": 1e-10, "max_iter": 500, "bound_relax_factor": 0.0}
CONSTANT_ROW_TOL = 1e-9  # a dropped closure row's constant value tolerated [m, rad]


class Options(Strict):
    n_starts: int = Field(5, ge=1)  # the initial design + (n_starts - 1) seeded ones
    seed: int = 0  # used when solve() gets seed=None; any int (taken mod 2^32)
    abs_smoothing_eps: float = Field(1e-6, gt=0)  # eps of |x| ~ sqrt(x^2 + eps^2) [units of x: Nm]
    softmin_temperature: float = Field(1e-3, gt=0)  # only for a min the epigraph cannot take
    print_level: int = Field(0, ge=0, le=12)  # IPOPT's print_level; 0 silences it
    acceptable_status: Literal["optimal", "feasible", "failed"] = "feasible"
    starts: list[list[float]] = Field(default_factory=list)  # extra starts, designs in file units (m, deg)
    ipopt: dict[str, Any] = Field(default_factory=dict)  # passed through as ipopt.<key>

    @field_validator("starts")
    @classmethod
    def _one_length(cls, v):
        # their length against the problem's design variables is checked at solve time (start_designs)
        if v and (not v[0] or any(len(s) != len(v[0]) for s in v)):
            raise ValueError(f"designs of one length, one value per design variable (found {v})")
        return v


OPTION_EXPECTED = "an option IPOPT knows, with a value it accepts"


def _refused(options: Options) -> tuple[tuple, str] | None:
    """(key path, IPOPT's reason) of the first ``ipopt`` option IPOPT refuses, or None."""
    bad = refused_options(options.ipopt, lambda d: ipopt_options(options.model_copy(update={"ipopt": d})))
    if not bad:
        return None
    key, why = bad[0]
    return ("options", "ipopt") + ((key,) if key else ()), why


def check_options(options: Options, doc) -> None:
    """load_profile's hook (so also ``posture-opt validate``): IPOPT's own check of ``ipopt``."""
    bad = _refused(options)
    if bad:
        raise doc.error(bad[0], OPTION_EXPECTED, bad[1])


def available() -> bool:
    try:
        return bool(ca.has_nlpsol("ipopt"))
    except Exception:  # noqa: BLE001 - a broken casadi install means "not available"
        return False


@dataclass(frozen=True)
class PostureNLP:
    """The compiled NLP and its bounds; x = (d, q, s)."""

    solver: ca.Function
    n_design: int
    n_q: int
    n_extra: int
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    row_names: tuple  # one name per g row: closure 'r_palm.z', torque 'tau r_knee_pitch', 'epigraph k'
    extra_init: ca.Function  # (d, q) -> exact start value of s
    constraints: ca.Function  # x -> g
    notes: tuple
    build_time_s: float


def ipopt_options(options: Options) -> dict:
    opts = dict(DEFAULT_IPOPT)
    opts["print_level"] = options.print_level
    opts.update(options.ipopt)
    out = {f"ipopt.{k}": v for k, v in opts.items()}
    out["ipopt.sb"] = "yes"  # no banner
    out["print_time"] = options.print_level > 0
    out["show_eval_warnings"] = options.print_level > 0  # NaN warnings of a bad start: recorded, not printed
    return out


class ClosureUnmet(Exception):
    """A closure row no design variable or joint moves is off its target: no pose meets it."""


def kept_closure_rows(problem, pose, q, dq) -> tuple[ca.SX, list[str]]:
    """The closure rows r(pose(d), q) that (d, q) move, and their names ('r_palm.z', ...).

    A row whose Jacobian with respect to dq = (d, q) is structurally zero is a constant once
    the fixed pose components are substituted: it is dropped after checking that its value
    (at dq = 0, any point would do) is within CONSTANT_ROW_TOL; otherwise ClosureUnmet, whose
    message names each such row and its value."""
    closure = problem.f("closure")(pose, q)
    names = [f"{c.name}.{comp}" for c in problem.robot.contacts for comp in CLOSURE_COMPONENTS]
    moving = sorted(set(ca.jacobian(closure, dq).sparsity().get_triplet()[0]))
    fixed_rows = [i for i in range(closure.shape[0]) if i not in moving]
    if fixed_rows:
        const = np.array(ca.Function("c", [dq], [closure[fixed_rows]])(np.zeros(dq.shape[0]))).ravel()
        off = [f"{names[i]} = {c:.4g}" for i, c in zip(fixed_rows, const) if abs(c) > CONSTANT_ROW_TOL]
        if off:
            raise ClosureUnmet("closure rows that no design variable or joint moves are not met: " + ", ".join(off)
                               + " (the fixed pose components cannot reach these targets)")
    return closure[moving], [names[i] for i in moving]


def joint_bounds(problem) -> tuple[np.ndarray, np.ndarray]:
    """(q_lo, q_hi) [rad] per joint, robot order; +-inf where the robot file gives no limits."""
    joints = problem.robot.joints
    return (np.array([j.limits_rad[0] if j.limits_rad else -np.inf for j in joints]),
            np.array([j.limits_rad[1] if j.limits_rad else np.inf for j in joints]))


def torque_rows(problem, tau) -> tuple:
    """The torque-limit rows -tau_max <= tau <= tau_max: (rows, lower, upper, names), or no
    rows at all where the problem's ``constraints`` do not declare ``torque_limits``."""
    if "torque_limits" not in problem.constraints:
        return ca.SX(0, 1), np.zeros(0), np.zeros(0), []
    tmax = problem.torque_max_Nm
    return tau, -tmax, tmax, [f"tau {j.name}" for j in problem.robot.joints]


def build_nlp(problem, options: Options, profile_file: str = "profile"):
    """The NLP for one problem. Returns PostureNLP, or a message (str) when dropped closure rows are off."""
    t0 = time.perf_counter()
    n = problem.robot.n_joints
    d = ca.SX.sym("design", problem.n_design)
    q = ca.SX.sym("q", n)
    pose = problem.pose_expr(d)
    dq = ca.vertcat(d, q)

    try:
        closure, closure_names = kept_closure_rows(problem, pose, q, dq)
    except ClosureUnmet as exc:
        return str(exc)

    tau = problem.f("torques")(pose, q)
    tau_max = ca.DM(problem.torque_max_Nm)
    ops = SmoothOps(options.abs_smoothing_eps, options.softmin_temperature)
    F = problem.objective.kind.expr(tau, tau_max, ops)
    ref = ops.finish(F, sense_sign(problem))
    s = ref.variables
    x = ca.vertcat(dq, s)
    tau_rows, tau_lb, tau_ub, tau_names = torque_rows(problem, tau)
    g = ca.vertcat(closure, tau_rows, ref.rows)
    n_kept, n_rows = closure.shape[0], ref.rows.shape[0]
    lbg = np.concatenate([np.zeros(n_kept), tau_lb, np.zeros(n_rows)])
    ubg = np.concatenate([np.zeros(n_kept), tau_ub, np.full(n_rows, np.inf)])
    row_names = tuple(closure_names + tau_names + [f"epigraph {k}" for k in range(n_rows)])

    q_lo, q_hi = joint_bounds(problem)
    lbx = np.concatenate([problem.lower, q_lo, np.full(s.shape[0], -np.inf)])
    ubx = np.concatenate([problem.upper, q_hi, np.full(s.shape[0], np.inf)])
    try:
        solver = ca.nlpsol("posture_nlp", "ipopt", {"x": x, "f": -ref.objective, "g": g},
                           ipopt_options(options))
    except RuntimeError as exc:
        raise _option_error(profile_file, str(exc)) from None
    extra_init = ca.Function("extra_init", [d, q], [ref.variables_init])
    return PostureNLP(solver, problem.n_design, n, s.shape[0], lbx, ubx, lbg, ubg, row_names, extra_init,
                      ca.Function("constraints", [x], [g]), tuple(ref.notes), time.perf_counter() - t0)


def _option_error(profile_file: str, text: str) -> InputError:
    """An IPOPT option CasADi refused, as an InputError naming the key (and its line, if known)."""
    last = text.strip().splitlines()[-1].split(": ", 1)[-1] if text.strip() else text
    m = re.search(r"No such IPOPT option: (\S+)", text)
    key = ("options", "ipopt", m.group(1)) if m else ("options", "ipopt")
    line = None
    try:
        line = load_yaml(profile_file).line(key)
    except Exception:  # noqa: BLE001 - no file (a Profile built in code): no line number
        pass
    return InputError(profile_file, ".".join(key), "an option IPOPT knows, of the right type", last, line)


def start_designs(problem, options: Options, seed: int, profile: Profile | None = None) -> list[np.ndarray]:
    """The initial design, (n_starts - 1) uniform draws in the box, then the profile's starts (SI).

    The draws come from numpy's default_rng(seed mod 2^32) (seeds.py), so any int seeds them.
    A profile start of the wrong length is an InputError naming options.starts[i] (file and
    line from ``profile`` when given)."""
    rng = np.random.default_rng(seed_state(seed))
    lo, hi = problem.lower, problem.upper
    starts = [problem.initial_design]
    starts += [lo + rng.random(problem.n_design) * (hi - lo) for _ in range(options.n_starts - 1)]
    for i, s in enumerate(options.starts):
        if len(s) != problem.n_design:
            expected = (f"designs of {problem.n_design} values, in file units "
                        f"({', '.join(f'{v.name} [{v.unit}]' for v in problem.design)})")
            if profile is None:
                raise InputError("profile", f"options.starts[{i}]", expected, str(s))
            raise profile_error(profile, ("options", "starts", i), expected, str(s))
        starts.append(np.array([math.radians(x) if v.unit == "deg" else x for v, x in zip(problem.design, s)]))
    return starts


def _start_q(problem, design, q_fallback):
    ev = problem.evaluate(design)
    return ev["q"] if np.all(np.isfinite(ev["q"])) and ev["ik_violation"][0] == 0 else q_fallback


def _violated(nlp: PostureNLP, xf, tol=1e-6) -> list[str]:
    gv = np.array(nlp.constraints(xf)).ravel()
    excess = np.maximum(nlp.lbg - gv, gv - nlp.ubg)
    return [f"{nm} ({e:.3g})" for nm, e in zip(nlp.row_names, excess) if e > tol]


def solve(problem, profile: Profile, seed: int | None):
    t_start = time.perf_counter()
    opts: Options = profile.options
    seed = opts.seed if seed is None else int(seed)
    pfile = str(profile.path) if profile.path else profile.name
    bad = _refused(opts)  # a profile built in code, or edited since load_profile checked it
    if bad:
        raise profile_error(profile, bad[0], OPTION_EXPECTED, bad[1])
    designs = start_designs(problem, opts, seed, profile)  # a bad start is an InputError before any work
    statics = problem.objective is not None and getattr(problem.objective.kind, "statics", False)
    if problem.objective is None or (getattr(problem.objective.kind, "expr", None) is None and not statics):
        what = "no objective" if problem.objective is None else f"objective '{problem.objective.name}'"
        return make_result(problem, profile, design=None, status="failed", raw_status="not run",
                           message=f"{what}: the IPOPT backend needs a torque expression (kind.expr) to differentiate",
                           wall_time_s=time.perf_counter() - t_start, evaluations=0, seed=seed)
    # a statics objective (max_push_force): the contact wrenches join the NLP (ipopt_push.py)
    nlp = build_push_nlp(problem, opts, pfile) if statics else build_nlp(problem, opts, pfile)
    if isinstance(nlp, str):
        return make_result(problem, profile, design=None, status="infeasible", raw_status="not run",
                           message=nlp, wall_time_s=time.perf_counter() - t_start, evaluations=0, seed=seed)

    sign = sense_sign(problem)
    q_init = _start_q(problem, problem.initial_design, problem.evaluate(problem.initial_design)["q"])
    q_init = np.clip(q_init, nlp.lbx[nlp.n_design:nlp.n_design + nlp.n_q], nlp.ubx[nlp.n_design:nlp.n_design + nlp.n_q])
    records, finals = [], []
    evaluations = 0
    for k, d0 in enumerate(designs):
        rec = {"start": k, "x0": _design_file_units(problem, d0)}
        t0 = time.perf_counter()
        try:
            q0 = np.clip(_start_q(problem, d0, q_init), nlp.lbx[nlp.n_design:nlp.n_design + nlp.n_q],
                         nlp.ubx[nlp.n_design:nlp.n_design + nlp.n_q])
            s0 = np.array(nlp.extra_init(d0, q0)).ravel()
            x0 = np.concatenate([d0, q0, s0])
            sol = nlp.solver(x0=x0, lbx=nlp.lbx, ubx=nlp.ubx, lbg=nlp.lbg, ubg=nlp.ubg)
            st = nlp.solver.stats()
            raw = st.get("return_status", "unknown")
            rec["iterations"] = int(st.get("iter_count", 0))
            evaluations += int(st.get("n_call_nlp_f", rec["iterations"]))
            xf = np.array(sol["x"]).ravel()
        except Exception as exc:  # noqa: BLE001 - one start's failure must not end the multi-start
            raw, xf = f"exception: {str(exc).strip()[-200:]}", None
            rec["iterations"] = 0
        rec["time_s"] = time.perf_counter() - t0
        rec["raw_status"] = raw
        status = STATUS_MAP.get(raw, opts.acceptable_status if raw == "Solved_To_Acceptable_Level" else "failed")
        rec["status"], rec["objective"], rec["max_violation"] = status, None, math.inf
        if xf is not None and np.all(np.isfinite(xf)):
            xf = np.clip(xf, nlp.lbx, nlp.ubx)  # bound_relax_factor 0 keeps it inside; clip guards roundoff
            dq = (xf[:nlp.n_design], xf[nlp.n_design:nlp.n_design + nlp.n_q])
            v = violation_at(problem, *dq)
            rec["objective"], rec["max_violation"] = v["objective"], v["max_violation"]
            rec["design"] = _design_file_units(problem, dq[0])
            finals.append((k, status, dq, v, xf))
        records.append(rec)

    ok = [f for f in finals if f[1] in ("optimal", "feasible") and f[3]["max_violation"] <= FEASIBILITY_TOL]
    extra = {"starts": records, "build_time_s": nlp.build_time_s, "reformulation": list(nlp.notes),
             "n_variables": int(nlp.lbx.size), "n_constraints": int(nlp.lbg.size),
             "closure_rows_kept": [r for r in nlp.row_names if "." in r]}
    wall = lambda: time.perf_counter() - t_start  # noqa: E731
    if ok:
        best = max(ok, key=lambda f: sign * f[3]["objective"])
        k, status, (d, q), v, _ = best
        extra["best_start"] = k
        extra["near_best_starts"] = _near_best(problem, ok, best, sign)
        msg = f"best of {len(ok)}/{len(records)} converged starts (start {k})"
        return make_result(problem, profile, design=d, q=q, status=status, raw_status=records[k]["raw_status"],
                           message=msg, wall_time_s=wall(), evaluations=evaluations, seed=seed, extra=extra)
    stopped = [f for f in finals if f[3]["max_violation"] <= FEASIBILITY_TOL]
    if stopped:  # no start converged, but some stopped (iteration limit, ...) at a feasible point
        best = max(stopped, key=lambda f: sign * f[3]["objective"])
        k, _, (d, q), v, _ = best
        extra["best_start"] = k
        extra["near_best_starts"] = _near_best(problem, stopped, best, sign)
        raw = records[k]["raw_status"]
        msg = (f"stopped: {raw} at a feasible point; best feasible start {k} "
               f"({len(stopped)}/{len(records)} starts ended feasible, none converged)")
        return make_result(problem, profile, design=d, q=q, status="feasible", raw_status=raw, message=msg,
                           wall_time_s=wall(), evaluations=evaluations, seed=seed, extra=extra)
    raws = [r["raw_status"] for r in records]
    status = "infeasible" if any(r["status"] == "infeasible" for r in records) else "failed"
    unmet = _unmet_at_starts(problem, designs)
    extra["unmet_at_starts"] = unmet
    if finals:
        k, _, (d, q), v, xf = min(finals, key=lambda f: f[3]["max_violation"])
        why = _violated(nlp, xf)
        msg = (f"no start reached a feasible point ({', '.join(sorted(set(raws)))}); "
               + "".join(p + "; " for p in unmet) + f"least violation at start {k}: "
               + ("constraints not met: " + "; ".join(why) if why else f"recomputed violation {v['max_violation']:.3g}"))
        return make_result(problem, profile, design=d, q=q, status=status, raw_status=records[k]["raw_status"],
                           message=msg, wall_time_s=wall(), evaluations=evaluations, seed=seed, extra=extra)
    return make_result(problem, profile, design=None, status="failed", raw_status=raws[0],
                       message="no start returned an iterate: " + "; ".join(sorted(set(raws)) + unmet),
                       wall_time_s=wall(), evaluations=evaluations, seed=seed, extra=extra)


def _unmet_at_starts(problem, designs) -> list[str]:
    """The IK and torque-limit constraints no start design meets (unmet.py), one phrase each."""
    tally = UnmetTally(problem)
    tally.add(problem.evaluate_batch(np.array(designs)))
    return tally.parts("starts")


def _design_file_units(problem, design) -> dict:
    return {v.report_name: v.to_file_units(x) for v, x in zip(problem.design, design)}


def _near_best(problem, ok, best, sign, rel_tol=1e-6) -> dict:
    """Converged starts whose objective is within rel_tol * max(1, |F*|) of the best: count, design spread."""
    Fb = best[3]["objective"]
    near = [f for f in ok if sign * (Fb - f[3]["objective"]) <= rel_tol * max(1.0, abs(Fb))]
    D = np.array([[v.to_file_units(x) for v, x in zip(problem.design, f[2][0])] for f in near])
    return {"count": len(near), "tolerance": rel_tol * max(1.0, abs(Fb)),
            "min": _design_file_units_named(problem, D.min(axis=0)),
            "max": _design_file_units_named(problem, D.max(axis=0))}


def _design_file_units_named(problem, values) -> dict:
    return {v.report_name: float(x) for v, x in zip(problem.design, values)}
