"""Solver backends behind one interface: ``solve(problem, profile, seed) -> Result``."""
