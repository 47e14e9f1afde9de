# Simplified Trikke (dissertation Section 7.3; frame at the wheel of link L, errata.md).
id: trikke
title: Simplified Trikke
section: '7.3'
group: SE(2)
base: [alpha1]
parameters:
  - {name: M_L, default: 1/3, unit: kg, meaning: 'mass of link L with its wheels (lambda_M)'}
  - {name: J_L, default: 3.0, unit: kg m^2, meaning: 'inertia of link L with its wheels (lambda_J)'}
  - {name: L, default: 2.0, unit: m, meaning: 'length of link L, wheel to joint (lambda_L)'}
  - {name: M_R, default: 1.0, unit: kg, meaning: 'mass of link R with its wheels'}
  - {name: J_R, default: 1.0, unit: kg m^2, meaning: 'inertia of link R with its wheels'}
  - {name: R, default: 1.0, unit: m, meaning: 'length of link R, joint to wheel'}
define:
  tip_x: L + R*cos(alpha1)
  tip_y: R*sin(alpha1)
bodies:
  - {name: link_L, mass: M_L, inertia: J_L, position: [0, 0], orientation: 0}
  - {name: link_R, mass: M_R, inertia: J_R, position: [tip_x, tip_y], orientation: alpha1}
wheels:
  - {name: wheel_L, point: [0, 0], direction: 0}
  - {name: wheel_R, point: [tip_x, tip_y], direction: alpha1}
momentum_scaling: [0, 0, 1]     # Omega with third component 1 (7.8)
joint_limits: [[-11*pi/12, 11*pi/12]]
notes: Frame at the wheel of link L (errata.md); Omega third component 1 (7.8).
