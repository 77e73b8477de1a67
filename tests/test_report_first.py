"""Reports that answer first (issue 14): the answer in words, with units, binding bounds and joints,
before any table; one overlay figure next; no float noise anywhere; HTML from the Jinja2
template; wall times only in timings.json, so a re-run rewrites the committed files byte for byte.

Small solver profiles (tests/test_report.py's) keep this file fast.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import pytest

from posture_opt.commands import compare as compare_cmd
from posture_opt.report import numbers
from posture_opt.report.atomic import MARKER
from posture_opt.report.html import GENERATOR

from test_report import write_profiles

ROOT = Path(__file__).resolve().parents[1]
# a decimal number and its significant digits: a float repr carries 15-17 ("-14.999999999999998",
# "1.1809600081954374e-12"); the reports' widest number has 9 ("179.688311")
NUMBER = re.compile(r"\d+\.\d+(?:e[-+]?\d+)?")
NOISE_DIGITS = 11


def float_noise(text: str) -> list[str]:
    """Every number in text with NOISE_DIGITS or more significant digits."""
    out = []
    for m in NUMBER.finditer(text):
        digits = m.group(0).split("e")[0].replace(".", "").lstrip("0")
        if len(digits) >= NOISE_DIGITS:
            out.append(m.group(0))
    return out
COMMITTED = ("report.md", "report.html", "results.json")


def _compare(problem: str, out: Path, solvers) -> int:
    return compare_cmd.run(argparse.Namespace(problem=str(ROOT / "problems" / problem),
                                              solver=[str(s) for s in solvers], out=str(out), seed=0))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Case 1 compared twice into two folders with the same small profiles."""
    tmp = tmp_path_factory.mktemp("first")
    solvers = write_profiles(tmp / "solvers", ["ga-small", "ipopt-small", "grid-small"])
    outs = [tmp / "a", tmp / "b"]
    codes = [_compare("paper-case1.yaml", out, solvers) for out in outs]
    return {"outs": outs, "codes": codes, "md": (outs[0] / "report.md").read_text(encoding="utf-8"),
            "html": (outs[0] / "report.html").read_text(encoding="utf-8")}


def _first_table_line(md: str) -> int:
    lines = md.splitlines()
    return next(k for k, line in enumerate(lines) if line.startswith("| "))


def _answer(md: str) -> str:
    """The report's text before its first table and its first heading after the title."""
    lines = md.splitlines()
    end = min(_first_table_line(md), next(k for k, line in enumerate(lines) if line.startswith("## ")))
    return "\n".join(lines[:end])


def test_answer_before_first_table(runs):
    md = runs["md"]
    assert runs["codes"] == [0, 0]
    k = md.index("**Answer:**")
    assert k < md.index("\n| ")
    assert md.index("![") < md.index("\n| ")  # the overlay figure is next, before the tables too
    assert md.index("**Answer:**") < md.index("figures/posture.png")


def test_answer_carries_units_and_rounding(runs):
    text = _answer(runs["md"])
    assert re.search(r"Px = -?\d+\.\d{4} m", text)  # 0.1 mm
    assert re.search(r"Pz = \d+\.\d{4} m", text)
    assert re.search(r"Ry = -?\d+\.\d{2} deg", text)  # 0.01 deg
    assert "dimensionless" in text  # case 1's objective has no unit, and says so
    assert re.search(r"holds is \d+\.\d{2} N", text)  # the statics: the largest push, in N


def test_answer_names_binding_bounds_and_joints(runs):
    text = _answer(runs["md"])
    assert "**Binding:**" in text
    assert "Pz at its lower bound 0.6000 m" in text and "Ry at its lower bound -15.00 deg" in text
    assert re.search(r"no joint at its torque limit .*largest \|τ\|/τmax is \d+\.\d{2} % at \d+ \w+", text)
    assert "**How sure:** certified" in text
    assert "**Optimal set:**" in text
    assert "**Full statics:**" in text and "does **not** balance" in text and "160 N" in text


@pytest.mark.parametrize("name", ["report.md", "report.html"])
def test_no_float_noise(runs, name):
    text = (runs["outs"][0] / name).read_text(encoding="utf-8")
    text = re.sub(r"data:image/[a-z]+;base64,[A-Za-z0-9+/=]+", "", text)  # embedded figures
    hits = float_noise(text)
    assert not hits, hits[:10]


def test_no_wall_times_in_committed_files(runs):
    out = runs["outs"][0]
    assert "Wall time" not in runs["md"] and "wall time" not in runs["md"]
    js = json.loads((out / "results.json").read_text())
    assert "wall_time_s" not in json.dumps(js) and '"time_s"' not in json.dumps(js)
    timings = json.loads((out / "timings.json").read_text())
    assert "/wall_time_s" in timings and "/results/0/wall_time_s" in timings
    assert (out / ".gitignore").read_text().splitlines()[-1] == "timings.json"


def test_html_from_template(runs):
    html = runs["html"]
    assert f'<meta name="generator" content="{GENERATOR}">' in html
    assert '<section class="answer" id="answer">' in html
    assert html.index('<section class="answer"') < html.index("<table")
    # the answer's figure is inside the answer section, before the first table
    sec = html[html.index('<section class="answer"'):html.index("</section>")]
    assert 'src="data:image/png;base64,' in sec and "Answer:</strong>" in sec


def test_rerun_is_byte_identical(runs):
    a, b = runs["outs"]
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file() and p.name != "timings.json")
    assert Path("figures/posture.png") in files and Path(MARKER) in files
    different = [str(f) for f in files if (a / f).read_bytes() != (b / f).read_bytes()]
    assert not different
    assert {str(p.relative_to(b)) for p in b.rglob("*") if p.is_file()} == {str(f) for f in files} | {"timings.json"}


def test_convergence_on_evaluations(runs):
    svg = (runs["outs"][0] / "figures" / "convergence.svg").read_text()
    assert "objective evaluations (cumulative)" in svg


def test_noise_detector():
    assert float_noise("Ry = -14.999999999999998 deg, 1.1809600081954374e-12") == ["14.999999999999998",
                                                                                    "1.1809600081954374e-12"]
    assert float_noise("F = 179.688311, 0.0521617, 2.55e-07, 17.925145") == []


@pytest.mark.parametrize("x, d, expect", [(-14.999999999999998, 2, "-15.00"), (-0.0000001, 3, "0.000"),
                                          (1.1809600081954374e-12, 2, "0.00"), (None, 2, numbers.DASH)])
def test_one_formatter(x, d, expect):
    assert numbers.fixed(x, d) == expect


def test_rounding_and_bounds():
    from posture_opt.problem.build import load_problem

    p = load_problem(ROOT / "problems" / "paper-case1.yaml")
    px, pz, ry = p.design
    assert numbers.design_value(px, 0.042482882279630124) == "0.0425 m"
    assert numbers.design_value(ry, -14.999999999999998) == "-15.00 deg"
    assert numbers.at_bound(p, pz, 0.6000000279826427) == "lower"  # the grid's polished corner
    assert numbers.at_bound(p, pz, 0.6001) is None
    assert numbers.qty(179.68831, "N", digits=6) == "179.688 N" and numbers.qty(17.92514, "1") == "17.9251"


@pytest.mark.parametrize("folder", ["paper/case1", "paper/case2", "paper/case3", "push-max"])
def test_committed_reports_answer_first(folder):
    md = (ROOT / "reports" / folder / "report.md").read_text(encoding="utf-8")
    assert md.index("**Answer:**") < md.index("\n| ")
    assert not float_noise(md)
    assert "Wall time" not in md


def test_committed_index_answers_first():
    md = (ROOT / "reports" / "paper" / "index.md").read_text(encoding="utf-8")
    assert md.index("**Answers.**") < md.index("figures/cases_posture.png") < md.index("\n| ")
    assert not float_noise(md)
