# Physical variable inertia snakeboard of Ch. 8: outer links driven by two belt-driven DC
# motors with quadrature encoders on a RoboClaw controller. Model: vi_snakeboard with the
# Ch. 8 parameter set (R = 2L, errata 22). Placeholder values, valid but NOT calibrated.
robot: vi_snakeboard
description: Variable inertia snakeboard robot, two belt-driven DC motors with encoders (Ch. 8)
system: vi_snakeboard
parameter_set: ch8_robot
parameters: {}
joints:
  - name: joint1
    base_variable: alpha1
    scale: 1.0
    offset: 0.0
    direction: 1
    limits: {position: [-2.7, 2.7], velocity: 8.0, acceleration: 40.0}
  - name: joint2
    base_variable: alpha2
    scale: 1.0
    offset: 0.0
    direction: 1
    limits: {position: [-2.7, 2.7], velocity: 8.0, acceleration: 40.0}
planner: {default_period: 4.0, knot_spacing: 0.02, max_cycles: 50}
hardware:
  protocol: roboclaw
  port: /dev/ttyACM0
  baud: 38400
  calibrated: false                 # placeholders: calibrate encoder zero offsets on the robot
  command_timeout: 0.25
  readback_hz: 20
  roboclaw: {}
  motors:
    - {joint: joint1, address: 128, motor: 1, counts_per_rev: 1440, gear_ratio: 2.0,
       direction: 1, zero_offset: 0, max_speed_qpps: 5000, accel_qpps2: 20000}
    - {joint: joint2, address: 128, motor: 2, counts_per_rev: 1440, gear_ratio: 2.0,
       direction: 1, zero_offset: 0, max_speed_qpps: 5000, accel_qpps2: 20000}
