"""Fast batch evaluation of any :class:`casadi.Function`: zero-copy buffers, optionally compiled C.

Contract. For a Function f with inputs x_i (k_i = nnz_in(i) nonzeros) and outputs y_j
(m_j = nnz_out(j)), and a batch of N points given as arrays X_i of shape (N, k_i),

    Y_j[n, :] = nonzeros of y_j(X_0[n], X_1[n], ...), column-major in f's sparsity   (N, m_j)

bit for bit what ``np.array(f.map(N).call(...)[name]).T`` gives for column outputs, NaNs and the
signs of zeros included (a structurally sparse output is densified, an r x c one comes back as
(N, r*c), its column-major vec). No DM is built: an (N, k) C-order float64 array is, byte for
byte, the k x N column-major argument of the mapped Function, so ``Function.buffer()`` binds the
numpy memory itself (``set_arg``/``set_res``) and CasADi writes straight into the result arrays.

Plan of a call: N = q*B + r with the block B = 64. Whole blocks go through a map over
q <= 256 blocks of the B-mapped Function (CasADi's "thread" map over the blocks once a call has
THREAD_MIN rows or more, serial below: spawning threads costs more than it saves on small
batches); the rest r < B through maps of the one-point Function over 32, 16, ..., 1 points
given by r's bits. Every point is
evaluated alone by the same code whichever route it takes, so results do not depend on N, the
blocking or the threads. The Functions used are a bounded set, built once per caller: building
``f.map(N)`` costs ~3 us per point in CasADi, more than evaluating it.

Compiled path (:func:`compiled_batch`): C of a ``ca.cse``'d copy of f and of its map over B
points (the loop over a block is C; threads stay CasADi's, over blocks), compiled by
the system C compiler with ``-O3 -march=native -ffp-contract=off`` (no FMA contraction: it would
change results by up to ~1e-12) and loaded with ``ca.external``. ``fmax``/``fmin`` are defined in
the C to choose as CasADi's interpreter does (glibc's ``fmax(0.0, -0.0)`` is -0.0, CasADi's +0.0).
Libraries are cached in ``$POSTURE_OPT_CACHE`` (default ``~/.cache/posture-opt/jit``) under a
SHA-256 of the C source, the compiler's identity, the flags, the CPU (``-march=native``) and the
CasADi version, each beside a manifest with the library's own SHA-256: a truncated or altered
library is rebuilt. Builds take a per-entry lock, compile to a unique temporary name and publish
by atomic rename, so concurrent processes never see a half-written library. With no C compiler,
or ``POSTURE_OPT_JIT=0``, or a failed build, the interpreted path runs, with one line on stderr
per process.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import casadi as ca
import numpy as np

try:
    import fcntl
except ImportError:  # no advisory locks: unique temporary names and atomic renames still hold
    fcntl = None

BLOCK = 64  # points per block (a power of 2): the C loop of the compiled map
MAX_BLOCKS = 256  # blocks per call of the outer map (16384 points)
THREAD_MIN = 1024  # rows from which a call uses CasADi's thread map (benchmarks/bench_fastcall.py)
FLAGS = ("-O3", "-march=native", "-ffp-contract=off", "-fPIC", "-shared")
CACHE_FORMAT = "posture-opt-fastcall-1"  # bump when the generated code or manifest changes

# CasADi's interpreter picks the first argument on ties and ignores a NaN beside a number
# (both NaN: the second); glibc's fmax/fmin return the second argument on ties (+0.0 vs -0.0).
_FMAX_C = "  return x != x ? y : (y != y ? x : (x >= y ? x : y));"
_FMIN_C = "  return x != x ? y : (y != y ? x : (x <= y ? x : y));"


def default_threads() -> int:
    """The cores this process may use (at most 8), or ``POSTURE_OPT_THREADS`` where set (a sweep's
    worker processes take 1 each: the cores are already split between them)."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:
        n = os.cpu_count() or 1
    try:
        n = int(os.environ.get("POSTURE_OPT_THREADS", n))
    except ValueError:
        pass
    return max(1, min(n, 8))


class BatchCaller:
    """Evaluate ``fn`` on batches of points through zero-copy buffers.

    ``caller(X)`` (one input), ``caller(X0, X1, ...)`` (positional) or ``caller(name=X, ...)`` /
    ``caller({name: X})``: each X is (N, nnz_in) (a 1-D row, or a single row, is broadcast to
    N); inputs left out take their default. Returns ``{output name: (N, nnz_out) array}``.
    ``blocks`` (internal): the (one-point, BLOCK-point) Functions to evaluate with, ``fn`` and
    ``fn.map(BLOCK)`` unless given (the compiled ones). One call at a time per caller (a lock
    serializes a caller shared between threads).
    """

    def __init__(self, fn: ca.Function, *, threads: int | None = None, thread_min: int = THREAD_MIN,
                 blocks: list | None = None, library: "JitLibrary | None" = None):
        self.fn = fn
        self.threads = default_threads() if threads is None else max(1, int(threads))
        self.thread_min = int(thread_min)
        self.library = library
        self._point, self._block = (fn, fn.map(BLOCK)) if blocks is None else blocks
        self.names_in = [fn.name_in(i) for i in range(fn.n_in())]
        self.names_out = [fn.name_out(j) for j in range(fn.n_out())]
        self._sp_in = [fn.sparsity_in(i) for i in range(fn.n_in())]
        self._sp_out = [fn.sparsity_out(j) for j in range(fn.n_out())]
        self._buffers: dict = {}  # Function-route key -> (FunctionBuffer, eval)
        self._lock = threading.Lock()

    @property
    def compiled(self) -> bool:
        return self.library is not None

    def __repr__(self) -> str:
        how = f"compiled {self.library.path.name}" if self.compiled else "interpreted"
        return f"<BatchCaller {self.fn.name()} {how}, {self.threads} threads from {self.thread_min} rows>"

    # ---- inputs ------------------------------------------------------------------------------
    def _inputs(self, args, kwargs):
        if len(args) == 1 and isinstance(args[0], dict) and not kwargs:
            kwargs, args = dict(args[0]), ()
        if len(args) > len(self.names_in):
            raise TypeError(f"{self.fn.name()} takes {len(self.names_in)} inputs, got {len(args)}")
        given = dict(zip(self.names_in, args))
        for k, v in kwargs.items():
            if k not in self.names_in:
                raise TypeError(f"{self.fn.name()} has no input '{k}' (inputs: {self.names_in})")
            if k in given:
                raise TypeError(f"input '{k}' given twice")
            given[k] = v
        rows = []
        for i, name in enumerate(self.names_in):
            sp = self._sp_in[i]
            if name not in given:
                rows.append(None)
                continue
            a = np.asarray(given[name], dtype=float)
            a = a.reshape(1, -1) if a.ndim <= 1 else a
            if a.ndim != 2:
                raise ValueError(f"input '{name}': an (N, {sp.nnz()}) array, got shape {a.shape}")
            if a.shape[1] != sp.nnz():
                if a.shape[1] != sp.numel():
                    raise ValueError(f"input '{name}': rows of {sp.nnz()} values ({sp.size1()}x{sp.size2()}"
                                     f" nonzeros, column-major), got shape {a.shape}")
                a = a[:, sp.find()]  # dense rows of a sparse input: keep its nonzeros
            rows.append(a)
        n = max((a.shape[0] for a in rows if a is not None), default=1)
        out = []
        for i, a in enumerate(rows):
            if a is None:
                a = np.full((1, self._sp_in[i].nnz()), self.fn.default_in(i))
            if a.shape[0] not in (1, n):
                raise ValueError(f"input '{self.names_in[i]}': {a.shape[0]} rows where others have {n}")
            if a.shape[0] != n:
                a = np.broadcast_to(a, (n, a.shape[1]))
            out.append(np.ascontiguousarray(a, dtype=np.float64))  # no copy when already so
        return n, out

    # ---- evaluation --------------------------------------------------------------------------
    def _route(self, key):
        """(FunctionBuffer, eval) for ('p', m): m < BLOCK points; ('q', q, threaded): q blocks."""
        fb = self._buffers.get(key)
        if fb is None:
            if key[0] == "p":
                f = self._point if key[1] == 1 else self._point.map(key[1])
            else:
                f = self._block.map(key[1], "thread", self.threads) if key[2] else self._block.map(key[1])
            fb = self._buffers[key] = f.buffer()
        return fb

    def _run(self, key, start, stop, ins, outs):
        fb, ev = self._route(key)
        for i, a in enumerate(ins):
            fb.set_arg(i, memoryview(a[start:stop]))
        for j, o in enumerate(outs):
            fb.set_res(j, memoryview(o[start:stop]))
        ev()
        if fb.ret() != 0:
            raise RuntimeError(f"{self.fn.name()}: evaluation failed (return code {fb.ret()})")

    def __call__(self, *args, **kwargs) -> dict:
        n, ins = self._inputs(args, kwargs)
        outs = [np.empty((n, sp.nnz())) for sp in self._sp_out]
        with self._lock:
            pos = 0
            while n - pos >= BLOCK:
                q = min((n - pos) // BLOCK, MAX_BLOCKS)
                threaded = self.threads > 1 and q >= 2 and n >= self.thread_min
                self._run(("q", q, threaded), pos, pos + q * BLOCK, ins, outs)
                pos += q * BLOCK
            for j in reversed(range(BLOCK.bit_length() - 1)):
                if (n - pos) >> j & 1:
                    self._run(("p", 2 ** j), pos, pos + 2 ** j, ins, outs)
                    pos += 2 ** j
        result = {}
        for name, sp, o in zip(self.names_out, self._sp_out, outs):
            if sp.nnz() != sp.numel():  # structural zeros: dense, as np.array(DM) gives
                full = np.zeros((n, sp.numel()))
                full[:, sp.find()] = o
                o = full
            result[name] = o
        return result


# ---- compiled path ---------------------------------------------------------------------------
class JitUnavailable(RuntimeError):
    """No compiled library for this Function (no compiler, JIT disabled, build failed)."""


@dataclass(frozen=True)
class JitLibrary:
    path: Path  # the cached shared library
    key: str  # SHA-256 of what the library is built from
    built: bool  # compiled by this call (False: loaded from the cache)
    build_s: float  # code generation + compilation [s] (0 when loaded)
    load_s: float  # verification + ca.external of every block Function [s]


def cache_dir() -> Path:
    env = os.environ.get("POSTURE_OPT_CACHE")
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "posture-opt" / "jit"


def jit_enabled() -> bool:
    return os.environ.get("POSTURE_OPT_JIT", "1").strip().lower() not in ("0", "false", "no", "off")


_notice_lock = threading.Lock()
_noticed = False


def _notice(reason: str) -> None:
    global _noticed
    with _notice_lock:
        if not _noticed:
            _noticed = True
            print(f"posture-opt: {reason}; CasADi Functions run interpreted (slower)", file=sys.stderr)


def compiler() -> list[str] | None:
    """The C compiler command ($CC or cc), or None when there is none on PATH."""
    cmd = shlex.split(os.environ.get("CC") or "cc")
    if not cmd or shutil.which(cmd[0]) is None:
        return None
    return cmd


@lru_cache(maxsize=8)
def _compiler_id(cmd: tuple) -> str:
    r = subprocess.run([*cmd, "--version"], capture_output=True, text=True, timeout=30)
    exe = shutil.which(cmd[0]) or cmd[0]
    return f"{os.path.realpath(exe)}\n{r.stdout.strip()}"


@lru_cache(maxsize=1)
def _cpu_id() -> str:
    """The CPU as -march=native sees it: model and feature flags (a cache may be shared)."""
    keep = ("vendor_id", "model name", "flags", "features", "cpu part", "cpu implementer")
    lines = set()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                k, _, v = line.partition(":")
                if k.strip().lower() in keep:
                    lines.add(f"{k.strip().lower()}:{' '.join(sorted(v.split()))}")
    except OSError:
        pass
    return "\n".join(sorted(lines)) or f"{platform.machine()} {platform.processor()}"


def _cse_copy(fn: ca.Function, name: str) -> ca.Function:
    try:
        x = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()
        y = ca.cse(fn.call(x))
    except RuntimeError as exc:
        raise JitUnavailable(f"{fn.name()} cannot be re-expressed for code generation: {exc}") from None
    return ca.Function(name, x, y, fn.name_in(), fn.name_out())


def _source(fn: ca.Function, base: str) -> str:
    g = _cse_copy(fn, base)
    cg = ca.CodeGenerator(f"{base}.c", {"with_header": False})
    try:
        cg.add(g)
        cg.add(g.map(f"{base}_b{BLOCK}", "serial", BLOCK, [], []))
        src = cg.dump()
    except RuntimeError as exc:
        raise JitUnavailable(f"no C code for {fn.name()}: {str(exc).splitlines()[-1]}") from None
    for libm, ours in (("  return fmax(x, y);", _FMAX_C), ("  return fmin(x, y);", _FMIN_C)):
        if src.count(libm) > 1:
            raise JitUnavailable(f"unexpected generated code ({libm.strip()} {src.count(libm)} times)")
        src = src.replace(libm, ours)
    return src


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _valid(lib: Path, manifest: Path, key: str) -> bool:
    try:
        m = json.loads(manifest.read_text())
        return m.get("key") == key and m.get("size") == lib.stat().st_size and m.get("sha256") == _sha256_file(lib)
    except (OSError, ValueError, AttributeError):
        return False


class _EntryLock:
    def __init__(self, path: Path):
        self.path = path

    def __enter__(self):
        self.fh = open(self.path, "a+")
        if fcntl is not None:
            fcntl.flock(self.fh, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        if fcntl is not None:
            fcntl.flock(self.fh, fcntl.LOCK_UN)
        self.fh.close()


def _build(src: str, cmd: list, flags: tuple, lib: Path, manifest: Path, key: str) -> None:
    folder = lib.parent
    with tempfile.TemporaryDirectory(prefix=".build-", dir=folder) as tmp:
        c_file = Path(tmp) / f"{lib.stem}.c"
        c_file.write_text(src)
        tmp_lib = Path(tmp) / lib.name
        r = subprocess.run([*cmd, *flags, str(c_file), "-o", str(tmp_lib), "-lm"], capture_output=True,
                           text=True, timeout=600)
        if r.returncode != 0 or not tmp_lib.exists():
            first = (r.stderr.strip().splitlines() or ["no output"])[0]
            raise JitUnavailable(f"{' '.join(cmd)} failed ({r.returncode}): {first}")
        info = {"key": key, "size": tmp_lib.stat().st_size, "sha256": _sha256_file(tmp_lib),
                "compiler": _compiler_id(tuple(cmd)).splitlines()[:2], "flags": list(flags),
                "casadi": ca.__version__, "format": CACHE_FORMAT}
        tmp_manifest = Path(tmp) / manifest.name
        tmp_manifest.write_text(json.dumps(info, indent=1))
        # library first: a reader between the renames sees a mismatch and waits on the lock
        os.replace(tmp_lib, lib)
        os.replace(tmp_manifest, manifest)


def compile_function(fn: ca.Function, *, cache: Path | str | None = None, flags: tuple = FLAGS,
                     force: bool = False) -> tuple[list, JitLibrary]:
    """The (one-point, BLOCK-point) Functions of ``fn`` compiled, from the cache or built.

    Raises :class:`JitUnavailable` where there is no compiler or the build fails.
    """
    cmd = compiler()
    if cmd is None:
        raise JitUnavailable(f"no C compiler ({os.environ.get('CC') or 'cc'} not found)")
    t0 = time.perf_counter()
    base = "".join(ch if ch.isalnum() else "_" for ch in fn.name()) or "fn"
    src = _source(fn, base)
    ident = [CACHE_FORMAT, ca.__version__, _compiler_id(tuple(cmd)), " ".join(flags), _cpu_id(),
             platform.machine(), src]
    key = hashlib.sha256("\0".join(ident).encode()).hexdigest()
    folder = Path(cache) if cache is not None else cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"{base}-{key[:32]}"
    lib, manifest = folder / f"{stem}.so", folder / f"{stem}.json"
    built = False
    if force or not _valid(lib, manifest, key):
        with _EntryLock(folder / f"{stem}.lock"):
            if force or not _valid(lib, manifest, key):  # another process may have built it meanwhile
                _build(src, cmd, flags, lib, manifest, key)
                built = True
    t1 = time.perf_counter()
    try:
        blocks = _load(lib, base)
    except RuntimeError:
        if built:
            raise
        with _EntryLock(folder / f"{stem}.lock"):  # verified but not loadable: rebuild once
            _build(src, cmd, flags, lib, manifest, key)
        built = True
        t1 = time.perf_counter()
        blocks = _load(lib, base)
    t2 = time.perf_counter()
    return blocks, JitLibrary(lib, key, built, (t1 - t0) if built else 0.0, t2 - t1)


def _load(lib: Path, base: str) -> list:
    imp = ca.Importer(str(lib), "dll")
    return ca.external(base, imp), ca.external(f"{base}_b{BLOCK}", imp)


def interpreted_batch(fn: ca.Function, **options) -> BatchCaller:
    """``fn`` through buffers, as CasADi interprets it (see :class:`BatchCaller`)."""
    return BatchCaller(fn, **options)


def compiled_batch(fn: ca.Function, *, cache: Path | str | None = None, threads: int | None = None,
                   thread_min: int = THREAD_MIN) -> BatchCaller:
    """``fn`` compiled (cached on disk) and called through buffers; interpreted where JIT is off
    or impossible, with one notice on stderr per process. Check ``caller.compiled``.

    The first call for a Function in a process generates its code and then compiles it
    (~0.3 s) or loads the cached library (~10 ms in all); later calls return the same caller.
    """
    folder = str(Path(cache).expanduser() if cache is not None else cache_dir())
    return _compiled_batch(fn, folder, threads, thread_min, jit_enabled(), os.environ.get("CC"))


@lru_cache(maxsize=64)
def _compiled_batch(fn, cache, threads, thread_min, jit, cc_env) -> BatchCaller:
    if not jit:
        _notice("JIT off (POSTURE_OPT_JIT=0)")
        return BatchCaller(fn, threads=threads, thread_min=thread_min)
    try:
        blocks, library = compile_function(fn, cache=cache)
    except (JitUnavailable, OSError, subprocess.SubprocessError) as exc:  # OSError: cache not writable
        _notice(f"no compiled evaluation: {exc}")
        return BatchCaller(fn, threads=threads, thread_min=thread_min)
    return BatchCaller(fn, threads=threads, thread_min=thread_min, blocks=blocks, library=library)


__all__ = ["BatchCaller", "JitLibrary", "JitUnavailable", "compiled_batch", "interpreted_batch",
           "compile_function", "cache_dir", "jit_enabled", "BLOCK", "THREAD_MIN", "FLAGS"]
