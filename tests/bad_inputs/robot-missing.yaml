# hostile input: robot-missing
name: robot-missing
robot: nowhere.yaml
body_pose:
  design:
    Px: {lower: 0.0,  upper: 0.15, unit: m,   initial: 0.075}
    Pz: {lower: 0.6,  upper: 0.8,  unit: m,   initial: 0.75}
    Ry: {lower: -15,  upper: 15,   unit: deg, initial: 0.0}
  fixed: {Py: 0.0, Rx: 0.0, Rz: 0.0}
contacts:
  r_sole: {position_m: [0.0, -0.08, 0.0], force_N: [80, 0, 180]}
  l_sole: {position_m: [0.15, 0.08, 0.0], force_N: [80, 0, 180]}
  r_palm: {position_m: [0.5164213562, -0.20, 0.7085786438], euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0]}
  l_palm: {position_m: [0.5164213562, 0.20, 0.7085786438],  euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0]}
