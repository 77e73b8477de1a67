# A global optimum in a thin basin along a bound (issue 11 item 1): paper case 2 (minimize the
# std of the torque ratios) under a 1.5x harder push, balanced in x: 120 N back on each palm,
# 120 N forward on each sole (the paper: 80 N). Found by a sweep of case 2's palm forces
# (fx in -20..-160 N, fz in -80..80 N, soles balancing fx): the variants whose IPOPT uniform
# starts missed the 40^3 grid's best cell.
#
# F* = 0.0756634336 (std of the ratios, dimensionless), at Px = 0.0464 m, Pz = 0.600 m (the
# lower bound), Ry = -15 deg (the lower bound): the grid backend, solvers/grid.yaml (40^3 +
# 8 polished branches) and at resolution 80 (80^3 + the same polish), both the same value to
# 1e-10 (tests/test_ipopt_starts.py records it).
name: thin-basin
description: >-
  Paper case 2 (minimize the std of the torque ratios) with 120 N back on each palm and 120 N
  forward on each sole. The shoulder-pitch torques pass through zero near Pz = 0.611 m at
  Ry = -15 deg: minimizing the std rewards |tau| there, so the box splits along that ridge. The
  global optimum (F* = 0.07566343, Px = 0.046 m, Pz = 0.600 m, Ry = -15 deg; right shoulder
  torque positive, the left one its mirror) lies in the strip 0.600 <= Pz < ~0.611 m, about
  5 % of the Pz range, along the Pz and Ry lower bounds; the rest of the box drains to a local
  optimum 0.07810935 (Px = 0.056 m, Pz = 0.624 m, Ry = -15 deg, the signs swapped), 4.4 % of
  the possible improvement worse. IPOPT moves a start off a bound by bound_push (default 1e-2:
  10 mm in Pz, the strip's whole width).
robot: ../../problems/robots/humanoid18.yaml

body_pose:
  design:
    Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}
    Pz: {lower: 0.6,  upper: 0.8,  unit: m,   initial: 0.75}
    Ry: {lower: -15,  upper: 15,   unit: deg, initial: 0.0}
  fixed: {Py: 0.0, Rx: 0.0, Rz: 0.0}

contacts:
  r_sole: {position_m: [0.0, -0.08, 0.0],        euler_xyz_deg: [0, 0, 0],   force_N: [120, 0, 180]}
  l_sole: {position_m: [0.15, 0.08, 0.0],        euler_xyz_deg: [0, 0, 0],   force_N: [120, 0, 180]}
  r_palm: {position_m: [0.5164213562, -0.20, 0.7085786438], euler_xyz_deg: [0, -90, 0], force_N: [-120, 0, 0]}
  l_palm: {position_m: [0.5164213562, 0.20, 0.7085786438],  euler_xyz_deg: [0, -90, 0], force_N: [-120, 0, 0]}

objective: {kind: torque_ratio_std, sense: minimize}

constraints: [torque_limits, ik_exists]
