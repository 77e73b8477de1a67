"""Problem parameters: named numbers a problem declares once and references where numbers stand.

In a problem file::

    params:
      box_x_m: 0.5164213562        # name: default value (the file's units: m, N, Nm, deg)
      box_z_m: 0.7085786438
    contacts:
      r_palm: {position_m: [$box_x_m, -0.20, $box_z_m], ...}

A reference ``$name`` may stand in these places only (PLACES): a contact's ``position_m``,
``force_N`` and ``moment_Nm`` components, ``statics.weight_N``, ``statics.push.force_N`` and
``statics.push.direction`` components, and a design variable's ``lower`` and ``upper`` bound.
Contact positions, forces and moments enter the compiled CasADi Functions (and IPOPT's NLP) as
their parameter vector ``p`` (in declaration order); the weight, the push size and its direction
(normalized where the file is read) are inputs of the compiled statics Functions
(statics/lp.py, balanced.py) and entries of the statics NLPs' ``p`` after the problem's own
(backends/ipopt/equilibrium_nlp.py); bounds are given to the solvers at call time. So a new value of any
parameter re-uses every compiled Function and solver.

``extract(doc)`` substitutes the defaults (so the file validates as numbers) and returns the
parameters with the key paths that reference each.
"""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, replace

from ..config.yamlio import Document
from ..errors import InputError

NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
PLACES = ("contacts.<contact>.position_m[i]", "contacts.<contact>.force_N[i]", "contacts.<contact>.moment_Nm[i]",
          "statics.weight_N", "statics.push.force_N", "statics.push.direction[i]", "body_pose.design.<var>.lower",
          "body_pose.design.<var>.upper")


@dataclass(frozen=True)
class Param:
    name: str
    value: float  # the file's units; the file's default unless with_params set it
    refs: tuple  # key paths that reference it

    @property
    def places(self) -> str:
        return ", ".join(_fmt(r) for r in self.refs) or "nowhere"


def _fmt(path) -> str:
    out = ""
    for k in path:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


def _allowed(path: tuple) -> bool:
    n = len(path)
    if (n == 4 and path[0] == "contacts" and path[2] in ("position_m", "force_N", "moment_Nm")
            and isinstance(path[3], int)):
        return True
    if path in (("statics", "weight_N"), ("statics", "push", "force_N")):
        return True
    if n == 4 and path[:3] == ("statics", "push", "direction") and isinstance(path[3], int):
        return True
    return n == 4 and path[:2] == ("body_pose", "design") and path[3] in ("lower", "upper")


def extract(doc: Document, values: dict | None = None) -> tuple[Document, tuple[Param, ...]]:
    """(the document with every ``$name`` replaced by its value, the parameters); ``values``
    overrides defaults ({name: float}, checked by :func:`check_values`). InputError naming the
    key and line for a bad ``params`` block, an unknown name or a reference in a place
    parameters may not stand."""
    data = copy.deepcopy(doc.data)
    block = data.pop("params", None) if isinstance(data, dict) else None
    if block is None:
        block = {}
    if not isinstance(block, dict):
        raise doc.error(("params",), "a mapping of parameter names to numbers", type(block).__name__)
    defaults = {}
    for name, value in block.items():
        if not NAME.match(str(name)):
            raise doc.error(("params", name), "a parameter name (letters, digits, _; not starting with a digit)",
                            f"'{name}'")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise doc.error(("params", name), "a finite number (the parameter's default value)", repr(value))
        defaults[str(name)] = float(value)
    refs: dict[str, list] = {k: [] for k in defaults}
    current = defaults | dict(values or {})

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                node[k] = walk(v, path + (k,))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                node[i] = walk(v, path + (i,))
        elif isinstance(node, str) and node.startswith("$"):
            name = node[1:]
            if name not in defaults:
                known = ", ".join(sorted(defaults)) or "none declared"
                raise doc.error(path, f"a parameter declared under params ({known})", f"'{node}'")
            if not _allowed(path):
                raise doc.error(path, "a number (a $parameter may stand only in " + "; ".join(PLACES) + ")",
                                f"'{node}'")
            refs[name].append(path)
            return current[name]
        return node

    data = walk(data, ())
    params = tuple(Param(k, current[k], tuple(refs[k])) for k in defaults)
    _check_direction(doc, data, params)
    return replace(doc, data=data), params


def _check_direction(doc: Document, data, params) -> None:
    """A push direction with parameters among its components must not be zero (the statics
    programs use d / |d|): an InputError naming the parameters (the schema's own check names
    only the key)."""
    key = ("statics", "push", "direction")
    named = [(p, r[3]) for p in params for r in p.refs if r[:3] == key]
    d = data
    for k in key:
        d = d.get(k) if isinstance(d, dict) else None
    if not named or not isinstance(d, list) or len(d) != 3:
        return
    if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in d) and math.hypot(*d) < 1e-12:
        given = ", ".join(f"{p.name} = {p.value:g} (component {i})" for p, i in named)
        raise doc.error(key, "a push direction of non-zero length (statics programs push along d / |d|)",
                        f"{[float(x) for x in d]} from params {given}")


def check_values(problem_name: str, params: tuple[Param, ...], values: dict) -> dict:
    """{name: float} of a with_params call, checked: known names, finite numbers."""
    known = {p.name for p in params}
    out = {}
    for k, v in values.items():
        if k not in known:
            names = ", ".join(sorted(known)) or "none"
            raise InputError(problem_name, f"params.{k}", f"a parameter of the problem ({names})", f"'{k}'")
        try:
            x = None if isinstance(v, bool) else float(v) if isinstance(v, (int, float)) else None
        except OverflowError:  # an int beyond the floats (10**400)
            x = None
        if x is None or not math.isfinite(x):
            found = repr(v) if len(repr(v)) <= 40 else f"{repr(v)[:40]}... ({type(v).__name__})"
            raise InputError(problem_name, f"params.{k}", "a finite number", found)
        out[k] = x
    return out
