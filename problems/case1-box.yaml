# Case1-box (issue 12): paper case 1 (maximize the rate of remaining torque, Table 5) with the
# box's distance and height as parameters: the palms' targets, which the fixed palm forces push.
# At the defaults it is problems/paper-case1.yaml; the Resolver benchmark moves the box.
name: case1-box
description: >-
  Paper case 1 against a box whose handles stand box_distance_m ahead and box_height_m high:
  maximize the rate of remaining torque over the body pose (Px, Pz, Ry) within the bounds of
  Table 3, with the fixed contact forces of Table 2, torque limits of Table 4 and IK existence.
robot: robots/humanoid18.yaml

params:
  box_distance_m: 0.5164213562   # x of the palms' targets [m]
  box_height_m: 0.7085786438     # z of the palms' targets [m]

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
  r_palm: {position_m: [$box_distance_m, -0.20, $box_height_m], euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0],  friction_coefficient: 0.5}
  l_palm: {position_m: [$box_distance_m, 0.20, $box_height_m],  euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0],  friction_coefficient: 0.5}

objective: {kind: rate_of_remaining_torque, sense: maximize}

constraints: [torque_limits, ik_exists]
