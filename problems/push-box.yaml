# Push-box (issue 12): push-max with the box's distance and height as parameters, for sweeps
# (`posture-opt sweep problems/push-box.yaml --param box_distance_m=0.4:0.6:5 ...`) and the
# Python API (`problem.with_params(box_height_m=0.8)`). The palms' targets stand on the box's
# face, 0.40 m apart; at the defaults this is problems/push-max.yaml exactly.
name: push-box
description: >-
  Maximize the largest push along +x over the body pose (Px, Pz, Ry) against a box whose face is
  box_distance_m ahead of the right sole and whose handles are box_height_m high; contact wrenches
  from equilibrium (weight 360 N, friction pyramids mu 0.6 soles / 0.5 palms, CoP in the feet,
  sole torsion bounded), within the torque limits of Table 4.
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

contacts:
  r_sole: {position_m: [0.0, -0.08, 0.0],   euler_xyz_deg: [0, 0, 0],   friction_coefficient: 0.6}
  l_sole: {position_m: [0.15, 0.08, 0.0],   euler_xyz_deg: [0, 0, 0],   friction_coefficient: 0.6}
  r_palm: {position_m: [$box_distance_m, -0.20, $box_height_m], euler_xyz_deg: [0, -90, 0], friction_coefficient: 0.5}
  l_palm: {position_m: [$box_distance_m, 0.20, $box_height_m],  euler_xyz_deg: [0, -90, 0], friction_coefficient: 0.5}

forces: equilibrium
statics:
  weight_N: 360
  push: {direction: [1, 0, 0]}
  friction_cone: pyramid
  torsion: true

objective: {kind: max_push_force, sense: maximize}

constraints: [torque_limits, ik_exists]
