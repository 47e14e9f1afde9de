# LEGO pivoting three-link snake (Sec. 7.1.3, Fig. 7.12): the middle link pivots on a bearing,
# two hobby servos drive the outer links. Placeholder values, valid but NOT calibrated.
# Servo centre (joint = 0) is the U shape (alpha1, alpha2) = (pi/2, pi/2), the centre of the
# Table 7.5 gait, which fills [0, pi]^2; the straight snake is (0, pi) (errata, 7.1.3).
robot: lego_pivoting_snake
description: LEGO pivoting three-link snake, two hobby servos (Ch. 7.1.3)
system: pivoting_snake
parameter_set: default
parameters: {}
joints:
  - name: joint1
    base_variable: alpha1
    scale: 1.0
    offset: -1.5707963267948966     # joint1 = alpha1 - pi/2
    direction: 1
    limits: {position: [-1.65, 1.65], velocity: 6.0, acceleration: 60.0}
  - name: joint2
    base_variable: alpha2
    scale: 1.0
    offset: -1.5707963267948966     # joint2 = alpha2 - pi/2
    direction: 1
    limits: {position: [-1.65, 1.65], velocity: 6.0, acceleration: 60.0}
planner: {default_period: 4.0, knot_spacing: 0.02, max_cycles: 50}
hardware:
  protocol: maestro
  port: /dev/ttyACM0
  baud: 115200
  calibrated: false                 # placeholders: calibrate pulse centres and scales on the robot
  command_timeout: 0.25
  readback_hz: 20
  maestro: {device_number: 12, protocol: compact, crc: false}
  channels:
    - {joint: joint1, channel: 0, center_us: 1500, us_per_rad: 636.62, direction: 1,
       min_us: 450, max_us: 2550}
    - {joint: joint2, channel: 1, center_us: 1500, us_per_rad: 636.62, direction: 1,
       min_us: 450, max_us: 2550}
