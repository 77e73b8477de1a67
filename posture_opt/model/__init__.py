"""The symbolic model in CasADi: spatial transforms, the robot tree, planar IK, metrics."""
