"""Backends found by the profile's ``backend`` key; profiles loaded and validated here.

A backend module may also provide ``check_options(options, doc)``: checks its Options model
cannot make alone (IPOPT: its ``ipopt`` options against IPOPT itself), run by
:func:`load_profile` (and so by ``posture-opt validate``), raising an InputError naming the key.
Checks that need the problem (a list with one entry per design variable) are made at solve
time, by :func:`profile_error`, with the same file, key and line.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from ..config import shipped
from ..config.solver_file import SolverFile
from ..config.validation import validate
from ..config.yamlio import format_key, load_yaml
from ..errors import InputError
from .base import Profile, check_backend


BACKENDS = {"ga": "posture_opt.backends.ga", "ipopt": "posture_opt.backends.ipopt.backend",
            "grid": "posture_opt.backends.grid", "cmaes": "posture_opt.backends.cmaes",
            "nsga2": "posture_opt.backends.nsga2", "ipopt_eps": "posture_opt.backends.ipopt.eps"}


def get_backend(name: str):
    """The backend module (lazy import), checked against the Backend contract (base.py)."""
    module = importlib.import_module(BACKENDS[name])
    check_backend(module)
    return module


def shipped_profiles() -> list[str]:
    """Names of the shipped solver profiles (solvers/*.yaml, config/shipped.py)."""
    return shipped.names("profile")


def load_profile(path_or_name) -> Profile:
    """A solver profile from a YAML path, or a shipped one by name ("ipopt", "ga-tuned",
    "sga-paper", "grid", "grid-coarse", ...)."""
    if isinstance(path_or_name, Profile):
        return path_or_name
    return _load_profile_file(profile_path(path_or_name))


def profile_path(path_or_name) -> Path:
    """The file of a profile given by path or by shipped name."""
    return shipped.resolve("profile", path_or_name)


def _load_profile_file(path) -> Profile:
    doc = load_yaml(path)
    spec = validate(SolverFile, doc)
    if spec.backend not in BACKENDS:
        raise doc.error(("backend",), f"one of {sorted(BACKENDS)}", f"'{spec.backend}'")
    backend = get_backend(spec.backend)
    options = validate(backend.Options, doc, spec.options, ("options",))
    check = getattr(backend, "check_options", None)
    if check is not None:
        check(options, doc)
    return Profile(spec.name, spec.backend, spec.description, options, doc.path)


def profile_error(profile: Profile, key_path: tuple, expected: str, found: str) -> InputError:
    """An InputError about a profile key, found at solve time: the profile's file and the key's
    line when the profile came from a file, else the profile's name and no line."""
    if profile.path is None:
        return InputError(profile.name, format_key(key_path), expected, found)
    try:
        doc = load_yaml(profile.path)
    except (InputError, OSError):  # the file changed or went away since: no line number
        return InputError(str(profile.path), format_key(key_path), expected, found)
    return doc.error(tuple(key_path), expected, found)
