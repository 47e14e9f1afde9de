# Simulated robot for the mechanics-core system trikke: the mock bridge (digital twin)
# drives it; joints equal the base variables one to one.
robot: sim_trikke
description: "Simulated Simplified Trikke, one joint (Sec. 7.3)"
system: trikke
parameter_set: default
parameters: {}
joints:
  - name: joint1
    base_variable: alpha1
    scale: 1.0
    offset: 0.0
    direction: 1
    limits: {position: [-6.3, 6.3], velocity: 20.0, acceleration: 200.0}
planner: {default_period: 4.0, knot_spacing: 0.02, max_cycles: 50}
hardware:
  protocol: mock
  calibrated: true                  # nothing to calibrate: simulation
  command_timeout: 0.25
  readback_hz: 50
