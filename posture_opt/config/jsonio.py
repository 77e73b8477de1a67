"""Reading a JSON file a user hands the tools (a result to go to, a sweep to resume) with the
YAML reader's guards: a regular file only (a FIFO or a device is refused without opening it),
at most MAX_JSON_BYTES, UTF-8, at most MAX_DEPTH levels of nesting, well-formed; every failure an InputError
naming the file (and the line, where the parser knows it). Never a traceback, never a hang.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import InputError
from .yamlio import MAX_DEPTH, read_text

MAX_JSON_BYTES = 64_000_000  # a comparison's results.json is 0.1-0.3 MB; a sweep's points far less


def load_json(path, kind: str = "a JSON file"):
    """The parsed JSON of ``path`` (any JSON value); InputError for anything else."""
    text = read_text(Path(path), kind, MAX_JSON_BYTES)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(str(path), "", f"well-formed JSON ({kind})", exc.msg, exc.lineno) from None
    except RecursionError:
        raise InputError(str(path), "", f"at most {MAX_DEPTH} levels of nesting", "deeper nesting") from None
    if _too_deep(doc):
        raise InputError(str(path), "", f"at most {MAX_DEPTH} levels of nesting", "deeper nesting")
    return doc


def _too_deep(doc) -> bool:
    stack = [(doc, 1)]
    while stack:
        x, d = stack.pop()
        if isinstance(x, (dict, list)):
            if d > MAX_DEPTH:
                return True
            stack.extend((v, d + 1) for v in (x.values() if isinstance(x, dict) else x))
    return False
