"""``posture-opt reproduce [--out reports/paper] [--seed N]``: the whole paper in one command.

The three cases (problems/paper-case1..3.yaml) with the solver profiles sga-paper, ga-tuned,
ipopt and grid (solvers/*.yaml); one comparison report per case in OUT/case1..3, the case-3
trajectory to its optimum in OUT/case3/trajectory, and OUT/index.md + index.html linking and
summarizing them beside the paper's Tables 6-8, and the same trajectory through one via point
(the line's midpoint lifted by study/trajectories.py's VIA_LIFT_M: a curve of the paper's eq. 9) in
OUT/case3/trajectory-via. OUT/results.json holds what the index says beyond the cases' own
results.json (``posture-opt render OUT/results.json --out DIR`` renders it all again, solving nothing).
Cases run in parallel processes (--jobs N: this one and N - 1 workers, forked on Linux with the
inputs loaded, one batch thread each), the costliest in the workers (split_jobs); the reports depend
neither on the order nor on --jobs. Figures are PNG only unless ``--formats png,svg`` (posture_opt/plotting/save.py says
why). stderr gets one whole line per finished case (its solvers' statuses and times), written by
this process alone, so parallel cases never interleave.
OUT is replaced atomically and checked before any solving. Exit 0 when every case has a feasible
answer, 3 otherwise, 2 for bad input.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

from ..errors import InputError
from .compare import add_formats_option, figure_formats, load_inputs

# report/ and the study (casadi, cvxpy, matplotlib) are imported inside the functions, so that
# ``posture-opt --help`` does not load them.

CASES = ("case1", "case2", "case3")
PROFILES = ("sga-paper", "ga-tuned", "cmaes", "ipopt", "grid")
TRAJECTORY_CASE = "case3"
# the cases by their cost, the costliest first: measured at seed 0 (2026-12, one process, s of CPU,
# before the via trajectory lost its joints figure and GIF and the PNGs their second layout pass):
# case 3 8.2 (solving 1.8, its report's figures and two trajectories' figures 4.1, two GIFs 1.1),
# case 1 3.6 (solving 1.2, figures 1.8), case 2 3.2 (0.9, 1.8). Under --jobs 2, case 3 runs in the
# (forked) worker while cases 1 and 2 follow each other in this process (split_jobs).
COST_ORDER = ("case3", "case1", "case2")


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="all three paper cases with every solver: reports, index, trajectory")
    p.add_argument("--out", default="reports/paper", metavar="DIR", help="output folder (default reports/paper)")
    p.add_argument("--seed", type=int, default=0, help="random seed for every solver (default 0)")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="cases solved in parallel processes (default: one per case, at most the CPU count)")
    p.add_argument("--root", default=None, metavar="DIR",
                   help="folder holding problems/ and solvers/ (default: the current folder if it has them, "
                        "else the shipped ones)")
    add_formats_option(p)
    p.set_defaults(func=run)


def find_root(root) -> Path:
    if root is not None:
        return Path(root)
    from ..config.shipped import data_root

    cwd = Path.cwd()
    if (cwd / "problems").is_dir() and (cwd / "solvers").is_dir():
        return cwd
    root = data_root()
    if root is None:
        raise InputError("command line", "--root", "a folder holding problems/ and solvers/ (the package's own "
                         "data is missing: reinstall posture-opt)", "none given, none shipped")
    return root


def inputs(root: Path):
    """[(case name, problem, profiles, problem path)], every missing or bad file an InputError."""
    out = []
    solver_paths = [root / "solvers" / f"{s}.yaml" for s in PROFILES]
    for case in CASES:
        path = root / "problems" / f"paper-{case}.yaml"
        for f in [path] + solver_paths:
            if not f.is_file():
                raise InputError(str(f), "", "an existing file (reproduce needs problems/paper-case1..3.yaml and "
                                 f"solvers/{{{','.join(PROFILES)}}}.yaml)", "no such file")
        problem, profiles = load_inputs(path, solver_paths)
        out.append((case, problem, profiles, path))
    return out


def run_case(case: str, problem, profiles, seed, folder: Path):
    """Solve one case, write its trajectories (case 3) and its report into folder.

    Returns (results, wall time [s]): plain data, cheap to send back from a worker process; the
    index reads each case's Comparison back from its results.json (report/index.py).
    """
    from ..report.case import write_case_report
    from ..study.run import run_comparison

    c = run_comparison(problem, profiles, seed)
    if case == TRAJECTORY_CASE:
        c = replace(c, trajectories=case_trajectories(problem, c.best, folder))
    write_case_report(c, folder)
    return c.results, c.wall_time_s


def case_trajectories(problem, best, folder: Path) -> tuple[dict, ...]:
    """The case-3 trajectories to the optimum ``best`` (a Result or None): planned (study/trajectories.py),
    written into folder/trajectory and folder/trajectory-via (report/trajectory.py); their records.
    Never raises: a failure is a record with its note, and no half-written folder stays."""
    from ..report.tables import design_fmt
    from ..study import trajectories as plan

    if best is None:
        return (plan.failed("straight", "No trajectory: no solver found a feasible posture for case 3.", folder=False),)
    target = best.design
    label = f"the optimum of `{best.solver}` (" + ", ".join(
        f"{v.name} = {design_fmt(v, x)} {v.unit}" for v, x in zip(problem.design, target)) + ")"
    straight = _written("straight", folder, "Trajectory failed",
                        lambda out: _straight(problem, target, label, out))
    return straight, via_trajectory(problem, target, folder)


def via_trajectory(problem, target, folder: Path) -> dict:
    """The trajectory to ``target`` through the via point (study/trajectories.py), written into
    folder/trajectory-via; its record (a failure's record on any failure)."""
    return _written("via", folder, "Trajectory through a via point failed", lambda out: _via(problem, target, out))


def _straight(problem, target, label, out):
    from ..report.trajectory_section import write_straight
    from ..study import trajectories as plan

    traj = plan.straight(problem, target)
    return plan.record("straight", problem, traj, write_straight(out, problem, traj, target), target_label=label)


def _via(problem, target, out):
    from ..report.trajectory_section import write_via
    from ..study import trajectories as plan

    via = plan.via_point(problem, target)
    traj = plan.through_via(problem, target, via)
    return plan.record("via", problem, traj, write_via(out, problem, traj, target), via=via)


def _written(kind: str, folder: Path, what: str, write) -> dict:
    """write(out) for the kind's folder, or on any failure the failure's record (the folder removed)."""
    import shutil

    from ..study import trajectories as plan

    out = Path(folder) / plan.FOLDERS[kind]
    try:
        return write(out)
    except Exception as exc:  # reported in the report, never a lost report
        shutil.rmtree(out, ignore_errors=True)
        return plan.failed(kind, f"{what}: {type(exc).__name__}: {exc}")


def _case_line(case: str, results, wall_s: float, n_done: int, n_all: int) -> str:
    """One line for a finished case: its solvers' statuses and times."""
    solvers = ", ".join(f"{r.solver} {r.status} {r.wall_time_s:.1f} s" for r in results)
    return f"[{n_done}/{n_all}] {case} done in {wall_s:.1f} s: {solvers}"


class _CaseProgress:
    """Prints one whole line per finished case to stderr (the only writer: workers print nothing)."""

    def __init__(self, n_all: int):
        self.n_all, self.n_done = n_all, 0
        self._lock = threading.Lock()  # the pool's result thread and this process's own case

    def __call__(self, case: str, done) -> None:
        results, wall = done
        with self._lock:
            self.n_done += 1
            sys.stderr.write(_case_line(case, results, wall, self.n_done, self.n_all) + "\n")
            sys.stderr.flush()


# case -> (problem, profiles) of this run, set before the worker processes are forked: a forked
# worker starts with the imports done and the inputs loaded (a spawned one loads them from the paths)
_LOADED: dict = {}
# the start method of the workers: fork where it is safe (Linux: the pool is forked before any thread of
# this process starts; CasADi's thread map joins its threads within each call), else spawn
START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"


def _run_case_in_worker(case, problem_path, solver_paths, seed, folder):
    problem, profiles = _LOADED[case] if case in _LOADED else load_inputs(problem_path, solver_paths)
    return run_case(case, problem, profiles, seed, Path(folder))


def _init_worker(formats) -> None:
    """A worker process starts with the library's figure formats: this run's, for every case it solves."""
    from ..plotting.save import set_formats

    set_formats(formats)


def by_cost(jobs_in) -> list:
    """The jobs in COST_ORDER (cases it does not name last, in their order)."""
    rank = {case: k for k, case in enumerate(COST_ORDER)}
    return sorted(jobs_in, key=lambda job: rank.get(job[0], len(rank)))


def split_jobs(jobs_in, jobs: int) -> tuple[list, list]:
    """(the workers' jobs, this process's jobs) for ``jobs`` processes: jobs - 1 worker processes
    (at most one per case but this process's) take the costliest cases, one each, in COST_ORDER;
    this process takes the rest, one after the other. With forked workers (START_METHOD) every
    process starts at once with everything loaded, so the costliest case alone on one core and
    cases 1 and 2 after each other on the other end at about the same time (COST_ORDER's costs;
    a spawned worker would first spend ~2 s on its imports)."""
    order = by_cost(jobs_in)
    n_workers = max(0, min(jobs - 1, len(order) - 1))
    return order[:n_workers], order[n_workers:]


def run_all(jobs_in, seed, folder: Path, jobs: int):
    """Every case: in this process when jobs == 1; else jobs - 1 worker processes take the
    costliest cases and this process the others (split_jobs). Returns what run_case returned
    for each case, in the order of jobs_in."""
    from ..plotting.save import current_formats

    report = _CaseProgress(len(jobs_in))
    to_workers, own = split_jobs(jobs_in, jobs)
    if not to_workers:
        done = {}
        for case, problem, profiles, _ in own:
            done[case] = run_case(case, problem, profiles, seed, folder / case)
            report(case, done[case])
        return [done[case] for case, *_ in jobs_in]

    def task(job):
        case, problem, profiles, _ = job
        return case, str(problem.path), [str(p.path) for p in profiles], seed, str(folder / case)

    _LOADED.update({case: (problem, profiles) for case, problem, profiles, _ in jobs_in})
    try:
        pool = multiprocessing.get_context(START_METHOD).Pool(processes=len(to_workers), initializer=_init_worker,
                                                             initargs=(current_formats(),))
    except BaseException:
        _LOADED.clear()
        raise
    try:
        # the callbacks run in the pool's result thread, this process's cases in this thread:
        # _CaseProgress writes one whole line at a time under its lock
        pending = {job[0]: pool.apply_async(_run_case_in_worker, task(job),
                                            callback=lambda done, case=job[0]: report(case, done))
                   for job in to_workers}
        done = {}
        for job in own:
            done[job[0]] = _run_case_in_worker(*task(job))  # the workers' code, so that a case runs one way
            report(job[0], done[job[0]])
        done.update((case, r.get()) for case, r in pending.items())
        pool.close()
        return [done[case] for case, *_ in jobs_in]
    except BaseException:
        pool.terminate()  # Ctrl-C or a failure: stop the other cases now, the stage is discarded
        raise
    finally:
        pool.join()
        _LOADED.clear()


@contextmanager
def one_thread_each(jobs: int):
    """With several processes, each evaluates its batches on one thread (POSTURE_OPT_THREADS=1, read by
    fastcall.default_threads when a problem is loaded): the processes already fill the cores, and two
    threads per process on 2 cores only switch. The variable is given back afterwards."""
    if jobs <= 1:
        yield
        return
    saved = os.environ.get("POSTURE_OPT_THREADS")
    os.environ["POSTURE_OPT_THREADS"] = "1"
    try:
        yield
    finally:
        if saved is None:
            os.environ.pop("POSTURE_OPT_THREADS", None)
        else:
            os.environ["POSTURE_OPT_THREADS"] = saved


def run(args) -> int:
    from ..report.atomic import atomic_dir, prepare_stage
    from ..report.case import terminal_table
    from ..report.index import index_results, write_index
    from ..report.statics_section import terminal_text as statics_text

    t0 = time.perf_counter()
    jobs = getattr(args, "jobs", None)
    if jobs is not None and jobs < 1:
        raise InputError("command line", "--jobs", "a positive number of processes", str(jobs))
    formats = figure_formats(args)  # a bad --formats fails here, before any solving
    if jobs is None:
        jobs = min(len(CASES), os.cpu_count() or 1)
    with one_thread_each(jobs):
        jobs_in = inputs(find_root(args.root))  # the problems' batch callers take their threads here
        stage = prepare_stage(args.out)  # an unwritable OUT fails here, before any solving
        with formats, atomic_dir(args.out, stage) as folder:
            done = run_all(jobs_in, args.seed, folder, jobs)
            cases = [(case, read_case(folder / case, problem)) for case, problem, _, _ in jobs_in]
            timings = {"wall_time_s": time.perf_counter() - t0, "processes": jobs,
                       "cases": {case: {"solvers_wall_time_s": wall} for (case, *_), (_, wall) in zip(jobs_in, done)}}
            write_index(folder, index_results(args.seed, [case for case, *_ in jobs_in], args.out), cases, timings)
    wall = time.perf_counter() - t0
    for (case, c), (results, _) in zip(cases, done):
        c = replace(c, results=tuple(results))  # the solves' own Results: the terminal table shows their times
        print(f"\n{case}: {c.problem.name}, {c.problem.objective.sense} {c.problem.objective.name}, "
              f"F initial {c.F_initial:.6f}" + (f", paper's GA {c.paper.F_paper:.6f}" if c.paper and c.paper.F_paper
                                               is not None else ""))
        print(terminal_table(c))
        print(statics_text(c))
    print(f"\nreproduce: {len(cases)} cases in {wall:.1f} s ({jobs} processes); index in {args.out}/index.html")
    return 0 if all(c.best is not None for _, c in cases) else 3


def read_case(folder: Path, problem):
    """A case's Comparison from the results.json it wrote (study/results_file.py)."""
    import json

    from ..study.results_file import comparison_from_json

    return comparison_from_json(json.loads((Path(folder) / "results.json").read_text(encoding="utf-8")), problem)
