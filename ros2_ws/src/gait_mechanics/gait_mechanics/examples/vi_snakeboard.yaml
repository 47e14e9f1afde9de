# Variable inertia snakeboard (dissertation Section 7.4.2; erratum 13 reading of I and IA).
id: vi_snakeboard
title: Variable inertia snakeboard
section: 7.4.2
group: SE(2)
base: [alpha1, alpha2]
parameters:
  - {name: m, default: 1.0, unit: kg, meaning: 'mass at each outer-link tip'}
  - {name: j, default: 1.0, unit: kg m^2, meaning: 'inertia at each outer-link tip'}
  - {name: L, default: 1.0, unit: m, meaning: 'half length of the middle link'}
  - {name: R, default: 1.0, unit: m, meaning: 'length of each outer link'}
  - {name: m_c, default: 0.0, unit: kg, meaning: 'mass of the middle link', positive: false}
  - {name: j_c, default: 0.0, unit: kg m^2, meaning: 'inertia of the middle link', positive: false}
define:
  front_x: L + R*cos(alpha1)
  front_y: R*sin(alpha1)
  back_x: -L - R*cos(alpha2)
  back_y: -R*sin(alpha2)
bodies:
  - {name: middle_link, mass: m_c, inertia: j_c, position: [0, 0], orientation: 0}
  - {name: front_tip, mass: m, inertia: j, position: [front_x, front_y], orientation: alpha1}
  - {name: back_tip, mass: m, inertia: j, position: [back_x, back_y], orientation: alpha2 + pi}
wheels:
  - {name: front, point: [front_x, front_y], direction: alpha1}
  - {name: back, point: [back_x, back_y], direction: alpha2 + pi}
momentum_scaling: 1/sin(alpha1 - alpha2)   # Omega = (w1 x w2) / sin(alpha1 - alpha2)
joint_limits: [[-11*pi/12, 11*pi/12], [-11*pi/12, 11*pi/12]]
parameter_sets:
  ch8_robot: {L: 0.5, R: 1.0, m: 1.0, j: 1.0, m_c: 0.5, j_c: 1/24}
notes: Frame at the middle of the centre link (errata.md); ch8_robot per erratum 22.
