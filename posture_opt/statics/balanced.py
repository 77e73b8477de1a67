"""Torque objectives under ``forces: equilibrium``: at each posture the contact wrenches are the
ones that optimize the objective itself, balancing the weight and a push of given size.

At a posture theta = (pose, q), with x the local contact wrenches (rows.local_slices), r(x) =
tau(x) / tau_max the torque ratios (tau = sum_c J_c^T w_c, rows.torque_ratio_rows), the balance,
friction, CoP and torsion rows of rows.py, the push fixed at P = statics.push.force_N and the
torque limits |r_i| <= 1 (where the problem declares ``torque_limits``), the objective's value is
the optimum of one convex program over the wrenches and auxiliary variables (F of
posture_opt/model/objectives.py):

    min_remaining_torque      F* = max  t             s.t. t <= tau_max_i (1 - r_i),
                                                            t <= tau_max_i (1 + r_i)       LP
    sum_torque_ratio          F* = min  sum_i s_i     s.t. s_i >= r_i, s_i >= -r_i         LP
    sum_torque                F* = min  sum_i tau_max_i s_i   (s_i as above)               LP
    rate_of_remaining_torque  F* = n - min sum_i u_i^2  s.t. u = r(x)                      QP

(every program also subject to the statics rows; the epigraph rows above are written over
tau_max_i, in ratio units). The QP's quadratic term is on the lifted u alone, so that its matrix
P = 2 I (on u) is the same at every posture and only A, b, c change, as for the LPs.

The programs take Clarabel's form minimize 1/2 z^T P z + c^T z s.t. A z + s = b, s in
{0}^m_eq x R+^m_in x SOC(3)^k, z = (x, t | s | u), with A, b, c read off the rows' Jacobian by
one CasADi Function of the posture data (lp.py's inputs: contact frames, COG, contact Jacobians,
tau_max, mg, P, the push direction d), mapped over a batch of postures in one call; each posture is one solve on a
persistent Clarabel solver whose data are replaced in place (lp.StaticsLP's batching and
solving, on this module's program). Statuses as lp.py's (Clarabel -> cvxpy's strings).

The objective reported is F evaluated exactly (model/objectives.py, ``EXACT``) on the torques of
the optimal wrenches, which is the program's optimum to Clarabel's tolerance: the same number a
fixed-force problem would give for those wrenches.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sp

from .contacts import StaticsSpec
from .lp import UPDATE_SETTINGS, StaticsLP, clarabel, gravity_symbol, posture_input_names, posture_symbols
from .rows import statics_rows, torque_ratio_rows

LP, QP = "lp", "qp"
PROGRAMS = {"min_remaining_torque": LP, "sum_torque_ratio": LP, "sum_torque": LP, "rate_of_remaining_torque": QP}
# tighter than Clarabel's 1e-8 defaults: the balance rows are in N (mg = 360) and the answer's
# wrenches are checked for equilibrium to 1e-6 N
SETTINGS = {"tol_feas": 1e-10, "tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10}


def program_function(spec: StaticsSpec, n_joints: int, kind: str, limits: bool = True):
    """The Function ``balanced_<kind>`` (posture data) -> (c, A_nz, b) of the program above, and
    (function, A's CSC pattern (indptr, indices, shape), cone sizes (m_eq, m_in, n_soc), n_x,
    P (CSC, upper triangle)). Inputs as lp.lp_function's: T_world_<c> (4x4) per contact, p_cog
    (3), J_<c> (6 x n) per contact, tau_max_Nm (n), weight_N, push_N, push_direction (3)."""
    if kind not in PROGRAMS:
        raise ValueError(f"a torque objective convex in the wrenches {sorted(PROGRAMS)}, found {kind!r}")
    n = n_joints
    T, p_cog, J, tau_max, weight, push, direction, x = posture_symbols(spec, n)
    n_x = x.shape[0]

    tg = gravity_symbol(spec, n)
    rows = statics_rows(spec, T, p_cog, x, weight, direction)
    ratio = torque_ratio_rows(spec, J, rows.W_world, tau_max, n, *tg)
    eq = [rows.equalities, rows.push_N - push]
    keep = {"unilateral", "cop"} | ({"friction"} if spec.cone == "pyramid" else set())
    ineq = [rows.inequalities[i] for i, f in enumerate(rows.ineq_families) if f in keep]
    n_aux = 1 if kind == "min_remaining_torque" else n
    aux = ca.SX.sym("aux", n_aux)
    z = ca.vertcat(x, aux)
    zeros_x = ca.SX.zeros(n_x)
    if kind == "min_remaining_torque":  # maximize t: minimize -t
        t = aux[0]
        ineq += [1 - ratio - t / tau_max, 1 + ratio - t / tau_max]
        c = ca.vertcat(zeros_x, -1.0)
    elif kind in ("sum_torque_ratio", "sum_torque"):
        ineq += [aux - ratio, aux + ratio]
        c = ca.vertcat(zeros_x, ca.SX.ones(n) if kind == "sum_torque_ratio" else tau_max)
    else:  # rate_of_remaining_torque: u = r(x), minimize u^T u (P below)
        eq.append(aux - ratio)
        c = ca.SX.zeros(n_x + n)
    if limits:
        ineq += [1 - ratio, 1 + ratio]
    cones = list(rows.cones) if spec.cone == "soc" else []
    g_eq, g_in = ca.vertcat(*eq), ca.vertcat(*ineq)
    g = ca.vertcat(g_eq, g_in, *cones)
    Jg = ca.jacobian(g, z)
    if ca.depends_on(Jg, z):
        raise RuntimeError("balanced program rows not affine in the wrenches")  # guards the Jacobian reading
    A = -Jg
    b = ca.substitute(g, z, ca.DM.zeros(z.shape[0]))
    inputs = [*T, p_cog, *J, tau_max, weight, push, direction, *tg]
    fn = ca.Function(f"balanced_{kind}", inputs, [ca.densify(ca.SX(c)), A.nz[:], ca.densify(b)],
                     posture_input_names(spec), ["c", "A_nz", "b"])
    pattern = (np.array(A.sparsity().colind(), np.int64), np.array(A.sparsity().row(), np.int64), A.shape)
    n_z = z.shape[0]
    if PROGRAMS[kind] == QP:
        diag = np.zeros(n_z)
        diag[n_x:] = 2.0  # 1/2 z^T P z = u^T u
        P = sp.diags(diag).tocsc()
    else:
        P = sp.csc_matrix((n_z, n_z))
    return fn, pattern, (g_eq.shape[0], g_in.shape[0], len(cones)), n_x, P


class BalancedProgram(StaticsLP):
    """The program of one torque objective kind: lp.StaticsLP's batched data and persistent
    Clarabel solver (``data``, ``solve_many``), on :func:`program_function`'s data."""

    def __init__(self, spec: StaticsSpec, n_joints: int, kind: str, limits: bool = True,
                 settings: dict | None = None):
        self.spec, self.objective, self.drop = spec, kind, frozenset() if limits else frozenset({"torque_limits"})
        self.supported = clarabel is not None
        if not self.supported:  # pragma: no cover - Clarabel is a dependency of the project
            raise RuntimeError("the balanced torque programs need Clarabel (pip install clarabel)")
        self.fn, (self.indptr, self.indices, self.shape), (m_eq, m_in, n_soc), self.n_x, self.P = program_function(
            spec, n_joints, kind, limits)
        self.cones = (([clarabel.ZeroConeT(m_eq)] if m_eq else []) + ([clarabel.NonnegativeConeT(m_in)] if m_in else [])
                      + [clarabel.SecondOrderConeT(3)] * n_soc)
        self.settings = {**SETTINGS, **dict(settings or {}), **UPDATE_SETTINGS}
        self._maps: dict = {}
        self._solver = None


def objective_function(kind, tau_max_Nm) -> ca.Function:
    """tau (n,) -> F, the kind's exact expression (model/objectives.py)."""
    from ..model.objectives import EXACT

    tau = ca.SX.sym("tau_Nm", len(tau_max_Nm))
    return ca.Function("objective", [tau], [kind.expr(tau, ca.DM(tau_max_Nm), EXACT)], ["tau_Nm"], ["F"])


__all__ = ["BalancedProgram", "program_function", "objective_function", "PROGRAMS", "LP", "QP"]
