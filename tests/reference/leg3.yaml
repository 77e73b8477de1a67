# A reference robot: one planar 3-link leg under a body (right-leg conventions of humanoid18).
name: leg3
base: body
joints:
  - {number: 1, name: hip,   parent: body, origin_m: [0, 0, 0], axis: [0, -1, 0], torque_max_Nm: 100.0, position_limits_deg: [-120, 120]}
  - {number: 2, name: knee,  parent: hip,  length_m: 0.25,      axis: [0, -1, 0], torque_max_Nm: 100.0, position_limits_deg: [-150, 0]}
  - {number: 3, name: ankle, parent: knee, length_m: 0.25,      axis: [0, -1, 0], torque_max_Nm: 100.0, position_limits_deg: [-90, 90]}
contacts:
  - {name: sole, limb: leg, kind: sole, parent: ankle, length_m: 0.10}
