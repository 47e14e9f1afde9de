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
    from gait_common.ros import SteadyMultiThreadedExecutor

    submissions, ran = _count_submissions(SteadyMultiThreadedExecutor, rclpy_context)
    runs = ran['ticks'] + ran['blocks']
    assert ran['during_block'] > 0, 'other callbacks must run while one worker is busy'
    # One submission per callback run, give or take the few taken in the instant between a
    # worker picking a task and marking it executing.
    assert submissions <= 1.1 * runs + 20, (submissions, ran)


_RACE = r'''
import sys, types
import rclpy, rclpy.executors
from gait_common.ros import spin_node

real = rclpy.executors._rclpy
calls = {'n': 0}

def wait_set(*args, **kwargs):
    # A SIGTERM landing after the spin loop's context.ok() check and before the wait set is
    # built: rclpy's signal handler shuts the context down in exactly this window.
    calls['n'] += 1
    if calls['n'] == 3:
        rclpy.shutdown()
    return real.WaitSet(*args, **kwargs)

proxy = types.SimpleNamespace(**{k: getattr(real, k) for k in dir(real) if not k.startswith('__')})
proxy.WaitSet = wait_set
rclpy.executors._rclpy = proxy
destroyed = []
if sys.argv[1] == 'stock':
    rclpy.init()
    node = rclpy.create_node('race_probe')
    node.create_timer(0.01, lambda: None)
    try:
        rclpy.spin(node)
    finally:
        node.destroy_node()
else:
    def factory():
        node = rclpy.create_node('race_probe')
        node.create_timer(0.01, lambda: None)
        return node
    spin_node(factory, before_destroy=lambda node: destroyed.append(node.get_name()),
              num_threads=None if sys.argv[1] == 'single' else 2)
    assert destroyed == ['race_probe'], destroyed
print('clean exit after', calls['n'], 'waits')
'''


@pytest.mark.parametrize('mode', ['single', 'multi'])
def test_shutdown_between_the_ok_check_and_the_wait_ends_spin_node_cleanly(mode, ros_domain_id):
    import os
    import subprocess
    import sys

    env = {**os.environ, 'ROS_DOMAIN_ID': str(ros_domain_id)}
    run = subprocess.run([sys.executable, '-c', _RACE, mode], capture_output=True, text=True,
                         timeout=60, env=env)
    assert run.returncode == 0, run.stderr
    assert 'clean exit after 3 waits' in run.stdout, run.stdout
    # Reference: rclpy.spin, which the serial bridge used when CI caught this, dies there.
    stock = subprocess.run([sys.executable, '-c', _RACE, 'stock'], capture_output=True,
                           text=True, timeout=60, env=env)
    assert stock.returncode != 0 and 'context is not valid' in stock.stderr, stock.stderr
