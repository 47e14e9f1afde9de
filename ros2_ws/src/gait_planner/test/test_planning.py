"""
Tests of gait_planner.planning (no ROS): plans, their knots and every validation error.

Independent references: the robot files' limits, finite differences of the knots, the
core's own simulation of the chosen gait (direction goals), and hand-made bad requests.
"""

import math

from gait_common.robot_config import list_robots, load_robot
from gait_planner import planning as P  # noqa: N812
from gait_planner import planning_trajectory
from gait_mechanics.gaits import get_gait, library_gaits
from gait_mechanics.model import load_model
from gait_mechanics.simulate import simulate
from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

ROBOTS = list_robots()

#: One planner for the module's tests: its caches serve them all, as a node's do.
PLANNER = P.Planner()


def _zeros(robot):
    if robot not in ROBOTS:
        return None
    return dict.fromkeys(load_robot(robot).joint_names, 0.0)


def _plan(**kw):
    robot = kw.get('robot', '')
    joints = kw.pop('joints', _zeros(robot) if robot else None)
    return PLANNER.plan(P.PlanRequest(**kw), current_joints=joints)


@pytest.mark.parametrize('robot', ROBOTS)
def test_every_library_gait_of_every_robot_plans_within_the_limits(robot):
    config = load_robot(robot)
    for spec in library_gaits(config.system):
        plan = _plan(robot=robot, gait=spec.name, cycles=1)
        assert plan.joint_names == config.joint_names
        q, v, a = plan.positions, plan.velocities, plan.accelerations
        for j, joint in enumerate(config.joints):
            lim = joint.limits
            assert np.all(q[:, j] >= lim.position_min - 1e-9), (spec.name, joint.name)
            assert np.all(q[:, j] <= lim.position_max + 1e-9), (spec.name, joint.name)
            assert np.max(np.abs(v[:, j])) <= lim.velocity * (1 + 1e-6)
            assert np.max(np.abs(a[:, j])) <= lim.acceleration * (1 + 1e-6)
        assert np.all(np.diff(plan.times) > 0) and plan.times[0] > 0.0
        assert plan.duration == pytest.approx(plan.approach_duration + plan.period
                                              + plan.departure_duration)
        # The trajectory ends at rest: the executor's hold is then continuous.
        assert plan.velocities[-1] == pytest.approx(np.zeros(len(config.joints)), abs=1e-9)
        assert plan.accelerations[-1] == pytest.approx(np.zeros(len(config.joints)),
                                                       abs=1e-9)


def test_knots_are_consistent_and_the_approach_joins_the_gait_smoothly():
    plan = _plan(robot='sim_vi_snakeboard', gait='KD_phi1', cycles=2, period=3.0,
                 joints={'joint1': 0.4, 'joint2': -0.3})
    t, q, v = plan.times, plan.positions, plan.velocities
    # Central differences of the positions reproduce the velocities (second method).
    fd = (q[2:] - q[:-2]) / (t[2:] - t[:-2])[:, None]
    assert np.max(np.abs(fd - v[1:-1])) < 1e-2 * max(1.0, np.max(np.abs(v)))
    # The approach starts at the current joints at rest (extrapolate the first knots to 0).
    dt = t[0]
    assert q[0] == pytest.approx([0.4, -0.3], abs=10 * dt ** 2 * 200)
    assert np.max(np.abs(v[0])) < 0.05
    # At the junction the gait's own start (library gait at t = 0) is reached.
    ja = int(np.argmin(np.abs(t - plan.approach_duration)))
    gait = get_gait('vi_snakeboard', 'KD_phi1')
    assert q[ja] == pytest.approx(gait.r(np.array([0.0]))[:, 0], abs=1e-9)
    assert plan.duration == pytest.approx(plan.approach_duration + 6.0
                                          + plan.departure_duration)
    # A closed gait ends its cycles in its start state (position and velocity): the
    # departure to rest starts from there, without a jump (finite differences above).
    jd = int(np.argmin(np.abs(t - plan.approach_duration - 6.0)))
    assert q[jd] == pytest.approx(q[ja], abs=1e-9)
    assert v[jd] == pytest.approx(v[ja], abs=1e-9)
    assert np.max(np.abs(v[jd])) > 0.1  # the gait ends moving; the departure stops it
    # The prediction covers the whole trajectory, approach included, from the identity.
    assert plan.path_times[0] == 0.0 and plan.path_times[-1] == pytest.approx(plan.duration)
    assert plan.path_poses[0] == pytest.approx([0.0, 0.0, 0.0])
    assert plan.net_displacement == pytest.approx(plan.path_poses[-1])


def test_prediction_per_cycle_matches_the_core_simulation():
    plan = _plan(robot='sim_floating_snake', gait='phi1', cycles=3)
    result = simulate(load_model('floating_snake'), get_gait('floating_snake', 'phi1'), 1)
    assert plan.net_displacement_per_cycle == pytest.approx(result.net, abs=1e-9)
    # Purely mechanical and starting at the gait start: each cycle adds the same rotation.
    theta = plan.cycle_poses[:, 2]
    steps = np.diff(np.concatenate([[theta[0] - result.net[2]], theta]))
    assert steps == pytest.approx([result.net[2]] * 3, abs=2e-4)


@pytest.mark.parametrize('request_kw, pattern', [
    ({'robot': 'no_such_robot', 'gait': 'phi1'}, r"unknown robot 'no_such_robot'.*sim_trikke"),
    ({'system': 'unicycle', 'gait': 'phi1'}, r"unknown system 'unicycle'; known systems: "),
    ({'robot': 'sim_trikke', 'gait': 'phi9'},
     r"unknown gait 'phi9' for trikke; known gaits: phi1, phi2"),
    ({'robot': 'sim_trikke', 'expressions': ('sin(t',)}, r'expressions: .*position'),
    ({'robot': 'sim_trikke', 'expressions': ('foo(t)',)}, r'expressions: .*foo'),
    ({'robot': 'sim_trikke', 'expressions': ('sin(t)', 'cos(t)')}, r'1 base variable'),
    ({'robot': 'sim_trikke', 'expressions': ('t',)}, r'does not close'),
    ({'robot': 'sim_trikke', 'gait': 'phi1', 'direction_goal': '+x'}, r'exactly one of'),
    ({'robot': 'sim_trikke'}, r'exactly one of'),
    ({'robot': 'sim_trikke', 'gait': 'phi1', 'cycles': 0}, r'cycles: must be between 1 and 50'),
    ({'robot': 'sim_trikke', 'gait': 'phi1', 'cycles': 51}, r'cycles: must be between 1 and'),
    ({'robot': 'sim_trikke', 'gait': 'phi1', 'period': -1.0}, r'period: must be in \[0.01, 600\]'),
    # A system without a robot file has no velocity limit: the period's own bound holds.
    ({'system': 'trikke', 'gait': 'phi1', 'period': 7.3e-276}, r'period: must be in \[0.01,'),
    ({'robot': 'sim_trikke', 'gait': 'phi1', 'period': math.nan}, r'period: must be finite'),
    ({'robot': 'sim_trikke', 'gait': 'phi1', 'amplitude_scale': -2.0}, r'amplitude_scale'),
    ({'robot': 'sim_trikke', 'direction_goal': '+z'}, r"'\+z' is not a direction.*\+theta"),
    ({'robot': 'sim_trikke', 'system': 'snakeboard', 'gait': 'phi1'}, r'is a .trikke., not'),
    ({}, r'give a robot or a system'),
])
def test_validation_errors_name_the_problem(request_kw, pattern):
    request_kw.setdefault('cycles', 1)
    with pytest.raises(P.PlanError, match=pattern):
        _plan(**request_kw)


def test_singular_crossing_reports_time_and_shape():
    # alpha1 + alpha2 = 0.5 + 2 sin t vanishes twice a cycle: the kinematic snake's singular
    # line (errata 9, standard convention).
    with pytest.raises(P.PlanError, match=r'singular set of kinematic_snake at t = [0-9.]+ s, '
                                          r'r = \[') as info:
        _plan(system='kinematic_snake', expressions=('sin(t)', '0.5 + sin(t)'), cycles=1)
    t = float(str(info.value).split('t = ')[1].split(' s')[0])
    period = 4.0  # the bare-system default
    s = 2 * math.pi * t / period
    assert 0.5 + 2 * math.sin(s) == pytest.approx(0.0, abs=1e-3)


def test_joint_position_limits():
    with pytest.raises(P.PlanError, match=r"position limits of joint 'joint[12]'.*1\.65"):
        _plan(robot='lego_pivoting_snake', gait='phi1', amplitude_scale=1.3, cycles=1)


def test_period_too_short_gives_the_shortest_feasible_period():
    with pytest.raises(P.PlanError, match=r'shortest feasible period is ([0-9.]+) s') as info:
        _plan(robot='lego_kinematic_snake', gait='phi1', period=0.3, cycles=1)
    shortest = float(str(info.value).split('period is ')[1].split(' s')[0])
    plan = _plan(robot='lego_kinematic_snake', gait='phi1', period=shortest, cycles=1)
    limits = load_robot('lego_kinematic_snake').joints[0].limits
    # At the shortest period one rate limit is (nearly) reached on the gait's knots.
    n_a = int(np.sum(plan.times <= plan.approach_duration + 1e-9))
    v = np.max(np.abs(plan.velocities[n_a:])) / limits.velocity
    a = np.max(np.abs(plan.accelerations[n_a:])) / limits.acceleration
    assert max(v, a) == pytest.approx(1.0, abs=0.01)
    with pytest.raises(P.PlanError, match='too short'):
        _plan(robot='lego_kinematic_snake', gait='phi1', period=shortest * 0.97, cycles=1)


def test_default_period_is_stretched_when_infeasible():
    plan = _plan(robot='lego_kinematic_snake', gait='phi1', cycles=1)
    assert plan.period >= 4.0
    tight = _plan(robot='lego_kinematic_snake', gait='phi1', cycles=1, period=plan.period)
    assert tight.period == plan.period


@pytest.mark.parametrize('robot, goal', [
    ('sim_snakeboard', '+x'), ('sim_snakeboard', '-x'), ('sim_snakeboard', '+y'),
    ('sim_snakeboard', '-theta'), ('sim_kinematic_snake', '+x'),
    ('sim_kinematic_snake', '-y'), ('sim_floating_snake', '+theta'),
    ('sim_pivoting_snake', '-theta'), ('sim_vi_snakeboard', '+y'),
])
def test_direction_goal_chooses_a_gait_that_moves_that_way(robot, goal):
    plan = _plan(robot=robot, direction_goal=goal, cycles=1)
    assert plan.message.startswith(f'direction goal {goal}: chose ')
    chosen = plan.message.split('chose ')[1].split("'")[1]
    reverse = 'reversed' in plan.message.split('(net per cycle')[0]
    system = load_robot(robot).system
    model = load_model(system)
    gait = get_gait(system, chosen)
    result = simulate(model, gait.reversed() if reverse else gait, 1)
    axis = list(model.fiber_coordinates).index(goal[1:])
    sign = 1 if goal[0] == '+' else -1
    assert sign * result.net[axis] > 0.0
    assert sign * result.net[axis] >= 0.5 * np.max(np.abs(result.net))


def test_reversed_library_gait_by_name_undoes_a_kinematic_gait():
    forward = _plan(system='floating_snake', gait='phi1', cycles=1)
    backward = _plan(system='floating_snake', gait='phi1_reversed', cycles=1)
    assert backward.net_displacement_per_cycle[2] == pytest.approx(
        -forward.net_displacement_per_cycle[2], rel=1e-6)


def test_list_gaits_for_robot_and_system():
    listing = PLANNER.list_gaits('sim_trikke', '')
    assert [g.name for g in listing.gaits] == [s.name for s in library_gaits('trikke')]
    assert all(g.system == 'trikke' for g in listing.gaits)
    assert PLANNER.list_gaits('', '').gaits == ()
    with pytest.raises(P.PlanError, match='unknown system'):
        PLANNER.list_gaits('', 'unicycle')


_NAMES = st.sampled_from(['', 'sim_trikke', 'lego_pivoting_snake', 'sim_vi_snakeboard',
                          'nope', 'trikke', '../etc/passwd', 'sim_kinematic_snake'])
_SYSTEMS = st.sampled_from(['', 'trikke', 'vi_snakeboard', 'kinematic_snake', 'x'])
_GAITS = st.sampled_from(['', 'phi1', 'KD_phi1', 'phi2_reversed', 'PD_phi1', '??'])
_TOKENS = st.sampled_from(['t', 'sin(t)', 'cos(2*t)', 'pi', '+', '-', '*', '/', '(', ')',
                           '1e308', '0', 'sqrt(-1)', 'log(0)', 'L', '^', '__import__'])
_EXPR = st.lists(_TOKENS, max_size=6).map(' '.join)
# Amplitudes from a fixed set (a new amplitude makes a direction goal simulate every library
# gait again, which only costs time); periods fully random.
_AMPLITUDES = st.sampled_from([0.0, 0.5, 1.0, 1.7, -1.0, math.nan, math.inf, 1e308, 11.0])
_FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0.0, 0.5, 2.0, 4.0]))


@settings(max_examples=1000, deadline=None, suppress_health_check=list(HealthCheck))
@given(robot=_NAMES, system=_SYSTEMS, gait=_GAITS, expressions=st.lists(_EXPR, max_size=3),
       period=_FLOATS, cycles=st.integers(0, 60), amplitude=_AMPLITUDES,
       goal=st.sampled_from(['', '+x', '-theta', 'up', '+alpha']))
def test_random_requests_are_answered_without_crashing(
        robot, system, gait, expressions, period, cycles, amplitude, goal):
    request = P.PlanRequest(robot=robot, system=system, gait=gait,
                            expressions=tuple(expressions), period=period, cycles=cycles,
                            amplitude_scale=amplitude, direction_goal=goal)
    try:
        plan = PLANNER.plan(request, current_joints={'joint1': 0.0, 'joint2': 0.0})
    except P.PlanError as exc:
        assert str(exc)
    else:
        assert np.all(np.isfinite(plan.positions)) and plan.message


def test_cached_check_grid_is_the_gait_on_its_grid_and_read_only():
    planner = P.Planner()
    target = planner.target('lego_pivoting_snake')
    model = planner.model(target)
    request = P.PlanRequest(robot='lego_pivoting_snake', gait='phi1', cycles=1)
    choice = planner.choose(request, target, model, 1.0)
    assert choice.key == ('phi1', False, 1.0) and choice.cycle is None
    grid = planner.unit_grid(model, choice)
    assert planner.unit_grid(model, choice) is grid  # cached
    np.testing.assert_array_equal(grid.r, choice.gait.r(grid.s))
    np.testing.assert_array_equal(grid.r_ddot, choice.gait.r_ddot(grid.s))
    with pytest.raises(ValueError):
        grid.r[0, 0] = 1.0
    # A plan after plans of the same gait at other scales and periods is unchanged.
    first = planner.plan(request)
    planner.plan(P.PlanRequest(robot='lego_pivoting_snake', gait='phi1', cycles=2,
                               amplitude_scale=0.5, period=9.0))
    again = planner.plan(request)
    np.testing.assert_array_equal(first.positions, again.positions)
    np.testing.assert_array_equal(first.path_poses, again.path_poses)


def test_a_direction_goal_carries_the_simulated_cycle_it_was_chosen_by():
    planner = P.Planner()
    target = planner.target('sim_vi_snakeboard')
    model = planner.model(target)
    choice = planner.choose(P.PlanRequest(direction_goal='+x'), target, model, 1.0)
    assert choice.cycle is not None and choice.label.startswith('direction goal +x: chose ')
    # The cycle is the core's own simulation of the chosen gait (a second, uncached run).
    np.testing.assert_allclose(choice.cycle.net, simulate(model, choice.gait, 1).net,
                               rtol=1e-9, atol=1e-12)
    assert planner.cycle(model, choice) is choice.cycle


def test_the_planner_caches_are_bounded_and_forget_the_least_recently_used():
    cache = P.BoundedCache(2)
    calls = []

    def value(key):
        def compute():
            calls.append(key)
            return key * 10
        return compute

    assert cache.get(1, value(1)) == 10 and cache.get(2, value(2)) == 20
    assert cache.get(1, value(1)) == 10  # a hit: 1 is now the most recently used
    assert cache.get(3, value(3)) == 30  # full: 2, the least recently used, goes
    assert len(cache) == 2 and 2 not in cache and 1 in cache and 3 in cache
    assert calls == [1, 2, 3]
    with pytest.raises(ZeroDivisionError):  # a failure is not cached
        cache.get(4, lambda: 1 // 0)
    assert 4 not in cache
    planner = P.Planner()
    for store in vars(planner.caches).values():
        assert isinstance(store, P.BoundedCache) and 0 < store.size <= 1024
    # Planners with other settings share the caches (a node's parameters may change).
    other = planner.with_overrides(P.PlannerOverrides(max_cycles=3))
    assert other.caches is planner.caches and other.overrides.max_cycles == 3
    assert planner.with_overrides(P.PlannerOverrides()) is planner


def test_expression_gaits_with_parameters_are_not_shared_between_parameter_sets():
    # sim_vi_snakeboard (default parameters) and vi_snakeboard (Ch. 8 set, R = 2L): an
    # expression in L is a different gait for each, even through the planner's caches.
    exprs = ('0.3*sin(t) + 0.3', 'L*cos(t) - 0.5')
    request = P.PlanRequest(robot='vi_snakeboard', expressions=exprs, cycles=1,
                            amplitude_scale=0.5)
    reference = P.Planner().plan(request)  # cold caches
    planner = P.Planner()
    planner.plan(P.PlanRequest(robot='sim_vi_snakeboard', expressions=request.expressions,
                               cycles=1, amplitude_scale=0.5))
    warm = planner.plan(request)  # after the other parameter set filled the caches
    np.testing.assert_array_equal(warm.positions, reference.positions)
    np.testing.assert_array_equal(warm.path_poses, reference.path_poses)


def test_expression_gait_with_a_pole_is_refused_with_its_time():
    """0.001*tan(t) is finite at every check sample: its poles used to stretch the period."""
    with pytest.raises(P.PlanError, match=r'unbounded near t = ([0-9.]+) \(a pole\)') as info:
        _plan(robot='sim_snakeboard', expressions=('0.001*tan(t)', '0.5*sin(t)'), cycles=1)
    t = float(str(info.value).split('near t = ')[1].split(' ')[0])
    assert t == pytest.approx(math.pi / 2, abs=1e-4)  # within the cycle t in [0, 2 pi]


def test_a_gait_needing_a_period_beyond_the_longest_is_refused(monkeypatch):
    """The default period is never stretched past MAX_PERIOD (nor checked at such times)."""
    monkeypatch.setattr(planning_trajectory, 'shortest_period',
                        lambda *_: (1234.5, 'joint1 velocity limit 20 rad/s'))
    for period in (0.0, 5.0):
        with pytest.raises(P.PlanError, match=r'needs a period of at least 1234 s for the '
                                              r'joint1 velocity limit 20 rad/s, more than the '
                                              r'longest allowed \(600 s\)'):
            _plan(robot='sim_snakeboard', gait='KD_phi1', cycles=1, period=period)
