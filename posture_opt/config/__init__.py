"""Loading and validating the three YAML worlds: robot, problem, solver profile."""
