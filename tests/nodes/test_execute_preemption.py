"""
ExecuteGait goals: the newest wins (in-process, the action server's own callbacks).

The goal bodies are stand-ins that run until their goal is superseded (and, for the first,
until the test lets it go), so the test sees only the server's ordering: a running goal yields
to a newer one, and a goal superseded while it waits ends at once without starting.
"""

import threading
import time

import pytest

pytestmark = pytest.mark.ros


class _Handle:
    """The parts of a ServerGoalHandle the server uses."""

    def __init__(self, name):
        self.name = name
        self.aborted = False
        self.is_cancel_requested = False

    def abort(self):
        self.aborted = True


def test_a_running_goal_yields_and_a_superseded_waiting_goal_never_starts(rclpy_context,
                                                                          wait_until):
    import rclpy
    from rclpy.callback_groups import ReentrantCallbackGroup

    from gait_planner.planner_node_action import ExecuteGaitServer

    node = rclpy.create_node('preemption_probe', context=rclpy_context)
    server = ExecuteGaitServer(node, callback_group=ReentrantCallbackGroup())
    started, results, threads = [], {}, {}
    let_a_go = threading.Event()

    def body(handle, serial):  # stands in for planning and following the executor
        started.append(handle.name)
        while serial == server._newest or (handle.name == 'a' and not let_a_go.is_set()):
            time.sleep(0.005)
        return server._preempted(handle, None, 'while running')

    server._execute = body

    def submit(name):
        handle = _Handle(name)
        threads[name] = threading.Thread(
            target=lambda: results.__setitem__(name, (handle, server.execute_callback(handle))))
        threads[name].start()

    try:
        submit('a')
        wait_until(lambda: started == ['a'], 5.0, what='goal a to start')
        submit('b')
        wait_until(lambda: server._newest == 2, 5.0, what='goal b to arrive')
        submit('c')
        # b is superseded by c while a still holds the server: it ends at once, unstarted.
        threads['b'].join(5.0)
        handle_b, result_b = results['b']
        assert handle_b.aborted and result_b.success is False
        assert result_b.message == 'preempted by a newer goal before it started'
        assert started == ['a']
        # a yields to c, which starts; a's result says it was preempted.
        let_a_go.set()
        threads['a'].join(5.0)
        assert results['a'][0].aborted
        assert results['a'][1].message == 'preempted by a newer goal while running'
        wait_until(lambda: started == ['a', 'c'], 5.0, what='goal c to start')
        # A fourth goal ends c the same way and runs.
        submit('d')
        threads['c'].join(5.0)
        assert results['c'][1].message == 'preempted by a newer goal while running'
        wait_until(lambda: started == ['a', 'c', 'd'], 5.0, what='goal d to start')
    finally:
        let_a_go.set()
        server._newest += 1  # ends whichever stand-in still runs
        for thread in threads.values():
            thread.join(5.0)
        node.destroy_node()
