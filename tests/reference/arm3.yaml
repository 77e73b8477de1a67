# A reference robot with a known optimum: one planar 3-link arm on a body.
name: arm3
base: body
joints:
  - {number: 1, name: shoulder, parent: body,     origin_m: [0, 0, 0.10], axis: [0, -1, 0], torque_max_Nm: 50.0, position_limits_deg: [-180, 180]}
  - {number: 2, name: elbow,    parent: shoulder, length_m: 0.20,         axis: [0, -1, 0], torque_max_Nm: 50.0, position_limits_deg: [0, 150]}
  - {number: 3, name: wrist,    parent: elbow,    length_m: 0.20,         axis: [0, -1, 0], torque_max_Nm: 50.0, position_limits_deg: [-90, 90]}
contacts:
  - {name: palm, limb: arm, kind: palm, parent: wrist, length_m: 0.10}
