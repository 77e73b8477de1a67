# Unitree G1 (29 DOF, rev 1.0) from example-robot-data (pip install -e ".[robots]"; the URDF is named
# inside the installed distribution, never copied here). Base: pelvis (the body pose places it).
# Total mass 33.341 kg (35 URDF links, fixed ones merged into the moving link above them).
# Joints (number name [lower, upper] deg, effort Nm = torque limit), URDF order:
#   1-6   left_hip_pitch [-145, 165] 88, left_hip_roll [-30, 170] 139, left_hip_yaw [-158, 158] 88,
#         left_knee [-5, 165] 139, left_ankle_pitch [-50, 30] 35, left_ankle_roll [-15, 15] 35
#   7-12  right_hip_pitch [-145, 165] 88, right_hip_roll [-170, 30] 139, right_hip_yaw [-158, 158] 88,
#         right_knee [-5, 165] 139, right_ankle_pitch [-50, 30] 35, right_ankle_roll [-15, 15] 35
#   13-15 waist_yaw [-150, 150] 88, waist_roll [-29.8, 29.8] 35, waist_pitch [-29.8, 29.8] 35
#   16-22 left_shoulder_pitch [-177, 153] 25, left_shoulder_roll [-91, 129] 25, left_shoulder_yaw [-150, 150] 25,
#         left_elbow [-60, 120] 25, left_wrist_roll [-113, 113] 25, left_wrist_pitch [-92.5, 92.5] 5,
#         left_wrist_yaw [-92.5, 92.5] 5
#   23-29 right_shoulder_pitch [-177, 153] 25, right_shoulder_roll [-129, 91] 25, right_shoulder_yaw [-150, 150] 25,
#         right_elbow [-60, 120] 25, right_wrist_roll [-113, 113] 25, right_wrist_pitch [-92.5, 92.5] 5,
#         right_wrist_yaw [-92.5, 92.5] 5
#   (every name ends in _joint in the URDF and here: left_hip_pitch_joint, ...)
# Contact chains (base -> contact): r_sole: joints 7-12 (6); l_sole: 1-6 (6); r_palm: 13-15 (waist) then 23-29
# (10); l_palm: 13-15 then 16-22 (10): the three waist joints are shared by both arm chains.
# At zero angles (pelvis at the origin) the soles are flat at z = -0.7919 m, y = -+0.1185 m, and the forearms
# point forward (elbows bent 90 deg): the palm points at x 0.30 m, z 0.095 m, y -+0.15 m.
# Contact frames, chosen from the URDF's geometry (meshes are not read by posture-opt):
#   soles: on the ankle roll link, at the centre of its four collision spheres' footprint (x -0.05..0.12,
#     y -+0.025, sphere bottoms z -0.035): origin [0.035, 0, -0.035], rectangle 0.17 x 0.05 m (the narrower,
#     heel, spacing); frame axes = the link's (flat, x along the foot).
#   palms: on the rubber hand (fixed to the wrist yaw link), 0.07 m along the hand from its mount, a point
#     contact whose +z (the direction the object pushes on the hand) is into the palm: the hand's -y for the
#     right hand, +y for the left (the fingers curl toward the body's midline at zero angles, so the palms
#     face each other; the hand mesh spans y -0.019..0.048 in the right hand's frame).
name: g1_29dof
urdf: {package: example-robot-data, path: robots/g1_description/urdf/g1_29dof_rev_1_0.urdf}
base: pelvis
contacts:
  - {name: r_sole, limb: right_leg, kind: sole, parent: right_ankle_roll_link, origin_m: [0.035, 0, -0.035],
     support_rectangle: {length_m: 0.17, width_m: 0.05}}
  - {name: l_sole, limb: left_leg, kind: sole, parent: left_ankle_roll_link, origin_m: [0.035, 0, -0.035],
     support_rectangle: {length_m: 0.17, width_m: 0.05}}
  - {name: r_palm, limb: right_arm, kind: palm, parent: right_rubber_hand, origin_m: [0.07, 0, 0], euler_xyz_deg: [90, 0, 0]}
  - {name: l_palm, limb: left_arm, kind: palm, parent: left_rubber_hand, origin_m: [0.07, 0, 0], euler_xyz_deg: [-90, 0, 0]}
