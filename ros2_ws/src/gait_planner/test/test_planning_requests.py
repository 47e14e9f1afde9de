"""
What a request may name and what the planner says back (no ROS).

A request names robots by id; a path is refused before anything is read unless it lies in an
allowed directory; an ExecuteGait goal runs on the node's own robot only; messages quote
request text capped, list robots and systems, and say how a user lists them.
"""

from pathlib import Path
import warnings

from gait_planner import planning as P  # noqa: N812
from gait_common.robot_config import load_robot
import pytest

SECRET = 'hunter2-top-secret-line'

#: One planner for the module's tests: its caches serve them all, as a node's do.
PLANNER = P.Planner()


def _plan(overrides=None, **kw):
    kw.setdefault('cycles', 1)
    return PLANNER.with_overrides(overrides or P.PlannerOverrides()).plan(P.PlanRequest(**kw))


def _error(call, *args, **kw):
    with pytest.raises(P.PlanError) as info:
        call(*args, **kw)
    return str(info.value)


@pytest.fixture
def robot_dirs(tmp_path):
    """Return (allowed dir holding a copy of sim_trikke.yaml, outside dir with a secret)."""
    allowed, outside = tmp_path / 'allowed', tmp_path / 'outside'
    allowed.mkdir()
    outside.mkdir()
    (allowed / 'sim_trikke.yaml').write_text(load_robot('sim_trikke').path.read_text())
    (outside / 'secret.yaml').write_text(SECRET + '\n')
    (allowed / 'link.yaml').symlink_to(outside / 'secret.yaml')
    return allowed, outside


@pytest.mark.parametrize('robot', ['/etc/passwd', '../../../../etc/passwd', 'passwd.yaml',
                                   '~/x.yaml', '.hidden', 'a\x00b'])
def test_a_path_in_a_request_is_refused_and_not_read(robot):
    for message in (_error(_plan, robot=robot, gait='phi1'),
                    _error(PLANNER.list_gaits, robot, '')):
        assert 'is not a robot id' in message and 'allowed_robot_dirs' in message, message
        assert 'root:' not in message and 'must be a mapping' not in message
        assert 'known robots: ' in message and 'sim_trikke' in message


def test_a_file_outside_the_allowed_dirs_is_refused_without_its_content(robot_dirs):
    allowed, outside = robot_dirs
    overrides = P.PlannerOverrides(allowed_robot_dirs=(str(allowed),))
    for path in (outside / 'secret.yaml', allowed / 'link.yaml', allowed / '..' / 'outside'
                 / 'secret.yaml', Path('/etc/passwd')):
        for overrides_ in (P.PlannerOverrides(), overrides):
            message = _error(_plan, overrides_, robot=str(path), gait='phi1')
            assert SECRET not in message and 'root:' not in message, message
            assert 'is not a robot id' in message
    # Inside an allowed directory, an absolute path plans (a relative one does not).
    plan = _plan(overrides, robot=str(allowed / 'sim_trikke.yaml'), gait='phi1')
    assert plan.robot == 'sim_trikke' and plan.system == 'trikke'
    assert 'is not a robot id' in _error(
        _plan, overrides, robot='allowed/sim_trikke.yaml', gait='phi1')


def test_the_nodes_own_robot_may_be_a_path(robot_dirs):
    allowed, _ = robot_dirs
    own = str(allowed / 'sim_trikke.yaml')
    overrides = P.PlannerOverrides(robot=own)
    for robot in ('', own, 'sim_trikke'):
        assert _plan(overrides, robot=robot, gait='phi1').robot == 'sim_trikke'
    assert [g.name for g in PLANNER.with_overrides(overrides).list_gaits('', 'trikke').gaits] == \
        ['phi1', 'phi2']


def test_long_request_text_is_elided_in_messages():
    huge = 'g' * 1_000_000
    cases = [
        {'robot': 'sim_trikke', 'gait': huge},
        {'system': huge, 'gait': 'phi1'},
        {'robot': huge, 'gait': 'phi1'},
        {'robot': 'sim_trikke', 'system': huge, 'gait': 'phi1'},
        {'robot': 'sim_trikke', 'direction_goal': huge},
        {'robot': 'sim_trikke', 'direction_goal': '+' + ' ' * 1_000_000 + 'q'},
        {'robot': 'sim_trikke', 'expressions': ('sin(t) +' * 200_000,)},
    ]
    for kw in cases:
        message = _error(_plan, **kw)
        assert len(message) < P.MESSAGE_LIMIT, (sorted(kw), len(message))
    message = _error(_plan, robot='sim_trikke', gait=huge)
    assert '(1000000 characters)' in message and message.startswith("gait: unknown gait 'ggg")


def test_elide_keeps_short_text_and_caps_long_text():
    assert P.elide('phi1') == "'phi1'"
    assert P.elide('phi1', quote=False) == 'phi1'
    long = 'a' * 50 + 'b' * 50
    assert P.elide(long, 30) == f"{'a' * 20!r}...{'b' * 10!r} (100 characters)"
    assert P.elide(long, 30, quote=False) == f"{'a' * 20} ... {'b' * 10} (100 characters)"


def test_a_mistyped_robot_is_told_the_robots_and_the_closest_name():
    # gaitctl sends an unknown name as a system: the answer lists robots too.
    message = _error(_plan, system='sim_vi_snakebord', gait='KD_phi1')
    assert message.startswith("system: unknown system 'sim_vi_snakebord'; known systems: ")
    assert 'known robots: ' in message and 'sim_vi_snakeboard' in message
    assert "did you mean robot 'sim_vi_snakeboard'?" in message
    assert 'gaitctl list' in message and 'ListGaits' in message
    message = _error(_plan, robot='sim_trike', gait='phi1')
    assert "unknown robot 'sim_trike'" in message and "did you mean robot 'sim_trikke'" \
        in message and 'known systems: ' in message


def test_more_than_one_of_gait_expressions_and_direction_is_refused_by_name():
    message = _error(_plan, robot='sim_trikke', gait='phi1', expressions=('sin(t)',))
    assert 'got gait and expressions' in message
    assert 'gaitctl list sim_trikke' in message and 'ListGaits' in message
    assert 'got none' in _error(_plan, robot='sim_trikke')
    message = _error(_plan, robot='sim_trikke', gait='phi9')
    assert 'known gaits: phi1, phi2' in message and 'gaitctl list sim_trikke' in message


def test_a_goal_runs_on_the_running_robot_only():
    own = P.PlannerOverrides(robot='sim_vi_snakeboard')

    def run(request, overrides):
        return PLANNER.with_overrides(overrides).for_running_robot(request)

    for kw in ({}, {'robot': 'sim_vi_snakeboard'}, {'system': 'vi_snakeboard'},
               {'robot': 'sim_vi_snakeboard', 'system': 'vi_snakeboard'}):
        request = run(P.PlanRequest(gait='KD_phi1', **kw), own)
        assert (request.robot, request.system, request.gait) == \
            ('sim_vi_snakeboard', '', 'KD_phi1')
        # Planned with the robot's joints and limits, not the bare system's.
        assert PLANNER.with_overrides(own).plan(request).joint_names == ('joint1', 'joint2')
    message = _error(run, P.PlanRequest(robot='sim_snakeboard', gait='KD_phi1'), own)
    assert "runs robot 'sim_vi_snakeboard', not 'sim_snakeboard'" in message
    assert 'gaitctl up ROBOT' in message and 'gaitctl plan' in message
    message = _error(run, P.PlanRequest(system='pivoting_snake', gait='phi1'), own)
    assert "is a 'vi_snakeboard', not 'pivoting_snake'" in message
    assert 'drives no robot' in _error(run, P.PlanRequest(robot='sim_trikke', gait='phi1'),
                                       P.PlannerOverrides())
    # PlanGait still plans for another robot (offline planning).
    assert _plan(own, robot='sim_snakeboard', gait='KD_phi1').robot == 'sim_snakeboard'


def test_a_goal_may_name_the_id_of_the_nodes_robot_file(robot_dirs):
    allowed, _ = robot_dirs
    own = P.PlannerOverrides(robot=str(allowed / 'sim_trikke.yaml'))
    request = PLANNER.with_overrides(own).for_running_robot(
        P.PlanRequest(robot='sim_trikke', gait='phi1'))
    assert request.robot == own.robot


def test_building_the_vi_snakeboard_kinematic_loops_warns_nothing():
    # PK_phi3 made scipy's fsolve print "The iteration is not making good progress" at every
    # planner start (asked for a step tolerance below the legs' integration accuracy).
    from gait_mechanics.gaits import library_gaits

    with warnings.catch_warnings():
        warnings.simplefilter('error')
        for spec in library_gaits('vi_snakeboard'):
            if spec.name.startswith('PK_'):
                gait = spec.gait.with_(period=spec.gait.period)  # a fresh instance: built anew
                assert gait.r([0.0]).shape == (2, 1)
