"""Building a PostureProblem from a problem file (or a dict): validation, robot, design variables,
contact targets, objective, statics settings, constraint groups, and the compiled Functions.

``load_problem(path)`` and ``problem_from_dict(data, base_dir)`` give the same validation and
messages (a dict has no line numbers: its messages name ``<problem dict>`` under base_dir).
``build_problem`` is also how ``PostureProblem.with_params`` makes its new problem: the same
document with other parameter values, the compiled Functions shared (problem/params.py).
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

import numpy as np

from . import constraints as cons
from ..config import shipped
from ..config.problem_file import POSE_KEYS, ProblemFile
from ..config.validation import validate
from ..config.yamlio import MAX_DEPTH, Document, load_yaml
from ..errors import InputError
from .ik_choice import choose_ik
from ..model import spatial
from ..model.objectives import OBJECTIVES
from ..model.loading import load_robot
from .params import extract
from .compile import build_functions, pose_expr
from .compiled import Compiled
from .types import ContactTarget, DesignVar, Objective, PostureProblem, StaticsSettings, TieBreak


def load_problem(path_or_name) -> PostureProblem:
    """Load, validate and build a problem file, given by path or by shipped name ("paper-case1");
    every failure is an InputError."""
    if not isinstance(path_or_name, (str, os.PathLike)):
        raise InputError("problem", "", "a problem file's path or a shipped problem's name",
                         f"{type(path_or_name).__name__} {path_or_name!r}"[:80])
    return build_problem(load_yaml(shipped.resolve("problem", path_or_name)))


def problem_from_dict(data: dict, base_dir=None) -> PostureProblem:
    """A problem from a dict shaped like a problem file; ``robot`` is relative to base_dir
    (default: the working folder). Validated as a file is, with the same messages."""
    if not isinstance(data, dict):
        raise InputError("<problem dict>", "", "a mapping shaped like a problem file", type(data).__name__)
    base = Path.cwd() if base_dir is None else Path(base_dir)
    where = base / "<problem dict>"
    if _depth(data) > MAX_DEPTH:
        raise InputError(str(where), "", f"at most {MAX_DEPTH} levels of nesting (as in a problem file)",
                         "deeper nesting")
    return build_problem(Document(where, copy.deepcopy(data)))


def _depth(obj, limit: int = MAX_DEPTH + 1) -> int:
    """The nesting depth of dicts and lists in obj, counted up to limit (no recursion)."""
    deepest, stack = 0, [(obj, 1)]
    while stack:
        x, d = stack.pop()
        if isinstance(x, (dict, list, tuple)):
            deepest = max(deepest, d)
            if d >= limit:
                return d
            stack.extend((v, d + 1) for v in (x.values() if isinstance(x, dict) else x))
    return deepest


def build_problem(raw: Document, values: dict | None = None, shared: Compiled | None = None) -> PostureProblem:
    """The problem of a parsed document (``$name`` parameters unresolved), with parameter values
    ``values`` (default: the file's); ``shared``: the Compiled of an earlier build of the same
    document (with_params), its Functions and solvers re-used instead of compiling again."""
    doc, params = extract(raw, values)
    first = shared  # with_params: the first build's compiled Functions (a new IK seed compiles its own)
    spec = validate(ProblemFile, doc)
    path = doc.path
    robot_path = shipped.robot_file(path, spec.robot).resolve()
    if not robot_path.exists():
        raise doc.error(("robot",), "a path to an existing robot file (relative to the problem file)",
                        f"'{spec.robot}' -> {robot_path}, which does not exist")
    same_robot = shared is not None and shared.robot_path == robot_path  # with_params: the same robot
    robot = shared.robot if same_robot else load_robot(robot_path, planar_ik=False)

    design = []
    fixed = np.zeros(6)
    for i, key in enumerate(POSE_KEYS):
        scale = np.radians(1.0) if key.startswith("R") else 1.0
        if key in spec.body_pose.design:
            dv = spec.body_pose.design[key]
            design.append(DesignVar(key, i, dv.lower * scale, dv.upper * scale, dv.initial * scale, dv.unit))
            fixed[i] = dv.initial * scale
        else:
            fixed[i] = spec.body_pose.fixed[key] * scale
    design += _joint_design(doc, spec, robot)

    contact_names = [c.name for c in robot.contacts]
    for name in spec.contacts:
        if name not in contact_names:
            raise doc.error(("contacts", name), f"a contact of robot '{robot.name}': {contact_names}", f"'{name}'")
    targets = []
    for c in robot.contacts:
        if c.name not in spec.contacts:
            raise doc.error(("contacts",), f"a target for every contact of the robot {contact_names}",
                            f"none for '{c.name}'")
        t = spec.contacts[c.name]
        if t.force_N is None and spec.forces == "fixed":
            raise doc.error(("contacts", c.name, "force_N"), "a force [N] (forces are fixed)", "nothing")
        rpy = np.radians(np.array(t.euler_xyz_deg, float))
        if c.closure == "point" and any(t.moment_Nm):
            raise doc.error(("contacts", c.name, "moment_Nm"), f"no moment at point contact '{c.name}' (a point "
                            "contact transmits a force only)", str(list(t.moment_Nm)))
        targets.append(ContactTarget(c.name, c.limb, np.array(t.position_m, float), rpy,
                                     np.array(spatial.euler_xyz(*rpy)).astype(float),
                                     np.array(t.force_N if t.force_N is not None else (0.0, 0.0, 0.0), float),
                                     np.array(t.moment_Nm, float), t.friction_coefficient))

    objective = _objective(doc, spec.objective, ("objective",)) if spec.objective is not None else None
    objectives = tuple(_objective(doc, o, ("objectives", i)) for i, o in enumerate(spec.objectives or ()))
    if objectives:
        names = [o.name for o in objectives]
        if len(set(names)) != len(names):
            raise doc.error(("objectives",), "distinct objective kinds", ", ".join(names))
        if objective is None:
            objective = objectives[0]
        elif objective.name != objectives[0].name:
            raise doc.error(("objective", "kind"), f"the first of objectives ('{objectives[0].name}'), or no "
                            "objective key (the first of objectives is the primary)", f"'{objective.name}'")
        push = [o for o in objectives[1:] if o.kind.statics]
        if push:
            raise doc.error(("objectives",), f"{push[0].name} first (a statics objective is the primary: the others "
                            "are evaluated at its answer's wrenches)", ", ".join(names))
    gravity = _gravity(doc, spec, robot)
    statics = _statics_settings(doc, spec, objective, gravity is not None)

    if shared is None or shared.ik is None:
        setup = choose_ik(doc, spec, robot, design, fixed, targets, lambda d: pose_expr(design, fixed, d))
    else:  # with_params: the same IK
        setup = shared.ik
        if setup.method == "numerical":  # its seed (a constant of the compiled IK) at these values
            setup = choose_ik(doc, spec, robot, design, fixed, targets, lambda d: pose_expr(design, fixed, d))
            shared = _shared_for_seed(shared, setup)
    groups = cons.declare((robot, tuple(design), tuple(targets), tuple(spec.constraints), spec.forces),
                          ik_method=setup.method)
    if shared is None:
        slots = {ref: k for k, p in enumerate(params) for ref in p.refs}
        functions = build_functions(robot, setup, tuple(design), fixed, tuple(targets), objective, groups, slots,
                                    len(params), objectives or (objective,) if objective else (), gravity)
        shared = Compiled(functions, robot, robot_path, setup, raw, build_problem)
        if first is not None:  # with_params at a new seed: kept for the family's later copies
            first.seed_family[setup.seed_q.tobytes()] = shared
            shared.seed_family = first.seed_family
    values_p = np.array([p.value for p in params], float)
    prob = PostureProblem(spec.name, Path(path), spec.description, robot, tuple(design), fixed, tuple(targets),
                          objective, tuple(spec.constraints), spec.reference, shared, spec.forces,
                          statics, groups, float(spec.tolerance), params, values_p,
                          objectives=objectives or ((objective,) if objective is not None else ()),
                          gravity_mps2=gravity, tie_break=_tie_break(doc, spec, objectives), ik=setup)
    if prob.statics_objective:
        prob._push_objective()  # builds the statics program now: its InputErrors belong to loading
    return prob


def _shared_for_seed(shared: Compiled, setup) -> Compiled | None:
    """with_params of a numerical-IK problem: the compiled Functions of the first build where the
    seed (the joint angles at the initial pose, which start every LM) is the same at the new
    values, else those of an earlier build with this seed, else None (compile them): a problem
    file written with the new values gives the same IK, so the same verdicts."""
    if np.array_equal(shared.ik.seed_q, setup.seed_q):
        return shared
    return shared.seed_family.get(setup.seed_q.tobytes())


def _joint_design(doc, spec, robot) -> list[DesignVar]:
    """The designed joint angles (joints.design, file order, after the pose components): each a
    joint of the robot, its box within the joint's position limits."""
    names = {j.name: j for j in robot.joints}
    out = []
    for name, dv in spec.joints.design.items():
        where = ("joints", "design", name)
        if name not in names:
            raise doc.error(where, f"a joint of robot '{robot.name}' ({', '.join(names)})", f"'{name}'")
        if name in POSE_KEYS:
            raise doc.error(where, "a joint name other than a pose component's", f"'{name}'")
        lim = names[name].limits_rad
        if lim is not None and not (lim[0] <= np.radians(dv.lower) and np.radians(dv.upper) <= lim[1]):
            raise doc.error(where, f"bounds within the joint's position limits [{np.degrees(lim[0]):.6g}, "
                            f"{np.degrees(lim[1]):.6g}] deg", f"[{dv.lower:g}, {dv.upper:g}] deg")
        out.append(DesignVar(name, None, float(np.radians(dv.lower)), float(np.radians(dv.upper)),
                             float(np.radians(dv.initial)), dv.unit,
                             joint=names[name].index))
    return out


def _tie_break(doc, spec, objectives):
    """The tie_break block (posture_opt/solving/tiebreak.py): a single objective's secondary, or None."""
    if spec.tie_break is None:
        return None
    if objectives:
        raise doc.error(("tie_break",), "a tie-break of a single objective (no objectives: list; a Pareto problem "
                        "has its front, not one optimum)", f"objectives: {', '.join(o.name for o in objectives)}")
    if spec.objective is None:
        raise doc.error(("tie_break",), "an objective: to break ties of", "no objective")
    return TieBreak(spec.tie_break.kind, float(spec.tie_break.tolerance))


def _objective(doc, o, where: tuple) -> Objective:
    kind = OBJECTIVES.get(o.kind)
    if kind is None:
        raise doc.error(where + ("kind",), f"one of {sorted(OBJECTIVES)}", f"'{o.kind}'")
    if o.sense is not None and o.sense != kind.sense:
        raise doc.error(where + ("sense",), f"'{kind.sense}' for {kind.name}", f"'{o.sense}'")
    return Objective(kind)


def _gravity(doc, spec, robot) -> tuple | None:
    """The problem's gravity vector [m/s^2] (``gravity: true`` = [0, 0, -9.81]), or None."""
    from ..model.gravity import DEFAULT_GRAVITY_MPS2

    g = spec.gravity
    if g is None or g is False:
        return None
    g = DEFAULT_GRAVITY_MPS2 if g is True else tuple(float(x) for x in g)
    if not np.any(g):
        raise doc.error(("gravity",), "true, false, or a non-zero vector [gx, gy, gz] in m/s^2", str(list(g)))
    if not robot.mass_kg > 0:
        raise doc.error(("gravity",), "a robot with masses (mass_kg in its robot file, or URDF inertials) under "
                        "gravity", f"robot '{robot.name}' without any mass")
    if spec.forces == "equilibrium" and not (g[0] == 0 and g[1] == 0 and g[2] < 0):
        raise doc.error(("gravity",), "gravity along -z under forces: equilibrium (the statics rows put the "
                        "weight along -z: [0, 0, -g])", str(list(g)))
    return g


def _statics_settings(doc, spec, objective, gravity: bool = False) -> StaticsSettings | None:
    """The statics block, checked against ``forces``, gravity and the objective (InputError with lines)."""
    st = spec.statics
    if gravity and st is not None and st.weight_N is not None:
        raise doc.error(("statics", "weight_N"), "no weight_N under gravity (the weight is the robot's mass times "
                        "|g|, at its whole-body centre of mass)", f"weight_N {st.weight_N:g} N beside gravity")
    if spec.forces == "equilibrium" and not gravity and (st is None or st.weight_N is None):
        line = doc.line(("statics", "weight_N")) if st is not None else doc.line(("forces",))
        raise InputError(str(doc.path), "statics.weight_N", "the body weight [N] at the COG (required by "
                         "forces: equilibrium without gravity)", "nothing", line)
    if objective is not None and objective.kind.statics and spec.forces != "equilibrium":
        raise doc.error(("objective", "kind"), f"forces: equilibrium for {objective.name} (the push needs "
                        "contact forces solved from statics)", f"forces: {spec.forces}")
    if objective is not None and not objective.kind.statics and spec.forces == "equilibrium":
        # the wrenches are chosen per posture by the convex program that optimizes the objective
        # itself (statics/balanced.py), for a push of given size
        if not objective.kind.convex_in_wrenches:
            convex = sorted(k.name for k in OBJECTIVES.values() if k.convex_in_wrenches)
            raise doc.error(("objective", "kind"), f"max_push_force, or a torque objective convex in the contact "
                            f"wrenches ({', '.join(convex)}), under forces: equilibrium",
                            f"'{objective.name}': not convex in the contact wrenches under forces: equilibrium; "
                            "no convex program chooses its wrenches (use forces: fixed for it)")
        if st is None or st.push.force_N is None:
            raise InputError(str(doc.path), "statics.push.force_N", "the push [N] the wrenches balance (required "
                             f"by objective.kind '{objective.name}' under forces: equilibrium; only max_push_force "
                             "under forces: equilibrium finds its own push)", "nothing",
                             doc.line(("statics", "push", "force_N")))
    if st is None and spec.forces == "equilibrium":  # under gravity the block may be left out: its defaults
        from ..config.problem_file import StaticsFileSpec

        st = StaticsFileSpec()
    if st is None:
        return None
    d = np.array(st.push.direction, float)
    return StaticsSettings(st.weight_N, tuple(float(x) for x in d / np.linalg.norm(d)), st.push.force_N,
                           st.friction_cone, bool(st.torsion))


