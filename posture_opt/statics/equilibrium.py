"""Contact-force distribution at a posture: one parametrized cvxpy program per contact set.

Variables: per contact c, its wrench in its own frame, ``x_c = (f_c^local, m_c^local)`` (point
contacts: f only), world wrench ``w_c = blockdiag(R_c, R_c) x_c`` (contacts.py for the frames).
With E the block-diagonal map x -> vec(W), G the grasp matrix about the COG and JT the stacked
Jacobian transposes, the program at a posture is::

    minimize    max_i |tau_i| / tau_max_i           (objective "max_ratio"), or
                sum_i (tau_i / tau_max_i)^2          ("sum_squares"), or 0 ("feasibility"),
                or maximize P = c^T x                ("max_push", P free)
    subject to  (G E x)[:3]  = (0, 0, mg)            force balance
                (G E x)[3:]  = 0                     moment balance about the COG     [balance]
                c^T x        = P                     the push (c = -d^T sum_palms R_c [I 0])
                f_n = f_z^local >= 0                 unilateral, every contact
                |f_x|, |f_y| <= mu/sqrt(2) f_n       inscribed pyramid, or
                ||(f_x, f_y)|| <= mu f_n             second-order cone               [friction]
                |m_x| <= (w/2) f_n, |m_y| <= (l/2) f_n   centre of pressure in the rectangle,
                |m_z| <= mu (2/3) min(l, w)/2 f_n    torsion (optional)              [cop]
                |tau_i| / tau_max_i <= 1,  tau = JT E x                              [torque_limits]

Parameters (set per posture, DPP, so cvxpy canonicalizes once), per contact c and only
its non-zero blocks: R_c (the force rows of G E), M_c = [skew(p_c - p_cog) R_c, R_c] (moment
rows: the lever arm), B_c = diag(1/tau_max) J_c[:, chain_c]^T blockdiag(R_c, R_c) (the J^T
block over the joints of c's own chain), c_c = -d^T R_c (pushing contacts); under gravity
diag(1/tau_max) tau_gravity (the weights' torque ratios, added to tau/tau_max); and mg, P; all
packed into one parameter vector theta (one value assignment per posture). The cone rows are
constants in the local frames; every |a| <= b is the two rows -b <= a <= b (no auxiliary
variables: the largest-push LP has 18 variables, 6 equalities, 68 inequalities). The bracketed
families can be dropped one at a time: an infeasible posture is re-solved with each family
relaxed, then pairs, to say which constraint family binds.

Solving: the programs with a linear objective (max_push, feasibility, max_ratio; both cones)
by default on the fast path of lp.py: the same rows declared once in CasADi (rows.py), their
data A(theta), b(theta), c(theta) read off the rows' Jacobian for a whole batch of postures in
one mapped call, one Clarabel solve per posture through Clarabel's own API (see
reports/bench/push.md for the timings). This cvxpy program is the reference: it is what
``Problem.solve`` answers for a quadratic objective (sum_squares), with ``direct=False``, and
whenever the fast path's answer is not definite (not optimal / infeasible / unbounded); it is
built, and cvxpy imported, only then.
Statuses: cvxpy's ``optimal`` -> "optimal"; ``infeasible`` -> "infeasible"; ``unbounded`` ->
"unbounded"; anything else (``optimal_inaccurate``, ``infeasible_inaccurate``,
``user_limit``, a solver error, ...) -> "failed", after trying the next solver in the list. Only
an "optimal" result carries numbers; the raw status is kept beside it.
"""

from __future__ import annotations

import copy
import itertools
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from .contacts import PostureData, StaticsSpec, batch_torques, net_wrench, push_of, torques_of, world_wrenches
from .lp import StaticsLP
from .rows import local_slices

FAMILIES = ("torque_limits", "friction", "cop", "balance")
OBJECTIVES = ("max_ratio", "sum_squares", "feasibility", "max_push")
DEFAULT_SOLVERS = ("CLARABEL", "SCS")  # SCS only when Clarabel fails; tight tolerances for it
DEFAULT_SOLVER_OPTS = {"SCS": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200_000}}
_STATUS = {"optimal": "optimal", "infeasible": "infeasible", "unbounded": "unbounded"}


@dataclass
class StaticsResult:
    """One solve. Numbers (W_world, tau_Nm, value, push_N) only when status == "optimal".

    W_world (6, n_contacts): wrenches on the robot, world frame, at the contact points;
    value: the objective (max ratio [-], sum of squared ratios [-], or the push [N]);
    relaxations: for a non-optimal answer, {family or "a+b": status with it relaxed}.
    """

    status: str
    raw_status: str
    solver: str
    objective: str
    weight_N: float
    push_N: float | None
    value: float | None = None
    W_world: np.ndarray | None = None
    tau_Nm: np.ndarray | None = None
    ratio: np.ndarray | None = None
    solve_time_s: float = 0.0
    relaxations: dict = field(default_factory=dict)
    path: str = "cvxpy"  # "direct" (the fast path: Clarabel on the CasADi rows' data, lp.py) or "cvxpy" (Problem.solve)

    @property
    def ok(self) -> bool:
        return self.status == "optimal"

    @property
    def binding(self) -> list[str]:
        """Families (or pairs "a+b") whose relaxation alone makes the program solvable."""
        return [k for k, v in self.relaxations.items() if v == "optimal"]


def within(expr, bound) -> list:
    """|expr| <= bound as the two linear rows -bound <= expr <= bound: cp.abs would add one
    auxiliary variable per entry (32 of the 50 variables of the largest-push LP)."""
    return [expr <= bound, -bound <= expr]


class ContactProgram:
    """The cvxpy problem for one spec, objective and set of dropped families (built once)."""

    def __init__(self, spec: StaticsSpec, n_joints: int, objective: str, drop=frozenset()):
        if objective not in OBJECTIVES:
            raise ValueError(f"objective one of {OBJECTIVES}, found {objective!r}")
        unknown = set(drop) - set(FAMILIES)
        if unknown:
            raise ValueError(f"families among {FAMILIES}, found {sorted(unknown)}")
        import cvxpy as cp  # here, not at the module's import: the fast path (lp.py) needs none of it (~1 s)

        self.spec, self.objective, self.drop = spec, objective, frozenset(drop)
        self.slices = local_slices(spec)  # slice of each contact in x: 3 (point) or 6 (surface)
        self.n_x = k = self.slices[-1].stop if self.slices else 0
        self._chains = [list(c.chain) for c in spec.contacts]
        x = self.x = cp.Variable(k, name="x_local")
        # per-contact parameter blocks (only the non-zero ones: a contact loads its own chain),
        # all packed into ONE parameter vector theta: cvxpy validates a parameter's value on every
        # assignment, and one assignment per posture is the cheapest.
        self._layout, n_theta = {}, 0

        def block(key, shape):
            nonlocal n_theta
            self._layout[key] = (n_theta, shape)
            n_theta += int(np.prod(shape))

        for i, (c, sl) in enumerate(zip(spec.contacts, self.slices)):
            block(("R", i), (3, 3))
            block(("M", i), (3, sl.stop - sl.start))
            block(("B", i), (len(c.chain), sl.stop - sl.start))
            if c.pushes:
                block(("c", i), (3,))
        if spec.gravity:
            block("gravity", (n_joints,))
        block("weight", ())
        block("push", ())
        self.theta = cp.Parameter(n_theta, name="theta")

        def par(key):
            a, shape = self._layout[key]
            n = int(np.prod(shape))
            return self.theta[a] if shape == () else cp.reshape(self.theta[a:a + n], shape, order="C")

        self.R = [par(("R", i)) for i in range(len(spec.contacts))]
        self.M = [par(("M", i)) for i in range(len(spec.contacts))]
        self.B = [par(("B", i)) for i in range(len(spec.contacts))]
        self.c = {i: par(("c", i)) for i, c in enumerate(spec.contacts) if c.pushes}
        self.weight, self.push = par("weight"), par("push")
        xs = [x[sl] for sl in self.slices]
        force = sum(R @ xc[:3] for R, xc in zip(self.R, xs))
        moment = sum(M @ xc for M, xc in zip(self.M, xs))
        ratio = 0
        for c, B, xc in zip(spec.contacts, self.B, xs):
            S = np.zeros((n_joints, len(c.chain)))
            S[list(c.chain), range(len(c.chain))] = 1.0
            ratio = ratio + S @ (B @ xc)
        if spec.gravity:  # the weights' torques: a constant of the posture in tau / tau_max
            ratio = ratio + par("gravity")
        push = sum(self.c[i] @ xs[i][:3] for i in self.c)
        self.ratio, self.push_expr = ratio, push  # tau_i / tau_max_i and P, as expressions of x

        s = [sl.start for sl in self.slices]
        iz = np.array([a + 2 for a in s])
        cons = [force == self.weight * np.array([0.0, 0.0, 1.0]), x[iz] >= 0]
        if "balance" not in self.drop:
            cons.append(moment == 0)
        if "friction" not in self.drop:
            mu = np.array([c.mu for c in spec.contacts])
            if spec.cone == "pyramid":
                it = np.array([[a, a + 1] for a in s]).ravel()
                cons += within(x[it], cp.multiply(np.repeat(mu / np.sqrt(2.0), 2), x[np.repeat(iz, 2)]))
            else:
                for a, m in zip(s, mu):
                    cons.append(cp.norm(x[a:a + 2], 2) <= m * x[a + 2])
        surf = [(a, c) for a, c in zip(s, spec.contacts) if c.surface]
        if surf and "cop" not in self.drop:
            izs = np.array([a + 2 for a, _ in surf])
            # cp.multiply: a numpy array times an expression with ``*`` would be a matrix product
            def bound(offset, coeff):
                return within(x[np.array([a + offset for a, _ in surf])], cp.multiply(
                    np.array([coeff(c) for _, c in surf]), x[izs]))

            cons += bound(3, lambda c: c.half_width_m)  # |m_x| <= (w/2) f_n
            cons += bound(4, lambda c: c.half_length_m)  # |m_y| <= (l/2) f_n
            if spec.torsion:
                cons += bound(5, lambda c: c.mu * c.torsion_radius_m)
        limits = "torque_limits" not in self.drop
        if objective == "max_ratio":
            t = cp.Variable(name="max_ratio")
            cons += within(ratio, t)
            if limits:
                cons.append(t <= 1)
            obj = cp.Minimize(t)
        else:
            if limits:
                cons += within(ratio, 1)
            obj = {"sum_squares": lambda: cp.Minimize(cp.sum_squares(ratio)),
                   "feasibility": lambda: cp.Minimize(0),
                   "max_push": lambda: cp.Maximize(push)}[objective]()
        if objective != "max_push":
            cons.append(push == self.push)
        self.problem = cp.Problem(obj, cons)
        if not self.problem.is_dpp():
            raise RuntimeError("the statics program must be DPP (parameters enter affinely)")

    def local_to_world(self, data: PostureData) -> np.ndarray:
        """E (6 n_c, n_x): vec(W) = E x, the world wrenches of the local variables."""
        E = np.zeros((6 * len(self.slices), self.n_x))
        for k, sl in enumerate(self.slices):
            R = data.R_world_c[k]
            E[6 * k:6 * k + 3, sl.start:sl.start + 3] = R
            if sl.stop - sl.start == 6:
                E[6 * k + 3:6 * k + 6, sl.start + 3:sl.stop] = R
        return E

    def thetas_of(self, datas, weight_N: float, push_N: float | None, push_direction=None) -> np.ndarray:
        """(N, n_theta): the parameter vector of each posture, in the layout of ``_layout``
        (blocks row-major), computed for the whole batch at once; ``push_direction`` (3,) unit
        (None: the spec's) enters through the c_c blocks, so the program does not depend on it."""
        d_push = np.asarray(self.spec.push_direction if push_direction is None else push_direction, float)
        R = np.stack([d.R_world_c for d in datas])  # (N, n_c, 3, 3)
        r = np.stack([d.p_world_c - d.p_cog_m for d in datas])  # (N, n_c, 3): lever arms about the COG
        J = np.stack([d.J_c for d in datas])  # (N, n_c, 6, n)
        inv_tau = 1.0 / datas[0].tau_max_Nm
        N = R.shape[0]
        S = np.zeros((N, R.shape[1], 3, 3))  # skew(r): S @ f = r x f
        S[..., 0, 1], S[..., 0, 2], S[..., 1, 2] = -r[..., 2], r[..., 1], -r[..., 0]
        S[..., 1, 0], S[..., 2, 0], S[..., 2, 1] = r[..., 2], -r[..., 1], r[..., 0]
        parts = []
        for k, (c, chain) in enumerate(zip(self.spec.contacts, self._chains)):
            Rk = R[:, k]
            lever = S[:, k] @ Rk  # moment of the local force about the COG
            Jk = J[:, k][:, :, chain]  # (N, 6, len(chain)): c loads its own chain only
            B = Jk[:, :3].transpose(0, 2, 1) @ Rk
            if c.surface:
                lever = np.concatenate([lever, Rk], axis=2)
                B = np.concatenate([B, Jk[:, 3:].transpose(0, 2, 1) @ Rk], axis=2)
            parts += [Rk.reshape(N, -1), lever.reshape(N, -1), (B * inv_tau[chain, None]).reshape(N, -1)]
            if k in self.c:
                parts.append(-np.einsum("i,nij->nj", d_push, Rk))
        if self.spec.gravity:
            parts.append(np.stack([d.tau_gravity_Nm for d in datas]) * inv_tau)
        parts.append(np.tile([float(weight_N), float(push_N if push_N is not None else 0.0)], (N, 1)))
        theta = np.concatenate(parts, axis=1)
        assert theta.shape[1] == self.theta.size, "theta layout out of step with _layout"
        return theta

    def theta_of(self, data: PostureData, weight_N: float, push_N: float | None, push_direction=None) -> np.ndarray:
        return self.thetas_of([data], weight_N, push_N, push_direction)[0]

    def set_posture(self, data: PostureData, weight_N: float, push_N: float | None, push_direction=None) -> np.ndarray:
        """Load the parameters of a posture (one assignment of theta); returns E."""
        self.theta.value = self.theta_of(data, weight_N, push_N, push_direction)
        return self.local_to_world(data)


class Statics:
    """The statics programs of one contact set, built lazily and cached; re-solved per posture.

    ``direct`` (default True): when the first solver is CLARABEL, a linear-objective program is
    solved on the fast path (lp.StaticsLP: Clarabel on the data of the CasADi rows, with the
    CLARABEL solver options), and through ``Problem.solve`` (the reference path, every solver
    in ``solvers`` in turn) only when that answer is not optimal / infeasible / unbounded, or
    for a quadratic objective. False: always the reference path.

    The programs depend on the contact set, cone and torsion only: the weight, the push and the
    spec's push direction are data of each solve, so :meth:`rebound` gives the same programs
    another direction without building any.
    """

    def __init__(self, spec: StaticsSpec, n_joints: int, solvers=DEFAULT_SOLVERS, solver_opts: dict | None = None,
                 direct: bool = True):
        self.spec, self.n_joints = spec, n_joints
        self.solvers = tuple(solvers)
        self.solver_opts = dict(DEFAULT_SOLVER_OPTS if solver_opts is None else solver_opts)
        self.direct = bool(direct) and bool(self.solvers) and self.solvers[0] == "CLARABEL"
        self._programs: dict = {}
        self._fast: dict = {}

    def rebound(self, spec: StaticsSpec) -> "Statics":
        """This Statics with ``spec``'s push direction: the programs built so far and later are
        shared (``spec`` must differ from this one's in the direction alone)."""
        same = ("contacts", "cone", "torsion", "gravity")
        if any(getattr(spec, k) != getattr(self.spec, k) for k in same):
            raise ValueError("rebound: another contact set, cone, torsion or gravity needs programs of its own")
        new = copy.copy(self)
        new.spec = spec
        return new

    def program(self, objective: str, drop=()) -> ContactProgram:
        key = (objective, frozenset(drop))
        if key not in self._programs:
            self._programs[key] = ContactProgram(self.spec, self.n_joints, objective, frozenset(drop))
        return self._programs[key]

    def fast_lp(self, objective: str, drop=()) -> StaticsLP:
        """The fast-path solver of a program (built on first use; ``supported`` False for a
        quadratic objective)."""
        key = (objective, frozenset(drop))
        if key not in self._fast:
            self._fast[key] = StaticsLP(self.spec, self.n_joints, objective, key[1],
                                        self.solver_opts.get("CLARABEL", {}))
        return self._fast[key]

    def solve(self, data: PostureData, weight_N: float, push_N: float | None, objective: str,
              drop=(), diagnose: bool = False) -> StaticsResult:
        """Solve one program at a posture; push_N is ignored by "max_push" (it is the answer)."""
        res = self.solve_batch([data], weight_N, push_N, objective, drop)[0]
        if diagnose and res.status != "optimal":
            res.relaxations = self.diagnose(data, weight_N, push_N, objective, drop)
        return res

    def solve_batch(self, datas, weight_N: float, push_N: float | None, objective: str, drop=()) -> list:
        """One program at each of many postures (on the fast path the data of all of them in one
        mapped call, then one solve each); the same results as :meth:`solve` one by one, without
        diagnosis."""
        if objective not in OBJECTIVES:
            raise ValueError(f"objective one of {OBJECTIVES}, found {objective!r}")
        if set(drop) - set(FAMILIES):
            raise ValueError(f"families among {FAMILIES}, found {sorted(set(drop) - set(FAMILIES))}")
        if not datas:
            return []
        answers = [("not solved", "", "cvxpy", None, 0.0)] * len(datas)  # raw, solver, path, x, time
        if self.direct:
            fast = self.fast_lp(objective, drop)
            if fast.supported:
                answers = [(raw, "CLARABEL", "direct", x, dt)
                           for raw, x, dt in fast.solve_many(datas, weight_N, push_N, self.spec.push_direction)]
        for i, (data, (raw, used, path, x, dt)) in enumerate(zip(datas, answers)):
            if raw not in _STATUS:  # not tried, or an answer the reference path must confirm
                t0 = time.perf_counter()
                prog = self.program(objective, drop)  # the cvxpy program, built (and cvxpy imported) on first need
                raw, used, x = self._solve_cvxpy(prog, prog.theta_of(data, weight_N, push_N, self.spec.push_direction))
                answers[i] = (raw, used, "cvxpy", x, dt + time.perf_counter() - t0)
        return self._results(objective, datas, answers, weight_N, push_N)

    def _solve_cvxpy(self, prog: ContactProgram, theta) -> tuple:
        """The reference path: Problem.solve with each solver in turn until a definite status."""
        import cvxpy as cp

        prog.theta.value = theta
        raw, used = "not solved", ""
        for solver in self.solvers:
            used = solver
            try:
                with warnings.catch_warnings():  # "may be inaccurate": the status says so
                    warnings.simplefilter("ignore")
                    prog.problem.solve(solver=solver, **self.solver_opts.get(solver, {}))
                raw = str(prog.problem.status)
            except cp.SolverError as exc:
                raw = f"solver_error: {exc}".splitlines()[0]
            if raw in _STATUS:
                break
        return raw, used, (prog.x.value if raw == "optimal" else None)

    def _results(self, objective, datas, answers, weight_N, push_N) -> list:
        """StaticsResults of (raw, solver, path, x, seconds) per posture; the numbers of the
        optimal ones for all of them at once: w_c = blockdiag(R_c, R_c) x_c, tau = sum_c J_c^T w_c
        (contacts.torques_of's mapping), the push P = -d . sum_palms f_c, the ratios and value."""
        out = [StaticsResult(_STATUS.get(raw, "failed"), raw, used, objective, float(weight_N),
                             None if objective == "max_push" else float(push_N), solve_time_s=dt, path=path)
               for raw, used, path, _, dt in answers]
        ok = [i for i, r in enumerate(out) if r.status == "optimal"]
        if not ok:
            return out
        X = np.stack([np.asarray(answers[i][3], float) for i in ok])  # (M, n_x)
        ok_datas = [datas[i] for i in ok]
        W = world_wrenches(self.spec, local_slices(self.spec), ok_datas, X)
        tau = batch_torques(ok_datas, W)
        ratio = np.abs(tau) / np.stack([datas[i].tau_max_Nm for i in ok])
        pushes = [k for k, c in enumerate(self.spec.contacts) if c.pushes]
        push = -W[:, :3, pushes].sum(axis=2) @ self.spec.push_direction
        value = {"max_ratio": lambda: ratio.max(axis=1), "sum_squares": lambda: (ratio ** 2).sum(axis=1),
                 "feasibility": lambda: np.zeros(len(ok)), "max_push": lambda: push}[objective]()
        for j, i in enumerate(ok):
            r = out[i]
            r.W_world, r.tau_Nm, r.ratio, r.push_N, r.value = W[j], tau[j], ratio[j], float(push[j]), float(value[j])
        return out

    def diagnose(self, data, weight_N, push_N, objective, drop=()) -> dict:
        """Status with each remaining family relaxed in turn; pairs only if no single one helps."""
        obj = "max_push" if objective == "max_push" else "feasibility"
        free = [f for f in FAMILIES if f not in drop]
        out = {}
        for f in free:
            out[f] = self.solve(data, weight_N, push_N, obj, tuple(drop) + (f,)).status
        if "optimal" not in out.values():
            for a, b in itertools.combinations(free, 2):
                out[f"{a}+{b}"] = self.solve(data, weight_N, push_N, obj, tuple(drop) + (a, b)).status
        return out

    def distribute(self, data, weight_N, push_N, objective="max_ratio", drop=(), diagnose=True) -> StaticsResult:
        """Contact wrenches holding the posture under the weight and the push, least loading the joints."""
        if objective not in ("max_ratio", "sum_squares", "feasibility"):
            raise ValueError(f"a distribution objective, found {objective!r}")
        return self.solve(data, weight_N, push_N, objective, drop, diagnose)


def check_wrenches(spec: StaticsSpec, data: PostureData, W, weight_N: float, push_N: float | None = None) -> dict:
    """Every constraint of the program, evaluated in numpy on world wrenches W (6, n_c)
    (independent of cvxpy's constraint objects). Returns the worst violation per family
    (>= 0 violated by that much; <= 0 satisfied), in N, Nm or ratio units."""
    W = np.asarray(W, float)
    force, moment = net_wrench(data, W, weight_N)
    out = {"force_balance_N": float(np.max(np.abs(force))), "moment_balance_Nm": float(np.max(np.abs(moment)))}
    if push_N is not None:
        out["push_N"] = abs(push_of(spec, W) - push_N)
    uni, fric, cop, point = [], [], [], []
    for k, c in enumerate(spec.contacts):
        R = data.R_world_c[k]
        f, m = R.T @ W[:3, k], R.T @ W[3:, k]
        uni.append(-f[2])
        if spec.cone == "pyramid":
            fric.append(max(abs(f[0]), abs(f[1])) - c.mu / np.sqrt(2.0) * f[2])
        else:
            fric.append(np.hypot(f[0], f[1]) - c.mu * f[2])
        if c.surface:
            cop.append(max(abs(m[0]) - c.half_width_m * f[2], abs(m[1]) - c.half_length_m * f[2],
                           abs(m[2]) - c.mu * c.torsion_radius_m * f[2] if spec.torsion else -np.inf))
        else:
            point.append(float(np.max(np.abs(W[3:, k]))))
    out["unilateral_N"] = float(max(uni))
    out["friction_N"] = float(max(fric))
    out["cop_Nm"] = float(max(cop)) if cop else None
    out["point_moment_Nm"] = float(max(point)) if point else 0.0
    out["torque_ratio_excess"] = float(np.max(np.abs(torques_of(data, W)) / data.tau_max_Nm) - 1.0)
    return out
