"""``posture-opt reproduce [--out reports/paper] [--seed N]``: the whole paper in one command.

The three cases (problems/paper-case1..3.yaml) with the solver profiles sga-paper, ga-tuned,
ipopt and grid (solvers/*.yaml); one comparison report per case in OUT/case1..3, the case-3
trajectory to its optimum in OUT/case3/trajectory, and OUT/index.md + index.html linking and
summarizing them beside the paper's Tables 6-8, and the same trajectory through one via point
(the line's midpoint lifted by VIA_LIFT_M: a curve of the paper's eq. 9) in OUT/case3/trajectory-via.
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
VIA_LIFT_M = 0.03  # the via point: the straight line's midpoint, Pz raised by this (0.05 m loses the arms' reach)
# the via-point trajectory's figures, those its report section shows: not its joint-angle figure nor a
# GIF (the straight trajectory's are beside it), which no report linked (1.2 s of CPU of reproduce)
VIA_FIGURES = {"snapshots": "Side-view snapshots through the via point.",
               "profile": "Speed and distance along the curve; the via point's time dashed."}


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
    """Solve one case and write its report (and, for case 3, the trajectory) into folder.

    Returns (results, wall time [s], trajectory note, statics): plain data, cheap to send back
    from a worker process; the caller rebuilds the identical Comparison with build_comparison.
    """
    from ..report.case import write_case_report
    from ..report.tables import design_fmt
    from ..report.trajectory_section import write_trajectory
    from ..study.run import run_comparison

    c = run_comparison(problem, profiles, seed)
    extra, note = [], ""
    if case == TRAJECTORY_CASE:
        if c.best is not None:
            label = f"the optimum of `{c.best.solver}` (" + ", ".join(
                f"{v.name} = {design_fmt(v, x)} {v.unit}" for v, x in zip(problem.design, c.best.design)) + ")"
            extra, note = write_trajectory(problem, c.best.design, folder, label)
            via_blocks, via_note = write_via_trajectory(problem, c.best.design, folder)
            extra, note = extra + via_blocks, f"{note} {via_note}"
        else:
            note = "No trajectory: no solver found a feasible posture for case 3."
    write_case_report(c, folder, extra)
    return c.results, c.wall_time_s, note, c.statics


def write_via_trajectory(problem, target_design, folder: Path) -> tuple[list, str]:
    """The trajectory through one via point (the midpoint, lifted) into folder/trajectory-via; (blocks, note).

    Written by the trajectory package's own writers (its CSV, exports, summary, the VIA_FIGURES);
    never raises (a failure becomes the note).
    """
    import shutil

    import numpy as np

    from ..report.doc import Figure, Heading, Para
    from ..report.trajectory_files import write_outputs
    from ..trajectory.plan import plan_trajectory
    from ..trajectory.profiles import DEFAULT_DT_S, make_profile

    start = problem.initial_design
    via = 0.5 * (start + target_design)
    names = [v.name for v in problem.design]
    if "Pz" in names:
        via[names.index("Pz")] += VIA_LIFT_M
    via = np.clip(via, problem.lower, problem.upper)  # a via point within the design bounds, as --via checks
    out = Path(folder) / "trajectory-via"
    heading = Heading("Trajectory through a via point")
    try:
        out.mkdir(parents=True, exist_ok=True)
        traj = plan_trajectory(problem, target_design, make_profile("trapezoid"), DEFAULT_DT_S, start_design=start,
                               via=[via])
        # of the figures only those the report shows (VIA_FIGURES)
        write_outputs(out, problem, traj, start, target_design, stems=tuple(VIA_FIGURES), gif=False)
    except Exception as exc:  # reported, never a lost report
        shutil.rmtree(out, ignore_errors=True)
        note = f"Trajectory through a via point failed: {type(exc).__name__}: {exc}"
        return [heading, Para(note)], note
    k = traj.via_steps[0]
    where = ", ".join(f"{v.name} = {v.to_file_units(x):.4g} {v.unit}" for v, x in zip(problem.design, via))
    bad = sum(1 for s in traj.status if s != "ok")
    jump = float(traj.path.rate_jumps()[0] * traj.ds_dt[k])
    text = (f"The same motion through one via point, the straight line's midpoint lifted by {VIA_LIFT_M:g} m "
            f"({where}): the cubic spline through start, via point and target (one parabola), timed by its arc "
            f"length (the paper's eq. 9), path length {traj.path_length_m:.4f} m; the via point is passed at "
            f"t = {traj.t_s[k]:.3f} s (off by {float(abs(traj.design[k] - via).max()):.1e}, velocity jump "
            f"{jump:.1e}); " + (f"**{bad} step{'s' if bad > 1 else ''} not ok** (marked in the CSV)." if bad
                                else "every step reachable within the torque limits.")
            + " Files: [trajectory.csv](trajectory-via/trajectory.csv), joint states for ROS tools "
              "([joint_states.json](trajectory-via/joint_states.json), "
              "[joint_trajectory.json](trajectory-via/joint_trajectory.json)).")
    blocks = [heading, Para(text)] + [Figure(f"trajectory-via/{stem}", caption) for stem, caption in VIA_FIGURES.items()
                                      if (out / f"{stem}.png").is_file()]  # the figures written
    note = (f"A second case-3 trajectory passes one via point ({where}) at t = {traj.t_s[k]:.2f} s "
            f"({'all steps ok' if not bad else f'{bad} steps not ok'}).")
    return blocks, note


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
        results, wall, _, _ = done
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
    from ..study.comparison import build_comparison
    from ..report.index import write_index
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
            cases = [(case, build_comparison(problem, results, args.seed, wall, statics))
                     for (case, problem, _, _), (results, wall, _, statics) in zip(jobs_in, done)]
            traj_note = " ".join(note for _, _, note, _ in done if note)
            write_index(folder, cases, time.perf_counter() - t0, args.seed, traj_note, jobs)
    wall = time.perf_counter() - t0
    for case, c in cases:
        print(f"\n{case}: {c.problem.name}, {c.problem.objective.sense} {c.problem.objective.name}, "
              f"F initial {c.F_initial:.6f}" + (f", paper's GA {c.paper.F_paper:.6f}" if c.paper and c.paper.F_paper
                                               is not None else ""))
        print(terminal_table(c))
        print(statics_text(c))
    print(f"\nreproduce: {len(cases)} cases in {wall:.1f} s ({jobs} processes); index in {args.out}/index.html")
    return 0 if all(c.best is not None for _, c in cases) else 3
