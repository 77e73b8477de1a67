# Push-max with a tie-break (issue 11 item 4; otherwise problems/push-max.yaml): the body pose
# that lets the robot push the object hardest along +x, the least joint motion among those.
# The paper's robot, contacts and bounds (Tables 2-4), but the contact forces are not fixed:
# at each posture the contact wrenches are solved from whole-body statics (weight 360 N at the
# COG, friction pyramids, each sole's centre of pressure inside its foot, torque limits), and
# the objective is the largest push they allow (a linear program per posture).
name: push-max-least-motion
description: >-
  Maximize the largest push along +x over the body pose (Px, Pz, Ry), contact wrenches from
  equilibrium (weight 360 N, inscribed friction pyramids mu 0.6 soles / 0.5 palms, CoP in the
  20 x 10 cm feet, sole torsion bounded), within the torque limits of Table 4.
robot: robots/humanoid18.yaml

body_pose:
  design:
    Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}
    Pz: {lower: 0.6,  upper: 0.8,  unit: m,   initial: 0.75}
    Ry: {lower: -15,  upper: 15,   unit: deg, initial: 0.0}
  fixed: {Py: 0.0, Rx: 0.0, Rz: 0.0}

# World poses of the contact frames. No force_N: the wrenches are solved per posture.
contacts:
  r_sole: {position_m: [0.0, -0.08, 0.0],        euler_xyz_deg: [0, 0, 0],   friction_coefficient: 0.6}
  l_sole: {position_m: [0.15, 0.08, 0.0],        euler_xyz_deg: [0, 0, 0],   friction_coefficient: 0.6}
  r_palm: {position_m: [0.5164213562, -0.20, 0.7085786438], euler_xyz_deg: [0, -90, 0], friction_coefficient: 0.5}
  l_palm: {position_m: [0.5164213562, 0.20, 0.7085786438],  euler_xyz_deg: [0, -90, 0], friction_coefficient: 0.5}

forces: equilibrium
statics:
  weight_N: 360
  push: {direction: [1, 0, 0]}
  friction_cone: pyramid
  torsion: true

objective: {kind: max_push_force, sense: maximize}

constraints: [torque_limits, ik_exists]

# Choosing within the optimal set (issue 11): among the postures whose push is within 0.001 N of
# the largest, the one whose joints move least from the initial posture (posture_opt/tiebreak.py).
tie_break: {kind: least_motion, tolerance: 0.001}
