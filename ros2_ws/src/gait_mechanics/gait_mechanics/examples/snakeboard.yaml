# Original snakeboard (dissertation Section 7.4.1; frame at the board centre, errata.md).
id: snakeboard
title: Snakeboard
section: 7.4.1
group: SE(2)
base: [alpha1, alpha2]
parameters:
  - {name: M, default: 1.0, unit: kg, meaning: 'mass of the whole system'}
  - {name: L, default: 1.0, unit: m, meaning: 'half length of the board'}
  - {name: J, default: 0.25, unit: kg m^2, meaning: 'inertia of the board'}
  - {name: J_r, default: 0.5, unit: kg m^2, meaning: 'inertia of the rotor'}
  - {name: J_w, default: 0.125, unit: kg m^2, meaning: 'inertia of each wheel set'}
bodies:
  - {name: board, mass: M, inertia: J, position: [0, 0], orientation: 0}
  - {name: rotor, mass: 0, inertia: J_r, position: [0, 0], orientation: alpha2}
  - {name: front_wheel_set, mass: 0, inertia: J_w, position: [L, 0], orientation: alpha1}
  - {name: back_wheel_set, mass: 0, inertia: J_w, position: [-L, 0], orientation: -alpha1}
wheels:
  - {name: front, point: [L, 0], direction: alpha1}
  - {name: back, point: [-L, 0], direction: -alpha1}
momentum_scaling: [0, 0, 1]     # Omega with third component 1 (7.17)
joint_limits: [[-pi/2, pi/2], [-2*pi, 2*pi]]
notes: Frame at the board centre (errata.md); Omega third component 1 (7.17).
