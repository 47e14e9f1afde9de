"""Emulator dynamics against closed forms (speed-limited and trapezoidal moves), over a pty."""

import os
import select
import time

import pytest

from servo_bridge.emulators import parse_faults, RoboclawEmulator, Ssc32Emulator
from servo_bridge.emulators.maestro import ServoState
from servo_bridge.emulators.roboclaw import MotorState
from servo_bridge.emulators.ssc32 import _Move
from servo_bridge.protocols import roboclaw as rp, ssc32 as sp
from servo_bridge.transport import SerialTransport, TransportError


def _time_to_target(servo: ServoState, dt: float = 0.001) -> float:
    t = 0.0
    while servo.position != servo.target and t < 10:
        servo.step(dt)
        t += dt
    return t


def test_maestro_speed_limit():
    # Speed 10 = 10 x 0.25 us / 10 ms = 250 us/s = 1000 qus/s: 2000 qus take 2 s.
    servo = ServoState(target=8000, position=6000.0, speed=10)
    assert _time_to_target(servo) == pytest.approx(2.0, abs=0.002)


def test_maestro_acceleration_trapezoid():
    # Accel 1 = 0.25 us / 10 ms / 80 ms = 1250 qus/s^2, speed 1000 qus/s: 0.8 s ramps of
    # 400 qus each, 1200 qus cruise at 1000 qus/s: 2.8 s in all.
    # (The braking tail's last half quarter-microsecond, below the Maestro's resolution,
    # takes the final 30 ms of the continuous profile.)
    servo = ServoState(target=8000, position=6000.0, speed=10, acceleration=1)
    assert _time_to_target(servo) == pytest.approx(2.8, abs=0.03)


def test_ssc32_timed_move_interpolates():
    move = _Move(1000.0, 2000.0, 10.0, 1.0)
    assert move.at(10.5) == pytest.approx(1500.0)
    assert move.at(12.0) == 2000.0


def test_roboclaw_position_move_reaches_target():
    motor = MotorState()
    motor.mode, motor.accel, motor.deccel, motor.max_speed = 'position', 2000.0, 2000.0, 1000.0
    motor.target_position = 3000.0
    peak = 0.0
    for _ in range(5000):
        motor.step(0.001, 0.01, 40.0)
        peak = max(peak, motor.speed)
    # Trapezoid: 0.5 s ramps of 250 counts, 2500 counts cruise at 1000 qpps: done in 3.5 s.
    assert motor.encoder == pytest.approx(3000.0, abs=1.0)
    assert peak == pytest.approx(1000.0, rel=0.05)


def test_roboclaw_speed_command_ramps():
    motor = MotorState()
    motor.target_speed, motor.accel = 500.0, 1000.0
    for _ in range(250):
        motor.step(0.001, 0.01, 40.0)
    # Half-way up the 0.5 s ramp (v = a t = 250), lagging by about tau.
    assert motor.ref_speed == pytest.approx(250.0, abs=1.0)
    for _ in range(1000):
        motor.step(0.001, 0.01, 40.0)
    assert motor.speed == pytest.approx(500.0, rel=0.01)


def test_ssc32_over_pty_moves_and_reports():
    with Ssc32Emulator() as emu, SerialTransport(emu.path, 115200, reply_timeout=0.2) as t:
        t.write(sp.encode_command(sp.GroupMove((sp.ServoMove(0, 2000), sp.ServoMove(1, 1000)),
                                               3000)))
        assert t.request(b'Q\r', sp.decode_movement) is True
        pulses = t.request(sp.encode_command(sp.QueryPulse((0, 1))),
                           lambda b: sp.decode_pulses(b, 2))
        assert 1500 <= pulses[0] <= 2000 and 1000 <= pulses[1] <= 1500
        assert emu.frames == 3


def test_roboclaw_over_pty_ignores_bad_crc():
    with RoboclawEmulator() as emu, SerialTransport(emu.path, 38400, reply_timeout=0.1) as t:
        good = rp.speed_accel_deccel_position(0x80, 1, 1000, 2000, 1000, 5000, 1)
        t.write(good)
        assert t.read_frame(rp.decode_ack) is None
        t.write(good[:-1] + bytes((good[-1] ^ 0xFF,)))
        with pytest.raises(TransportError):
            t.read_frame(rp.decode_ack)
        assert emu.crc_errors == 1
        assert emu.motors[0].target_position == 5000


def test_fault_specs():
    f = parse_faults(['drop=0.1', 'bad-crc=0.5', 'delay=0.02', 'stall'])
    assert (f.drop_rate, f.bad_crc_rate, f.reply_delay, f.stall) == (0.1, 0.5, 0.02, True)
    with pytest.raises(ValueError, match='unknown'):
        parse_faults(['lightning=1'])
    with pytest.raises(ValueError, match='out of range'):
        parse_faults(['drop=2'])


def test_emulator_paces_at_the_baud_rate():
    # 96 bytes at 9600 baud, 10 bits each, cannot be answered in less than 0.1 s: the
    # emulator acts on a frame only once its last byte could have arrived.
    with Ssc32Emulator(baud=9600) as emu:
        fd = os.open(emu.path, os.O_RDWR | os.O_NOCTTY)
        try:
            line = sp.encode_command(sp.GroupMove(tuple(sp.ServoMove(c, 1500 + c)
                                                        for c in range(10))))
            payload = line + b'Q\r' * ((96 - len(line)) // 2)
            assert len(payload) <= 96
            start = time.monotonic()
            os.write(fd, payload)
            got = b''
            while len(got) < (len(payload) - len(line)) // 2:
                select.select([fd], [], [], 1.0)
                got += os.read(fd, 100)
            elapsed = time.monotonic() - start
        finally:
            os.close(fd)
    assert elapsed >= len(payload) * 10 / 9600 * 0.99
