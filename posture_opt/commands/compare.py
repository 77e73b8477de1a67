"""``posture-opt compare PROBLEM --solver P1 --solver P2 ... --out DIR [--seed N]``.

Runs every solver profile on the problem and writes a comparison report into DIR (report.md,
self-contained report.html, results.json, figures as PNG; ``--formats png,svg`` adds an SVG of
each, see posture_opt/plotting/save.py), atomically: an earlier
report in DIR stays whole if this run fails or is interrupted. DIR is checked before any
solving. Prints the comparison as a table. Exit 0 when some solver found a feasible posture,
3 when none did (the report is still written), 2 for bad input.
"""

from __future__ import annotations

import sys

from ..errors import InputError

# The numerical packages (casadi, cvxpy, matplotlib) are imported inside the functions that use
# them, so that ``posture-opt --help`` does not load them.


def register(sub) -> None:
    p = sub.add_parser("compare", help="run several solver profiles on a problem and write a comparison report")
    p.add_argument("problem", help="problem YAML file")
    p.add_argument("--solver", action="append", required=True, metavar="PROFILE",
                   help="solver profile YAML (repeat for each solver)")
    p.add_argument("--out", required=True, metavar="DIR", help="report folder (replaced as a whole)")
    p.add_argument("--seed", type=int, default=0, help="random seed for every solver (default 0)")
    add_formats_option(p)
    p.set_defaults(func=run)


FORMATS_DEFAULT = "png"  # = plotting.save.DEFAULT_FORMATS, spelled here so that --help imports no matplotlib


def add_formats_option(p) -> None:
    p.add_argument("--formats", default=FORMATS_DEFAULT, metavar="LIST",
                   help="figure formats, comma-separated: png (default; the HTML embeds it) or png,svg "
                        "(a vector copy of every figure beside it)")


def figure_formats(args):
    """The ``figure_formats`` context of args.formats (an InputError if bad). A namespace built without
    formats (a caller of run() from Python) keeps save_figure's own default: PNG and SVG."""
    from ..plotting.save import figure_formats as context, parse_formats

    text = getattr(args, "formats", None)
    if text is None:
        return context(None)
    try:
        return context(parse_formats(text))
    except ValueError as exc:
        raise InputError("command line", "--formats", str(exc).split("; got")[0], str(text)) from None


def load_inputs(problem_path, solver_paths):
    """The problem and its profiles, every bad input an InputError."""
    from ..backends.registry import load_profile
    from ..problem.build import load_problem

    problem = load_problem(problem_path)
    if problem.objective is None:
        raise InputError(str(problem_path), "objective", "an objective to optimize", "none declared")
    profiles = [load_profile(s) for s in solver_paths]
    names = [p.name for p in profiles]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError("command line", "--solver", "profiles with distinct names", f"{dup} more than once")
    return problem, profiles


def progress(result) -> None:
    print(f"  {result.solver}: {result.status} in {result.wall_time_s:.2f} s", file=sys.stderr)


def run(args) -> int:
    from ..report.atomic import atomic_dir, prepare_stage
    from ..report.case import terminal_table, write_case_report
    from ..report.statics_section import terminal_text as statics_text
    from ..study.run import run_comparison

    formats = figure_formats(args)  # a bad --formats fails here, before any solving
    problem, profiles = load_inputs(args.problem, args.solver)
    stage = prepare_stage(args.out)  # an unwritable DIR fails here, before any solving
    with formats, atomic_dir(args.out, stage) as folder:
        c = run_comparison(problem, profiles, args.seed, on_result=progress)
        write_case_report(c, folder)
    print(f"{problem.name}: {len(profiles)} solvers, seed {args.seed}; report in {args.out}/report.html")
    print(terminal_table(c))
    line = statics_text(c)
    if line:
        print(line)
    return 0 if any(r.found for r in c.results) else 3
