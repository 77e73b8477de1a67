"""``posture-opt validate FILE...``: check robot, problem and solver files; say what is wrong."""

from __future__ import annotations

import sys

from ..errors import InputError


def register(sub) -> None:
    p = sub.add_parser("validate", help="check robot, problem and solver-profile files")
    p.add_argument("files", nargs="+", help="YAML files")
    p.set_defaults(func=run)


def kind_of(doc) -> str | None:
    data = doc.data
    if "body_pose" in data or "robot" in data:  # a problem names its robot; a robot file never does
        return "problem"
    if "joints" in data or "contacts" in data or "urdf" in data:
        return "robot"
    if "backend" in data:
        return "solver"
    return None


def check_file(path: str, notes: list | None = None) -> str:
    """Validate one file fully; returns its kind; raises InputError. ``notes``: gets what a
    problem's ``redundancy: auto`` chose, in sentences."""
    from ..config.yamlio import load_yaml  # yaml and pydantic: imported here, not at --help

    doc = load_yaml(path)
    kind = kind_of(doc)
    if kind == "robot":
        from ..model.loading import load_robot

        load_robot(path)  # any tree: where the planar IK does not fit, problems take the numerical one
    elif kind == "problem":
        from ..problem.build import load_problem
        from ..problem.warnings import initial_pose_error, problem_warnings

        problem = load_problem(path)
        error = initial_pose_error(problem)  # every solver starts at the initial posture: it must close
        if error is not None:
            raise error
        for w in problem_warnings(problem):  # loads, but probably not what was meant
            print(f"warning: {w}", file=sys.stderr)
        if notes is not None and problem.ik is not None and problem.ik.auto is not None:
            notes += auto_notes(problem)
    elif kind == "solver":
        from ..backends.registry import load_profile

        load_profile(path)
    else:
        raise InputError(path, "", "a robot (joints:), problem (body_pose:) or solver profile (backend:) file",
                         f"top-level keys {sorted(doc.data)}", 1)
    return kind


def auto_notes(problem) -> list[str]:
    """What ``redundancy: auto`` locked and why, and the joints.locked line that keeps the choice."""
    auto = problem.ik.auto
    if not auto.locked_rad:
        return ["redundancy: auto locked nothing: every contact chain is square with the file's joints"]
    locked = {**{k: float(v) for k, v in _file_locked(problem).items()}, **auto.locked_deg(problem.robot)}
    keep = ", ".join(f"{k}: {round(v, 2) + 0.0:g}" for k, v in locked.items())
    return ([f"redundancy: auto {n}" for n in auto.notes]
            + [f"to keep this choice, replace redundancy: auto by joints: {{locked: {{{keep}}}}}"])


def _file_locked(problem) -> dict:
    """The problem file's own joints.locked (name -> deg)."""
    from ..config.yamlio import load_yaml

    data = load_yaml(problem.path).data
    return dict(((data.get("joints") or {}).get("locked") or {}))


def run(args) -> int:
    status = 0
    for path in args.files:
        try:
            notes: list[str] = []
            kind = check_file(path, notes)
            print(f"{path}: ok ({kind})")
            for note in notes:
                print(f"  note: {note}")
        except InputError as exc:
            print(f"error: {exc}", file=sys.stderr)
            status = 2
    return status
