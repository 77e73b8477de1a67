"""One statics program solved per posture by Clarabel directly, on cvxpy's canonicalization.

cvxpy compiles the DPP program of equilibrium.py ONCE (``Problem.get_problem_data(CLARABEL)``):
its ``ParamConeProg`` holds the problem data as an affine map of the parameter vector
p = (theta, 1) (cvxpy's ``param_id_to_col`` places theta and the constant 1 in p)::

    minimize   q(p)^T z                  z: cvxpy's stacked variables (x_local first or not:
    subject to b(p) - A(p) z in K           ``var_id_to_col`` says where)
    with       q(p) = T_q p,   nonzeros of [A(p) | b(p)] = T_A p   (T_A: ``reduced_A``, CSC pattern fixed)

and K = {0}^m_eq x R_+^m_in x SOC..., in cvxpy's formatted row order (``cone_dims``). The signs
are cvxpy's Clarabel interface's (A = -A_tensor; A z + s = b, s in K). Per posture: two sparse
mat-vecs give (q, A, b) on the fixed pattern, one persistent Clarabel solver takes them in place
(``update``: explicit zeros kept, presolve off; its equilibration is that of its first problem,
as with cvxpy's own warm-started solves) and solves; x_local is read from z. Nothing of cvxpy's
per-solve work remains (parameter validation, tensor application into new sparse matrices,
the inverse reduction chain), about 3 of cvxpy's ~4 ms per solve here.

Statuses: Clarabel's status string -> cvxpy's status by cvxpy's own map
(``CLARABEL.STATUS_MAP``, unknown strings -> solver_error). Only "optimal" comes with x. After
any status other than optimal / infeasible / unbounded the solver is rebuilt on the next call
(and the caller re-solves through cvxpy: equilibrium.Statics.solve).

Programs with a quadratic objective (``sum_squares``: cvxpy hands Clarabel a P matrix) are not
handled here (``supported`` False): they go through cvxpy.
"""

from __future__ import annotations

import time

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

try:  # cvxpy internals (tested on cvxpy 1.9): where they moved, every program goes through cvxpy
    import clarabel
    from cvxpy import settings as cps
    from cvxpy.lin_ops import lin_op
    from cvxpy.reductions.solvers.conic_solvers.clarabel_conif import CLARABEL, dims_to_solver_cones
except ImportError:  # pragma: no cover - depends on the installed cvxpy
    clarabel = None

# in-place data updates need the data pattern kept as given (Clarabel refuses them otherwise)
UPDATE_SETTINGS = {"presolve_enable": False, "input_sparse_dropzeros": False}


class DirectClarabel:
    """Clarabel on the canonical data of one ContactProgram (built once, solved per theta)."""

    def __init__(self, prog, solver_opts: dict | None = None):
        """``prog``: equilibrium.ContactProgram whose theta holds a value (cvxpy's compilation
        applies it once); ``solver_opts``: Clarabel settings, as given to cvxpy's solve."""
        self.supported = False
        if clarabel is None:
            return
        try:
            self._build(prog, solver_opts)
        except (AttributeError, KeyError, TypeError, ValueError, AssertionError, IndexError):
            self.supported = False  # cvxpy's internals differ from the version this was written for

    def _build(self, prog, solver_opts):
        data, _, _ = prog.problem.get_problem_data(cp.CLARABEL)
        pp = data[cps.PARAM_PROB]
        self.supported = pp.P is None and set(pp.param_id_to_col) == {prog.theta.id, lin_op.CONSTANT_ID}
        if not self.supported:
            return
        self.n_p = pp.total_param_size + 1
        self.col_theta, self.col_one = pp.param_id_to_col[prog.theta.id], pp.param_id_to_col[lin_op.CONSTANT_ID]
        self.n_theta = prog.theta.size
        pp.reduced_A.cache()
        self.T_A = pp.reduced_A.reduced_mat.tocsr()  # (nnz of [A | b], n_p)
        indices, indptr, (m, n_cols) = pp.reduced_A.problem_data_index
        self.n_z, self.m = pp.x.size, int(m)
        assert n_cols == self.n_z + 1
        k = int(indptr[self.n_z])  # entries of A; the rest are b's (the last CSC column)
        self.k_A = k
        self.A_indices, self.A_indptr = np.asarray(indices[:k], np.int64), np.asarray(indptr[:self.n_z + 1], np.int64)
        self.b_rows = np.asarray(indices[k:], np.int64)
        self.T_q = sp.csr_matrix(pp.q)[:self.n_z]  # (n_z + 1, n_p): q's rows, then the offset's
        self.cones = dims_to_solver_cones(pp.cone_dims)
        col = pp.var_id_to_col[prog.x.id]
        self.x_slice = slice(col, col + prog.x.size)
        self.P = sp.csc_matrix((self.n_z, self.n_z))
        self.settings_opts = {**dict(solver_opts or {}), **UPDATE_SETTINGS}
        self._solver = None

    def _params(self, thetas) -> np.ndarray:
        """(n_p, N): cvxpy's parameter vectors (theta, 1) of N postures, as columns."""
        thetas = np.atleast_2d(thetas)
        P = np.zeros((self.n_p, thetas.shape[0]))
        P[self.col_theta:self.col_theta + self.n_theta] = thetas.T
        P[self.col_one] = 1.0
        return P

    def data(self, theta) -> tuple[np.ndarray, sp.csc_matrix, np.ndarray]:
        """(q, A, b) of Clarabel's form at one theta: A z + s = b, s in K."""
        P = self._params(theta)
        v = (self.T_A @ P)[:, 0]
        return (self.T_q @ P)[:, 0], self._A(-v[:self.k_A]), self._b(v[self.k_A:])

    def _A(self, nonzeros) -> sp.csc_matrix:
        """Clarabel's A on the fixed pattern (its nonzeros: minus cvxpy's tensor values)."""
        return sp.csc_matrix((nonzeros, self.A_indices, self.A_indptr), shape=(self.m, self.n_z))

    def _b(self, values) -> np.ndarray:
        b = np.zeros(self.m)
        b[self.b_rows] = values
        return b

    def solve(self, theta) -> tuple[str, np.ndarray | None]:
        """(cvxpy status, x_local or None): x only when the status is "optimal"."""
        raw, x, _ = next(self.solve_many(np.atleast_2d(theta)))
        return raw, x

    def solve_many(self, thetas):
        """Yields (cvxpy status, x_local or None, seconds) per row of thetas (N, n_theta); the
        data of all rows come from two sparse-dense products."""
        t0 = time.perf_counter()
        P = self._params(thetas)
        V, Q = self.T_A @ P, self.T_q @ P  # (nnz of [A | b], N), (n_z, N)
        share = (time.perf_counter() - t0) / P.shape[1]
        for i in range(P.shape[1]):
            t1 = time.perf_counter()
            q, a, b = Q[:, i], -V[:self.k_A, i], self._b(V[self.k_A:, i])
            solver = self._solver
            if solver is not None:
                try:
                    solver.update(q=q, A=a, b=b)
                except Exception:  # noqa: BLE001 - a refused update: a fresh solver does the same
                    solver = None
            if solver is None:
                solver = clarabel.DefaultSolver(self.P, q, self._A(a), b, self.cones,
                                                CLARABEL.parse_solver_opts(False, self.settings_opts))
            sol = solver.solve()
            status = CLARABEL.STATUS_MAP.get(str(sol.status), cps.SOLVER_ERROR)
            self._solver = solver if status in (cps.OPTIMAL, cps.INFEASIBLE, cps.UNBOUNDED) else None
            x = np.asarray(sol.x, float)[self.x_slice] if status == cps.OPTIMAL else None
            yield status, x, share + time.perf_counter() - t1
