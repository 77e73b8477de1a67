# The paper's humanoid18 (humanoid18.yaml) with a waist: a pitch joint between the body and a
# torso that carries both shoulders (tests/test_joint_design.py, problems/paper-case1-waist.yaml).
# The waist lies on both arms' chains, so a problem locks it or designs it (joints.design): the
# IK solves each chain alone. At a zero waist angle it is the paper robot.
name: humanoid19-waist
base: body

joints:
  # right leg
  - {number: 1,  name: r_hip_yaw,      parent: body,          origin_m: [0.0, -0.08, -0.20], axis: [0, 0, 1],  torque_max_Nm: 57.8}
  - {number: 2,  name: r_hip_roll,     parent: r_hip_yaw,     origin_m: [0, 0, 0],           axis: [1, 0, 0],  torque_max_Nm: 189.8}
  - {number: 3,  name: r_hip_pitch,    parent: r_hip_roll,    origin_m: [0, 0, 0],           axis: [0, -1, 0], torque_max_Nm: 189.8, position_limits_deg: [-120, 120]}
  - {number: 4,  name: r_knee_pitch,   parent: r_hip_pitch,   length_m: 0.25,                axis: [0, -1, 0], torque_max_Nm: 227.8, position_limits_deg: [-150, 0]}
  - {number: 5,  name: r_ankle_pitch,  parent: r_knee_pitch,  length_m: 0.25,                axis: [0, -1, 0], torque_max_Nm: 189.8, position_limits_deg: [-90, 90]}
  - {number: 6,  name: r_ankle_roll,   parent: r_ankle_pitch, origin_m: [0, 0, 0],           axis: [1, 0, 0],  torque_max_Nm: 189.8}
  # left leg
  - {number: 7,  name: l_hip_yaw,      parent: body,          origin_m: [0.0, 0.08, -0.20],  axis: [0, 0, 1],  torque_max_Nm: 57.8}
  - {number: 8,  name: l_hip_roll,     parent: l_hip_yaw,     origin_m: [0, 0, 0],           axis: [1, 0, 0],  torque_max_Nm: 189.8}
  - {number: 9,  name: l_hip_pitch,    parent: l_hip_roll,    origin_m: [0, 0, 0],           axis: [0, 1, 0],  torque_max_Nm: 189.8, position_limits_deg: [-120, 120]}
  - {number: 10, name: l_knee_pitch,   parent: l_hip_pitch,   length_m: 0.25,                axis: [0, 1, 0],  torque_max_Nm: 227.8, position_limits_deg: [0, 150]}
  - {number: 11, name: l_ankle_pitch,  parent: l_knee_pitch,  length_m: 0.25,                axis: [0, 1, 0],  torque_max_Nm: 189.8, position_limits_deg: [-90, 90]}
  - {number: 12, name: l_ankle_roll,   parent: l_ankle_pitch, origin_m: [0, 0, 0],           axis: [1, 0, 0],  torque_max_Nm: 189.8}
  # waist: the torso carries both arms
  - {number: 19, name: waist_pitch,    parent: body,          origin_m: [0, 0, 0],           axis: [0, 1, 0],  torque_max_Nm: 100.0, position_limits_deg: [-30, 30]}
  # right arm
  - {number: 13, name: r_shoulder_pitch, parent: waist_pitch,             origin_m: [0.0, -0.20, 0.10], axis: [0, -1, 0], torque_max_Nm: 57.8, position_limits_deg: [-180, 180]}
  - {number: 14, name: r_elbow_pitch,    parent: r_shoulder_pitch, length_m: 0.20,               axis: [0, -1, 0], torque_max_Nm: 57.8, position_limits_deg: [0, 150]}
  - {number: 15, name: r_wrist_pitch,    parent: r_elbow_pitch,    length_m: 0.20,               axis: [0, -1, 0], torque_max_Nm: 57.8, position_limits_deg: [-90, 90]}
  # left arm
  - {number: 16, name: l_shoulder_pitch, parent: waist_pitch,             origin_m: [0.0, 0.20, 0.10],  axis: [0, 1, 0],  torque_max_Nm: 57.8, position_limits_deg: [-180, 180]}
  - {number: 17, name: l_elbow_pitch,    parent: l_shoulder_pitch, length_m: 0.20,               axis: [0, 1, 0],  torque_max_Nm: 57.8, position_limits_deg: [-150, 0]}
  - {number: 18, name: l_wrist_pitch,    parent: l_elbow_pitch,    length_m: 0.20,               axis: [0, 1, 0],  torque_max_Nm: 57.8, position_limits_deg: [-90, 90]}

# Contact frames. Soles: 0.10 m below the ankle, flat. Palms: 0.10 m past the wrist (forearm
# 0.20 + hand 0.10 = 0.30, MODEL.md); the palm frame's z axis is the hand's long axis, so a
# horizontal hand pointing forward has the palm frame pitched by -90 deg in the world.
# support_rectangle: the sole's area in its own frame (x along the foot), for the statics.
contacts:
  - {name: r_sole, limb: right_leg, kind: sole, parent: r_ankle_roll, length_m: 0.10, support_rectangle: {length_m: 0.20, width_m: 0.10}}
  - {name: l_sole, limb: left_leg,  kind: sole, parent: l_ankle_roll, length_m: 0.10, support_rectangle: {length_m: 0.20, width_m: 0.10}}
  - {name: r_palm, limb: right_arm, kind: palm, parent: r_wrist_pitch, length_m: 0.10}
  - {name: l_palm, limb: left_arm,  kind: palm, parent: l_wrist_pitch, length_m: 0.10}
