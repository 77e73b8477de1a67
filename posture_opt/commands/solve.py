"""``posture-opt solve PROBLEM --solver PROFILE [--seed N] [--json] [--out DIR]``.

Exit status 0 for a feasible answer, 3 for none found (the JSON still written, saying why),
2 for bad input.
"""

from __future__ import annotations

from .common import format_table, print_json


def register(sub) -> None:
    p = sub.add_parser("solve", help="optimize the posture with one solver profile")
    p.add_argument("problem", help="problem YAML file")
    p.add_argument("--solver", required=True, help="solver profile YAML (solvers/*.yaml)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--out", help="folder for result.json (and history.csv for the GA)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..backends.registry import load_profile  # casadi and the backends: imported here, not at --help
    from ..problem.build import load_problem
    from ..solving.runner import check_writable_dir, run_profile, write_result

    problem = load_problem(args.problem)
    profile = load_profile(args.solver)
    if problem.objective is None:
        from ..errors import InputError

        raise InputError(args.problem, "objective", "an objective to optimize", "none declared")
    if args.out:
        check_writable_dir(args.out)  # before any solving
    result = run_profile(problem, profile, args.seed)
    data = result.to_json(problem)
    if args.out:
        write_result(result, problem, args.out)
    if args.json:
        print_json(data)
    else:
        print(render_text(data))
    if result.interrupted:  # the best so far is written and printed, labelled; Ctrl-C still means 130
        return 130
    return 0 if result.found else 3


def render_text(d: dict) -> str:
    obj = d["objective"]
    lines = [f"{d['problem']} with {d['solver']} ({d['backend']}): {d['status']}"
             + (" [interrupted]" if d["interrupted"] else "")]
    if d["message"]:
        lines.append(f"  {d['message']}")
    if d["design"] is not None:
        lines.append("  design: " + ", ".join(f"{k}={v:.6g}" for k, v in d["design"].items()))
    if obj is not None and d["design"] is not None:
        # no value where the final posture misses its contacts (an infeasible answer): say so
        value = "none (no torques at this posture)" if obj["value"] is None else f"{obj['value']:.6g}"
        lines.append(f"  objective {obj['name']} ({obj['sense']}): {value}")
    m = d["metrics"]
    if m is not None:
        lines.append(format_table(["metric", "value"], [[k, _num(v)] for k, v in m.items()], "lr"))
    lines.append(f"  max violation {d['max_violation']}, {d['evaluations']} evaluations, {d['wall_time_s']:.3f} s,"
                 f" seed {d['seed']}")
    return "\n".join(lines)


def _num(v) -> str:
    return "none" if v is None else f"{v:.6g}"
