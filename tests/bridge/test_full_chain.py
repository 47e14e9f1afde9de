"""
The whole chain as separate processes over DDS: planner + executor + bridge + emulator.

The planner plans a library gait of the robot (``~/plan_gait``), the test hands the
trajectory to the executor (its ``trajectory_topic``), the executor streams
``/joint_commands``, the bridge turns them into bytes on the emulator's pty. The emulator's
positions must track the executor's commands (which end on the planned trajectory's end),
and ``/joint_states`` must be the emulator's read-back. lego_pivoting_snake runs on its
Maestro and, through a variant of its robot file found first on ``$GAIT_ROBOT_CONFIG_PATH``,
on an SSC-32; vi_snakeboard on its RoboClaw, starting at a regular shape (a1 != a2).
"""

from __future__ import annotations

import bisect
import math
from pathlib import Path
import threading
import time

import pytest
import yaml

from servo_bridge.emulators import MaestroEmulator, RoboclawEmulator, Ssc32Emulator

# Timing-sensitive: these run one at a time on one worker (see conftest.py).
pytestmark = [pytest.mark.ros, pytest.mark.xdist_group('realtime')]

ROBOTS = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src' / 'gait_bringup' / 'config' / \
    'robots'
TRAJECTORY_TOPIC = '/full_chain/joint_trajectory'
#: vi_snakeboard: 1440 counts per motor turn, belt ratio 2.
COUNTS_PER_RAD = 1440 * 2.0 / (2 * math.pi)

#: protocol: robot, gait, period (s), emulator factory, joint angles of the emulator's state,
#: robot file lending its hardware section (None: the robot's own).
CASES = {
    'maestro': ('lego_pivoting_snake', 'phi1', 5.0, lambda link: MaestroEmulator(link=link),
                lambda emu: [(us - 1500.0) / 636.62 for us in emu.positions_us()[:2]], None),
    'ssc32': ('lego_pivoting_snake', 'phi1', 5.0, lambda link: Ssc32Emulator(link=link),
              lambda emu: [(emu.position_us(c) - 1500.0) / 636.62 for c in (0, 1)],
              'lego_kinematic_snake'),
    'roboclaw': ('vi_snakeboard', 'KD_phi1', 3.0, lambda link: _snakeboard(link),
                 lambda emu: [c / COUNTS_PER_RAD for c in emu.encoders()], None),
}


def _snakeboard(link: Path) -> RoboclawEmulator:
    """Return a RoboClaw emulator whose motors rest at a regular shape (a1 - a2 = 0.8)."""
    emu = RoboclawEmulator(link=link, baud=38400)
    for motor, rad in zip(emu.motors, (0.4, -0.4), strict=True):
        motor.encoder = motor.ref_position = rad * COUNTS_PER_RAD
    return emu


def _variant(tmp_path: Path, robot: str, hardware_of: str) -> Path:
    """Write ``robot``'s file with the hardware section of ``hardware_of``; return its dir."""
    data = yaml.safe_load((ROBOTS / f'{robot}.yaml').read_text())
    data['hardware'] = yaml.safe_load((ROBOTS / f'{hardware_of}.yaml').read_text())['hardware']
    folder = tmp_path / 'robots'
    folder.mkdir()
    (folder / f'{robot}.yaml').write_text(yaml.safe_dump(data))
    return folder


def _interp(times: list[float], values: list[list[float]], t: float) -> list[float]:
    i = bisect.bisect_left(times, t)
    if i == 0:
        return values[0]
    if i >= len(times):
        return values[-1]
    s = (t - times[i - 1]) / (times[i] - times[i - 1])
    return [a + s * (b - a) for a, b in zip(values[i - 1], values[i], strict=True)]


@pytest.mark.parametrize('protocol', list(CASES))
def test_gait_runs_through_the_bridge(protocol, tmp_path, ros_process, probe, wait_until):
    from gait_interfaces.msg import GaitRequest
    from gait_interfaces.srv import PlanGait
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory

    robot, gait, period, make, angles, hardware_of = CASES[protocol]
    env = {}
    if hardware_of:
        env['GAIT_ROBOT_CONFIG_PATH'] = str(_variant(tmp_path, robot, hardware_of))
    link = tmp_path / f'{protocol}-port'
    commands: list[tuple[float, list[float]]] = []
    probe.node.create_subscription(
        JointState, '/joint_commands',
        lambda m: commands.append((time.monotonic(), list(m.position))), 100)
    qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    trajectory_pub = probe.node.create_publisher(JointTrajectory, TRAJECTORY_TOPIC, qos)
    with make(link) as emu:
        bridge = ros_process('servo_bridge', 'servo_bridge_node', '--ros-args',
                             '-p', f'robot:={robot}', '-p', f'port:={link}', env=env)
        planner = ros_process('gait_planner', 'planner_node', '--ros-args',
                              '-p', f'robot:={robot}', env=env)
        executor = ros_process('gait_executor', 'executor_node', '--ros-args',
                               '-p', f'robot:={robot}', '-p', 'rate_hz:=50.0',
                               '-p', f'trajectory_topic:={TRAJECTORY_TOPIC}', env=env)
        wait_until(lambda: probe.last_diag().get('link') == 'up'
                   and probe.last_diag().get('lifecycle') == 'active', 30, what='bridge up')
        assert probe.last_diag()['protocol'] == protocol
        wait_until(lambda: probe.last_state() is not None, 10, what='joint states')
        answer = probe.call(PlanGait, '/gait_planner/plan_gait',
                            PlanGait.Request(request=GaitRequest(robot=robot, gait=gait, cycles=1,
                                                                 period=period)),
                            timeout=60.0)
        assert answer.success, answer.message
        traj = answer.trajectory
        times = [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in traj.points]
        order = [list(traj.joint_names).index(n) for n in ('joint1', 'joint2')]
        points = [[p.positions[i] for i in order] for p in traj.points]
        wait_until(lambda: trajectory_pub.get_subscription_count() > 0, 20,
                   what='executor subscribed')
        # Sample the emulator while the executor streams the trajectory.
        samples: list[tuple[float, list[float]]] = []
        done = threading.Event()

        def sample() -> None:
            while not done.is_set():
                samples.append((time.monotonic(), angles(emu)))
                time.sleep(0.01)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        published = time.monotonic()
        trajectory_pub.publish(traj)
        try:
            # The executor may hold (stream the current position) before; the trajectory's
            # time 0 is its first command after the publish.
            wait_until(lambda: any(t > published for t, _ in commands), 10,
                       what='executor commands')
            t0 = next(t for t, _ in commands if t > published)
            wait_until(lambda: time.monotonic() > t0 + times[-1] + 0.8, times[-1] + 10,
                       what='end of the trajectory')
        finally:
            done.set()
            sampler.join(2.0)
        # The emulator followed the executor's commands (as this probe received them): compare
        # each sample with the commands at the same time, allowing the bridge's lag (best
        # shift <= 0.3 s). The commands themselves follow the planned trajectory.
        cmd_times = [t - t0 for t, _ in commands if t >= t0]
        cmd_values = [q for t, q in commands if t >= t0]
        during = [(t - t0, q) for t, q in samples if t0 + 0.2 <= t <= t0 + times[-1]]
        assert len(during) > 50 and len(cmd_times) > 50

        def errors(lag: float) -> list[float]:
            return [max(abs(a - b) for a, b in zip(q, _interp(cmd_times, cmd_values, t - lag),
                                                   strict=True)) for t, q in during]

        lag = min((0.01 * k for k in range(31)), key=lambda d: sum(e * e for e in errors(d)))
        err = sorted(errors(lag))
        p50, p90 = err[len(err) // 2], err[int(0.9 * len(err))]
        diag = probe.last_diag()
        print(f'{protocol}: lag {lag:.2f} s, error p50 {p50:.4f} p90 {p90:.4f} max '
              f'{err[-1]:.4f} rad; timeouts {diag.get("timeouts")}, watchdog trips '
              f'{diag.get("watchdog_trips")}, protocol errors {diag.get("protocol_errors")}')
        span = max(max(p) - min(p) for p in zip(*points, strict=True))
        assert span > 0.5, 'the gait should move the joints'
        # Percentiles, not the maximum: a loaded machine can stall any process for a moment.
        assert p50 < 0.03 * span, f'median tracking error {p50:.3f} rad over a {span:.2f} span'
        assert p90 < 0.1 * span, f'p90 tracking error {p90:.3f} rad over a {span:.2f} span'
        end = _interp(cmd_times, cmd_values, times[-1] + 0.5)
        assert end == pytest.approx(points[-1], abs=0.02), 'the executor ends on the plan'
        # It ended where the trajectory ends; /joint_states reports the emulator's read-back.
        assert angles(emu) == pytest.approx(points[-1], abs=0.03)
        wait_until(lambda: probe.last_state().header.frame_id == 'measured'
                   and max(abs(a - b) for a, b in zip(probe.last_state().position, angles(emu),
                                                      strict=True)) < 0.02,
                   5, what='joint states = emulator read-back')
        assert bridge.alive() and planner.alive() and executor.alive()
        assert emu.internal_errors == []
