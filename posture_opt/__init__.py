"""posture-opt: static posture optimization of a humanoid robot under contacts.

One immutable :class:`Problem`, built once from declarative YAML (robot, problem) or a dict,
holds the symbolic CasADi model and its constraint groups; solver backends (GA, IPOPT, grid)
consume it behind one interface and return one :class:`Result`. The API (posture_opt/api.py)::

    import posture_opt as po
    problem = po.load_problem("problems/paper-case1.yaml")
    result = po.solve(problem, "ipopt", seed=0)
    print(result.status, result.objective_value, result.to_json()["design"])

Names are loaded on first use, so ``import posture_opt`` (and the CLI's ``--help``) stays light.
"""

__version__ = "0.1.0"

_API = ("Problem", "Result", "Profile", "STATUSES", "InputError", "load_problem", "problem_from_dict", "load_profile",
        "solve", "evaluate", "shipped_profiles", "Resolver")


def __getattr__(name):
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'posture_opt' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_API))


__all__ = list(_API)
