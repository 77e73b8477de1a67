"""posture-opt: static posture optimization of a humanoid robot under contacts.

One immutable :class:`~posture_opt.problem.PostureProblem`, built once from declarative YAML
(robot, problem), holds the symbolic CasADi model; solver backends (GA, IPOPT, grid) consume it
behind one interface and return one :class:`~posture_opt.backends.base.Result`.
"""

__version__ = "0.1.0"
