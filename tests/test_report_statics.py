"""The push-max comparison report (issue 6, item 4): the largest push at its optimum against the
paper's postures, the optimum slab, what limits the push, and the numbers of its tables equal to
results.json; cross-checked against the problem's own evaluation and by hand.

Tiny solver profiles (a 5^3 grid with 4 polish iterations, one IPOPT start, an 8 x 3 GA) and
coarse landscapes keep this file fast.
"""

from __future__ import annotations

import argparse
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from posture_opt.commands import compare as compare_cmd
from posture_opt.problem.build import load_problem
from posture_opt.study import landscape
from posture_opt.report.markdown import parse_tables

ROOT = Path(__file__).resolve().parents[1]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

TINY = {
    "ipopt-tiny": "backend: ipopt\noptions: {n_starts: 1}\n",
    "grid-tiny": "backend: grid\noptions: {resolution: 5, top_k: 1, iterations: 4}\n",
    "ga-tiny": ("backend: ga\noptions: {population: 8, generations: 3, coding: real, selection: tournament, "
                "crossover: sbx, mutation: polynomial, mutation_probability: 0.34, fitness: feasibility_first, "
                "elitism: elites, n_elites: 2, progress: false}\n"),
}


@pytest.fixture(scope="module")
def pm_report(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setattr(landscape, "N_SLICE_STATICS", 25)  # landscapes: one LP per point
    mp.setattr(landscape, "N_CONTOUR_STATICS", 9)
    tmp = tmp_path_factory.mktemp("push_max")
    solvers = []
    for name, text in TINY.items():
        path = tmp / f"{name}.yaml"
        path.write_text(f"name: {name}\n{text}", encoding="utf-8")
        solvers.append(str(path))
    out = tmp / "out"
    code = compare_cmd.run(argparse.Namespace(problem=str(ROOT / "problems" / "push-max.yaml"), solver=solvers,
                                              out=str(out), seed=0))
    mp.undo()
    return {"out": out, "code": code, "md": (out / "report.md").read_text(), "html": (out / "report.html").read_text(),
            "json": json.loads((out / "results.json").read_text())}


@pytest.fixture(scope="module")
def pm():
    return load_problem(ROOT / "problems" / "push-max.yaml")


def _table(md, prefix):
    hits = [t for t in parse_tables(md) if t["caption"].startswith(prefix)]
    assert len(hits) == 1, prefix
    return hits[0]


def _num(cell):
    return None if cell == "—" else float(cell)


def _design(d):
    return np.array([d["Px"], d["Pz"], math.radians(d["Ry_deg"])])


def test_report_written(pm_report):
    assert pm_report["code"] == 0
    for section in ("Against the paper", "Statics", "Figures"):
        assert f"\n## {section}\n" in pm_report["md"]
    assert "### The largest push" in pm_report["md"]


def test_push_table_equals_json(pm_report):
    js = pm_report["json"]
    st = js["comparison"]["statics"]
    F_star = js["comparison"]["best_value"]
    t = _table(pm_report["md"], "Largest push at the paper's postures")
    assert [r[0] for r in t["rows"]] == [r["posture"] for r in st["push_table"]]
    kinds = [r["kind"] for r in st["push_table"]]
    assert kinds == ["initial", "case", "case", "case", "solver", "solver", "solver"]
    for cells, row in zip(t["rows"], st["push_table"]):
        cell = dict(zip(t["headers"], cells))
        P = row["largest_push_N"]
        assert _num(cell["Largest push [N]"]) == pytest.approx(P, abs=5e-4)
        # how much more: recomputed here from the two pushes
        assert row["more_N"] == pytest.approx(F_star - P, abs=1e-9)
        assert row["more_pct"] == pytest.approx(100 * (F_star - P) / P, abs=1e-9)
        assert _num(cell["P* - P [N]"]) == pytest.approx(row["more_N"], abs=5e-4)
        assert _num(cell["More at the optimum [%]"]) == pytest.approx(row["more_pct"], abs=5e-3)
        for key, col in (("Px", "Px [m]"), ("Pz", "Pz [m]"), ("Ry_deg", "Ry [deg]")):
            assert _num(cell[col]) == pytest.approx(row["design"][key], abs=5e-4 if key == "Ry_deg" else 5e-6)
    # the solver rows are the results' own objective values
    for res, row in zip(js["results"], st["push_table"][4:]):
        assert row["largest_push_N"] == pytest.approx(res["objective"]["value"], abs=1e-5)


def test_pushes_against_the_problem_evaluation(pm_report, pm):
    """The report's pushes (statics_data.push_block) against problem.evaluate (statics/design.py)."""
    st = pm_report["json"]["comparison"]["statics"]
    init = st["push_table"][0]
    assert init["largest_push_N"] == pytest.approx(float(pm.evaluate(pm.initial_design)["objective"][0]), abs=1e-5)
    assert init["largest_push_N"] == pytest.approx(128.4035, abs=1e-3)  # reports/bench/push.md
    for case in st["cases"]:
        assert case["found"] and case["status"] == "optimal"  # a 5^3 grid need not confirm it: certified may be False
        cp = load_problem(ROOT / case["problem_file"])
        d = np.array(case["design_si"])
        assert float(cp.evaluate(d)["objective"][0]) == pytest.approx(case["objective_value"], abs=1e-9)
        q = cp.evaluate(d)["q"]
        assert case["push"]["largest_push_N"] == pytest.approx(float(pm.evaluate_q(d, q)["objective"][0]), abs=1e-5)
    # the paper cases' optima hold less than the push-max optimum, and less than the paper's 160 N
    F_star = pm_report["json"]["comparison"]["best_value"]
    assert F_star == pytest.approx(179.6883, abs=1e-3)
    for row in st["push_table"][:4]:
        assert row["largest_push_N"] < 160.0 < F_star


def test_paper_sentence_says_how_much_more(pm_report):
    md = pm_report["md"]
    rows = pm_report["json"]["comparison"]["statics"]["push_table"]
    i = md.index("\n## Against the paper\n")
    paper = md[i:md.index("\n## Statics\n")]
    F = pm_report["json"]["comparison"]["best_value"]
    assert f"the robot can push {F:.2f} N" in paper
    for row in rows[:4]:
        assert f"{row['more_N']:.2f} N (+{row['more_pct']:.1f} %) more than at" in paper


def test_optimum_slab(pm_report):
    """P*(Px, Pz, Ry) = min(73.37 + 733.73 Px, 179.69 N): reports/bench/push.md (measured apart)."""
    os_ = pm_report["json"]["comparison"]["statics"]["optimum_set"]
    assert os_["variable"] == "Px" and set(os_["flat"]) == {"Pz", "Ry"}
    assert os_["lower"] == pytest.approx(0.144896, abs=2e-5)
    assert os_["upper"] == pytest.approx(0.15)
    assert os_["below"]["slope_N_per_unit"] == pytest.approx(733.73, abs=0.05)
    assert os_["below"]["intercept_N"] == pytest.approx(73.37, abs=0.01)
    assert os_["checks"]["reachable"] >= 6 and os_["checks"]["max_deviation_N"] < 1e-3
    assert "The optimum is not a single posture but a slab" in pm_report["md"]


def test_what_limits_the_push(pm_report):
    js = pm_report["json"]
    init = js["initial"]["statics"]["push"]
    best = next(r for r in js["results"] if r["solver"] == js["comparison"]["best_solver"])["statics"]["push"]
    # on the rising part the CoP binds (relaxing it alone lifts the push to the friction cap); at the
    # optimum friction alone does; torque limits nowhere (push.md)
    assert "cop" in init["limited_by"] and "torque_limits" not in init["limited_by"]
    assert init["relaxed"]["cop"]["push_N"] == pytest.approx(best["largest_push_N"], abs=1e-3)
    assert best["limited_by"] == ["friction"]
    t = _table(pm_report["md"], "What limits the push")
    first = dict(zip(t["headers"], t["rows"][0]))
    assert _num(first["cop relaxed [N]"]) == pytest.approx(init["relaxed"]["cop"]["push_N"], abs=5e-4)


def test_drawn_wrenches_balance_by_hand(pm_report, pm):
    """The wrenches drawn in the posture figure (each answer's largest push) balance the weight at
    the COG, push P along +x, and map to the Result's torques through torque_map."""
    for res in pm_report["json"]["results"]:
        pb = res["statics"]["push"]
        W = np.array(pb["wrenches_world"]).T
        d = _design(res["design"])
        cog = pm.pose_of(d)[:3]
        points = np.array([c.position_m for c in pm.contacts]).T
        assert np.allclose(W[:3].sum(axis=1), [0, 0, pm.weight_N], atol=1e-6)
        assert np.allclose(sum(np.cross(points[:, k] - cog, W[:3, k]) + W[3:, k] for k in range(W.shape[1])), 0,
                           atol=1e-6)
        palms = [k for k, c in enumerate(pm.robot.contacts) if c.kind == "palm"]
        assert -W[0, palms].sum() == pytest.approx(pb["largest_push_N"], abs=1e-6)
        ev = pm.evaluate(d)
        tau = np.array(pm.f("torque_map")(ev["pose"], ev["q"], W)).ravel()
        assert np.allclose(tau, pb["torques_Nm"], atol=1e-6)


def test_fixed_forces_at_the_push_max_optimum(pm_report):
    """The paper's forces at the push-max postures: the optimum holds the paper's 160 N push."""
    js = pm_report["json"]
    best = next(r for r in js["results"] if r["solver"] == js["comparison"]["best_solver"])
    pf = best["statics"]["paper_forces"]
    assert js["comparison"]["statics"]["paper_forces_file"] == "problems/paper-initial.yaml"
    assert pf["balance_feasible"] is True and pf["held"]["basis"] == "paper_push"
    assert pf["held"]["push_N"] == pytest.approx(160.0)
    t = _table(pm_report["md"], "Statics per posture")
    row = dict(zip(t["headers"], next(r for r in t["rows"] if r[0] == best["solver"])))
    assert row["Balanced under 160 N (cones, feet)"] == "yes"
    assert _num(row["Equilibrium max ratio [%]"]) == pytest.approx(100 * pf["held"]["max_ratio"], abs=5e-3)


@pytest.mark.parametrize("stem", ["posture", "posture_per_solver", "torque_ratio", "convergence", "landscape_1d",
                                  "landscape_2d", "statics_torques"])
def test_figures(pm_report, stem):
    png = (pm_report["out"] / "figures" / f"{stem}.png").read_bytes()
    assert png[:8] == PNG_SIGNATURE and len(png) > 1000
    assert ET.parse(pm_report["out"] / "figures" / f"{stem}.svg").getroot().tag.endswith("svg")
    assert f"figures/{stem}.png" in pm_report["md"]
    assert pm_report["html"].count("<img ") == 7
