"""Field types for the files' numbers: strict (a boolean or a quoted string is not a number),
finite (the models' ``allow_inf_nan=False``), and within a physically sensible range, so that
no number a file accepts can overflow the model (a force of 1e300 N would make torques inf).

    quantity                      range                     type here
    length, position, offset      |x| <= 100 m              Length_m
    link length, foot size        0 < x <= 100 m            (Length_m + a positivity check), PositiveLength_m
    angle (pose, rpy, limits)     |x| <= 360 deg            Angle_deg
    force component               |x| <= 1e6 N              Force_N
    moment component              |x| <= 1e6 Nm             Moment_Nm
    torque limit                  0 < x <= 1e6 Nm           TorqueLimit_Nm
    reported joint torque         |x| <= 1e6 Nm             Torque_Nm
    weight                        0 < x <= 1e6 N            Weight_N
    push size                     0 <= x <= 1e6 N           PushForce_N
    friction coefficient          0 <= x <= 10              Friction
    direction component           |x| <= 1e6 (no unit)      Direction
    link mass                     0 <= x <= 1e4 kg          Mass_kg
    gravity component             |x| <= 100 m/s^2          Gravity_mps2

Vectors (``Vec3``, ``Vec2``) must have exactly their length: a short one says "3 numbers,
found 2", not that an item is missing. The README's bad-input paragraph lists the same ranges.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, BeforeValidator, Strict

from ..errors import short_repr

Number = Annotated[float, Strict()]  # a finite number: an int or a float, never a bool or a string
Integer = Annotated[int, Strict()]
Flag = Annotated[bool, Strict()]

LENGTH_MAX_M = 100.0
ANGLE_MAX_DEG = 360.0
FORCE_MAX_N = 1e6
MOMENT_MAX_NM = 1e6
FRICTION_MAX = 10.0
DIRECTION_MAX = 1e6


def fmt(x: float) -> str:
    """1e6 as "1e6", 100 as "100", 1e+300 as "1e300"."""
    text = f"{x:g}"
    return text.replace("e+0", "e").replace("e-0", "e-").replace("e+", "e")


def _interval(lo: float, hi: float, lo_open: bool) -> str:
    return f"{'(' if lo_open else '['}{fmt(lo)}, {fmt(hi)}]"


def in_range(what: str, lo: float, hi: float, unit: str = "", lo_open: bool = False) -> AfterValidator:
    """A validator: lo <= x <= hi (lo < x when lo_open); the message names the quantity, range and unit."""
    where = _interval(lo, hi, lo_open) + (f" {unit}" if unit else "")

    def check(x: float) -> float:
        if not ((lo < x) if lo_open else (lo <= x)) or not x <= hi:
            raise ValueError(f"{what} in {where} (found {fmt(x)})")
        return x

    return AfterValidator(check)


def quantity(what: str, lo: float, hi: float, unit: str = "", lo_open: bool = False):
    """A strict number field type with its range."""
    return Annotated[float, Strict(), in_range(what, lo, hi, unit, lo_open)]


Length_m = quantity("a length", -LENGTH_MAX_M, LENGTH_MAX_M, "m")
PositiveLength_m = quantity("a length", 0.0, LENGTH_MAX_M, "m", lo_open=True)
Angle_deg = quantity("an angle", -ANGLE_MAX_DEG, ANGLE_MAX_DEG, "deg")
Force_N = quantity("a force component", -FORCE_MAX_N, FORCE_MAX_N, "N")
Moment_Nm = quantity("a moment component", -MOMENT_MAX_NM, MOMENT_MAX_NM, "Nm")
Torque_Nm = quantity("a torque", -MOMENT_MAX_NM, MOMENT_MAX_NM, "Nm")
TorqueLimit_Nm = quantity("a torque limit", 0.0, MOMENT_MAX_NM, "Nm", lo_open=True)
Weight_N = quantity("a weight", 0.0, FORCE_MAX_N, "N", lo_open=True)
PushForce_N = quantity("a push", 0.0, FORCE_MAX_N, "N")
Friction = quantity("a friction coefficient", 0.0, FRICTION_MAX)
Direction = quantity("a direction component", -DIRECTION_MAX, DIRECTION_MAX)
MASS_MAX_KG = 1e4  # with |g| <= 100 m/s^2 and 100 m levers: no torque beyond 1e8 Nm
GRAVITY_MAX_MPS2 = 100.0
Mass_kg = quantity("a mass", 0.0, MASS_MAX_KG, "kg")
Gravity_mps2 = quantity("a gravity component", -GRAVITY_MAX_MPS2, GRAVITY_MAX_MPS2, "m/s^2")

# the pose components' ranges by the unit a file gives them in (design bounds, fixed values)
POSE_RANGE = {"m": ("a position", LENGTH_MAX_M), "deg": ("an angle", ANGLE_MAX_DEG)}


def check_pose_value(x: float, unit: str, what: str = "") -> None:
    """|x| within the range of its unit (m or deg); ValueError naming it otherwise."""
    name, top = POSE_RANGE[unit]
    if not abs(x) <= top:
        raise ValueError(f"{what or name} in [{fmt(-top)}, {fmt(top)}] {unit} (found {fmt(x)})")


def _exactly(n: int):
    def check(v):
        if v is None:  # an optional vector left empty: the field's own type answers
            return v
        if not isinstance(v, (list, tuple)):
            raise ValueError(f"a list of {n} numbers (found {short_repr(v)})")
        if len(v) != n:
            raise ValueError(f"{n} numbers (found {len(v)}: {short_repr(list(v))})")
        return v

    return BeforeValidator(check)


def vec3(item=Number):
    """A list of exactly three ``item`` numbers, as a tuple."""
    return Annotated[tuple[item, item, item], _exactly(3)]


def vec2(item=Number):
    return Annotated[tuple[item, item], _exactly(2)]


Vec3 = vec3()
