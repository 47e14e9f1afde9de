# State of the fixed-rate trajectory executor, published on ~/state.
std_msgs/Header header
uint8 MODE_IDLE=0
uint8 MODE_RUNNING=1
uint8 MODE_PAUSED=2
uint8 MODE_HOLDING=3
uint8 mode
# Human-readable mode: 'idle', 'running', 'paused' or 'holding'.
string mode_name
# Identifier of the running (or last) trajectory: the FollowTrajectory goal id in hex, or
# 'topic-N' for the N-th message on the executor's ~/joint_trajectory (empty before any).
string trajectory_id
# Fraction of the running trajectory done, in [0, 1].
float64 progress
# Control-loop rate (Hz) and timing statistics since start.
float64 rate_hz
uint64 ticks
uint64 misses
# Lateness of the ticks behind their absolute deadlines, in seconds.
float64 lateness_p50
float64 lateness_p99
float64 lateness_max
# Duration of the running (or last) trajectory, in seconds (0 when none).
float64 duration
# Last event: 'accepted', 'completed', 'stopped', 'stopped (an empty trajectory)', 'canceled',
# 'path tolerance violated', 'paused', 'resumed' or 'rejected: <reason>'.
string message
# Number of trajectories rejected since start.
uint64 rejected
