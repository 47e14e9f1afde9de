# Simulated robot for the mechanics-core system kinematic_snake in MuJoCo: the mock bridge runs a
# multibody model generated from the system description (three wheel sets rolling on a floor;
# gait_mechanics.physics, docs/physics.md), not the reduced equations. Otherwise as
# sim_kinematic_snake.yaml: joint 0 is (alpha1, alpha2) = (pi/2, pi/2), the centre of the
# Table 7.6 gaits: the straight snake (0, 0) lies on the singular line alpha1 = -alpha2
# (errata 9), where the twin could not start.
robot: sim_kinematic_snake_mujoco
description: "Simulated Three-link kinematic snake on wheels (Sec. 7.2.1) in MuJoCo"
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
twin:
  model: mujoco
  friction: 10.0                    # wheel/floor Coulomb coefficient (no-slip limit)
  timestep: 0.001                   # physics step, s
