"""The compiled part of a problem, kept apart from its description (Pinocchio's Model and Data).

A :class:`~posture_opt.problem.types.PostureProblem` is the immutable description (robot, design,
contacts, objective, constraint groups, parameter values). What is computed from it lives in two
explicit objects beside it:

- :class:`Compiled`, one per problem *family* (a document and every ``with_params`` copy of it):
  the CasADi Functions of ``compile.build_functions``, the robot and IK set-up they were built
  from, the parsed document a copy is rebuilt from, and the solvers compiled from the Functions
  (IPOPT's NLPs, the statics programs), each built once on first use and shared by the family;
- :class:`Workspace`, one per parameter *values*: the Functions with those values bound, the batch
  caller, the statics evaluators bound to the values. A copy with other values gets a new one.

Neither is part of a problem's equality or repr, and neither crosses a process boundary whole: a
problem pickled to a worker keeps its Functions (they serialize) and compiles its solvers again.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable


@dataclass(eq=False)
class Compiled:
    """What a problem family compiles once (``functions``) and the solvers built from it.

    ``builder(source, values, compiled)`` makes the family's problem at other parameter values
    (problem/build.py's build_problem; :meth:`rebuild` calls it; None for a problem not built from
    a document). ``seed_family``:
    the Compiled of the same document at other numerical-IK seeds (bytes of the seed -> Compiled).
    ``solvers``: every compiled solver, keyed by what it is built from (its NLP variant and the
    options that enter its compilation); :meth:`solver` builds one on first use.
    """

    functions: dict
    robot: object = None
    robot_path: object = None
    ik: object = None
    source: object = None
    builder: Callable | None = None
    seed_family: dict = field(default_factory=dict)
    solvers: dict = field(default_factory=dict)

    def solver(self, key, build):
        """The solver ``key`` of this family, built by ``build()`` once."""
        if key not in self.solvers:
            self.solvers[key] = build()
        return self.solvers[key]

    def rebuild(self, values: dict):
        """The family's problem at parameter values ``values`` (file units), sharing this Compiled."""
        return self.builder(self.source, values, self)

    def __getstate__(self):
        state = dict(self.__dict__)
        state["solvers"] = {}  # compiled solvers stay in their process
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)


@dataclass(eq=False)
class Workspace:
    """What one problem (one set of parameter values) computes on first use and keeps.

    ``bound``: Function name -> the Function with the values bound (no ``p`` input); ``mapped``:
    batch size -> ``evaluate.map(N)``; ``batch``: the compiled batch caller of ``evaluate``
    (numerics/fastcall.py); ``statics_objective`` and ``push_tradeoff``: the statics evaluators
    (statics/design.py, statics/tradeoff.py) bound to the values.
    """

    bound: dict = field(default_factory=dict)
    mapped: dict = field(default_factory=dict)
    batch: object = None
    statics_objective: object = None
    push_tradeoff: object = None

    def __getstate__(self):
        return {}  # a workspace is rebuilt where it is used

    def __setstate__(self, state):
        self.__init__()
