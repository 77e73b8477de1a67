"""Every committed report re-renders byte for byte from its results, solving nothing (issue 18, item 4).

Each committed results.json (reports/*/results.json, reports/*/*/results.json: a comparison's, or
the reproduce index's, which renders its cases with it) and each sweep's sweep.json is rendered by
``posture_opt.report.from_results.render_from_results`` into a temporary folder while every entry point
that solves or evaluates in batch raises: the backends' solve functions and their registry, the
runner and the tie-break, the statics programs (cvxpy, the Clarabel fast path, the balanced
objective's program, the largest push), the problem's batch evaluation (and its single-design
evaluation: a rendered posture comes from its recorded joint angles), the compiled batch caller,
CasADi's NLP solvers, the trajectory planner and every computing function of study/. Every file
of the committed folder (but timings.json, wall times) must come out the same bytes, and no
other file may appear.
"""

from __future__ import annotations

import importlib
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REPORTS = ROOT / "reports"
NOT_RENDERED = {"timings.json", ".posture-opt-report", ".gitignore"}  # wall times (never committed), and the
# two files of report/atomic.py's stage (the command's, not the render's)

# (module, attribute) of every entry point that solves, runs a linear program or evaluates in batch;
# "Class.method" patches a method. Their other names (``from x import f``) are patched too.
SOLVING_BY_MODULE = {
    "posture_opt.backends.registry": "get_backend",
    "posture_opt.backends.ga": "solve",
    "posture_opt.backends.cmaes": "solve",
    "posture_opt.backends.grid": "solve",
    "posture_opt.backends.nsga2": "solve",
    "posture_opt.backends.ipopt.backend": "solve",
    "posture_opt.backends.ipopt.eps": "solve",
    "posture_opt.solving.runner": "run_profile",
    "posture_opt.solving.tiebreak": "apply",
    "posture_opt.solving.tiebreak_nlp": "choose extent",
    "posture_opt.statics.equilibrium": "Statics.solve Statics.solve_batch Statics.distribute Statics._solve_cvxpy",
    "posture_opt.statics.lp": "StaticsLP.solve_many StaticsLP._new_solver",
    "posture_opt.statics.design": "PushObjective.fill PushObjective.many BalancedObjective.solve",
    "posture_opt.statics.largest_push": "largest_push push_bisection",
    "posture_opt.statics.overview": "statics_summary",
    "posture_opt.statics.tradeoff": "PushTradeoff.values at_push",
    "posture_opt.problem.types": ("PostureProblem.evaluate PostureProblem.evaluate_q PostureProblem.evaluate_batch "
                                  "PostureProblem.evaluate_batch_mapped"),
    "posture_opt.numerics.fastcall": "compiled_batch",
    "posture_opt.trajectory.plan": "plan_trajectory",
    "posture_opt.study.run": "run_comparison compute_statics case_optima",
    "posture_opt.study.comparison": "build_comparison",
    "posture_opt.study.analyses": "analyse",
    "posture_opt.study.landscape": "slices contour",
    "posture_opt.study.optimum_set": "optimum_set",
    "posture_opt.study.paper": "reference_posture",
    "posture_opt.study.fronts": "pareto_block drawn_postures",
    "posture_opt.study.statics_data": "push_block fixed_force_block",
    "posture_opt.study.sweep_run": "run_sweep solve_point",
    "casadi": "nlpsol",
    "cvxpy": "Problem.solve",
    "clarabel": "DefaultSolver",
}
SOLVING = [(m, a) for m, attrs in SOLVING_BY_MODULE.items() for a in attrs.split()]


def _raiser(name):
    def solving(*args, **kwargs):
        raise AssertionError(f"render called {name}")

    return solving


@pytest.fixture
def nothing_solves(monkeypatch):
    """Every SOLVING entry point, and every other module attribute bound to the same object, raises."""
    replaced = {}
    for module_name, attr in SOLVING:
        module = importlib.import_module(module_name)
        owner, name = module, attr
        if "." in attr:
            cls, name = attr.split(".")
            owner = getattr(module, cls)
        original = getattr(owner, name)
        monkeypatch.setattr(owner, name, _raiser(f"{module_name}.{attr}"))
        if owner is module:
            replaced[id(original)] = (original, f"{module_name}.{attr}")
    for mod in list(sys.modules.values()):  # the names bound by ``from x import f``
        if not getattr(mod, "__name__", "").startswith("posture_opt"):
            continue
        for key, value in list(vars(mod).items()):
            if id(value) in replaced and value is replaced[id(value)][0]:
                monkeypatch.setattr(mod, key, _raiser(replaced[id(value)][1]))


def committed_sources() -> list[Path]:
    """Every committed results.json and sweep.json but those of cases an index renders."""
    found = sorted(REPORTS.glob("*/results.json")) + sorted(REPORTS.glob("*/*/results.json"))
    in_index = set()
    for path in found:
        js = json.loads(path.read_text(encoding="utf-8"))
        if "index" in js:
            in_index |= {path.parent / case / "results.json" for case in js["cases"]}
    return [p for p in found if p not in in_index] + sorted(REPORTS.glob("*/sweep.json"))


def files_under(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and p.name not in NOT_RENDERED}


def test_every_committed_report_is_found():
    sources = [str(p.relative_to(REPORTS)) for p in committed_sources()]
    assert "paper/results.json" in sources and "push-max/results.json" in sources
    assert "sweep-box-height/sweep.json" in sources and "paper/case1/results.json" not in sources
    assert len(sources) >= 11


@pytest.mark.parametrize("source", committed_sources(), ids=lambda p: str(p.parent.relative_to(REPORTS)))
def test_committed_report_renders_byte_for_byte(source, tmp_path, monkeypatch, nothing_solves):
    from posture_opt.report.from_results import render_from_results

    monkeypatch.chdir(ROOT)  # the reports name their problem files relative to the repository root
    out = tmp_path / "out"
    render_from_results(source, out)
    committed, rendered = files_under(source.parent), files_under(out)
    assert rendered == committed, (sorted(committed - rendered), sorted(rendered - committed))
    differ = [name for name in sorted(committed) if (out / name).read_bytes() != (source.parent / name).read_bytes()]
    assert differ == []


def test_the_solving_entry_points_do_raise(nothing_solves):
    """The fixture is real: a solve, an LP and a batch evaluation all fail inside it."""
    from posture_opt.problem.build import load_problem
    from posture_opt.study.landscape import slices

    p = load_problem(ROOT / "problems" / "paper-case1.yaml")
    with pytest.raises(AssertionError, match="evaluate_batch"):
        p.evaluate_batch(p.initial_design[None, :])
    with pytest.raises(AssertionError, match="render called"):
        slices(None)
    from posture_opt.solving import runner

    with pytest.raises(AssertionError, match="run_profile"):
        runner.run_profile(p, None, 0)


def test_render_cli_refuses_a_file_that_is_not_results(tmp_path, capsys):
    from posture_opt.cli import main

    bad = tmp_path / "results.json"
    bad.write_text('{"problem": "x"}', encoding="utf-8")
    code = main(["render", str(bad), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and str(bad) in err and "Traceback" not in err
    broken = tmp_path / "broken.json"
    broken.write_text("{\n  \"problem\": ", encoding="utf-8")
    code = main(["render", str(broken), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and f"{broken}:2" in err and "invalid JSON" in err
    code = main(["render", str(tmp_path / "none.json"), "--out", str(tmp_path / "o")])
    assert code == 2 and "no such file" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_results_text_is_json_with_number_lists_on_one_line():
    from posture_opt.study.results_file import results_text

    js = {"a": [1.5, None, 2], "b": {"c": [], "d": {}, "e": [{"f": [0.1, 1e-300]}, "x"]}, "g": "é", "h": [[1.0, 2.0]]}
    text = results_text(js)
    assert json.loads(text) == js
    assert '"a": [1.5, null, 2]' in text and '"f": [0.1, 1e-300]' in text and '"g": "\\u00e9"' in text
    plain = {"k": {"m": "v", "n": [{"o": True}], "p": None}}
    assert results_text(plain) == json.dumps(plain, indent=2)  # without lists of numbers: json.dumps' text
