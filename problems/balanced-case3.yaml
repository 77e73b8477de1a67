# Balanced case 3 (issue 11 item 2): the paper's case-3 objective, maximize the minimum remaining
# torque F = min_i (tau_max_i - |tau_i|) (Table 5), with the contact wrenches solved from statics
# instead of the paper's fixed forces (which leave 113 Nm of moment unbalanced at the initial
# posture). At each posture the wrenches are those that maximize F itself (an LP: maximize t
# with t <= tau_max_i -+ tau_i) while balancing the weight (360 N at the COG) and a 120 N push
# along +x, within friction pyramids (mu 0.6 soles / 0.5 palms), each sole's centre of pressure
# in its foot, the soles' torsion bound and the torque limits of Table 4.
# Robot, contacts and bounds as problems/paper-case3.yaml and push-max.yaml (Tables 2-4).
name: balanced-case3
description: >-
  Case 3 balanced: maximize the minimum remaining torque min (tau_max - |tau|) over the body pose
  (Px, Pz, Ry), contact wrenches chosen per posture to maximize it under equilibrium (weight
  360 N, a 120 N push along +x, friction pyramids mu 0.6 soles / 0.5 palms, CoP in the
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
  push: {direction: [1, 0, 0], force_N: 120}
  friction_cone: pyramid
  torsion: true

objective: {kind: min_remaining_torque, sense: maximize}

constraints: [torque_limits, ik_exists]
