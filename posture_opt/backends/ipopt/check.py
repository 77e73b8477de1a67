"""IPOPT's own check of a profile's ``ipopt`` options, before any problem is solved.

CasADi passes ``ipopt.<key>`` through: an unknown key or a wrong type fails when the solver is
built, a value out of range or a linear solver this build cannot load (``linear_solver: ma57``
without HSL) only when IPOPT runs (return status Invalid_Option). So the options are tried on
a tiny NLP, minimize (x - 1)^2 subject to -10 <= x <= 10 (x scalar), solved once with IPOPT's
output caught (file descriptor 1 redirected: IPOPT prints from C++); if that fails, each key
alone (over the backend's defaults) to find the culprits, whose IPOPT message becomes the
``found`` of an InputError naming ``options.ipopt.<key>``. Costs a few ms per key.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import sys
import tempfile

import casadi as ca

PROBE_PRINT_LEVEL = 5  # IPOPT states why it refused an option only when it prints at all


def probe(nlpsol_options: dict) -> str | None:
    """Build and run the tiny NLP with these nlpsol options; None if IPOPT took them, else why not."""
    x = ca.SX.sym("x")
    opts = dict(nlpsol_options)

    def run():
        try:
            solver = ca.nlpsol("ipopt_option_probe", "ipopt", {"x": x, "f": (x - 1) ** 2, "g": x}, opts)
            solver(x0=0.0, lbg=-10.0, ubg=10.0)
        except Exception as exc:  # noqa: BLE001 - CasADi raises RuntimeError; any refusal is the answer
            return str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
        status = solver.stats().get("return_status", "")
        return status if status == "Invalid_Option" else None

    error, output = _with_stdout_caught(run)
    return None if error is None else _reason(error, output)


def refused_options(ipopt_options: dict, make_nlpsol_options) -> list[tuple[str | None, str]]:
    """[(key, reason)] for the ``ipopt`` options IPOPT refuses ([] if it takes them all).

    make_nlpsol_options(ipopt_dict) -> the nlpsol options the backend would use. key None:
    IPOPT refuses the combination, no key alone."""
    why_all = probe(_loud(make_nlpsol_options(ipopt_options), ipopt_options))
    if why_all is None:
        return []
    bad = []
    for key, value in ipopt_options.items():
        why = probe(_loud(make_nlpsol_options({key: value}), {key: value}))
        if why is not None:
            bad.append((key, why if why.startswith("unknown key") else f"{value!r}: {why}"))
    return bad or [(None, why_all)]


def _loud(opts: dict, tried: dict) -> dict:
    """IPOPT's print level raised for the probe (its output is caught), unless it is among the options tried."""
    out = dict(opts)
    if "print_level" not in tried:
        out["ipopt.print_level"] = PROBE_PRINT_LEVEL
    return out


def _with_stdout_caught(fn):
    """fn() with its output caught: (result, text printed).

    CasADi sends IPOPT's output to Python's sys.stdout (caught by redirect_stdout); anything
    written to file descriptor 1 directly (C or C++ output) is caught by redirecting it."""
    sys.stdout.flush()
    saved = os.dup(1)
    text = io.StringIO()
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 1)
        try:
            with contextlib.redirect_stdout(text):
                result = fn()
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
        tmp.seek(0)
        return result, text.getvalue() + tmp.read().decode(errors="replace")


def _reason(error: str, output: str) -> str:
    """One line from IPOPT's or CasADi's refusal."""
    m = re.search(r'Setting: "(.*?)" is not a valid setting for Option: (\S+?)\.', output)
    if m:
        allowed = _allowed(output)
        return f"not a valid setting of {m.group(2)}" + (f" (IPOPT allows {allowed})" if allowed else "")
    m = re.search(r"Exception message: (.+)", output)
    if m:
        return f"IPOPT cannot use it ({m.group(1).strip()})"
    m = re.search(r"No such IPOPT option: (\S+)", error)
    if m:
        return f"unknown key '{m.group(1)}' (no such IPOPT option)"
    if "type mismatch" in error:
        return "a value of the wrong type for this IPOPT option"
    return f"refused by IPOPT ({error.split(': ', 1)[-1]})"


def _allowed(output: str) -> str:
    """The option's valid settings (string options) or its range (numbers), from IPOPT's help text."""
    lines = output.splitlines()
    if "Valid Settings:" in lines:
        start = lines.index("Valid Settings:") + 1
        names = []
        for ln in lines[start:]:
            if not ln.startswith("\t"):
                break
            names.append(ln.strip().split(" ", 1)[0])
        return ", ".join(names)
    for ln in lines:
        if re.fullmatch(r"\s*\S+\s*<=?\s*\(.*\)\s*<=?\s*\S+\s*", ln):
            return re.sub(r"\(.*\)", "value", ln.strip())  # '0 < (1e-08) <= +inf': the default in parentheses
    return ""
