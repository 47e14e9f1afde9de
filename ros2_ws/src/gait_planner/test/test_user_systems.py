"""
Users' systems on the planner side (issue 12), no ROS.

Description files and GAIT_SYSTEM_PATH ids in robot files and requests, and the one rule for
files a request names.

The description is a generated five-link wheeled chain (``gait_mechanics.chains``), its gait
file a travelling wave about the bent shape (1, 1, -1, -1) (the straight chain is singular:
its three wheel axles are parallel).
"""

import builtins
import io
import os
from pathlib import Path

from gait_common.robot_config import load_robot, RobotConfigError
from gait_mechanics import registry
from gait_mechanics.chains import chain_text
from gait_mechanics.description_file import load_description_file
from gait_planner import planning as P  # noqa: N812
import pytest

PLANNER = P.Planner()
GAITS = """\
system: wheeled_chain5
gaits:
  - name: wave
    expressions: ['1 + 0.3*sin(t)', '1 + 0.3*sin(t - pi/3)', '-1 + 0.3*sin(t - 2*pi/3)',
                  '-1 + 0.3*sin(t - pi)']
"""
LIMITS = '{position: [-3, 3], velocity: 10, acceleration: 100}'
ROBOT = 'robot: snake5_robot\nsystem: SYSTEM\njoints:\n' + ''.join(
    f'  - {{name: j{i}, base_variable: alpha{i}, offset: {off}, limits: {LIMITS}}}\n'
    for i, off in ((1, -1), (2, -1), (3, 1), (4, 1))) + 'hardware: {protocol: mock}\n'


def _plan(overrides=None, **kw):
    kw.setdefault('cycles', 1)
    return PLANNER.with_overrides(overrides or P.PlannerOverrides()).plan(P.PlanRequest(**kw))


def _error(call, *args, **kw):
    with pytest.raises(P.PlanError) as info:
        call(*args, **kw)
    return str(info.value)


def _write_system(directory: Path) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / 'snake5.yaml'
    path.write_text(chain_text(5, 'wheeled'))
    (directory / 'snake5.gaits.yaml').write_text(GAITS)
    return path


@pytest.fixture
def dirs(tmp_path):
    """Return (allowed dir with the system, outside dir with the same system)."""
    allowed, outside = tmp_path / 'allowed', tmp_path / 'outside'
    _write_system(allowed)
    _write_system(outside)
    (allowed / 'link.yaml').symlink_to(outside / 'snake5.yaml')
    return allowed, outside


def test_a_description_file_outside_the_allowed_dirs_is_refused_without_being_read(
        dirs, monkeypatch):
    allowed, outside = dirs
    secret = os.path.realpath(outside / 'snake5.yaml')
    opened = []
    real_open = builtins.open

    def spy(file, *args, **kwargs):
        if isinstance(file, (str, bytes, os.PathLike)):
            opened.append(os.path.realpath(os.fsdecode(file)))
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(builtins, 'open', spy)
    monkeypatch.setattr(io, 'open', spy)
    with_dirs = P.PlannerOverrides(allowed_robot_dirs=(str(allowed),))
    for system in (str(outside / 'snake5.yaml'), str(allowed / 'link.yaml'),
                   str(allowed / '..' / 'outside' / 'snake5.yaml'), 'snake5.yaml',
                   'allowed/snake5.yaml', '/etc/passwd'):
        for overrides in (P.PlannerOverrides(), with_dirs):
            for message in (_error(_plan, overrides, system=system, gait='wave'),
                            _error(PLANNER.with_overrides(overrides).list_gaits, '', system)):
                assert 'is not a system id' in message and 'allowed_robot_dirs' in message, \
                    message
                assert 'wheeled_chain5' not in message and 'root:' not in message, message
    assert secret not in opened
    # The spy sees the files the planner does read: one inside an allowed directory.
    assert _plan(with_dirs, system=str(allowed / 'snake5.yaml'), gait='wave').cycles == 1
    assert os.path.realpath(allowed / 'snake5.yaml') in opened and secret not in opened


def test_a_description_file_in_an_allowed_dir_plans_and_lists_its_gait_file(dirs):
    allowed, _ = dirs
    overrides = P.PlannerOverrides(allowed_robot_dirs=(str(allowed),))
    path = str(allowed / 'snake5.yaml')
    plan = _plan(overrides, system=path, gait='wave')
    assert plan.system == os.path.realpath(path) and plan.gait == 'wave'
    listing = PLANNER.with_overrides(overrides).list_gaits('', path)
    assert [g.name for g in listing.gaits] == ['wave']
    assert listing.gaits[0].source.endswith('snake5.gaits.yaml')
    # An expression gait for the file's system (its four base variables).
    exprs = ('1 + 0.2*sin(t)', '1 + 0.2*cos(t)', '-1', '-1')
    assert _plan(overrides, system=path, expressions=exprs).gait


def test_a_user_system_id_on_the_search_path_plans(tmp_path, monkeypatch):
    on_path = tmp_path / 'systems'
    _write_system(on_path)
    assert 'wheeled_chain5' in _error(_plan, system='wheeled_chain5', gait='wave')
    monkeypatch.setenv(registry.ENV_VAR, str(on_path))
    assert 'wheeled_chain5' in P.known_systems()
    plan = _plan(system='wheeled_chain5', gait='wave')  # no allowed dirs needed: the path's
    assert plan.system == str(on_path / 'snake5.yaml')
    message = _error(_plan, system='wheeled_chain6', gait='wave')
    assert "unknown system 'wheeled_chain6'" in message and 'wheeled_chain5' in message
    # A second file with the same id on the path: the id is ambiguous and refused.
    (on_path / 'copy.yaml').write_text((on_path / 'snake5.yaml').read_text())
    message = _error(_plan, system='wheeled_chain5', gait='wave')
    assert 'is also defined by' in message and 'copy.yaml' in message, message


def test_a_robot_file_names_its_description_file_relative_to_itself(dirs, monkeypatch):
    allowed, _ = dirs
    robot = allowed / 'snake5_robot.yaml'
    robot.write_text(ROBOT.replace("SYSTEM", 'snake5.yaml'))
    monkeypatch.chdir('/')  # relative to the robot file, not to the working directory
    config = load_robot(str(robot))
    assert config.system == str(allowed / 'snake5.yaml')
    assert config.system_id == 'wheeled_chain5'
    assert config.base_variables == ('alpha1', 'alpha2', 'alpha3', 'alpha4')
    own = P.PlannerOverrides(robot=str(robot))
    plan = _plan(own, gait='wave')
    assert plan.robot == 'snake5_robot' and plan.joint_names == ('j1', 'j2', 'j3', 'j4')
    # A bare system plan of the running robot's system, by its id or its reference.
    for system in ('wheeled_chain5', config.system):
        plan = _plan(own, system=system, gait='wave')
        assert plan.robot == '' and plan.system == config.system
        # An ExecuteGait goal naming it runs on the robot.
        goal = PLANNER.with_overrides(own).for_running_robot(P.PlanRequest(system=system))
        assert goal.robot == str(robot) and goal.system == ''
    message = _error(PLANNER.with_overrides(own).for_running_robot,
                     P.PlanRequest(system='wheeled_chain6'))
    assert "is a 'wheeled_chain5', not 'wheeled_chain6'" in message
    assert [g.name for g in PLANNER.with_overrides(own).list_gaits('', 'wheeled_chain5')
            .gaits] == ['wave']
    assert 'is a ' in _error(_plan, own, robot=str(robot), system='trikke', gait='wave')
    # An id on GAIT_SYSTEM_PATH in a robot file resolves to the file too.
    robot.write_text(ROBOT.replace("SYSTEM", 'wheeled_chain5'))
    with pytest.raises(RobotConfigError, match=r'system: unknown system .wheeled_chain5'):
        load_robot(str(robot))
    on_path = _write_system(allowed.parent / 'systems')
    monkeypatch.setenv(registry.ENV_VAR, str(on_path.parent))
    assert load_robot(str(robot)).system == str(on_path)
    # A missing description file: one line naming the key.
    robot.write_text(ROBOT.replace("SYSTEM", 'nowhere/snake5.yaml'))
    with pytest.raises(RobotConfigError, match=r'snake5_robot.yaml: system: .*no such '
                       r'description file'):
        load_robot(str(robot))


def test_the_light_facts_of_a_description_file_equal_the_full_readers(tmp_path):
    """registry.system_facts reads plain entries without sympy; the full reader agrees."""
    path = _write_system(tmp_path)
    light = registry._plain_facts(__import__('yaml').safe_load(path.read_text()))
    assert light is not None
    desc = load_description_file(path)
    assert light.id == desc.id and light.base_names == tuple(desc.base_names)
    assert [(p.name, p.default, p.unit, p.positive) for p in light.parameters] == \
        [(p.name, p.default, p.unit, p.positive) for p in desc.parameters]
    assert registry.system_facts(str(path)) == light
    # A default given as an expression takes the full reader (same answer: 1/2 = 0.5).
    text = path.read_text().replace('{name: l1, default: 1.0', "{name: l1, default: '1/2'")
    assert text != path.read_text()
    path.write_text(text)
    assert registry._plain_facts(__import__('yaml').safe_load(text)) is None
    facts = registry.system_facts(str(path))
    assert facts.parameters[0].name == 'l1' and facts.parameters[0].default == 0.5
