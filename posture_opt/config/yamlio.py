"""YAML loading that remembers where every key sits, for error messages.

``load_yaml(path)`` returns a :class:`Document`: the plain data (dicts, lists, scalars) and a
map from key paths (tuples of str/int) to 1-based line numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..errors import InputError, short_repr


@dataclass(frozen=True)
class Document:
    path: Path
    data: Any
    lines: dict[tuple, int] = field(default_factory=dict)

    def line(self, key_path: tuple) -> int | None:
        """Line of the deepest known prefix of key_path."""
        kp = tuple(key_path)
        while kp:
            if kp in self.lines:
                return self.lines[kp]
            kp = kp[:-1]
        return self.lines.get((), None)

    def error(self, key_path: tuple, expected: str, found: str) -> InputError:
        return InputError(str(self.path), format_key(key_path), expected, found, self.line(key_path))


def format_key(key_path) -> str:
    out = ""
    for k in key_path:
        if isinstance(k, int):
            out += f"[{k}]"
        else:
            out += ("." if out else "") + str(k)
    return out


class _UniqueKeyLoader(yaml.SafeLoader):
    pass


def _build(node, path: tuple, lines: dict, file: str):
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out = {}
        for key_node, value_node in node.value:
            key = _UniqueKeyLoader.construct_object(_LOADER_SINGLETON, key_node)
            if not isinstance(key, (str, int, float, bool)):
                raise InputError(file, format_key(path), "a plain key", short_repr(key), key_node.start_mark.line + 1)
            key = str(key)
            if key in out:
                raise InputError(file, format_key(path + (key,)), "each key once", "a duplicate key",
                                 key_node.start_mark.line + 1)
            out[key] = _build(value_node, path + (key,), lines, file)
            lines[path + (key,)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(v, path + (i,), lines, file) for i, v in enumerate(node.value)]
    return _LOADER_SINGLETON.construct_object(node)


_LOADER_SINGLETON = _UniqueKeyLoader("")


def load_yaml(path: str | Path) -> Document:
    """Parse a YAML file into a Document; any failure is an InputError."""
    p = Path(path)
    if not p.exists():
        raise InputError(str(p), "", "an existing file", "no such file")
    if p.is_dir():
        raise InputError(str(p), "", "a YAML file", "a directory")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(p), "", "a readable UTF-8 text file", str(exc)) from None
    try:
        node = yaml.compose(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(str(p), "", "well-formed YAML", problem, line) from None
    if node is None:
        raise InputError(str(p), "", "a YAML mapping", "an empty file")
    lines: dict[tuple, int] = {}
    try:
        data = _build(node, (), lines, str(p))
    except yaml.YAMLError as exc:
        raise InputError(str(p), "", "well-formed YAML", str(exc)) from None
    if not isinstance(data, dict):
        raise InputError(str(p), "", "a YAML mapping at the top level", type(data).__name__, 1)
    return Document(p, data, lines)
