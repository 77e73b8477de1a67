# The Unitree G1 (problems/robots/g1.yaml, example-robot-data) standing with bent knees, hands
# forward on a box: the numerical IK's real-humanoid check (tests/test_ik_numeric.py) and benchmark
# (benchmarks/bench_ik.py). The contact targets are the frames at pelvis (0, 0, 0.7416) with hips
# -0.4, knees 0.8, ankles -0.4, shoulders -0.6, elbows 0.6 rad. Square chains: the waist (shared by
# both arms) and the wrist yaws are locked at 0, leaving 6 joints a leg and 6 an arm for the
# 6 rows of each surface contact. The body moves in all of x, z, roll, pitch and yaw.
name: g1-stance
robot: ../../problems/robots/g1.yaml
ik: numerical
joints:
  locked: {waist_yaw_joint: 0, waist_roll_joint: 0, waist_pitch_joint: 0, left_wrist_yaw_joint: 0,
           right_wrist_yaw_joint: 0}
body_pose:
  design:
    Px: {lower: -0.05, upper: 0.05, unit: m, initial: 0.0}
    Pz: {lower: 0.66, upper: 0.76, unit: m, initial: 0.7416116329}
    Rx: {lower: -5, upper: 5, unit: deg, initial: 0.0}
    Ry: {lower: -10, upper: 10, unit: deg, initial: 0.0}
    Rz: {lower: -5, upper: 5, unit: deg, initial: 0.0}
  fixed: {Py: 0.0}
contacts:
  r_sole: {position_m: [0.049245, -0.118506, 0.0], force_N: [20, 0, 163.5]}
  l_sole: {position_m: [0.049245, 0.118506, 0.0], force_N: [20, 0, 163.5]}
  r_palm: {position_m: [0.413937, -0.094654, 0.87035], euler_xyz_deg: [87.311715, 8.964745, -1.04981], force_N: [-20, 0, 0]}
  l_palm: {position_m: [0.413937, 0.094664, 0.87035], euler_xyz_deg: [-87.311715, 8.964745, 1.04981], force_N: [-20, 0, 0]}
objective: {kind: rate_of_remaining_torque, sense: maximize}
constraints: [torque_limits, ik_exists]
