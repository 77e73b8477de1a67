"""Re-solving in real time: a compiled, warm-started IPOPT that follows a moving parameter.

``Resolver(problem, profile)`` keeps one NLP of the problem (backends/ipopt/backend.py or equilibrium_nlp.py:
the parameters, contact values as well as the push's size and direction and the weight, are
its ``p``, so nothing is compiled again) with IPOPT's warm-start options.
``resolve(**params)`` solves the problem at new parameter values from the last answer: the
primal x = (d, q, s) and IPOPT's multipliers (lam_x, lam_g), one start, no sampling. The first
answer comes from the profile's cold multi-start (``run_profile``), then one warm solve there
gives the first multipliers. A warm solve that does not end optimal (or at IPOPT's acceptable
level, mapped as the profile's ``acceptable_status`` says) and feasible falls back to the cold
multi-start at that step (counted in ``fallbacks``; the first step, cold by design, is not one),
so a step is never worse than a cold solve would be by more than the warm path's tolerance.
Every answer is a Result recomputed by ``make_result`` (the constraint layer decides
feasibility), so it compares with any other.

Warm start (IPOPT's documentation): ``warm_start_init_point yes`` takes x0 and the multipliers
as given; a small ``warm_start_bound_push`` / ``mult_bound_push`` keeps them where they are, and
``mu_init`` small starts the barrier near the old optimum instead of re-centring.
"""

from __future__ import annotations

import time

import numpy as np

from ..backends.base import Profile, Result, make_result
from ..backends.ipopt.equilibrium_nlp import build_push_nlp
from ..backends.ipopt.nlp import WARM
from ..backends.seeds import as_seed
from ..errors import InputError
from .runner import run_profile



class Resolver:
    """A warm-started IPOPT for one problem family; ``resolve(**params) -> Result``."""

    def __init__(self, problem, profile="ipopt", seed: int = 0, jit: bool = False):
        from ..backends.registry import load_profile

        prof = load_profile(profile)
        if prof.backend != "ipopt":
            raise InputError(prof.name, "backend", "an IPOPT profile (a Resolver re-solves one IPOPT NLP)",
                             f"'{prof.backend}'")
        self.problem, self.profile, self.seed = problem, prof, as_seed(seed)
        opts = prof.options
        self.options = opts.model_copy(update={"ipopt": dict(opts.ipopt) | WARM})
        self.jit = bool(jit)  # CasADi's JIT of the NLP's Functions (a C compiler; ~20 s once, ~2x faster steps)
        self._warm = Profile(prof.name + "-warm", "ipopt", prof.description, self.options, prof.path)
        self.x = self.lam_x = self.lam_g = None
        self.steps = self.fallbacks = 0
        self.last: Result | None = None

    def _nlp(self, problem):
        from ..backends.ipopt import backend as ipopt

        pfile = str(self.profile.path) if self.profile.path else self.profile.name
        build = build_push_nlp if problem.statics_objective else ipopt.build_nlp
        if not self.jit:
            return build(problem, self.options, pfile)
        from ..backends.ipopt import nlp as nlp_mod

        with nlp_mod.jit_compiled():
            return build(problem, self.options, pfile)

    def _cold(self, problem) -> Result:
        r = run_profile(problem, self.profile, self.seed)
        if r.found:
            nlp = self._nlp(problem)
            if not isinstance(nlp, str):
                s0 = np.array(nlp.extra_init(r.design, r.q)).ravel()
                self._solve(problem, nlp, np.concatenate([r.design, r.q, s0]), None, None)
        return r

    def _solve(self, problem, nlp, x0, lam_x, lam_g):
        kw = {"x0": x0, "lbx": nlp.lbx, "ubx": nlp.ubx, "lbg": nlp.lbg, "ubg": nlp.ubg}
        if lam_x is not None:
            kw.update(lam_x0=lam_x, lam_g0=lam_g)
        sol = nlp.solver(**kw)
        raw = nlp.solver.stats().get("return_status", "unknown")
        x = np.clip(np.array(sol["x"]).ravel(), nlp.lbx, nlp.ubx)
        self.x, self.lam_x, self.lam_g = x, np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()
        return x, raw, int(nlp.solver.stats().get("iter_count", 0))

    def resolve(self, **params) -> Result:
        """The optimum at these parameter values (file units), warm-started from the last one."""
        t0 = time.perf_counter()
        problem = self.problem.with_params(**params) if params else self.problem
        self.steps += 1
        if self.x is None:
            self.last = self._cold(problem)
            return self.last
        nlp = self._nlp(problem)
        if isinstance(nlp, str):  # a closure row no variable moves is off: no posture at all
            self.last = make_result(problem, self._warm, design=None, status="infeasible", raw_status="not run",
                                    message=nlp, wall_time_s=time.perf_counter() - t0, evaluations=0, seed=self.seed)
            return self.last
        x, raw, iters = self._solve(problem, nlp, self.x, self.lam_x, self.lam_g)
        d, q = x[:nlp.n_design], x[nlp.n_design:nlp.n_design + nlp.n_q]
        status = {"Solve_Succeeded": "optimal",
                  "Solved_To_Acceptable_Level": self.profile.options.acceptable_status}.get(raw, "failed")
        r = make_result(problem, self._warm, design=d, q=q, status=status, raw_status=raw,
                        message=f"warm start from the last answer ({iters} iterations)",
                        wall_time_s=time.perf_counter() - t0, evaluations=iters, seed=self.seed,
                        extra={"iterations": iters, "warm": True})
        if not r.found:  # the warm path lost it: the cold multi-start decides this step
            self.fallbacks += 1
            r = self._cold(problem)
        self.last = r
        return r


__all__ = ["Resolver"]
