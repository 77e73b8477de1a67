"""The statics programs with a linear objective, solved per posture by Clarabel on data read off
the CasADi rows (the fast path of equilibrium.Statics).

Variables z = (x, [t]): x (n_x,) the local contact wrenches of rows.local_slices, t the largest
torque ratio (objective "max_ratio" only). From the rows of rows.py at a posture theta, every
one affine in z,

    g_eq(z)   = 0       force balance (3), moment balance (3, family "balance"),
                        push - P (objectives other than "max_push")
    g_in(z)  >= 0       unilateral; friction pyramid ("friction"); CoP and torsion ("cop");
                        torque limits 1 -+ tau_i / tau_max_i ("torque_limits"), or for
                        "max_ratio" t -+ tau_i / tau_max_i and 1 - t ("torque_limits")
    g_k(z)  in SOC(3)   (mu f_n, f_x, f_y) per contact (friction_cone: soc; "friction")

with tau / tau_max = rows.torque_ratio_rows (tau = sum_c J_c^T w_c), the program in Clarabel's
form is

    minimize  c(theta)^T z   subject to  A(theta) z + s = b(theta),  s in {0}^m_eq x R+^m_in x SOC(3)^k
    with      A = -d g / d z,   b = g(z = 0),   c = -d P / d z ("max_push"), e_t ("max_ratio"), 0 ("feasibility")

(s = g: the rows are affine, so -A z + b is g itself). The second-order cones are declared as
Clarabel cones on the affine triples, not as rows.py's squared row, so both cones take this
path. A(theta) has one sparsity pattern for every posture (CasADi's Jacobian of the symbolic
rows, column-compressed as Clarabel's CSC); its nonzeros, b and c are ONE CasADi Function of the
posture data (contact frames T_world_c (4x4 each), COG p_cog (3), contact Jacobians J_c (6 x n
each), tau_max (n)) and of the statics settings (weight mg and push P [N], unit push direction d
(3)), mapped over a batch of postures in one call (so a new weight, push or direction, a problem
parameter or not, re-uses the Function: problem/params.py)
(Function.map, evaluated on numpy arrays in place through Function.buffer: no conversions).
Each posture is then one Clarabel solve on one persistent solver whose data are replaced in
place (``update``: presolve off and explicit zeros kept so that the pattern stays; every other
setting Clarabel's default, or the CLARABEL options given to Statics, as for cvxpy's call, but
equilibration off and the tolerances 1e-10, TOLERANCES). Why no equilibration: Clarabel
scales the data by the equilibration of the solver's FIRST problem and keeps that scaling
through every ``update``, and the largest-push
LP's optimal wrenches are not unique (an optimal face: the same push P* from many wrenches), so
an equilibrated persistent solver returned a point of that face that depended on which posture
it had solved first: at the same design, ``solve`` (after one backend's run) and ``compare``
(after the solvers before it) reported torques up to 0.25 Nm apart, the push equal to 1e-8.
Unscaled, the answer at a posture is a function of that posture's data alone: the same
wrenches and torques from every path (problem.evaluate, the statics blocks of a report, a batch
or one posture; tests/test_solve_compare_agree.py). P* itself agrees with cvxpy's to 1e-7
relative either way (tests/test_statics_lp.py). Programs with a quadratic objective
("sum_squares") are not handled here: they go through cvxpy (equilibrium.py).

Statuses: Clarabel's status names map to cvxpy's status strings (the vocabulary the reference
path speaks, raw statuses kept as such): Solved -> optimal, PrimalInfeasible -> infeasible,
DualInfeasible -> unbounded, Almost* -> *_inaccurate, MaxIterations / MaxTime -> user_limit,
anything else -> solver_error. Only "optimal" comes with x. After a status other than optimal /
infeasible / unbounded the solver is rebuilt on the next call (equilibrium.Statics then asks
cvxpy).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
import scipy.sparse as sp

from .contacts import PostureData, StaticsSpec
from .rows import local_slices, statics_rows, torque_ratio_rows

try:  # Clarabel is a dependency of the project (and of cvxpy); without it every program goes through cvxpy
    import clarabel
except ImportError:  # pragma: no cover - depends on the installed packages
    clarabel = None

LINEAR_OBJECTIVES = ("max_push", "feasibility", "max_ratio")
STATUS = {"Solved": "optimal", "PrimalInfeasible": "infeasible", "DualInfeasible": "unbounded",
          "AlmostSolved": "optimal_inaccurate", "AlmostPrimalInfeasible": "infeasible_inaccurate",
          "AlmostDualInfeasible": "unbounded_inaccurate", "MaxIterations": "user_limit", "MaxTime": "user_limit"}
DEFINITE = ("optimal", "infeasible", "unbounded")
# in-place data updates need the data pattern kept as given (Clarabel refuses them otherwise);
# no equilibration: it would be the first problem's, making the (non-unique) optimal wrenches
# depend on the postures solved before (see the module docstring)
UPDATE_SETTINGS = {"presolve_enable": False, "input_sparse_dropzeros": False, "verbose": False,
                   "equilibrate_enable": False}
# unscaled, Clarabel's default 1e-8 tolerances leave the largest push 4e-7 (relative) from cvxpy's
# equilibrated answer; these keep it within 1e-7 (tests/test_statics_lp.py), at 1.07 against 1.02 ms
# a push-max design with equilibration and the defaults (a new solver per posture: 1.61 ms;
# benchmarks/bench_statics_scaling.py, reports/bench/statics-scaling.md)
TOLERANCES = {"tol_feas": 1e-10, "tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10}



def posture_input_names(spec) -> list[str]:
    """The names of the posture data inputs, in :func:`posture_symbols`' order (x aside), then
    under gravity (spec.gravity) ``tau_gravity_Nm`` (:func:`gravity_symbol`)."""
    names = [c.name for c in spec.contacts]
    return ([f"T_world_{m}" for m in names] + ["p_cog"] + [f"J_{m}" for m in names]
            + ["tau_max_Nm", "weight_N", "push_N", "push_direction"] + (["tau_gravity_Nm"] if spec.gravity else []))


def gravity_symbol(spec, n_joints: int) -> list:
    """[tau_gravity_Nm (n,)] under gravity (the weights' torques, the last posture input), else []."""
    return [ca.SX.sym("tau_gravity_Nm", n_joints)] if spec.gravity else []


def posture_symbols(spec, n_joints: int):
    """The symbols of a statics program's data at one posture: T_world_<c> (4x4) and J_<c>
    (6 x n) per contact, p_cog (3), tau_max_Nm (n), weight_N, push_N, push_direction (3, unit),
    and the local wrenches x."""
    names = [c.name for c in spec.contacts]
    T = [ca.SX.sym(f"T_world_{m}", 4, 4) for m in names]
    J = [ca.SX.sym(f"J_{m}", 6, n_joints) for m in names]
    x = ca.SX.sym("x", local_slices(spec)[-1].stop)
    return (T, ca.SX.sym("p_cog", 3), J, ca.SX.sym("tau_max_Nm", n_joints), ca.SX.sym("weight_N"),
            ca.SX.sym("push_N"), ca.SX.sym("push_direction", 3), x)


def lp_function(spec: StaticsSpec, n_joints: int, objective: str, drop=frozenset()):
    """The Function ``statics_lp_<objective>`` (posture data) -> (c, A_nz, b) and what Clarabel
    needs besides: (function, A's CSC pattern (indptr, indices, shape), cone sizes (m_eq, m_in,
    n_soc), n_x). Inputs, in order: T_world_<c> (4x4) per contact, p_cog (3), J_<c> (6 x n) per
    contact, tau_max_Nm (n), weight_N, push_N, push_direction (3, unit: the spec's direction is
    not part of the Function)."""
    if objective not in LINEAR_OBJECTIVES:
        raise ValueError(f"a linear-objective program {LINEAR_OBJECTIVES}, found {objective!r}")
    T, p_cog, J, tau_max, weight, push, direction, x = posture_symbols(spec, n_joints)
    n_x = x.shape[0]
    t = ca.SX.sym("t") if objective == "max_ratio" else ca.SX(0, 1)
    z = ca.vertcat(x, t)

    tg = gravity_symbol(spec, n_joints)
    rows = statics_rows(spec, T, p_cog, x, weight, direction)
    ratio = torque_ratio_rows(spec, J, rows.W_world, tau_max, n_joints, *tg)
    eq = [rows.equalities[:3]]
    if "balance" not in drop:
        eq.append(rows.equalities[3:])
    if objective != "max_push":
        eq.append(rows.push_N - push)
    keep = {"unilateral", "cop"} - ({"cop"} if "cop" in drop else set())
    if spec.cone == "pyramid" and "friction" not in drop:
        keep.add("friction")
    ineq = [rows.inequalities[i] for i, f in enumerate(rows.ineq_families) if f in keep]
    limits = "torque_limits" not in drop
    if objective == "max_ratio":
        ineq += [t - ratio, t + ratio] + ([1 - t] if limits else [])
    elif limits:
        ineq += [1 - ratio, 1 + ratio]
    cones = list(rows.cones) if spec.cone == "soc" and "friction" not in drop else []
    g_eq, g_in = ca.vertcat(*eq), ca.vertcat(*ineq)
    g = ca.vertcat(g_eq, g_in, *cones)
    A = -ca.jacobian(g, z)
    b = ca.substitute(g, z, ca.DM.zeros(z.shape[0]))
    if ca.depends_on(ca.jacobian(g, z), z):
        raise RuntimeError("statics rows not affine in the wrenches")  # guards the Jacobian reading
    c = {"max_push": lambda: -ca.jacobian(rows.push_N, z).T, "feasibility": lambda: ca.SX.zeros(z.shape[0]),
         "max_ratio": lambda: ca.jacobian(t, z).T}[objective]()
    c = ca.densify(ca.SX(c))
    inputs = [*T, p_cog, *J, tau_max, weight, push, direction, *tg]
    fn = ca.Function(f"statics_lp_{objective}", inputs, [c, A.nz[:], ca.densify(b)],
                     posture_input_names(spec), ["c", "A_nz", "b"])
    pattern = (np.array(A.sparsity().colind(), np.int64), np.array(A.sparsity().row(), np.int64), A.shape)
    return fn, pattern, (g_eq.shape[0], g_in.shape[0], len(cones)), n_x


class StaticsLP:
    """One linear-objective statics program (spec, objective, dropped families): its CasADi data
    Function built once, one persistent Clarabel solver, solved posture after posture."""

    MAX_MAPS = 128  # distinct batch sizes kept (a GA's reachable count varies per generation)

    def __init__(self, spec: StaticsSpec, n_joints: int, objective: str, drop=frozenset(),
                 settings: dict | None = None):
        """``settings``: Clarabel settings by name (as given to cvxpy's solve for CLARABEL)."""
        self.spec, self.objective, self.drop = spec, objective, frozenset(drop)
        self.supported = clarabel is not None and objective in LINEAR_OBJECTIVES
        if not self.supported:
            return
        self.fn, (self.indptr, self.indices, self.shape), (m_eq, m_in, n_soc), self.n_x = lp_function(
            spec, n_joints, objective, self.drop)
        self.cones = (([clarabel.ZeroConeT(m_eq)] if m_eq else []) + ([clarabel.NonnegativeConeT(m_in)] if m_in else [])
                      + [clarabel.SecondOrderConeT(3)] * n_soc)
        self.settings = {**TOLERANCES, **dict(settings or {}), **UPDATE_SETTINGS}
        n_z = self.shape[1]
        self.P = sp.csc_matrix((n_z, n_z))
        self._maps: dict = {}
        self._solver = None

    def _mapped(self, N: int):
        """The Function mapped over N postures, with a FunctionBuffer to evaluate it on numpy
        arrays without conversions (CasADi's ``Function.buffer``; None where it has none)."""
        if N not in self._maps:
            if len(self._maps) >= self.MAX_MAPS:
                self._maps.clear()
            f = self.fn.map(N)
            self._maps[N] = (f, *(f.buffer() if hasattr(f, "buffer") else (None, None)))
        return self._maps[N]

    def data(self, datas, weight_N: float, push_N: float | None, push_direction=None):
        """(C (N, n_z), A_nz (N, nnz), B (N, m)): the program data of N postures, one mapped call;
        ``push_direction`` (3,) unit, world (None: the spec's).

        A mapped input (r, k N) holds the postures' (r, k) blocks side by side; its nonzeros,
        column-major, are each posture's block column-major in turn: the C-order bytes of the
        (N, k, r) stack of transposes. Likewise a mapped output (n, N) is the C-order (N, n)."""
        N = len(datas)
        R = np.stack([d.R_world_c for d in datas])  # (N, n_c, 3, 3)
        n_c = R.shape[1]
        T = np.zeros((N, n_c, 4, 4))
        T[:, :, :3, :3] = R
        T[:, :, :3, 3] = np.stack([d.p_world_c for d in datas])
        T[:, :, 3, 3] = 1.0
        J = np.stack([d.J_c for d in datas])  # (N, n_c, 6, n)
        args = [T[:, k].transpose(0, 2, 1) for k in range(n_c)] + [np.stack([d.p_cog_m for d in datas])]
        args += [J[:, k].transpose(0, 2, 1) for k in range(n_c)] + [np.stack([d.tau_max_Nm for d in datas])]
        args += [np.full(N, float(weight_N)), np.full(N, 0.0 if push_N is None else float(push_N))]
        d_push = np.asarray(self.spec.push_direction if push_direction is None else push_direction, float).ravel()
        args.append(np.tile(d_push, (N, 1)))  # (N, 3): each posture's (3, 1) block, C order
        if self.spec.gravity:
            args.append(np.stack([d.tau_gravity_Nm for d in datas]))
        args = [np.ascontiguousarray(a, dtype=float) for a in args]
        f, buf, evaluate = self._mapped(N)
        if buf is None:  # the ordinary call: the same numbers, through DM conversions
            side = [a.transpose(2, 0, 1).reshape(a.shape[2], -1) if a.ndim == 3 else a.reshape(N, -1).T for a in args]
            return tuple(np.array(o).T for o in f(*side))
        out = tuple(np.empty((N, f.nnz_out(i) // N)) for i in range(3))
        for i, a in enumerate(args):
            buf.set_arg(i, memoryview(a))
        for i, o in enumerate(out):
            buf.set_res(i, memoryview(o))
        evaluate()
        if buf.ret() != 0:
            raise RuntimeError(f"{self.fn.name()}: evaluation failed (code {buf.ret()})")
        return out

    def A_of(self, nonzeros) -> sp.csc_matrix:
        """Clarabel's A on the fixed pattern."""
        return sp.csc_matrix((nonzeros, self.indices, self.indptr), shape=self.shape)

    def _new_solver(self, c, a, b):
        s = clarabel.DefaultSettings()
        for k, v in self.settings.items():
            setattr(s, k, v)
        return clarabel.DefaultSolver(self.P, c, self.A_of(a), b, self.cones, s)

    def solve_many(self, datas: list[PostureData], weight_N: float, push_N: float | None, push_direction=None):
        """Yields (raw status, x_local or None, seconds) per posture; the data of all of them
        come from one mapped CasADi call (``push_direction``: as :meth:`data`'s)."""
        t0 = time.perf_counter()
        C, A, B = self.data(datas, weight_N, push_N, push_direction)
        share = (time.perf_counter() - t0) / max(len(datas), 1)
        for c, a, b in zip(C, A, B):
            t1 = time.perf_counter()
            solver = self._solver
            if solver is not None:
                try:
                    solver.update(q=c, A=a, b=b)
                except Exception:  # noqa: BLE001 - a refused update: a fresh solver does the same
                    solver = None
            if solver is None:
                solver = self._new_solver(c, a, b)
            sol = solver.solve()
            raw = STATUS.get(str(sol.status), "solver_error")
            self._solver = solver if raw in DEFINITE else None
            x = np.asarray(sol.x[:self.n_x], float) if raw == "optimal" else None
            yield raw, x, share + time.perf_counter() - t1


__all__ = ["StaticsLP", "lp_function", "LINEAR_OBJECTIVES", "STATUS"]
