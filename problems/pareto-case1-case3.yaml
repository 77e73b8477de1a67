# Pareto (issue 11): paper case 1 (rate of remaining torque) against case 3 (minimum remaining
# torque [Nm]) over the body pose, with the paper's contacts, fixed forces and bounds.
name: pareto-case1-case3
description: >-
  Trade-off of paper case 1 (maximize the rate of remaining torque, sum (1 - x_i^2)) and case 3
  (maximize the minimum remaining torque, min (tau_max - |tau|) [Nm]) over the body pose (Px, Pz, Ry)
  within the bounds of Table 3, under the fixed contact forces of Table 2 and the torque limits of
  Table 4.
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

objectives:
  - {kind: rate_of_remaining_torque, sense: maximize}   # case 1 (the primary)
  - {kind: min_remaining_torque, sense: maximize}       # case 3

constraints: [torque_limits, ik_exists]
