"""Run a solver profile on a problem (run_profile, the one entry point), and write a Result to disk.

``run_profile`` is the one entry point every command uses: it finds the backend through the
registry and turns an unexpected backend exception into a ``failed`` Result (the reports still
get a row), while bad input (InputError) and Ctrl-C outside a backend's own handling propagate.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from ..backends.base import Profile, Result, make_result
from ..backends.registry import get_backend
from ..backends.seeds import as_seed, draw_seed
from ..errors import InputError, caused_by_interrupt


def run_profile(problem, profile: Profile, seed: int | None = None) -> Result:
    """Solve ``problem`` with ``profile``. The one seed rule: None draws a seed (recorded in the
    Result), any int is used as given (backends reduce it mod 2^32, seeds.py)."""
    seed = draw_seed() if seed is None else as_seed(seed)
    backend = get_backend(profile.backend)
    if not backend.available():
        return make_result(problem, profile, design=None, status="failed", raw_status="unavailable",
                           message=f"backend '{profile.backend}' is not available here", wall_time_s=0.0,
                           evaluations=0, seed=seed)
    t0 = time.perf_counter()
    try:
        result = backend.solve(problem, profile, seed)
        result = replace(result, certified=bool(backend.certifies and result.status == "optimal"))
        if getattr(problem, "tie_break", None) is not None:  # the same second stage after every backend
            from .tiebreak import apply

            result = apply(problem, result)
        return result
    except (InputError, KeyboardInterrupt):
        raise
    except Exception as exc:  # a backend bug or a numerical breakdown: reported, not a traceback
        if caused_by_interrupt(exc):  # Ctrl-C inside a CasADi call comes back as another exception
            raise KeyboardInterrupt from exc
        return make_result(problem, profile, design=None, status="failed", raw_status=type(exc).__name__,
                           message=f"{type(exc).__name__}: {exc}", wall_time_s=time.perf_counter() - t0,
                           evaluations=0, seed=seed)


def check_writable_dir(out_dir) -> Path:
    """Create out_dir if needed and check it can be written; InputError otherwise."""
    p = Path(out_dir)
    try:
        p.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=p, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise InputError("command line", "--out", "a folder that can be created and written",
                         f"{out_dir}: {exc.strerror or exc}") from None
    return p


def write_atomic(path: Path, text: str) -> None:
    """Write through a temporary file and rename it into place; on any failure (a full disk,
    an interruption) the temporary file is removed and ``path`` keeps what it had."""
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_result(result: Result, problem, out_dir) -> list[Path]:
    """Write result.json and, where the backend kept one, the per-generation log as history.csv."""
    out = check_writable_dir(out_dir)
    written = [out / "result.json"]
    write_atomic(written[0], json.dumps(result.to_json(problem), indent=2, allow_nan=False) + "\n")
    if result.history:
        keys = list(result.history[0].keys())
        tmp = out / ".history.csv.tmp"
        try:
            with tmp.open("w", newline="", encoding="utf-8") as fh:
                w = csv.DictWriter(fh, fieldnames=keys)
                w.writeheader()
                w.writerows(result.history)
            os.replace(tmp, out / "history.csv")
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        written.append(out / "history.csv")
    return written
