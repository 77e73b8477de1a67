"""The data of a comparison report: what several solver profiles answered on one problem, and
how the answers compare: pure data and helpers, no solving (the solves are ``study/run.py``'s,
the analyses a report shows ``study/analyses.py``'s) and no rendering (report/).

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
import os
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from ..backends.base import Result, gap, sense_sign
from . import paper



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
    statics: dict | None = None  # study.run.compute_statics: JSON-ready statics of every posture
    # where the report may say "the paper": the reference source (problem.reference.source) of the
    # problem whose numbers a role uses, None for a problem without a ``reference`` block; roles:
    # "forces" (the fixed forces of the statics), "initial" (the initial posture), "cases" (the
    # fixed-force cases a push study compares with)
    sources: dict = field(default_factory=dict)
    problem_file: str = ""  # the problem file as the report names it (display_path at the solve)
    # the analyses a report shows beside the answers (study/analyses.py), JSON-ready; None: not computed
    landscape: dict | None = None  # study/landscape.py: slices and contour through the optimum
    reference_posture: dict | None = None  # study/paper.py: the reference block's posture, evaluated
    pareto: dict | None = None  # study/fronts.py: reference point, hypervolumes, the postures drawn
    trajectories: tuple = ()  # study/trajectories.py: records of the trajectories written beside the report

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
                      wall_time_s, tuple(notes), statics, dict(sources), display_path(problem.path))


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


def display_path(path) -> str:
    """A path relative to the current folder when it lies inside it (reports are committed)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def ratio_pct(problem, tau_Nm) -> np.ndarray:
    """Torque ratio per joint, 100 |tau_i| / tau_max_i [%]."""
    return 100.0 * np.abs(np.asarray(tau_Nm, float)) / problem.torque_max_Nm
