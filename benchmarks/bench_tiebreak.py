"""The tie-break's second stage (posture_opt/solving/tiebreak.py): which polish finds the least secondary, how fast.

On problems/push-max-least-motion.yaml (and paper-case3-upright.yaml), with F_ref and the set
S = {feasible d : F(d) >= F_ref - t} of the tie-break (the 4096-point Sobol sample, computed once,
outside the timings; F_ref is the sample's best, no backend's answer beside it, so case 3's S here is
wider than after a solver), three ways to minimize the secondary T over S from the same 8 starts (the
sample's points of S of least T; the best-F points where S holds fewer):

    nlp      IPOPT on the solver NLP's rows with F >= floor (tiebreak_nlp.choose): the shipped one
    cobyla   scipy COBYLA on the design alone, the design scaled to S's bounding box, constraints
             F - floor >= 0 and -(summed violation) >= 0 (the first version's polish)
    de       scipy differential_evolution on S's bounding box, the same two constraints (seed 1,
             popsize 10, maxiter 60, no polish): one global run, no starts

Each variant runs ``--repeats`` times, interleaved in one process (nlp, cobyla, de, nlp, ...); the
table gives its least T (deg), whether it is in S by the constraint layer, the best wall time, and
whether the repeats returned the same design bit for bit. The NLP's compile time is reported apart.
Run: ``python benchmarks/bench_tiebreak.py [--repeats 3] [--out reports/bench/tiebreak.md]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

from posture_opt.solving import tiebreak as tb
from posture_opt.solving import tiebreak_nlp as tnlp
from posture_opt.problem.build import load_problem

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ["push-max-least-motion", "paper-case3-upright"]


def setting(p):
    """(F_ref, floor, starts, bounding box of S, q_initial) as tiebreak.apply takes them."""
    D = tb._sample(p)
    F, ok, _, T = tb._scores(p, D)
    F_ref = float(F[ok].max())
    floor = F_ref - p.tie_break.tolerance
    ins = np.flatnonzero(ok & (F >= floor))
    near = np.flatnonzero(ok & (F < floor))
    order = np.concatenate([ins[np.argsort(T[ins], kind="stable")], near[np.argsort(-F[near], kind="stable")]])
    starts = D[order[:tb.N_STARTS]]
    box = (D[ins].min(axis=0), D[ins].max(axis=0)) if ins.size > 1 else (starts.min(axis=0), starts.max(axis=0))
    return F_ref, floor, starts, box, np.asarray(p.evaluate(p.initial_design)["q"], float)


def scores_1(p, d):
    F, ok, V, T = tb._scores(p, np.asarray(d, float)[None, :])
    return F[0], ok[0], V[0], T[0]


def run_nlp(p, st):
    F_ref, floor, starts, _, q0 = st
    sn = tnlp.set_nlp(p)
    out = []
    for s in starts:
        x, _, _ = tnlp.choose(p, sn, tnlp.start_x(p, sn, s, q0), q0, floor + tb.FLOOR_MARGIN * p.tie_break.tolerance)
        if x is not None:
            out.append(x[:p.n_design])
    return out


def run_cobyla(p, st):
    from scipy.optimize import minimize

    F_ref, floor, starts, box, _ = st
    lo = box[0]
    span = np.maximum(box[1] - box[0], 1e-6 * (p.upper - p.lower))
    b_lo, b_hi = (p.lower - lo) / span, (p.upper - lo) / span
    out = []
    for s in starts:
        cache = {}

        def at(y):
            key = tuple(np.round(y, 15))
            if key not in cache:
                cache[key] = scores_1(p, np.clip(lo + y * span, p.lower, p.upper))
            return cache[key]

        cons = [{"type": "ineq", "fun": lambda y: at(y)[0] - floor if np.isfinite(at(y)[0]) else -1e6},
                {"type": "ineq", "fun": lambda y: -at(y)[2] if np.isfinite(at(y)[2]) else -1e6}]
        r = minimize(lambda y: at(y)[3], (s - lo) / span, method="COBYLA", constraints=cons,
                     bounds=list(zip(b_lo, b_hi)), options={"rhobeg": 0.05, "tol": 1e-7, "maxiter": 1000})
        out.append(np.clip(lo + r.x * span, p.lower, p.upper))
    return out


def run_de(p, st):
    from scipy.optimize import NonlinearConstraint, differential_evolution

    F_ref, floor, _, box, _ = st
    cache = {}

    def at(d):
        key = tuple(d)
        if key not in cache:
            cache[key] = scores_1(p, d)
        return cache[key]

    cons = [NonlinearConstraint(lambda d: at(d)[0] - floor, 0, np.inf),
            NonlinearConstraint(lambda d: 0.0 if at(d)[1] else 1.0, -np.inf, 0)]
    r = differential_evolution(lambda d: at(d)[3], list(zip(box[0], box[1])), constraints=cons, seed=1, maxiter=60,
                               popsize=10, tol=1e-10, polish=False)
    return [r.x]


VARIANTS = {"nlp": run_nlp, "cobyla": run_cobyla, "de": run_de}


def best_in_set(p, designs, floor):
    """(least T of the designs the constraint layer finds in S, that design), or (inf, None)."""
    best = (np.inf, None)
    for d in designs:
        F, ok, _, T = scores_1(p, d)
        if ok and F >= floor and T < best[0]:
            best = (float(T), np.asarray(d, float))
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "reports/bench/tiebreak.md"))
    a = ap.parse_args()
    lines = ["# The tie-break's polish: IPOPT on the set against COBYLA and differential evolution", "",
             f"`python benchmarks/bench_tiebreak.py --repeats {a.repeats}` ({platform.python_version()}, "
             f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.1f} at the start). Same F_ref and starts for all; "
             "best wall time of the interleaved repeats; T in deg; `same` = the repeats' designs bit for bit.", ""]
    for name in PROBLEMS:
        p = load_problem(ROOT / f"problems/{name}.yaml")
        st = setting(p)
        t0 = time.perf_counter()
        tnlp.set_nlp(p)
        compile_s = time.perf_counter() - t0
        times = {k: [] for k in VARIANTS}
        answers = {k: [] for k in VARIANTS}
        for _ in range(a.repeats):
            for k, fn in VARIANTS.items():
                t0 = time.perf_counter()
                ds = fn(p, st)
                times[k].append(time.perf_counter() - t0)
                answers[k].append(best_in_set(p, ds, st[1]))
        lines += [f"## {name} (kind {p.tie_break.kind}, tolerance {p.tie_break.tolerance:g}, F_ref {st[0]:.6f}; "
                  f"NLP compile {compile_s:.2f} s, once per problem)", "",
                  "| variant | least T in S [deg] | design (file units) | best time [s] | same |",
                  "|:--|--:|:--|--:|:--|"]
        for k in VARIANTS:
            T, d = answers[k][0]
            same = all((x[1] is None and d is None) or (x[1] is not None and d is not None and np.array_equal(x[1], d))
                       for x in answers[k])
            where = "none in S" if d is None else ", ".join(f"{x:.6g}" for x in p.design_in_file_units(d))
            lines.append(f"| {k} | {T:.6f} | {where} | {min(times[k]):.3f} | {'yes' if same else 'no'} |")
        lines.append("")
    Path(a.out).write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
