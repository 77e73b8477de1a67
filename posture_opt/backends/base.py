"""The one Result every backend returns, the status vocabulary, and the backend interface.

A Result's objective, metrics, torques and violation are recomputed from its final design
(and joint vector) by the problem's shared Functions, so that reports compare like with like.
Statuses: ``optimal`` (a local optimality certificate: IPOPT converged, or the grid's
certificate), ``feasible`` (a feasible answer without one: a GA result is never optimal),
``infeasible`` (nothing feasible found; ``message`` says which constraints), ``failed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..summary import design_dict, joints_list, metrics_dict, objective_dict, pose_dict

STATUSES = ("optimal", "feasible", "infeasible", "failed")
FEASIBILITY_TOL = 1e-8  # closure residual [m, rad] and torque-limit excess [Nm] tolerated
# above this closure residual a posture does not touch its contacts (the IK failed, or IPOPT
# stopped far from closure): its Result carries no torques, metrics or objective, only violation
CLOSURE_REPORT_TOL = 1e-6


@dataclass(frozen=True)
class Profile:
    """A validated solver profile: backend name and its Options model instance."""

    name: str
    backend: str
    description: str
    options: Any
    path: Path | None = None


@dataclass(frozen=True)
class Result:
    problem: str
    solver: str
    backend: str
    status: str
    raw_status: str
    message: str
    design: np.ndarray | None  # SI
    q: np.ndarray | None  # rad
    tau_Nm: np.ndarray | None
    metrics: np.ndarray | None
    objective_value: float | None
    max_violation: float
    closure_residual: float
    wall_time_s: float
    evaluations: int
    seed: int | None
    interrupted: bool = False
    history: list = field(default_factory=list)  # GA logbook rows: gen, evals, best, mean, n_feasible, ...
    extra: dict = field(default_factory=dict)  # backend-specific detail (starts, cells, ...)

    @property
    def found(self) -> bool:
        return self.status in ("optimal", "feasible")

    def to_json(self, problem) -> dict:
        """The ``solve --json`` form."""
        ok = self.design is not None
        return {
            "problem": self.problem,
            "solver": self.solver,
            "backend": self.backend,
            "status": self.status,
            "raw_status": self.raw_status,
            "message": self.message,
            "interrupted": self.interrupted,
            "objective": objective_dict(problem, self.objective_value),
            "design": design_dict(problem, self.design) if ok else None,
            "pose": pose_dict(problem.pose_of(self.design)) if ok else None,
            "joints": joints_list(problem, self.q, self.tau_Nm) if ok and self.q is not None else None,
            "metrics": metrics_dict(self.metrics) if self.metrics is not None else None,
            "max_violation": _finite(self.max_violation),
            "closure_residual": _finite(self.closure_residual),
            "wall_time_s": self.wall_time_s,
            "evaluations": self.evaluations,
            "seed": self.seed,
            "extra": _jsonable(self.extra),
        }


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return _finite(float(obj))
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def violation_at(problem, design, q=None) -> dict:
    """Recompute everything at a final design; q from the IK unless given.

    Returns q, tau, metrics, objective, closure residual (max abs), and max_violation, the
    largest of: bound excess [SI], closure residual, torque excess over the limit [Nm] (where
    the problem declares torque_limits), IK
    failure (negative reach margin, lateral mismatch, position-limit excess [rad]).
    """
    design = np.asarray(design, float)
    ev_ik = problem.evaluate(design)
    if q is None:
        q = ev_ik["q"]
        ik_viol = float(ev_ik["ik_violation"][0])
    else:
        ik_viol = _position_limit_excess(problem, q)
    ev = problem.evaluate_q(design, q)
    closure = float(np.max(np.abs(ev["closure"])))
    tau = ev["tau_Nm"]
    torque_excess_Nm = (float(np.max(np.maximum(0.0, np.abs(tau) - problem.torque_max_Nm)))
                        if "torque_limits" in problem.constraints else 0.0)
    bound = float(np.max(np.maximum(0.0, np.maximum(problem.lower - design, design - problem.upper))))
    worst = max(bound, closure, torque_excess_Nm, ik_viol)
    if closure > CLOSURE_REPORT_TOL:  # the limbs miss their contacts: torques there mean nothing
        return {"q": np.asarray(q, float), "tau_Nm": None, "metrics": None, "objective": None,
                "closure_residual": closure, "max_violation": worst}
    return {"q": np.asarray(q, float), "tau_Nm": tau, "metrics": ev["metrics"],
            "objective": float(ev["objective"][0]), "closure_residual": closure, "max_violation": worst}


def _position_limit_excess(problem, q) -> float:
    worst = 0.0
    for j in problem.robot.joints:
        if j.limits_rad is not None:
            worst = max(worst, j.limits_rad[0] - q[j.index], q[j.index] - j.limits_rad[1])
    return float(worst)


def make_result(problem, profile: Profile, *, design, status: str, raw_status: str, message: str = "",
                q=None, wall_time_s: float, evaluations: int, seed, interrupted=False, history=None,
                extra=None) -> Result:
    """Build a Result with everything recomputed from the final design by the shared Functions.

    A ``feasible``/``optimal`` status whose recomputed violation exceeds FEASIBILITY_TOL is
    downgraded to ``infeasible`` (with the reason added): a status never overstates.
    """
    assert status in STATUSES, status
    if design is None:
        return Result(problem.name, profile.name, profile.backend, status, raw_status, message, None, None, None,
                      None, None, math.inf, math.inf, wall_time_s, evaluations, seed, interrupted,
                      list(history or []), dict(extra or {}))
    v = violation_at(problem, design, q)
    if status in ("optimal", "feasible") and v["max_violation"] > FEASIBILITY_TOL:
        message = (message + "; " if message else "") + f"recomputed violation {v['max_violation']:.3g} exceeds tolerance"
        status = "infeasible"
    return Result(problem.name, profile.name, profile.backend, status, raw_status, message,
                  np.asarray(design, float), v["q"], v["tau_Nm"], v["metrics"], v["objective"], v["max_violation"],
                  v["closure_residual"], wall_time_s, evaluations, seed, interrupted, list(history or []),
                  dict(extra or {}))


class Backend(Protocol):
    """What every backend module provides."""

    name: str
    Options: type  # pydantic model of its profile options (extra keys forbidden)

    def available(self) -> bool: ...

    def solve(self, problem, profile: Profile, seed: int | None) -> Result: ...


def sense_sign(problem) -> float:
    """+1 to maximize, -1 to minimize: g = sign * F is always maximized."""
    return 1.0 if problem.objective.sense == "maximize" else -1.0


def gap(problem, value: float, best: float, initial: float) -> float:
    """Share of the possible improvement missed: (F* - F) / (F* - F_initial), sense-aware, >= 0 when worse."""
    denom = best - initial
    if denom == 0:
        return 0.0 if value == best else math.inf
    return float((best - value) / denom)
