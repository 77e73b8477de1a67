"""``solve --json`` and ``compare``'s results.json report the same torques and contact wrenches at
the same answer of an equilibrium problem (issue 21 item 5).

The largest-push LP's optimal wrenches are not unique; the statics programs' persistent Clarabel
solver once kept its first problem's equilibration, so the wrenches it chose at a posture hung on
the postures solved before (0.25 Nm apart between solve and compare). The same GA profile, run by
``solve`` alone and by ``compare`` after another profile, must now give the same design, the same
torques (also those of the report's statics block) and the same wrenches, to 1e-9."""

import json

import numpy as np
import pytest

from posture_opt.cli import main

from conftest import PROBLEMS, SOLVERS

TOL = 1e-9


def small_ga(tmp_path, name, population, generations):
    text = (SOLVERS / "ga-tuned.yaml").read_text()
    text = text.replace("population: 60", f"population: {population}").replace(
        "generations: 150", f"generations: {generations}")
    path = tmp_path / f"{name}.yaml"
    path.write_text(text.replace("name: ga-tuned", f"name: {name}"))
    return path


def torques(joints):
    return np.array([j["torque_Nm"] for j in joints], float)


def wrenches(contacts):
    return np.array([c["force_N"] + c["moment_Nm"] for c in contacts], float)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("agree")
    first, second = small_ga(tmp, "ga-first", 12, 3), small_ga(tmp, "ga-second", 16, 4)
    problem = PROBLEMS / "push-max.yaml"
    assert main(["compare", str(problem), "--solver", str(first), "--solver", str(second), "--seed", "5",
                 "--out", str(tmp / "report")]) == 0
    compared = json.loads((tmp / "report" / "results.json").read_text())
    out = tmp / "solve"
    assert main(["solve", str(problem), "--solver", str(second), "--seed", "5", "--out", str(out)]) == 0
    solved = json.loads((out / "result.json").read_text())
    return solved, next(r for r in compared["results"] if r["solver"] == "ga-second")


def test_same_design_same_torques(runs):
    solved, compared = runs
    assert solved["design"] == compared["design"]
    np.testing.assert_allclose(torques(solved["joints"]), torques(compared["joints"]), rtol=0, atol=TOL)
    # and the report's statics block (study/statics_data.py) computes them the same way
    np.testing.assert_allclose(torques(compared["joints"]), compared["statics"]["push"]["torques_Nm"], rtol=0,
                               atol=TOL)


def test_contact_wrenches_at_the_answer(runs):
    solved, compared = runs
    W = wrenches(solved["contacts"])
    assert [c["name"] for c in solved["contacts"]] == ["r_sole", "l_sole", "r_palm", "l_palm"]
    np.testing.assert_allclose(W, wrenches(compared["contacts"]), rtol=0, atol=TOL)
    np.testing.assert_allclose(W.T, np.asarray(compared["statics"]["push"]["wrenches_world"]).T, rtol=0, atol=TOL)
    # they hold the robot: the net force is its weight, upwards (360 N), and the palms' push is P*
    np.testing.assert_allclose(W[:, :3].sum(axis=0), [0.0, 0.0, 360.0], atol=1e-6)
    assert -W[2:, 0].sum() == pytest.approx(solved["objective"]["value"], rel=1e-9)


def test_fixed_forces_are_the_problems(tmp_path, capsys):
    ga = small_ga(tmp_path, "ga-tiny", 8, 2)
    assert main(["solve", str(PROBLEMS / "paper-case1.yaml"), "--solver", str(ga), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    forces = {c["name"]: c["force_N"] for c in data["contacts"]}  # Table 2's, as paper-case1.yaml writes them
    assert forces == {"r_sole": [80, 0, 180], "l_sole": [80, 0, 180], "r_palm": [-80, 0, 0], "l_palm": [-80, 0, 0]}
    assert all(c["moment_Nm"] == [0, 0, 0] for c in data["contacts"])
