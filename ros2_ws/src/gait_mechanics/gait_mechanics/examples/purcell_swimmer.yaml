# Purcell's three-link swimmer (low Reynolds number, resistive force theory).
# Links tail (1) to head (3), alpha_i = theta_{i+1} - theta_i; frame at the middle link's
# centre, x towards the head.
id: purcell_swimmer
title: Purcell's three-link swimmer
section: low Reynolds number
group: SE(2)
base: [alpha1, alpha2]
parameters:
  - {name: length, default: 1.0, unit: m, meaning: 'total length of the three equal links'}
  - {name: drag_ratio, default: 2.0, meaning: 'lateral over longitudinal drag coefficient'}
  - {name: c, default: 1.0, unit: N s/m^2, meaning: 'longitudinal drag per unit length'}
define:
  a: length/3
drag:
  - {name: tail, length: a, position: [-a/2 - a/2*cos(alpha1), a/2*sin(alpha1)],
     orientation: -alpha1, c: c, drag_ratio: drag_ratio}
  - {name: middle, length: a, position: [0, 0], orientation: 0, c: c, drag_ratio: drag_ratio}
  - {name: head, length: a, position: [a/2 + a/2*cos(alpha2), a/2*sin(alpha2)],
     orientation: alpha2, c: c, drag_ratio: drag_ratio}
joint_limits: [[-11*pi/12, 11*pi/12], [-11*pi/12, 11*pi/12]]
notes: Body frame at the middle link centre, x towards the head; resistive force theory.
