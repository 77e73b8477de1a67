# Case 1 (paper-case1.yaml) with the numerical IK forced (ik: numerical) instead of the analytic planar
# one: the same optimum, by every solver (tests/test_ik_numeric.py; benchmarks/bench_ik.py).
# The initial posture, contacts and forces of Table 2; the bounds of Table 3.
name: paper-case1-numerical-ik
description: >-
  Case 1: maximize the rate of remaining torque, F = sum (1 - x_i^2) (Table 5).
  Body pose (Px, Pz, Ry) within the bounds of Table 3, from the initial posture of Table 2;
  torque limits of Table 4 and the IK-exists constraint.
robot: robots/humanoid18.yaml
ik: numerical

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

objective: {kind: rate_of_remaining_torque, sense: maximize}

constraints: [torque_limits, ik_exists]

reference:
  source: "Choi & Hong 2008, Table 6 (result posture of the paper's GA)"
  note: "The paper's GA answer (not a proven optimum); the figure shows the body leaning back, Ry about -8 deg."
  design: {Ry_deg: -8.0}
  metrics: {sum_torque_Nm: 114.4241, sum_torque_ratio_pct: 75.22, min_remaining_torque_Nm: 53.22, sum_deviation: 0.0457}
