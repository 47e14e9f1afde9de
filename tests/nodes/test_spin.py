"""
The suite's multi-threaded executor hands each callback to a worker once.

Reference: the count of callbacks actually run. rclpy 7.1.6's MultiThreadedExecutor submits a
callback task again on every wake-up while the task waits in the pool's queue (ros2/rclpy#1452),
so while a long callback holds a worker the submissions outnumber the callbacks run by orders
of magnitude and the spin thread burns a core.
"""

import threading
import time

import pytest

pytestmark = [pytest.mark.ros]


def _count_submissions(executor_type, context):
    import rclpy
    from rclpy.callback_groups import ReentrantCallbackGroup

    node = rclpy.create_node('spin_probe', context=context)
    group = ReentrantCallbackGroup()
    ran = {'ticks': 0, 'during_block': 0, 'blocks': 0}
    blocking = threading.Event()
    done = threading.Event()

    def tick():
        ran['ticks'] += 1
        if blocking.is_set():
            ran['during_block'] += 1

    def block():
        ran['blocks'] += 1
        if done.is_set() or blocking.is_set():
            return
        blocking.set()
        time.sleep(1.0)  # a long callback (an action's execute) holds one worker
        blocking.clear()
        done.set()

    node.create_timer(0.005, tick, callback_group=group)
    node.create_timer(0.05, block, callback_group=group)
    executor = executor_type(num_threads=4, context=context)
    executor.add_node(node)
    submitted = []
    submit = executor._executor.submit

    def counting_submit(fn, *args, **kwargs):
        submitted.append(fn)
        return submit(fn, *args, **kwargs)

    executor._executor.submit = counting_submit
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    assert done.wait(10.0), 'the blocking callback never finished'
    executor.shutdown()
    thread.join(5.0)
    node.destroy_node()
    return len(submitted), ran


def test_each_callback_is_submitted_once_while_a_worker_is_busy(rclpy_context):
    from gait_planner.ros import SteadyMultiThreadedExecutor

    submissions, ran = _count_submissions(SteadyMultiThreadedExecutor, rclpy_context)
    runs = ran['ticks'] + ran['blocks']
    assert ran['during_block'] > 0, 'other callbacks must run while one worker is busy'
    # One submission per callback run, give or take the few taken in the instant between a
    # worker picking a task and marking it executing.
    assert submissions <= 1.1 * runs + 20, (submissions, ran)
