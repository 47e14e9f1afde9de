# Pivoting dynamic model of the RR robot (dissertation Section 7.1.2; fifth mass per erratum 5).
id: rr_pivot
title: Pivoting dynamic model of the RR robot
section: 7.1.2
group: SO(3)
base: [alpha1, alpha2]
parameters:
  - {name: m, default: 1.0, unit: kg, meaning: 'each of the five point masses'}
  - {name: L, default: 1.0, unit: m, meaning: 'half length of the middle link and mast height'}
  - {name: R, default: 1.0, unit: m, meaning: 'length of each outer link'}
bodies:   # point masses: inertia zero, orientation the identity unless given
  - {name: middle_front_end, mass: m, position: [L, 0, 0]}
  - {name: middle_rear_end, mass: m, position: [-L, 0, 0]}
  - name: front_tip
    mass: m
    position: [L, R*cos(alpha1), R*sin(alpha1)]
    orientation: {axis: x, angle: alpha1}
  - name: rear_tip
    mass: m
    position: [-L, R*cos(alpha2), R*sin(alpha2)]
    orientation: {axis: x, angle: alpha2}
  - {name: mast, mass: m, position: [0, 0, L]}
joint_limits: [[-2*pi, 2*pi], [-2*pi, 2*pi]]
notes: Fifth mass at (0, 0, L) (erratum 5); Table 7.3 with erratum 6.
