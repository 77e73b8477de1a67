"""Batch evaluation of the paper cases' ``evaluate`` Function: today's evaluate_batch against
posture_opt.numerics.fastcall's buffers (interpreted) and compiled library, in one process.

    python benchmarks/bench_fastcall.py [--out reports/bench/fastcall.md] [--reps 5]

Every method runs on the same designs, interleaved (method after method inside each repetition),
best of --reps; each is warmed up first, so map creation and compilation are outside the timings
(they are reported apart). Bit identity (NaN positions, the same bits elsewhere) is checked on
10^5 random designs of each case, every output.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from posture_opt.numerics import fastcall  # noqa: E402
from posture_opt.numerics.fastcall import BLOCK, BatchCaller, compile_function  # noqa: E402
from posture_opt.problem.build import load_problem  # noqa: E402

CASES = ("paper-case1", "paper-case2", "paper-case3")
SIZES = (1_000, 10_000, 100_000)
NEVER = 10**12
BASE = "(a) evaluate_batch (mapped call, DM to numpy)"
IDENT = ("evaluate_batch today (through fastcall)", "(b) buffers, serial", "(b) buffers, threads",
         "(c) compiled, serial", "(c) compiled, threads", "map outside, threads")


def random_designs(p, n, seed):
    rng = np.random.default_rng(seed)
    return p.lower + rng.random((n, p.n_design)) * (p.upper - p.lower)


def same_bits(a: dict, b: dict) -> tuple[bool, int]:
    """(identical on the common keys, NaN payloads included up to sign; number of NaN-sign diffs)."""
    ok, nan_sign = True, 0
    for k in sorted(set(a) & set(b)):
        x, y = np.asarray(a[k], float), np.asarray(b[k], float)
        if x.shape != y.shape or not np.array_equal(np.isnan(x), np.isnan(y)):
            return False, nan_sign
        diff = x.view(np.uint64) != y.view(np.uint64)
        nan_sign += int((diff & np.isnan(y)).sum())
        ok &= not (diff & ~np.isnan(y)).any()
    return ok, nan_sign


def best_rate(fn_call, D, budget_s=0.05):
    """Calls of fn_call(D) repeated for ~budget_s (after one timed call); poses/s of the round."""
    n = D.shape[0]
    t0 = time.perf_counter()
    fn_call(D)
    one = time.perf_counter() - t0
    k = max(1, int(budget_s / max(one, 1e-6)))
    t0 = time.perf_counter()
    for _ in range(k):
        fn_call(D)
    return n * k / (time.perf_counter() - t0)


def _uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "load average %.2f %.2f %.2f" % os.getloadavg()


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench" / "fastcall.md"))
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args(argv)
    up0 = _uptime()
    cache = Path(tempfile.mkdtemp(prefix="fastcall-bench-"))
    lines = []

    def say(s=""):
        print(s, flush=True)
        lines.append(s)

    problems = {c: load_problem(ROOT / "problems" / f"{c}.yaml") for c in CASES}
    fns = {c: p.functions["evaluate"] for c, p in problems.items()}

    # ---- compile and load times --------------------------------------------------------------
    compiled, comp_rows = {}, []
    for c, fn in fns.items():
        builds = [compile_function(fn, cache=cache, force=True)[1].build_s for _ in range(3)]
        loads = []
        for _ in range(5):
            t0 = time.perf_counter()
            blocks, lib = compile_function(fn, cache=cache)
            loads.append((time.perf_counter() - t0, lib.load_s))
            assert not lib.built
        compiled[c] = (blocks, lib)
        comp_rows.append((c, min(builds), max(builds), min(x[0] for x in loads), min(x[1] for x in loads),
                          lib.path.stat().st_size))

    def callers(c):
        p, fn = problems[c], fns[c]
        blocks, lib = compiled[c]
        ext1 = blocks[0]
        # the problem's parameters, where its evaluate Function takes them
        extra = {"p": p.param_values} if "p" in fn.name_in() and hasattr(p, "param_values") else {}

        def on_designs(caller):
            return lambda D: caller(design=D, **extra)

        # (a): evaluate_batch as it was before fastcall (kept as evaluate_batch_mapped once
        # problem/types.py calls fastcall), else evaluate_batch itself
        base = getattr(p, "evaluate_batch_mapped", None) or p.evaluate_batch
        out = {"(a) evaluate_batch (mapped call, DM to numpy)": base}
        if base != p.evaluate_batch:
            out["evaluate_batch today (through fastcall)"] = p.evaluate_batch
        out.update({
            "(b) buffers, serial": on_designs(BatchCaller(fn, thread_min=NEVER)),
            "(b) buffers, threads": on_designs(BatchCaller(fn, thread_min=0)),
            "(c) compiled, serial": on_designs(BatchCaller(fn, blocks=blocks, library=lib, thread_min=NEVER)),
            "(c) compiled, threads": on_designs(BatchCaller(fn, blocks=blocks, library=lib, thread_min=0)),
            "(c) compiled, default": on_designs(BatchCaller(fn, blocks=blocks, library=lib)),
            "map outside, serial": on_designs(BatchCaller(fn, blocks=(ext1, ext1.map(BLOCK)), library=lib,
                                                          thread_min=NEVER)),
            "map outside, threads": on_designs(BatchCaller(fn, blocks=(ext1, ext1.map(BLOCK)), library=lib,
                                                           thread_min=0)),
        })
        return out

    # ---- bit identity ------------------------------------------------------------------------
    ident_rows = []
    for i, c in enumerate(CASES):
        D = random_designs(problems[c], 100_000, seed=100 + i)
        cs = callers(c)
        base = cs[BASE](D)
        row = [c, ", ".join(sorted(set(base) & set(cs["(b) buffers, serial"](D[:1]))))]
        for name in IDENT:
            if name in cs:
                ok, _ = same_bits(cs[name](D), base)
                row.append("identical" if ok else "DIFFERENT")
            else:
                row.append("-")
        ident_rows.append(row)

    # ---- throughput --------------------------------------------------------------------------
    rates = {}  # (case, n, method) -> best poses/s
    for i, c in enumerate(CASES):
        cs = callers(c)
        data = {n: random_designs(problems[c], n, seed=n + i) for n in SIZES}
        for n, D in data.items():
            for f in cs.values():
                f(D)  # warm-up: maps (evaluate_batch's lru-cached one too) and buffers built
        for _ in range(args.reps):
            for n, D in data.items():
                for name, f in cs.items():
                    r = best_rate(f, D)
                    rates[c, n, name] = max(rates.get((c, n, name), 0.0), r)

    # ---- thread threshold --------------------------------------------------------------------
    thr_sizes = (128, 256, 512, 1024, 2048, 4096, 16384)
    thr = {}
    c = CASES[0]
    cs = callers(c)
    pick = ("(b) buffers, serial", "(b) buffers, threads", "(c) compiled, serial", "(c) compiled, threads")
    data = {n: random_designs(problems[c], n, seed=7 * n) for n in thr_sizes}
    for _ in range(args.reps):
        for n, D in data.items():
            for name in pick:
                thr[n, name] = max(thr.get((n, name), 0.0), best_rate(cs[name], D))
    up1 = _uptime()

    # ---- report ------------------------------------------------------------------------------
    cc = fastcall.compiler()
    say("# Batch evaluation: evaluate_batch vs buffers vs compiled (posture_opt.numerics.fastcall)")
    say()
    say(f"`python benchmarks/bench_fastcall.py`, {time.strftime('%Y-%m-%d %H:%M')}. Machine: {cpu_model()}, "
        f"{os.cpu_count()} cores ({fastcall.default_threads()} threads used), Python {platform.python_version()}, "
        f"CasADi {__import__('casadi').__version__}, numpy {np.__version__}, compiler "
        f"`{' '.join(cc) if cc else 'none'}` ({fastcall._compiler_id(tuple(cc)).splitlines()[1] if cc else '-'}), "
        f"flags `{' '.join(fastcall.FLAGS)}`.")
    say(f"`uptime` at start: `{up0}`; at end: `{up1}`. The machine is shared with other test runs: numbers "
        f"are the best of {args.reps} interleaved repetitions, each a loop of calls lasting ~50 ms.")
    say()
    say("Methods: (a) `PostureProblem.evaluate_batch` before fastcall (`evaluate_batch_mapped` where "
        "problem/types.py keeps it: one `fn.map(N)` call, cached per N, DM outputs converted with `np.array`; "
        "thread map from 256 poses); *evaluate_batch today*: problem/types.py's own, where it calls fastcall; "
        "(b) `BatchCaller(fn)`: the same interpreted Function through `Function.buffer()`, blocks of "
        f"{BLOCK}; (c) `compiled_batch(fn)`: the `ca.cse`'d Function and its {BLOCK}-point map compiled to "
        "C. *serial* / *threads*: CasADi's thread map over blocks never / always (from 2 blocks); "
        f"*default*: threads from {fastcall.THREAD_MIN} poses. Map outside: the compiled one-point "
        "Function mapped by CasADi (CasADi's loop calls the library per pose) instead of the C loop.")
    say()
    for c in CASES:
        say(f"## {c}: poses/s (best of {args.reps})")
        say()
        say("| method | " + " | ".join(f"{n:,} poses" for n in SIZES) + " | x (a) at 10^5 |")
        say("|---|" + "---:|" * (len(SIZES) + 1))
        base = rates[c, SIZES[-1], BASE]
        for name in callers(c):
            cells = [f"{rates[c, n, name] / 1e3:,.0f} k" for n in SIZES]
            say(f"| {name} | " + " | ".join(cells) + f" | {rates[c, SIZES[-1], name] / base:.1f} |")
        say()
    say("## Bit identity on 10^5 random designs per case")
    say()
    say("Against (a), every output they share (NaN positions equal, every other value the same 64 bits):")
    say()
    say("| case | outputs | " + " | ".join(IDENT) + " |")
    say("|---|---|" + "---|" * len(IDENT))
    for row in ident_rows:
        say("| " + " | ".join(row) + " |")
    say()
    say("(tests/test_fastcall.py also checks designs with NaN and infinite components: NaN positions agree; "
        "the sign bit of some NaNs may differ between compiled and interpreted code.)")
    say()
    say("## Compile and cache-load time")
    say()
    say("| case | build (codegen + cc), min / max of 3 [s] | cached: `compile_function` total [ms] "
        "| of which verify + load [ms] | library [kB] |")
    say("|---|---:|---:|---:|---:|")
    for c_, bmin, bmax, tot, load, size in comp_rows:
        say(f"| {c_} | {bmin:.2f} / {bmax:.2f} | {tot * 1e3:.1f} | {load * 1e3:.2f} | {size / 1024:.0f} |")
    say()
    say("The cached total includes `ca.cse`, code generation and the key's SHA-256 (run once per Function per "
        "process: `compiled_batch` keeps its callers); verify + load is the library's SHA-256 against its "
        "manifest and `ca.external` of the two Functions.")
    say()
    say(f"## Thread threshold ({CASES[0]}): poses/s, serial vs CasADi thread map over blocks")
    say()
    say("| poses | " + " | ".join(pick) + " |")
    say("|---:|" + "---:|" * len(pick))
    for n in thr_sizes:
        say(f"| {n:,} | " + " | ".join(f"{thr[n, name] / 1e3:,.0f} k" for name in pick) + " |")
    say()
    shutil.rmtree(cache, ignore_errors=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
