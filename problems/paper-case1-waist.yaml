# Case 1's contacts and forces (paper-case1.yaml) on the paper robot with a waist
# (robots/humanoid19-waist.yaml), the waist angle a design variable (joints.design) in place of
# the body pitch Ry (fixed at 0): the numerical IK takes it as given, each arm's three pitch joints
# close its palm. IPOPT, the grid and the GA find the same optimum (tests/test_joint_design.py).
name: paper-case1-waist
description: >-
  Case 1's objective, the rate of remaining torque F = sum (1 - x_i^2), on a robot with a waist
  pitch joint: body position (Px, Pz) within Table 3's bounds, the body upright (Ry = 0), the
  waist angle designed within its limits [-30, 30] deg; torque limits (the waist's 100 Nm) and the
  IK-exists constraint.
robot: robots/humanoid19-waist.yaml

body_pose:
  design:
    Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}
    Pz: {lower: 0.6,  upper: 0.8,  unit: m,   initial: 0.75}
  fixed: {Py: 0.0, Rx: 0.0, Ry: 0.0, Rz: 0.0}

joints:
  design:
    waist_pitch: {lower: -30, upper: 30, unit: deg, initial: 0.0}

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

