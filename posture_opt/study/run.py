"""A study: every solve a comparison report needs, done here, above report/ (which only renders).

    run_comparison(problem, profiles, seed)   each profile through ``runner.run_profile`` (a backend
                                              exception becomes a ``failed`` Result), compared by
                                              ``comparison.build_comparison``, then
    compute_statics(c, profiles, seed)        the statics of every posture (``Comparison.statics``),
                                              and for a push problem (a statics objective) its
                                              extra solves: the certified optimum of each
                                              fixed-force case beside the push file, then
    analyses.analyse(c)                       the landscape, the reference posture, the optimum
                                              set and the Pareto numbers the report shows

A push problem is compared with fixed-force problems found beside it (``Companions``): the file of
the fixed forces whose balance the report examines (FORCES_FILE) and the cases whose optima it
pushes at (CASE_FILES), each used only when its design variables are the push problem's. Where
those files have a ``reference`` block, the report calls their numbers the paper's
(``Comparison.sources``); otherwise it does not.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..solving import runner
from ..backends.base import Profile
from .analyses import analyse
from .comparison import Comparison, build_comparison, display_path
from .paper import source_of
from .push_rows import push_rows
from .statics_data import fixed_force_block, posture_list, push_block, statics_of
from ..problem.views import design_dict
from ..statics.settings import GRAVITY

CASE_FILES = (("case 1", "paper-case1.yaml"), ("case 2", "paper-case2.yaml"), ("case 3", "paper-case3.yaml"))
FORCES_FILE = "paper-initial.yaml"  # the fixed forces (the paper's Table 2) examined beside a push problem


def run_comparison(problem, profiles, seed=None, on_result=None, statics: bool = True) -> Comparison:
    """Run every profile, compare and analyse (analyses.py); on_result(result) is called after each
    solver. statics: also compute the statics of every posture (``Comparison.statics``; its time is
    not in wall_time_s)."""
    t0 = time.perf_counter()
    results = []
    for prof in profiles:
        r = runner.run_profile(problem, prof, seed)  # looked up at call time: tests replace it
        if r.interrupted:  # Ctrl-C inside a solver that keeps its best so far: the comparison stops
            raise KeyboardInterrupt(f"{prof.name} interrupted")
        results.append(r)
        if on_result is not None:
            on_result(r)
    c = build_comparison(problem, results, seed, time.perf_counter() - t0)
    return analyse(with_statics(c, profiles) if statics else c)


# ---- the fixed-force problems beside a push problem ----------------------------------------------
def same_design_vars(a, b) -> bool:
    def key(p):
        return [(v.name, v.unit, v.lower, v.upper) for v in p.design]

    return key(a) == key(b)


@dataclass(frozen=True)
class Companions:
    """forces: the fixed-force problem whose forces are examined (None: absent or unlike);
    cases: (label, path, problem or None, note) per case file."""

    forces: object | None
    cases: tuple = field(default_factory=tuple)

    def sources(self, pm) -> dict:
        """Comparison.sources of push problem pm: the reference sources of these problems."""
        fs = source_of(self.forces)
        same_start = self.forces is not None and np.array_equal(np.asarray(self.forces.initial_design, float),
                                                                np.asarray(pm.initial_design, float))
        cs = next((source_of(cp) for _, _, cp, _ in self.cases if source_of(cp)), None)
        return {"forces": fs, "initial": fs if same_start else None, "cases": cs}


def load_companions(pm, forces_file: str = FORCES_FILE, case_files=CASE_FILES) -> Companions:
    from ..problem.build import load_problem

    folder = Path(pm.path).parent
    fp = None
    path = folder / forces_file
    if path.is_file():
        fp = load_problem(path)
        fp = fp if fp.forces == "fixed" and same_design_vars(fp, pm) else None
    cases = []
    for label, name in case_files:
        path = folder / name
        if not path.is_file():
            cases.append((label, path, None, "no such file"))
            continue
        cp = load_problem(path)
        if not same_design_vars(cp, pm):
            cases.append((label, path, None, f"its design variables differ from {pm.name}'s"))
            continue
        cases.append((label, path, cp, None))
    return Companions(fp, tuple(cases))


REFERENCE_BACKENDS = ("grid", "ipopt")  # optimum-seeking backends: a certificate, or a local optimum


def certifying_profiles(profiles) -> list[Profile]:
    """The comparison's optimum-seeking profiles (IPOPT, grid), else IPOPT with its default options."""
    out = [p for p in profiles if p.backend in REFERENCE_BACKENDS]
    if out:
        return out
    from ..backends.ipopt.backend import Options

    return [Profile("ipopt-default", "ipopt", "IPOPT with the backend's default options", Options())]


def case_optima(pm, companions: Companions, profiles, seed, st) -> list[dict]:
    """The certified optimum of each case (solved by the certifying profiles, F* chosen as the case
    reports choose it) and its push under pm's statics ``st``."""
    certifying = certifying_profiles(profiles)
    out = []
    for label, path, cp, note in companions.cases:
        row = {"case": label, "problem_file": display_path(path), "found": False}
        if cp is None:
            out.append(dict(row, note=note))
            continue
        t0 = time.perf_counter()
        cc = build_comparison(cp, [runner.run_profile(cp, prof, seed) for prof in certifying], seed)
        b = cc.best
        row.update(objective={"name": cp.objective.name, "sense": cp.objective.sense},
                   solvers=[p.name for p in certifying], wall_time_s=time.perf_counter() - t0)
        if b is None:
            out.append(dict(row, note="no certifying solver found a feasible posture"))
            continue
        row.update(found=True, solver=b.solver, backend=b.backend, status=b.status, certified=cc.best_certified,
                   objective_value=b.objective_value, design=design_dict(cp, b.design),
                   design_si=np.asarray(b.design, float).tolist(), push=push_block(pm, b.design, st))
        out.append(row)
    return out


# ---- statics -------------------------------------------------------------------------------------
def compute_statics(c: Comparison, profiles=(), seed=None, companions: Companions | None = None) -> Comparison:
    """c with ``statics`` (the JSON-ready statics of every posture, statics_data.py and
    report/statics_section.py's docstring) and ``sources``. For a push problem, companions
    (default: load_companions) give the fixed forces and the cases, whose optima are solved here
    with the certifying profiles."""
    t0 = time.perf_counter()
    p = c.problem
    push_kind = bool(p.push_objective)
    if push_kind and companions is None:
        companions = load_companions(p)
    fp = companions.forces if push_kind else p
    st_fp = statics_of(fp) if fp is not None else None
    st_p = statics_of(p) if push_kind else None
    blocks = []
    for _, r, d in posture_list(c):
        if d is None:
            blocks.append(None)
            continue
        blk = {"design": design_dict(p, d), "paper_forces": fixed_force_block(fp, d, st_fp) if fp is not None else None}
        if push_kind:
            blk["push"] = push_block(p, d, st_p)
        blocks.append(blk)
    out = {"kind": "push" if push_kind else "fixed", "initial": blocks[0], "results": blocks[1:],
           "paper_forces_file": None if fp is None else display_path(fp.path)}
    ref = next((b["paper_forces"] for b in blocks if b and b["paper_forces"]), None)
    if ref is not None:
        out.update(weight_N=ref["weight_N"], weight_source=ref["weight_source"], paper_push_N=ref["push_N"],
                   cone=ref["cone"], push_direction=ref["push_direction"])
    if not push_kind:
        return replace(c, statics=dict(out, wall_time_s=time.perf_counter() - t0))
    # the push is computed with the problem's own settings
    under_gravity = getattr(p, "gravity_mps2", None) is not None
    out.update(weight_N=float(p.weight_N), weight_source=GRAVITY if under_gravity else "problem file",
               cone=p.statics.friction_cone,
               push_direction=list(p.statics.push_direction))
    c = replace(c, sources=companions.sources(p))
    out["cases"] = case_optima(p, companions, profiles, seed, st_p)
    # a case with no companion problem (no file beside it, or other design variables: another robot's
    # problem) has no row in the push table; a case that was solved keeps its row, found or not
    out["push_table"] = push_rows(c, out, [k for k in out["cases"] if "objective" in k])
    out["wall_time_s"] = time.perf_counter() - t0
    return replace(c, statics=out)


def with_statics(c: Comparison, profiles=()) -> Comparison:
    """c with its statics computed (profiles: for a push problem, the certifying ones also solve the cases)."""
    return compute_statics(c, profiles, c.seed)
