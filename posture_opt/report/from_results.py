"""Render a written report again from its results, solving and evaluating nothing.

    render_from_results(path, out_dir)

path is one of
- a comparison's ``results.json`` (``posture-opt compare``, or a case of ``reproduce``): report.md,
  report.html, results.json and figures/ into out_dir; the trajectory folders its records name
  (``trajectories``: the trajectory planner's own files, CSV, summary.json, figures, GIF) are
  copied from beside path, not drawn again (and the solve's timings.json, where it lies there);
- a reproduce index's ``results.json`` (``"index": "reproduce index"``): index.md, index.html,
  results.json and figures/cases_posture into out_dir, and every case it names rendered from its
  own results.json into out_dir/<case>;
- a sweep's ``sweep.json``: report.md and the maps from its points/*.json, into out_dir with
  sweep.json, points/ and results.csv copied.

The problem of a comparison is loaded from its ``problem_file`` (relative to the working folder,
else to a folder above path) for its description only: names, units, bounds, the robot whose
FK draws a posture. Every number rendered comes from the file (study/results_file.py), so the
bytes written are those written when the results were solved. Figure formats: those of the
source folder (an SVG beside its PNGs: png,svg), unless ``formats`` is given.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from ..errors import InputError

TIMINGS = "timings.json"  # the solve's wall times (report/case.py), kept beside a report rendered again
EXPECTED = "a results.json of posture-opt compare or reproduce, or a sweep's sweep.json"


def read_json(path: Path) -> dict:
    """The JSON object of path; an InputError naming the file when it is missing or not JSON."""
    try:
        js = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(str(path), "", EXPECTED, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(path), "", EXPECTED, f"unreadable ({exc})") from None
    except json.JSONDecodeError as exc:
        raise InputError(str(path), "", EXPECTED, f"invalid JSON ({exc.msg})", exc.lineno) from None
    if not isinstance(js, dict):
        raise InputError(str(path), "", EXPECTED, f"a JSON {type(js).__name__}")
    return js


def kind_of(path: Path, js: dict) -> str:
    """"case", "index" or "sweep" (an InputError for anything else)."""
    from .index import INDEX_KIND

    if js.get("index") == INDEX_KIND:
        return "index"
    if "params" in js and "points" in js and Path(path).name == "sweep.json":
        return "sweep"
    if "problem_file" in js and "results" in js and "comparison" in js:
        if "landscape" not in js:
            raise InputError(str(path), "landscape", "results.json written by this version (it carries every number "
                             "the report renders; an older one does not: run compare again)", "no such key")
        return "case"
    raise InputError(str(path), "", EXPECTED, "none of their keys (problem_file/results/comparison, index, params)")


def source_formats(folder: Path) -> tuple[str, ...]:
    """The figure formats a written report folder holds: png, and svg where an SVG lies beside its
    figures (figures/*.svg, or a sweep's maps.svg)."""
    folder = Path(folder)
    return ("png", "svg") if any(folder.glob("figures/*.svg")) or any(folder.glob("*.svg")) else ("png",)


def problem_path(results_path: Path, problem_file: str) -> Path:
    """``problem_file`` as results.json names it: relative to the working folder, else to the first
    folder above results_path that holds it."""
    p = Path(problem_file)
    if p.is_absolute() or p.is_file():
        return p
    for up in Path(results_path).resolve().parents:
        if (up / p).is_file():
            return up / p
    raise InputError(str(results_path), "problem_file", "a problem file that exists (relative to the working folder "
                     "or a folder above the results)", problem_file)


def load_case(path: Path, js: dict):
    """(the Comparison of results.json ``js``, rebuilt without evaluating anything; its problem loaded)."""
    from ..problem.build import load_problem
    from ..study.results_file import comparison_from_json

    problem = load_problem(problem_path(path, js["problem_file"]))
    try:
        return comparison_from_json(js, problem)
    except (KeyError, TypeError, IndexError, ValueError) as exc:
        raise InputError(str(path), str(exc).strip("'\""), "a results.json of this version", "a malformed or "
                         f"missing entry ({type(exc).__name__})") from None


def copy_beside(src: Path, out: Path, records) -> None:
    """The trajectory folders a case's records name (the planner's files) and the solve's timings.json,
    copied from src where present."""
    if (src / TIMINGS).is_file() and (src / TIMINGS).resolve() != (out / TIMINGS).resolve():
        shutil.copy2(src / TIMINGS, out / TIMINGS)
    for r in records:
        folder = r.get("folder")
        if folder and r.get("ok") and (src / folder).is_dir() and (src / folder).resolve() != (out / folder).resolve():
            shutil.copytree(src / folder, out / folder, dirs_exist_ok=True)


def render_case_folder(path: Path, out: Path, js: dict | None = None):
    """A comparison's report from its results.json at path into out; returns its Comparison."""
    from .case import render_case

    js = read_json(path) if js is None else js
    c = load_case(path, js)
    out.mkdir(parents=True, exist_ok=True)
    copy_beside(Path(path).parent, out, c.trajectories)
    render_case(c, js, out)
    return c


def render_index(path: Path, out: Path, js: dict) -> None:
    from .index import write_index

    cases = []
    for name in js["cases"]:
        src = Path(path).parent / name / "results.json"
        cases.append((name, render_case_folder(src, out / name)))
    write_index(out, js, cases)
    copy_beside(Path(path).parent, out, ())


def render_sweep(path: Path, out: Path, js: dict) -> None:
    from ..study.sweep_run import SweepParam, finished_points
    from .sweep_maps import write_sweep_report

    src = Path(path).parent
    params = [SweepParam(name, tuple(values)) for name, values in js["params"].items()]
    done = finished_points(src)
    out.mkdir(parents=True, exist_ok=True)
    if src.resolve() != out.resolve():
        shutil.copytree(src / "points", out / "points", dirs_exist_ok=True)
        for name in ("sweep.json", "results.csv"):
            if (src / name).is_file():
                shutil.copy2(src / name, out / name)
    write_sweep_report(out, params, done, js.get("objective"))


def render_from_results(path, out_dir, formats=None) -> str:
    """Render the report of ``path`` into out_dir (module docstring); returns its kind."""
    from ..plotting.save import figure_formats

    path, out = Path(path), Path(out_dir)
    js = read_json(path)
    kind = kind_of(path, js)
    with figure_formats(source_formats(path.parent) if formats is None else formats):
        if kind == "case":
            render_case_folder(path, out, js)
        elif kind == "index":
            render_index(path, out, js)
        else:
            render_sweep(path, out, js)
    return kind
