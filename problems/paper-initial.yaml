# The paper's initial posture (Choi & Hong 2008, Table 2): left foot one step forward, both
# palms on the object, fixed contact forces. Bounds are those of Table 3.
name: paper-initial
description: >-
  Initial pushing posture of the 18-DOF humanoid: body at (0.075, 0, 0.75) m, not rotated;
  soles on the ground, palms on the object; Table 2's fixed contact forces.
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

constraints: [torque_limits, ik_exists]

reference:
  source: "Choi & Hong 2008, Table 2 (initial posture)"
  note: "The paper prints the shoulder torques as -11.3140 / 11.3140; the model gives 11.3137."
  design: {Px: 0.075, Pz: 0.75, Ry_deg: 0.0}
  joint_angles_deg: {1: 0, 2: 0, 3: 14.6965, 4: -48.3177, 5: 33.6212, 6: 0,
                     7: 0, 8: 0, 9: -33.6212, 10: 48.3177, 11: -14.6965, 12: 0,
                     13: 45, 14: 45, 15: 0, 16: -45, 17: -45, 18: 0}
  joint_torques_Nm: {1: 0, 2: 0, 3: 30.5000, 4: -0.2621, 5: 8.0000, 6: 0,
                     7: 0, 8: 0, 9: -57.5000, 10: -15.9292, 11: -8.0000, 12: 0,
                     13: -11.3140, 14: 0, 15: 0, 16: 11.3140, 17: 0, 18: 0}
  metrics: {sum_torque_Nm: 142.8187, sum_torque_ratio_pct: 101.05, min_remaining_torque_Nm: 46.49, sum_deviation: 0.1459}
