# What to plan: a robot (or a bare mechanics-core system), a gait and its timing. Used by the
# PlanGait service's request and the ExecuteGait action's goal (field request of both).
#
# Identify what to plan for: a robot configuration id (gait_bringup/config/robots/<robot>.yaml)
# or, when robot is empty, a mechanics-core system id such as 'vi_snakeboard'; both empty: the
# planner's own robot. Any known robot may be planned for (offline planning), not only the one
# the suite runs (ExecuteGait runs the suite's robot only). A robot is named by id: a file path
# is refused unless it is absolute and inside a directory of the planner's parameter
# allowed_robot_dirs (empty by default). A system given with a robot must be the robot's.
string robot
string system
# Give exactly one of gait, expressions and direction_goal; a request with more than one (or
# none) is refused, never half ignored.
# A library gait name (gaitctl list ROBOT, or ListGaits) ...
string gait
# ... or one expression in t per base variable, in the system's base-variable order;
# t runs over [0, 2*pi) for one cycle.
string[] expressions
# Seconds per cycle, 0.01 to 600; 0 selects the planner's default period (stretched to the
# shortest period the robot's joint limits allow).
float64 period
# Number of gait cycles to perform (>= 1).
uint32 cycles
# Multiplies the gait's amplitude about its offset; 0 means 1.0.
float64 amplitude_scale
# ... or a direction goal, e.g. '+x', '-y', '+theta': the planner chooses the library gait
# whose predicted net motion per cycle points that way best.
string direction_goal
