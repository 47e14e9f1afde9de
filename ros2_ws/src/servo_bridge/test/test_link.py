"""The streaming thread against emulators: tracking, watchdog, estop, faults, reconnect."""

from collections.abc import Callable
import math
from pathlib import Path
import time

from gait_common.hardware_schema import parse_hardware
import pytest
import yaml

from servo_bridge.drivers import make_driver
from servo_bridge.emulators import Faults, MaestroEmulator, RoboclawEmulator, Ssc32Emulator
from servo_bridge.mapping import JointLimit, MotionLimiter
from servo_bridge.protocols import maestro as mp
from servo_bridge.transport import ControllerLink, SerialTransport

# Timing-sensitive (reply timeouts, watchdogs): one at a time on one pytest-xdist worker.
pytestmark = pytest.mark.xdist_group('realtime')

ROBOTS = Path(__file__).resolve().parents[2] / 'gait_bringup' / 'config' / 'robots'


def _link(robot: str, port: str, timeout: float = 0.25, **maestro: object) -> ControllerLink:
    data = yaml.safe_load((ROBOTS / f'{robot}.yaml').read_text())
    if maestro:
        data['hardware']['maestro'].update(maestro)
    hw = parse_hardware(data['hardware'], [j['name'] for j in data['joints']])
    limits = [JointLimit(*j['limits']['position'], j['limits']['velocity'],
                         j['limits']['acceleration']) for j in data['joints']]
    transport = SerialTransport(port, hw.baud, reply_timeout=hw.reply_timeout,
                                backoff_initial=0.02,
                                backoff_max=0.1)
    return ControllerLink(transport, make_driver(hw, limits), MotionLimiter(limits),
                          command_timeout=timeout, readback_hz=50)


def _wait(predicate: Callable[[], bool], timeout: float = 3.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    return False


def _stream(link: ControllerLink, seconds: float, fn: Callable[[float], list[float]]) -> None:
    start = time.monotonic()
    while (t := time.monotonic() - start) < seconds:
        link.submit(fn(t))
        time.sleep(0.02)


def test_maestro_tracks_and_sets_speed_limits():
    with MaestroEmulator() as emu, _link('lego_pivoting_snake', emu.path) as link:
        assert _wait(lambda: link.status().link_up)
        link.set_streaming(True)
        _stream(link, 0.6, lambda t: [0.3, -0.2])
        link.submit([0.3, -0.2])
        assert _wait(lambda: abs(emu.positions_us()[0] - (1500 + 636.62 * 0.3)) < 1.0)
        # The read-back is the emulator's position mapped back through the calibration.
        assert _wait(lambda: abs(link.status().measured.positions[1] + 0.2) < 0.002)
        # Set Speed from the joint limit (with the margin): 1.5 * 6 rad/s * 636.62 us/rad
        # / 25 us/s per unit; Set Acceleration: 1.5 * 60 rad/s^2 * 636.62 / 312.5.
        assert emu.servos[0].speed == math.ceil(1.5 * 6.0 * 636.62 / 25.0)
        assert emu.servos[0].acceleration == math.ceil(1.5 * 60.0 * 636.62 / 312.5)


def test_watchdog_holds_servos():
    with MaestroEmulator() as emu, _link('lego_pivoting_snake', emu.path) as link:
        assert _wait(lambda: link.status().link_up)
        link.set_streaming(True)
        _stream(link, 0.3, lambda t: [0.5 * math.sin(8 * t), 0.0])
        assert _wait(lambda: link.status().watchdog_tripped, 1.0)
        assert link.status().watchdog_trips == 1
        assert any(e == 'watchdog' for _, e in link.events)
        # Holding: the servo's target is where it was, so it stops there.
        time.sleep(0.1)
        targets = emu.targets_us()[:2]
        time.sleep(0.2)
        assert emu.targets_us()[:2] == targets
        assert emu.positions_us()[0] == pytest.approx(targets[0], abs=0.5)


def test_estop_ignores_commands_until_restarted():
    with MaestroEmulator() as emu, _link('lego_pivoting_snake', emu.path) as link:
        assert _wait(lambda: link.status().link_up)
        link.set_streaming(True)
        link.estop()
        _stream(link, 0.2, lambda t: [1.0, 1.0])
        assert link.status().estopped
        assert emu.targets_us()[0] == 1500.0
        link.set_streaming(True)
        _stream(link, 0.2, lambda t: [0.1, 0.1])
        assert _wait(lambda: emu.targets_us()[0] > 1500.0)


def test_corrupted_replies_are_counted_not_fatal():
    faults = Faults(corrupt_rate=0.5, drop_rate=0.02)
    with Ssc32Emulator(faults=faults, seed=3) as emu, \
            _link('lego_kinematic_snake', emu.path) as link:
        assert _wait(lambda: link.status().link_up)
        link.set_streaming(True)
        _stream(link, 1.0, lambda t: [0.2, 0.2])
        st = link.status()
        assert st.stats.protocol_errors + st.stats.timeouts > 0
        assert st.link_up and st.stats.replies > 10
        faults.corrupt_rate = faults.drop_rate = 0.0
        assert _wait(lambda: abs(link.status().measured.positions[0] - 0.2) < 0.02)


def test_roboclaw_bad_crc_counted_and_brakes_on_watchdog():
    faults = Faults(bad_crc_rate=0.3)
    with RoboclawEmulator(baud=38400, faults=faults, seed=1) as emu, \
            _link('vi_snakeboard', emu.path) as link:
        assert _wait(lambda: link.status().link_up, 5.0)
        link.set_streaming(True)
        _stream(link, 0.8, lambda t: [0.5, -0.5])
        assert link.status().stats.crc_errors > 0
        assert _wait(lambda: link.status().watchdog_tripped, 1.0)
        # Braking: speed 0 commanded to both motors, and they stop.
        assert _wait(lambda: all(m.mode == 'speed' and m.target_speed == 0
                                 for m in emu.motors))
        assert _wait(lambda: max(abs(s) for s in emu.speeds()) < 1.0)


def test_mute_controller_and_vanishing_port(tmp_path):
    port = tmp_path / 'maestro'
    with MaestroEmulator(link=port) as emu, _link('lego_pivoting_snake', str(port)) as link:
        assert _wait(lambda: link.status().link_up)
        emu.faults.mute = True
        assert _wait(lambda: not link.status().answering)
        emu.faults.mute = False
        assert _wait(lambda: link.status().answering)
        emu.vanish()
        assert _wait(lambda: not link.status().link_up)
        assert link.status().stats.disconnects >= 1
        emu.restore()
        assert _wait(lambda: link.status().link_up)
        assert link.status().stats.reconnects >= 1
        # Streaming resumes over the new pty.
        link.set_streaming(True)
        _stream(link, 0.3, lambda t: [0.4, 0.0])
        assert _wait(lambda: emu.targets_us()[0] > 1500.0)
        assert isinstance(link.driver.framing, mp.MaestroFraming)


def test_maestro_pololu_protocol_with_crc_counts_device_crc_errors():
    # Host bytes lost on the line break the CRC-7 of their command: the Maestro drops the
    # command and sets its serial CRC error bit, which the link polls with Get Errors.
    faults = Faults(rx_drop_rate=0.02)
    with MaestroEmulator(crc=True, faults=faults, seed=5) as emu, \
            _link('lego_pivoting_snake', emu.path, protocol='pololu', crc=True) as link:
        assert _wait(lambda: link.status().link_up)
        assert 'CRC-7' in link.status().controller
        link.set_streaming(True)
        _stream(link, 1.5, lambda t: [0.3 * math.sin(4 * t), 0.1])
        assert emu.crc_errors > 0
        assert _wait(lambda: link.status().device_crc_errors > 0)
        faults.rx_drop_rate = 0.0
        _stream(link, 0.5, lambda t: [0.25, 0.1])
        assert _wait(lambda: abs(emu.targets_us()[0] - (1500 + 636.62 * 0.25)) < 0.5)
        assert link.status().link_up


def test_slow_replies_time_out_and_the_link_recovers():
    faults = Faults(reply_delay=0.02)  # slow but within the 0.1 s reply timeout
    with Ssc32Emulator(faults=faults) as emu, _link('lego_kinematic_snake', emu.path) as link:
        assert _wait(lambda: link.status().link_up)
        link.set_streaming(True)
        _stream(link, 0.3, lambda t: [0.1, 0.0])
        assert link.status().stats.timeouts == 0
        faults.reply_delay = 0.3  # far beyond the timeout
        _stream(link, 0.8, lambda t: [0.2, 0.0])
        st = link.status()
        assert st.stats.timeouts > 0 and st.link_up
        faults.reply_delay = 0.0
        _stream(link, 0.5, lambda t: [0.2, 0.0])
        assert _wait(lambda: link.status().answering)
        assert _wait(lambda: abs(link.status().measured.positions[0] - 0.2) < 0.02)


def test_stalled_motor_does_not_move_and_the_read_back_shows_it():
    faults = Faults(stall=True)
    with RoboclawEmulator(baud=38400, faults=faults) as emu, \
            _link('vi_snakeboard', emu.path) as link:
        assert _wait(lambda: link.status().link_up, 5.0)
        link.set_streaming(True)
        _stream(link, 0.5, lambda t: [0.5, 0.5])
        assert emu.encoders() == [0.0, 0.0]
        assert link.status().measured.positions == (0.0, 0.0)
        assert link.status().commanded[0] > 0.1
        faults.stall = False
        _stream(link, 1.0, lambda t: [0.5, 0.5])
        assert _wait(lambda: abs(link.status().measured.positions[0] - 0.5) < 0.01)
