"""Solver-comparison reports: a Comparison (study/comparison.py, solved and analysed in study/) is
written to results.json (study/results_file.py), and report.md, self-contained report.html and the
figures are rendered from that file's content alone, atomically (atomic.py); ``render.py`` renders a
written results.json again. Nothing here runs a solver, a linear program or a batch evaluation."""
