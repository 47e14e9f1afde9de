"""
The planner's record of the measured motion (in-process, plain messages, no DDS).

Checks what ExecuteGait plans from: the latest /odom twist and /joint_states velocities, or
the reason there is none (then the plan says the initial momentum is assumed zero).
"""

import pytest

pytestmark = pytest.mark.ros


def test_latest_motion_gives_the_twist_joint_velocities_or_why_there_is_none(monkeypatch):
    from gait_planner import planner_node_action as action
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState

    motion = action.LatestMotion()
    assert motion.measured().twist is None
    assert motion.measured().missing == 'no /odom twist received'
    odom = Odometry()
    odom.twist.twist.linear.x, odom.twist.twist.linear.y = 0.5, -0.25
    odom.twist.twist.angular.z = 0.125
    motion.odom(odom)
    motion.joints(JointState(name=['joint1', 'joint2'], position=[0.1, 0.2],
                             velocity=[0.3, -0.4]))
    motion.joints(JointState(name=['joint3'], position=[0.0]))  # no velocities: at rest
    now = motion.measured()
    assert now.twist == (0.5, -0.25, 0.0, 0.0, 0.0, 0.125)
    assert dict(now.joint_velocities) == {'joint1': 0.3, 'joint2': -0.4, 'joint3': 0.0}
    # A twist that stopped arriving is not the current motion.
    clock = action.time.monotonic() + action.TWIST_MAX_AGE + 1.0
    monkeypatch.setattr(action.time, 'monotonic', lambda: clock)
    stale = motion.measured()
    assert stale.twist is None and stale.missing.startswith('the last /odom is ')
