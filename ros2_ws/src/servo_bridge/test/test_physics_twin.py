"""
The mock bridge's MuJoCo backend (servo_bridge.physics_twin) without ROS.

References: gait_mechanics.physics.run_physics (the same model driven by the gait itself, not
by a command stream through a joint map), the poses' own finite differences (for the body
velocity), an uninterrupted run (for the revision of motion made without commands).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gait_mechanics.gaits import get_gait
from servo_bridge.physics_twin import PhysicsJointTwin  # imports mujoco only when built
from servo_bridge.twin import JointMap, TwinError

pytest.importorskip('mujoco')

#: A joint map that is not the identity: joint = 0.3 - 2 base.
OFFSET, GAIN = 0.3, -2.0


def _joints(m: int) -> JointMap:
    return JointMap(tuple(f'j{i}' for i in range(m)), (GAIN,) * m, (OFFSET,) * m,
                    (-20.0,) * m, (20.0,) * m, (100.0,) * m)


def _stream(gait, period: float, start: float, rate: float = 50.0):
    """Yield (stamp, joint positions, joint velocities) of one cycle at about ``rate`` Hz."""
    for t in np.linspace(0.0, period, round(period * rate) + 1):
        yield (start + float(t), OFFSET + GAIN * np.asarray(gait.r(float(t))),
               GAIN * np.asarray(gait.r_dot(float(t))))


def test_commands_through_a_joint_map_move_the_body_as_run_physics():
    from gait_mechanics.physics import run_physics

    gait = get_gait('vi_snakeboard', 'KD_phi1')
    period = float(gait.period)
    direct = run_physics('vi_snakeboard', gait, 1)
    twin = PhysicsJointTwin('vi_snakeboard', _joints(2),
                            initial_joints=OFFSET + GAIN * np.asarray(gait.r(0.0)))
    start = 1000.0  # ROS time of the first command: the twin's time base is the stamps
    states = [twin.command(*c) for c in _stream(gait, period, start)]
    assert states[0].time == start
    end = states[-1]
    # x moves -0.41 m; the start at rest (direct: moving) and 50 Hz commands cost 1e-3 m
    np.testing.assert_allclose(end.pose, direct.net, atol=1e-3)
    assert abs(end.pose[0]) > 0.4
    # the joints are reported in joint units: joint = offset + gain * r
    np.testing.assert_allclose(states[-1].joint_positions,
                               OFFSET + GAIN * np.asarray(gait.r(states[-1].time - start)),
                               atol=2e-3)
    # body velocity (g^-1 g_dot) against central differences of the reported poses
    worst, largest = 0.0, 0.0
    for a, s, b in zip(states[9::10], states[10::10], states[11::10], strict=False):
        d = (b.pose - a.pose) / (b.time - a.time)
        c, n = math.cos(s.pose[2]), math.sin(s.pose[2])
        fd = np.array([c * d[0] + n * d[1], -n * d[0] + c * d[1], d[2]])
        worst = max(worst, float(np.max(np.abs(fd - s.body_velocity))))
        largest = max(largest, float(np.max(np.abs(s.body_velocity))))
    assert largest > 0.3
    assert worst < 0.01 * largest


def test_a_late_command_revises_motion_made_without_commands():
    gait = get_gait('trikke', 'phi1')
    period = 2.0
    commands = list(_stream(gait, period, 50.0))

    def run(stall: bool):
        twin = PhysicsJointTwin('trikke', _joints(1),
                                initial_joints=OFFSET + GAIN * np.asarray(gait.r(0.0)))
        for i, c in enumerate(commands):
            if stall and i == 40:
                # the process stalled: the bridge advanced on its own (holding) for 0.3 s
                twin.advance(c[0] + 0.3)
            twin.command(*c)
        return twin, twin.state()

    plain, a = run(False)
    revised, b = run(True)
    assert (plain.revisions, revised.revisions) == (0, 1)
    np.testing.assert_allclose(b.pose, a.pose, atol=1e-12)
    np.testing.assert_allclose(b.joint_positions, a.joint_positions, atol=1e-12)
    assert abs(a.pose[0]) > 0.05
    # a command stamped before the last one is dropped and counted
    before = revised.state()
    revised.command(commands[5][0], *commands[5][1:])
    assert revised.stale_commands == 1
    np.testing.assert_array_equal(revised.state().pose, before.pose)


def test_bad_settings_are_twin_errors():
    with pytest.raises(TwinError, match='friction must be a positive finite number'):
        PhysicsJointTwin('trikke', _joints(1), friction=-1.0)
    with pytest.raises(TwinError, match=r'timestep must be at most 0\.01'):
        PhysicsJointTwin('trikke', _joints(1), timestep=0.5)
    with pytest.raises(TwinError, match='the twin has 2 joints but the model has 1'):
        PhysicsJointTwin('trikke', _joints(2))
    twin = PhysicsJointTwin('trikke', _joints(1))
    with pytest.raises(TwinError, match='finite'):
        twin.command(0.0, [math.nan], [0.0])


def test_a_description_mujoco_cannot_build_is_a_twin_error(monkeypatch):
    import gait_mechanics.physics as physics
    from gait_mechanics.description import Body, Parameter, SystemDescription, symbol
    import sympy as sp

    a = symbol('alpha1')
    geared = SystemDescription(  # body b turns by 2 alpha1: a gearing MuJoCo has no hinge for
        id='trikke', title='geared', section='-', group='SE(2)', base=(a,),
        parameters=(Parameter('m', 1.0),),
        bodies=(Body('a', symbol('m'), 1, (0, 0), 0),
                Body('b', symbol('m'), 1, (sp.cos(2 * a), sp.sin(2 * a)), 2 * a)))
    build = physics.build_physics_model
    monkeypatch.setattr(physics, 'build_physics_model',
                        lambda system, *args, **kw: build(geared, *args, **kw))
    with pytest.raises(TwinError, match='MuJoCo cannot build it'):
        PhysicsJointTwin('trikke', _joints(1))


def test_jittered_stamps_at_ros_epoch_times_move_the_body_as_regular_ones():
    """
    Move the body as regular stamps do when the stamps are the executor's.

    Stamps as the executor sends them (seconds since 1970, a few ms of jitter) fall off
    MuJoCo's 1 ms step grid: the motion is that of regular stamps from 0, to the
    interpolation's accuracy. (A servo target clamped to the segment start where the step
    grid lagged the stamp jerked the servos at every command: 2.5 % more travel of the
    snakeboard.)
    """
    gait = get_gait('vi_snakeboard', 'KD_phi1').with_(period=4.0)
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 4.0, 401)
    jittered = t + np.concatenate([[0.0], rng.uniform(-0.003, 0.003, t.size - 2), [0.0]])
    poses = []
    for origin, stamps in ((0.0, t), (1.8e9, jittered)):
        twin = PhysicsJointTwin('vi_snakeboard', _joints(2),
                                initial_joints=OFFSET + GAIN * np.asarray(gait.r(0.0)))
        for s in stamps:
            state = twin.command(origin + float(s), OFFSET + GAIN * np.asarray(gait.r(s)),
                                 GAIN * np.asarray(gait.r_dot(s)))
        poses.append(state.pose)
    assert abs(poses[0][0]) > 0.4
    np.testing.assert_allclose(poses[1], poses[0], atol=2e-4)


@pytest.mark.parametrize('system', ['floating_snake', 'pivoting_snake', 'kinematic_snake',
                                    'trikke', 'snakeboard', 'vi_snakeboard',
                                    'four_link_snake'])
def test_every_mujoco_robot_file_builds_and_its_joints_follow_a_ramp(system):
    """The sim_<system>_mujoco files as the bridge builds them: joints from the file's map."""
    from gait_common.robot_config import load_robot

    config = load_robot(f'sim_{system}_mujoco')
    joints = config.joints
    jm = JointMap(tuple(j.name for j in joints), tuple(j.gain for j in joints),
                  tuple(j.offset for j in joints),
                  tuple(j.limits.position_min for j in joints),
                  tuple(j.limits.position_max for j in joints),
                  tuple(j.limits.velocity for j in joints))
    start = [min(max(0.0, j.limits.position_min), j.limits.position_max) for j in joints]
    twin = PhysicsJointTwin(config.system, jm, params=dict(config.parameters) or None,
                            parameter_set=config.parameter_set,
                            friction=config.twin.friction, timestep=config.twin.timestep,
                            initial_joints=start)
    target = np.array(start) + 0.2
    for k in range(101):  # 0.2 rad in 0.5 s, smooth, then 0.3 s held
        s = min(1.0, k / 50)
        twin.command(100.0 + 0.01 * k, np.array(start) + 0.2 * (3 * s ** 2 - 2 * s ** 3),
                     np.full(len(start), 0.2 * 6 * (s - s ** 2) / 0.5) if k < 50 else None)
    state = twin.state()
    np.testing.assert_allclose(state.joint_positions, target, atol=5e-3)
    assert np.all(np.isfinite(state.pose)) and np.all(np.isfinite(state.body_velocity))
    assert len(state.pose) == (1 if system == 'pivoting_snake' else 3)
