"""Joint mapping round trips, clamping, and the motion limiter against kinematic bounds."""

import math

from gait_common.hardware_schema import MotorChannel, ServoChannel
import pytest

from servo_bridge.mapping import (counts_to_rad, JointLimit, MotionLimiter, qpps_to_rad_per_s,
                                  qus_to_rad, rad_per_s_to_qpps, rad_to_counts, rad_to_qus,
                                  rad_to_us, us_to_rad)

# 2000 us over pi rad: a 180-degree servo (1000 us per 90 degrees).
SERVO = ServoChannel('j', 0, 1500.0, 2000.0 / math.pi, 1, 500.0, 2500.0)
REVERSED = ServoChannel('j', 0, 1400.0, 600.0, -1, 900.0, 2100.0)
MOTOR = MotorChannel('j', 128, 1, 1440.0, 2.0, 1, 100, 5000, 20000)


def test_servo_quarter_turn_is_500_us():
    assert rad_to_us(SERVO, math.pi / 4) == pytest.approx(2000.0)
    assert rad_to_us(SERVO, -math.pi / 4) == pytest.approx(1000.0)
    assert rad_to_qus(SERVO, 0.0) == 6000


@pytest.mark.parametrize('ch', [SERVO, REVERSED])
@pytest.mark.parametrize('rad', [-0.7, -0.1, 0.0, 0.33, 0.8])
def test_servo_round_trip(ch, rad):
    assert us_to_rad(ch, rad_to_us(ch, rad)) == pytest.approx(rad, abs=1e-12)
    # Quarter-microsecond resolution: error at most 1/8 us.
    assert abs(qus_to_rad(ch, rad_to_qus(ch, rad)) - rad) <= 0.125 / ch.us_per_rad + 1e-12


def test_servo_clamps_to_its_range():
    assert rad_to_us(SERVO, 10.0) == 2500.0
    assert rad_to_us(SERVO, -10.0) == 500.0
    # Direction -1: a positive angle shortens the pulse, clamped at min_us.
    assert rad_to_us(REVERSED, 5.0) == 900.0
    assert rad_to_us(REVERSED, 0.5) == pytest.approx(1400.0 - 300.0)


def test_encoder_counts_of_one_joint_turn():
    # One joint revolution = counts_per_rev * gear_ratio counts (belt ratio 2: motor turns twice).
    assert rad_to_counts(MOTOR, 2 * math.pi) - rad_to_counts(MOTOR, 0.0) == 2880
    assert rad_to_counts(MOTOR, 0.0) == 100
    flipped = MotorChannel('j', 128, 2, 1440.0, 2.0, -1, 0, 5000, 20000)
    assert rad_to_counts(flipped, math.pi / 2) == -720
    assert rad_per_s_to_qpps(MOTOR, math.pi) == 1440


@pytest.mark.parametrize('rad', [-2.5, -0.01, 0.0, 1.0, 2.7])
def test_encoder_round_trip(rad):
    counts = rad_to_counts(MOTOR, rad)
    assert abs(counts_to_rad(MOTOR, counts) - rad) <= 0.5 * 2 * math.pi / 2880 + 1e-12
    assert qpps_to_rad_per_s(MOTOR, rad_per_s_to_qpps(MOTOR, rad)) == pytest.approx(
        rad, abs=2 * math.pi / 2880)


def test_limiter_respects_velocity_and_acceleration():
    lim = JointLimit(-1.0, 1.0, 2.0, 10.0)
    limiter = MotionLimiter([lim])
    limiter.reset([0.0])
    dt = 0.01
    prev_p, prev_v = 0.0, 0.0
    for _ in range(300):
        (p,) = limiter.step([0.9], dt)
        v = (p - prev_p) / dt
        assert abs(v) <= lim.velocity + 1e-9
        assert abs(v - prev_v) <= lim.acceleration * dt + 1e-9
        prev_p, prev_v = p, v
    # It arrives, without overshoot (never beyond the target).
    assert prev_p == pytest.approx(0.9)


def test_limiter_time_to_target_matches_trapezoid():
    # Distance 0.9 rad, v 2 rad/s, a 10 rad/s^2: ramp 0.2 s (0.2 rad) each way, cruise 0.25 s.
    lim = JointLimit(-1.0, 1.0, 2.0, 10.0)
    limiter = MotionLimiter([lim])
    limiter.reset([0.0])
    dt = 0.001
    steps = 0
    while limiter.step([0.9], dt)[0] < 0.9 - 1e-9:
        steps += 1
    assert steps * dt == pytest.approx(0.2 + 0.25 + 0.2, abs=0.03)


def test_limiter_clamps_positions():
    limiter = MotionLimiter([JointLimit(-0.5, 0.5, 100.0, 1e6)])
    limiter.reset([3.0])
    assert limiter.position == [0.5]
    for _ in range(100):
        out = limiter.step([-4.0], 0.01)
    assert out == [-0.5]
