"""
The planner's view of the serial link (``gait_planner.planner_node_link``), in-process.

The bridge's /diagnostics status decides: ``link: down`` or ``answering: false`` is a lost
link, named by its port; the ExecuteGait server then refuses a goal before planning, and the
planner node forgets the joints it knew. The running-goal abort is covered end to end in
tests/bridge/test_link_loss.py.
"""

import uuid

import pytest

pytestmark = pytest.mark.ros

PORT = '/dev/ttyACM0'


def _status(message='link up', **values):
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    from gait_planner.planner_node_link import LINK_STATUS_NAME

    status = DiagnosticStatus(name=LINK_STATUS_NAME, message=message)
    status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    return status


def _down(port=PORT):
    return _status(f'link down: write failed on {port}: [Errno 5] Input/output error',
                   link='down', answering='false', port=port)


class _Handle:
    """The parts of a ServerGoalHandle the server uses before planning."""

    def __init__(self):
        from gait_interfaces.msg import GaitRequest
        from gait_interfaces.action import ExecuteGait
        from unique_identifier_msgs.msg import UUID

        self.aborted = False
        self.is_cancel_requested = False
        self.is_active = True
        # For the running robot (the goal names none).
        self.request = ExecuteGait.Goal(request=GaitRequest(gait='KD_phi1'))
        self.goal_id = UUID(uuid=list(uuid.uuid4().bytes))

    def abort(self):
        self.aborted = True


def test_link_problem_names_the_port_and_clips_long_text():
    from gait_planner.planner_node_link import link_problem

    assert link_problem(_status(link='up', answering='true', port=PORT)) == ''
    assert link_problem(_down()) == (f'serial link lost on {PORT}: link down: write failed '
                                     f'on {PORT}: [Errno 5] Input/output error')
    mute = _status('controller not answering', link='up', answering='false', port=PORT)
    assert link_problem(mute) == f'serial link lost on {PORT}: controller not answering'
    unconfigured = _status("configure failed: hardware.port: the maestro controller on "
                           "'/dev/x' did not answer (no reply)", link='down')
    assert link_problem(unconfigured).startswith('the serial bridge has no link: configure')
    # A huge status message or port is elided, on one line.
    long = link_problem(_status('x\n' * 5000, link='down', port='p' * 5000))
    assert len(long) < 400 and '\n' not in long and long.endswith('...')


def test_a_goal_is_refused_while_the_link_is_lost_and_the_joints_are_forgotten(
        rclpy_context):
    from gait_planner.planner_node import PlannerNode
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState

    node = PlannerNode(context=rclpy_context,
                       parameter_overrides=[Parameter('robot', value='sim_vi_snakeboard')])
    try:
        server = node._action
        node.joint_state_callback(JointState(name=['joint1', 'joint2'], position=[0.1, 0.2]))
        assert node.current_joints() == {'joint1': 0.1, 'joint2': 0.2}
        server.link_watch.update(_down())
        assert node.current_joints() == {}, 'stale joints kept after the link was lost'
        handle = _Handle()
        result = server.execute_callback(handle)
        assert handle.aborted and not result.success
        assert result.message.startswith(f'serial link lost on {PORT}: '), result.message
        assert 'not starting' in result.message
        # Back up: nothing is refused on the link's account any more.
        server.link_watch.update(_status(link='up', answering='true', port=PORT))
        assert server.link_watch.problem() == ''
    finally:
        node.destroy_node()
