"""The problem file: robot, contacts and forces, body-pose design variables, objective,
constraints, and the paper's published numbers. Nothing about solvers lives here.

``forces: fixed | equilibrium`` and the ``statics:`` block (weight, push, cones) select the
contact-force model (posture_opt/statics/).

Units in the file: lengths in m, angles in deg (``unit`` says which, and must match the pose
component); inside the package everything is SI with angles in rad. Every number is strict
(no booleans, no quoted strings), finite and within its quantity's range (quantities.py).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Literal

from pydantic import Field, ValidationInfo, field_validator, model_validator

from . import shipped
from .quantities import (Angle_deg, Direction, Flag, Force_N, Friction, Gravity_mps2, Length_m, Moment_Nm, Number,
                         PushForce_N, Torque_Nm, Weight_N, check_pose_value, vec3)
from .rotation import EulerXYZ
from .validation import Strict
from .yamlio import regular_file_problem

POSE_KEYS = ("Px", "Py", "Pz", "Rx", "Ry", "Rz")
POSE_UNITS = {"Px": "m", "Py": "m", "Pz": "m", "Rx": "deg", "Ry": "deg", "Rz": "deg"}


class DesignVarSpec(Strict):
    unit: Literal["m", "deg"]  # first: the bounds' range depends on it
    lower: Number
    upper: Number
    initial: Number

    @field_validator("lower", "upper", "initial")
    @classmethod
    def _in_range(cls, v, info: ValidationInfo):
        check_pose_value(v, info.data.get("unit", "deg"))  # an unknown unit: at least the wider range
        return v

    @model_validator(mode="after")
    def _ordered(self):
        if not self.lower < self.upper:
            raise ValueError(f"lower < upper (found lower {self.lower}, upper {self.upper}: bounds upside down?)")
        if not self.lower <= self.initial <= self.upper:
            raise ValueError(f"initial within [{self.lower}, {self.upper}] (found {self.initial})")
        return self


class BodyPoseSpec(Strict):
    design: dict[str, DesignVarSpec] = Field(min_length=1)
    fixed: dict[str, Number] = Field(default_factory=dict)

    @field_validator("fixed")
    @classmethod
    def _fixed_in_range(cls, v):
        for key, x in v.items():
            if key in POSE_UNITS:
                check_pose_value(x, POSE_UNITS[key], f"{key}")
        return v

    @model_validator(mode="after")
    def _cover(self):
        for key in list(self.design) + list(self.fixed):
            if key not in POSE_KEYS:
                raise ValueError(f"pose components among {list(POSE_KEYS)} (found '{key}')")
        both = set(self.design) & set(self.fixed)
        if both:
            raise ValueError(f"each pose component either designed or fixed (found {sorted(both)} in both)")
        missing = [k for k in POSE_KEYS if k not in self.design and k not in self.fixed]
        if missing:
            raise ValueError(f"every pose component designed or fixed (missing {missing})")
        for k, v in self.design.items():
            if v.unit != POSE_UNITS[k]:
                raise ValueError(f"unit '{POSE_UNITS[k]}' for {k} (found '{v.unit}')")
        return self


class JointDesignSpec(DesignVarSpec):
    """A joint angle as a design variable [deg]: bounds and start as a pose component's (the
    loader checks them against the joint's position limits)."""

    unit: Literal["deg"]


class JointsSpec(Strict):
    """Joint angles the problem fixes or designs: ``locked`` (joint name -> angle [deg]) holds a
    joint at a value in every posture (the IK does not move it); ``design`` (joint name -> lower,
    upper, initial, unit: deg) makes a joint angle a design variable, after the body-pose ones
    (the IK takes it as given, as a locked one). Joints outside every contact chain are locked at
    0 unless named here (problem/build.py / problem/ik_choice.py)."""

    locked: dict[str, Angle_deg] = Field(default_factory=dict)
    design: dict[str, JointDesignSpec] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _locked_or_designed(self):
        both = set(self.locked) & set(self.design)
        if both:
            raise ValueError(f"each joint either locked or designed (found {sorted(both)} in both)")
        return self



class ContactTargetSpec(EulerXYZ):
    """A contact frame's fixed world pose (``position_m``; ``euler_xyz_deg``, X-Y-Z Euler angles,
    rotation.py) and the wrench the environment applies to the robot there (force at the contact
    point, world frame)."""

    position_m: vec3(Length_m)
    force_N: vec3(Force_N) | None = None
    moment_Nm: vec3(Moment_Nm) = (0.0, 0.0, 0.0)
    friction_coefficient: Friction | None = None


class PushSpec(Strict):
    """The push the robot exerts on the object: the direction it pushes (world, any length but
    zero; normalized inside) and, for distribution programs and reports, its size [N]."""

    direction: vec3(Direction) = (1.0, 0.0, 0.0)
    force_N: PushForce_N | None = None

    @field_validator("direction")
    @classmethod
    def _nonzero(cls, v):
        if math.hypot(*v) < 1e-12:
            raise ValueError(f"a push direction of non-zero length (found {list(v)})")
        return v


class StaticsFileSpec(Strict):
    """Whole-body statics settings (posture_opt/statics/): the weight at the COG [N], the push,
    the friction-cone model and whether the soles' torsion is bounded. Required content when
    ``forces: equilibrium`` (weight_N); optional, for reporting, when forces are fixed."""

    weight_N: Weight_N | None = None
    push: PushSpec = Field(default_factory=PushSpec)
    friction_cone: Literal["pyramid", "soc"] = "pyramid"
    torsion: Flag = True


class ObjectiveSpec(Strict):
    kind: str
    sense: Literal["minimize", "maximize"] | None = None


class TieBreakSpec(Strict):
    """A secondary objective among the designs within ``tolerance`` (the objective's unit) of the
    optimum (posture_opt/solving/tiebreak.py)."""

    kind: Literal["upright", "least_motion"]
    tolerance: Number = Field(gt=0, le=1e6)


class ReferenceSpec(Strict):
    """Published numbers, for comparison only; never used by a solver."""

    source: str
    note: str = ""
    design: dict[str, Angle_deg] = Field(default_factory=dict)  # m or deg: the wider range
    joint_angles_deg: dict[int, Angle_deg] = Field(default_factory=dict)
    joint_torques_Nm: dict[int, Torque_Nm] = Field(default_factory=dict)
    metrics: dict[Literal["sum_torque_Nm", "sum_torque_ratio_pct", "min_remaining_torque_Nm", "sum_deviation"],
                  Number] = Field(
        default_factory=dict)


class ProblemFile(Strict):
    name: str
    description: str = ""
    robot: str
    body_pose: BodyPoseSpec
    joints: JointsSpec = Field(default_factory=JointsSpec)
    # which IK closes the contacts: auto (the analytic planar IK where the robot and problem fit
    # it, else the numerical one), planar (refused where it does not fit), numerical (always)
    ik: Literal["auto", "planar", "numerical"] = "auto"
    # auto: lock the joints that make every contact chain square by posture_opt/problem/redundancy.py's
    # rule (after joints.locked and joints.design); absent: the file's joints must do it
    redundancy: Literal["auto"] | None = None

    @field_validator("robot")
    @classmethod
    def _robot_file(cls, v, info: ValidationInfo):
        # a path relative to the problem file (validate() passes the file's path as context)
        here = (info.context or {}).get("path")
        if here is not None:
            target = Path(os.path.abspath(shipped.robot_file(here, v)))  # no resolve(): a symlink loop would raise
            problem = regular_file_problem(target)
            if problem == "no such file":
                raise ValueError("a path to an existing robot file (relative to the problem file) or a shipped "
                                 f"robot's name ({', '.join(shipped.names('robot'))}) (found '{v}' -> {target}, "
                                 "which does not exist)")
            if problem:
                raise ValueError(f"a path to a robot file (relative to the problem file) (found '{v}' -> {target}, "
                                 f"{problem})")
        return v
    contacts: dict[str, ContactTargetSpec] = Field(min_length=1)
    # fixed: the contacts' force_N (the paper's); equilibrium: contact wrenches solved from
    # whole-body statics (the statics block), per design, by the objective that needs them
    forces: Literal["fixed", "equilibrium"] = "fixed"
    # the links' weights in the torques (and, under equilibrium, the whole-body COM and weight):
    # true = [0, 0, -9.81] m/s^2, or a world vector; absent or false: none (the paper's massless limbs)
    gravity: Flag | vec3(Gravity_mps2) | None = None
    statics: StaticsFileSpec | None = None
    objective: ObjectiveSpec | None = None
    # a Pareto problem's objectives (2 or 3; the first is the primary unless objective says it)
    objectives: list[ObjectiveSpec] | None = Field(None, min_length=2, max_length=3)
    constraints: list[Literal["torque_limits", "ik_exists"]] = Field(
        default_factory=lambda: ["torque_limits", "ik_exists"])

    @field_validator("constraints")
    @classmethod
    def _ik_required(cls, v):
        if "ik_exists" not in v:
            raise ValueError("ik_exists among the constraints (torques are defined only where the IK closes "
                             "every contact)")
        if len(set(v)) != len(v):
            raise ValueError("each constraint once")
        return v
    # feasibility tolerance: every constraint group's violation (normalized, in its own unit:
    # m and rad for closure, rad for joint limits, torque ratios, reach margin, the statics
    # violation) at or below it is met (posture_opt/problem/constraints.py)
    tolerance: Number = Field(1e-8, gt=0, le=1e-3)
    tie_break: TieBreakSpec | None = None
    reference: ReferenceSpec | None = None
