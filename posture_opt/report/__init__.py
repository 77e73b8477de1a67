"""Solver-comparison reports: run profiles, compare with the certified optimum and the paper,
write Markdown + self-contained HTML + JSON + figures, atomically (see atomic.py)."""
