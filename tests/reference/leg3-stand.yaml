# Known by hand: standing on the sole at the origin, 100 N up on the sole, the hip 0.4 m above
# the ankle. Torques: hip 100 |Px|, knee 100 |x_knee|, ankle 0 (it sits above the sole), with
# x_knee = Px/2 + 0.4 h / L, L = sqrt(Px^2 + 0.16), h = sqrt(0.25^2 - L^2/4). The sum of |torque|
# rises on both sides of Px = 0 (slopes 1.5 and about 0.5 per m x 100 N), so Px* = 0 and
# F* = 100 h(0) = 15 Nm (knee 0.15 m in front of the hip-ankle line).
name: leg3-stand
robot: leg3.yaml
body_pose:
  design:
    Px: {lower: -0.1, upper: 0.1, unit: m, initial: 0.05}
  fixed: {Py: 0.0, Pz: 0.5, Rx: 0.0, Ry: 0.0, Rz: 0.0}
contacts:
  sole: {position_m: [0.0, 0.0, 0.0], force_N: [0, 0, 100]}
objective: {kind: sum_torque}
