"""The fast statics path (posture_opt/statics/lp.py: Clarabel on the CasADi rows' data) against
the reference, cvxpy's ``Problem.solve`` on the program of equilibrium.py: the largest push at
>= 300 random postures of push-max (random designs within its bounds where the IK reaches, and
the same postures with the joints perturbed, so that the contact frames turn and some programs
are infeasible), pyramids and second-order cones; the program data against independent numpy
rows; a batch against one posture at a time."""

import numpy as np
import pytest

from posture_opt.problem.build import load_problem
from posture_opt.statics import Statics, check_wrenches, net_wrench, push_of, statics_spec, torques_of
from posture_opt.statics.contacts import PostureBatch
from posture_opt.statics.rows import local_slices

from conftest import PROBLEMS

WEIGHT = 360.0
RTOL = 1e-7  # the agreement of the largest push, relative
N_DESIGNS = 220  # random designs drawn; about 3/4 reach: ~165 postures, twice (as reached, perturbed)


@pytest.fixture(scope="module")
def problem():
    return load_problem(PROBLEMS / "push-max.yaml")


@pytest.fixture(scope="module")
def postures(problem):
    """Postures of random push-max designs (numpy seed 3) where the planar IK reaches exactly,
    then the same postures with every joint moved by N(0, 0.15 rad): no longer at the contact
    targets, but a posture all the same for the statics (frames, COG and Jacobians from fk)."""
    rng = np.random.default_rng(3)
    D = problem.lower + (problem.upper - problem.lower) * rng.random((N_DESIGNS, problem.n_design))
    poses = np.tile(np.asarray(problem.fixed_pose, float), (N_DESIGNS, 1))
    for j, v in enumerate(problem.design):
        poses[:, v.index] = D[:, j]
    ik = problem.f("ik").map(N_DESIGNS).call({"pose": poses.T})
    reach = ((np.array(ik["reach_margin"]).min(axis=0) >= 0) & (np.abs(np.array(ik["lateral_error_m"])).max(axis=0)
             <= 1e-9) & (np.array(ik["limit_excess_rad"]).max(axis=0) <= 0))
    poses, q = poses[reach], np.array(ik["q"]).T[reach]
    q_moved = q + rng.normal(0.0, 0.15, q.shape)
    return PostureBatch(problem)(np.vstack([poses, poses]), np.vstack([q, q_moved]))


def solvers(problem, cone):
    spec = statics_spec(problem, cone, torsion=True)
    return Statics(spec, problem.robot.n_joints), Statics(spec, problem.robot.n_joints, direct=False)


def agreement(fast, ref):
    """Max relative difference of the optimal values; statuses must agree and the paths be the two."""
    worst = 0.0
    for f, r in zip(fast, ref):
        assert (f.status, f.path, r.path) == (r.status, "direct", "cvxpy"), (f, r)
        if r.ok:
            worst = max(worst, abs(f.value - r.value) / max(abs(r.value), 1.0))
        else:
            assert f.value is None and f.W_world is None and f.tau_Nm is None
    return worst


def test_largest_push_equals_cvxpy_at_300_postures(problem, postures):
    assert len(postures) >= 300
    fast, ref = solvers(problem, "pyramid")
    F = fast.solve_batch(postures, WEIGHT, None, "max_push")
    R = [ref.solve(d, WEIGHT, None, "max_push") for d in postures]
    assert agreement(F, R) <= RTOL
    statuses = {s: sum(r.status == s for r in R) for s in ("optimal", "infeasible")}
    assert statuses["optimal"] >= 250 and statuses["infeasible"] >= 1, statuses  # both kinds were compared
    for d, f in zip(postures, F):  # and the fast answer satisfies every row, checked in numpy
        if f.ok:
            v = check_wrenches(fast.spec, d, f.W_world, WEIGHT)
            assert max(v["force_balance_N"], v["moment_balance_Nm"]) < 1e-6
            assert max(v["unilateral_N"], v["friction_N"], v["cop_Nm"]) < 1e-7 * WEIGHT
            assert v["torque_ratio_excess"] < 1e-7


def test_second_order_cones_on_the_fast_path(problem, postures):
    fast, ref = solvers(problem, "soc")
    few = postures[::8]
    F = fast.solve_batch(few, WEIGHT, None, "max_push")
    assert agreement(F, [ref.solve(d, WEIGHT, None, "max_push") for d in few]) <= RTOL


@pytest.mark.parametrize("objective, push_N, drop", [
    ("feasibility", 100.0, ()), ("max_ratio", 100.0, ()), ("max_push", None, ("torque_limits", "cop")),
    ("max_ratio", 60.0, ("torque_limits",)), ("feasibility", 100.0, ("balance",)),
], ids=["feasibility", "max_ratio", "max_push-no-limits-no-cop", "max_ratio-no-limits", "feasibility-no-balance"])
@pytest.mark.parametrize("cone", ["pyramid", "soc"])
def test_other_linear_programs(problem, postures, cone, objective, push_N, drop):
    """The other linear-objective programs agree in status everywhere; in value to the solvers'
    accuracy (the largest torque ratio: interior-point solutions are ~1e-6 apart there)."""
    fast, ref = solvers(problem, cone)
    few = postures[::12]
    F = fast.solve_batch(few, WEIGHT, push_N, objective, drop)
    assert agreement(F, [ref.solve(d, WEIGHT, push_N, objective, drop) for d in few]) <= 1e-5


def test_batch_equals_one_by_one(problem, postures):
    """The mapped data of a batch are the single posture's data bit for bit, and a batch's
    answers are those of one posture at a time (both solvers first built on the same posture)."""
    few = postures[:40]
    batch, single = solvers(problem, "pyramid")[0], solvers(problem, "pyramid")[0]
    lp = batch.fast_lp("max_push")
    C, A, B = lp.data(few, WEIGHT, None)
    for i, d in enumerate(few[:5]):
        c, a, b = lp.data([d], WEIGHT, None)
        np.testing.assert_array_equal(c[0], C[i]), np.testing.assert_array_equal(a[0], A[i])
        np.testing.assert_array_equal(b[0], B[i])
    for f, s in zip(batch.solve_batch(few, WEIGHT, None, "max_push"), (single.solve(d, WEIGHT, None, "max_push")
                                                                        for d in few)):
        assert f.status == s.status
        if f.ok:
            assert f.value == pytest.approx(s.value, rel=1e-12)


@pytest.mark.parametrize("cone", ["pyramid", "soc"])
def test_data_are_the_rows(problem, postures, cone):
    """b - A z at random wrenches z: the balance residuals of net_wrench, then (as multisets) the
    unilateral, friction, CoP/torsion and torque-limit rows computed here in numpy, then the
    cones' (mu f_n, f_x, f_y); -c.z is the push (push_of)."""
    st = solvers(problem, cone)[0]
    lp = st.fast_lp("max_push")
    spec, slices = st.spec, local_slices(st.spec)
    rng = np.random.default_rng(5)
    for d in postures[::40]:
        c, a, b = (v[0] for v in lp.data([d], WEIGHT, None))
        x = rng.normal(0.0, 50.0, lp.n_x)
        s = b - lp.A_of(a) @ x
        W = np.zeros((6, len(spec.contacts)))
        ineq, cones = [], []
        for k, (cm, sl) in enumerate(zip(spec.contacts, slices)):
            R = d.R_world_c[k]
            f = x[sl.start:sl.start + 3]
            m = x[sl.start + 3:sl.stop] if cm.surface else np.zeros(3)
            W[:3, k], W[3:, k] = R @ f, R @ m
            ineq.append(f[2])
            if cone == "pyramid":
                a_ = cm.mu / np.sqrt(2.0)
                ineq += [a_ * f[2] - f[0], a_ * f[2] + f[0], a_ * f[2] - f[1], a_ * f[2] + f[1]]
            else:
                cones.append([cm.mu * f[2], f[0], f[1]])
            if cm.surface:
                for v, h in ((m[0], cm.half_width_m), (m[1], cm.half_length_m), (m[2], cm.mu * cm.torsion_radius_m)):
                    ineq += [h * f[2] - v, h * f[2] + v]
        ratio = torques_of(d, W) / d.tau_max_Nm
        ineq += list(1 - ratio) + list(1 + ratio)
        force, moment = net_wrench(d, W, WEIGHT)
        np.testing.assert_allclose(s[:6], np.r_[force, moment], rtol=1e-12, atol=1e-9)
        m_in = len(ineq)
        np.testing.assert_allclose(np.sort(s[6:6 + m_in]), np.sort(ineq), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(s[6 + m_in:].reshape(-1, 3), np.reshape(cones, (-1, 3)), rtol=1e-12, atol=1e-9)
        assert -c @ x == pytest.approx(push_of(spec, W), rel=1e-12)


def test_fast_path_needs_no_cvxpy():
    """The largest push through problem.evaluate (the GA's, the grid's path) imports no cvxpy:
    the reference program is built, and cvxpy imported (~1 s), only when an answer needs it."""
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys; from posture_opt.problem.build import load_problem; "
            f"p = load_problem({str(PROBLEMS / 'push-max.yaml')!r}); v = p.evaluate(p.initial_design)['objective']; "
            "print(float(v[0]), 'cvxpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[1]).stdout.split()
    assert float(out[0]) == pytest.approx(128.40351, abs=1e-4) and out[1] == "False", out
