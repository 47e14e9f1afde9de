"""
Tests of the digital twin with models whose motion has a closed form.

- A connection that only turns the body (A = [[0, 0], [0, 0], [c, 0]]): theta = -c * delta r1.
- A pure-momentum model (A = 0, Gamma_bar = (1, 0, 0), Sigma = [[1, 0], [0, 0]]):
  rho = integral of r1_dot^2, and after the joints stop the body coasts straight at speed rho.
- First-order lag: a step command is followed as 1 - exp(-t / lag).
"""

from dataclasses import dataclass
import math

from gait_mechanics.lie import SE2
import numpy as np
import pytest
from servo_bridge.twin import DigitalTwin, JointMap, TwinError


@dataclass
class TurnModel:
    c: float = 0.5
    group = SE2
    l, m, k = 3, 2, 3  # noqa: E741 (the thesis' names)
    has_momentum = False

    def A(self, r):
        out = np.zeros((3, 2, *r.shape[1:]))
        out[2, 0] = self.c
        return out

    def Gamma_bar(self, r):
        return None

    def Sigma(self, r):
        return None


class MomentumModel:
    group = SE2
    l, m, k = 3, 2, 2  # noqa: E741 (the thesis' names)
    has_momentum = True

    def A(self, r):
        return np.zeros((3, 2, *r.shape[1:]))

    def Gamma_bar(self, r):
        out = np.zeros((3, 1, *r.shape[1:]))
        out[0, 0] = 1.0
        return out

    def Sigma(self, r):
        out = np.zeros((1, 2, 2, *r.shape[1:]))
        out[0, 0, 0] = 1.0
        return out


def _drive(twin, f, df, t_end, rate=100.0):
    for t in np.linspace(0.0, t_end, round(t_end * rate) + 1):
        twin.command(float(t), [f(t), 0.0], [df(t), 0.0])
    return twin.state()


def test_turning_connection_gives_theta_minus_c_delta_r():
    twin = DigitalTwin(TurnModel(0.5), JointMap.identity(['a', 'b']))
    state = _drive(twin, lambda t: math.sin(t), math.cos, 2.0)
    assert state.pose[2] == pytest.approx(-0.5 * math.sin(2.0), abs=1e-6)
    assert state.pose[:2] == pytest.approx([0.0, 0.0], abs=1e-12)
    assert state.joint_positions[0] == pytest.approx(math.sin(2.0), abs=1e-12)


def test_joint_map_offsets_and_gains_reach_the_base():
    joints = JointMap(('a', 'b'), (2.0, -1.0), (0.3, 0.0), (-9.0, -9.0), (9.0, 9.0),
                      (99.0, 99.0))
    twin = DigitalTwin(TurnModel(1.0), joints, initial_joints=[0.3, 0.0])
    # joint a = 0.3 + 2 r1: sweeping the joint from 0.3 to 1.3 moves r1 by 0.5.
    for t in np.linspace(0.0, 1.0, 101):
        twin.command(float(t), [0.3 + t, 0.0], [1.0, 0.0])
    assert twin.state().pose[2] == pytest.approx(-0.5, abs=1e-9)


def test_momentum_builds_with_shape_motion_and_the_body_coasts_after():
    twin = DigitalTwin(MomentumModel(), JointMap.identity(['a', 'b']), substep=0.0005)
    w = 2.0
    state = _drive(twin, lambda t: math.sin(w * t), lambda t: w * math.cos(w * t), math.pi)
    # rho = int_0^pi (w cos wt)^2 dt = w^2 pi / 2 ; x = int rho dt (closed form below).
    rho_end = w ** 2 * math.pi / 2
    x_end = w ** 2 * (math.pi ** 2 / 4 + (1 - math.cos(2 * w * math.pi)) / (8 * w ** 2))
    assert state.rho[0] == pytest.approx(rho_end, rel=1e-5)
    assert state.pose[0] == pytest.approx(x_end, rel=1e-4)
    coasting = twin.advance(math.pi + 2.0)
    assert coasting.rho[0] == pytest.approx(rho_end, rel=1e-5)
    assert coasting.pose[0] - state.pose[0] == pytest.approx(2.0 * rho_end, rel=1e-4)
    assert coasting.joint_velocities == pytest.approx([0.0, 0.0])


def test_first_order_lag_follows_a_step():
    lag = 0.1
    twin = DigitalTwin(TurnModel(), JointMap.identity(['a', 'b']), lag=lag, substep=0.0002)
    twin.command(0.0, [0.0, 0.0])
    twin.command(1e-6, [1.0, 0.0])
    for t in (0.05, 0.1, 0.3):
        state = twin.command(t, [1.0, 0.0])
        assert state.joint_positions[0] == pytest.approx(1.0 - math.exp(-t / lag), abs=2e-3)


def test_velocity_and_position_limits_clamp_the_joints():
    joints = JointMap(('a', 'b'), (1.0, 1.0), (0.0, 0.0), (-1.0, -1.0), (0.5, 1.0),
                      (2.0, 2.0))
    twin = DigitalTwin(TurnModel(), joints, lag=0.01)
    twin.command(0.0, [0.0, 0.0])
    state = twin.command(0.1, [5.0, 0.0])
    assert state.joint_positions[0] <= 0.2 + 1e-9  # at most 2 rad/s for 0.1 s
    state = twin.command(2.0, [5.0, 0.0])
    assert state.joint_positions[0] == pytest.approx(0.5)


def test_bad_input_is_refused():
    with pytest.raises(TwinError, match='lag must be >= 0'):
        DigitalTwin(TurnModel(), JointMap.identity(['a', 'b']), lag=-1.0)
    twin = DigitalTwin(TurnModel(), JointMap.identity(['a', 'b']))
    with pytest.raises(TwinError, match='needs 2 positions'):
        twin.command(0.0, [1.0])
    with pytest.raises(TwinError, match='finite'):
        twin.command(0.0, [math.nan, 0.0])


def test_lagged_joint_tracks_a_ramp_with_the_first_order_error():
    # y' = (u - y) / lag with u = v t: after the transient, y = v (t - lag) exactly.
    lag, v = 0.05, 0.8
    twin = DigitalTwin(TurnModel(), JointMap.identity(['a', 'b']), lag=lag, substep=0.0005)
    for t in np.linspace(0.0, 1.0, 101):
        state = twin.command(float(t), [v * t, 0.0], [v, 0.0])
    assert state.joint_positions[0] == pytest.approx(v * (1.0 - lag), abs=2e-3)
    assert state.joint_velocities[0] == pytest.approx(v, abs=2e-2)


def test_twin_matches_the_full_dynamics_on_the_ch8_robot():
    """
    The Ch. 8 VI snakeboard (massive middle link) has no exact integrating factor.

    The twin must carry the momentum residual term; its pose after one cycle of KD phi3 is
    compared with the full Lagrange-d'Alembert simulation of the core (an independent route).
    """
    from gait_mechanics.gaits import library_gaits
    from gait_mechanics.model import load_model
    from gait_mechanics.simulate import simulate

    spec = next(s for s in library_gaits('vi_snakeboard') if s.name == 'ch8_KD_phi3')
    model = load_model('vi_snakeboard', parameter_set='ch8_robot')
    assert model.integrating_factor_exact is False
    gait = spec.gait
    period = float(gait.period)
    full = simulate(model, gait, cycles=1, method='full')
    twin = DigitalTwin(model, JointMap.identity(['a', 'b']), substep=0.0005,
                       initial_joints=list(gait.r(0.0)))
    for t in np.linspace(0.0, period, 2001):
        twin.command(float(t), list(gait.r(float(t))), list(gait.r_dot(float(t))))
    pose = twin.state().pose
    scale = 1.0 + float(np.max(np.abs(full.net)))
    # Without the residual term the error is about 1e-3 (0.6 % of theta over 3 cycles).
    assert float(np.max(np.abs(pose - full.net))) < 1e-6 * scale


def _momentum_twin():
    return DigitalTwin(MomentumModel(), JointMap.identity(['a', 'b']), substep=0.0005)


def test_late_commands_after_an_idle_advance_replay_the_stretch():
    # A stalled mock: the twin advanced on its own (holding) while commands were queued;
    # when they arrive the stretch is replayed, as if the twin had never idled.
    w = 2.0

    def f(t):
        return math.sin(w * t)

    def df(t):
        return w * math.cos(w * t)

    reference, stalled = _momentum_twin(), _momentum_twin()
    ts = np.linspace(0.0, 2.0, 201)
    for t in ts:
        reference.command(float(t), [f(t), 0.0], [df(t), 0.0])
    for t in ts[ts <= 1.0]:
        stalled.command(float(t), [f(t), 0.0], [df(t), 0.0])
    held = stalled.advance(1.6)
    assert held.joint_positions[0] == pytest.approx(f(1.0))  # the hold, provisionally
    for t in ts[ts > 1.0]:
        stalled.command(float(t), [f(t), 0.0], [df(t), 0.0])
    a, b = reference.state(), stalled.state()
    assert stalled.revisions == 1 and stalled.stale_commands == 0
    assert b.time == a.time
    np.testing.assert_allclose(b.pose, a.pose, atol=1e-12)
    np.testing.assert_allclose(b.rho, a.rho, atol=1e-12)
    np.testing.assert_allclose(b.joint_positions, a.joint_positions, atol=1e-12)


def test_a_command_older_than_the_last_one_is_dropped():
    twin = _momentum_twin()
    twin.command(0.0, [0.0, 0.0])
    before = twin.command(0.5, [0.5, 0.0], [1.0, 0.0])
    after = twin.command(0.4, [9.0, 0.0])
    assert twin.stale_commands == 1
    assert after.time == before.time
    np.testing.assert_array_equal(after.joint_positions, before.joint_positions)
    # The stream goes on from the command taken at 0.5 s, not from the dropped one.
    assert twin.command(0.6, [0.6, 0.0], [1.0, 0.0]).joint_positions[0] == pytest.approx(0.6)


def test_a_long_idle_is_not_rewritten_by_a_command_from_the_next_stream():
    # Commands stopped, the twin held for 10 s (past REVISION_WINDOW); a new stream whose
    # first stamp is a moment before the twin's clock does not rewind the hold.
    twin = DigitalTwin(TurnModel(1.0), JointMap.identity(['a', 'b']))
    twin.command(0.0, [0.0, 0.0])
    twin.command(1.0, [1.0, 0.0], [0.0, 0.0])
    held = twin.advance(11.0)
    state = twin.command(10.999, [1.0, 0.0], [0.0, 0.0])
    assert twin.revisions == 0
    assert state.time == held.time
    np.testing.assert_allclose(state.pose, held.pose, atol=1e-12)
    assert twin.command(11.5, [1.5, 0.0], [1.0, 0.0]).pose[2] == pytest.approx(-1.5, abs=1e-4)
