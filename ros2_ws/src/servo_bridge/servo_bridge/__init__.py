"""
Serial bridge to servo and motor controllers, emulators, mock bridge.

Layers (see each module): :mod:`.protocols` (Pololu Maestro, Lynxmotion SSC-32, Basicmicro
RoboClaw as pure functions over bytes; the robot file's ``hardware`` section they serve
is gait_common.hardware_schema's), :mod:`.mapping` (radians <-> pulse widths and encoder
counts, motion limits), :mod:`.transport` (the port, reconnection, the streaming thread),
:mod:`.drivers` (one frame per tick per protocol, the registry ``DRIVERS``), :mod:`.emulators`
(the controllers on a pty) and the lifecycle node :mod:`.bridge_node` (``servo_bridge_node``).

Try it without hardware::

    gaitctl emulate maestro --link /tmp/maestro      # prints the port; Ctrl-C stops it
    gaitctl up lego_pivoting_snake --port /tmp/maestro
    gaitctl execute lego_pivoting_snake phi1 --cycles 1
"""
