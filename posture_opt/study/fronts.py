"""The numbers of a Pareto comparison's section (a problem with ``objectives:``).

Fronts are read off the Results' ``extra["front"]`` (backends/nsga2.py, backends/ipopt/eps.py:
points with their k objective values, recomputed by the shared Functions); the single-objective
optima off the epsilon-constraint Result's ``extra["anchors"]``.

Hypervolume (2-D). With every objective turned maximized, g_j = s_j F_j, and the reference point
r = the worst g_j over all points of all fronts shown, the hypervolume of a front P is the area
of { y : r <= y <= g for some g in P }: with the points sorted by g_1 descending,

    HV = sum_i (g_1,i - r_1) * max(0, g_2,i - max(r_2, g_2 of the points before i))

in the product of the two objectives' units.

The postures drawn: the first, middle and last points of one front (the epsilon-constraint's, else
the first), each evaluated once (``problem.evaluate``) for its pose and joint angles.
"""

from __future__ import annotations

import numpy as np

from .landscape import as_json

def fronts(c) -> list[tuple]:
    """(result, F (m, k)) of every result with a front."""
    out = []
    for r in c.results:
        front = (r.extra or {}).get("front")
        if front:
            out.append((r, np.array([p["objectives"] for p in front], float)))
    return out


def signs(problem) -> np.ndarray:
    return np.array([1.0 if o.sense == "maximize" else -1.0 for o in problem.objectives])


def reference_point(problem, Fs) -> np.ndarray:
    """r in objective units: the worst value of each objective over all the fronts' points."""
    s = signs(problem)
    G = np.vstack([F * s for F in Fs])
    return G.min(axis=0) * s


def hypervolume(problem, F, ref) -> float:
    """The 2-D hypervolume of points F (m, 2) against ref (2,), both in objective units (module docstring)."""
    s = signs(problem)[:2]
    G, r = np.asarray(F, float)[:, :2] * s, np.asarray(ref, float)[:2] * s
    G = G[np.argsort(-G[:, 0], kind="stable")]
    area, top = 0.0, r[1]
    for g1, g2 in G:
        if g1 > r[0] and g2 > top:
            area += (g1 - r[0]) * (g2 - top)
            top = g2
    return float(area)


def anchors(c) -> dict | None:
    for r in c.results:
        a = (r.extra or {}).get("anchors")
        if a:
            return a
    return None


def drawn_postures(c, r) -> list[dict]:
    """The first, middle and last points of result r's front: index, pose (6,) and q (rad)."""
    p = c.problem
    front = r.extra["front"]
    out = []
    for i in sorted({0, len(front) // 2, len(front) - 1}):
        d = p.design_from_file_units([front[i]["design"][v.report_name] for v in p.design])
        ev = p.evaluate(d)
        out.append({"index": i, "pose": as_json(ev["pose"]), "q_rad": as_json(ev["q"])})
    return out


def pareto_block(c) -> dict | None:
    """results.json's ``pareto``: the reference point, each front's hypervolume and the postures
    drawn; None for a single-objective problem or without a front."""
    p = c.problem
    if len(getattr(p, "objectives", ())) <= 1:
        return None
    fr = fronts(c)
    if not fr:
        return None
    ref = reference_point(p, [F for _, F in fr])
    r_draw = next((r for r, _ in fr if r.backend == "ipopt_eps"), fr[0][0])
    return {"reference_point": as_json(ref),
            "hypervolumes": [hypervolume(p, F, ref) for _, F in fr],  # in the order of ``fronts``
            "drawn": {"solver": r_draw.solver, "points": drawn_postures(c, r_draw)}}
