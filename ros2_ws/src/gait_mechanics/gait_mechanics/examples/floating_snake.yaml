# Floating three-link snake (dissertation Section 7.1.1, Table 7.1 read with errata 3-4).
# The same system as the built-in catalog module gait_mechanics.catalog.floating_snake; copy
# this file, give it an id of your own and edit it to describe another robot.
id: floating_snake
title: Floating three-link snake
section: 7.1.1
group: SE(2)
base: [alpha1, alpha2]
parameters:
  - {name: m, default: 1.0, unit: kg, meaning: 'mass of each link, at its centre'}
  - {name: l, default: 1.0, unit: m, meaning: 'half length of each link (links are 2l long)'}
bodies:
  - name: rear
    mass: m
    inertia: m*l^2
    position: [-l - 2/3*l*cos(alpha1) - 1/3*l*cos(alpha2), -2/3*l*sin(alpha1) - 1/3*l*sin(alpha2)]
    orientation: alpha1
  - name: middle
    mass: m
    inertia: m*l^2
    position: [1/3*l*(cos(alpha1) - cos(alpha2)), 1/3*l*(sin(alpha1) - sin(alpha2))]
    orientation: 0
  - name: front
    mass: m
    inertia: m*l^2
    position: [l + 1/3*l*cos(alpha1) + 2/3*l*cos(alpha2), 1/3*l*sin(alpha1) + 2/3*l*sin(alpha2)]
    orientation: alpha2
joint_limits: [[-pi, pi], [-pi, pi]]
notes: Body frame at the COM, x along the middle link; Table 7.1 read with errata 3-4.
