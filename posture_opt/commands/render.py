"""``posture-opt render RESULTS --out DIR [--formats LIST]``: a written report rendered again from
its results, solving nothing.

RESULTS is a report's results.json (``compare``, or a case of ``reproduce``), a reproduce index's
results.json (its cases rendered too), or a sweep's sweep.json; DIR gets the same report.md,
report.html (index.md, index.html), results.json and figures, byte for byte, without running a
solver, a linear program or a batch evaluation (posture_opt/report/from_results.py says what is read).
DIR is replaced atomically, as ``compare`` replaces its folder; DIR may be RESULTS' own folder.
Figures: the formats of RESULTS' folder unless ``--formats``. Exit 0, or 2 for bad input.
"""

from __future__ import annotations

from .compare import figure_formats


def register(sub) -> None:
    p = sub.add_parser("render", help="render a report again from its results.json (no solving)")
    p.add_argument("results", help="results.json of a report or of a reproduce index, or a sweep's sweep.json")
    p.add_argument("--out", required=True, metavar="DIR", help="report folder (replaced as a whole)")
    p.add_argument("--formats", default=None, metavar="LIST",
                   help="figure formats, comma-separated: png or png,svg (default: those of the results' folder)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..report.atomic import atomic_dir, prepare_stage
    from ..report.from_results import kind_of, read_json, render_from_results

    kind_of(args.results, read_json(args.results))  # a bad RESULTS fails here, before DIR is staged
    with figure_formats(args) as formats:
        stage = prepare_stage(args.out)
        with atomic_dir(args.out, stage) as folder:
            kind = render_from_results(args.results, folder, formats if args.formats is not None else None)
    print(f"render: the {kind} of {args.results} in {args.out}")
    return 0
