# simple_humanoid (HRP-2-like, 29 DOF, 130.8 kg) from example-robot-data (pip install -e ".[robots]"; the
# URDF is named inside the installed distribution, never copied here). Base: base_link (the URDF's root,
# fixed to the BODY link, the pelvis: the body pose places it). Brought in with posture-opt inspect and
# targets only (README, "A second humanoid"): `posture-opt inspect` on this file with the contacts left out
# listed the tree's ends (RLEG_ANKLE_R -> link r_ankle, RARM_WRIST_R -> r_wrist, and the left's).
#
# The URDF as shipped (kept as it is: the wrapper adds contact frames, it changes no joint): its left
# side's position limits sit one joint down the chain from the right's (LLEG_HIP_P has the hip roll's
# [-20, 90] deg, LLEG_KNEE the hip yaw's [-120, 40], LARM_ELBOW the shoulder yaw's [-139, 139],
# LARM_WRIST_Y the elbow's [-128, 0.2], ...), the ankle pitches allow [0, 150] deg only, and every link's
# inertia is 1 kg m^2 (a static model reads masses and centres of mass only). `posture-opt inspect` shows it.
#
# Contact frames (the URDF has no sole or gripper links: "FIXME: fill missing data: sole, gripper"):
#   soles: on the ankle links, 0.105 m below the ankle (the SRDF's anklePosition z), frame axes = the link's
#     (flat, x along the foot); support rectangle 0.25 x 0.14 m (the SRDF's foot size: x 0.25, y 0.14).
#   palms: on the wrist links, 0.10 m below the wrist along the hand (the hand link's centre of mass), +z
#     into the palm (the direction an object pushes on the hand), the palms facing the body's midline at
#     zero angles: the right hand's -y (euler_xyz_deg [90, 0, 0]), the left's +y ([-90, 0, 0]): mirror images.
name: simple_humanoid
urdf: {package: example-robot-data, path: robots/simple_humanoid_description/urdf/simple_humanoid.urdf}
contacts:
  - {name: r_sole, limb: right_leg, kind: sole, parent: r_ankle, origin_m: [0, 0, -0.105],
     support_rectangle: {length_m: 0.25, width_m: 0.14}}
  - {name: l_sole, limb: left_leg, kind: sole, parent: l_ankle, origin_m: [0, 0, -0.105],
     support_rectangle: {length_m: 0.25, width_m: 0.14}}
  - {name: r_palm, limb: right_arm, kind: palm, parent: r_wrist, origin_m: [0, 0, -0.10], euler_xyz_deg: [90, 0, 0]}
  - {name: l_palm, limb: left_arm, kind: palm, parent: l_wrist, origin_m: [0, 0, -0.10], euler_xyz_deg: [-90, 0, 0]}
