"""Sweeps: one problem solved over a grid of parameter values, on Dask.

For parameters a_1..a_m with values V_1..V_m (``NAME=START:STOP:N``: N evenly spaced values,
both ends included), the points are the tensor grid V_1 x ... x V_m (C order: the last
parameter fastest), point k's problem is ``problem.with_params(**values_k)`` (the compiled
Functions and NLP shared within a worker) and its answer ``run_profile(problem_k, profile, seed)``.

Execution: Dask's ``distributed`` scheduler, chosen because it runs the same task graph on one
machine (a ``LocalCluster`` of one single-threaded worker process per core, no set-up) or on a
cluster (``scheduler=ADDRESS``, a running ``dask scheduler`` with workers that have
posture-opt installed): a study that outgrows one machine runs unchanged. Each worker loads the
problem and profile files once (cached by path and modification time) and re-uses them for
every point it is given.

Output (``out``): ``points/NNNN.json`` for each point as it completes (written atomically:
values, status, objective, design in file units, violations by group, message, seconds), and
``results.csv`` (one row per finished point, rebuilt from the point files, so it is never half a
row). ``resume=True`` keeps the finished points of an earlier run of the same sweep (same
problem, profile, seed and grid: checked against ``sweep.json``) and solves only the others. A
point whose solve raises is recorded with status ``error`` and the message, and the sweep goes on.
"""

from __future__ import annotations

import csv
import hashlib
import itertools
import json
import math
import os
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import InputError

MAX_POINTS = 100_000


@dataclass(frozen=True)
class SweepParam:
    name: str
    values: tuple[float, ...]


def parse_param(text: str) -> SweepParam:
    """``NAME=START:STOP:N`` (N >= 1 evenly spaced values, both ends) or ``NAME=V1,V2,...``."""
    where = ("command line", "--param")
    if "=" not in text:
        raise InputError(*where, "NAME=START:STOP:N or NAME=V1,V2,...", f"'{text}'")
    name, spec = text.split("=", 1)
    try:
        if ":" in spec:
            start, stop, n = spec.split(":")
            n = int(n)
            if n < 1 or n > MAX_POINTS:
                raise ValueError
            values = tuple(float(x) for x in np.linspace(float(start), float(stop), n))
        else:
            values = tuple(float(x) for x in spec.split(","))
    except ValueError:
        raise InputError(*where, f"NAME=START:STOP:N (N an integer from 1 to {MAX_POINTS}) or NAME=V1,V2,...",
                         f"'{text}'") from None
    if not values or not all(math.isfinite(v) for v in values):
        raise InputError(*where, "finite numbers", f"'{text}'")
    return SweepParam(name.strip(), values)


def grid_points(params: list[SweepParam]) -> list[dict]:
    n = math.prod(len(p.values) for p in params)
    if n > MAX_POINTS:
        raise InputError("command line", "--param", f"at most {MAX_POINTS} points in all", f"{n}")
    return [dict(zip([p.name for p in params], combo)) for combo in itertools.product(*[p.values for p in params])]


@lru_cache(maxsize=8)
def _loaded(problem_path: str, profile_path: str, _stamp: tuple):
    from ..backends.registry import load_profile
    from ..problem.build import load_problem

    return load_problem(problem_path), load_profile(profile_path)


def solve_point(problem_path: str, profile_path: str, values: dict, seed: int) -> dict:
    """One point (runs in a worker): the problem with ``values``, solved; never raises."""
    t0 = time.perf_counter()
    row = {"values": dict(values), "status": "error", "objective": None, "design": None, "violations": None,
           "message": "", "certified": False}
    try:
        stamp = (os.path.getmtime(problem_path), os.path.getmtime(profile_path))
        problem, profile = _loaded(problem_path, profile_path, stamp)
        from ..solving.runner import run_profile

        r = run_profile(problem.with_params(**values), profile, seed)
        from ..problem.views import metrics_dict

        row.update(status=r.status, objective=r.objective_value, design=r.design_file_units,
                   violations=r.violations, message=r.message, certified=r.certified,
                   metrics=metrics_dict(r.metrics) if r.metrics is not None else None)
    except Exception as exc:  # noqa: BLE001 - a failing point is recorded, not fatal
        row["message"] = f"{type(exc).__name__}: {exc}"
    row["seconds"] = time.perf_counter() - t0
    return row


def sweep_id(problem_path, profile_path, seed, params) -> str:
    h = hashlib.sha256()
    for part in (Path(problem_path).read_bytes(), Path(profile_path).read_bytes(), repr(seed).encode(),
                 repr([(p.name, p.values) for p in params]).encode()):
        h.update(part)
    return h.hexdigest()[:16]


def _write_json(path: Path, data) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def _finite(x):
    return x if x is None or not isinstance(x, float) or math.isfinite(x) else None


def _clean(row: dict) -> dict:
    out = dict(row)
    out["objective"] = _finite(out.get("objective"))
    for key in ("violations", "metrics"):
        if out.get(key):
            out[key] = {k: _finite(v) for k, v in out[key].items()}
    return out


def finished_points(out: Path) -> dict[int, dict]:
    done = {}
    for f in sorted((out / "points").glob("[0-9]*.json")):
        try:
            done[int(f.stem)] = json.loads(f.read_text(encoding="utf-8"))
        except (ValueError, OSError):  # a torn file of an interrupted write: solved again
            continue
    return done


def write_csv(out: Path, names: list[str], done: dict[int, dict]) -> None:
    design_keys = sorted({k for r in done.values() for k in (r.get("design") or {})})
    tmp = out / ".results.csv.tmp"
    with tmp.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["point", *names, "status", "objective", *design_keys, "seconds", "message"])
        for k in sorted(done):
            r = done[k]
            d = r.get("design") or {}
            w.writerow([k, *[r["values"][n] for n in names], r["status"], r.get("objective"),
                        *[d.get(x) for x in design_keys], f"{r.get('seconds', 0):.3f}", r.get("message", "")])
    os.replace(tmp, out / "results.csv")


def run_sweep(problem_path, profile_path, params: list[SweepParam], out, seed: int = 0, scheduler: str | None = None,
              workers: int | None = None, resume: bool = False, progress=None) -> dict:
    """Solve every point not finished yet; returns {point index: row}. ``progress(done, total)``
    is called as points complete."""
    from ..problem.build import load_problem

    out = Path(out)
    problem = load_problem(problem_path)  # bad input fails here, before any worker starts
    known = {p.name for p in problem.params}
    for p in params:
        if p.name not in known:
            names = ", ".join(sorted(known)) or "none"
            raise InputError("command line", "--param", f"a parameter of {problem.name} ({names})", f"'{p.name}'")
    from ..backends.registry import load_profile, profile_path as resolve

    profile_path = resolve(profile_path)
    load_profile(profile_path)
    points = grid_points(params)
    sid = sweep_id(problem_path, profile_path, seed, params)
    (out / "points").mkdir(parents=True, exist_ok=True)
    meta = {"id": sid, "problem": str(problem_path), "profile": str(profile_path), "seed": seed,
            "params": {p.name: list(p.values) for p in params}, "points": len(points),
            "objective": (f"{problem.objective.name} [{problem.objective.unit}]" if problem.objective else None)}
    meta_path = out / "sweep.json"
    done = finished_points(out)
    if done:
        old = json.loads(meta_path.read_text(encoding="utf-8")) if meta_path.exists() else {}
        if not resume or old.get("id") != sid:
            why = ("--resume to continue it" if old.get("id") == sid
                   else "another sweep (problem, profile, seed or grid)")
            raise InputError("command line", "--out", "an empty folder or the folder of this sweep with --resume",
                             f"{out} holds {len(done)} finished points of {why}")
    _write_json(meta_path, meta)
    names = [p.name for p in params]
    todo = [k for k in range(len(points)) if k not in done]
    if progress:
        progress(len(done), len(points))
    if todo:
        _run_on_dask(problem_path, profile_path, points, todo, seed, scheduler, workers, out, done, names, progress)
    write_csv(out, names, done)
    return done


def _run_on_dask(problem_path, profile_path, points, todo, seed, scheduler, workers, out, done, names, progress):
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler is None:
        n = workers or os.cpu_count() or 1
        # one thread per worker process, in CasADi's batch evaluation too (POSTURE_OPT_THREADS): the
        # processes already share the cores; Dask's default MALLOC_TRIM_THRESHOLD_ for workers slows
        # the many small allocations of the statics programs, so the workers keep glibc's
        import dask

        with dask.config.set({"distributed.nanny.pre-spawn-environ": {"POSTURE_OPT_THREADS": "1",
                                                                       "OMP_NUM_THREADS": "1"}}):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = {client.submit(solve_point, str(Path(problem_path).resolve()), str(Path(profile_path).resolve()),
                                 points[k], seed, key=f"point-{k}-{os.getpid()}", pure=False): k for k in todo}
        for fut in as_completed(futures):
            k = futures[fut]
            row = _clean(fut.result())
            _write_json(out / "points" / f"{k:05d}.json", row)
            done[k] = row
            write_csv(out, names, done)
            if progress:
                progress(len(done), len(points))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
