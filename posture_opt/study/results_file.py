"""results.json: every number a comparison report renders, and the Comparison rebuilt from it.

    results_json(c)              the file's content (wall times included: ``split_times`` moves
                                 them to timings.json)
    comparison_from_json(js, p)  the Comparison the report renders, from the file alone and the
                                 problem ``p`` loaded from its ``problem_file`` (for its
                                 description: names, units, bounds, the robot to draw); nothing is
                                 solved or evaluated
    results_text(js)             the file's text: JSON, indent 2, a list of plain numbers on one line

The file (top level): ``problem``, ``problem_file``, ``seed``, ``versions``, ``initial`` (design,
metrics, objective, statics, and ``q_rad``/``tau_Nm``), ``results`` (each Result's ``solve --json``
form with its ``statics``, and ``design_si``, ``q_rad``, ``tau_Nm`` in SI and, for a per-generation
solver, ``convergence``: gen, evals, n_feasible, best_objective, mean_objective per generation),
``comparison`` (F*, gaps, notes, the paper's numbers, the statics that belong to no one posture,
``sources``), ``landscape`` (study/landscape.py), ``reference_posture`` (study/paper.py),
``pareto`` (study/fronts.py) and ``trajectories`` (study/trajectories.py). SI vectors are stored
beside the file-unit ones so that a report rendered from the file is the report rendered from the
solve, bit for bit; NaN and infinities are null.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..backends.base import Result
from ..model.objectives import METRIC_NAMES
from ..problem.views import design_dict, metrics_dict
from .comparison import Comparison
from .landscape import as_json, from_json
from .paper import PaperComparison

HISTORY_KEYS = ("gen", "evals", "n_feasible", "best_objective", "mean_objective")  # what the convergence figure reads


def _f(x):
    return None if x is None or not math.isfinite(float(x)) else float(x)


def _vec(x):
    return None if x is None else as_json(x)


def convergence(r: Result) -> dict | None:
    """The per-generation columns of HISTORY_KEYS (None without a per-generation history)."""
    if not r.history or "gen" not in r.history[0]:
        return None
    return {k: [_number(h.get(k)) for h in r.history] for k in HISTORY_KEYS}


def _number(x):
    """An int stays an int (counts), a float is _f's (NaN: None)."""
    if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
        return int(x)
    return None if x is None else _f(x)


def result_json(r: Result, problem, statics) -> dict:
    """One Result's block: its ``solve --json`` form, its statics, its SI vectors and convergence."""
    res = r.to_json(problem)
    res["statics"] = statics
    res.update(design_si=_vec(r.design), q_rad=_vec(r.q), tau_Nm=_vec(r.tau_Nm), convergence=convergence(r))
    return res


def results_json(c: Comparison) -> dict:
    """results.json of comparison c (module docstring), wall times included."""
    p = c.problem
    st = c.statics
    best = c.best
    comp = {
        "objective": {"name": p.objective.name, "sense": p.objective.sense},
        "initial_value": _f(c.F_initial),
        "best_value": _f(c.F_best),
        "best_solver": best.solver if best else None,
        "best_backend": best.backend if best else None,
        "best_certified": c.best_certified,
        "gaps": [{"solver": r.solver, "backend": r.backend, "status": r.status,
                  "gap_objective_units": _f(g), "gap_share": _f(sh)} for r, (g, sh) in zip(c.results, c.gaps)],
        "notes": list(c.notes),
        "paper": c.paper.to_json() if c.paper else None,
        "statics": None if st is None else {k: v for k, v in st.items() if k not in ("initial", "results")},
        "sources": dict(c.sources),
    }
    ini = c.initial
    return {
        "problem": p.name,
        "problem_file": c.problem_file,
        "seed": c.seed,
        "versions": c.versions,
        "wall_time_s": c.wall_time_s,
        "initial": {"design": design_dict(p, p.initial_design), "metrics": metrics_dict(ini["metrics"]),
                    "objective": _f(c.F_initial), "statics": st["initial"] if st else None,
                    "q_rad": _vec(ini["q"]), "tau_Nm": _vec(ini["tau_Nm"])},
        "results": [result_json(r, p, st["results"][k] if st else None) for k, r in enumerate(c.results)],
        "comparison": comp,
        "landscape": c.landscape,
        "reference_posture": c.reference_posture,
        "pareto": c.pareto,
        "trajectories": list(c.trajectories),
    }


# ---- wall times ----------------------------------------------------------------------------------
TIMING_KEYS = ("wall_time_s", "time_s", "build_time_s")  # every wall time a results.json block may carry


def split_times(js, path: str = ""):
    """(js without its wall times, {JSON pointer: seconds}) for results.json and timings.json.

    A wall time is a number (or null) under a key of TIMING_KEYS or ending in ``_time_s`` (the IPOPT
    start sample's draw, evaluation and side times too). Wall times change on every run; kept apart,
    a re-run rewrites results.json and the reports byte for byte unless an answer changed. The
    pointers ("/results/2/extra/starts/0/time_s") say where each time belonged."""
    timings = {}
    if isinstance(js, dict):
        out = {}
        for k, v in js.items():
            if (k in TIMING_KEYS or k.endswith("_time_s")) and (v is None or isinstance(v, (int, float))):
                timings[f"{path}/{k}"] = v
                continue
            out[k], t = split_times(v, f"{path}/{k}")
            timings.update(t)
        return out, timings
    if isinstance(js, list):
        out = []
        for i, v in enumerate(js):
            x, t = split_times(v, f"{path}/{i}")
            out.append(x)
            timings.update(t)
        return out, timings
    return js, timings


# ---- the text --------------------------------------------------------------------------------------
def _flat(x) -> bool:
    return isinstance(x, list) and all(v is None or isinstance(v, (int, float)) for v in x)


def results_text(js, indent: int = 2, level: int = 0) -> str:
    """JSON as ``json.dumps(js, indent=2)`` writes it, but with every non-empty list of numbers (and
    nulls) on one line: the landscape's thousands of values stay readable and diffable by row."""
    pad, inner = " " * (indent * level), " " * (indent * (level + 1))
    if isinstance(js, dict) and js:
        items = [f"{inner}{json.dumps(str(k))}: {results_text(v, indent, level + 1)}" for k, v in js.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(js, list) and js and not _flat(js):
        return "[\n" + ",\n".join(inner + results_text(v, indent, level + 1) for v in js) + "\n" + pad + "]"
    if isinstance(js, list):
        return "[" + ", ".join(json.dumps(v, allow_nan=False) for v in js) + "]"
    return json.dumps(js, allow_nan=False)


# ---- the Comparison back -------------------------------------------------------------------------
def _arr(x):
    return None if x is None else from_json(x)


def _or_inf(x) -> float:
    return math.inf if x is None else float(x)


def _metrics(m) -> np.ndarray | None:
    return None if m is None else np.array([m[k] for k in METRIC_NAMES], float)


def _history(conv) -> list:
    if not conv:
        return []
    return [dict(zip(HISTORY_KEYS, row)) for row in zip(*(conv[k] for k in HISTORY_KEYS))]


def result_from_json(res: dict, problem) -> Result:
    """The Result a report renders from its results.json block (no wall time: NaN)."""
    obj = res.get("objective") or {}
    return Result(problem=res["problem"], solver=res["solver"], backend=res["backend"], status=res["status"],
                  raw_status=res["raw_status"], message=res["message"], design=_arr(res["design_si"]),
                  q=_arr(res["q_rad"]), tau_Nm=_arr(res["tau_Nm"]), metrics=_metrics(res["metrics"]),
                  objective_value=obj.get("value"), max_violation=_or_inf(res["max_violation"]),
                  closure_residual=_or_inf(res["closure_residual"]), wall_time_s=math.nan,
                  evaluations=res["evaluations"], seed=res["seed"], interrupted=res["interrupted"],
                  history=_history(res.get("convergence")), extra=res["extra"], violations=dict(res["violations"]),
                  certified=res["certified"], problem_ref=problem)


def _paper(comp: dict) -> PaperComparison | None:
    pj = comp.get("paper")
    if pj is None:
        return None
    return PaperComparison(pj["source"], pj["note"], pj["table"], pj["metrics"], pj["design"],
                           pj["objective_from_metrics"], pj["objective_rounding_uncertainty"], pj["formula"],
                           comp["best_value"], comp["best_solver"], pj["verdict"])


def _statics(js: dict) -> dict | None:
    extra = js["comparison"]["statics"]
    if extra is None:
        return None
    return dict(extra, initial=js["initial"]["statics"], results=[r["statics"] for r in js["results"]])


def comparison_from_json(js: dict, problem) -> Comparison:
    """The Comparison of a results.json (``results_json`` without its wall times): every number from
    the file, ``problem`` (its file loaded) for names, units and the robot; nothing evaluated."""
    comp = js["comparison"]
    results = tuple(result_from_json(r, problem) for r in js["results"])
    best = next((k for k, r in enumerate(results) if (r.solver, r.backend) ==
                 (comp["best_solver"], comp["best_backend"])), None) if comp["best_solver"] is not None else None
    ini = js["initial"]
    initial = {"q": _arr(ini["q_rad"]), "tau_Nm": _arr(ini["tau_Nm"]), "metrics": _metrics(ini["metrics"]),
               "objective": np.array([math.nan if ini["objective"] is None else ini["objective"]])}
    F_init = math.nan if comp["initial_value"] is None else comp["initial_value"]
    gaps = tuple((g["gap_objective_units"], g["gap_share"]) for g in comp["gaps"])
    return Comparison(problem, results, js["seed"], initial, F_init, best, comp["best_certified"], gaps,
                      _paper(comp), js["versions"], math.nan, tuple(comp["notes"]), _statics(js),
                      dict(comp["sources"]), js["problem_file"], js["landscape"], js["reference_posture"],
                      js["pareto"], tuple(js["trajectories"]))
