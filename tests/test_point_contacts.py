"""Point contacts under forces: equilibrium (issue 10 item 4, statics side): the paper robot with
point palms (tests/reference/humanoid18-point-palms.yaml, problem push-max-point-palms.yaml, wrists
locked). A point contact takes 3 force unknowns, no moment, in a friction cone about the target
frame's +z (the palms: -x). Checked: the LP fast path against the cvxpy reference at random
postures; the wrenches against equilibrium, the cones and zero moments in numpy; a frictionless
palm's force along -x exactly (by hand: a normal force only); the cone binding at the initial
posture; IPOPT's push NLP against the grid; bad inputs; the statics tables."""

import math

import numpy as np
import pytest
import yaml

from posture_opt.backends import grid
from posture_opt.backends.ipopt import backend as ipopt
from posture_opt.backends.base import Profile, gap
from posture_opt.cli import main
from posture_opt.errors import InputError
from posture_opt.problem.build import load_problem
from posture_opt.report.tables import contacts_table
from posture_opt.statics import Statics, check_wrenches, push_of, statics_spec
from posture_opt.statics.contacts import PostureBatch, posture_data

from conftest import PROBLEMS

REFERENCE = PROBLEMS.parent / "tests" / "reference"
PROBLEM = REFERENCE / "push-max-point-palms.yaml"
WEIGHT = 360.0
PALMS = (2, 3)  # r_palm, l_palm in robot-contact order
N_DESIGNS = 60


@pytest.fixture(scope="module")
def problem():
    return load_problem(PROBLEM)


@pytest.fixture(scope="module")
def postures(problem):
    """Random designs (numpy seed 11) where the numerical IK closes every contact."""
    rng = np.random.default_rng(11)
    D = problem.lower + (problem.upper - problem.lower) * rng.random((N_DESIGNS, problem.n_design))
    poses, qs = [], []
    for d in D:
        ev = problem.evaluate(d)
        if problem.violations(ev).kinematic_ok[0]:
            poses.append(np.ravel(ev["pose"]))
            qs.append(np.ravel(ev["q"]))
    return PostureBatch(problem)(np.array(poses), np.array(qs))


def test_point_palms_have_three_unknowns_and_the_target_normal(problem, postures):
    spec = statics_spec(problem)
    assert [c.closure for c in spec.contacts] == ["surface", "surface", "point", "point"]
    assert [c.surface for c in spec.contacts] == [True, True, False, False]
    R_target = problem.contacts[PALMS[0]].R_world
    assert R_target[:, 2] == pytest.approx([-1.0, 0.0, 0.0], abs=1e-15)  # rpy [0, -90, 0]: normal -x
    tilted = 0
    for d in postures:
        T_fk = np.array(problem.f("fk")(d.pose, d.q)[PALMS[0]])
        tilted += np.max(np.abs(T_fk[:3, :3] - R_target)) > 1e-3  # the hand's own frame turns with the arm
        assert np.array_equal(d.R_world_c[PALMS[0]], R_target)  # the statics take the target's
        one = posture_data(problem, d.pose, d.q)
        assert np.array_equal(one.R_world_c, d.R_world_c) and np.allclose(one.p_world_c, d.p_world_c, atol=1e-14)
    assert tilted >= len(postures) // 2  # so the choice of frame matters on these postures


@pytest.mark.parametrize("cone", ["pyramid", "soc"])
def test_largest_push_fast_path_equals_cvxpy(problem, postures, cone):
    assert len(postures) >= 30
    spec = statics_spec(problem, cone, torsion=True)
    fast, ref = Statics(spec, problem.robot.n_joints), Statics(spec, problem.robot.n_joints, direct=False)
    F = fast.solve_batch(postures, WEIGHT, None, "max_push")
    worst, n_ok = 0.0, 0
    for d, f in zip(postures, F):
        r = ref.solve(d, WEIGHT, None, "max_push")
        assert (f.status, f.path, r.path) == (r.status, "direct", "cvxpy")
        if not r.ok:
            continue
        n_ok += 1
        worst = max(worst, abs(f.value - r.value) / abs(r.value))
        v = check_wrenches(spec, d, f.W_world, WEIGHT)
        assert max(v["force_balance_N"], v["moment_balance_Nm"]) < 1e-6
        assert max(v["unilateral_N"], v["friction_N"], v["cop_Nm"]) < 1e-7 * WEIGHT
        assert v["torque_ratio_excess"] < 1e-7
        # independently of check_wrenches: each palm's world moment is exactly 0, its force in the
        # cone about -x (local x = world +z, local y = world y, f_n = -f_x world)
        for k in PALMS:
            assert np.all(f.W_world[3:, k] == 0.0)
            fx, fy, fz = f.W_world[:3, k]
            mu = spec.contacts[k].mu
            assert -fx >= -1e-9
            if cone == "pyramid":
                assert max(abs(fy), abs(fz)) <= mu / math.sqrt(2.0) * -fx + 1e-7
            else:
                assert math.hypot(fy, fz) <= mu * -fx + 1e-7
        # the push is the palms' normal forces (d = +x)
        assert f.value == pytest.approx(-(f.W_world[0, 2] + f.W_world[0, 3]), rel=1e-12)
    assert n_ok >= 30
    # the LP to 1e-9; the cones through two interior-point conic solvers (Clarabel, cvxpy's) to 1e-8
    assert worst <= (1e-9 if cone == "pyramid" else 1e-8), worst


def test_the_palm_cone_binds_at_the_initial_posture(problem):
    """By hand: the largest push at the initial posture leans on the palms' friction, |f_z| =
    mu/sqrt2 f_n, f_n = -f_x (the pyramid's face about the normal -x); with mu_palm = 0 every palm
    force is a pure normal force, (-f_n, 0, 0), and the push is the sum of the two f_n."""
    ev = problem.evaluate(problem.initial_design)
    data = posture_data(problem, ev["pose"], ev["q"])
    spec = statics_spec(problem)
    r = Statics(spec, problem.robot.n_joints).solve(data, WEIGHT, None, "max_push")
    assert r.ok
    for k in PALMS:
        fx, fz = r.W_world[0, k], r.W_world[2, k]
        assert abs(fz) == pytest.approx(0.5 / math.sqrt(2.0) * -fx, rel=1e-7)
    frictionless = statics_spec(problem, mu={"palm": 0.0})
    r0 = Statics(frictionless, problem.robot.n_joints).solve(data, WEIGHT, None, "max_push")
    assert r0.ok and 0 < r0.value < r.value
    for k in PALMS:
        assert np.max(np.abs(r0.W_world[1:, k])) <= 1e-9 * WEIGHT and r0.W_world[0, k] < 0
    assert push_of(frictionless, r0.W_world) == pytest.approx(-(r0.W_world[0, 2] + r0.W_world[0, 3]), rel=1e-12)


def _profile(module, **options):
    return Profile(f"test-{module.name}", module.name, "", module.Options(**options))


def test_ipopt_push_nlp_and_the_grid_agree(problem):
    r_ip = ipopt.solve(problem, _profile(ipopt, n_starts=2), 0)
    r_gr = grid.solve(problem, _profile(grid, resolution=5, top_k=1, points=3, iterations=8, boundary_lines=0), 0)
    F0 = problem.evaluate(problem.initial_design)["objective"][0]
    for res in (r_ip, r_gr):
        assert res.found and res.max_violation <= 1e-8, (res.status, res.message)
    # the push NLP: 6 + 6 local unknowns at the soles, 3 + 3 at the palms; palm rows: 1 + 4 each
    assert "18 local wrench variables" in r_ip.extra["reformulation"][0]
    assert "32 cone/CoP rows" in r_ip.extra["reformulation"][0]
    best = max(r_ip.objective_value, r_gr.objective_value)
    assert best > F0 + 10.0  # a real improvement over the initial posture
    for res in (r_ip, r_gr):
        assert 0 <= gap(problem, res.objective_value, best, F0) < 1e-3, (res.objective_value, best)
    # IPOPT's answer: the LP's largest push at its posture, its palms without a moment
    ev = problem.evaluate(r_ip.design)
    data = posture_data(problem, ev["pose"], ev["q"])
    lp = Statics(statics_spec(problem), problem.robot.n_joints).solve(data, WEIGHT, None, "max_push")
    assert lp.value == pytest.approx(r_ip.objective_value, rel=1e-9)
    assert np.all(lp.W_world[3:, list(PALMS)] == 0.0)


def test_point_contact_with_a_support_rectangle_is_refused(tmp_path, capsys):
    text = (REFERENCE / "humanoid18-point-palms.yaml").read_text()
    old = "kind: palm, closure: point, parent: r_wrist_pitch, length_m: 0.10}"
    assert old in text
    bad = tmp_path / "bad-robot.yaml"
    bad.write_text(text.replace(old, old[:-1] + ", support_rectangle: {length_m: 0.05, width_m: 0.05}}"))
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad-robot.yaml:" in err and "contacts[2]" in err and "a point contact without support_rectangle" in err
    assert "Traceback" not in err
    with pytest.raises(InputError, match="support rectangle of r_palm.*a point contact takes a force only"):
        statics_spec(load_problem(PROBLEM), support={"r_palm": (0.05, 0.05)})


def test_point_contact_moment_under_fixed_forces_exits_2(tmp_path, capsys):
    data = yaml.safe_load(PROBLEM.read_text())
    data["robot"] = str(REFERENCE / "humanoid18-point-palms.yaml")
    data["forces"] = "fixed"
    data.pop("statics")
    data["objective"] = {"kind": "min_remaining_torque", "sense": "maximize"}
    data["constraints"] = ["torque_limits", "ik_exists"]
    for name, f in (("r_sole", [-45, 0, 180]), ("l_sole", [-45, 0, 180]), ("r_palm", [45, 0, 0]),
                    ("l_palm", [45, 0, 0])):
        data["contacts"][name]["force_N"] = f
    data["contacts"]["l_palm"]["moment_Nm"] = [0, 2, 0]
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert "contacts.l_palm.moment_Nm" in err and "no moment at point contact 'l_palm'" in err
    assert "Traceback" not in err


def test_statics_tables_print_no_moment_for_point_contacts(problem, capsys):
    assert main(["statics", str(PROBLEM)]) == 0
    rows = {line.split()[0]: line.split() for line in capsys.readouterr().out.splitlines()
            if line.split() and line.split()[0] in ("r_sole", "r_palm", "l_palm")}
    for palm in ("r_palm", "l_palm"):
        assert rows[palm][4:7] == ["-", "-", "-"]  # fx fy fz, then no mx my mz
        assert rows[palm][-1] == "-"  # no CoP
    assert rows["r_sole"][4] != "-"
    moments = {row[0]: row[-1] for row in contacts_table(problem).rows}
    assert moments["r_palm"] == moments["l_palm"] == "none (point contact)"
    assert moments["r_sole"] == "solved from equilibrium"
