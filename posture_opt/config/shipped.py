"""The files shipped with posture-opt, found by name: problems, robots and solver profiles.

One tree serves a checkout, an editable install and a wheel: the repository's top-level
``problems/`` (robots under ``problems/robots/``) and ``solvers/`` are what a wheel carries as
``posture_opt/_data/problems`` and ``posture_opt/_data/solvers`` (pyproject.toml's package-dir
mapping: the same files, never a second copy in the repository). :func:`data_root` is the folder
holding both, wherever the package runs from.

A name is a file's stem: ``paper-case1`` (problems/paper-case1.yaml), ``g1``
(problems/robots/g1.yaml), ``ipopt`` (solvers/ipopt.yaml). :func:`resolve` takes a path or a name:
an existing path wins, then a shipped name; anything else is an InputError listing the names.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError

PACKAGE_DIR = Path(__file__).resolve().parents[1]  # posture_opt/
KINDS = {"problem": "problems", "robot": "problems/robots", "profile": "solvers"}


def data_root() -> Path | None:
    """The folder holding the shipped problems/ and solvers/: the wheel's posture_opt/_data, else
    the source tree's root (a checkout or an editable install); None if neither has them."""
    for root in (PACKAGE_DIR / "_data", PACKAGE_DIR.parent):
        if (root / "problems").is_dir() and (root / "solvers").is_dir():
            return root
    return None


def folder(kind: str) -> Path | None:
    """The shipped folder of ``kind`` ("problem", "robot" or "profile"), or None."""
    root = data_root()
    return None if root is None else root / KINDS[kind]


def names(kind: str) -> list[str]:
    """The shipped names of ``kind``, sorted."""
    f = folder(kind)
    return sorted(p.stem for p in f.glob("*.yaml")) if f is not None and f.is_dir() else []


def looks_like_name(text: str) -> bool:
    """A bare name (no folder, no suffix): what a shipped file is called by."""
    return bool(text) and "/" not in text and "\\" not in text and not Path(text).suffix


def named(kind: str, text: str) -> Path | None:
    """The shipped file of ``kind`` called ``text``, or None."""
    f = folder(kind)
    if f is None or not looks_like_name(text):
        return None
    path = f / f"{text}.yaml"
    return path if path.is_file() else None


def resolve(kind: str, path_or_name, what: str | None = None) -> Path:
    """An existing path as given, else the shipped file of that name; InputError otherwise,
    naming the shipped choices."""
    text = str(path_or_name)
    path = Path(text)
    if path.exists() or not looks_like_name(text):
        return path
    hit = named(kind, text)
    if hit is not None:
        return hit
    choices = ", ".join(names(kind)) or "none found: the package's data folder is missing"
    raise InputError(what or kind, "name", f"a {kind} file or a shipped {kind} name ({choices})", f"'{text}'")


def robot_file(problem_path, robot: str) -> Path:
    """A problem file's ``robot``: a path relative to the problem file where one exists there, else
    a shipped robot's name (``robot: g1``), else the relative path (for the caller's message)."""
    target = Path(problem_path).parent / robot
    if not target.exists():
        hit = named("robot", robot)
        if hit is not None:
            return hit
    return target
