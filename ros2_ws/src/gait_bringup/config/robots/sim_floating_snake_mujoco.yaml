# Simulated robot for the mechanics-core system floating_snake in MuJoCo: the mock bridge runs a
# multibody model generated from the system description (free floating, no gravity or floor: the centre of mass stays put;
# gait_mechanics.physics, docs/physics.md), not the reduced equations. Otherwise as
# sim_floating_snake.yaml.
robot: sim_floating_snake_mujoco
description: "Simulated Floating three-link snake (Sec. 7.1.1) in MuJoCo"
system: floating_snake
parameter_set: default
parameters: {}
joints:
  - name: joint1
    base_variable: alpha1
    scale: 1.0
    offset: 0.0
    direction: 1
    limits: {position: [-6.3, 6.3], velocity: 20.0, acceleration: 200.0}
  - name: joint2
    base_variable: alpha2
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
twin:
  model: mujoco                     # no wheels: friction has no effect
  timestep: 0.001                   # physics step, s
