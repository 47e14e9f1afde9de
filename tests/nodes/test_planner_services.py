"""The planner node over DDS: ~/list_gaits and ~/plan_gait answer, failures say why."""

import time

import pytest

pytestmark = pytest.mark.ros


def _call(node, srv_type, name, request, timeout=15.0):
    from rclpy.executors import SingleThreadedExecutor

    client = node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=timeout), f'{name} did not appear'
    future = client.call_async(request)
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        executor.spin_until_future_complete(future, timeout_sec=timeout)
    finally:
        executor.remove_node(node)
        executor.shutdown()
    assert future.done(), f'{name} did not answer'
    return future.result()


def test_planner_lists_systems_and_robots_and_rejects_unknown_robot(ros_process,
                                                                    rclpy_context):
    import rclpy
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import ListGaits, PlanGait

    proc = ros_process('gait_planner', 'planner_node')
    node = rclpy.create_node('probe', context=rclpy_context)
    try:
        listing = _call(node, ListGaits, '/gait_planner/list_gaits', ListGaits.Request())
        assert 'vi_snakeboard' in listing.systems and 'floating_snake' in listing.systems
        assert 'sim_vi_snakeboard' in listing.robots and 'lego_pivoting_snake' in listing.robots
        answer = _call(node, PlanGait, '/gait_planner/plan_gait',
                       PlanGait.Request(request=GaitRequest(robot='no_such_robot', gait='x',
                                                            cycles=1)))
        assert answer.success is False
        assert "unknown robot 'no_such_robot'" in answer.message
        assert 'sim_vi_snakeboard' in answer.message
        # The node keeps serving after a failure.
        again = _call(node, PlanGait, '/gait_planner/plan_gait',
                      PlanGait.Request(request=GaitRequest(system='unicycle', gait='x', cycles=1)))
        assert again.success is False and "unknown system 'unicycle'" in again.message
        time.sleep(0.1)
        assert proc.alive()
    finally:
        node.destroy_node()


def test_an_unexpected_error_is_answered_and_the_node_keeps_serving(rclpy_context,
                                                                   monkeypatch):
    # In-process: the node's callbacks themselves, with the core failing unexpectedly once.
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import ListGaits, PlanGait
    from gait_planner import planning
    from gait_planner.planner_node import PlannerNode

    node = PlannerNode(context=rclpy_context)
    try:
        def broken(*args, **kwargs):
            raise RuntimeError('disk on fire')

        with monkeypatch.context() as patch:
            patch.setattr(planning.Planner, 'list_gaits', broken)
            patch.setattr(planning.Planner, 'plan', broken)
            listing = node.list_gaits_callback(ListGaits.Request(), ListGaits.Response())
            plan = node.plan_gait_callback(
                PlanGait.Request(request=GaitRequest(robot='sim_trikke', gait='phi1', cycles=1)),
                PlanGait.Response())
        assert listing.success is False and 'internal error in list_gaits' in listing.message
        assert 'disk on fire' in listing.message
        assert plan.success is False and 'internal error in plan_gait' in plan.message
        # A request's own fault is answered with the planner's message, and then it serves.
        bad = node.plan_gait_callback(PlanGait.Request(request=GaitRequest(
            robot='no_such_robot', gait='x', cycles=1)), PlanGait.Response())
        assert bad.success is False and 'no_such_robot' in bad.message
        good = node.plan_gait_callback(PlanGait.Request(request=GaitRequest(
            robot='sim_trikke', gait='phi1', cycles=1)), PlanGait.Response())
        assert good.success, good.message
        assert len(good.trajectory.points) > 10
    finally:
        node.destroy_node()
