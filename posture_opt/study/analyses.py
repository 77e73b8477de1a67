"""The analyses a comparison report shows beside the answers, computed once after the solves.

    analyse(c)   c with
                 ``landscape``          the objective's slices through the optimum and its contour
                                        over the two variables it varies most along (landscape.py;
                                        one batch evaluation per slice and one for the contour)
                 ``reference_posture``  the reference block's posture where it gives the whole
                                        design (paper.py; one evaluation)
                 ``statics["optimum_set"]``  for a push problem: the shape of its optimum set
                                        (optimum_set.py; up to 72 linear programs)
                 ``pareto``             for a problem with ``objectives:``: its fronts' reference
                                        point, hypervolumes and the postures drawn (pareto.py)

The report (report/) renders these numbers and computes none of them.
"""

from __future__ import annotations

from dataclasses import replace

from . import landscape as land
from .comparison import Comparison
from .optimum_set import optimum_set
from .paper import reference_posture
from .fronts import pareto_block
from .statics_data import statics_of


def analyse(c: Comparison) -> Comparison:
    """c with its landscape, reference posture, optimum set (push) and Pareto numbers (module docstring)."""
    p = c.problem
    n_slice, n_axis = land.landscape_resolution(p)
    sl = land.slices(c, n_slice)
    pair = land.important_pair(sl)
    ref = reference_posture(p)
    cont = None if pair is None else land.contour(c, pair, n_axis)
    statics = c.statics
    if statics is not None and statics["kind"] == "push":
        statics = dict(statics, optimum_set=optimum_set(c, sl, statics_of(p), c.seed or 0))
    c = replace(c, landscape=land.block(c, sl, pair, cont), reference_posture=ref, statics=statics)
    return replace(c, pareto=pareto_block(c))
