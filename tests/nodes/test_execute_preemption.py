"""
ExecuteGait goals: the newest wins (in-process, the action server's own callbacks).

The goal bodies are stand-ins that run until their goal is superseded (and, for the first,
until the test lets it go), so the test sees only the server's ordering: a running goal yields
to a newer one, and a goal superseded while it waits ends at once without starting.
"""

import threading
import time
import uuid

import pytest
from unique_identifier_msgs.msg import UUID

pytestmark = pytest.mark.ros


class _Handle:
    """The parts of a ServerGoalHandle the server uses; ``execute()`` queues the goal."""

    def __init__(self, name, queue=None):
        self.name = name
        self.aborted = False
        self.is_cancel_requested = False
        self.is_active = True
        self.goal_id = UUID(uuid=list(uuid.uuid4().bytes))
        self.queue = queue

    def abort(self):
        self.aborted = True
        self.is_active = False

    def publish_feedback(self, feedback):
        pass

    def execute(self):
        self.queue.append(self)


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

    def submit(name):  # accepted (numbered), then executed, as rclpy's ActionServer does
        accepted = []
        handle = _Handle(name, accepted)
        server.server._handle_accepted_callback(handle)
        assert accepted == [handle]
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


def test_the_goal_accepted_last_wins_whatever_order_the_goals_start_executing(rclpy_context,
                                                                            wait_until):
    """
    The order of acceptance, not of execution, decides which goal is the newest.

    rclpy 7.1.6's executor starts queued tasks newest first (``reversed(tasks)`` in
    ``_wait_for_ready_callbacks``), so a burst of accepted goals can begin executing in any
    order: here a, b and c are accepted in that order through the server's registered
    ActionServer callbacks, then executed c, b, a. Only c may run; a and b never start.
    """
    import rclpy
    from rclpy.callback_groups import ReentrantCallbackGroup

    from gait_interfaces.action import ExecuteGait
    from gait_planner.planner_node_action import ExecuteGaitServer

    node = rclpy.create_node('acceptance_order_probe', context=rclpy_context)
    server = ExecuteGaitServer(node, callback_group=ReentrantCallbackGroup())
    started, results, threads = [], {}, []
    release = threading.Event()

    def body(handle, serial):  # stands in for planning and following the executor
        started.append(handle.name)
        release.wait(10.0)
        return ExecuteGait.Result(success=True, message=f'{handle.name} ran')

    server._execute = body
    queued = []
    try:
        for name in 'abc':
            assert server.server._goal_callback(ExecuteGait.Goal()) is not None
            server.server._handle_accepted_callback(_Handle(name, queued))
        assert [h.name for h in queued] == ['a', 'b', 'c']
        for handle in reversed(queued):
            thread = threading.Thread(
                target=lambda h=handle: results.__setitem__(h.name, server.execute_callback(h)))
            threads.append(thread)
            thread.start()
            # Each one gets as far as it can before the next begins.
            wait_until(lambda h=handle: h.name in started or h.name in results, 5.0,
                       what=f'goal {handle.name} to start or end')
        wait_until(lambda: len(results) == 2, 5.0, what='a and b to end')
        assert started == ['c']
        for name in 'ab':
            assert results[name].message == 'preempted by a newer goal before it started'
    finally:
        release.set()
        for thread in threads:
            thread.join(5.0)
        node.destroy_node()
    assert results['c'].success
