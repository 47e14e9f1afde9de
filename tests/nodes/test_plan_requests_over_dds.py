"""Random PlanGait requests over DDS (hypothesis, 50): each is answered, the node survives."""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import pytest

pytestmark = pytest.mark.ros

_TEXT = st.text(st.characters(codec='utf-8', exclude_categories=('Cs',)), max_size=12)
_ROBOTS = st.one_of(st.sampled_from(['', 'sim_trikke', 'sim_floating_snake', 'vi_snakeboard']),
                    _TEXT)
_GAITS = st.one_of(st.sampled_from(['', 'phi1', 'phi2', 'KD_phi1']), _TEXT)
_EXPRS = st.lists(st.one_of(st.sampled_from(['sin(t)', 'cos(t)', '1/0', 't**', 'pi']), _TEXT),
                  max_size=3)
_FLOATS = st.one_of(st.sampled_from([0.0, 1.0, 3.0, -1.0, math.nan, math.inf, 1e300]),
                    st.floats(allow_nan=True, allow_infinity=True))


def test_fifty_random_plan_requests_are_answered(ros_process, rclpy_context):
    import rclpy
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import PlanGait
    from rclpy.executors import SingleThreadedExecutor

    proc = ros_process('gait_planner', 'planner_node')
    node = rclpy.create_node('fuzz', context=rclpy_context)
    client = node.create_client(PlanGait, '/gait_planner/plan_gait')
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    answered = []
    try:
        assert client.wait_for_service(timeout_sec=20.0)

        @settings(max_examples=50, deadline=None, suppress_health_check=list(HealthCheck),
                  derandomize=True)
        @given(robot=_ROBOTS, system=st.sampled_from(['', 'trikke', 'nope']), gait=_GAITS,
               expressions=_EXPRS, period=_FLOATS, cycles=st.integers(0, 2 ** 32 - 1),
               amplitude=_FLOATS, goal=st.one_of(st.sampled_from(['', '+x', '-theta']), _TEXT))
        def one(robot, system, gait, expressions, period, cycles, amplitude, goal):
            request = PlanGait.Request(request=GaitRequest(
                robot=robot, system=system, gait=gait, expressions=expressions, period=period,
                cycles=cycles, amplitude_scale=amplitude, direction_goal=goal))
            future = client.call_async(request)
            executor.spin_until_future_complete(future, timeout_sec=30.0)
            assert future.done(), f'no answer to {request}'
            response = future.result()
            assert response.success or response.message
            answered.append(response.success)

        one()
        assert len(answered) >= 50
        assert proc.alive()
    finally:
        executor.shutdown()
        node.destroy_node()
