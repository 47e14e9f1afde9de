# Pivoting three-link snake, the Lego robot (dissertation Section 7.1.3; errata.md conventions).
id: pivoting_snake
title: Pivoting three-link snake
section: 7.1.3
group: SO(2)
base: [alpha1, alpha2]
parameters:
  - {name: m, default: 1.0, unit: kg, meaning: 'each of the four point masses'}
  - {name: L, default: 1.0, unit: m, meaning: 'half length of the middle link'}
  - {name: R, default: 1.0, unit: m, meaning: 'length of each outer link'}
bodies:
  - {name: middle_front_end, mass: m, inertia: 0, position: [L, 0], orientation: 0}
  - {name: middle_rear_end, mass: m, inertia: 0, position: [-L, 0], orientation: 0}
  - {name: front_tip, mass: m, inertia: 0, position: [L + R*cos(alpha1), R*sin(alpha1)],
     orientation: alpha1}
  - {name: rear_tip, mass: m, inertia: 0, position: [-L + R*cos(alpha2), R*sin(alpha2)],
     orientation: alpha2}
joint_limits: [[-pi/18, pi + pi/18], [-pi/18, pi + pi/18]]
notes: Both joint angles counter-clockwise from the middle link, straight at (0, pi).
