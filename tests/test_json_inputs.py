"""JSON a user hands the tools (``trajectory --to``) gets the YAML reader's guards: a FIFO, a
device or a deep nesting is a clear exit 2, in seconds, never a hang, a MemoryError or a
RecursionError (config/jsonio.py)."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from posture_opt.config.jsonio import load_json
from posture_opt.errors import InputError

from conftest import PROBLEMS


def _deep(n: int) -> str:
    return "[" * n + "]" * n


@pytest.mark.skipif(os.name != "posix", reason="FIFOs and /dev/zero")
@pytest.mark.parametrize("kind", ["fifo", "dev-zero", "deep", "deep-object"])
def test_trajectory_to_refuses_special_and_deep_json(tmp_path, kind):
    if kind == "fifo":
        target = tmp_path / "result.json"
        os.mkfifo(target)
        fragment = "a FIFO (named pipe)"
    elif kind == "dev-zero":
        target, fragment = "/dev/zero", "a character device"
    else:
        target = tmp_path / "result.json"
        text = _deep(100_000) if kind == "deep" else '{"a": ' * 5000 + "1" + "}" * 5000
        target.write_text(text)
        fragment = "levels of nesting"
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "posture_opt.cli", "trajectory", str(PROBLEMS / "paper-case3.yaml"),
                           "--to", str(target), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    assert "Traceback" not in proc.stderr and fragment in proc.stderr, proc.stderr
    assert str(target) in proc.stderr
    assert not (tmp_path / "out").exists()
    assert time.monotonic() - t0 < 120


def test_load_json_reads_what_it_should(tmp_path):
    p = tmp_path / "x.json"
    p.write_text('{"a": [1, 2, {"b": null}]}')
    assert load_json(p) == {"a": [1, 2, {"b": None}]}
    p.write_text(_deep(64))
    assert load_json(p) == load_json(p)  # 64 levels: the limit, allowed
    p.write_text(_deep(65))
    with pytest.raises(InputError) as err:
        load_json(p)
    assert "64 levels" in err.value.expected
    p.write_text('{"a": 1,\n "b": }')
    with pytest.raises(InputError) as err:
        load_json(p)
    assert err.value.line == 2
