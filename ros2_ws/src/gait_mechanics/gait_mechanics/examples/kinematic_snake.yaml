# Three-link kinematic snake (dissertation Section 7.2.1, standard angles of erratum 9).
id: kinematic_snake
title: Three-link kinematic snake
section: 7.2.1
group: SE(2)
base: [alpha1, alpha2]
parameters:
  - {name: L, default: 1.0, unit: m, meaning: 'half length of the middle link'}
  - {name: R, default: 1.0, unit: m, meaning: 'distance from a joint to its outer wheel set'}
  - {name: m, default: 1.0, unit: kg, meaning: 'point mass at each wheel set (no effect on motion)'}
define:
  rear_x: -L - R*cos(alpha1)
  rear_y: -R*sin(alpha1)
  front_x: L + R*cos(alpha2)
  front_y: R*sin(alpha2)
bodies:
  - {name: rear_wheel_set, mass: m, inertia: 0, position: [rear_x, rear_y], orientation: alpha1}
  - {name: middle_wheel_set, mass: m, inertia: 0, position: [0, 0], orientation: 0}
  - {name: front_wheel_set, mass: m, inertia: 0, position: [front_x, front_y],
     orientation: alpha2}
wheels:
  - {name: rear, point: [rear_x, rear_y], direction: alpha1}
  - {name: middle, point: [0, 0], direction: 0}
  - {name: front, point: [front_x, front_y], direction: alpha2}
joint_limits: [[-11*pi/12, 11*pi/12], [-11*pi/12, 11*pi/12]]
notes: Standard (counter-clockwise) joint angles of erratum 9.
