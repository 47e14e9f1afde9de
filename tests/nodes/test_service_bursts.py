"""
Many clients at once, and unanswered requests: the planner answers every request of a burst,
and gaitctl sends an unanswered request once more, then says which service did not answer.
"""

import json
from pathlib import Path
import shutil
import subprocess
import sys
import time

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]

STAND_IN = Path(__file__).with_name('stand_in_planner.py')


def _gaitctl():
    exe = shutil.which('gaitctl')
    assert exe, 'gaitctl is not on PATH (run the tests with scripts/env)'
    return exe


def test_a_burst_of_twenty_clients_is_answered_in_full(ros_process, rclpy_context):
    """
    Twenty clients (each its own request writer, as twenty processes have) send at once.

    The planner answers them one at a time, so most wait in its request queue meanwhile. With
    the default services queue of 10 the ten oldest waiting requests were dropped unanswered,
    every time. Now the queue holds them all; what the middleware alone may still lose on a
    loaded machine (seen: one request of twenty, in one run of several, with no send warning
    from the planner) is what gaitctl's single retry is for, so the clients here retry once as
    gaitctl does, and no more than two of twenty may need it.
    """
    import rclpy
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import PlanGait
    from rclpy.executors import SingleThreadedExecutor

    ros_process('gait_planner', 'planner_node', '--ros-args', '-p', 'robot:=sim_vi_snakeboard')
    node = rclpy.create_node('burst', context=rclpy_context)
    executor = SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)

    def wait(futures, seconds):
        deadline = time.monotonic() + seconds
        while not all(f.done() for f in futures) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)

    try:
        clients = [node.create_client(PlanGait, '/gait_planner/plan_gait') for _ in range(20)]
        for client in clients:
            assert client.wait_for_service(timeout_sec=30.0), 'plan_gait did not appear'

        def request(i):
            return PlanGait.Request(request=GaitRequest(
                robot='sim_vi_snakeboard', gait='KD_phi1', cycles=1, period=2.0 + 0.01 * i))

        futures = [client.call_async(request(i)) for i, client in enumerate(clients)]
        wait(futures, 60.0)
        lost = [i for i, f in enumerate(futures) if not f.done()]
        assert len(lost) <= 2, f'requests {lost} of 20 were never answered'
        for i in lost:  # the retry, as gaitctl's
            futures[i] = clients[i].call_async(request(i))
        wait(futures, 60.0)
        unanswered = [i for i, f in enumerate(futures) if not f.done()]
        assert not unanswered, f'requests {unanswered} of 20 were not answered twice'
        assert all(f.result().success for f in futures), [f.result().message for f in futures]
    finally:
        executor.shutdown()
        node.destroy_node()


@pytest.mark.slow
def test_sixteen_gaitctl_processes_at_once_all_get_their_plan(ros_process, ros_domain_id):
    ros_process('gait_planner', 'planner_node', '--ros-args', '-p', 'robot:=sim_vi_snakeboard')
    argv = [_gaitctl(), 'plan', 'sim_vi_snakeboard', 'KD_phi1', '--json', '--timeout', '60']
    procs = [subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(16)]
    results = []
    try:
        for proc in procs:
            out, err = proc.communicate(timeout=240)
            results.append((proc.returncode, out, err))
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    failed = [(code, err.strip()[-300:]) for code, _, err in results if code != 0]
    assert not failed, f'{len(failed)} of 16 gaitctl plan calls failed: {failed}'
    assert all(json.loads(out)['success'] for _, out, _ in results)


def test_gaitctl_sends_an_unanswered_request_once_more_and_takes_that_answer(spawn,
                                                                             ros_domain_id):
    stand_in = spawn([sys.executable, str(STAND_IN), '--ignore', '1'])
    result = subprocess.run([_gaitctl(), 'plan', 'sim_trikke', 'phi1', '--json',
                             '--timeout', '20'], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)['message'] == 'stand-in answer 2'
    assert stand_in.output().count('request ') == 2


@pytest.mark.parametrize('verb', [['list'], ['plan', 'sim_trikke', 'phi1']])
def test_gaitctl_gives_up_after_one_retry_with_a_one_line_message(spawn, ros_domain_id, verb,
                                                                  wait_until):
    stand_in = spawn([sys.executable, str(STAND_IN), '--ignore', '1000'])
    result = subprocess.run([_gaitctl(), *verb, '--timeout', '6'], capture_output=True,
                            text=True, timeout=120)
    service = '/gait_planner/list_gaits' if verb[0] == 'list' else '/gait_planner/plan_gait'
    assert result.returncode == 1
    assert result.stdout == ''
    assert result.stderr == (f'gaitctl {verb[0]}: service {service} did not answer within 6 s '
                             '(request sent 2 times).\n')
    wait_until(lambda: stand_in.output().count('request ') >= 2, 10, what='two requests')
    time.sleep(0.5)  # a third request, if any, would have arrived by now
    assert stand_in.output().count('request ') == 2
