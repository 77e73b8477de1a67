"""YAML loading that remembers where every key sits, for error messages.

``load_yaml(path)`` returns a :class:`Document`: the plain data (dicts, lists, scalars) and a
map from key paths (tuples of str/int) to 1-based line numbers.

Hostile input is refused with an InputError, never a hang, a traceback or exhausted memory:

- only a regular file is read (checked with ``os.stat`` before opening: a FIFO, a device such
  as /dev/zero, a socket or a directory is named as such), of at most ``MAX_BYTES`` = 1 MB
  (1,000,000 bytes; the shipped files are a few kB);
- the text must be UTF-8 (a bad byte is reported with its line and column);
- nesting deeper than ``MAX_DEPTH`` = 64 levels is refused (instead of a RecursionError);
- aliases may expand to at most ``ALIAS_BUDGET`` = 10,000 values in all (a "billion laughs"
  document is refused at the alias that exceeds it);
- keys are plain scalars, each once.

Numbers: YAML 1.1 reads ``1e-8`` (no dot) as a string; this loader reads it as a float, like
``1.0e-8``. The source text of booleans is kept (``Document.raw``) so that a message can say
"found a boolean (yes)".
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..errors import InputError, short_repr

MAX_BYTES = 1_000_000
MAX_DEPTH = 64
ALIAS_BUDGET = 10_000


@dataclass(frozen=True)
class Document:
    path: Path
    data: Any
    lines: dict[tuple, int] = field(default_factory=dict)
    raw: dict[tuple, str] = field(default_factory=dict)  # source text of boolean scalars, by key path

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


def regular_file_problem(path) -> str | None:
    """None for an existing regular file (symlinks followed), else what the path is instead:
    "no such file", "a directory", "a FIFO (named pipe)", ... Never opens the path."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return "no such file"
    except OSError as exc:
        return f"a path that cannot be examined ({exc.strerror or exc})"
    except ValueError:  # a NUL byte in the path (a YAML "\\0" escape)
        return "a path with a NUL character"
    mode = st.st_mode
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe), not a regular file"
    if stat.S_ISCHR(mode):
        return "a character device, not a regular file"
    if stat.S_ISBLK(mode):
        return "a block device, not a regular file"
    if stat.S_ISSOCK(mode):
        return "a socket, not a regular file"
    return "not a regular file"


# YAML 1.1 floats need a dot ("1.0e-8"); "1e-8", "1E+5", "-2e3" and ".5e-3" are floats here too
_EXP_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")


class _Loader(yaml.SafeLoader):
    """SafeLoader with exponent floats, a nesting limit and alias counting."""

    def __init__(self, stream, file: str):
        super().__init__(stream)
        self.file = file
        self.depth = 0

    def compose_node(self, parent, index):
        self.depth += 1
        try:
            if self.depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise InputError(self.file, "", f"at most {MAX_DEPTH} levels of nesting", "deeper nesting",
                                 mark.line + 1)
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _EXP_FLOAT, list("-+.0123456789"))

_PLAIN_TAGS = ("tag:yaml.org,2002:map", "tag:yaml.org,2002:seq")


class _Builder:
    """Nodes -> plain data, lines and boolean sources; counts values reached through aliases."""

    def __init__(self, loader: _Loader, file: str):
        self.loader, self.file = loader, file
        self.lines: dict[tuple, int] = {}
        self.raw: dict[tuple, str] = {}
        self.built: set[int] = set()  # ids of nodes already built once: a second visit is an alias
        self.open: set[int] = set()  # ids of the containers being built (a recursive alias meets one)
        self.expanded = 0

    def error(self, path, node, expected, found) -> InputError:
        return InputError(self.file, format_key(path), expected, found, self.line(path, node))

    def line(self, path, node) -> int:
        # inside an alias the node's own mark is the anchor's: the nearest known key is where it is used
        for k in range(len(path), -1, -1):
            if path[:k] in self.lines:
                return self.lines[path[:k]]
        return node.start_mark.line + 1

    def build(self, node, path: tuple, via_alias: bool = False):
        if id(node) in self.open:
            raise self.error(path, node, "an alias to a value defined before it", "an alias inside its own anchor "
                             "(a recursive alias)")
        if id(node) in self.built:
            via_alias = True
        self.built.add(id(node))
        if via_alias:
            self.expanded += 1
            if self.expanded > ALIAS_BUDGET:
                raise self.error(path, node, f"aliases expanding to at most {ALIAS_BUDGET:,} values in all",
                                 "more (an alias bomb?)")
        else:
            self.lines.setdefault(path, node.start_mark.line + 1)
        if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
            self.open.add(id(node))
            try:
                return self._container(node, path, via_alias)
            finally:
                self.open.discard(id(node))
        value = self._scalar(node, path)
        if isinstance(value, bool):
            self.raw[path] = node.value
        return value

    def _container(self, node, path, via_alias):
        if isinstance(node, yaml.MappingNode):
            self._plain_tag(node, path, "mapping")
            out = {}
            for key_node, value_node in node.value:
                key = self._key(key_node, path)
                if key in out:
                    raise InputError(self.file, format_key(path + (key,)), "each key once", "a duplicate key",
                                     key_node.start_mark.line + 1)
                if not via_alias:
                    self.lines[path + (key,)] = key_node.start_mark.line + 1
                out[key] = self.build(value_node, path + (key,), via_alias)
            return out
        self._plain_tag(node, path, "list")
        return [self.build(v, path + (i,), via_alias) for i, v in enumerate(node.value)]

    def _plain_tag(self, node, path, what):
        if node.tag not in _PLAIN_TAGS:
            raise self.error(path, node, f"a plain {what} (no YAML tag)", f"the tag {node.tag}")

    def _scalar(self, node, path):
        try:
            return self.loader.construct_object(node)
        except yaml.YAMLError as exc:
            raise self.error(path, node, "a value YAML can read", getattr(exc, "problem", None) or str(exc)) from None
        except (ValueError, OverflowError, TypeError) as exc:  # int() of 5000 digits, a 13th month, ...
            reason = str(exc).split(";")[0]  # not Python's advice on how to raise its limits
            raise self.error(path, node, "a value YAML can read", f"{short_repr(node.value, 30)} ({reason})") from None

    def _key(self, key_node, path) -> str:
        if not isinstance(key_node, yaml.ScalarNode):
            kind = "a mapping" if isinstance(key_node, yaml.MappingNode) else "a list"
            raise self.error(path, key_node, "a plain key", kind)
        key = self._scalar(key_node, path)
        if isinstance(key, bool):  # "yes: 1" is the key 'yes', not 'True'
            return key_node.value
        if not isinstance(key, (str, int, float)):
            raise self.error(path, key_node, "a plain key", short_repr(key))
        return str(key)


def read_text(path: Path, kind: str = "a YAML file", max_bytes: int = MAX_BYTES) -> str:
    """The file's text: a regular file of at most ``max_bytes``, UTF-8; InputError otherwise
    (``kind`` names what the file should be)."""
    what = regular_file_problem(path)
    if what == "no such file":
        raise InputError(str(path), "", "an existing file", "no such file")
    if what is not None:
        raise InputError(str(path), "", kind, what)
    try:
        # O_NONBLOCK: should the path have become a FIFO since the stat, opening it does not block
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
                raise InputError(str(path), "", kind, "not a regular file")
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(str(path), "", "a readable file", exc.strerror or str(exc)) from None
    if len(data) > max_bytes:
        size = os.stat(path).st_size
        raise InputError(str(path), "", f"a file of at most {max_bytes:,} bytes ({max_bytes / 1e6:g} MB)",
                         f"{size:,} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InputError(str(path), "", "UTF-8 text", f"the byte 0x{data[exc.start]:02x} at column {column}, "
                         "which is not UTF-8", line) from None
    return text.removeprefix("\ufeff")


def load_yaml(path: str | Path) -> Document:
    """Parse a YAML file into a Document; any failure is an InputError."""
    p = Path(path)
    text = read_text(p)
    loader = None
    try:
        loader = _Loader(text, str(p))  # checks the characters first
        node = loader.get_single_node()
        if node is None:
            raise InputError(str(p), "", "a YAML mapping", "an empty file")
        builder = _Builder(loader, str(p))
        data = builder.build(node, ())
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow (NUL, control codes)
        line = text.count("\n", 0, exc.position) + 1
        code = ord(exc.character) if isinstance(exc.character, str) else int(exc.character)
        raise InputError(str(p), "", "printable characters", f"the character U+{code:04X}, which YAML "
                         "does not allow", line) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(str(p), "", "well-formed YAML", problem, line) from None
    except RecursionError:  # not expected below MAX_DEPTH; a clean answer all the same
        raise InputError(str(p), "", f"at most {MAX_DEPTH} levels of nesting", "deeper nesting") from None
    finally:
        if loader is not None:
            loader.dispose()
    if not isinstance(data, dict):
        raise InputError(str(p), "", "a YAML mapping at the top level", type(data).__name__, 1)
    return Document(p, data, builder.lines, builder.raw)
