"""
Benchmarks of the node suite (prints figures; no pass/fail).

1. PlanGait round-trip latency over DDS, 200 warm calls per robot (p50, p99; goal p50 < 20 ms).
2. Executor lateness at 50, 100 and 500 Hz (from its ~/state) against a bare absolute-deadline
   Python loop run in the same benchmark at the same rate (goal: p50 within 1.5x of the bare
   loop), and drift: the change of (arrival - stamp) of /joint_commands between the first and
   the last second of the run (goal < 1 ms), plus ticks against the elapsed time.
3. Command to /joint_states latency through the mock bridge, the reduced twin and the MuJoCo
   twin (``twin:=mujoco``) in the same run, sim_vi_snakeboard at 100 Hz.
4. From an accepted ExecuteGait goal to the first streamed command of its trajectory: the
   planner, the executor and the mock bridge run as processes; the client notes when the goal
   is accepted and when the first ``/joint_commands`` message that differs from the hold
   before the goal arrives (the approach leaves the held joints at once, so that is the first
   command sampled from the new trajectory, give or take one executor tick). Goals are
   canceled after that command and the next one is sent once the robot holds again.

Usage: ``scripts/env python benchmarks/bench_nodes.py [--calls 200] [--duration 20]
[--robots sim_trikke,...] [--goals 10] [--skip plan,executor,mock,execute]``.

The script works against this tree and the trees of earlier commits (``GAIT_BENCH_ROOT``
names the tree whose built nodes it starts; requests are filled whether their fields are
flat or inside one ``request`` field): ``benchmarks/side_by_side.py`` runs it on two
commits in one run.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import subprocess
import sys
import threading
import time

import numpy as np

ROOT = Path(os.environ.get('GAIT_BENCH_ROOT') or Path(__file__).resolve().parents[1])
INSTALL = ROOT / 'ros2_ws' / 'install'

BARE_LOOP = r'''
import sys, time
rate, duration = float(sys.argv[1]), float(sys.argv[2])
period = 1.0 / rate
t0 = time.monotonic()
late = []
k = 0
while True:
    deadline = t0 + k * period
    if deadline > t0 + duration:
        break
    now = time.monotonic()
    if now < deadline:
        time.sleep(deadline - now)
    late.append(time.monotonic() - deadline)
    k += 1
late.sort()
print(late[len(late) // 2], late[int(0.99 * (len(late) - 1))], late[-1])
'''


def _fill(message: object, **fields: object) -> object:
    """Set request fields on ``message`` or, where it has one, on its ``request`` field."""
    target = getattr(message, 'request', message)
    for name, value in fields.items():
        setattr(target, name, value)
    return message


def _exe(package: str, name: str) -> list[str]:
    return [sys.executable, str(INSTALL / package / 'lib' / package / name)]


def _start(argv: list[str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def _stop(proc: subprocess.Popen[bytes]) -> None:
    proc.send_signal(2)
    try:
        proc.wait(5)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(2)


def _spin(node: object) -> tuple[object, threading.Thread]:
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    return executor, thread


def _ms(values: np.ndarray) -> str:
    p50, p99 = 1e3 * np.percentile(values, [50, 99])
    return f'p50 {p50:7.3f} ms  p99 {p99:7.3f} ms'


def bench_plan(node: object, robots: list[str], calls: int) -> None:
    """Measure PlanGait round trips per robot (first library gait, 1 cycle)."""
    from gait_common.robot_config import load_robot
    from gait_interfaces.srv import ListGaits, PlanGait

    proc = _start(_exe('gait_planner', 'planner_node'))
    try:
        plan = node.create_client(PlanGait, '/gait_planner/plan_gait')
        listing = node.create_client(ListGaits, '/gait_planner/list_gaits')
        if not plan.wait_for_service(timeout_sec=30.0):
            print('planner did not come up')
            return
        print(f'\n== PlanGait round trip over DDS, {calls} warm calls per robot '
              '(goal p50 < 20 ms)')
        for robot in robots:
            gaits = _call(listing, ListGaits.Request(robot=robot)).gaits
            if not gaits:
                print(f'{robot:22s} no library gaits')
                continue
            request = _fill(PlanGait.Request(), robot=robot, gait=gaits[0].name, cycles=1)
            for _ in range(5):
                first = _call(plan, request)
            if not first.success:
                print(f'{robot:22s} {gaits[0].name}: {first.message}')
                continue
            times = []
            for _ in range(calls):
                t = time.perf_counter()
                _call(plan, request)
                times.append(time.perf_counter() - t)
            knots = len(first.trajectory.points)
            print(f'{robot:22s} {gaits[0].name:10s} {load_robot(robot).system:16s} '
                  f'{_ms(np.array(times))}  ({knots} knots)')
    finally:
        _stop(proc)


def _call(client: object, request: object, timeout: float = 30.0) -> object:
    """Call and wait for the answer (the node spins on its own thread, see _spin)."""
    done = threading.Event()
    future = client.call_async(request)
    future.add_done_callback(lambda _future: done.set())
    if not done.wait(timeout):
        raise RuntimeError('service call timed out')
    return future.result()


def bench_executor(node: object, rates: list[float], duration: float) -> None:
    """Executor lateness and drift against a bare absolute-deadline loop at each rate."""
    from gait_interfaces.msg import ExecutorState
    from sensor_msgs.msg import JointState

    print(f'\n== Executor lateness, {duration:g} s per rate, vs a bare absolute-deadline loop '
          '(goal: p50 within 1.5x of the bare loop, drift < 1 ms)')
    for rate in rates:
        states: list[ExecutorState] = []
        arrivals: list[tuple[float, float]] = []
        sub_s = node.create_subscription(ExecutorState, '/gait_executor/state', states.append,
                                         10)

        def on_command(m: JointState, arrivals: list[tuple[float, float]] = arrivals) -> None:
            arrivals.append((node.get_clock().now().nanoseconds * 1e-9,
                             m.header.stamp.sec + m.header.stamp.nanosec * 1e-9))

        sub_c = node.create_subscription(JointState, '/joint_commands', on_command, 100)
        pub = node.create_publisher(JointState, '/joint_states', 10)
        proc = _start([*_exe('gait_executor', 'executor_node'), '--ros-args', '-p',
                       f'rate_hz:={rate!r}', '-p', 'joints:=[a, b]'])
        try:
            t_end = time.monotonic() + 30.0
            while not (states and arrivals) and time.monotonic() < t_end:
                pub.publish(JointState(name=['a', 'b'], position=[0.0, 0.0]))
                time.sleep(0.05)
            t_start = time.monotonic()
            arrivals.clear()
            ticks0 = states[-1].ticks + states[-1].misses
            time.sleep(duration)
            last = states[-1]
            elapsed = time.monotonic() - t_start
        finally:
            _stop(proc)
            node.destroy_subscription(sub_s)
            node.destroy_subscription(sub_c)
            node.destroy_publisher(pub)
        bare = subprocess.run([sys.executable, '-c', BARE_LOOP, str(rate), str(duration)],
                              capture_output=True, text=True, check=True).stdout.split()
        b50, b99, bmax = (float(v) for v in bare)
        a = np.array(arrivals)
        delay = a[:, 0] - a[:, 1]
        first = np.median(delay[a[:, 1] < a[0, 1] + 1.0])
        final = np.median(delay[a[:, 1] > a[-1, 1] - 1.0])
        ticks = last.ticks + last.misses - ticks0
        print(f'{rate:6.0f} Hz executor: lateness p50 {1e3 * last.lateness_p50:.3f} ms, '
              f'p99 {1e3 * last.lateness_p99:.3f} ms, max {1e3 * last.lateness_max:.3f} ms, '
              f'misses {last.misses}; bare loop p50 {1e3 * b50:.3f} ms, p99 {1e3 * b99:.3f} '
              f'ms, max {1e3 * bmax:.3f} ms; p50 ratio {last.lateness_p50 / b50:.2f}x')
        print(f'{"":9s} drift of (arrival - stamp) first vs last second '
              f'{1e3 * (final - first):+.3f} ms; ticks {ticks} in {elapsed:.2f} s '
              f'(expected {rate * elapsed:.0f}); arrival - stamp {_ms(delay)}')


def bench_mock(node: object, count: int = 1000, twin: str = 'reduced') -> None:
    """Latency from a /joint_commands message to the /joint_states it causes."""
    from sensor_msgs.msg import JointState

    received: dict[int, float] = {}
    node.create_subscription(
        JointState, '/joint_states',
        lambda m: received.setdefault(m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec,
                                      time.perf_counter()), 100)
    pub = node.create_publisher(JointState, '/joint_commands', 100)
    argv = [*_exe('servo_bridge', 'mock_bridge_node'), '--ros-args', '-p',
            'robot:=sim_vi_snakeboard']
    if twin != 'reduced':  # (older trees have no twin parameter)
        argv += ['-p', f'twin:={twin}']
    proc = _start(argv)
    try:
        deadline = time.monotonic() + 30.0
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)
        sent: dict[int, float] = {}
        for k in range(count):
            ns = node.get_clock().now().nanoseconds
            msg = JointState(name=['joint1', 'joint2'], position=[0.3 * np.sin(k / 50), 0.0],
                             velocity=[0.006 * np.cos(k / 50), 0.0])
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10 ** 9, ns % 10 ** 9
            sent[ns] = time.perf_counter()
            pub.publish(msg)
            time.sleep(0.01)
        time.sleep(0.5)
    finally:
        _stop(proc)
    # The mock stamps /joint_states with the twin's time: the command stamp (as a float) for
    # the reduced twin, the last step of MuJoCo's 1 ms grid before it for the MuJoCo twin.
    # Match each command to the reply whose stamp is within 10 us (1.01 ms for MuJoCo).
    window = 10_000 if twin == 'reduced' else 1_010_000
    keys = np.array(sorted(received))
    lat_list = []
    for k, t in sent.items():
        i = int(np.searchsorted(keys, k))
        for j in (i - 1, i):
            if 0 <= j < keys.size and abs(int(keys[j]) - k) < window:
                lat_list.append(received[int(keys[j])] - t)
                break
    lat = np.array(lat_list)
    print(f'\n== /joint_commands -> /joint_states through the mock bridge, {twin} twin '
          f'(sim_vi_snakeboard, 100 Hz): {lat.size}/{count} answered, {_ms(lat)}, max '
          f'{1e3 * lat.max():.3f} ms')


def bench_execute(node: object, robot: str, goals: int) -> None:
    """Time from an accepted ExecuteGait goal to the first command of its trajectory."""
    from action_msgs.msg import GoalStatus
    from gait_interfaces.action import ExecuteGait
    from gait_interfaces.srv import ListGaits
    from rclpy.action import ActionClient
    from sensor_msgs.msg import JointState

    commands: list[tuple[float, tuple[float, ...]]] = []
    lock = threading.Lock()

    def on_command(m: JointState) -> None:
        with lock:
            commands.append((time.perf_counter(), tuple(m.position) + tuple(m.velocity)))

    sub = node.create_subscription(JointState, '/joint_commands', on_command, 100)
    procs = [_start([*_exe('servo_bridge', 'mock_bridge_node'), '--ros-args', '-p',
                     f'robot:={robot}']),
             _start([*_exe('gait_executor', 'executor_node'), '--ros-args', '-p',
                     f'robot:={robot}']),
             _start([*_exe('gait_planner', 'planner_node'), '--ros-args', '-p',
                     f'robot:={robot}'])]
    client = ActionClient(node, ExecuteGait, '/gait_planner/execute_gait')
    listing = node.create_client(ListGaits, '/gait_planner/list_gaits')
    try:
        if not (client.wait_for_server(timeout_sec=60.0)
                and listing.wait_for_service(timeout_sec=30.0)):
            print('\n== ExecuteGait: the planner did not come up')
            return
        gait = _call(listing, ListGaits.Request(robot=robot)).gaits[0].name
        delays = []
        for _ in range(goals):
            time.sleep(1.5)  # holding again, and the planner has fresh joint states
            with lock:
                if not commands:
                    continue
                hold = commands[-1][1]
            accepted: list[float] = []
            done = threading.Event()
            goal = _fill(ExecuteGait.Goal(), robot=robot, gait=gait, cycles=1)

            def on_response(future: object, accepted: list[float] = accepted,
                            done: threading.Event = done) -> None:
                accepted.append(time.perf_counter())
                done.set()

            send = client.send_goal_async(goal)
            send.add_done_callback(on_response)
            if not done.wait(30.0) or not send.result().accepted:
                print('goal not accepted')
                continue
            handle = send.result()
            moved = None
            t_end = time.monotonic() + 30.0
            while moved is None and time.monotonic() < t_end:
                with lock:
                    moved = next((t for t, v in commands if t > accepted[0] and (
                        len(v) != len(hold)
                        or max(abs(a - b) for a, b in zip(v, hold, strict=True)) > 1e-9)),
                        None)
                time.sleep(0.01)
            if moved is not None:
                delays.append(moved - accepted[0])
            cancel = handle.cancel_goal_async()
            t_end = time.monotonic() + 10.0
            while not cancel.done() and time.monotonic() < t_end:
                time.sleep(0.01)
            result = handle.get_result_async()
            t_end = time.monotonic() + 10.0
            while not result.done() and time.monotonic() < t_end:
                time.sleep(0.01)
            if result.done() and result.result().status not in (GoalStatus.STATUS_CANCELED,
                                                                 GoalStatus.STATUS_ABORTED,
                                                                 GoalStatus.STATUS_SUCCEEDED):
                print(f'goal ended with status {result.result().status}')
        if len(delays) > 1:
            d = np.array(delays[1:])
            print(f'\n== accepted ExecuteGait goal -> first streamed command ({robot}, {gait}):'
                  f' first goal {1e3 * delays[0]:.1f} ms; next {d.size}: {_ms(d)}, '
                  f'max {1e3 * d.max():.3f} ms')
        else:
            print(f'\n== accepted ExecuteGait goal -> first streamed command ({robot}): no '
                  'command moved')
    finally:
        client.destroy()
        node.destroy_subscription(sub)
        for proc in reversed(procs):
            _stop(proc)


def main() -> None:
    """Run the benchmarks."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--calls', type=int, default=200)
    parser.add_argument('--duration', type=float, default=20.0)
    parser.add_argument('--robots', default='')
    parser.add_argument('--rates', default='50,100,500')
    parser.add_argument('--goals', type=int, default=10)
    parser.add_argument('--execute-robot', default='sim_kinematic_snake')
    parser.add_argument('--skip', default='')
    args = parser.parse_args()
    os.environ.setdefault('ROS_DOMAIN_ID', '87')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    import rclpy
    from gait_common.robot_config import list_robots

    rclpy.init()
    node = rclpy.create_node('bench_nodes')
    executor, thread = _spin(node)
    skip = set(args.skip.split(','))
    try:
        if 'plan' not in skip:
            robots = args.robots.split(',') if args.robots else list_robots()
            bench_plan(node, robots, args.calls)
        if 'executor' not in skip:
            bench_executor(node, [float(r) for r in args.rates.split(',')], args.duration)
        if 'mock' not in skip:
            for twin in ('reduced', 'mujoco'):
                bench_mock(node, twin=twin)
        if 'execute' not in skip:
            bench_execute(node, args.execute_robot, args.goals)
    finally:
        executor.shutdown()
        thread.join(5.0)
        node.destroy_node()
        rclpy.shutdown()


if __name__ == '__main__':
    main()
