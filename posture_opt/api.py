"""The Python API: load a problem, pick a solver profile, solve, read the Result.

    import posture_opt as po
    problem = po.load_problem("problems/paper-case1.yaml")   # or po.problem_from_dict({...}, base_dir)
    result = po.solve(problem, "ipopt", seed=0)               # a shipped profile by name, or a path
    result.status, result.objective_value, result.design_file_units, result.violations
    po.evaluate(problem, {"Px": 0.05, "Pz": 0.70, "Ry": -5.0})  # one posture, file units (m, deg)
    taller = problem.with_params(box_height_m=0.8)             # problems/push-box.yaml's parameters

Statuses (cvxpy's habit: one fixed set of strings): "optimal" (a certificate or a local
optimum, ``result.certified`` says which), "feasible" (a feasible answer without one: any GA),
"infeasible", "failed". Every bad input raises :class:`posture_opt.errors.InputError` with the
file (or ``<problem dict>``), key, line, what was expected and what was found.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .backends.base import STATUSES, Profile, Result
from .backends.registry import load_profile, shipped_profiles
from .errors import InputError
from .problem.build import load_problem, problem_from_dict
from .problem.types import PostureProblem as Problem
from .problem.views import posture_summary


def __getattr__(name):
    if name == "Resolver":  # the warm-started re-solver (solving/resolve.py), imported when asked for
        from .solving.resolve import Resolver

        return Resolver
    raise AttributeError(name)


def solve(problem: Problem | str | Path, profile, seed: int | None = None) -> Result:
    """Solve ``problem`` (a Problem, or a problem file's path or shipped name) with ``profile`` (a
    Profile, a path, or a shipped name). seed None: one is drawn and recorded in the Result
    (``result.seed``), so the run can be repeated. Bad input raises InputError."""
    from .solving.runner import run_profile

    return run_profile(_as_problem(problem), load_profile(profile), seed)


def _as_problem(problem) -> Problem:
    if isinstance(problem, Problem):
        return problem
    if isinstance(problem, (str, Path)):
        return load_problem(problem)
    raise InputError("problem", "", "a Problem (po.load_problem) or a problem file's path or shipped name",
                     f"{type(problem).__name__}")


def evaluate(problem: Problem | str | Path, pose) -> dict:
    """Everything at one posture: ``pose`` is {design variable: value in file units (m, deg)}
    (missing ones take their initial value) or a design vector in SI. Returns joint angles,
    torques, metrics, the objective, and the constraint groups' violations and verdict. A value
    that is not a finite number, or outside its variable's bounds, raises InputError."""
    problem = _as_problem(problem)
    if isinstance(pose, dict):
        unknown = sorted(set(pose) - {v.name for v in problem.design})
        if unknown:
            raise InputError("pose", unknown[0], f"a design variable of {problem.name} "
                             f"({', '.join(v.name for v in problem.design)})", f"'{unknown[0]}'")
        design = np.array([v.from_file_units(_number(v.name, pose[v.name])) if v.name in pose else v.initial
                           for v in problem.design])
    else:
        try:
            design = np.asarray(pose, float).ravel()
        except (TypeError, ValueError):
            raise InputError("pose", "design", f"{problem.n_design} numbers in SI", repr(pose)[:60]) from None
        if design.shape != (problem.n_design,):
            raise InputError("pose", "design", f"{problem.n_design} values in SI", f"{design.size}")
    for v, x in zip(problem.design, design):
        if not np.isfinite(x) or not v.lower - 1e-12 <= x <= v.upper + 1e-12:
            lo, hi, val = v.to_file_units(v.lower), v.to_file_units(v.upper), v.to_file_units(x)
            raise InputError("pose", v.name, f"a value within the bounds [{lo:g}, {hi:g}] {v.unit}", f"{val:g}")
    return posture_summary(problem, design)


def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError("pose", name, "a number (file units: m, deg)", repr(value)[:60])
    try:
        return float(value)
    except OverflowError:
        raise InputError("pose", name, "a finite number", repr(value)[:60]) from None


__all__ = ["Problem", "Result", "Profile", "STATUSES", "InputError", "load_problem", "problem_from_dict",
           "load_profile", "solve",
           "evaluate", "shipped_profiles"]  # and Resolver, imported when asked for (__getattr__)
