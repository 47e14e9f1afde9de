# Tolerance of one joint, as control_msgs/JointTolerance: the largest allowed |desired - actual|
# of the position (rad or m), velocity (per s) and acceleration (per s^2). For each value:
# > 0 is checked; 0 or a negative value is not checked (the executor has no default tolerances).
# Accelerations are not measured (sensor_msgs/JointState has none): that value is never checked.
string name
float64 position
float64 velocity
float64 acceleration
