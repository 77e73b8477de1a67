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


def solve(problem: Problem, profile, seed: int | None = None) -> Result:
    """Solve ``problem`` with ``profile`` (a Profile, a path, or a shipped name). seed None: one is
    drawn and recorded in the Result (``result.seed``), so the run can be repeated."""
    from .solving.runner import run_profile

    return run_profile(problem, load_profile(profile), seed)


def evaluate(problem: Problem, pose) -> dict:
    """Everything at one posture: ``pose`` is {design variable: value in file units (m, deg)}
    (missing ones take their initial value) or a design vector in SI. Returns joint angles,
    torques, metrics, the objective, and the constraint groups' violations and verdict."""
    if isinstance(pose, dict):
        unknown = sorted(set(pose) - {v.name for v in problem.design})
        if unknown:
            raise InputError("pose", unknown[0], f"a design variable of {problem.name} "
                             f"({', '.join(v.name for v in problem.design)})", f"'{unknown[0]}'")
        design = np.array([v.from_file_units(pose[v.name]) if v.name in pose else v.initial for v in problem.design])
    else:
        design = np.asarray(pose, float).ravel()
        if design.shape != (problem.n_design,):
            raise InputError("pose", "design", f"{problem.n_design} values in SI", f"{design.size}")
    return posture_summary(problem, design)


__all__ = ["Problem", "Result", "Profile", "STATUSES", "InputError", "load_problem", "problem_from_dict",
           "load_profile", "solve",
           "evaluate", "shipped_profiles"]  # and Resolver, imported when asked for (__getattr__)
