"""The answer in words, the first thing every report says (issue 14), before any table.

For the best answer F* of a Comparison (``Comparison.best``), one lead sentence and a few bullets:

    posture      each design variable in the problem's units, rounded as numbers.py says
                 (lengths to 0.1 mm, angles to 0.01 deg), marked where it lies at a bound
    binding      the design bounds it lies at (numbers.at_bound); the joints at their torque
                 limit, |tau_i| / tau_max_i within numbers.RATIO_BINDS of 1 (the fixed-force
                 torques; under a push, those of the maximizing wrenches) or, for a push, the
                 statics families whose relaxation raises the push (``limited_by``)
    how sure     Comparison.best_label (certified / local optimum / best found) and every other
                 answer's gap F* - F in the objective's unit
    optimal set  its extent where it is a set: the push study's optimum set (statics_section's
                 ``optimum_set``), else the grid's near-optimal polished branches, else the IPOPT
                 starts that ended near the best (``near_best_starts``)
    statics      whether the posture balances under full statics (friction cones, feet, moments):
                 under the fixed forces' push for a fixed-force problem, and the largest push it holds

Only renders: every number comes from the Comparison and its statics (study/run.py computed them).
"""

from __future__ import annotations

import numpy as np

from . import numbers as nb
from .doc import Bullets, Para
from .statics_section import push_name

SPREAD = {"m": 1e-4, "deg": 1e-2}  # a set narrower than the words' resolution (0.1 mm, 0.01 deg) is a point


def objective_words(problem) -> str:
    """'rate_of_remaining_torque, maximized; dimensionless' / 'max_push_force, maximized'."""
    obj = problem.objective
    return f"{obj.name}, {obj.sense}d" + ("" if nb.unit_text(obj.unit) else "; dimensionless")


def F_text(problem, F) -> str:
    """The objective to 6 significant digits, trailing zeros kept ('57.8000 Nm'), with its unit."""
    return f"{float(F):#.6g}{nb.unit_text(problem.objective.unit)}" if nb.ok(F) else nb.DASH


def bound_words(problem, design) -> list[str]:
    """['Pz at its lower bound 0.6000 m', ...]."""
    out = []
    for v, x in zip(problem.design, design):
        b = nb.at_bound(problem, v, float(x))
        if b:
            val = v.lower if b == "lower" else v.upper
            out.append(f"{v.name} at its {b} bound {nb.design_value(v, v.to_file_units(val))}")
    return out


def ratio_words(problem, tau_Nm, what: str) -> str:
    """Which joints are at their torque limit, else the largest ratio and its joint."""
    if tau_Nm is None:
        return ""
    ratio = np.abs(np.asarray(tau_Nm, float)) / problem.torque_max_Nm
    joints = problem.robot.joints
    at = [f"{j.number} {j.name}" for j in joints if ratio[j.index] >= 1.0 - nb.RATIO_BINDS]
    if at:
        return f"joints at their torque limit ({what}): " + nb.join(at)
    k = int(np.argmax(ratio))
    j = next(j for j in joints if j.index == k)
    return (f"no joint at its torque limit ({what}; the largest |τ|/τmax is {nb.fixed(100 * ratio[k], 2)} % at "
            f"{j.number} {j.name})")


def set_words(c, optimum_set: dict | None) -> str:
    """The extent of the optimal set, or that it is one posture; '' when nothing says."""
    p = c.problem
    tb = tie_break_words(c)
    if tb:
        return tb
    os_ = optimum_set or {}
    if "variable" in os_:
        v = next(v for v in p.design if v.name == os_["variable"])
        lo = nb.design_value(v, os_["lower"])
        hi = nb.design_value(v, os_["upper"]) + (" (its upper bound)" if os_.get("at_upper_bound") else "")
        flat = nb.join(os_["flat"])
        return (f"a set, not one posture: every posture with {v.name} from {lo} to {hi} holds the same push within "
                f"{nb.qty(os_['tolerance_N'], 'N', digits=3)}, whatever {flat} (wherever the IK reaches; the push "
                "study's optimum set, checked at random postures of it), so the solvers' answers differ in "
                f"{flat} and agree in the push")
    for r in c.results:
        near = (r.extra or {}).get("near_optimal") if r.backend == "grid" else None
        br = (near or {}).get("polished_branches") or {}
        if br.get("count") and "min" in br and "max" in br:
            within = f" within {nb.qty(near.get('tolerance'), p.objective.unit, digits=3)} of F*"
            if br["count"] == 1:
                return f"one posture: the grid's only polished branch{within} is this one"
            return _spread_words(p, br, f"the grid's {br['count']} polished branches{within}")
    b = c.best
    near = (b.extra or {}).get("near_best_starts") if b is not None else None
    if near and near.get("count", 0) > 1 and "min" in near:
        within = f" within {nb.qty(near.get('tolerance'), p.objective.unit, digits=3)} of F*"
        return _spread_words(p, near, f"{near['count']} IPOPT starts that ended{within}")
    return ""


def tie_break_words(c) -> str:
    """A tie-break problem's optimal set (posture_opt/solving/tiebreak.py): its extent over the sample and
    the solvers' answers, and what chose among it; '' without a tie-break."""
    p = c.problem
    infos = [(r, r.extra["tie_break"]) for r in c.results if r.found and "tie_break" in (r.extra or {})]
    if getattr(p, "tie_break", None) is None or not infos:
        return ""
    r, tb = max(infos, key=lambda x: x[1]["optimal_set"]["count"])
    lo = {k: min(i["optimal_set"]["min"][k] for _, i in infos) for k in tb["optimal_set"]["min"]}
    hi = {k: max(i["optimal_set"]["max"][k] for _, i in infos) for k in tb["optimal_set"]["max"]}
    within = nb.qty(tb["tolerance"], p.objective.unit, digits=3)
    span = _spread_words(p, {"min": lo, "max": hi}, f"the postures within {within} of F*")
    chosen = [f"`{x.solver}` {nb.sig(i['chosen']['secondary'], 4)} deg (its own answer "
              f"{nb.sig(i['own']['secondary'], 4)} deg)" for x, i in infos]
    free = tb.get("free")
    left = ""
    if free:
        tol = nb.sig(tb.get("secondary_tolerance", 0.0), 3)
        left = "; " + _spread_words(p, free, f"the postures of the set within {tol} deg of the least value").replace(
            "a set, not one posture: ", "what it leaves free: ", 1).replace("one posture: ", "what it leaves free: ", 1)
    return (span + f" ({tb['optimal_set']['count']} of a {tb['optimal_set']['sample_size']}-design Sobol sample of "
            f"the box, the answers, and IPOPT's least and largest value of each design variable over the set); "
            f"the tie-break `{tb['kind']}` picks {tb['description']} within it after every "
            "solver (IPOPT on the set from the sample's points of least value: the solver NLP's rows, the objective "
            "kept within the tolerance): " + "; ".join(chosen) + left)


def _spread_words(p, br: dict, who: str) -> str:
    parts = []
    for v in p.design:
        lo, hi = br["min"].get(v.report_name), br["max"].get(v.report_name)
        if nb.ok(lo) and nb.ok(hi) and hi - lo >= SPREAD.get(v.unit, 1e-4):
            parts.append(f"{v.name} from {nb.design_value(v, lo)} to {nb.design_value(v, hi)}")
    if parts:
        return f"a set, not one posture: {who} spread over " + nb.join(parts)
    return f"one posture: {who} agree to the resolution above (0.1 mm, 0.01 deg)"


def sure_words(c) -> str:
    b = c.best
    u = c.problem.objective.unit
    what = {"certified": "certified (the grid's certificate confirms F* within its resolution)",
            "local optimum": "a local optimum (IPOPT converged; no certificate)",
            "best found": "the best found (no solver certified or converged to an optimum)"}.get(c.best_label,
                                                                                              c.best_label)
    others = []
    for r, (g, share) in zip(c.results, c.gaps):
        if r is b:
            continue
        if g is None:
            others.append(f"`{r.solver}` {r.status}, no posture")
            continue
        others.append(f"`{r.solver}` {nb.qty(g, u, digits=3)}"
                      + (f" ({nb.sig(100 * share, 3)} % of the possible improvement)" if share is not None else ""))
    return what + ("; gaps F* − F of the other answers: " + "; ".join(others) if others else "")


def statics_words(c) -> str:
    """Whether F* balances under full statics, from the statics section's data."""
    st = c.statics
    if not st or c.best_index is None or not st["results"][c.best_index]:
        return ""
    blk = st["results"][c.best_index]
    pf = blk.get("paper_forces")
    if st["kind"] == "push":
        pb = blk["push"]
        text = (f"is balanced under full statics by construction: it is the largest push "
                f"{nb.qty(pb['largest_push_N'], 'N', 2)} within balance, friction, CoP and torque limits")
        if pf:
            text += (f"; under {push_name(c)} of {nb.qty(pf['push_N'], 'N', digits=4)} it "
                     + ("balances" if pf["balance_feasible"] else "does not balance"))
        return text
    if not pf:
        return ""
    P0 = nb.qty(pf["push_N"], "N", digits=4)
    if pf["balance_feasible"]:
        text = f"balances under {push_name(c)} of {P0} (wrenches within the friction cones and the feet exist)"
    else:
        binds = pf.get("balance_binding") or []
        text = (f"does **not** balance under {push_name(c)} of {P0}: no wrenches within the friction cones and the "
                "feet hold it" + (f" (relaxing {' or '.join(binds)} alone would)" if binds else ""))
    if nb.ok(pf.get("largest_push_N")):
        text += f"; the largest push it holds is {nb.qty(pf['largest_push_N'], 'N', 2)}"
    return text


def binding_words(c, optimum_set: dict | None = None) -> str:
    b = c.best
    p = c.problem
    parts = []
    free = set((optimum_set or {}).get("flat", {})) if "variable" in (optimum_set or {}) else set()
    bounds = [x for x in bound_words(p, b.design) if x.split(" ")[0] not in free]
    loose = [x for x in bound_words(p, b.design) if x.split(" ")[0] in free]
    parts.append("design bounds: " + (nb.join(bounds) if bounds else "none")
                 + (f" ({nb.join(loose)} in this answer, but free across the optimal set)" if loose else ""))
    st = c.statics
    if p.push_objective and st and st["results"][c.best_index]:
        pb = st["results"][c.best_index]["push"]
        fams = pb.get("limited_by") or []
        relaxed = [f"{f} relaxed: {nb.qty(pb['relaxed'][f]['push_N'], 'N', 2)}" for f in fams
                   if nb.ok((pb["relaxed"].get(f) or {}).get("push_N"))]
        limit = nb.join(f"`{f}`" for f in fams) if fams else "no family alone"
        parts.append("statics: the push is limited by " + limit + (f" ({'; '.join(relaxed)})" if relaxed else ""))
        parts.append(ratio_words(p, pb.get("torques_Nm"), "torques of the largest push's wrenches"))
    else:
        parts.append(ratio_words(p, b.tau_Nm, "torques of the balancing wrenches" if p.forces == "equilibrium"
                                 else "torques under the fixed forces"))
        parts.append(min_remaining_words(c))
    return "; ".join(x for x in parts if x)


def min_remaining_words(c) -> str:
    """For a min_remaining_torque objective: the joints that attain the minimum at F* (they bind it)."""
    b, p = c.best, c.problem
    if b.tau_Nm is None or p.objective.name != "min_remaining_torque":
        return ""
    remaining = p.torque_max_Nm - np.abs(np.asarray(b.tau_Nm, float))
    m = float(remaining.min())
    joints = [f"{j.number} {j.name}" for j in p.robot.joints if remaining[j.index] <= m + nb.RATIO_BINDS]
    return f"the minimum remaining torque {nb.qty(m, 'Nm', 2)} is attained by joints " + nb.join(joints)


def answer_blocks(c, optimum_set: dict | None = None) -> list:
    """The answer in words: a lead paragraph and bullets (module docstring)."""
    p = c.problem
    b = c.best
    if b is None:
        return [Para(f"**Answer: no solver found a feasible posture** for {p.name} ({objective_words(p)}); "
                     f"the initial posture has F = {F_text(p, c.F_initial)}. Each solver's status and reason "
                     "are in the tables below.")]
    s = set_words(c, optimum_set)
    which = "one optimal posture (the optimum is a set, below)" if s.startswith("a set") else "the best posture"
    free = set((optimum_set or {}).get("flat", {})) if "variable" in (optimum_set or {}) else set()
    lead = (f"**Answer:** {which} is " + ", ".join(nb.design_words(p, b.design, free))
            + f", from `{b.solver}` ({c.best_label}), with F = **{F_text(p, b.objective_value)}** "
              f"({objective_words(p)}) against {F_text(p, c.F_initial)} at the initial posture.")
    items = [f"**Binding:** {binding_words(c, optimum_set)}.",
             f"**How sure:** {sure_words(c)}."]
    if s and getattr(p, "tie_break", None) is not None:  # the set and its choice first
        items.insert(0, f"**Optimal set:** {s}.")
    elif s:
        items.append(f"**Optimal set:** {s}.")
    s = statics_words(c)
    if s:
        items.append(f"**Full statics:** F* {s}.")
    return [Para(lead), Bullets(tuple(items))]


def case_line(name: str, c) -> str:
    """One line of the reproduce index: a case's answer in words."""
    p = c.problem
    b = c.best
    if b is None:
        return f"**{name}**: no feasible posture."
    s = statics_words(c)
    bounds = bound_words(p, b.design)
    return (f"**[{name}]({name}/report.md)** ({objective_words(p)}): " + ", ".join(
        f"{v.name} = {nb.design_value(v, v.to_file_units(float(x)))}" for v, x in zip(p.design, b.design))
        + f"; F* = {F_text(p, b.objective_value)}, {c.best_label} (`{b.solver}`)"
        + ("; at a bound: " + nb.join(f"{v.name} ({nb.at_bound(p, v, float(x))})" for v, x in zip(p.design, b.design)
                                        if nb.at_bound(p, v, float(x))) if bounds else "; no design bound binds")
        + (f"; {s.replace('**', '')}" if s else "") + ".")
