"""The solver profile file: which backend, and its options. Nothing about physics lives here.

    name: sga-paper
    backend: ga            # ga | ipopt | grid
    description: ...
    options: {...}         # validated by the backend's own Options model; unknown keys are errors
"""

from __future__ import annotations

from typing import Any

from pydantic import Field

from .validation import Strict


class SolverFile(Strict):
    name: str
    backend: str
    description: str = ""
    options: dict[str, Any] = Field(default_factory=dict)
