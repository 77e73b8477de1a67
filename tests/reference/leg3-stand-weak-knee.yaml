# leg3-stand with the knee limited to 10 Nm: Px = 0 (knee torque 15 Nm) is infeasible; the
# optimum moves back to the Px* < 0 where the knee torque is exactly 10 Nm (the limit binds),
# F* = 100 |Px*| + 10. The test finds Px* by bisection on the hand formula.
name: leg3-stand-weak-knee
robot: leg3-weak-knee.yaml
body_pose:
  design:
    Px: {lower: -0.1, upper: 0.1, unit: m, initial: 0.05}
  fixed: {Py: 0.0, Pz: 0.5, Rx: 0.0, Ry: 0.0, Rz: 0.0}
contacts:
  sole: {position_m: [0.0, 0.0, 0.0], force_N: [0, 0, 100]}
objective: {kind: sum_torque}
