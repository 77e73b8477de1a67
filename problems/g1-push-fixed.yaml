# The Unitree G1 (problems/robots/g1.yaml, example-robot-data; 29 joints, 33.34 kg) pushing a box
# with both palms, soles flat on the ground, under gravity, with fixed contact forces as in the
# paper: the posture with the most torque to spare, F = sum_i (1 - (tau_i / tau_max_i)^2) over all
# 29 joints (the paper's case 1: smooth, and its optimum a posture, where a min over the joints
# would be flat in every direction that leaves its binding joint alone). reports/g1-push/.
#
# Stance and box (world: x forward, z up, ground z = 0): the soles flat (rpy 0) side by side at
# x = 0, y = -+0.1185 m (the hips' width at zero angles); the palms flat on the box's front face
# at x = 0.34 m, y = -+0.15 m, z = 0.80 m (chest height, below the shoulders at about 1.0 m),
# facing forward: the palm frame's z (into the palm, the direction the box pushes on the hand)
# is world -x, rpy (0, -90, gamma) with gamma = -+150 deg turning the fingers down and 30 deg
# outward. That is where the arm reaches them comfortably from the initial posture (a damped
# least-squares fit of the arm to palm frames facing +x, regularized towards zero angles, turned
# the fingers 26 deg outward; every free joint is at least 14.9 deg inside its limits there, the
# ankle rolls at 0 of +-15 deg the closest).
#
# Square chains (ik_choice.py: each chain's free joints = its contact's closure rows):
# - the three waist joints serve both arm chains, which the IK solves one at a time: locked at 0
#   (the torso upright on the pelvis);
# - an arm has 7 joints for a palm's 6 surface rows: the wrist roll is locked at 0. The shoulder
#   yaw turns the forearm as the wrist roll would (the elbow is bent 40-50 deg), so the arm keeps
#   its reach. Locking the wrist pitch or the wrist yaw instead leaves the palm's turn in the box's
#   plane nearly uncontrollable (the chain Jacobian's smallest singular value 0.005 or 0.001
#   against 0.03 here), and locking the shoulder yaw puts the wrist yaw at its limit;
# - each leg's 6 joints meet its sole's 6 rows.
# Locked joints still carry torque, within their limits like every joint.
#
# Forces (world, on the robot, at the contact points): a 25 N push on each palm, (-25, 0, 0); the
# soles carry the weight M g = 33.341 kg x 9.81 = 327.077 N, half each, and the friction that holds
# the push, (25, 0, 163.538) each, with the moment (0, 9.78, 0) Nm each that balances the push's
# moment about the whole-body COM at the initial posture (COM at x 0.062 m, z 0.658 m): each
# sole's centre of pressure 6.0 cm behind its centre, inside the 8.5 cm half-length. (The paper's
# forces balance no moment; these balance every one at the initial posture; elsewhere the COM
# moves and a small imbalance remains, which `posture-opt statics` reports.)
#
# Design: the pelvis x, height z and pitch Ry (+ leans forward); y, roll and yaw fixed at 0 (the
# problem is symmetric about the x-z plane). Bounds: the pelvis within 10 cm of the feet along x,
# pitched within +-15 deg (the paper's range), from a crouch at 0.64 m to nearly straight knees at
# 0.78 m; below about 0.61 m the ankles reach their -50 deg limit, and a second ridge of near-equal
# F beyond Ry 15 deg and Px 0.10 m (leaning far over the feet) lies outside the box. The initial
# posture: pelvis at (0, 0, 0.72) m, upright, knees bent about 55 deg.
name: g1-push-fixed
description: >-
  Unitree G1 (29 DOF, 33.3 kg) under gravity, soles side by side, palms flat on a box at x 0.34 m,
  z 0.80 m, a 25 N push on each palm and the feet carrying the weight: maximize the rate of
  remaining torque sum (1 - x_i^2) over the pelvis x, z and pitch, within every joint's torque limit.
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
  r_sole: {position_m: [0.0, -0.1185, 0.0], force_N: [25, 0, 163.538], moment_Nm: [0, 9.78, 0],
           friction_coefficient: 0.6}
  l_sole: {position_m: [0.0, 0.1185, 0.0], force_N: [25, 0, 163.538], moment_Nm: [0, 9.78, 0],
           friction_coefficient: 0.6}
  r_palm: {position_m: [0.34, -0.15, 0.80], euler_xyz_deg: [0, -90, -150], force_N: [-25, 0, 0],
           friction_coefficient: 0.5}
  l_palm: {position_m: [0.34, 0.15, 0.80], euler_xyz_deg: [0, -90, 150], force_N: [-25, 0, 0],
           friction_coefficient: 0.5}

objective: {kind: rate_of_remaining_torque, sense: maximize}

constraints: [torque_limits, ik_exists]
