"""Comparison reports: sections, valid figures, JSON = tables, failed solvers, atomic writing,
the paper's objective recovered from its metrics, and ``reproduce`` on small profiles.

Small solver profiles (a few GA generations, a coarse grid, one IPOPT start) keep this file fast.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from posture_opt.backends import ga as ga_backend
from posture_opt.commands import compare as compare_cmd
from posture_opt.commands import reproduce as reproduce_cmd
from posture_opt.errors import InputError
from posture_opt.problem.build import load_problem
from posture_opt.report import case_figures as figs
from posture_opt.report.atomic import MARKER
from posture_opt.report.case import SECTION_TITLES
from posture_opt.report.markdown import parse_tables
from posture_opt.study.paper import objective_from_metrics
from posture_opt.report.tables import METRIC_LABELS
from posture_opt.problem.views import metrics_dict

ROOT = Path(__file__).resolve().parents[1]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

SMALL_PROFILES = {
    "ga-small": """name: ga-small
backend: ga
options: {population: 16, generations: 6, coding: real, selection: tournament, crossover: sbx,
          mutation: polynomial, mutation_probability: 0.34, fitness: feasibility_first, elitism: elites,
          n_elites: 2, progress: false}
""",
    "ga-broken": """name: ga-broken
backend: ga
options: {population: 4, generations: 1, progress: false}
""",
    "grid-small": """name: grid-small
backend: grid
options: {resolution: 9, top_k: 2, iterations: 25}
""",
    "ipopt-small": """name: ipopt-small
backend: ipopt
options: {n_starts: 1}
""",
}


def write_profiles(folder: Path, names=SMALL_PROFILES, rename=None) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in names:
        out = folder / f"{(rename or {}).get(name, name)}.yaml"
        out.write_text(SMALL_PROFILES[name].replace(f"name: {name}", f"name: {out.stem}"), encoding="utf-8")
        paths.append(out)
    return paths


def breaking(original):
    """A GA solve where the profile named ga-broken raises (a backend bug); the others run."""

    def solve(problem, profile, seed):
        if profile.name == "ga-broken":
            raise RuntimeError("simulated backend failure")
        return original(problem, profile, seed)

    return solve


def compare_args(problem, solvers, out, seed=0, formats=None):
    """formats None: a namespace without the option (save_figure's own default, PNG and SVG)."""
    extra = {} if formats is None else {"formats": formats}
    return argparse.Namespace(problem=str(problem), solver=[str(s) for s in solvers], out=str(out), seed=seed,
                              **extra)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """One compare run on case 3 with four small profiles, one of them failing."""
    mp = pytest.MonkeyPatch()
    mp.setattr(ga_backend, "solve", breaking(ga_backend.solve))
    tmp = tmp_path_factory.mktemp("report")
    solvers = write_profiles(tmp / "solvers")
    out = tmp / "out"
    code = compare_cmd.run(compare_args(ROOT / "problems" / "paper-case3.yaml", solvers, out, formats="png,svg"))
    mp.undo()
    return {"out": out, "code": code, "solvers": solvers, "md": (out / "report.md").read_text(),
            "html": (out / "report.html").read_text(), "json": json.loads((out / "results.json").read_text())}


# ---- contents ---------------------------------------------------------------------------------
def test_exit_status_and_files(report):
    assert report["code"] == 0
    names = {p.name for p in report["out"].iterdir()}
    assert {"report.md", "report.html", "results.json", "figures", MARKER} <= names


@pytest.mark.parametrize("section", SECTION_TITLES)
def test_sections_in_markdown_and_html(report, section):
    assert f"\n## {section}\n" in report["md"]
    assert f">{section}</h2>" in report["html"]


def test_versions_stated(report):
    v = report["json"]["versions"]
    for lib in ("casadi", "deap", "ipopt"):
        assert v[lib] and v[lib] != "not installed"
        assert f"{lib} {v[lib]}" in report["md"]


FIGURES = ("posture", "posture_per_solver", "torque_ratio", "convergence", "landscape_1d", "landscape_2d",
           "statics_torques")


@pytest.mark.parametrize("stem", FIGURES)
def test_figures_valid_png_and_svg(report, stem):
    png = report["out"] / "figures" / f"{stem}.png"
    svg = report["out"] / "figures" / f"{stem}.svg"
    data = png.read_bytes()
    assert data[:8] == PNG_SIGNATURE and len(data) > 1000
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg")
    assert f"figures/{stem}.png" in report["md"]


def test_svg_linked_where_written(report):
    assert report["md"].count("[SVG](figures/") == len(FIGURES) and report["html"].count(">SVG</a>") == len(FIGURES)


def test_formats_default_png_and_parsed():
    from posture_opt.cli import build_parser
    from posture_opt.plotting.save import DEFAULT_FORMATS, parse_formats

    parser = build_parser()
    for cmd in (["compare", "p.yaml", "--solver", "s.yaml", "--out", "o"], ["reproduce"]):
        args = parser.parse_args(cmd)
        assert parse_formats(args.formats) == DEFAULT_FORMATS == ("png",)
        assert parse_formats(parser.parse_args(cmd + ["--formats", "svg,PNG"]).formats) == ("png", "svg")
    for bad in ("svg", "", "png,pdf"):
        with pytest.raises(ValueError, match="includes png"):
            parse_formats(bad)


@pytest.mark.parametrize("bad", ["svg", "png,jpeg"])
def test_bad_formats_is_input_error_before_solving(tmp_path, no_solving, bad):
    args = compare_args(ROOT / "problems" / "paper-case1.yaml", [ROOT / "solvers" / "ipopt.yaml"], tmp_path / "o",
                        formats=bad)
    with pytest.raises(InputError, match="--formats"):
        compare_cmd.run(args)
    with pytest.raises(InputError, match="--formats"):
        reproduce_cmd.run(argparse.Namespace(out=str(tmp_path / "r"), seed=0, root=None, jobs=1, formats=bad))
    assert no_solving == [] and not (tmp_path / "o").exists() and not (tmp_path / "r").exists()


def test_png_only_writes_the_same_png_and_no_svg_link(tmp_path):
    """One format: the PNG is the very PNG of the two-format save, and no report links an SVG."""
    from matplotlib.figure import Figure as MplFigure

    from posture_opt.plotting.save import figure_formats, save_figure
    from posture_opt.report.doc import Answer, Figure

    def fig():
        f = MplFigure(figsize=(3, 2), layout="constrained")
        f.add_subplot().plot([0, 1], [1, 0], label="a line")
        return f

    both = save_figure(fig(), tmp_path / "both", "figures/x", formats=("png", "svg"))
    with figure_formats("png"):
        one = figs.save(fig(), tmp_path / "one", "figures/x")
    assert [p.name for p in both] == ["x.png", "x.svg"] and [p.name for p in one] == ["x.png"]
    assert one[0].read_bytes() == both[0].read_bytes()
    assert not (tmp_path / "one" / "figures" / "x.svg").exists()
    blocks = [Figure("figures/x", "c"), Answer((), Figure("figures/x", "c")), Figure("figures/x", "g", ext="gif",
                                                                                    svg=False)]
    assert [b.svg for b in figs.as_written(blocks, tmp_path / "both")[:1]] == [True]
    kept = figs.as_written(blocks, tmp_path / "one")
    assert kept[0].svg is False and kept[1].figure.svg is False and kept[2] == blocks[2]


def test_every_wall_time_leaves_results_json():
    from posture_opt.report.case import split_times

    js = {"wall_time_s": 1.0, "results": [{"extra": {"start_sample": {"size": 8, "draw_time_s": 0.1,
                                                                      "evaluation_time_s": 0.2}}}]}
    results, timings = split_times(js)
    assert results == {"results": [{"extra": {"start_sample": {"size": 8}}}]}
    assert timings == {"/wall_time_s": 1.0, "/results/0/extra/start_sample/draw_time_s": 0.1,
                       "/results/0/extra/start_sample/evaluation_time_s": 0.2}


def test_html_self_contained(report):
    html = report["html"]
    n_img = html.count("<img ")
    assert n_img == len(FIGURES)
    assert html.count('src="data:image/png;base64,') == n_img
    assert "<link" not in html and "<script" not in html


def _tables(md):
    return {t["caption"]: t for t in parse_tables(md)}


def _table(md, prefix):
    hits = [t for cap, t in _tables(md).items() if cap.startswith(prefix)]
    assert len(hits) == 1, (prefix, list(_tables(md)))
    return hits[0]


def _num(cell):
    return None if cell == "—" else float(cell)


def test_summary_table_equals_json(report):
    t = _table(report["md"], "Every solver on")
    rows = {r[0]: dict(zip(t["headers"], r)) for r in t["rows"]}
    results = report["json"]["results"]
    assert len(results) == 4
    for res in results:
        row = rows[res["solver"]]
        assert row["Status"] == res["status"]
        assert row["Evaluations"] == str(res["evaluations"])
        if res["objective"]["value"] is None:
            assert row["F"] == "—"
            continue
        assert _num(row["F"]) == pytest.approx(res["objective"]["value"], abs=5e-7)
        for key, value in res["design"].items():
            col = {"Px": "Px [m]", "Pz": "Pz [m]", "Ry_deg": "Ry [deg]"}[key]
            assert _num(row[col]) == pytest.approx(value, abs=5e-4 if key == "Ry_deg" else 5e-6)
    init = report["json"]["initial"]
    assert _num(rows["initial posture (A)"]["F"]) == pytest.approx(init["objective"], abs=5e-7)


def test_solver_tables_equal_json(report):
    js = report["json"]
    for k, res in enumerate(js["results"]):
        t = _table(report["md"], f"{res['solver']} ({res['backend']}): initial posture against")
        rows = {r[0]: r for r in t["rows"]}
        for name, label in METRIC_LABELS.items():
            row = rows[label]
            assert _num(row[1]) == pytest.approx(js["initial"]["metrics"][name], abs=5e-5)
            if res["metrics"] is None:
                assert row[2] == "—"
            else:
                assert _num(row[2]) == pytest.approx(res["metrics"][name], abs=5e-5)
                assert _num(row[3]) == pytest.approx(res["metrics"][name] - js["initial"]["metrics"][name], abs=1e-4)
        paper_col = t["headers"][-1]
        assert "Paper" in paper_col and "Table 8" in paper_col
        assert rows[METRIC_LABELS["min_remaining_torque_Nm"]][-1] == "57.47"


def test_gap_table_equals_json(report):
    js = report["json"]
    t = _table(report["md"], "Optimality gap against")
    rows = {r[0]: r for r in t["rows"]}
    F_star = js["comparison"]["best_value"]
    F_init = js["comparison"]["initial_value"]
    assert js["comparison"]["best_certified"] is True
    assert js["comparison"]["best_backend"] in ("grid", "ipopt")
    for g in js["comparison"]["gaps"]:
        row = rows[g["solver"]]
        res = next(r for r in js["results"] if r["solver"] == g["solver"])
        if g["gap_objective_units"] is None:
            assert row[3] == "—" and row[4] == "—"
            continue
        F = res["objective"]["value"]
        # maximize: gap = F* - F; share = (F* - F) / (F* - F_init), an independent recomputation
        assert g["gap_objective_units"] == pytest.approx(F_star - F, abs=1e-12)
        assert g["gap_share"] == pytest.approx((F_star - F) / (F_star - F_init), abs=1e-12)
        assert _num(row[3]) == pytest.approx(g["gap_objective_units"], rel=5e-3, abs=1e-12)
        assert _num(row[4]) == pytest.approx(100 * g["gap_share"], rel=5e-3, abs=1e-12)


def test_failed_solver_keeps_its_row(report):
    res = next(r for r in report["json"]["results"] if r["solver"] == "ga-broken")
    assert res["status"] == "failed" and "simulated backend failure" in res["message"]
    assert "### ga-broken (ga): failed" in report["md"]
    assert "reason: RuntimeError: simulated backend failure" in report["md"]


def test_paper_sentence(report):
    paper = report["json"]["comparison"]["paper"]
    assert paper["objective_from_metrics"] == pytest.approx(57.47)
    assert paper["verdict"] in report["md"]
    assert "better" in paper["verdict"] or "agree" in paper["verdict"]


# ---- statics section (issue 6): numbers equal results.json, cross-checked by hand ---------------
def _statics_rows(md):
    t = _table(md, "Statics per posture")
    return t, {r[0]: dict(zip(t["headers"], r)) for r in t["rows"]}


def test_statics_table_equals_json(report):
    js = report["json"]
    t, rows = _statics_rows(report["md"])
    postures = [("initial posture (A)", js["initial"]["statics"])] + [(r["solver"], r["statics"])
                                                                       for r in js["results"]]
    assert [r[0] for r in t["rows"]] == [name for name, _ in postures]
    for name, st in postures:
        row = rows[name]
        if st is None:  # the failed solver: no posture, dashes
            assert name == "ga-broken" and set(list(row.values())[1:]) == {"—"}
            continue
        pf = st["paper_forces"]
        assert _num(row["Fixed-force max ratio [%]"]) == pytest.approx(100 * pf["fixed_max_ratio"], abs=5e-3)
        assert row["Balanced under 160 N (cones, feet)"] == ("yes" if pf["balance_feasible"] else "no")
        assert _num(row["Largest push [N]"]) == pytest.approx(pf["largest_push_N"], abs=5e-3)
        assert _num(row["Equilibrium push P_eq [N]"].split()[0]) == pytest.approx(pf["held"]["push_N"], abs=5e-3)
        assert _num(row["Equilibrium max ratio [%]"]) == pytest.approx(100 * pf["held"]["max_ratio"], abs=5e-3)
        assert _num(row["Net moment of the fixed forces, about y [Nm]"]) == pytest.approx(
            pf["imbalance"]["net_moment_Nm"][1], abs=5e-3)
        # P_eq: the paper's push where the posture holds it, else just under the largest push
        assert pf["held"]["push_N"] == pytest.approx(min(pf["push_N"], pf["largest_push_N"]), rel=2e-6)


def test_statics_joint_table_equals_json(report):
    js = report["json"]
    t = _table(report["md"], "Joint torques at the initial posture")
    best = js["comparison"]["best_solver"]
    blocks = {"initial": js["initial"]["statics"]["paper_forces"],
              best: next(r for r in js["results"] if r["solver"] == best)["statics"]["paper_forces"]}
    for name, pf in blocks.items():
        i_fix = t["headers"].index(f"{name}: fixed forces [Nm]")
        i_eq = next(i for i, h in enumerate(t["headers"]) if h.startswith(f"{name}: equilibrium at"))
        for row in t["rows"]:
            j = int(row[0]) - 1
            assert _num(row[i_fix]) == pytest.approx(pf["fixed_torques_Nm"][j], abs=5e-5)
            assert _num(row[i_eq]) == pytest.approx(pf["held"]["torques_Nm"][j], abs=5e-5)


def test_statics_by_hand(report):
    """Independent of posture_opt.statics: the fixed torques are the Result's; the moment of the
    fixed forces about the COG by cross products; the equilibrium wrenches balance the weight and
    the push, and map to their torques through the problem's torque_map."""
    p = load_problem(ROOT / "problems" / "paper-case3.yaml")
    js = report["json"]
    for res in [None] + js["results"]:
        st = (js["initial"] if res is None else res)["statics"]
        if st is None:
            continue
        pf = st["paper_forces"]
        d = np.array([st["design"]["Px"], st["design"]["Pz"], math.radians(st["design"]["Ry_deg"])])
        ev = p.evaluate(d)
        tau = ev["tau_Nm"] if res is None else np.array([j["torque_Nm"] for j in res["joints"]])
        assert np.allclose(pf["fixed_torques_Nm"], tau, atol=1e-9)
        cog = p.pose_of(d)[:3]
        moment = sum(np.cross(c.position_m - cog, c.force_N) + c.moment_Nm for c in p.contacts)
        assert np.allclose(pf["imbalance"]["net_moment_Nm"], moment, atol=1e-9)
        assert np.allclose(pf["imbalance"]["net_force_N"], sum(c.force_N for c in p.contacts) - [0, 0, 360], atol=1e-9)
        W = np.array(pf["held"]["wrenches_world"]).T  # (6, n_contacts), on the robot, at the contacts
        points = np.array([c.position_m for c in p.contacts]).T
        assert np.allclose(W[:3].sum(axis=1), [0, 0, pf["weight_N"]], atol=1e-6)
        assert np.allclose(sum(np.cross(points[:, k] - cog, W[:3, k]) + W[3:, k] for k in range(W.shape[1])), 0,
                           atol=1e-6)
        palms = [k for k, c in enumerate(p.robot.contacts) if c.kind == "palm"]
        assert -W[0, palms].sum() == pytest.approx(pf["held"]["push_N"], abs=1e-6)
        tau_eq = np.array(p.f("torque_map")(ev["pose"], ev["q"], W)).ravel()
        assert np.allclose(tau_eq, pf["held"]["torques_Nm"], atol=1e-6)
        assert np.max(np.abs(tau_eq) / p.torque_max_Nm) == pytest.approx(pf["held"]["max_ratio"], abs=1e-9)


def test_statics_sentences_at_the_initial_posture(report):
    md = report["md"]
    pf = report["json"]["initial"]["statics"]["paper_forces"]
    assert pf["imbalance"]["net_moment_Nm"][1] == pytest.approx(-113.3726, abs=1e-4)  # MODEL.md: about 113 Nm
    assert "tips the robot backward (top towards -x) by 113.37 Nm" in md
    assert pf["balance_feasible"] is False and pf["largest_push_N"] == pytest.approx(128.4035, abs=1e-3)
    assert "Under 160 N, no wrenches within the friction cones and the feet balance the robot" in md
    assert "friction, cop or balance" in md  # the families that bind, from balance_binding
    assert set(pf["balance_binding"]) == {"friction", "cop", "balance"}


# ---- the paper's objective from its metrics: an identity, checked at our own postures ---------
@pytest.mark.parametrize("case", ["paper-case1", "paper-case2", "paper-case3"])
def test_objective_from_metrics_identity(case):
    p = load_problem(ROOT / "problems" / f"{case}.yaml")
    rng = np.random.default_rng(3)
    D = np.vstack([p.initial_design, rng.uniform(p.lower, p.upper, (40, p.n_design))])
    out = p.evaluate_batch(D)
    ok = p.violations(out).kinematic_ok
    assert ok.sum() > 10
    for m, F in zip(out["metrics"][ok], out["objective"][ok, 0]):
        got, unc, _ = objective_from_metrics(p.objective.name, metrics_dict(m), p.robot.n_joints)
        assert got == pytest.approx(F, abs=1e-9)
        assert 0 < unc < 1e-2


# ---- atomic writing ---------------------------------------------------------------------------
def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def earlier(report, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(report["out"], out)
    return out, _snapshot(out)


def _no_leftovers(parent: Path, name: str):
    assert [p.name for p in parent.iterdir() if p.name.startswith(f".{name}.")] == []


def test_interrupt_in_figures_keeps_earlier_report(earlier, monkeypatch):
    out, before = earlier

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(figs, "torque_ratio_figure", interrupt)
    solvers = write_profiles(out.parent / "solvers", ["ipopt-small"])
    with pytest.raises(KeyboardInterrupt):
        compare_cmd.run(compare_args(ROOT / "problems" / "paper-case3.yaml", solvers, out))
    assert _snapshot(out) == before
    _no_leftovers(out.parent, out.name)


def test_interrupt_while_solving_keeps_earlier_report(earlier, monkeypatch):
    out, before = earlier
    calls = []

    def interrupt(problem, profile, seed):
        calls.append(profile.name)
        raise KeyboardInterrupt

    monkeypatch.setattr(ga_backend, "solve", interrupt)
    solvers = write_profiles(out.parent / "solvers", ["ipopt-small", "ga-small"])
    with pytest.raises(KeyboardInterrupt):
        compare_cmd.run(compare_args(ROOT / "problems" / "paper-case3.yaml", solvers, out))
    assert calls == ["ga-small"]
    assert _snapshot(out) == before
    _no_leftovers(out.parent, out.name)


@pytest.fixture
def no_solving(monkeypatch):
    import posture_opt.solving.runner as solve_mod

    calls = []
    monkeypatch.setattr(solve_mod, "run_profile", lambda *a, **k: calls.append(a) or pytest.fail("solved"))
    return calls


@pytest.mark.parametrize("where", ["under-a-file", "foreign-folder", "is-a-file"])
def test_unwritable_out_is_input_error_before_solving(tmp_path, no_solving, where):
    blocker = tmp_path / "plain.txt"
    blocker.write_text("x")
    if where == "under-a-file":
        out = blocker / "report"
    elif where == "is-a-file":
        out = blocker
    else:
        out = tmp_path / "mine"
        out.mkdir()
        (out / "notes.txt").write_text("keep me")
    solvers = write_profiles(tmp_path / "solvers", ["ipopt-small"])
    with pytest.raises(InputError) as exc:
        compare_cmd.run(compare_args(ROOT / "problems" / "paper-case3.yaml", solvers, out))
    assert "--out" in str(exc.value)
    assert no_solving == []
    assert blocker.read_text() == "x"
    if where == "foreign-folder":
        assert (out / "notes.txt").read_text() == "keep me"


def test_bad_solver_file_is_input_error(tmp_path, no_solving):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nbackend: ga\noptions: {populaton: 3}\n")
    with pytest.raises(InputError):
        compare_cmd.run(compare_args(ROOT / "problems" / "paper-case3.yaml", [bad], tmp_path / "out"))
    assert not (tmp_path / "out").exists()


# ---- reproduce ---------------------------------------------------------------------------------
TINY_PNG = PNG_SIGNATURE + bytes.fromhex(
    "0000000d49484452000000010000000108060000001f15c4890000000b49444154789c63f80f040009fb03fdfb5e6b2b"
    "0000000049454e44ae426082")


@pytest.fixture
def fast_figures(monkeypatch):
    """Figures replaced by a 1x1 PNG (their content is tested above), the trajectory's figure writer
    by nothing: reproduce's own logic stays, its cost goes."""
    import posture_opt.plotting.trajectory_plots as traj_figs

    monkeypatch.setattr(figs, "save", _tiny_save)
    monkeypatch.setattr(traj_figs, "write_figures", lambda out_dir, problem, traj, **kw: [])


def small_root(root: Path) -> Path:
    """A folder with problems/ and the four reproduce profiles, small."""
    shutil.copytree(ROOT / "problems", root / "problems")
    rename = {"ga-small": "sga-paper", "ipopt-small": "ipopt", "grid-small": "grid"}
    write_profiles(root / "solvers", ["ga-small", "ipopt-small", "grid-small"], rename)
    (root / "solvers" / "ga-tuned.yaml").write_text(
        (root / "solvers" / "sga-paper.yaml").read_text().replace("name: sga-paper", "name: ga-tuned"))
    (root / "solvers" / "cmaes.yaml").write_text(
        "name: cmaes\nbackend: cmaes\noptions: {max_evaluations: 200, restarts: 0}\n")
    return root


def test_reproduce_on_small_profiles(tmp_path, capsys, fast_figures):
    root = small_root(tmp_path / "root")
    out = tmp_path / "paper"
    code = reproduce_cmd.run(argparse.Namespace(out=str(out), seed=0, root=str(root), jobs=1, formats="png"))
    assert code == 0
    index = (out / "index.md").read_text()
    for case in ("case1", "case2", "case3"):
        assert f"[{case}]({case}/report.md)" in index
        assert (out / case / "report.html").exists() and (out / case / "results.json").exists()
    html = (out / "index.html").read_text()
    assert 'href="case1/report.html"' in html
    t = _table(index, "Beside the paper's Tables 6-8")
    assert t["headers"][3].startswith("Paper's GA")
    paper_sums = [r[3] for r in t["rows"] if r[1] == METRIC_LABELS["sum_torque_Nm"]]
    assert paper_sums == ["114.4241", "115.1658", "135.5673"]
    # the index's solver columns are the case reports' numbers
    for case in ("case1", "case2", "case3"):
        js = json.loads((out / case / "results.json").read_text())
        for res in js["results"]:
            row = next(r for r in t["rows"] if r[0] == case and r[1].startswith("F = "))
            col = t["headers"].index(f"{res['solver']} (B)")
            assert float(row[col]) == pytest.approx(res["objective"]["value"], abs=5e-7)
    # the index's statics table is the case reports' statics at F*
    t = _table(index, "Statics at each case's optimum")
    for case in ("case1", "case2", "case3"):
        js = json.loads((out / case / "results.json").read_text())
        row = dict(zip(t["headers"], next(r for r in t["rows"] if r[0].startswith(f"[{case}]"))))
        best = next(r for r in js["results"] if r["solver"] == js["comparison"]["best_solver"])
        pf = best["statics"]["paper_forces"]
        assert row["F* from"] == best["solver"]
        assert _num(row["Largest push at F* [N]"]) == pytest.approx(pf["largest_push_N"], abs=5e-3)
        assert _num(row["Largest push, initial posture [N]"]) == pytest.approx(
            js["initial"]["statics"]["paper_forces"]["largest_push_N"], abs=5e-3)
        assert _num(row["Equilibrium max ratio at F* [%]"]) == pytest.approx(100 * pf["held"]["max_ratio"], abs=5e-3)
        assert "## Statics" in (out / case / "report.md").read_text()
    assert "## Extra: the largest push (push-max)" in index
    assert "posture-opt compare problems/push-max.yaml" in index  # how to regenerate it
    assert "## Trajectory (case 3)" in index
    assert (out / "case3" / "trajectory" / "trajectory.csv").exists()
    assert "## Trajectory to the optimum" in (out / "case3" / "report.md").read_text()
    captured = capsys.readouterr()
    printed = captured.out
    assert "case3" in printed and "sga-paper" in printed and "gap share" in printed
    lines = [x for x in captured.err.splitlines() if x.startswith("[")]
    assert [x.split()[1] for x in lines] == list(reproduce_cmd.COST_ORDER)  # the costliest first


_REAL_WORKER = reproduce_cmd._run_case_in_worker


def _fast_worker(*args):
    """reproduce's worker with fast_figures' stand-ins (a spawned process has no monkeypatch of its own;
    in the test's process fast_figures has put them in already, and undoes them)."""
    import posture_opt.plotting.trajectory_plots as traj_figs

    figs.save = _tiny_save
    traj_figs.write_figures = lambda out_dir, problem, traj, **kw: []
    return _REAL_WORKER(*args)


def _tiny_save(fig, folder, stem):
    path = Path(folder) / f"{stem}.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(TINY_PNG)
    return [path]


def test_reproduce_jobs_1_and_2_identical(tmp_path, monkeypatch, fast_figures):
    """The same reports from one process and from two (the cases in another order, other processes):
    results.json, report.md and report.html of every case and the index, byte for byte."""
    root = small_root(tmp_path / "root")
    monkeypatch.setattr(reproduce_cmd, "_run_case_in_worker", _fast_worker)
    outs = {jobs: tmp_path / f"jobs{jobs}" for jobs in (1, 2)}
    for jobs, out in outs.items():
        assert reproduce_cmd.run(argparse.Namespace(out=str(out), seed=0, root=str(root), jobs=jobs,
                                                    formats="png")) == 0
    names = [f"{case}/{name}" for case in reproduce_cmd.CASES for name in ("results.json", "report.md",
                                                                          "report.html")]
    names += ["index.md", "index.html", "case3/trajectory/trajectory.csv", "case3/trajectory-via/trajectory.csv"]
    for name in names:
        assert (outs[1] / name).read_bytes() == (outs[2] / name).read_bytes(), name
    assert json.loads((outs[2] / "timings.json").read_text())["processes"] == 2


@pytest.mark.parametrize("jobs, workers, own", [(1, [], ["case3", "case1", "case2"]),
                                                (2, ["case3"], ["case1", "case2"]),
                                                (3, ["case3", "case1"], ["case2"]), (8, ["case3", "case1"], ["case2"])])
def test_reproduce_splits_the_cases(jobs, workers, own):
    """The workers take the costliest cases, one each; this process the rest, and always one."""
    jobs_in = [(case, None, None, None) for case in reproduce_cmd.CASES]
    to_workers, mine = reproduce_cmd.split_jobs(jobs_in, jobs)
    assert [j[0] for j in to_workers] == workers and [j[0] for j in mine] == own


def test_reproduce_one_batch_thread_per_process(monkeypatch):
    from posture_opt.numerics.fastcall import default_threads

    monkeypatch.setenv("POSTURE_OPT_THREADS", "2")
    with reproduce_cmd.one_thread_each(2):
        assert default_threads() == 1
    assert os.environ["POSTURE_OPT_THREADS"] == "2"
    monkeypatch.delenv("POSTURE_OPT_THREADS")
    with reproduce_cmd.one_thread_each(1):
        assert "POSTURE_OPT_THREADS" not in os.environ
    with reproduce_cmd.one_thread_each(3):
        assert os.environ["POSTURE_OPT_THREADS"] == "1"
    assert "POSTURE_OPT_THREADS" not in os.environ


def test_reproduce_missing_files_is_input_error(tmp_path, no_solving):
    with pytest.raises(InputError):
        reproduce_cmd.run(argparse.Namespace(out=str(tmp_path / "o"), seed=0, root=str(tmp_path)))


def test_gap_sense_for_minimize():
    """Case 2 minimizes: a worse (larger) F has a positive gap and share."""
    from posture_opt.backends.base import Profile, make_result
    from posture_opt.study.comparison import build_comparison

    p = load_problem(ROOT / "problems" / "paper-case2.yaml")
    prof = lambda n, b: Profile(n, b, "", None)  # noqa: E731
    d_good = np.array([0.11149, 0.66778, math.radians(-15.0)])
    d_mid = np.array([0.1, 0.7, math.radians(-5.0)])
    rs = [make_result(p, prof("grid", "grid"), design=d_good, status="optimal", raw_status="", wall_time_s=0,
                      evaluations=1, seed=0),
          make_result(p, prof("ga", "ga"), design=d_mid, status="feasible", raw_status="", wall_time_s=0,
                      evaluations=1, seed=0)]
    c = build_comparison(p, rs, 0)
    F0, F1, Fi = rs[0].objective_value, rs[1].objective_value, c.F_initial
    assert F1 > F0 and Fi > F1
    g, share = c.gaps[1]
    assert g == pytest.approx(F1 - F0) and g > 0
    assert share == pytest.approx((F0 - F1) / (F0 - Fi)) and 0 < share < 1


@pytest.mark.parametrize("jobs", [0, -1])
def test_reproduce_refuses_non_positive_jobs(tmp_path, jobs):
    with pytest.raises(InputError, match="--jobs"):
        reproduce_cmd.run(argparse.Namespace(out=str(tmp_path / "o"), seed=0, root=None, jobs=jobs))
    assert not (tmp_path / "o").exists()
