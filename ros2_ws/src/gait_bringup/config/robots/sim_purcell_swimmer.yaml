# Simulated robot for the mechanics-core system purcell_swimmer (Purcell's three-link swimmer
# at low Reynolds number): the mock bridge (digital twin) drives it; joints equal the base
# variables one to one.
robot: sim_purcell_swimmer
description: "Simulated Purcell three-link swimmer (resistive force theory)"
system: purcell_swimmer
parameter_set: default
parameters: {}
joints:
  - name: joint1
    base_variable: alpha1
    scale: 1.0
    offset: 0.0
    direction: 1
    limits: {position: [-2.5, 2.5], velocity: 20.0, acceleration: 200.0}
  - name: joint2
    base_variable: alpha2
    scale: 1.0
    offset: 0.0
    direction: 1
    limits: {position: [-2.5, 2.5], velocity: 20.0, acceleration: 200.0}
planner: {default_period: 4.0, knot_spacing: 0.02, max_cycles: 50}
hardware:
  protocol: mock
  calibrated: true                  # nothing to calibrate: simulation
  command_timeout: 0.25
  readback_hz: 50
