# Simulated robot for the mechanics-core system vi_snakeboard in MuJoCo: the mock bridge runs a
# multibody model generated from the system description (wheels rolling on a floor, momentum;
# gait_mechanics.physics, docs/physics.md), not the reduced equations. Otherwise as
# sim_vi_snakeboard.yaml.
robot: sim_vi_snakeboard_mujoco
description: "Simulated Variable inertia snakeboard (Sec. 7.4.2) in MuJoCo"
system: vi_snakeboard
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
  model: mujoco
  friction: 10.0                    # wheel/floor Coulomb coefficient (no-slip limit)
  timestep: 0.001                   # physics step, s
