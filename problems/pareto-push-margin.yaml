# Pareto (issue 11): the push a posture holds against the torque margin it keeps while holding it.
# push-max's robot, contacts, bounds and statics. A point is a posture theta holding a push P in
# [0, F*(theta)] (F* its largest push); objective 1 is P [N], objective 2 the largest minimum
# remaining torque min_i (tau_max_i - |tau_i|) [Nm] of wrenches that balance the weight and P
# (one LP at (theta, P): posture_opt/push_tradeoff.py). A posture alone is taken at P = F*(theta).
name: pareto-push-margin
description: >-
  Trade-off of the push along +x a posture holds and the torque margin it keeps while holding it. A point is a
  body pose (Px, Pz, Ry) with a push P between 0 and its largest push; objective 1 is P, objective 2 the
  largest minimum remaining joint torque of contact wrenches from equilibrium with that push (weight 360 N,
  inscribed friction pyramids mu 0.6 soles / 0.5 palms, CoP in the 20 x 10 cm feet, sole torsion bounded),
  within the torque limits of Table 4.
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

objectives:
  - {kind: max_push_force, sense: maximize}   # the primary: single-objective solvers maximize it
  - {kind: min_remaining_torque, sense: maximize}   # of the wrenches that balance the push P

constraints: [torque_limits, ik_exists]
