"""The ``solve`` command: JSON form, --out files, exit statuses 0 / 3 / 2."""

import csv
import json

import pytest

from posture_opt.cli import main

from conftest import PROBLEMS, SOLVERS

SOLVE_KEYS = {"problem", "solver", "backend", "status", "objective", "design", "joints", "metrics",
              "max_violation", "wall_time_s", "evaluations", "seed"}


@pytest.fixture
def small_ga(tmp_path):
    text = (SOLVERS / "ga-tuned.yaml").read_text()
    text = text.replace("population: 60", "population: 20").replace("generations: 150", "generations: 10")
    path = tmp_path / "small-ga.yaml"
    path.write_text(text.replace("name: ga-tuned", "name: small-ga"))
    return path


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_json_has_every_key_and_out_writes_json_and_csv(capsys, tmp_path, small_ga):
    out_dir = tmp_path / "out"
    code, out, _ = run(capsys, "solve", PROBLEMS / "paper-case1.yaml", "--solver", small_ga, "--seed", 3, "--json",
                       "--out", out_dir)
    assert code == 0
    data = json.loads(out)
    assert SOLVE_KEYS <= set(data)
    assert data["backend"] == "ga" and data["status"] == "feasible" and data["seed"] == 3
    assert set(data["design"]) == {"Px", "Pz", "Ry_deg"}
    assert data["objective"]["name"] == "rate_of_remaining_torque"
    assert data["evaluations"] == 20 * 11
    assert json.loads((out_dir / "result.json").read_text()) == data
    rows = list(csv.DictReader((out_dir / "history.csv").open()))
    assert len(rows) == 11 and "n_feasible" in rows[0]
    # the JSON's numbers are those of the design, recomputed by evaluate
    code, out2, _ = run(capsys, "evaluate", PROBLEMS / "paper-case1.yaml", "--json", "--pose",
                        ",".join(f"{k[:2]}={v!r}" for k, v in data["design"].items()))
    ev = json.loads(out2)
    assert ev["objective"]["value"] == pytest.approx(data["objective"]["value"], rel=1e-12)


def test_text_summary(capsys, small_ga):
    code, out, _ = run(capsys, "solve", PROBLEMS / "paper-case3.yaml", "--solver", small_ga)
    assert code == 0 and "paper-case3 with small-ga (ga): feasible" in out and "min_remaining_torque" in out


def test_no_feasible_answer_exits_3_and_still_writes(capsys, tmp_path, small_ga):
    src = (PROBLEMS / "paper-case1.yaml").read_text()
    bad = src.replace("Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}",
                      "Px: {lower: -0.60, upper: -0.50, unit: m, initial: -0.55}")
    assert bad != src
    prob = PROBLEMS / "paper-case1.yaml"
    path = tmp_path / "far.yaml"
    robot = prob.parent / "robots" / "humanoid18.yaml"
    path.write_text(bad.replace("robot: robots/humanoid18.yaml", f"robot: {robot}"))
    code, out, _ = run(capsys, "solve", path, "--solver", small_ga, "--json", "--out", tmp_path / "o")
    assert code == 3
    data = json.loads(out)
    assert data["status"] == "infeasible" and data["message"]
    assert json.loads((tmp_path / "o" / "result.json").read_text())["status"] == "infeasible"


def test_unwritable_out_is_bad_input_before_solving(capsys, tmp_path, small_ga, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("x")

    monkeypatch.setattr("posture_opt.solving.runner.run_profile",
                        lambda *a, **k: pytest.fail("solved before checking --out"))
    code, out, err = run(capsys, "solve", PROBLEMS / "paper-case1.yaml", "--solver", small_ga, "--out", blocker / "sub")
    assert code == 2 and "--out" in err and out == ""


@pytest.mark.parametrize("edit,fragment", [
    (("backend: ga", "backend: annealing"), "'annealing'"),
    (("population: 20", "populaton: 20"), "populaton"),
    (("population: 20", "population: many"), "options.population"),
], ids=["unknown-backend", "unknown-option", "wrong-type"])
def test_bad_profile(capsys, tmp_path, small_ga, edit, fragment):
    small_ga.write_text(small_ga.read_text().replace(*edit))
    code, out, err = run(capsys, "solve", PROBLEMS / "paper-case1.yaml", "--solver", small_ga)
    assert code == 2 and fragment in err and err.startswith("error: ")


def test_problem_without_objective_is_bad_input(capsys, small_ga):
    code, _, err = run(capsys, "solve", PROBLEMS / "paper-initial.yaml", "--solver", small_ga)
    assert code == 2 and "objective" in err


def test_unreachable_final_posture_reports_no_numbers(capsys, tmp_path, small_ga):
    """An infeasible answer whose limbs miss their contacts carries no torques or metrics."""
    src = (PROBLEMS / "paper-case1.yaml").read_text()
    path = tmp_path / "high.yaml"
    path.write_text(src.replace("Pz: {lower: 0.6,  upper: 0.8,  unit: m,   initial: 0.75}",
                                "Pz: {lower: 1.5,  upper: 1.7,  unit: m,   initial: 1.6}")
                    .replace("robot: robots/humanoid18.yaml", f"robot: {PROBLEMS / 'robots' / 'humanoid18.yaml'}"))
    code, out, _ = run(capsys, "solve", path, "--solver", small_ga, "--json")
    data = json.loads(out)
    assert code == 3 and data["status"] == "infeasible"
    assert data["metrics"] is None and data["objective"]["value"] is None
    assert all(j["torque_Nm"] is None for j in data["joints"]) and data["max_violation"] > 0.1
