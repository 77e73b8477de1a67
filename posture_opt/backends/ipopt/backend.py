"""The IPOPT backend (through CasADi): the posture problem as one smooth NLP, multi-started.

Variables x = (d, q, s): the design d (the moving pose components, SI), the joint angles
q (n = 18, rad) and the epigraph variables s of the objective's reformulation (smooth.py).
With pose(d) the body pose (the fixed components substituted as numbers), g = sign * F the
smooth objective (sign = +1 to maximize, -1 to minimize):

    minimize    -g(tau(pose(d), q), s)
    subject to  r_kept(pose(d), q) = 0                      the closure groups' rows
                -tau_max <= tau(pose(d), q) <= tau_max      the torque_limits group (scaled to Nm), where declared
                rows(tau, s) >= 0                           epigraph rows of the reformulation
                lower <= d <= upper,  q_lo <= q <= q_hi     design bounds, joint position limits

Closure instead of the analytic IK: the straight-arm singularity (reach margin 0) is an
ordinary point here. The knee and elbow limits fix the IK branch. Every row and bound comes
from the problem's constraint groups (nlp.py, shared with backends/ipopt/equilibrium_nlp.py's NLP): closure rows
(those no variable moves dropped after a check: ``infeasible`` without running IPOPT when one
is off), torque ratios tau / tau_max in [-1, 1], joint limits and the design box as bounds.

The NLP is built once per solve as ``{x, f, g}``, bounds given at call time, and the one
compiled solver is reused for every start: the problem's initial design, then n_starts - 1
seeded designs (``seed`` mod 2^32: seeds.py, any int; run_profile draws one when none is given),
then the profile's ``starts`` (backends/ipopt/starts.py). ``starts_from: sample`` takes the seeded ones
from the best cells of one batched evaluation of a Latin-hypercube sample of the box, spread
``min_distance`` apart, and adds a start on each side of every near-zero |torque| at them (a
ridge of the objective splits the box into basins); ``uniform`` draws them uniformly in the box.
``extra['starts'][k]['origin']`` says where start k came from, ``extra['start_sample']`` what
the sample cost. Its
``optimal`` is a local optimum (``certifies`` is False): reports say so. The profile's
``ipopt`` options are tried by IPOPT itself
first (backends/ipopt/check.py, at load and again at solve): one it refuses is an InputError. Each
start's q is the analytic IK there when it exists, else the IK at the initial design; s starts
at its exact value. IPOPT's return status maps to ours: Solve_Succeeded ->
optimal, Solved_To_Acceptable_Level -> ``acceptable_status`` (feasible by default),
Infeasible_Problem_Detected -> infeasible, anything else (or an exception) -> failed. A failing
start is recorded in ``extra['starts']`` and the others go on; the result is the best start
whose recomputed answer (make_result, from (d, q)) the constraint layer finds feasible. When no start converged, the
best start that stopped at a feasible point anyway (Maximum_Iterations_Exceeded, ...) gives a
``feasible`` result saying so. When no start ends feasible, the message names the constraints
the IK-feasible starts miss (unmet.py, shared with the grid: e.g. a joint whose torque limit
no start meets) before the rows IPOPT's least violating end point misses.
"""

from __future__ import annotations

import math
import time
from typing import Any, Literal

import casadi as ca
import numpy as np
from pydantic import Field, field_validator

from ...config.validation import Strict
from ...errors import InputError
from . import nlp as nlp_mod
from ..base import Profile, make_result, sense_sign, violation_at
from .check import refused_options
from .equilibrium_nlp import build_push_nlp
from .starts import StartPlan, plan_starts
from .nlp import PostureNLP, ipopt_options
from ..registry import profile_error
from .smooth import SmoothOps
from ..unmet import UnmetTally
from ...problem.views import design_dict, named_values

name = "ipopt"
certifies = False  # IPOPT's "optimal" is a local optimum

STATUS_MAP = {"Solve_Succeeded": "optimal", "Infeasible_Problem_Detected": "infeasible"}


class Options(Strict):
    n_starts: int = Field(5, ge=1)  # the initial design + (n_starts - 1) seeded ones
    # where the seeded starts come from (backends/ipopt/starts.py): the best cells of a batched sample,
    # spread over the box, with a start on each side of a near-zero |torque| ("sample"), or
    # uniform draws ("uniform", the rule before issue 11)
    starts_from: Literal["sample", "uniform"] = "uniform"
    sample_size: int = Field(2048, ge=1, le=1_000_000)  # designs in the one batched evaluation
    # where each sampled design costs a convex program (a statics objective: one LP each), fewer
    statics_sample_size: int = Field(128, ge=1, le=1_000_000)
    sample_method: Literal["lhs", "sobol"] = "lhs"  # Latin hypercube (numpy) or scrambled Sobol (scipy, 2^k cut)
    min_distance: float = Field(0.15, ge=0)  # between picked starts, Euclidean in the box normalized to [0, 1]^n
    zero_torque_share: float = Field(0.05, ge=0, lt=1)  # |tau_i| < share * tau_max_i is "near zero": a start each side
    max_side_pairs: int = Field(4, ge=0)  # pairs of side starts at most, per solve
    abs_smoothing_eps: float = Field(1e-6, gt=0)  # eps of |x| ~ sqrt(x^2 + eps^2) [units of x: Nm]
    softmin_temperature: float = Field(1e-3, gt=0)  # only for a min the epigraph cannot take
    print_level: int = Field(0, ge=0, le=12)  # IPOPT's print_level; 0 silences it
    acceptable_status: Literal["optimal", "feasible", "failed"] = "feasible"
    starts: list[list[float]] = Field(default_factory=list)  # extra starts, designs in file units (m, deg)
    ipopt: dict[str, Any] = Field(default_factory=dict)  # passed through as ipopt.<key>

    @field_validator("ipopt")
    @classmethod
    def _finite_numbers(cls, v):
        bad = [k for k, x in v.items() if isinstance(x, float) and not math.isfinite(x)]
        if bad:
            raise ValueError(f"finite numbers for IPOPT's options (found {bad[0]}: {v[bad[0]]})")
        return v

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


def build_nlp(problem, options: Options, profile_file: str = "profile"):
    """The NLP for one problem, bound to its parameter values (nlp.bind): PostureNLP, or a
    message (str) when closure rows no variable moves are off. Compiled once per problem
    family and options (shared by with_params copies)."""
    key = ("torque-nlp", nlp_mod.options_key(options))
    raw = problem.compiled.solver(key, lambda: _compile_nlp(problem, options, profile_file))
    return nlp_mod.bind(raw, problem)


def _compile_nlp(problem, options: Options, profile_file: str) -> PostureNLP:
    t0 = time.perf_counter()
    n = problem.robot.n_joints
    sym = nlp_mod.posture_symbols(problem)
    d, q, p, pose, dq = sym.d, sym.q, sym.p, sym.pose, sym.dq
    closure, closure_names, closure_places = sym.closure, sym.closure_names, sym.closure_places
    tau = problem.fp("torques")(pose, q, p)
    tau_max = ca.DM(problem.torque_max_Nm)
    ops = SmoothOps(options.abs_smoothing_eps, options.softmin_temperature)
    F = problem.objective.kind.expr(tau, tau_max, ops)
    ref = ops.finish(F, sense_sign(problem))
    s = ref.variables
    x = ca.vertcat(dq, s)
    tau_rows, tau_lb, tau_ub, tau_names, tau_places, tau_scale = nlp_mod.torque_rows(problem, tau)
    g = ca.vertcat(closure, tau_rows, ref.rows)
    n_kept, n_rows = closure.shape[0], ref.rows.shape[0]
    lbg = np.concatenate([np.zeros(n_kept), tau_lb, np.zeros(n_rows)])
    ubg = np.concatenate([np.zeros(n_kept), tau_ub, np.full(n_rows, np.inf)])
    row_names = tuple(closure_names + tau_names + [f"epigraph {k}" for k in range(n_rows)])
    row_groups = tuple(closure_places + tau_places + [None] * n_rows)
    row_scale = np.concatenate([np.ones(n_kept), tau_scale, np.ones(n_rows)])
    lbx, ubx = nlp_mod.x_bounds(problem, s.shape[0])
    solver = nlp_mod.compile_nlp("posture_nlp", x, -ref.objective, g, options, profile_file, p)
    init = ca.Function("extra_init", [d, q, p], [ref.variables_init])
    return PostureNLP(solver, problem.n_design, n, s.shape[0], lbx, ubx, lbg, ubg, row_names, row_groups,
                      lambda d0, q0, prob: init(d0, q0, prob.param_values), ca.Function("constraints", [x, p], [g]),
                      tuple(ref.notes), time.perf_counter() - t0, row_scale, sym.constant_rows, sym.constant_names,
                      ca.Function("program", [x, p], [-ref.objective, g]))


def start_designs(problem, options: Options, seed: int, profile: Profile | None = None) -> list[np.ndarray]:
    """The starts' designs (SI): see :func:`start_plan`."""
    return start_plan(problem, options, seed, profile).designs


def start_plan(problem, options: Options, seed: int, profile: Profile | None = None) -> StartPlan:
    """The initial design, the n_starts - 1 seeded starts (``starts_from``: the best spread cells
    of a batched sample and side pairs at near-zero torques, or uniform draws; backends/ipopt/starts.py),
    then the profile's starts, each with its origin.

    Seeded by ``seed`` mod 2^32 (seeds.py), so any int seeds them. A profile start of the wrong
    length is an InputError naming options.starts[i] (file and line from ``profile`` when given)."""
    extra = []
    box = ", ".join(f"{v.name} in [{v.to_file_units(v.lower):g}, {v.to_file_units(v.upper):g}] {v.unit}"
                    for v in problem.design)
    for i, s in enumerate(options.starts):
        d = problem.design_from_file_units(s) if len(s) == problem.n_design else None
        if d is None or not (np.all(np.isfinite(d)) and np.all(d >= problem.lower) and np.all(d <= problem.upper)):
            expected = (f"designs of {problem.n_design} values inside the design box, in file units ({box})")
            if profile is None:
                raise InputError("profile", f"options.starts[{i}]", expected, str(s))
            raise profile_error(profile, ("options", "starts", i), expected, str(s))
        extra.append(d)
    return plan_starts(problem, options, seed, extra)


def _start_q(problem, design, q_fallback):
    ev = problem.evaluate(design)
    return ev["q"] if problem.violations(ev).kinematic_ok[0] else q_fallback


def solve(problem, profile: Profile, seed: int | None):
    t_start = time.perf_counter()
    opts: Options = profile.options
    seed = int(seed)
    pfile = str(profile.path) if profile.path else profile.name
    bad = _refused(opts)  # a profile built in code, or edited since load_profile checked it
    if bad:
        raise profile_error(profile, bad[0], OPTION_EXPECTED, bad[1])
    plan = start_plan(problem, opts, seed, profile)  # a bad start is an InputError before any work
    designs = plan.designs
    statics = bool(problem.statics_objective)  # the wrenches join the NLP: a push, or a balanced torque objective
    if problem.objective is None or (getattr(problem.objective.kind, "expr", None) is None and not statics):
        what = "no objective" if problem.objective is None else f"objective '{problem.objective.name}'"
        return make_result(problem, profile, design=None, status="failed", raw_status="not run",
                           message=f"{what}: the IPOPT backend needs a torque expression (kind.expr) to differentiate",
                           wall_time_s=time.perf_counter() - t_start, evaluations=0, seed=seed)
    # a statics-evaluated objective (the largest push, or a balanced torque objective): the contact wrenches
    # join the NLP (backends/ipopt/equilibrium_nlp.py)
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
        rec = {"start": k, "origin": plan.origins[k], "x0": design_dict(problem, d0)}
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
            from ...errors import caused_by_interrupt

            if caused_by_interrupt(exc):  # Ctrl-C inside IPOPT: the whole solve stops
                raise KeyboardInterrupt from exc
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
            rec["objective"], rec["max_violation"], rec["feasible"] = v["objective"], v["max_violation"], v["feasible"]
            rec["design"] = design_dict(problem, dq[0])
            finals.append((k, status, dq, v, xf))
        records.append(rec)

    ok = [f for f in finals if f[1] in ("optimal", "feasible") and f[3]["feasible"]]
    extra = {"starts": records, "start_sample": plan.sample, "build_time_s": nlp.build_time_s,
             "reformulation": list(nlp.notes),
             "n_variables": int(nlp.lbx.size), "n_constraints": int(nlp.lbg.size),
             "closure_rows_kept": [r for r in nlp.row_names if "." in r]}
    wall = lambda: time.perf_counter() - t_start  # noqa: E731
    if ok:
        best = max(ok, key=lambda f: sign * f[3]["objective"])
        # on a flat optimum (a set) a start at IPOPT's acceptable level can top a converged one by
        # rounding: the converged start within 1e-9 (relative) of the best is the answer
        tie = 1e-9 * max(1.0, abs(best[3]["objective"]))
        converged = [f for f in ok if f[1] == "optimal" and sign * (best[3]["objective"] - f[3]["objective"]) <= tie]
        if converged:
            best = max(converged, key=lambda f: sign * f[3]["objective"])
        k, status, (d, q), v, _ = best
        extra["best_start"] = k
        extra["near_best_starts"] = _near_best(problem, ok, best, sign)
        msg = f"best of {len(ok)}/{len(records)} converged starts (start {k})"
        return make_result(problem, profile, design=d, q=q, status=status, raw_status=records[k]["raw_status"],
                           message=msg, wall_time_s=wall(), evaluations=evaluations, seed=seed, extra=extra)
    stopped = [f for f in finals if f[3]["feasible"]]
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
        why = nlp_mod.nlp_unmet(problem, nlp, xf)
        msg = (f"no start reached a feasible point ({', '.join(sorted(set(raws)))}); "
               + "".join(p + "; " for p in unmet) + f"least violation at start {k}: "
               + ("constraints not met: " + "; ".join(why) if why
                  else f"recomputed violation {v['max_violation']:.3g}"))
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


def _near_best(problem, ok, best, sign, rel_tol=1e-6) -> dict:
    """Converged starts whose objective is within rel_tol * max(1, |F*|) of the best: count, design spread."""
    Fb = best[3]["objective"]
    near = [f for f in ok if sign * (Fb - f[3]["objective"]) <= rel_tol * max(1.0, abs(Fb))]
    D = np.array([problem.design_in_file_units(f[2][0]) for f in near])
    return {"count": len(near), "tolerance": rel_tol * max(1.0, abs(Fb)),
            "min": named_values(problem, D.min(axis=0)), "max": named_values(problem, D.max(axis=0))}
