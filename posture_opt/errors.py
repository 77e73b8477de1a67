"""Errors a user can act on: every bad input names file, key path, line, expected and found.

The CLI turns :class:`InputError` into one message on stderr and exit status 2; nothing else
is allowed to reach the user as a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class InputError(Exception):
    """A bad input file or argument.

    file: path of the offending file (or "command line"); key: dotted key path such as
    ``joints[3].axis``; line: 1-based line in the file where the YAML loader knows it;
    expected / found: what the key should hold and what it holds.
    """

    file: str
    key: str = ""
    expected: str = ""
    found: str = ""
    line: int | None = None

    def __str__(self) -> str:
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
        parts = [where]
        if self.key:
            parts.append(f"key '{self.key}'")
        msg = ": ".join(parts)
        if self.expected:
            msg += f": expected {self.expected}"
        if self.found:
            msg += f", found {self.found}" if self.expected else f": {self.found}"
        return msg


def short_repr(value, limit: int = 60) -> str:
    """A compact repr for 'found ...' in messages."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
