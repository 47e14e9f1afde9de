# LEGO three-link kinematic snake on passive wheels (Sec. 7.2.1, Fig. 7.16), two hobby servos.
# Placeholder values, valid but NOT calibrated. Angles in the standard (counter-clockwise)
# convention of errata 9; servo centre (joint = 0) is (alpha1, alpha2) = (pi/2, pi/2), the
# centre of the Table 7.6 gaits. The singular line is alpha1 = -alpha2.
robot: lego_kinematic_snake
description: LEGO three-link kinematic snake, two hobby servos (Ch. 7.2.1)
system: kinematic_snake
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
  protocol: ssc32
  port: /dev/ttyUSB0
  baud: 115200
  calibrated: false                 # placeholders: calibrate pulse centres and scales on the robot
  command_timeout: 0.25
  readback_hz: 20
  ssc32: {}
  channels:
    - {joint: joint1, channel: 0, center_us: 1500, us_per_rad: 636.62, direction: 1,
       min_us: 500, max_us: 2500}
    - {joint: joint2, channel: 1, center_us: 1500, us_per_rad: 636.62, direction: 1,
       min_us: 500, max_us: 2500}
