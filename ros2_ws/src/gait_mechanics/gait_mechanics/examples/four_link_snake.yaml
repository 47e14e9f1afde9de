# Floating four-link snake (dissertation Section 9.1; base variables per errata.md).
id: four_link_snake
title: Floating four-link snake
section: '9.1'
group: SE(2)
base: [alpha1, alpha2, alpha3]
parameters:
  - {name: m, default: 1.0, unit: kg, meaning: 'mass of each link, at its centre'}
  - {name: l, default: 1.0, unit: m, meaning: 'half length of each link'}
define:   # link centres relative to link 2, then their mean (the centre of mass)
  c1x: -l - l*cos(alpha1)
  c1y: -l*sin(alpha1)
  c3x: l + l*cos(alpha2)
  c3y: l*sin(alpha2)
  c4x: c3x + l*cos(alpha2) + l*cos(alpha2 + alpha3)
  c4y: c3y + l*sin(alpha2) + l*sin(alpha2 + alpha3)
  gx: (c1x + c3x + c4x)/4
  gy: (c1y + c3y + c4y)/4
bodies:
  - {name: link1, mass: m, inertia: m*l^2, position: [c1x - gx, c1y - gy], orientation: alpha1}
  - {name: link2, mass: m, inertia: m*l^2, position: [-gx, -gy], orientation: 0}
  - {name: link3, mass: m, inertia: m*l^2, position: [c3x - gx, c3y - gy], orientation: alpha2}
  - {name: link4, mass: m, inertia: m*l^2, position: [c4x - gx, c4y - gy],
     orientation: alpha2 + alpha3}
joint_limits: [[-11*pi/12, 11*pi/12], [-11*pi/12, 11*pi/12], [-11*pi/12, 11*pi/12]]
notes: Body frame at the COM, x along link 2 (errata.md).
