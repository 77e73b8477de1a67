"""Warnings about a problem that loads but is probably not what its author meant.

``problem_warnings(problem)`` takes a loaded problem (``posture_opt.problem.types.load_problem``) and
returns one sentence per warning, each naming the file (and the key and line where there is
one), in the form of the error messages, without the ``error:`` prefix:

- the initial pose (the design variables' ``initial`` values) is not reachable: the IK misses a
  contact there, so no torque, metric or objective exists at the start of every solver (``validate``
  makes it an error: ``initial_pose_error``);
- a contact's ``force_N`` or ``moment_Nm`` is given under ``forces: equilibrium``, where the
  contact wrenches are solved from statics: the file's values are ignored.
"""

from __future__ import annotations

from ..config.yamlio import load_yaml


def problem_warnings(problem) -> list[str]:
    """Warnings about a loaded problem, in words; an empty list when there is nothing to say."""
    doc = load_yaml(problem.path)  # for lines, and which keys the file gives (absent wrenches are zeros)
    out = _unreachable_initial_pose(problem, doc)
    if problem.forces == "equilibrium":
        out += _ignored_wrenches(doc)
    return out


def initial_pose_error(problem):
    """An InputError (file, ``body_pose.design``, line) when the IK does not close every contact
    within the joint limits at the initial pose, else None: ``validate`` refuses such a problem."""
    from ..errors import InputError
    from .views import posture_summary

    s = posture_summary(problem, problem.initial_design)
    if not s["unreachable"]:
        return None
    doc = load_yaml(problem.path)
    pose = ", ".join(f"{k}={v:g}" for k, v in s["design"].items())
    limbs = "; ".join(f"{u['limb']} ({u['contact']}): {u['reason']}" for u in s["unreachable"])
    return InputError(str(doc.path), "body_pose.design", "an initial pose where the IK closes every contact within "
                      "the joint limits (every solver starts there; posture-opt targets prints reachable contact "
                      "frames)", f"the initial pose ({pose}) is not reachable: {limbs}",
                      doc.line(("body_pose", "design")))


def _unreachable_initial_pose(problem, doc) -> list[str]:
    from .views import posture_summary  # the model: imported when a problem exists

    s = posture_summary(problem, problem.initial_design)
    if not s["unreachable"]:
        return []
    pose = ", ".join(f"{k}={v:g}" for k, v in s["design"].items())
    limbs = "; ".join(f"{u['limb']} ({u['contact']}): {u['reason']}" for u in s["unreachable"])
    path = ("body_pose", "design")
    return [f"{doc.path}:{doc.line(path)}: key 'body_pose.design': the initial pose ({pose}) is not reachable: "
            f"{limbs}. Every solver starts there, where no torque is defined: move the initial values"]


def _ignored_wrenches(doc) -> list[str]:
    contacts = doc.data.get("contacts") or {}
    out = []
    for name, spec in contacts.items():
        if not isinstance(spec, dict):
            continue
        for key, what in (("force_N", "force"), ("moment_Nm", "moment")):
            if key in spec:
                path = ("contacts", name, key)
                out.append(f"{doc.path}:{doc.line(path)}: key 'contacts.{name}.{key}': ignored under forces: "
                           f"equilibrium (the contact {what}s are solved from statics); remove it, or set "
                           "forces: fixed to use it")
    return out
