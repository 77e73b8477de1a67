"""Backends found by the profile's ``backend`` key; profiles loaded and validated here."""

from __future__ import annotations

import importlib

from ..config.solver_file import SolverFile
from ..config.validate import validate
from ..config.yamlio import load_yaml
from .base import Profile

BACKENDS = {"ga": "posture_opt.backends.ga", "ipopt": "posture_opt.backends.ipopt",
            "grid": "posture_opt.backends.grid"}


def get_backend(name: str):
    """The backend module (lazy import)."""
    return importlib.import_module(BACKENDS[name])


def load_profile(path) -> Profile:
    doc = load_yaml(path)
    spec = validate(SolverFile, doc)
    if spec.backend not in BACKENDS:
        raise doc.error(("backend",), f"one of {sorted(BACKENDS)}", f"'{spec.backend}'")
    backend = get_backend(spec.backend)
    options = validate(backend.Options, doc, spec.options, ("options",))
    return Profile(spec.name, spec.backend, spec.description, options, doc.path)
