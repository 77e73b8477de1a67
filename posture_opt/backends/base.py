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

from ..problem.views import contacts_list, design_dict, joints_list, metrics_dict, objective_dict, pose_dict

STATUSES = ("optimal", "feasible", "infeasible", "failed")


@dataclass(frozen=True)
class Profile:
    """A validated solver profile: backend name and its Options model instance."""

    name: str
    backend: str
    description: str
    options: Any
    path: Path | None = None


@dataclass(frozen=True, repr=False)
class Result:
    """What a backend answered on a problem, in one shape for every backend.

    ``status`` is one of STATUSES (``raw_status`` the solver's own word, ``message`` why);
    ``design`` the answer in SI (m, rad; None without one), ``q`` its joint angles [rad],
    ``tau_Nm`` the joint torques, ``metrics`` the four metrics, ``objective_value`` F, all
    recomputed at the answer by the problem's shared Functions (so answers compare like with
    like); ``max_violation`` and ``violations`` the constraint layer's verdict there (normalized,
    0 = met); ``certified`` True for an optimum the backend certifies (the grid). In file units:
    :attr:`design_file_units`, :attr:`joints` (by joint name); the ``solve --json`` form:
    :meth:`to_dict` (with ``contacts``: each contact's wrench at the answer, world frame, on the
    robot: the problem's fixed ones, or under ``forces: equilibrium`` those of the statics
    program whose torques ``joints`` gives). ``history`` and ``extra`` hold what a backend records beside (a GA's
    logbook, IPOPT's starts).
    """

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
    max_violation: float  # the largest constraint-group violation (problem/constraints.py), normalized
    closure_residual: float
    wall_time_s: float
    evaluations: int
    seed: int | None
    interrupted: bool = False
    history: list = field(default_factory=list)  # GA logbook rows: gen, evals, best, mean, n_feasible, ...
    extra: dict = field(default_factory=dict)  # backend-specific detail (starts, cells, ...)
    violations: dict = field(default_factory=dict)  # {constraint group: violation} at the answer
    certified: bool = False  # status optimal from a backend that certifies (run_profile sets it)
    problem_ref: Any = field(default=None, repr=False, compare=False)  # the problem solved (to_json's default)

    @property
    def found(self) -> bool:
        return self.status in ("optimal", "feasible")

    def __repr__(self) -> str:
        parts = [f"solver={self.solver!r}", f"status={self.status!r}"]
        if self.objective_value is not None:
            parts.append(f"objective={self.objective_value:.6g}")
        design = self.design_file_units
        if design is not None:
            parts.append("design={" + ", ".join(f"{k}: {v:.4g}" for k, v in design.items()) + "}")
        elif self.design is not None:
            parts.append(f"design={np.array2string(np.asarray(self.design), precision=4)}")
        parts += [f"max_violation={self.max_violation:.2g}", f"evaluations={self.evaluations}",
                  f"wall_time_s={self.wall_time_s:.3g}"]
        return f"Result({', '.join(parts)})"

    @property
    def joints(self) -> dict | None:
        """{joint name: {"angle_deg", "torque_Nm", "torque_max_Nm"}} at the answer (None without one)."""
        if self.q is None or self.problem_ref is None:
            return None
        rows = joints_list(self.problem_ref, self.q, self.tau_Nm)
        return {r["name"]: {k: r[k] for k in ("angle_deg", "torque_Nm", "torque_max_Nm")} for r in rows}

    def to_dict(self, problem=None) -> dict:
        """The ``solve --json`` form: plain numbers, lists and dicts (JSON-ready)."""
        return self.to_json(problem)

    @property
    def design_file_units(self) -> dict | None:
        """{Px, Pz, Ry_deg, ...: value in file units} of the answer (None without one)."""
        if self.design is None or self.problem_ref is None:
            return None
        return design_dict(self.problem_ref, self.design)

    def to_json(self, problem=None) -> dict:
        """The ``solve --json`` form (problem: default the one solved)."""
        problem = self.problem_ref if problem is None else problem
        if problem is None:
            raise TypeError("to_json needs the problem for a Result built without one")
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
            "contacts": self._contacts(problem) if ok and self.tau_Nm is not None else None,
            "metrics": metrics_dict(self.metrics) if self.metrics is not None else None,
            "max_violation": _finite(self.max_violation),
            "violations": {k: _finite(v) for k, v in self.violations.items()},
            "closure_residual": _finite(self.closure_residual),
            "wall_time_s": self.wall_time_s,
            "evaluations": self.evaluations,
            "seed": self.seed,
            "certified": self.certified,
            "extra": _jsonable(self.extra),
        }


    def _contacts(self, problem) -> list[dict] | None:
        """The contact wrenches at the answer, world frame, on the robot (problem.contact_wrenches:
        the fixed ones, or under forces: equilibrium the statics program's, whose torques
        ``joints`` gives)."""
        return contacts_list(problem, problem.contact_wrenches(self.design, self.q))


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

    Returns q, tau, metrics, objective, the constraint groups' Violations (one point), their
    worst (``max_violation``), the closure residual (max abs row, m or rad) and ``feasible``,
    the one verdict (problem/constraints.py). Where the contacts are open (``contacts_closed`` false)
    tau, metrics and objective are None: torques there are not a posture's.
    """
    design = np.asarray(design, float)
    ev = problem.evaluate(design) if q is None else problem.evaluate_q(design, q)
    q = ev["q"] if q is None else np.asarray(q, float)
    v = problem.violations(ev)
    out = {"q": np.asarray(q, float), "violations": v, "max_violation": float(v.worst[0]),
           "closure_residual": float(v.closure_residual()[0]), "feasible": bool(v.feasible[0])}
    if not v.contacts_closed[0]:  # the limbs miss their contacts: torques there mean nothing
        return out | {"tau_Nm": None, "metrics": None, "objective": None}
    return out | {"tau_Nm": ev["tau_Nm"], "metrics": ev["metrics"], "objective": float(ev["objective"][0])}


def make_result(problem, profile: Profile, *, design, status: str, raw_status: str, message: str = "",
                q=None, wall_time_s: float, evaluations: int, seed, interrupted=False, history=None,
                extra=None) -> Result:
    """Build a Result with everything recomputed from the final design by the shared Functions.

    A ``feasible``/``optimal`` status whose recomputed answer the constraint layer does not find
    feasible is downgraded to ``infeasible`` (with the unmet groups added): a status never
    overstates.
    """
    assert status in STATUSES, status
    if design is None:
        return Result(problem.name, profile.name, profile.backend, status, raw_status, message, None, None, None,
                      None, None, math.inf, math.inf, wall_time_s, evaluations, seed, interrupted,
                      list(history or []), dict(extra or {}), problem_ref=problem)
    v = violation_at(problem, design, q)
    if status in ("optimal", "feasible") and not v["feasible"]:
        unmet = ", ".join(v["violations"].unmet())
        why = (f"recomputed: {unmet} not met (worst violation {v['max_violation']:.3g} > tolerance "
               f"{problem.tolerance:g})")
        message = (message + "; " if message else "") + why
        status = "infeasible"
    return Result(problem.name, profile.name, profile.backend, status, raw_status, message,
                  np.asarray(design, float), v["q"], v["tau_Nm"], v["metrics"], v["objective"], v["max_violation"],
                  v["closure_residual"], wall_time_s, evaluations, seed, interrupted, list(history or []),
                  dict(extra or {}), v["violations"].as_dict(), problem_ref=problem)


class Backend(Protocol):
    """What every backend module provides (checked by the registry when it loads the module).

    ``certifies``: True only for a backend whose ``optimal`` is a global certificate (the grid,
    within its stated assumption); IPOPT's ``optimal`` is a local optimum. ``solve`` always
    gets an int seed (run_profile draws one for None and records it) and decides feasibility
    only through the problem's constraint layer (``problem.violations``, make_result).
    """

    name: str
    certifies: bool
    Options: type  # pydantic model of its profile options (extra keys forbidden)

    def available(self) -> bool: ...

    def solve(self, problem, profile: Profile, seed: int) -> Result: ...


BACKEND_ATTRIBUTES = {"name": str, "certifies": bool}
BACKEND_CALLABLES = ("available", "solve")


def check_backend(module) -> None:
    """TypeError unless ``module`` provides the Backend contract (names, types, Options model)."""
    missing = [a for a, t in BACKEND_ATTRIBUTES.items() if not isinstance(getattr(module, a, None), t)]
    missing += [a for a in BACKEND_CALLABLES if not callable(getattr(module, a, None))]
    opts = getattr(module, "Options", None)
    if not (isinstance(opts, type) and hasattr(opts, "model_validate")):
        missing.append("Options (a pydantic model)")
    if missing:
        raise TypeError(f"backend module {module.__name__} lacks {', '.join(missing)} (backends/base.py: Backend)")


def importable(module: str) -> bool:
    """A backend's availability check: its solver package imports."""
    import importlib

    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


def search_result(problem, profile: Profile, *, best, interrupted: bool, stopped: str, done: str, unmet,
                  wall_time_s: float, evaluations: int, seed, history, extra, what: str = "point") -> Result:
    """The Result of a population search (GA, CMA-ES): its best so far under Deb's order,
    ``best`` = ((1 if feasible else 0, ...), design) or None; ``feasible`` or ``infeasible``,
    never ``optimal``. ``stopped``: the message when interrupted; ``done``: the raw status
    otherwise; ``unmet()``: which constraints no evaluated point met (called only when needed)."""
    if best is None:
        return make_result(problem, profile, design=None, status="failed", raw_status="interrupted",
                           message="interrupted before the first generation was evaluated", wall_time_s=wall_time_s,
                           evaluations=evaluations, seed=seed, interrupted=True, extra=extra)
    feasible = best[0][0] == 1
    msg = [stopped] if interrupted else []
    if not feasible:
        msg.append(unmet() or f"the best {what} violates a constraint")
    return make_result(problem, profile, design=best[1], status="feasible" if feasible else "infeasible",
                       raw_status="interrupted" if interrupted else done, message="; ".join(msg),
                       wall_time_s=wall_time_s, evaluations=evaluations, seed=seed, interrupted=interrupted,
                       history=history, extra=extra)


def sense_sign(problem) -> float:
    """+1 to maximize, -1 to minimize: g = sign * F is always maximized."""
    return 1.0 if problem.objective.sense == "maximize" else -1.0


def gap(problem, value: float, best: float, initial: float) -> float:
    """Share of the possible improvement missed: (F* - F) / (F* - F_initial), sense-aware, >= 0 when worse."""
    denom = best - initial
    if denom == 0:
        return 0.0 if value == best else math.inf
    return float((best - value) / denom)
