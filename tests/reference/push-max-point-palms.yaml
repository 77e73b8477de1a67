# Push-max with point palms (tests/test_point_contacts.py): problems/push-max.yaml on the paper
# robot whose palms are point contacts (tests/reference/humanoid18-point-palms.yaml), wrists locked
# at 0 (the arms' square chains), the palm targets where a straight hand reaches them. Each palm
# takes a force (3 unknowns) in a friction pyramid about its contact normal, the target frame's +z
# (rpy [0, -90, 0]: -x, the object pushes the palm back); the soles take wrenches as in push-max.
name: push-max-point-palms
robot: humanoid18-point-palms.yaml

body_pose:
  design:
    Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}
    Pz: {lower: 0.6,  upper: 0.8,  unit: m,   initial: 0.75}
    Ry: {lower: -15,  upper: 15,   unit: deg, initial: 0.0}
  fixed: {Py: 0.0, Rx: 0.0, Rz: 0.0}

joints:
  locked: {r_wrist_pitch: 0, l_wrist_pitch: 0}

contacts:
  r_sole: {position_m: [0.0, -0.08, 0.0],  euler_xyz_deg: [0, 0, 0],   friction_coefficient: 0.6}
  l_sole: {position_m: [0.15, 0.08, 0.0],  euler_xyz_deg: [0, 0, 0],   friction_coefficient: 0.6}
  r_palm: {position_m: [0.45, -0.20, 0.70], euler_xyz_deg: [0, -90, 0], friction_coefficient: 0.5}
  l_palm: {position_m: [0.45, 0.20, 0.70],  euler_xyz_deg: [0, -90, 0], friction_coefficient: 0.5}

forces: equilibrium
statics:
  weight_N: 360
  push: {direction: [1, 0, 0]}
  friction_cone: pyramid
  torsion: true

objective: {kind: max_push_force, sense: maximize}

constraints: [torque_limits, ik_exists]
