"""Solver-comparison reports: render a Comparison (study/comparison.py, built and solved by
``posture_opt.study.run``) as Markdown + self-contained HTML + JSON + figures, atomically (see
atomic.py). Nothing here runs a solver."""
