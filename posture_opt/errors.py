"""Errors a user can act on: every bad input names file, key path, line, expected and found.

The CLI turns :class:`InputError` into one message on stderr and exit status 2; nothing else
is allowed to reach the user as a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class InputError(Exception):
    """A bad input file or argument.

    file: path of the offending file (or "command line"); key: dotted key path such as
    ``joints[3].axis``; line: 1-based line in the file where the YAML loader knows it;
    expected / found: what the key should hold and what it holds. ``more``: the file's other,
    independent errors (every one of a file is reported at once); ``str()`` gives the first on
    its own line, then one line ``error: ...`` per further error, as the CLI prints the first.
    """

    file: str
    key: str = ""
    expected: str = ""
    found: str = ""
    line: int | None = None
    more: tuple["InputError", ...] = field(default=(), compare=False)

    @classmethod
    def many(cls, errors) -> "InputError":
        """One InputError carrying a non-empty list of them (duplicates dropped, order kept)."""
        unique, seen = [], set()
        for e in errors:
            for one in (e, *e.more):
                sig = (one.file, one.key, one.expected, one.found, one.line)
                if sig not in seen:
                    seen.add(sig)
                    unique.append(one.single())
        first = unique[0]
        return cls(first.file, first.key, first.expected, first.found, first.line, tuple(unique[1:]))

    def single(self) -> "InputError":
        return InputError(self.file, self.key, self.expected, self.found, self.line)

    @property
    def all(self) -> tuple["InputError", ...]:
        return (self.single(), *self.more)

    def message(self) -> str:
        """This error alone, on one line."""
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
        return " ".join(msg.split("\n"))  # one line, whatever a YAML or pydantic text held

    def __str__(self) -> str:
        return "\n".join([self.message()] + [f"error: {e.message()}" for e in self.more])


def short_repr(value, limit: int = 60) -> str:
    """A compact repr for 'found ...' in messages."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def caused_by_interrupt(exc: BaseException) -> bool:
    """True when ``exc`` carries a KeyboardInterrupt: CasADi's C++ layer turns Ctrl-C into a
    SystemError or RuntimeError whose context (or text) is the KeyboardInterrupt."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, KeyboardInterrupt) or "KeyboardInterrupt" in str(exc):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def import_extra(module: str, extra: str, where: str = "", key: str = ""):
    """``importlib.import_module(module)``, or an InputError naming the optional extra of
    posture-opt that installs it (``pip install "posture-opt[EXTRA]"``), never a ModuleNotFoundError."""
    import importlib

    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        raise InputError(where or "posture-opt", key, f"the Python package '{exc.name}', which the '{extra}' "
                         f"extra installs: pip install \"posture-opt[{extra}]\" (in a checkout: "
                         f"pip install -e \".[{extra}]\")", "it is not installed") from None
