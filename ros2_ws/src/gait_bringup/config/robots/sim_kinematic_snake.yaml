# Simulated robot for the mechanics-core system kinematic_snake: the mock bridge (digital twin)
# drives it. Joint 0 is (alpha1, alpha2) = (pi/2, pi/2), the centre of the Table 7.6 gaits:
# the straight snake (0, 0) lies on the singular line alpha1 = -alpha2 (errata 9), where the
# twin could not start.
robot: sim_kinematic_snake
description: "Simulated Three-link kinematic snake on wheels (Sec. 7.2.1)"
system: kinematic_snake
parameter_set: default
parameters: {}
joints:
  - name: joint1
    base_variable: alpha1
    scale: 1.0
    offset: -1.5707963267948966     # joint = alpha - pi/2
    direction: 1
    limits: {position: [-6.3, 6.3], velocity: 20.0, acceleration: 200.0}
  - name: joint2
    base_variable: alpha2
    scale: 1.0
    offset: -1.5707963267948966     # joint = alpha - pi/2
    direction: 1
    limits: {position: [-6.3, 6.3], velocity: 20.0, acceleration: 200.0}
planner: {default_period: 4.0, knot_spacing: 0.02, max_cycles: 50}
hardware:
  protocol: mock
  calibrated: true                  # nothing to calibrate: simulation
  command_timeout: 0.25
  readback_hz: 50
