# Case 3 with a tie-break (issue 11 item 4; otherwise problems/paper-case3.yaml): maximize the
# minimum remaining torque F = min_i (tau_max_i - |tau_i|) (Table 5), the most upright body among
# the postures within 0.01 Nm of the optimum. The optimum is a set: a thin tube from
# (Px 0.00 m, Pz 0.609 m, Ry -15 deg) to (0.042 m, 0.612 m, 9.45 deg) holds F* = 57.8 Nm within
# about 0.01 Nm (reports/paper/case3), so the solvers return different postures of the same value;
# the tie-break picks the one of least tilt sqrt(Rx^2 + Ry^2) = |Ry| (Rx is fixed at 0).
name: paper-case3-upright
description: >-
  Case 3: maximize the minimum remaining torque, F = min_i (tau_max_i - |tau_i|) (Table 5).
  Body pose (Px, Pz, Ry) within the bounds of Table 3, from the initial posture of Table 2;
  torque limits of Table 4 and the IK-exists constraint; among the postures within 0.01 Nm of
  the optimum, the most upright (least |Ry|).
robot: robots/humanoid18.yaml

body_pose:
  design:
    Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}
    Pz: {lower: 0.6,  upper: 0.8,  unit: m,   initial: 0.75}
    Ry: {lower: -15,  upper: 15,   unit: deg, initial: 0.0}
  fixed: {Py: 0.0, Rx: 0.0, Rz: 0.0}

# World poses of the contact frames, and the wrench the environment applies to the robot there
# (force at the contact point, world frame; the paper neglects moments). Friction coefficients
# serve the statics (posture-opt statics, the reports' statics section); the paper gives none:
# 0.6 (rubber sole on a floor) and 0.5 (palm on the object) are assumed.
contacts:
  r_sole: {position_m: [0.0, -0.08, 0.0],        euler_xyz_deg: [0, 0, 0],   force_N: [80, 0, 180], friction_coefficient: 0.6}
  l_sole: {position_m: [0.15, 0.08, 0.0],        euler_xyz_deg: [0, 0, 0],   force_N: [80, 0, 180], friction_coefficient: 0.6}
  r_palm: {position_m: [0.5164213562, -0.20, 0.7085786438], euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0],  friction_coefficient: 0.5}
  l_palm: {position_m: [0.5164213562, 0.20, 0.7085786438],  euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0],  friction_coefficient: 0.5}

objective: {kind: min_remaining_torque, sense: maximize}

constraints: [torque_limits, ik_exists]

# Choosing within the optimal set (posture_opt/tiebreak.py): among the postures whose minimum
# remaining torque is within 0.01 Nm of the largest, the most upright one.
tie_break: {kind: upright, tolerance: 0.01}
