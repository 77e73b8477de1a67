# The hostile corpus: every file here must give exit status 2 from `posture-opt validate` with a
# clean message (tests/test_hostile_inputs.py). Per file: the fragments its message must hold,
# the key it must name (where there is one), its line, and how many error lines (default 1).
# isolate: run in a subprocess with a memory and time limit (the file once exhausted memory or
# the recursion limit in-process).
alias-bomb.yaml: {expect: ["aliases expanding to at most 10,000 values"], key: "e[0][2][0][6][7]", isolate: true}
recursive-alias.yaml: {expect: ["recursive alias"], key: "name[1]", line: 2}
deep-flow.yaml: {expect: ["at most 64 levels of nesting"], line: 2, isolate: true}
deep-block.yaml: {expect: ["at most 64 levels of nesting"]}
huge-integer.yaml: {expect: ["a value YAML can read", "4300 digits"], key: body_pose.design.Px.upper, line: 7}
bad-date.yaml: {expect: ["a value YAML can read", "month must be in 1..12"], key: name, line: 2}
boolean-upper.yaml: {expect: ["expected a number, found a boolean (yes)"], key: body_pose.design.Px.upper, line: 6}
boolean-force.yaml: {expect: ["expected a number, found a boolean (on)"], key: "contacts.r_sole.force_N[1]", line: 11}
quoted-number.yaml: {expect: ["expected a number, found the string '0.75'"], key: body_pose.design.Pz.initial}
short-vector.yaml: {expect: ["expected 3 numbers, found 2: [0.0, -0.08]"], key: contacts.r_sole.position_m, line: 11}
long-vector.yaml: {expect: ["expected 3 numbers, found 4"], key: contacts.r_palm.euler_xyz_deg}
scalar-vector.yaml: {expect: ["expected a list of 3 numbers, found 0.15"], key: contacts.l_sole.position_m}
four-errors.yaml:
  expect: ["expected a number, found the string 'high'", "expected 3 numbers, found 2", "a force component in [-1e6, 1e6] N, found 1e300",
           "one of 'torque_limits' or 'ik_exists', found 'torque_limit'"]
  key: body_pose.design.Pz.upper
  line: 7
  errors: 4
huge-force.yaml: {expect: ["a force component in [-1e6, 1e6] N, found -1e300"], key: "contacts.r_palm.force_N[0]"}
huge-moment.yaml: {expect: ["a moment component in [-1e6, 1e6] Nm, found 1e300"], key: "contacts.r_palm.moment_Nm[1]"}
huge-position.yaml: {expect: ["a length in [-100, 100] m, found 1e300"], key: "contacts.l_sole.position_m[0]"}
huge-bound.yaml: {expect: ["a position in [-100, 100] m, found -1e300"], key: body_pose.design.Px.lower}
huge-angle-bound.yaml: {expect: ["an angle in [-360, 360] deg, found -1e300"], key: body_pose.design.Ry.lower}
huge-fixed.yaml: {expect: ["Py in [-100, 100] m, found 1e300"], key: body_pose.fixed}
huge-friction.yaml: {expect: ["a friction coefficient in [0, 10], found 1e300"], key: contacts.r_sole.friction_coefficient}
huge-weight.yaml: {expect: ["a weight in (0, 1e6] N, found 1e300"], key: statics.weight_N}
huge-push-direction.yaml: {expect: ["a direction component in [-1e6, 1e6], found 1e300"], key: "statics.push.direction[0]", errors: 2}
huge-reference.yaml: {expect: ["a torque in [-1e6, 1e6] Nm, found 1e300"], key: reference.joint_torques_Nm.3}
exp-float-tolerance-typo.yaml: {expect: ["unknown key 'tolerence'"], key: tolerence, line: 15}
robot-is-a-directory.yaml: {expect: ["a path to a robot file", "a directory"], key: robot, line: 3}
robot-missing.yaml: {expect: ["which does not exist"], key: robot, line: 3}
missing-robot-key.yaml: {expect: ["expected this key to be present, found nothing"], key: robot}
empty-contacts.yaml: {expect: ["expected at least 1 entry, found 0"], key: contacts, line: 10}
contacts-list.yaml: {expect: ["expected a mapping, found ['r_sole', 'l_sole']"], key: contacts, line: 10}
tagged-mapping.yaml: {expect: ["a plain mapping (no YAML tag)", "python/object/apply:os.system"], key: body_pose, line: 2}
mapping-key.yaml: {expect: ["expected a plain key, found a list"]}
duplicate-key.yaml: {expect: ["each key once, found a duplicate key"], key: name, line: 3}
empty.yaml: {expect: ["a YAML mapping, found an empty file"]}
top-level-list.yaml: {expect: ["a YAML mapping at the top level"], line: 1}
truncated.yaml: {expect: ["expected a mapping, found an empty value (null)"], key: body_pose.fixed, errors: 2}
latin-1.yaml: {expect: ["expected UTF-8 text, found the byte 0xe9 at column 17"], line: 3}
nul-character.yaml: {expect: ["printable characters", "U+0000"], line: 1}
robot-huge-link.yaml: {expect: ["a length in [-100, 100] m, found 1e300"], key: "contacts[0].length_m", line: 6}
robot-zero-torque.yaml: {expect: ["a torque limit in (0, 1e6] Nm, found 0"], key: "joints[0].torque_max_Nm"}
robot-huge-torque.yaml: {expect: ["a torque limit in (0, 1e6] Nm, found 1e300"], key: "joints[0].torque_max_Nm"}
robot-boolean-number.yaml: {expect: ["expected an integer, found a boolean (yes)"], key: "joints[0].number", line: 4}
robot-huge-axis.yaml: {expect: ["a unit axis vector"], key: "joints[0].axis"}
robot-huge-limits.yaml: {expect: ["an angle in [-360, 360] deg, found -1e300"], key: "joints[0].position_limits_deg[0]", errors: 2}
robot-two-tree-errors.yaml: {expect: ["'hip' again", "joint numbers 1..2", "'knee', which does not exist"], key: "joints[1].name", errors: 3}
profile-bracket-key.yaml: {expect: ["unknown key 'de[scription'"], key: "de[scription", line: 3}
profile-boolean-int.yaml: {expect: ["expected an integer, found a boolean (yes)"], key: options.population, line: 3}
profile-quoted-number.yaml: {expect: ["expected a number, found the string '0.5'"], key: options.cx_probability}
