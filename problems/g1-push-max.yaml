# The Unitree G1 (problems/robots/g1.yaml, example-robot-data; 29 joints, 33.34 kg) pushing a box
# with both palms, soles flat on the ground, under gravity: the largest push along +x over the
# pelvis pose, the contact wrenches solved from whole-body statics at each posture. Scene, chains
# and initial posture as problems/g1-push-fixed.yaml (whose header says why); reports/g1-push/.
#
# Stance and box (world: x forward, z up, ground z = 0): the soles flat (rpy 0) side by side at
# x = 0, y = -+0.1185 m (the hips' width at zero angles); the palms flat on the box's front face
# at x = 0.34 m, y = -+0.15 m, z = 0.80 m (chest height, below the shoulders at about 1.0 m),
# facing forward: the palm frame's z (into the palm, the direction the box pushes on the hand)
# is world -x, rpy (0, -90, gamma) with gamma = -+150 deg turning the fingers down and 30 deg
# outward, where the arm reaches them comfortably from the initial posture.
#
# Square chains (ik_choice.py): waist locked (it serves both arms' chains), wrist roll locked in
# each arm (7 joints for a palm's 6 surface rows), legs 6 joints for a sole's 6 rows.
#
# What binds (reports/g1-push/max/): the wrist yaw, 5 Nm, which carries the palm's normal force
# at about 0.11 m (the palm centre lies 0.11 m along the hand from its axis): with the hand's
# pose fixed by the box, that torque does not depend on the posture, so it caps the push at the
# same value wherever nothing else binds first (the optimum is a set); at the upright initial
# posture balance binds first.
name: g1-push-max
description: >-
  Unitree G1 (29 DOF, 33.3 kg) under gravity, soles side by side, palms flat on a box at x 0.34 m,
  z 0.80 m: maximize the largest push along +x over the pelvis x, z and pitch, contact wrenches from
  equilibrium (weight at the whole-body COM, friction pyramids mu 0.6 soles / 0.5 palms, CoP in the
  17 x 5 cm soles, torsion bounded), within every joint's torque limit.
robot: robots/g1.yaml
ik: numerical
gravity: true
joints:
  locked: {waist_yaw_joint: 0, waist_roll_joint: 0, waist_pitch_joint: 0, left_wrist_roll_joint: 0,
           right_wrist_roll_joint: 0}

body_pose:
  design:
    Px: {lower: -0.1, upper: 0.1, unit: m, initial: 0.0}
    Pz: {lower: 0.64, upper: 0.78, unit: m, initial: 0.72}
    Ry: {lower: -15, upper: 15, unit: deg, initial: 0.0}
  fixed: {Py: 0.0, Rx: 0.0, Rz: 0.0}

contacts:
  r_sole: {position_m: [0.0, -0.1185, 0.0], friction_coefficient: 0.6}
  l_sole: {position_m: [0.0, 0.1185, 0.0], friction_coefficient: 0.6}
  r_palm: {position_m: [0.34, -0.15, 0.80], euler_xyz_deg: [0, -90, -150], friction_coefficient: 0.5}
  l_palm: {position_m: [0.34, 0.15, 0.80], euler_xyz_deg: [0, -90, 150], friction_coefficient: 0.5}

forces: equilibrium
statics:
  push: {direction: [1, 0, 0]}
  friction_cone: pyramid
  torsion: true

objective: {kind: max_push_force, sense: maximize}

constraints: [torque_limits, ik_exists]
