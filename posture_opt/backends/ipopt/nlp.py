"""What every IPOPT NLP of a posture problem shares: its rows and bounds from the constraint layer.

The problem's constraint groups (posture_opt/problem/constraints.py) give the NLP over x = (d, q, s)
(s: the backend's own extra variables: epigraph variables, or the contact wrenches):

    closure.<c>     g rows as they stand, = 0, except the rows no variable moves (below)
    torque_limits   g rows tau_i in [-tau_max_i, tau_max_i] [Nm]: the group's ratio rows times
                    tau_max (IPOPT's scaling of them; the verdict divides it out again)
    joint_limits    bounds on q (lbx, ubx); a locked joint has lbx = ubx = its value
    design joints   a designed joint angle (joints.design): the row q_j - d_k = 0 among the
                    closure rows (no group's: the backend's own), so q_j is its design variable
    design_bounds   bounds on d
    ik_reach        left out: closure implies it (problem/constraints.py)
    statics         the statics program's rows over the wrenches (backends/ipopt/equilibrium_nlp.py)

Of the 6 closure rows per contact, a row whose Jacobian with respect to (d, q) is
structurally zero is a constant once the fixed pose is substituted (pitch-only arms cannot
move a palm's y, roll or yaw): it is dropped after checking its value is within the problem's
tolerance at the problem's parameter values (else no pose meets it). Keeping it would leave more equalities
than variables (IPOPT: TOO_FEW_DEGREES_OF_FREEDOM).

Parameters (problem/params.py) are the NLP's ``p``: one compiled solver serves every parameter value
(``Compiled.solver``); :func:`bind` gives it one problem's values and bounds, and
checks that problem's constant closure rows (:func:`constant_rows_unmet`).

``PostureNLP.row_groups`` says which group and row each g row is and ``row_scale`` by what
factor it is the group's row, so that the layer's verdict can be read from IPOPT's own g and x
(:func:`nlp_violations`): the same verdict as the compiled ``evaluate`` Functions give.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ...config.yamlio import load_yaml
from ...problem.constraints import Violations, limited_joint_indices, row_excess, unmet_rows
from ...errors import InputError

DEFAULT_IPOPT = {"tol": 1e-10, "constr_viol_tol": 1e-10, "max_iter": 500, "bound_relax_factor": 0.0}
STATICS = "statics"  # the group whose NLP rows are the statics program's (normalized by the weight)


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
    row_groups: tuple  # per g row: (group name, row index in the group), or None (the backend's own rows)
    extra_init: object  # (d, q) -> start value of s (bound: the problem's values)
    constraints: object  # x -> g (bound: the problem's parameter values)
    notes: tuple
    build_time_s: float
    row_scale: np.ndarray | None = None  # per g row: IPOPT's row = the group's row x this (None: all 1)
    constant_rows: ca.Function | None = None  # p -> the closure rows no variable moves (checked per problem)
    constant_names: tuple = ()
    program: ca.Function | None = None  # (x, p) -> (f, g): the NLP's own expressions, for a second NLP on its rows
    p_values: np.ndarray | None = None  # the whole p it is bound to (bind)


class _BoundSolver:
    """The compiled nlpsol called with one problem's parameter vector."""

    def __init__(self, solver: ca.Function, p: np.ndarray):
        self._solver, self._p = solver, p

    def __call__(self, **kw):
        return self._solver(p=self._p, **kw) if self._p.size else self._solver(**kw)

    def stats(self):
        return self._solver.stats()


def bind(nlp: PostureNLP, problem, p=None) -> PostureNLP | str:
    """The NLP with ``problem``'s parameter values and bounds; a message (str) when one of its
    constant closure rows is off at those values (no pose meets it). ``p``: the NLP's whole
    parameter vector where it has entries beyond the problem's parameters (backends/ipopt/equilibrium_nlp.py)."""
    off = constant_rows_unmet(nlp, problem)
    if off:
        return off
    p = np.asarray(problem.param_values if p is None else p, float)
    lbx, ubx = x_bounds(problem, nlp.n_extra)
    raw_g, raw_init = nlp.constraints, nlp.extra_init
    return replace(nlp, solver=_BoundSolver(nlp.solver, p), lbx=lbx, ubx=ubx, p_values=p,
                   constraints=lambda x: raw_g(x, p), extra_init=lambda d, q: raw_init(d, q, problem))


def constant_rows_unmet(nlp: PostureNLP, problem) -> str | None:
    if nlp.constant_rows is None:
        return None
    const = np.array(nlp.constant_rows(problem.param_values)).ravel()
    off = [f"{nm} = {c:.4g}" for nm, c in zip(nlp.constant_names, const) if not abs(c) <= problem.tolerance]
    if not off:
        return None
    return ("closure rows that no design variable or joint moves are not met: " + ", ".join(off)
            + " (the fixed pose components cannot reach these targets)")


def ipopt_options(options) -> dict:
    """CasADi's nlpsol options of a profile (``print_level`` and the ``ipopt`` pass-through)."""
    opts = dict(DEFAULT_IPOPT)
    opts["print_level"] = options.print_level
    opts.update(options.ipopt)
    out = {f"ipopt.{k}": v for k, v in opts.items()}
    out["ipopt.sb"] = "yes"  # no banner
    out["print_time"] = options.print_level > 0
    out["show_eval_warnings"] = options.print_level > 0  # NaN warnings of a bad start: recorded, not printed
    if _JIT["on"]:
        out.update(jit=True, compiler="shell", jit_options={"flags": ["-O2"], "verbose": False})
    return out


def option_error(profile_file: str, text: str) -> InputError:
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


_JIT = {"on": False}


class jit_compiled:
    """Within this context, compiled NLPs use CasADi's JIT (C code of the NLP's Functions, compiled
    by the system compiler with -O2: about twice as fast per IPOPT iteration, ~20 s to compile)."""

    def __enter__(self):
        self._was, _JIT["on"] = _JIT["on"], True

    def __exit__(self, *exc):
        _JIT["on"] = self._was


def options_key(options) -> str:
    """The profile options a compiled NLP depends on (the rest, starts and seeds, do not)."""
    return repr([getattr(options, k) for k in ("abs_smoothing_eps", "softmin_temperature", "print_level", "ipopt")]
                + [_JIT["on"]])


def compile_nlp(name: str, x, f, g, options, profile_file: str, p=None) -> ca.Function:
    problem = {"x": x, "f": f, "g": g} | ({"p": p} if p is not None and p.shape[0] > 0 else {})
    try:
        return ca.nlpsol(name, "ipopt", problem, ipopt_options(options))
    except RuntimeError as exc:
        raise option_error(profile_file, str(exc)) from None


@dataclass(frozen=True)
class PostureSymbols:
    """The symbols of a posture NLP and its closure rows: d, q, the parameters p, pose(d),
    (d, q), the kept rows, and the rows no variable moves (a Function of p)."""

    d: ca.SX
    q: ca.SX
    p: ca.SX
    pose: ca.SX
    dq: ca.SX
    closure: ca.SX
    closure_names: list
    closure_places: list
    constant_rows: ca.Function | None
    constant_names: tuple


def posture_symbols(problem) -> PostureSymbols:
    """d (n_design,), q (n,), p (n_params,), pose(d) and the closure rows r(pose(d), q; p) that
    (d, q) move, with their names and (group, row) places. A row whose Jacobian with respect to
    (d, q) is structurally zero depends on p alone: it is kept aside as ``constant_rows`` (p ->
    values), checked per problem by :func:`bind`."""
    d = ca.SX.sym("design", problem.n_design)
    q = ca.SX.sym("q", problem.robot.n_joints)
    p = ca.SX.sym("p", len(problem.params))
    pose = problem.pose_expr(d)
    dq = ca.vertcat(d, q)
    setup = getattr(problem, "ik", None)
    locked = set(setup.locked) if setup is not None else set()
    # locked joints enter the closure as their numbers (their q are fixed by bounds): the rows only
    # they would move are constants, checked per problem as the fixed pose's are
    q_at = ca.vertcat(*[ca.SX(float(setup.q_fix[i])) if i in locked else q[i] for i in range(q.shape[0])]) \
        if locked else q
    closure = problem.fp("closure")(pose, q_at, p)
    groups = [g for g in problem.constraint_groups if g.name.startswith("closure.")]
    places = [(g.name, j) for g in groups for j in range(g.size)]
    names = [g.rows[j] for g in groups for j in range(g.size)]
    moving = sorted(set(ca.jacobian(closure, dq).sparsity().get_triplet()[0]))
    fixed_rows = [i for i in range(closure.shape[0]) if i not in moving]
    const = None
    if fixed_rows:
        const = ca.Function("constant_rows", [p], [ca.substitute(closure[fixed_rows], dq, ca.DM.zeros(dq.shape[0]))])
    tie = [(k, v) for k, v in enumerate(problem.design) if v.joint is not None]  # q_j = d_k: a designed joint
    rows = ca.vertcat(closure[moving], *[q[v.joint] - d[k] for k, v in tie])
    return PostureSymbols(d, q, p, pose, dq, rows, [names[i] for i in moving] + [f"q {v.name} = design"
                                                                                 for _, v in tie],
                          [places[i] for i in moving] + [None] * len(tie), const, tuple(names[i] for i in fixed_rows))


def joint_bounds(problem) -> tuple[np.ndarray, np.ndarray]:
    """(q_lo, q_hi) [rad] per joint, robot order, from the joint_limits group; +-inf elsewhere;
    a locked joint (the problem's joints.locked, or outside every contact chain: problem/ik_choice.py)
    is held at its value by lo = hi (IPOPT takes it out of the variables)."""
    n = problem.robot.n_joints
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    g = problem.group("joint_limits")
    if g is not None:
        idx = limited_joint_indices(problem.robot)
        lo[idx], hi[idx] = g.lower, g.upper
    setup = getattr(problem, "ik", None)
    if setup is not None and setup.locked:
        locked = list(setup.locked)
        lo[locked] = hi[locked] = setup.q_fix[locked]
    return lo, hi


def torque_rows(problem, tau) -> tuple:
    """The torque_limits group's rows, scaled to Nm: tau in [-tau_max, tau_max] as (rows, lower,
    upper, names, places, scale), or no rows where the problem declares no torque limits."""
    g = problem.group("torque_limits")
    if g is None:
        return ca.SX(0, 1), np.zeros(0), np.zeros(0), [], [], np.zeros(0)
    tmax = problem.torque_max_Nm
    return tau, g.lower * tmax, g.upper * tmax, list(g.rows), [(g.name, j) for j in range(g.size)], tmax


def x_bounds(problem, n_extra: int) -> tuple[np.ndarray, np.ndarray]:
    """(lbx, ubx) of x = (d, q, s): the design box and the joint limits, s free."""
    q_lo, q_hi = joint_bounds(problem)
    return (np.concatenate([problem.lower, q_lo, np.full(n_extra, -np.inf)]),
            np.concatenate([problem.upper, q_hi, np.full(n_extra, np.inf)]))


def nlp_rows(problem, nlp: PostureNLP, x) -> dict:
    """Row values per constraint group at x, read from the NLP's own g and x (Violations.from_rows)."""
    x = np.asarray(x, float).ravel()
    gv = np.array(nlp.constraints(x)).ravel()
    scale = np.ones(gv.size) if nlp.row_scale is None else nlp.row_scale
    rows: dict = {}
    for k, place in enumerate(nlp.row_groups):
        if place is not None and place[0] != STATICS:
            vals, idx = rows.setdefault(place[0], ([], []))
            vals.append(gv[k] / scale[k])
            idx.append(place[1])
    rows = {name: (np.array(v)[None, :], np.array(i)) for name, (v, i) in rows.items()}
    k = np.array([p is not None and p[0] == STATICS for p in nlp.row_groups], bool)
    if k.any():  # the statics program's rows: their worst excess, normalized, is the group's one row
        with np.errstate(invalid="ignore"):
            e = np.maximum(0.0, np.maximum(nlp.lbg[k] - gv[k], gv[k] - nlp.ubg[k])) / scale[k]
        e[np.isnan(gv[k])] = np.inf
        rows[STATICS] = np.array([[e.max(initial=0.0)]])
    d, q = x[:nlp.n_design], x[nlp.n_design:nlp.n_design + nlp.n_q]
    rows["design_bounds"] = d[None, :]
    if problem.group("joint_limits") is not None:
        rows["joint_limits"] = q[limited_joint_indices(problem.robot)][None, :]
    return rows


def nlp_violations(problem, nlp: PostureNLP, x) -> Violations:
    """The layer's group violations at x, from the NLP's g and x (ik_reach is not among them)."""
    return Violations.from_rows(problem, nlp_rows(problem, nlp, x))


def nlp_unmet(problem, nlp: PostureNLP, x) -> list[str]:
    """'row (excess)' of the NLP rows beyond the problem's tolerance at x."""
    return unmet_rows(problem, nlp_rows(problem, nlp, x))


__all__ = ["PostureNLP", "bind", "posture_symbols", "joint_bounds", "torque_rows", "x_bounds", "nlp_rows",
           "nlp_violations", "nlp_unmet", "ipopt_options", "option_error", "compile_nlp", "row_excess"]


# IPOPT's warm-start options: a re-solve from an earlier primal-dual answer (the Resolver, ipopt-eps's chain)
WARM = {"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9, "warm_start_mult_bound_push": 1e-9,
        "warm_start_slack_bound_push": 1e-9, "mu_init": 1e-6}
