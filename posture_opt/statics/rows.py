"""The statics constraint rows as CasADi expressions, for an NLP over (pose, q, wrenches).

Same variables and rows as the cvxpy program of equilibrium.py (its docstring states them):
per contact c its wrench in its own frame x_c = (f_c^local, m_c^local) (point contacts: f only,
m_c = 0), world wrench w_c = blockdiag(R_c, R_c) x_c with R_c, p_c from ``problem.f('fk')``,

    equalities (= 0):   sum_c R_c f_c^local - (0, 0, mg)                       force balance [N]
                        sum_c (p_c - p_cog) x (R_c f_c^local) + R_c m_c^local   moments about the COG [Nm]
    inequalities (>= 0): f_n                                                     unilateral, every contact
                        mu/sqrt2 f_n -+ f_x, mu/sqrt2 f_n -+ f_y                 pyramid, or
                        mu^2 f_n^2 - f_x^2 - f_y^2                               second-order cone (squared)
                        (w/2) f_n -+ m_x, (l/2) f_n -+ m_y                       CoP in the rectangle
                        mu (2/3) min(l, w)/2 f_n -+ m_z                          torsion (spec.torsion)
    push                P = -d . sum_{palms} R_c f_c^local                      [N]

with mg and the unit push direction d numbers (the spec's d by default) or CasADi symbols: the
compiled statics Functions (lp.py, balanced.py) and IPOPT's statics NLPs take both as inputs /
entries of ``p``, so that a new weight or direction compiles nothing again (problem/params.py);

and the torques tau = problem.f('torque_map')(pose, q, W) with W = (6, n_c) the world wrenches,
the one torque mapping (IPOPT), or the same sum from the contact Jacobians of a posture,
tau = sum_c J_c^T w_c (:func:`torque_ratio_rows`, the fast statics path of lp.py).

Each inequality row carries its family (``ineq_families``: "unilateral", "friction", "cop"), so
that a program can drop one. With second-order cones the friction row above is squared (not
affine in x); ``cones`` gives the same constraint as the affine triples (mu f_n, f_x, f_y) that
must lie in the second-order cone {(s, u) : ||u|| <= s}, the form a conic solver takes.
Every row is affine in x (pyramid cones) and so are the triples: lp.py reads the LP/SOCP data
off their Jacobians with respect to x. tests/test_push_max.py checks these rows against the
cvxpy solution and against :func:`posture_opt.statics.check_wrenches` at random postures.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .contacts import StaticsSpec


def local_slices(spec: StaticsSpec) -> list[slice]:
    """Slice of each contact's local wrench in x: 6 entries (surface) or 3 (point), in order."""
    out, k = [], 0
    for c in spec.contacts:
        n = 6 if c.surface else 3
        out.append(slice(k, k + n))
        k += n
    return out


@dataclass
class StaticsRows:
    W_world: ca.SX  # (6, n_c) world wrenches on the robot at the contact points
    equalities: ca.SX  # (6,) force [N] and moment [Nm] balance residuals
    inequalities: ca.SX  # (k,) each >= 0
    push_N: ca.SX  # scalar
    eq_names: tuple
    ineq_names: tuple
    ineq_families: tuple = ()  # per inequality row: "unilateral" | "friction" | "cop"
    cones: tuple = ()  # soc only: per contact the (3,) SX (mu f_n, f_x, f_y), in the second-order cone


def statics_rows(spec: StaticsSpec, T_world_c, p_cog, x, weight_N, push_direction=None) -> StaticsRows:
    """Rows of the statics program at a posture given by the contact frames T_world_c (list of
    4x4 CasADi expressions or numbers, robot-contact order), the COG p_cog (3,), the weight
    (a number or an SX scalar) [N] and the unit push direction d (3,) (numbers or an SX; None:
    the spec's), in terms of the local wrench vector x (n_x,) of :func:`local_slices`."""
    slices = local_slices(spec)
    W_cols, force, moment, push = [], ca.SX.zeros(3, 1), ca.SX.zeros(3, 1), ca.SX(0)
    ineq, names, families, cones = [], [], [], []
    if push_direction is None:
        push_direction = spec.push_direction
    d = ca.vec(push_direction if isinstance(push_direction, ca.SX) else ca.DM(np.asarray(push_direction, float)))
    for c, T, sl in zip(spec.contacts, T_world_c, slices):
        T = ca.SX(T)
        R, p = T[:3, :3], T[:3, 3]
        xc = x[sl]
        f_w = ca.mtimes(R, xc[:3])
        m_w = ca.mtimes(R, xc[3:6]) if c.surface else ca.SX.zeros(3, 1)
        W_cols.append(ca.vertcat(f_w, m_w))
        force += f_w
        moment += ca.cross(p - ca.vec(ca.SX(p_cog)), f_w) + m_w
        if c.pushes:
            push += -ca.dot(d, f_w)
        fx, fy, fn = xc[0], xc[1], xc[2]
        ineq.append(fn)
        names.append(f"{c.name} f_n")
        families.append("unilateral")
        if spec.cone == "pyramid":
            a = c.mu / np.sqrt(2.0)
            for comp, v in (("f_x", fx), ("f_y", fy)):
                ineq += [a * fn - v, a * fn + v]
                names += [f"{c.name} friction +{comp}", f"{c.name} friction -{comp}"]
                families += ["friction", "friction"]
        else:
            ineq.append(c.mu ** 2 * fn ** 2 - fx ** 2 - fy ** 2)
            names.append(f"{c.name} friction cone")
            families.append("friction")
            cones.append(ca.vertcat(c.mu * fn, fx, fy))
        if c.surface:
            bounds = [("m_x", xc[3], c.half_width_m), ("m_y", xc[4], c.half_length_m)]
            if spec.torsion:
                bounds.append(("m_z", xc[5], c.mu * c.torsion_radius_m))
            for comp, v, k in bounds:
                ineq += [k * fn - v, k * fn + v]
                names += [f"{c.name} cop +{comp}", f"{c.name} cop -{comp}"]
                families += ["cop", "cop"]
    eq = ca.vertcat(force - ca.vertcat(0.0, 0.0, weight_N), moment)
    return StaticsRows(ca.horzcat(*W_cols), eq, ca.vertcat(*ineq), push,
                       ("force x", "force y", "force z", "moment x", "moment y", "moment z"), tuple(names),
                       tuple(families), tuple(cones))


def torque_ratio_rows(spec: StaticsSpec, J_c, W_world, tau_max_Nm, n_joints: int, tau_gravity_Nm=None) -> ca.SX:
    """tau_i / tau_max_i (n_joints,) of the world wrenches W_world (6, n_c): tau = sum_c J_c^T w_c
    (+ tau_gravity_Nm (n,), the weights' torques, when given),
    the sum of problem.f('torque_map'), from the contact Jacobians J_c (list of 6 x n_joints) of
    a posture. Only the columns of c's own chain enter: the others are zero (a contact moves
    only the joints between it and the base), and leaving them out keeps them out of the
    rows' sparsity."""
    tau = ca.SX.zeros(n_joints, 1)
    for k, (c, J) in enumerate(zip(spec.contacts, J_c)):
        chain = list(c.chain)
        J = ca.SX(J)
        part = ca.mtimes(J[:, chain].T, W_world[:, k])
        for r, j in enumerate(chain):
            tau[j] += part[r]
    if tau_gravity_Nm is not None:
        tau = tau + ca.vec(ca.SX(tau_gravity_Nm))
    return tau / ca.vec(ca.SX(tau_max_Nm))


def rows_function(spec: StaticsSpec, n_contacts: int, weight_N: float) -> ca.Function:
    """Numeric form: (T_1..T_n (4x4), p_cog (3), x) -> (W, eq, ineq, push), for checks."""
    Ts = [ca.SX.sym(f"T{k}", 4, 4) for k in range(n_contacts)]
    p = ca.SX.sym("p_cog", 3)
    x = ca.SX.sym("x", local_slices(spec)[-1].stop)
    r = statics_rows(spec, Ts, p, x, weight_N)
    return ca.Function("statics_rows", [*Ts, p, x], [r.W_world, r.equalities, r.inequalities, r.push_N])
