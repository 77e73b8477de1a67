"""Smooth reformulation of an objective kind's non-smooth algebra, for gradient-based NLP solvers.

An objective kind is an expression ``F = kind.expr(tau, tau_max, ops)`` that uses ``ops.abs``
``ops.min`` and ``ops.max`` (= -min(-v)) for its non-smooth parts (posture_opt/model/objectives.py). :class:`SmoothOps`
records every use as a placeholder, and :meth:`SmoothOps.finish` turns the expression into a
smooth one with extra variables and inequality rows. With g = sign * F maximized (sign = +1 to
maximize, -1 to minimize):

1. ``min`` -> epigraph. ``ops.min(v)`` returns a new variable s with the rows

       v_k - s >= 0        for every element k of v.

   Valid when g is nondecreasing in s (checked: dg/ds must be a positive constant, as for a
   maximized ``F = min_k v_k``); then at the optimum s = min_k v_k exactly. Otherwise a
   soft-min replaces it, s = -T log sum_k exp(-v_k / T) (T = ``softmin_temperature``, within
   T log(len v) of the true min).
2. ``abs`` -> an exact split where it only feeds an epigraph row decreasingly, else smoothing.
   ``ops.abs(x)`` returns placeholders a (one per element). A placeholder a_j that appears in
   g nowhere, and in each epigraph row r only affinely with a negative constant coefficient
   (r = c - k a_j + ..., k > 0), is replaced by splitting each such row in two:

       r(a_j = +x_j) >= 0   and   r(a_j = -x_j) >= 0,

   exact, because for r decreasing in a_j, r(|x_j|) = min(r(x_j), r(-x_j)). Case 3's
   max_q min_i (tau_max_i - |tau_i|) thus becomes: maximize s subject to
   s <= tau_max_i - tau_i and s <= tau_max_i + tau_i, all linear in tau.
   A placeholder that enters g only affinely with a negative constant coefficient (a minimized
   sum of |torques| or of torque ratios) and feeds no min gets an exact epigraph of its own: a
   new variable t with the rows t - x >= 0 and t + x >= 0 in its place.
   Every other placeholder is smoothed: |x| ~ sqrt(x^2 + eps^2), an over-estimate by at most
   eps (units of x: Nm for the torques), smooth everywhere, with curvature 1/eps at x = 0
   (``abs_smoothing_eps``; the Result is recomputed with the exact algebra anyway).

Output of :meth:`finish`: the smooth objective, the extra variables (epigraph s) with their
initial values' expressions, and the extra rows (lower bound 0, upper +inf).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca


@dataclass
class Reformulated:
    objective: ca.SX  # smooth g = sign * F, to be maximized, in terms of the original symbols and `variables`
    variables: ca.SX  # the epigraph variables s (may be empty)
    variables_init: ca.SX  # an expression of the original symbols giving each s its start value (min_k v_k)
    rows: ca.SX  # extra inequality rows, each >= 0
    notes: list = field(default_factory=list)  # what was done, for Result.extra


class SmoothOps:
    """The ``ops`` object given to ``kind.expr``; records abs and min uses as placeholders."""

    def __init__(self, abs_eps: float, softmin_temperature: float):
        self.abs_eps = float(abs_eps)
        self.softmin_temperature = float(softmin_temperature)
        self._abs = []  # (placeholder a (k,1), argument x (k,1))
        self._min = []  # (variable s (1,1), vector v (k,1))

    def abs(self, x):
        x = ca.SX(x)
        a = ca.SX.sym(f"abs{len(self._abs)}", x.shape[0], x.shape[1])
        self._abs.append((ca.vec(a), ca.vec(x)))
        return a

    def min(self, v):
        v = ca.vec(ca.SX(v))
        s = ca.SX.sym(f"epi{len(self._min)}")
        self._min.append((s, v))
        return s

    def max(self, v):
        """max_k v_k = -min_k (-v_k): an epigraph where g decreases in it (a minimized max), else
        the soft-min (finish checks which)."""
        return -self.min(-ca.vec(ca.SX(v)))

    def finish(self, objective: ca.SX, sign: float) -> Reformulated:
        """Resolve the placeholders of ``objective`` (= F); returns the smooth problem for g = sign * F."""
        g = sign * ca.SX(objective)
        notes = []
        a_all = [(a[j], x[j]) for a, x in self._abs for j in range(a.shape[0])]
        smooth_abs = {id(a): ca.sqrt(x**2 + self.abs_eps**2) for a, x in a_all}

        # 1. which epigraphs are valid: g affine and increasing in s
        epi, soft = [], []
        for s, v in self._min:
            slope = _const_value(ca.jacobian(g, s))
            (epi if slope is not None and slope > 0 else soft).append((s, v))

        # 2. epigraph rows, splitting abs placeholders that only enter decreasingly
        a_syms = [a for a, _ in a_all]
        in_objective = {id(a) for a in a_syms if ca.depends_on(g, a)}
        in_soft = {id(a) for a in a_syms for _, v in soft if ca.depends_on(v, a)}
        rows, variables = [], []
        n_split = 0
        for s, v in epi:
            variables.append(s)
            for k in range(v.shape[0]):
                r = v[k] - s
                split = [(a, x) for a, x in a_all if ca.depends_on(r, a)]
                can = (len(split) == 1 and id(split[0][0]) not in in_objective
                       and id(split[0][0]) not in in_soft and _decreasing_affine(r, split[0][0]))
                if can:
                    a, x = split[0]
                    rows += [ca.substitute(r, a, x), ca.substitute(r, a, -x)]
                    n_split += 1
                else:
                    rows.append(r)
        if n_split:
            notes.append(f"{n_split} epigraph rows c - |x| split exactly into c - x, c + x")

        # 2b. |x| entering g only affinely and decreasingly (a minimized sum of |torques|), in no
        # min: an exact epigraph of its own, t >= x, t >= -x (the optimum pushes t down to |x|)
        in_rows_or_min = {id(a) for a in a_syms for _, v in self._min if ca.depends_on(v, a)}
        abs_epi = []
        for a, x in a_all:
            if id(a) in in_objective and id(a) not in in_rows_or_min and _decreasing_affine(g, a):
                t = ca.SX.sym(f"abs_epi{len(abs_epi)}")
                abs_epi.append((a, t, x))
                rows += [t - x, t + x]
        if abs_epi:
            g = ca.substitute(g, ca.vertcat(*[a for a, _, _ in abs_epi]), ca.vertcat(*[t for _, t, _ in abs_epi]))
            notes.append(f"{len(abs_epi)} |x| minimized in a sum: exact epigraph t >= x, t >= -x")

        # 3. soft-min where the epigraph is not valid
        soft_sub = []
        for s, v in soft:
            T = self.softmin_temperature
            m = ca.mmin(v)
            soft_sub.append((s, m - T * ca.log(ca.sum1(ca.exp(-(v - m) / T)))))
        if soft:
            notes.append(f"{len(soft)} min not representable as an epigraph: soft-min with temperature "
                         f"{self.softmin_temperature:g}")

        def resolve(expr):
            for s, val in soft_sub:
                expr = ca.substitute(expr, s, val)
            if a_all:
                expr = ca.substitute(expr, ca.vertcat(*a_syms), ca.vertcat(*[smooth_abs[id(a)] for a in a_syms]))
            return expr

        left = ca.vertcat(g, *rows, *[v for _, v in soft])
        n_smoothed = sum(1 for a in a_syms if ca.depends_on(left, a))
        g = resolve(g)
        rows = [resolve(r) for r in rows]
        exact = ca.vertcat(*[ca.fabs(x) for _, x in a_all]) if a_all else None
        exact_min = []  # start values of the epigraph variables: the exact min_k v_k
        for s, v in epi:
            m = ca.mmin(v)
            exact_min.append(ca.substitute(m, ca.vertcat(*a_syms), exact) if a_all else m)
        if any(ca.depends_on(ca.vertcat(g, *rows), a) for a in a_syms):
            raise AssertionError("unresolved abs placeholder")
        if n_smoothed:
            notes.append(f"{n_smoothed} |x| smoothed as sqrt(x^2 + eps^2), eps = {self.abs_eps:g}")
        variables += [t for _, t, _ in abs_epi]
        exact_min += [ca.fabs(x) for _, _, x in abs_epi]  # start values of the abs epigraph variables
        return Reformulated(g, ca.vertcat(*variables) if variables else ca.SX(0, 1),
                            ca.vertcat(*exact_min) if exact_min else ca.SX(0, 1),
                            ca.vertcat(*rows) if rows else ca.SX(0, 1), notes)


def _const_value(e):
    e = ca.SX(e)
    if e.numel() != 1 or not e.is_constant():
        return None
    return float(ca.DM(e))


def _decreasing_affine(r, a) -> bool:
    d = ca.jacobian(r, a)
    val = _const_value(d) if not ca.depends_on(d, a) else None
    if val is None:
        # the coefficient may depend on other symbols (then not provably constant): refuse
        return False
    return val < 0
