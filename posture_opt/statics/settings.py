"""Where a statics analysis takes its settings from: the caller (command line), the problem
file's ``statics:`` block, then the fallbacks, in that order:

    weight mg [N]   given | under gravity the robot's M |g| (at its whole-body COM) |
                    statics.weight_N | the vertical load the fixed contact forces carry
                    (360 N in the paper's files: both soles' f_z), when they carry one and
                    cancel horizontally | InputError
    push P [N]      given | statics.push.force_N | forces: fixed -> the push of the fixed palm
                    forces along d, P = -d . sum_palms f_c (160 N in the paper's files) |
                    forces: equilibrium -> None (nothing declares one: the caller chooses;
                    the ``statics`` command takes the posture's largest push)
    direction d     given | statics.push.direction | +x (unit, world)
    cone            given | statics.friction_cone | "pyramid"
    torsion         given | statics.torsion | True (the soles' |m_z| bounded)

Each resolved value carries its source ("command line", "problem file", or the fallback's
name) so that a report can say where a number came from. "problem file" is the block's value,
including the schema's defaults for keys a block leaves out (friction_cone pyramid, direction
+x, torsion true): a problem without a block gets the same values as "default".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

GIVEN, FILE = "command line", "problem file"
FIXED_LOAD = "carried by the fixed contact forces"  # statics_summary's key value: keep the wording
FIXED_PUSH = "the fixed palm forces"
DEFAULT = "default"
GRAVITY = "the robot's mass under gravity"


@dataclass(frozen=True)
class ResolvedStatics:
    """Settings of one statics analysis, SI, with their sources (see the module)."""

    weight_N: float
    push_N: float | None  # None: no push declared (an equilibrium problem without push.force_N)
    push_direction: tuple[float, float, float]  # unit, world
    cone: str
    torsion: bool
    sources: dict  # {"weight", "push", "direction", "cone", "torsion"} -> source

    @property
    def weight_source(self) -> str:
        return self.sources["weight"]

    @property
    def push_source(self) -> str:
        return self.sources["push"]


def _pick(given, from_file, fallback, fallback_source=DEFAULT):
    if given is not None:
        return given, GIVEN
    if from_file is not None:
        return from_file, FILE
    return fallback, fallback_source


def fixed_vertical_load(problem) -> float | None:
    """sum_c f_c,z [N] of the fixed forces when they carry a load (> 0) and cancel in x and y."""
    total = problem.wrenches[:3].sum(axis=1)
    if total[2] > 0 and np.all(np.abs(total[:2]) <= 1e-9 * total[2]):
        return float(total[2])
    return None


def fixed_palm_push(problem, direction) -> float:
    """P = -d . sum_palms f_c [N] of the problem's fixed forces (the object's reaction on the palms)."""
    d = np.asarray(direction, float)
    kinds = [c.kind for c in problem.robot.contacts]
    f = sum((problem.wrenches[:3, k] for k, kind in enumerate(kinds) if kind == "palm"), np.zeros(3))
    return float(-d @ f)


def resolve_statics(problem, weight_N=None, push_N=None, push_direction=None, cone=None,
                    torsion=None) -> ResolvedStatics:
    """The settings of a statics analysis of ``problem``; arguments left None are not given.
    The direction is normalized; a zero-length or non-finite one, a non-positive weight and a
    missing weight are InputErrors."""
    block = problem.statics
    if getattr(problem, "gravity_mps2", None) is not None:  # the robot's weight, at its whole-body COM
        weight, ws = _pick(weight_N, problem.weight_N, None, GRAVITY)
        ws = GRAVITY if ws == FILE else ws
    else:
        weight, ws = _pick(weight_N, None if block is None else block.weight_N, None)
    if weight is None:
        weight, ws = fixed_vertical_load(problem), FIXED_LOAD
    if weight is None:
        raise InputError(str(problem.path), "statics.weight_N", "a body weight [N]: the problem's statics.weight_N, "
                         "or --weight (the fixed forces carry no vertical load)",
                         f"net fixed force {problem.wrenches[:3].sum(axis=1).tolist()} N")
    if not math.isfinite(float(weight)) or float(weight) <= 0:
        raise InputError(GIVEN if ws == GIVEN else str(problem.path), "weight", "a positive weight in N", repr(weight))
    d, ds = _pick(push_direction, None if block is None else block.push_direction, (1.0, 0.0, 0.0))
    d = np.asarray(d, float).ravel()
    if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) < 1e-12:
        raise InputError(GIVEN, "push direction", "a finite 3-vector of non-zero length", str(d.tolist()))
    d = d / np.linalg.norm(d)
    push, ps = _pick(push_N, None if block is None else block.push_force_N, None)
    if push is None and problem.forces == "fixed":
        push, ps = fixed_palm_push(problem, d), FIXED_PUSH
    if push is None:
        ps = "none declared"
    c, cs = _pick(cone, None if block is None else block.friction_cone, "pyramid")
    t, ts = _pick(torsion, None if block is None else block.torsion, True)
    return ResolvedStatics(float(weight), None if push is None else float(push), tuple(float(x) for x in d), str(c),
                           bool(t), {"weight": ws, "push": ps, "direction": ds, "cone": cs, "torsion": ts})
