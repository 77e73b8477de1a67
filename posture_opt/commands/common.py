"""Argument parsing shared by the sub-commands."""

from __future__ import annotations

import json
import math
import sys

from ..errors import InputError
from ..report.text import format_table  # noqa: F401  (the commands' one table format)


def parse_pose_arg(problem, text: str):
    """``Px=0.1,Pz=0.7,Ry=-5`` (m and deg, the problem's design variables) -> design vector (SI).

    Unnamed design variables keep their initial values. Values outside the bounds are errors.
    """
    from ..problem.views import design_dict, design_from_file_units

    file_values = list(design_dict(problem, problem.initial_design).values())
    names = [v.name for v in problem.design]
    seen = set()
    for key, value in named_items(text, "--pose", finite=False):
        key = first_use(key[:-4] if key.endswith("_deg") else key, names, seen, "--pose",
                        f"a design variable of {problem.name}: {names}")
        k = names.index(key)
        var = problem.design[k]
        lo, hi = var.to_file_units(var.lower), var.to_file_units(var.upper)
        if not math.isfinite(value) or not lo - 1e-12 <= value <= hi + 1e-12:
            raise InputError("command line", f"--pose {key}", f"a value within the bounds [{lo:g}, {hi:g}] {var.unit}",
                             f"{value:g}")
        file_values[k] = value
    si = design_from_file_units(problem, file_values)
    design = problem.initial_design.copy()  # unnamed variables keep their SI values bit for bit
    for key in seen:
        k = names.index(key)
        design[k] = si[k]
    return design


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def named_items(text: str | None, flag: str, finite: bool = True):
    """(name, number) of each ``name=value`` item of a comma-separated list (a finite number unless
    ``finite`` is False: the caller then says what range it takes)."""
    for item in filter(None, (s.strip() for s in (text or "").split(","))):
        if "=" not in item:
            raise InputError("command line", flag, "NAME=VALUE items separated by commas", repr(item))
        name, _, raw = item.partition("=")
        try:
            value = float(raw)
        except ValueError:
            raise InputError("command line", f"{flag} {name.strip()}", "a number", repr(raw.strip())) from None
        if finite and not math.isfinite(value):
            raise InputError("command line", f"{flag} {name.strip()}", "a finite number", repr(raw.strip()))
        yield name.strip(), value


def first_use(key: str, allowed, seen: set, flag: str, expected: str) -> str:
    """``key``, checked to be one of ``allowed`` and not yet in ``seen`` (then added): an
    InputError naming ``flag`` and the key otherwise."""
    if key not in allowed:
        raise InputError("command line", f"{flag} {key}", expected, repr(key))
    if key in seen:
        raise InputError("command line", f"{flag} {key}", "each one once", "a repeat")
    seen.add(key)
    return key
