"""The posture problem: one immutable object, built once from a problem file and its robot.

Maths (the paper's model, MODEL.md). Body pose p = (Px, Py, Pz, Rx, Ry, Rz), of which the
problem's design variables d move and the rest are fixed; joint angles q (n,).

    T_world_c(p, q)          forward kinematics of every contact frame c (eq. 1)
    J_c(p, q)  (6 x n)       geometric Jacobian of c, by algorithmic differentiation (eq. 4)
    tau = sum_c J_c^T w_c    joint torques under the contact wrenches w_c = (f_c, m_c) (eq. 5)
    r_c = [p_c - p_c*, rot_err(R_c*, R_c)]     kinematic-closure residual
    q = IK(p)                the analytic planar IK (eq. 2), with reach margins, or the numerical
                             one (model/ik_numeric.py) where the planar one does not fit (problem/ik_choice.py)

A surface contact closes 6 rows r_c (position and orientation) and takes a wrench; a point
contact closes its 3 position rows and takes a force (its moment rows of W are zero).

Every backend consumes the compiled :class:`casadi.Function` objects held here
(``ik``, ``fk``, ``jacobians``, ``torque_map``, ``torques``, ``closure``, ``evaluate``); none
re-derives kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from . import constraints as cons
from ..model.objectives import ObjectiveKind
from ..model.robot import Robot
from .compile import pose_expr
from .compiled import Compiled, Workspace

@dataclass(frozen=True)
class DesignVar:
    name: str  # pose component (Px, Pz, Ry, ...) or, for a joint angle, the joint's name
    index: int | None  # position in the pose vector (None: a joint angle)
    lower: float  # SI (m or rad)
    upper: float
    initial: float
    unit: str  # unit in files and reports: "m" or "deg"
    joint: int | None = None  # a joint angle [rad]: the joint's index in the robot (index is None)

    @property
    def kind(self) -> str:
        """"pose" (a body-pose component) or "joint" (a named joint angle)."""
        return "pose" if self.joint is None else "joint"

    @property
    def file_key(self) -> tuple:
        """Its key path in the problem file: ("body_pose", "design", name) or ("joints", "design", name)."""
        return ("body_pose", "design", self.name) if self.joint is None else ("joints", "design", self.name)

    def to_file_units(self, value_si: float) -> float:
        """SI (m, rad) -> the file's unit (m, deg): the one conversion of a design value."""
        return float(np.degrees(value_si)) if self.unit == "deg" else float(value_si)

    def from_file_units(self, value: float) -> float:
        """The file's unit (m, deg) -> SI (m, rad)."""
        return float(np.radians(value)) if self.unit == "deg" else float(value)

    @property
    def report_name(self) -> str:
        return f"{self.name}_deg" if self.unit == "deg" else self.name


@dataclass(frozen=True)
class ContactTarget:
    name: str
    limb: str
    position_m: np.ndarray
    rpy_rad: np.ndarray
    R_world: np.ndarray
    force_N: np.ndarray
    moment_Nm: np.ndarray
    friction_coefficient: float | None


@dataclass(frozen=True)
class StaticsSettings:
    """The problem file's ``statics:`` block, SI: body weight mg [N] at the COG (None when not
    given), the unit direction the robot pushes (world), the push size [N] for distribution
    programs and reports (None: that of the fixed palm forces), cones, torsion bound."""

    weight_N: float | None
    push_direction: tuple[float, float, float]
    push_force_N: float | None
    friction_cone: str  # "pyramid" | "soc"
    torsion: bool


@dataclass(frozen=True)
class Objective:
    kind: ObjectiveKind

    @property
    def name(self) -> str:
        return self.kind.name

    @property
    def sense(self) -> str:
        return self.kind.sense

    @property
    def unit(self) -> str:
        return self.kind.unit


# the tie_break kinds (solving/tiebreak.py: the secondary objective T of each)
TIE_BREAK_KINDS = {"upright": "the most upright body (least tilt sqrt(Rx^2 + Ry^2) of the pose)",
                   "least_motion": "the least joint motion from the initial posture (||q - q_initial||)"}


@dataclass(frozen=True)
class TieBreak:
    kind: str  # a key of TIE_BREAK_KINDS
    tolerance: float  # in the objective's unit

    @property
    def description(self) -> str:
        return TIE_BREAK_KINDS[self.kind]


@dataclass(frozen=True)
class PostureProblem:
    name: str
    path: Path
    description: str
    robot: Robot
    design: tuple[DesignVar, ...]
    fixed_pose: np.ndarray  # (6,) SI, the fixed components (designed ones hold the initial value)
    contacts: tuple[ContactTarget, ...]
    objective: Objective | None
    constraints: tuple[str, ...]
    reference: object | None
    compiled: Compiled = field(repr=False, compare=False)  # the Functions and solvers of the family (compiled.py)
    forces: str = "fixed"  # "fixed" (the contacts' force_N, the paper's) | "equilibrium"
    statics: StaticsSettings | None = None
    constraint_groups: tuple = ()  # constraints.ConstraintGroup, the order of every violation vector
    tolerance: float = 1e-8  # the problem file's feasibility tolerance (problem/constraints.py)
    params: tuple = ()  # params.Param: the problem's parameters, with their values (file units)
    param_values: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False, compare=False)
    workspace: Workspace = field(default_factory=Workspace, repr=False, compare=False)  # per values (compiled.py)
    objectives: tuple = ()  # Objective of every objective (a Pareto problem: 2 or 3; else the one objective)
    gravity_mps2: tuple | None = None  # (3,) world gravity [m/s^2] in the torques, or None (model/gravity.py)
    tie_break: TieBreak | None = None  # the secondary objective within the optimal set, or None
    ik: object = field(default=None, repr=False, compare=False)  # ik_choice.IKSetup: method, locked joints, seed

    @property
    def ik_method(self) -> str:
        """"planar" (the analytic IK of model/ik.py) or "numerical" (model/ik_numeric.py)."""
        return "planar" if self.ik is None else self.ik.method

    @property
    def functions(self) -> dict:
        """The compiled Functions by name (compile.build_functions), shared by the family."""
        return self.compiled.functions

    @property
    def param_dict(self) -> dict:
        """{name: value} of the parameters (file units)."""
        return {p.name: p.value for p in self.params}

    def with_params(self, **values) -> "PostureProblem":
        """A new problem with other parameter values (file units), validated as the file is;
        the compiled Functions (and the solvers compiled from them) are shared, not rebuilt."""
        from .params import check_values

        if self.compiled.builder is None:
            raise TypeError("with_params needs a problem built by load_problem or problem_from_dict")
        new = check_values(self.name, self.params, values)
        fast = self._with_contact_values(new)
        return fast if fast is not None else self.compiled.rebuild(self.param_dict | new)

    def _with_contact_values(self, new: dict):
        """with_params without re-reading the document, where every changed parameter stands only
        in contact positions, forces or moments (the real-time path): the touched contacts are
        validated alone; None (the full path, with its file-and-line messages) otherwise."""
        from dataclasses import replace

        from ..config.problem_file import ContactTargetSpec

        fields = {"position_m": "position_m", "force_N": "force_N", "moment_Nm": "moment_Nm"}
        changed = [p for p in self.params if p.name in new and new[p.name] != p.value]
        if not all(r[0] == "contacts" and r[2] in fields for p in changed for r in p.refs):
            return None
        if self.ik_method == "numerical" and any(r[2] == "position_m" for p in changed for r in p.refs):
            return None  # the numerical IK's seed depends on the targets: the full path solves it again
        contacts = {t.name: {k: np.array(getattr(t, k), float) for k in fields} for t in self.contacts}
        for p in changed:
            for _, c, key, i in p.refs:
                contacts[c][key][i] = new[p.name]
        targets = []
        for t in self.contacts:
            vals = contacts[t.name]
            if any(not np.array_equal(vals[k], getattr(t, k)) for k in fields):
                try:
                    ContactTargetSpec.model_validate({k: tuple(float(x) for x in v) for k, v in vals.items()})
                except Exception:  # noqa: BLE001 - out of range: the full path says where and why
                    return None
                t = replace(t, position_m=vals["position_m"], force_N=vals["force_N"], moment_Nm=vals["moment_Nm"])
            targets.append(t)
        params = tuple(replace(p, value=new[p.name]) if p.name in new else p for p in self.params)
        return replace(self, contacts=tuple(targets), params=params,
                       param_values=np.array([p.value for p in params], float), workspace=Workspace())

    @property
    def weight_N(self) -> float | None:
        """Body weight [N]: under gravity the robot's, M |g| (at the whole-body COM); else the
        statics block's (at the body point), or None."""
        if self.gravity_mps2 is not None:
            from ..model.gravity import weight_N

            return weight_N(self.robot, self.gravity_mps2)
        return None if self.statics is None else self.statics.weight_N

    @property
    def statics_objective(self) -> bool:
        """The objective's value is a statics program's optimum at each posture: max_push_force,
        or a torque objective under forces: equilibrium (the wrenches that optimize it for the
        push statics.push.force_N: posture_opt/statics/balanced.py)."""
        return self.objective is not None and (self.objective.kind.statics or self.forces == "equilibrium")

    @property
    def push_objective(self) -> bool:
        """The objective is the largest push itself (max_push_force), not a torque objective."""
        return self.objective is not None and bool(self.objective.kind.statics)

    def _push_objective(self):
        """The statics evaluator (statics/design.py): the largest push (PushObjective), or under a
        torque objective the balanced one (BalancedObjective); its programs shared by with_params
        copies (the weight, push and direction are their data, bound per problem)."""
        from ..statics.design import BalancedObjective, PushObjective

        if self.workspace.statics_objective is None:
            balanced = self.objective is not None and not self.objective.kind.statics
            mu = tuple(c.friction_coefficient for c in self.contacts)
            s = self.statics
            key = ("balanced" if balanced else "push", None if s is None else (s.friction_cone, s.torsion), mu)
            if balanced:
                key += (self.objective.name, "torque_limits" in self.constraints)
            shared = self.compiled.solver(key, lambda: (BalancedObjective if balanced else PushObjective)(self))
            self.workspace.statics_objective = shared.bound(self)
        return self.workspace.statics_objective

    # ---- design <-> pose -------------------------------------------------------------------
    @property
    def n_design(self) -> int:
        return len(self.design)

    def _per_variable(self, attr: str) -> np.ndarray:
        """(n_design,) SI: one attribute of every design variable."""
        return np.array([getattr(v, attr) for v in self.design])

    lower = property(lambda self: self._per_variable("lower"), doc="(n_design,) lower bounds, SI")
    upper = property(lambda self: self._per_variable("upper"), doc="(n_design,) upper bounds, SI")
    initial_design = property(lambda self: self._per_variable("initial"), doc="(n_design,) initial design, SI")

    def pose_of(self, design) -> np.ndarray:
        """(6,) pose in SI for a design vector (n_design,); designed joint angles do not enter it."""
        pose = self.fixed_pose.copy()
        for v, x in zip(self.design, np.asarray(design, float)):
            if v.joint is None:
                pose[v.index] = x
        return pose

    def pose_expr(self, design_sym):
        """(6,) SX pose whose designed components are design_sym, the rest fixed numbers."""
        return pose_expr(self.design, self.fixed_pose, design_sym)

    @property
    def joint_design(self) -> tuple[int, ...]:
        """Positions in the design vector of the designed joint angles (design order)."""
        return tuple(k for k, v in enumerate(self.design) if v.joint is not None)

    def joint_design_of(self, design):
        """(n_joint_design,) the designed joint angles [rad] of a design vector (numbers or SX): the
        ``ik`` Function's ``q_design`` input."""
        k = list(self.joint_design)
        if isinstance(design, (ca.SX, ca.MX)):
            return ca.vertcat(*[design[i] for i in k]) if k else ca.SX(0, 1)
        return np.asarray(design, float)[..., k]

    def design_of_pose(self, pose, q=None) -> np.ndarray:
        """The design vector of a pose (6,) and, where joint angles are designed, joint angles q (n,)."""
        if self.joint_design and q is None:
            raise ValueError(f"problem '{self.name}' designs joint angles: design_of_pose needs q")
        return np.array([pose[v.index] if v.joint is None else q[v.joint] for v in self.design])

    def design_in_file_units(self, design) -> np.ndarray:
        """(n_design,) SI -> file units (m, deg)."""
        return np.array([v.to_file_units(x) for v, x in zip(self.design, np.asarray(design, float))])

    def design_from_file_units(self, values) -> np.ndarray:
        """(n_design,) file units (m, deg) -> SI (m, rad)."""
        return np.array([v.from_file_units(x) for v, x in zip(self.design, np.asarray(values, float))])

    # ---- constraints -----------------------------------------------------------------------
    def violations(self, ev: dict) -> cons.Violations:
        """The group violations of an ``evaluate`` / ``evaluate_batch`` / ``evaluate_q`` output."""
        return cons.Violations.of(self, ev)

    def feasible(self, ev: dict) -> np.ndarray:
        """(N,) bool: the one feasibility verdict (every group within the tolerance)."""
        return self.violations(ev).feasible

    def group(self, name: str) -> cons.ConstraintGroup | None:
        return next((g for g in self.constraint_groups if g.name == name), None)

    @property
    def torque_max_Nm(self) -> np.ndarray:
        return self.robot.torque_max_Nm

    @property
    def wrenches(self) -> np.ndarray:
        """(6, n_contacts) fixed contact wrenches [f; m] in the world, robot-contact order."""
        return np.column_stack([np.concatenate([c.force_N, c.moment_Nm]) for c in self.contacts])

    def contact_wrenches(self, design, q=None) -> np.ndarray | None:
        """(6, n_contacts) the contact wrenches [f; m] whose torques ``evaluate`` reports at
        ``design`` (joint angles ``q`` [rad]: evaluate_q's; None: the IK's), world frame, on the
        robot, at the contact points, robot-contact order: the fixed ones (:attr:`wrenches`) under
        ``forces: fixed``; under a statics objective the statics program's optimal wrenches at
        that posture (statics/design.py: the same solve as evaluate's torques, tau = sum_c J_c^T
        w_c); None where there are none (no posture, or the program has no answer)."""
        if not self.statics_objective:
            return self.wrenches if self.forces == "fixed" else None
        ev = self.evaluate(design) if q is None else self.evaluate_q(design, q)
        if q is None and not bool(self.violations(ev).kinematic_ok[0]):
            return None
        pose, q_rad = np.atleast_2d(ev["pose"]), np.atleast_2d(ev["q"] if q is None else np.asarray(q, float))
        W = self._push_objective().many(pose, q_rad)[0]["W_world"]
        return None if W is None else np.asarray(W, float)

    def f(self, name: str) -> ca.Function:
        """The compiled Function ``name`` with this problem's parameter values bound (no ``p``
        input); :meth:`fp` gives the Function with its ``p`` input."""
        fn = self.functions[name]
        if "p" not in fn.name_in():
            return fn
        bound = self.workspace.bound
        if name not in bound:
            args = fn.sx_in()[:-1]
            out = fn.call(args + [ca.DM(self.param_values)])
            bound[name] = ca.Function(name, args, out, fn.name_in()[:-1], fn.name_out())
        return bound[name]

    def fp(self, name: str) -> ca.Function:
        """The compiled Function ``name`` itself (its last input ``p``: the parameter vector, where it has one)."""
        return self.functions[name]

    # ---- numeric evaluation ----------------------------------------------------------------
    def evaluate(self, design) -> dict:
        """One design (n_design,): every output of the ``evaluate`` Function as numpy."""
        out = self.functions["evaluate"].call({"design": np.asarray(design, float), "p": self.param_values})
        out = {k: np.array(v).ravel() for k, v in out.items()}
        if self.statics_objective:
            b = {k: v[None, :] for k, v in out.items()}
            b = self._statics_fill(b, self.violations(b).kinematic_ok)
            out = {k: v[0] for k, v in b.items()}
        return out

    def evaluate_q(self, design, q) -> dict:
        """Torques, metrics, objective and closure residual at (design, q), without the IK."""
        out = self.functions["evaluate_q"].call({"design": np.asarray(design, float), "q": np.asarray(q, float),
                                                 "p": self.param_values})
        out = {k: np.array(v).ravel() for k, v in out.items()}
        if self.statics_objective:  # the largest push at (pose, q), whatever the closure residual
            b = {k: v[None, :] for k, v in out.items()}
            b = self._statics_fill(b, np.ones(1, bool), np.asarray(q, float)[None, :])
            out = {k: v[0] for k, v in b.items()}
        return out

    def evaluate_batch(self, designs) -> dict:
        """A batch (N, n_design): outputs stacked as (N, ...) arrays, bit for bit what one mapped
        call of ``evaluate`` gives. By default through posture_opt/numerics/fastcall.py: the Function
        compiled to C (cached on disk) and called through zero-copy buffers; POSTURE_OPT_JIT=0 (or
        no C compiler) keeps CasADi's interpreter, through the same buffers."""
        caller = self.workspace.batch
        if caller is None:  # looked up once per problem: a batch loop (the grid's polish) calls this often
            from ..numerics.fastcall import compiled_batch

            caller = self.workspace.batch = compiled_batch(self.functions["evaluate"])
        out = caller(design=np.atleast_2d(np.asarray(designs, float)), p=self.param_values)
        return self._fill_statics(out) if self.statics_objective else out

    def evaluate_batch_mapped(self, designs) -> dict:
        """evaluate_batch as it was before the compiled path (one ``evaluate.map(N)`` call, DM
        outputs converted by numpy): the baseline the benchmarks measure, and a cross-check."""
        D = np.atleast_2d(np.asarray(designs, float))
        n, mapped = D.shape[0], self.workspace.mapped
        if n not in mapped:  # the thread map from 256 designs, as it was
            fn = self.functions["evaluate"]
            mapped[n] = fn.map(n, "thread", 2) if n >= 256 else fn.map(n)
        out = {k: np.array(v).T for k, v in mapped[n].call({"design": D.T, "p": self.param_values}).items()}
        return self._fill_statics(out)

    def _fill_statics(self, out: dict) -> dict:
        if self.statics_objective:  # one re-solve of the parametrized statics program per design
            out = self._statics_fill(out, self.violations(out).kinematic_ok)
        return out

    def _statics_fill(self, out: dict, ok, q=None) -> dict:
        """The statics program's values in an evaluate output (design.py's fill), then every other
        objective at its answer's torques (objectives_of_tau)."""
        out = self._push_objective().fill(out, ok, q)
        from ..statics import tradeoff as push_tradeoff

        if "objectives" in out and push_tradeoff.applies(self):  # the others at the largest push (statics/tradeoff.py)
            obj = np.atleast_2d(out["objective"])[:, 0]
            q_at = np.atleast_2d(out["q"] if q is None else q)
            vals = np.full((obj.size, len(self.objectives)), np.nan)
            fin = np.isfinite(obj)
            if fin.any():
                vals[fin] = push_tradeoff.tradeoff(self).values(np.atleast_2d(out["pose"])[fin], q_at[fin], obj[fin])
            out["objectives"] = vals
        elif "objectives" in out and len(self.objectives) > 1:
            tau = np.atleast_2d(out["tau_Nm"])
            vals = np.full((tau.shape[0], len(self.objectives)), np.nan)
            fin = np.all(np.isfinite(tau), axis=1)
            if fin.any():
                vals[fin] = np.array(self.functions["objectives_of_tau"].map(int(fin.sum()))(tau[fin].T)).T
            for k, o in enumerate(self.objectives):
                if o.kind.statics or o.name == self.objective.name:
                    vals[:, k] = np.atleast_2d(out["objective"])[:, 0]
            out["objectives"] = vals
        elif "objectives" in out:
            out["objectives"] = np.array(np.atleast_2d(out["objective"]), float)
        return out


__all__ = ["PostureProblem", "DesignVar", "ContactTarget", "StaticsSettings", "Objective", "TieBreak"]
