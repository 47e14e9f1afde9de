"""Tests of gait_common.robot_config: the shipped files load, the schema names bad keys."""

import copy
import math
from pathlib import Path

from gait_common.robot_config import (
    KNOWN_SYSTEMS, list_robots, load_robot, parse_robot, RobotConfigError)
import pytest
import yaml

CONFIG_DIR = Path(__file__).resolve().parents[1] / 'config' / 'robots'
REAL_ROBOTS = {'lego_pivoting_snake': ('pivoting_snake', 'maestro'),
               'lego_kinematic_snake': ('kinematic_snake', 'ssc32'),
               'vi_snakeboard': ('vi_snakeboard', 'roboclaw')}
BASE_DIM = {'trikke': 1, 'four_link_snake': 3}


def _raw(robot: str) -> dict:
    return yaml.safe_load((CONFIG_DIR / f'{robot}.yaml').read_text())


def test_every_catalog_system_has_a_sim_robot_and_the_real_robots_exist():
    robots = set(list_robots())
    assert {f'sim_{s}' for s in KNOWN_SYSTEMS} <= robots
    assert set(REAL_ROBOTS) <= robots


@pytest.mark.parametrize('robot', sorted(p.stem for p in CONFIG_DIR.glob('*.yaml')))
def test_shipped_file_loads_and_is_consistent(robot):
    config = load_robot(robot)
    assert config.robot == robot
    assert len(config.joints) == BASE_DIM.get(config.system, 2)
    assert config.base_variables == tuple(f'alpha{i + 1}' for i in range(len(config.joints)))
    for joint in config.joints:
        # The map joint = offset + direction * scale * base is inverted exactly.
        for base in (-1.0, 0.3, 2.0):
            assert math.isclose(joint.to_base(joint.to_joint(base)), base, abs_tol=1e-12)
    if robot in REAL_ROBOTS:
        assert (config.system, config.protocol) == REAL_ROBOTS[robot]
        assert config.calibrated is False, 'placeholders must be marked as to be calibrated'
    else:
        assert config.protocol == 'mock'


def test_vi_snakeboard_uses_the_chapter_8_parameter_set():
    assert load_robot('vi_snakeboard').parameter_set == 'ch8_robot'
    assert load_robot('sim_vi_snakeboard').parameter_set is None


def test_load_by_path_and_unknown_robot_lists_known():
    config = load_robot(str(CONFIG_DIR / 'sim_trikke.yaml'))
    assert config.system == 'trikke'
    with pytest.raises(RobotConfigError, match=r'unknown robot .nope.*sim_trikke'):
        load_robot('nope')


def test_pivoting_snake_servo_centre_maps_to_the_u_shape():
    config = load_robot('lego_pivoting_snake')
    assert config.to_base([0.0, 0.0]) == pytest.approx([math.pi / 2, math.pi / 2])
    assert config.to_joints([0.0, math.pi]) == pytest.approx([-math.pi / 2, math.pi / 2])


def _mutate(path: list, value, robot='lego_pivoting_snake'):
    data = copy.deepcopy(_raw(robot))
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@pytest.mark.parametrize('path, value, message', [
    (['joints', 1, 'limits', 'velocity'], -1.0,
     r'^joints\[1\]\.limits\.velocity: must be > 0, got -1\.0\.$'),
    (['joints', 0, 'limits', 'position'], [1.0, -1.0], r'^joints\[0\]\.limits\.position: min'),
    (['joints', 0, 'limits', 'acceleration'], KeyError, r'joints\[0\]\.limits\.acceleration'),
    (['joints', 0, 'direction'], 2, r'^joints\[0\]\.direction: must be 1 or -1'),
    (['joints', 1, 'name'], 'joint1', r"^joints\[1\]\.name: duplicate 'joint1'"),
    (['joints', 0, 'scale'], float('nan'), r'^joints\[0\]\.scale: must be finite'),
    (['joints', 0, 'wheel'], 3, r'^joints\[0\]: unknown key\(s\) wheel'),
    (['system'], 'unicycle', r"^system: unknown system 'unicycle'; known systems: floating"),
    (['hardware', 'protocol'], 'dynamixel', r"^hardware\.protocol: unknown protocol"),
    (['hardware', 'calibrated'], 'yes', r'^hardware\.calibrated: must be true or false'),
    (['planner', 'max_cycles'], 0, r'^planner\.max_cycles: must be an integer >= 1'),
    (['planner', 'knot_spacing'], 0.0, r'^planner\.knot_spacing: must be > 0'),
    (['joints'], [], r'^joints: must be a non-empty list'),
    (['hardware'], KeyError, r'^hardware: missing'),
    (['colour'], 'red', r'^robot configuration: unknown key\(s\) colour'),
])
def test_schema_errors_name_the_key(path, value, message):
    with pytest.raises(RobotConfigError, match=message):
        parse_robot(_mutate(path, value))


def test_robot_must_match_file_stem(tmp_path):
    data = _raw('sim_trikke')
    data['robot'] = 'other'
    path = tmp_path / 'mine.yaml'
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(RobotConfigError,
                       match=r"^/\S+/mine\.yaml: robot: must equal the file stem 'mine'"):
        load_robot(str(path))


def test_bad_yaml_is_reported_with_the_file(tmp_path):
    path = tmp_path / 'broken.yaml'
    path.write_text('robot: [unclosed\n')
    with pytest.raises(RobotConfigError, match='not valid YAML'):
        load_robot(str(path))
