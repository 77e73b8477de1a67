# Known by hand: the palm at (0.6, 0, 0.5) pushed back by 80 N along -x. Every joint torque is
# 80 N times the height of the joint above the palm, so all vanish -- and min (tau_max - |tau|)
# reaches its bound 50 Nm -- only with the arm straight and horizontal: the shoulder at the
# palm's height, 0.5 m behind it: Px* = 0.1, Pz* = 0.4 (shoulder 0.1 above the body frame).
name: arm3-push
robot: arm3.yaml
body_pose:
  design:
    Px: {lower: 0.05, upper: 0.2, unit: m, initial: 0.15}
    Pz: {lower: 0.3,  upper: 0.5, unit: m, initial: 0.45}
  fixed: {Py: 0.0, Rx: 0.0, Ry: 0.0, Rz: 0.0}
contacts:
  palm: {position_m: [0.6, 0.0, 0.5], euler_xyz_deg: [0, -90, 0], force_N: [-80, 0, 0]}
objective: {kind: min_remaining_torque}
