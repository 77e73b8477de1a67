"""posture_opt.numerics.fastcall: buffers and compiled code give CasADi's own results, bit for bit.

References are independent of the module: ``fn.map(N).call(...)`` converted with ``np.array``,
as ``PostureProblem.evaluate_batch`` does. Compiled libraries go to a per-test cache folder; the
cache tests build, corrupt and race libraries in child processes, because a library this process
has loaded must not be rewritten under it.
"""

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from posture_opt.numerics import fastcall
from posture_opt.numerics.fastcall import BLOCK, BatchCaller, compile_function, compiled_batch, interpreted_batch

ROOT = Path(__file__).resolve().parents[1]
N_DESIGNS = 10_000
needs_cc = pytest.mark.skipif(fastcall.compiler() is None, reason="no C compiler")


def designs(problem, n, seed=0):
    """n random designs in [lower, upper], then rows with NaN, +-inf and far-out values (NaN
    outputs, fmax/fmin on NaN) and the corners of the box."""
    rng = np.random.default_rng(seed)
    lo, hi = problem.lower, problem.upper
    D = lo + rng.random((n, len(lo))) * (hi - lo)
    special = [np.full(len(lo), np.nan), np.full(len(lo), np.inf), np.full(len(lo), -np.inf), lo, hi,
               lo - 1.0, hi + 1.0, (lo + hi) / 2]
    for k in range(len(lo)):
        for v in (np.nan, np.inf, -np.inf, 10.0):
            row = (lo + hi) / 2
            row[k] = v
            special.append(row)
    return np.vstack([D, special])


def reference(fn, **inputs):
    n = max(v.shape[0] for v in inputs.values())
    out = fn.map(n).call({k: v.T for k, v in inputs.items()})
    return {k: np.array(v).T for k, v in out.items()}


def assert_bitwise(got: dict, want: dict, where=""):
    """Same keys and shapes; the same bits wherever the value is a number, NaN where NaN."""
    assert sorted(got) == sorted(want)
    for k in want:
        a, b = got[k], want[k]
        assert a.shape == b.shape, f"{where} {k}: shape {a.shape} vs {b.shape}"
        nan_a, nan_b = np.isnan(a), np.isnan(b)
        assert np.array_equal(nan_a, nan_b), f"{where} {k}: NaN at {np.argwhere(nan_a != nan_b)[:5].tolist()}"
        diff = (a.view(np.uint64) != b.view(np.uint64)) & ~nan_b
        assert not diff.any(), f"{where} {k}: {diff.sum()} values differ, rows {np.argwhere(diff)[:5].tolist()}"


@pytest.fixture(scope="module")
def evaluate_fns(paper_problems):
    return {c: (p, p.functions["evaluate"]) for c, p in paper_problems.items()}


@pytest.fixture(scope="module")
def jit_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("jit")


# ---- zero-copy calls -------------------------------------------------------------------------
@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_interpreted_buffers_match_mapped_call(evaluate_fns, case):
    p, fn = evaluate_fns[case]
    D = designs(p, N_DESIGNS, seed=case)
    assert_bitwise(interpreted_batch(fn)(D), reference(fn, design=D), f"case {case}")


@needs_cc
@pytest.mark.parametrize("case", [1, 2, 3], ids=["case1", "case2", "case3"])
def test_compiled_matches_interpreted(evaluate_fns, jit_cache, case):
    p, fn = evaluate_fns[case]
    caller = compiled_batch(fn, cache=jit_cache)
    assert caller.compiled and caller.library.path.parent == jit_cache
    D = designs(p, N_DESIGNS, seed=10 + case)
    got = caller(D)
    assert_bitwise(got, reference(fn, design=D), f"case {case} compiled")
    assert_bitwise(got, interpreted_batch(fn)(D), f"case {case} compiled vs buffers")
    assert any(np.isnan(v).any() for v in got.values())  # the NaN rows reached the outputs


@needs_cc
@pytest.mark.parametrize("n", [1, 5, BLOCK - 1, BLOCK, BLOCK + 1, 1023, 1024, 1025, 2 * 256 * BLOCK + 77])
def test_every_batch_size_and_thread_route(evaluate_fns, jit_cache, n):
    """Blocks, tails and the serial/thread switch give the rows that one mapped call gives."""
    p, fn = evaluate_fns[1]
    D = designs(p, n, seed=n)[:n]
    want = reference(fn, design=D)
    for caller in (compiled_batch(fn, cache=jit_cache), interpreted_batch(fn),
                   interpreted_batch(fn, thread_min=1), interpreted_batch(fn, threads=1)):
        assert_bitwise(caller(D), want, f"{caller!r} n={n}")


def test_empty_batch(evaluate_fns):
    p, fn = evaluate_fns[1]
    out = interpreted_batch(fn)(np.empty((0, p.n_design)))
    assert out["q"].shape == (0, 18) and out["objective"].shape == (0, 1)


def _toy():
    """Two inputs (a 2x2 matrix, a sparse 3-vector), outputs dense, sparse and matrix-shaped."""
    A = ca.SX.sym("A", 2, 2)
    s = ca.SX.sym("s", ca.Sparsity.triplet(3, 1, [0, 2], [0, 0]))
    y = ca.vertcat(ca.fmax(A[0, 0], s[0]), ca.fmin(A[1, 1], s[2]), ca.sin(A[0, 1]) * s[2])
    sparse = ca.SX(ca.Sparsity.triplet(3, 1, [1], [0]), ca.cos(A[1, 0]))
    return ca.Function("toy", [A, s], [y, sparse, A @ A.T], ["A", "s"], ["y", "sparse", "AAt"],
                       {"default_in": [0, 2.5]})


def _toy_reference(fn, A, S):
    """fn.map(n) on DMs built from the rows: A (n, 4) column-major 2x2s, S (n, 2) nonzeros of s;
    a 2x2 result comes back as (n, 4), the column-major vec of each."""
    n = A.shape[0]
    A_dm = A.reshape(n, 2, 2).transpose(2, 0, 1).reshape(2, 2 * n)  # [row, 2 n + col]
    s_dm = ca.DM(ca.repmat(fn.sparsity_in(1), 1, n), S.ravel())
    out = fn.map(n).call({"A": A_dm, "s": s_dm})
    AAt = np.array(out["AAt"]).reshape(2, n, 2).transpose(1, 2, 0).reshape(n, 4)
    return {"y": np.array(out["y"]).T, "sparse": np.array(out["sparse"]).T, "AAt": AAt}


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=needs_cc)], ids=["buffers", "compiled"])
def test_several_inputs_and_outputs_by_name(jit_cache, compiled):
    fn = _toy()
    caller = compiled_batch(fn, cache=jit_cache) if compiled else interpreted_batch(fn)
    assert caller.compiled == compiled
    rng = np.random.default_rng(3)
    n = 300
    A = rng.normal(size=(n, 4))  # column-major vec of each 2x2
    A[::7, 0] = 0.0
    S = rng.normal(size=(n, 2))  # the 2 nonzeros of s
    S[::7, 0] = -0.0  # fmax(0.0, -0.0): CasADi's choice, not libm's
    S[::11, 1] = np.nan
    want = _toy_reference(fn, A, S)
    assert_bitwise(caller(A, S), want, "positional")
    assert_bitwise(caller(s=S, A=A), want, "keywords")
    assert_bitwise(caller({"A": A, "s": S}), want, "dict")
    dense_s = np.zeros((n, 3))
    dense_s[:, [0, 2]] = S
    assert_bitwise(caller(A=A, s=dense_s), want, "dense rows of the sparse input")
    one = caller(A=A[:1])  # s left out: its default; a single row is a batch of one
    assert_bitwise(one, _toy_reference(fn, A[:1], np.full((1, 2), 2.5)), "default input")
    bcast = caller(A=A, s=S[0])  # one row broadcast over the batch
    assert_bitwise(bcast, _toy_reference(fn, A, np.repeat(S[:1], n, axis=0)), "broadcast")


def test_bad_inputs_say_what_is_expected():
    caller = interpreted_batch(_toy())
    with pytest.raises(ValueError, match="rows of 2 values"):
        caller(A=np.zeros((3, 4)), s=np.zeros((3, 5)))
    with pytest.raises(ValueError, match="3 rows where others have 4"):
        caller(A=np.zeros((4, 4)), s=np.zeros((3, 2)))
    with pytest.raises(TypeError, match="no input 'B'"):
        caller(B=np.zeros((1, 4)))
    with pytest.raises(TypeError, match="takes 2 inputs"):
        caller(np.zeros(4), np.zeros(2), np.zeros(1))


# ---- the cache -------------------------------------------------------------------------------
CHILD = textwrap.dedent("""
    import json, sys, time
    import numpy as np
    from posture_opt.problem.build import load_problem
    from posture_opt.numerics.fastcall import compile_function, BatchCaller
    cache, start_at = sys.argv[1], float(sys.argv[2])
    p = load_problem(sys.argv[3])
    fn = p.functions["evaluate"]
    time.sleep(max(0.0, start_at - time.time()))  # line the processes up: they compile together
    blocks, lib = compile_function(fn, cache=cache)
    D = p.lower + np.random.default_rng(0).random((5000, 3)) * (p.upper - p.lower)
    got = BatchCaller(fn, blocks=blocks, library=lib)(D)
    want = BatchCaller(fn)(D)
    same = all(np.array_equal(got[k].view(np.uint64), want[k].view(np.uint64)) for k in want)
    print(json.dumps({"built": lib.built, "same": same, "path": str(lib.path)}))
""")


def _children(cache, k=1, delay=0.0):
    start_at = time.time() + delay
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    procs = [subprocess.Popen([sys.executable, "-c", CHILD, str(cache), str(start_at),
                               str(ROOT / "problems" / "paper-case1.yaml")], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, env=env) for _ in range(k)]
    results = []
    for proc in procs:
        out, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        results.append(json.loads(out.strip().splitlines()[-1]))
    return results


def _entry(cache):
    libs = list(Path(cache).glob("*.so"))
    assert len(libs) == 1, libs
    lib = libs[0]
    manifest = json.loads(lib.with_suffix(".json").read_text())
    return lib, manifest


@needs_cc
def test_two_processes_compiling_at_once_share_one_good_library(tmp_path):
    results = _children(tmp_path, k=2, delay=3.0)
    assert all(r["same"] for r in results)
    assert sorted(r["built"] for r in results) == [False, True]  # one built, the other waited and loaded
    assert len({r["path"] for r in results}) == 1
    lib, manifest = _entry(tmp_path)
    assert manifest["sha256"] == fastcall._sha256_file(lib) and manifest["size"] == lib.stat().st_size
    assert not [q for q in tmp_path.iterdir() if q.name.startswith(".build-")]  # no half-built leftovers


@needs_cc
@pytest.mark.parametrize("damage", ["truncate", "flip_byte", "manifest_garbage", "manifest_missing",
                                    "manifest_other_hash"])
def test_damaged_cache_entry_is_rebuilt(tmp_path, damage):
    (first,) = _children(tmp_path)
    assert first["built"] and first["same"]
    lib, _ = _entry(tmp_path)
    mf = lib.with_suffix(".json")
    data = lib.read_bytes()
    if damage == "truncate":
        lib.write_bytes(data[: len(data) // 3])
    elif damage == "flip_byte":
        lib.write_bytes(data[:2000] + bytes([data[2000] ^ 0xFF]) + data[2001:])
    elif damage == "manifest_garbage":
        mf.write_text("{not json")
    elif damage == "manifest_missing":
        mf.unlink()
    else:
        m = json.loads(mf.read_text())
        m["sha256"] = "0" * 64
        mf.write_text(json.dumps(m))
    (second,) = _children(tmp_path)
    assert second["built"] and second["same"]
    lib2, manifest = _entry(tmp_path)
    assert lib2 == lib and manifest["sha256"] == fastcall._sha256_file(lib)
    (third,) = _children(tmp_path)
    assert not third["built"] and third["same"]  # the rebuilt entry is a good one


@needs_cc
def test_cache_folder_from_the_environment_and_key_from_the_flags(tmp_path, monkeypatch, evaluate_fns):
    p, fn = evaluate_fns[2]
    monkeypatch.setenv("POSTURE_OPT_CACHE", str(tmp_path / "env-cache"))
    assert fastcall.cache_dir() == tmp_path / "env-cache"
    blocks, lib = compile_function(fn)
    assert lib.path.parent == tmp_path / "env-cache" and lib.built
    _, again = compile_function(fn)
    assert again.key == lib.key and not again.built and again.load_s < 0.1
    _, other = compile_function(fn, flags=("-O1", "-ffp-contract=off", "-fPIC", "-shared"))
    assert other.key != lib.key and other.path != lib.path


def test_jit_off_runs_interpreted_with_one_notice(monkeypatch, capsys, evaluate_fns, tmp_path):
    p, fn = evaluate_fns[3]
    monkeypatch.setenv("POSTURE_OPT_JIT", "0")
    monkeypatch.setattr(fastcall, "_noticed", False)
    callers = [compiled_batch(fn, cache=tmp_path), compiled_batch(_toy(), cache=tmp_path)]
    assert not any(c.compiled for c in callers)
    assert list(tmp_path.iterdir()) == []  # nothing compiled
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "POSTURE_OPT_JIT=0" in err[0]
    D = designs(p, 500)
    assert_bitwise(callers[0](D), reference(fn, design=D))


def test_no_compiler_runs_interpreted_with_one_notice(monkeypatch, capsys, evaluate_fns, tmp_path):
    p, fn = evaluate_fns[1]
    monkeypatch.setenv("CC", str(tmp_path / "no-such-cc"))
    monkeypatch.setattr(fastcall, "_noticed", False)
    assert fastcall.compiler() is None
    assert not compiled_batch(fn, cache=tmp_path).compiled
    assert not compiled_batch(_toy(), cache=tmp_path).compiled
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no C compiler" in err[0]


def test_batch_caller_is_a_buffer_not_a_copy(evaluate_fns):
    """An (N, k) float64 C-order input is bound as it is (the zero-copy claim)."""
    p, fn = evaluate_fns[1]
    caller = BatchCaller(fn)
    D = designs(p, 100)[:100]
    n, ins = caller._inputs((D,), {})
    assert n == 100 and np.shares_memory(ins[0], D)
