"""Figures of postures and trajectories (matplotlib, 'Agg' backend: files only, no display)."""

import matplotlib

matplotlib.use("Agg")
