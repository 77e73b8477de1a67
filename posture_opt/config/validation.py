"""Validate a YAML Document against a pydantic model, turning failures into InputError.

Every independent error pydantic finds in a file is reported at once, one line each (file,
line, key path, expected, found), in the project's words: no "Input should be", "Field
required" or "Value error," reaches the user.
"""

from __future__ import annotations

import re
import types
from typing import Annotated, Any, Literal, TypeVar, Union, get_args, get_origin

from pydantic import BaseModel, ConfigDict, ValidationError, model_validator

from ..errors import InputError, short_repr
from .yamlio import Document, format_key

M = TypeVar("M", bound=BaseModel)


class Strict(BaseModel):
    """Base for every file model: unknown keys are errors, instances are frozen, and a boolean
    is never a number (pydantic would read YAML's ``yes`` as 1.0 in a float field)."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _no_boolean_numbers(cls, data):
        if not isinstance(data, dict):
            return data
        out = None
        for name, info in cls.model_fields.items():
            key = info.alias or name
            if key in data:
                new = _mark_booleans(info.annotation, data[key])
                if new is not data[key]:
                    out = dict(data) if out is None else out
                    out[key] = new
        return data if out is None else out


class Boolean:
    """A boolean found where only a number fits: fails the number's validation, by design."""

    __slots__ = ("value",)

    def __init__(self, value: bool):
        self.value = value

    def __repr__(self) -> str:
        return "true" if self.value else "false"


_UNIONS = (Union, types.UnionType)


def _arms(tp) -> tuple:
    while get_origin(tp) is Annotated:
        tp = get_args(tp)[0]
    return tuple(get_args(tp)) if get_origin(tp) in _UNIONS else (tp,)


def _takes_bool(tp) -> bool:
    return any(a in (bool, Any, object) or (get_origin(a) is Literal and any(isinstance(x, bool) for x in get_args(a)))
               for a in _arms(tp))


def _is_number(tp) -> bool:
    return any(a in (int, float) for a in _arms(tp)) and not _takes_bool(tp)


def _mark_booleans(tp, value):
    """``value`` with every boolean that sits where ``tp`` wants a number replaced by a Boolean."""
    if isinstance(value, bool):
        return Boolean(value) if _is_number(tp) else value
    for arm in _arms(tp):
        origin, args = get_origin(arm), get_args(arm)
        if isinstance(value, list) and origin in (list, tuple, set, frozenset) and args:
            items = [args[0]] * len(value) if origin is not tuple or args[-1] is Ellipsis else list(args)
            new = [_mark_booleans(t, x) for t, x in zip(items, value)] + value[len(items):]
            return new if any(a is not b for a, b in zip(new, value)) else value
        if isinstance(value, dict) and origin is dict and len(args) == 2:
            new = {k: _mark_booleans(args[1], x) for k, x in value.items()}
            return new if any(new[k] is not value[k] for k in value) else value
    return value


_EXPECTED = {
    "missing": "this key to be present",
    "extra_forbidden": "no such key (unknown key)",
    "float_parsing": "a number",
    "finite_number": "a finite number",
    "float_type": "a number",
    "int_parsing": "an integer",
    "int_parsing_size": "an integer of sensible size",
    "int_type": "an integer",
    "int_from_float": "an integer",
    "string_type": "a string",
    "string_unicode": "a string",
    "list_type": "a list",
    "tuple_type": "a list",
    "set_type": "a list",
    "dict_type": "a mapping",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "dataclass_type": "a mapping",
    "bool_parsing": "true or false",
    "bool_type": "true or false",
    "none_required": "nothing (null)",
    "recursion_loop": "a document without cycles",
}

_COMPARE = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}
_WHAT = {"List": "items", "Tuple": "items", "Dictionary": "entries", "Set": "items", "Value": "items"}


def _expected_text(err: dict) -> str:
    kind, ctx = err["type"], err.get("ctx") or {}
    if kind in ("literal_error", "enum"):
        return "one of " + str(ctx.get("expected", "the allowed values"))
    if kind in _COMPARE:
        bound = next(iter(ctx.values()), "?") if ctx else "?"
        return f"a number {_COMPARE[kind]} {bound}"
    if kind in ("too_short", "too_long"):
        what = _WHAT.get(str(ctx.get("field_type", "")), "items")
        n = ctx.get("min_length" if kind == "too_short" else "max_length", "?")
        if n == 1:
            what = what.removesuffix("s").replace("entrie", "entry")
        return f"{'at least' if kind == 'too_short' else 'at most'} {n} {what} (found {ctx.get('actual_length', '?')})"
    if kind in ("value_error", "assertion_error"):
        return re.sub(r"^(Value|Assertion) error, ", "", err["msg"])
    if kind == "missing" and err["loc"] and isinstance(err["loc"][-1], int):
        return f"at least {err['loc'][-1] + 1} items"  # a short fixed-length list (quantities.vec3 says better)
    if kind in _EXPECTED:
        return _EXPECTED[kind]
    return _plain(err["msg"])


def _plain(msg: str) -> str:
    """pydantic's wording for a type we do not translate, in ours."""
    msg = re.sub(r"^(Value|Assertion) error, ", "", msg)
    msg = re.sub(r"^Input should be (a valid )?", "", msg)
    msg = msg.replace("Field required", "this key to be present")
    return msg[:1].lower() + msg[1:]


def _found_text(err: dict, loc: tuple, doc: Document) -> str:
    kind, value = err["type"], err.get("input")
    if kind == "missing":
        if loc and isinstance(loc[-1], int) and isinstance(value, (list, tuple)):
            return f"{len(value)}: {short_repr(value)}"
        return "nothing"
    if kind == "extra_forbidden":
        return f"unknown key '{loc[-1]}'"
    if value is None:
        return "an empty value (null)"
    if isinstance(value, (bool, Boolean)):  # YAML 1.1 reads yes/no/on/off as booleans: say what the file says
        return f"a boolean ({doc.raw.get(loc, repr(value) if isinstance(value, Boolean) else str(value).lower())})"
    if isinstance(value, str) and kind in ("float_type", "int_type", "float_parsing", "int_parsing"):
        return f"the string {short_repr(value)}"
    return short_repr(value)


def input_errors(exc: ValidationError, doc: Document, payload: Any, base_path: tuple = ()) -> list[InputError]:
    """Each of pydantic's errors as an InputError with file, key path and line (one per key)."""
    out, seen = [], set()
    for err in exc.errors(include_url=False):
        loc = tuple(base_path) + _key_path(payload, err["loc"])
        if loc in seen:  # a union's branches fail at the same key: its first says enough
            continue
        seen.add(loc)
        expected, found = _expected_text(err), _found_text(err, loc, doc)
        m = re.fullmatch(r"(.*) \(found (.*)\)", expected, flags=re.S)
        if m:  # a validator that names what it found says it better than the whole input
            expected, found = m.group(1), m.group(2)
        out.append(InputError(str(doc.path), format_key(loc), expected, found, doc.line(loc)))
    return out


def validate(model: type[M], doc: Document, data: Any = None, base_path: tuple = ()) -> M:
    """Validate ``data`` (default: the whole document) as ``model``; base_path locates it.

    Validators get ``{"path": doc.path}`` as context (the problem file resolves its robot's
    path against it). Raises one InputError carrying every error found (InputError.more).
    """
    payload = doc.data if data is None else data
    try:
        return model.model_validate(payload, context={"path": doc.path})
    except ValidationError as exc:
        raise InputError.many(input_errors(exc, doc, payload, base_path)) from None
    except RecursionError:  # pydantic's own guard should answer first; never a traceback
        raise InputError(str(doc.path), format_key(base_path), "a document nested less deeply",
                         "too deep a nesting", doc.line(base_path)) from None


def _key_path(payload, loc) -> tuple:
    """pydantic's error location as a key path of the data: the keys the data holds (whatever
    their spelling, "a[b]" included), without the tags pydantic inserts between them."""
    out, node = [], payload
    for x in loc:
        if isinstance(node, dict) and x in node:
            node = node[x]
        elif isinstance(node, (list, tuple)) and isinstance(x, int) and 0 <= x < len(node):
            node = node[x]
        elif _is_union_tag(x):
            continue
        else:  # a key the data lacks (missing): nothing below it
            node = None
        out.append(x)
    return tuple(out)


def _is_union_tag(x) -> bool:
    # pydantic inserts the member type name for union branches ("list[float]", "function-after[...]")
    # and "[key]" for a dict key's own error
    return isinstance(x, str) and ("[" in x or x in ("float", "int", "str", "bool", "none"))
