# Case 3: maximize the minimum remaining torque, F = min_i (tau_max_i - |tau_i|) (Table 5)
# The initial posture, contacts and forces of Table 2; the bounds of Table 3.
name: paper-case3
description: >-
  Case 3: maximize the minimum remaining torque, F = min_i (tau_max_i - |tau_i|) (Table 5).
  Body pose (Px, Pz, Ry) within the bounds of Table 3, from the initial posture of Table 2;
  torque limits of Table 4 and the IK-exists constraint.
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

reference:
  source: "Choi & Hong 2008, Table 8 (result posture of the paper's GA)"
  note: "The paper's GA answer (not a proven optimum): arms near the straight, singular posture, 0.33 Nm of arm torque. Table 8 prints the sum of deviation as 0.0111; its difference (-0.0349) and change (-23.90 %) show 0.1110."
  design: {}
  metrics: {sum_torque_Nm: 135.5673, sum_torque_ratio_pct: 71.10, min_remaining_torque_Nm: 57.47, sum_deviation: 0.1110}
