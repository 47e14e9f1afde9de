"""
Benchmark of the serial bridge through the paced pty emulators.

Run: ``scripts/env python benchmarks/bench_bridge.py [--quick]``. Prints figures:

1. Link throughput at 115200 baud: command frames per second that reach the emulator
   (a pty paced at 10 bits per byte, as a UART link) against the theoretical frame limit
   ``baud / (10 * bytes per cycle)`` of the same link in the same run:
   (a) 2 servos, Maestro Set Multiple Targets, write-only; (b) 2 servos, SSC-32 timed group
   move, write-only; (c) 2 motors, RoboClaw command 67 + ack with read-back of encoders (78)
   and speeds (79) every cycle. Goal: >= 90 % of the limit.
2. Command-to-emulator latency: time from ``ControllerLink.submit`` (in-process) and from a
   ``/joint_commands`` publish (the bridge node as a separate process) to the emulator
   decoding the frame: p50 and p99.
3. The highest executor rate each protocol sustains with read-back at the robot file's
   baud and read-back rate: commands are submitted at rising rates; a rate is sustained
   when >= 95 % of the commands reach the emulator and the read-back keeps >= 90 % of its
   configured rate.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
import contextlib
import math
import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import tempfile
import time

from gait_common.hardware_schema import parse_hardware
import yaml

from servo_bridge.drivers import make_driver
from servo_bridge.emulators import MaestroEmulator, RoboclawEmulator, Ssc32Emulator
from servo_bridge.mapping import JointLimit, MotionLimiter
from servo_bridge.protocols import maestro as mp, roboclaw as rp, ssc32 as sp
from servo_bridge.transport import ControllerLink, SerialTransport

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / 'ros2_ws' / 'src' / 'gait_bringup' / 'config' / 'robots'
CASES = {'maestro': ('lego_pivoting_snake', MaestroEmulator),
         'ssc32': ('lego_kinematic_snake', Ssc32Emulator),
         'roboclaw': ('vi_snakeboard', RoboclawEmulator)}


def _robot(protocol: str, baud: int | None = None):
    robot, _ = CASES[protocol]
    data = yaml.safe_load((ROBOTS / f'{robot}.yaml').read_text())
    hw_map = dict(data['hardware'])
    if baud:
        hw_map['baud'] = baud
    hw = parse_hardware(hw_map, [j['name'] for j in data['joints']])
    limits = [JointLimit(*j['limits']['position'], j['limits']['velocity'],
                         j['limits']['acceleration']) for j in data['joints']]
    return hw, limits


def _pct(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


# --- 1. throughput -------------------------------------------------------------------------
def throughput(seconds: float) -> None:
    print('1. Link throughput at 115200 baud (frames/s reaching the emulator vs the limit)')
    baud = 115200
    for label, emu_cls, frame_fn in (
            ('2 servos, Maestro 0x9F', MaestroEmulator,
             lambda i: mp.encode_command(mp.SetMultipleTargets(0, (6000 + i % 400,
                                                                   6000 - i % 400)))),
            ('2 servos, SSC-32 group move', Ssc32Emulator,
             lambda i: sp.encode_command(sp.GroupMove((sp.ServoMove(0, 1500 + i % 400),
                                                       sp.ServoMove(1, 1500 - i % 400)), 20)))):
        with emu_cls(baud=baud) as emu, SerialTransport(emu.path, baud) as t:
            frame_len = len(frame_fn(0))
            i = 0
            start = time.monotonic()
            # Keep at most 256 bytes in flight (a UART transmit FIFO); a pty would otherwise
            # buffer tens of kilobytes and block the writer for seconds.
            while time.monotonic() - start < seconds:
                while t.stats.bytes_written - emu.bytes_in > 256:
                    time.sleep(0.0002)
                t.write(frame_fn(i))
                i += 1
            deadline = time.monotonic() + 2.0
            while emu.frames < i and time.monotonic() < deadline:
                time.sleep(0.01)
            with emu.lock:
                times = [ts for ts, _ in emu.log]
            # Frames decoded after the first batch, over the time since it (the first
            # batch's own bytes arrived before the clock started).
            later = [ts for ts in times if ts > times[0]]
            rate = len(later) / (times[-1] - times[0])
            limit = baud / (10 * frame_len)
            print(f'   {label:34s} {frame_len:3d} B/frame: {rate:8.1f} frames/s, limit '
                  f'{limit:8.1f}: {100 * rate / limit:5.1f} %')
    # 2 motors with read-back: each cycle = command 67 and reads 78, 79 in one write, then
    # the ack and both replies. The emulator runs as its own process (``gaitctl emulate``),
    # as it would be a separate device: no GIL shared with the host side.
    hw, limits = _robot('roboclaw', baud)
    with tempfile.TemporaryDirectory() as tmp, _emulator_process('roboclaw', baud, tmp) as path, \
            SerialTransport(path, baud, reply_timeout=0.2) as t:
        driver = make_driver(hw, limits)
        driver.on_connect(t)
        cmd, _ = driver.frame([0.1, -0.1])
        cycle_bytes = len(cmd) + 1 + 2 * (2 + 10)
        n = 0
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            driver.write_and_readback(t, [0.1 * math.sin(n / 50), -0.1], [0.0, 0.0], 0.01)
            n += 1
        elapsed = time.monotonic() - start
        rate = n / elapsed
        limit = baud / (10 * cycle_bytes)
        print(f'   {"2 motors, RoboClaw 67+78+79, 1 write":34s} {cycle_bytes:3d} B/cycle: '
              f'{rate:8.1f} cycles/s, limit {limit:8.1f}: {100 * rate / limit:5.1f} %')


@contextlib.contextmanager
def _emulator_process(device: str, baud: int, tmp: str) -> Iterator[str]:
    """Run ``gaitctl emulate DEVICE`` as a process; yield its port."""
    link = Path(tmp) / device
    argv = ['emulate', device, '--baud', str(baud), '--link', str(link)]
    code = f'import sys; from gait_bringup.gaitctl import main; sys.exit(main({argv!r}))'
    proc = subprocess.Popen([sys.executable, '-c', code],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert proc.stdout is not None
        path = proc.stdout.readline().strip()
        yield path
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()


# --- 2. latency ----------------------------------------------------------------------------
def _frame_times(emu: MaestroEmulator) -> dict[int, float]:
    """
    Return when each joint1 target first reached the emulator.

    Later frames repeating a target (the watchdog's hold) do not count.
    """
    first: dict[int, float] = {}
    with emu.lock:
        for ts, f in emu.log:
            if isinstance(f.command, mp.SetMultipleTargets):
                first.setdefault(f.command.targets[0], ts)
    return first


def latency_in_process(count: int) -> list[float]:
    hw, limits = _robot('maestro')
    with MaestroEmulator(baud=hw.baud) as emu:
        transport = SerialTransport(emu.path, hw.baud)
        fast = [JointLimit(lim.position_min, lim.position_max, 1e3, 1e6) for lim in limits]
        link = ControllerLink(transport, make_driver(hw, limits), MotionLimiter(fast),
                              command_timeout=1.0, readback_hz=hw.readback_hz)
        with link:
            while not link.status().link_up:
                time.sleep(0.01)
            link.set_streaming(True)
            sent: dict[int, float] = {}
            for i in range(count):
                rad = 0.001 * (i % 1000)
                qus = round(4 * (1500 + 636.62 * rad))
                sent[qus] = time.monotonic()
                link.submit([rad, 0.0])
                time.sleep(0.02)
            time.sleep(0.2)
            got = _frame_times(emu)
    return [got[k] - t for k, t in sent.items() if k in got]


def latency_over_ros(count: int) -> list[float] | None:
    try:
        import rclpy
        from rclpy.context import Context
        from sensor_msgs.msg import JointState
    except ImportError:
        return None
    exe = ROOT / 'ros2_ws' / 'install' / 'servo_bridge' / 'lib' / 'servo_bridge' / \
        'servo_bridge_node'
    env = dict(os.environ, ROS_DOMAIN_ID='97', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    with tempfile.TemporaryDirectory() as tmp, \
            MaestroEmulator(link=Path(tmp) / 'maestro') as emu:
        proc = subprocess.Popen([sys.executable, str(exe), '--ros-args', '-p',
                                 'robot:=lego_pivoting_snake', '-p', f'port:={emu.path}'],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        context = Context()
        rclpy.init(context=context, domain_id=97)
        try:
            node = rclpy.create_node('bench_bridge', context=context)
            pub = node.create_publisher(JointState, '/joint_commands', 10)
            deadline = time.monotonic() + 20
            while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(1.0)
            sent: dict[int, float] = {}
            for i in range(count):
                # 0.5 mrad steps at 50 Hz stay far inside the joint's speed limit, so the
                # limiter passes them through and each target is unique.
                rad = 0.0005 * (i % 2000)
                qus = round(4 * (1500 + 636.62 * rad))
                msg = JointState(name=['joint1', 'joint2'], position=[rad, 0.0])
                sent[qus] = time.monotonic()
                pub.publish(msg)
                time.sleep(0.02)
            time.sleep(0.3)
            got = _frame_times(emu)
            node.destroy_node()
        finally:
            rclpy.shutdown(context=context)
            proc.terminate()
            proc.wait(5)
    return [got[k] - t for k, t in sent.items() if k in got]


# --- 3. highest executor rate --------------------------------------------------------------
def _trial(protocol: str, rate: int, seconds: float, baud: int | None) -> tuple[float, float]:
    """Stream at ``rate`` for ``seconds``; return (share of commands delivered, read-back Hz)."""
    hw, limits = _robot(protocol, baud)
    _, emu_cls = CASES[protocol]
    with emu_cls(baud=hw.baud) as emu:
        transport = SerialTransport(emu.path, hw.baud, reply_timeout=hw.reply_timeout)
        link = ControllerLink(transport, make_driver(hw, limits), MotionLimiter(limits),
                              command_timeout=1.0, readback_hz=hw.readback_hz)
        with link:
            while not link.status().link_up:
                time.sleep(0.01)
            link.set_streaming(True)
            start = time.monotonic()
            n = 0
            while (now := time.monotonic()) - start < seconds:
                link.submit([0.3 * math.sin(now - start), 0.0])
                n += 1
                next_t = start + n / rate
                if next_t > now:
                    time.sleep(next_t - now)
            readback = link.status().readback_rate
            with emu.lock:
                written = sum(1 for ts, f in emu.log if ts >= start and _is_command(f))
    return written / n, readback


def sustained_rate(protocol: str, rates: list[int], seconds: float,
                   baud: int | None = None) -> tuple[int, list[str]]:
    """
    Return the highest rate sustained (best of two trials per rate) and one note per rate.

    The emulator shares this process (and its GIL) with the link; on a loaded machine a
    trial can fail for reasons outside the link, hence the second trial.
    """
    hw, _ = _robot(protocol, baud)
    best = 0
    notes = []
    for rate in rates:
        share, readback = max(_trial(protocol, rate, seconds, baud) for _ in range(2))
        ok = share >= 0.95 and readback >= 0.9 * hw.readback_hz
        notes.append(f'{rate} Hz: {100 * share:.0f} % of commands, read-back '
                     f'{readback:.1f} Hz{"" if ok else " (not sustained)"}')
        if not ok:
            break
        best = rate
    return best, notes


def _is_command(frame) -> bool:
    if isinstance(frame, mp.MaestroPacket):
        return isinstance(frame.command, mp.SetMultipleTargets | mp.SetTarget)
    if isinstance(frame, sp.GroupMove):
        return True
    return isinstance(frame, rp.Request) and frame.command in (
        rp.CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION, rp.CMD_M1_SPEED_ACCEL_DECCEL_POSITION)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--quick', action='store_true', help='shorter runs')
    args = parser.parse_args()
    seconds = 1.0 if args.quick else 3.0
    print(f'(load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; figures vary '
          'with load)')
    throughput(seconds)
    print('2. Command-to-emulator latency (Maestro, 115200 baud)')
    lat = latency_in_process(100 if args.quick else 400)
    print(f'   ControllerLink.submit -> emulator: p50 {1e3 * statistics.median(lat):.2f} ms, '
          f'p99 {1e3 * _pct(lat, 0.99):.2f} ms ({len(lat)} commands)')
    ros = latency_over_ros(100 if args.quick else 400)
    if ros:
        print(f'   /joint_commands publish -> emulator (node process): p50 '
              f'{1e3 * statistics.median(ros):.2f} ms, p99 {1e3 * _pct(ros, 0.99):.2f} ms, '
              f'max {1e3 * max(ros):.1f} ms ({len(ros)} commands)')
    print('3. Highest executor rate sustained with read-back (robot file baud and read-back)')
    rates = [50, 100, 200, 400, 800, 1600]
    for protocol, baud in (('maestro', None), ('ssc32', None), ('roboclaw', None),
                           ('roboclaw', 115200)):
        hw, _ = _robot(protocol, baud)
        best, notes = sustained_rate(protocol, rates, 1.0 if args.quick else 2.0, baud)
        print(f'   {protocol:8s} ({hw.baud} baud, read-back {hw.readback_hz:g} Hz): '
              f'{best} Hz')
        for note in notes:
            print(f'      {note}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
