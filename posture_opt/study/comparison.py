"""The data of a comparison report: what several solver profiles answered on one problem, and
how the answers compare. A leaf of report/: pure data and helpers, no solving (the solves are
``posture_opt.study.run``'s) and no rendering.

The comparison, for results R_k with objective values F_k (recomputed by the shared Functions):

    F*        the best value over results with status ``optimal`` (a certificate or a local
              optimum); without one, the best found value. It is "certified" when a result
              certified by its backend (Result.certified: the grid) is within CERTIFY_SHARE of
              the possible improvement of it (the certificate's resolution; a better local
              optimum refines it), else labelled "local optimum" or "best found"
    F_init    the objective at the problem's initial design, problem.evaluate(initial_design)
    gap_k     = s (F* - F_k)            in objective units, s = +1 maximize, -1 minimize (>= 0 worse)
    share_k   = (F* - F_k) / (F* - F_init)   the share of the possible improvement missed

A result without a feasible answer has no gap (None); its row still carries status and reason.
"""

from __future__ import annotations

import glob
import math
import os
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from ..backends.base import Result, gap, sense_sign
from ..problem.views import design_dict, metrics_dict
from ..report import paper



@dataclass(frozen=True)
class Comparison:
    problem: object
    results: tuple[Result, ...]
    seed: int | None
    initial: dict  # problem.evaluate(initial_design), numpy arrays
    F_initial: float
    best_index: int | None  # index into results of F* (None: nothing feasible)
    best_certified: bool
    gaps: tuple  # per result: (gap in objective units, share) or (None, None)
    paper: paper.PaperComparison | None
    versions: dict
    wall_time_s: float
    notes: tuple = field(default_factory=tuple)
    statics: dict | None = None  # study.compute_statics: JSON-ready statics of every posture
    # where the report may say "the paper": the reference source (problem.reference.source) of the
    # problem whose numbers a role uses, None for a problem without a ``reference`` block; roles:
    # "forces" (the fixed forces of the statics), "initial" (the initial posture), "cases" (the
    # fixed-force cases a push study compares with). Not in results.json.
    sources: dict = field(default_factory=dict)

    @property
    def best(self) -> Result | None:
        return None if self.best_index is None else self.results[self.best_index]

    @property
    def best_label(self) -> str:
        """How sure F* is: "certified", "local optimum" (IPOPT converged) or "best found"."""
        b = self.best
        if b is None:
            return "none"
        return "certified" if self.best_certified else ("local optimum" if b.status == "optimal" else "best found")

    @property
    def F_best(self) -> float | None:
        b = self.best
        return None if b is None else b.objective_value


CERTIFY_SHARE = 1e-3  # a certificate confirms F* when it misses at most this share of F* - F_init


def is_certified(r: Result) -> bool:
    return r.certified and r.objective_value is not None


def better(problem, a: float, b: float) -> bool:
    """True when value a is strictly better than b under the objective's sense."""
    return sense_sign(problem) * (a - b) > 0


def build_comparison(problem, results, seed=None, wall_time_s: float = 0.0, statics: dict | None = None,
                     sources: dict | None = None) -> Comparison:
    """The comparison of already computed results (see the module docstring); ``statics``: an
    earlier ``study.compute_statics`` of the same results (kept as is); ``sources``: see
    Comparison.sources (default: the problem's own reference for every role)."""
    results = tuple(results)
    init = problem.evaluate(problem.initial_design)
    F_init = float(init["objective"][0])
    s = sense_sign(problem)

    def pick(pred):
        idx = [k for k, r in enumerate(results) if pred(r)]
        return max(idx, key=lambda k: s * results[k].objective_value) if idx else None

    best = pick(lambda r: r.status == "optimal" and r.objective_value is not None)
    if best is None:
        best = pick(lambda r: r.found and r.objective_value is not None)
    cert = pick(is_certified)
    certified = cert is not None and (cert == best or gap(problem, results[cert].objective_value,
                                                          results[best].objective_value, F_init) <= CERTIFY_SHARE)
    notes = []
    gaps = []
    for r in results:
        if best is None or not r.found or r.objective_value is None:
            gaps.append((None, None))
            continue
        F_star = results[best].objective_value
        gaps.append((s * (F_star - r.objective_value), gap(problem, r.objective_value, F_star, F_init)))
    if certified:
        for r, (g, _) in zip(results, gaps):
            if g is not None and g < -1e-9 * max(1.0, abs(results[best].objective_value)):
                notes.append(f"{r.solver} ({r.backend}, {r.status}) found a value better than the certified "
                             f"optimum by {-g:.3g}: the certificate is at the grid's resolution, not exact")
            elif g is not None and r.status == "optimal" and not r.certified and (
                    gap(problem, r.objective_value, results[best].objective_value, F_init) > 1e-3):
                notes.append(f"{r.solver} ({r.backend}) stopped at a local optimum {g:.3g} below the certified "
                             "one: it missed the global optimum")
    pc = paper.compare(problem, results[best] if best is not None else None, F_init, certified)
    if sources is None:
        src = paper.source_of(problem)
        sources = {"forces": src, "initial": src, "cases": src}
    return Comparison(problem, results, seed, init, F_init, best, certified, tuple(gaps), pc, library_versions(),
                      wall_time_s, tuple(notes), statics, dict(sources))


# ---- versions ------------------------------------------------------------------------------
def library_versions() -> dict:
    """Versions of the numerical libraries: casadi, deap, ipopt (from CasADi's bundled library)."""
    out = {}
    for name in ("casadi", "deap", "numpy", "matplotlib"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    out["ipopt"] = ipopt_version(out.get("casadi"))
    return out


def ipopt_version(casadi_version=None) -> str:
    """IPOPT's version from the shared library CasADi ships (libipopt.so.X.Y.Z), else 'bundled with casadi X'."""
    try:
        import casadi

        folder = os.path.dirname(casadi.__file__)
        if not casadi.has_nlpsol("ipopt"):
            return "not available in this casadi"
    except Exception:  # pragma: no cover - casadi missing
        return "unknown (casadi not importable)"
    found = []
    for path in glob.glob(os.path.join(folder, "libipopt*")):
        tail = os.path.basename(path).split(".so.")[-1] if ".so." in path else ""
        parts = tail.split(".")
        if len(parts) == 3 and all(p.isdigit() for p in parts):
            found.append(tuple(int(p) for p in parts))
    if found:
        return ".".join(map(str, max(found))) + f", bundled with casadi {casadi_version}"
    return f"bundled with casadi {casadi_version}"


# ---- JSON -------------------------------------------------------------------------------------
def _f(x):
    return None if x is None or not math.isfinite(float(x)) else float(x)


def comparison_json(c: Comparison, statics_extra: dict | None = None) -> dict:
    """results.json: the problem in brief, versions, the initial posture, every Result in its
    ``solve --json`` form (each with its ``statics`` block), and the comparison block (with the
    statics that belong to no single posture: ``statics_extra``, from report.statics_section.section)."""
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
        "statics": statics_extra,
    }
    results = [r.to_json(p) for r in c.results]
    for k, res in enumerate(results):
        res["statics"] = st["results"][k] if st else None
    return {
        "problem": p.name,
        "problem_file": display_path(p.path),
        "seed": c.seed,
        "versions": c.versions,
        "wall_time_s": c.wall_time_s,
        "initial": {"design": design_dict(p, p.initial_design), "metrics": metrics_dict(c.initial["metrics"]),
                    "objective": _f(c.F_initial), "statics": st["initial"] if st else None},
        "results": results,
        "comparison": comp,
    }


TIMING_KEYS = ("wall_time_s", "time_s", "build_time_s")  # every wall time a results.json block may carry


def split_timings(js, path: str = ""):
    """(js without its wall times, {JSON pointer: seconds}) for results.json and timings.json.

    Wall times change on every run; kept apart, a re-run rewrites results.json and the reports byte
    for byte unless an answer changed. The pointers ("/results/2/extra/starts/0/time_s") say where
    each time belonged."""
    timings = {}
    if isinstance(js, dict):
        out = {}
        for k, v in js.items():
            if k in TIMING_KEYS and (v is None or isinstance(v, (int, float))):
                timings[f"{path}/{k}"] = v
                continue
            out[k], t = split_timings(v, f"{path}/{k}")
            timings.update(t)
        return out, timings
    if isinstance(js, list):
        out = []
        for i, v in enumerate(js):
            x, t = split_timings(v, f"{path}/{i}")
            out.append(x)
            timings.update(t)
        return out, timings
    return js, timings


def display_path(path) -> str:
    """A path relative to the current folder when it lies inside it (reports are committed)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def ratio_pct(problem, tau_Nm) -> np.ndarray:
    """Torque ratio per joint, 100 |tau_i| / tau_max_i [%]."""
    return 100.0 * np.abs(np.asarray(tau_Nm, float)) / problem.torque_max_Nm
