"""``posture-opt sweep PROBLEM --solver PROFILE --param NAME=START:STOP:N [--param ...] --out DIR
[--scheduler ADDRESS] [--workers N] [--resume] [--seed N]``.

Solves the problem at every point of the grid of parameter values (posture_opt/sweep.py) on
Dask: a local cluster of one worker process per core by default, or the Dask scheduler at
ADDRESS. Each point is written as it completes (DIR/points/*.json, DIR/results.csv); an
interrupted sweep continues with ``--resume`` (finished points are not solved again); a failing
point is recorded, not fatal. At the end DIR/report.md and the maps (DIR/maps.png, .svg) draw
the objective over the first two parameters, infeasible points marked. Exit 0 when some point
is feasible, 3 when none is, 2 for bad input, 130 when interrupted.
"""

from __future__ import annotations

import sys


def register(sub) -> None:
    p = sub.add_parser("sweep", help="solve a problem over a grid of parameter values (Dask)")
    p.add_argument("problem", help="problem YAML file with a params: block")
    p.add_argument("--solver", required=True, metavar="PROFILE", help="solver profile YAML or shipped name")
    p.add_argument("--param", action="append", required=True, metavar="NAME=START:STOP:N",
                   help="a parameter and its values (repeat for each swept parameter)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (points, results.csv, report)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler (default: a local cluster)")
    p.add_argument("--workers", type=int, help="local cluster worker processes (default: all cores)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep in DIR")
    p.add_argument("--seed", type=int, default=0, help="random seed of every point's solve (default 0)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import InputError
    from ..study.sweep_run import parse_param, run_sweep

    if args.workers is not None and args.workers < 1:
        raise InputError("command line", "--workers", "an integer >= 1", str(args.workers))
    params = [parse_param(t) for t in args.param]
    names = [p.name for p in params]
    if len(set(names)) != len(names):
        raise InputError("command line", "--param", "each parameter once", ", ".join(names))
    bar = _Progress()
    try:
        done = run_sweep(args.problem, args.solver, params, args.out, args.seed, args.scheduler, args.workers,
                         args.resume, bar.update)
    finally:
        bar.close()
    from ..report.sweep_maps import write_sweep_report

    import json
    from pathlib import Path

    meta = json.loads((Path(args.out) / "sweep.json").read_text(encoding="utf-8"))
    write_sweep_report(args.out, params, done, meta.get("objective"))
    ok = sum(r["status"] in ("optimal", "feasible") for r in done.values())
    err = sum(r["status"] == "error" for r in done.values())
    print(f"sweep: {len(done)} points, {ok} feasible, {err} failed; results in {args.out}/results.csv, "
          f"maps in {args.out}/report.md")
    return 0 if ok else 3


class _Progress:
    """tqdm's bar on stderr (a terminal only): the library is well kept and handles widths, rates."""

    def __init__(self):
        self.bar = None

    def update(self, done: int, total: int) -> None:
        if not sys.stderr.isatty():
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=done, unit="point", file=sys.stderr)
        else:
            self.bar.n = done
            self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
