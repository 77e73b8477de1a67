"""Validate a YAML Document against a pydantic model, turning failures into InputError."""

from __future__ import annotations

import re
from typing import Any, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError

from ..errors import InputError, short_repr
from .yamlio import Document, format_key

M = TypeVar("M", bound=BaseModel)


class Strict(BaseModel):
    """Base for every file model: unknown keys are errors, instances are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=False, allow_inf_nan=False)


_EXPECTED = {
    "missing": "this key to be present",
    "extra_forbidden": "no such key (unknown key)",
    "float_parsing": "a number",
    "finite_number": "a finite number",
    "float_type": "a number",
    "int_parsing": "an integer",
    "int_type": "an integer",
    "int_from_float": "an integer",
    "string_type": "a string",
    "list_type": "a list",
    "dict_type": "a mapping",
    "model_type": "a mapping",
    "bool_parsing": "true or false",
    "bool_type": "true or false",
    "too_short": "more items",
    "too_long": "fewer items",
    "literal_error": "",
    "enum": "",
    "greater_than": "",
    "greater_than_equal": "",
}


def _expected_text(err: dict) -> str:
    kind = err["type"]
    if kind in ("literal_error", "enum"):
        return "one of " + str(err.get("ctx", {}).get("expected", "the allowed values"))
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        return err["msg"].lower()
    if kind in ("too_short", "too_long"):
        return err["msg"].lower()
    if kind == "value_error":
        return err["msg"].removeprefix("Value error, ")
    return _EXPECTED.get(kind, err["msg"])


def validate(model: type[M], doc: Document, data: Any = None, base_path: tuple = ()) -> M:
    """Validate ``data`` (default: the whole document) as ``model``; base_path locates it."""
    payload = doc.data if data is None else data
    try:
        return model.model_validate(payload)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        loc = tuple(base_path) + tuple(x for x in err["loc"] if not _is_union_tag(x))
        found = "nothing" if err["type"] == "missing" else short_repr(err.get("input"))
        if err["type"] == "extra_forbidden":
            found = f"unknown key '{loc[-1]}'"
        expected = _expected_text(err)
        m = re.fullmatch(r"(.*) \(found (.*)\)", expected, flags=re.S)
        if m:  # a validator that names what it found says it better than the whole input
            expected, found = m.group(1), m.group(2)
        raise InputError(str(doc.path), format_key(loc), expected, found, doc.line(loc)) from None


def _is_union_tag(x) -> bool:
    # pydantic inserts the member type name for union branches ("list[float]", "function-after[...]")
    return isinstance(x, str) and ("[" in x or x in ("float", "int", "str"))
