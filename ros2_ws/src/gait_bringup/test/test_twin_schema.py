"""
The robot file's ``twin`` section (gait_common.twin_schema) and the sim_<system>_mujoco files.

Defaults keep today's twin (reduced); the MuJoCo files are their sim_<system> twins with only
the robot id, description and twin changed; bad values are one line naming file and key.
"""

from pathlib import Path
import re

from gait_common.robot_config import load_robot, RobotConfigError
from gait_common.twin_schema import TwinSettings
import pytest
import yaml

CONFIG_DIR = Path(__file__).resolve().parents[1] / 'config' / 'robots'
#: The planar thesis systems MuJoCo represents (docs/physics.md); rr_pivot is spatial.
MUJOCO_SYSTEMS = ('floating_snake', 'pivoting_snake', 'kinematic_snake', 'trikke', 'snakeboard',
                  'vi_snakeboard', 'four_link_snake')


def _write(tmp_path: Path, twin: object) -> Path:
    data = yaml.safe_load((CONFIG_DIR / 'sim_trikke.yaml').read_text())
    data['robot'] = 'bad_twin'
    data['twin'] = twin
    path = tmp_path / 'bad_twin.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_file_without_a_twin_section_keeps_the_reduced_twin():
    config = load_robot('sim_trikke')
    assert config.twin == TwinSettings()
    assert (config.twin.model, config.twin.friction, config.twin.timestep) == \
        ('reduced', 10.0, 0.001)
    assert config.twin.servo_bandwidth is None


@pytest.mark.parametrize('system', MUJOCO_SYSTEMS)
def test_mujoco_files_are_their_sim_files_with_the_mujoco_twin(system):
    mujoco = yaml.safe_load((CONFIG_DIR / f'sim_{system}_mujoco.yaml').read_text())
    plain = yaml.safe_load((CONFIG_DIR / f'sim_{system}.yaml').read_text())
    assert mujoco.pop('twin')['model'] == 'mujoco'
    assert mujoco.pop('robot') == f'sim_{system}_mujoco'
    assert mujoco.pop('description') == plain.pop('description') + ' in MuJoCo'
    plain.pop('robot')
    assert mujoco == plain  # same system, parameters, joints, planner and hardware
    config = load_robot(f'sim_{system}_mujoco')
    assert (config.system, config.twin.model, config.is_mock) == (system, 'mujoco', True)


def test_short_form_and_full_section(tmp_path):
    assert load_robot(str(_write(tmp_path, 'mujoco'))).twin == TwinSettings(model='mujoco')
    full = {'model': 'mujoco', 'friction': 2.5, 'timestep': 0.0005, 'servo_bandwidth': 300}
    assert load_robot(str(_write(tmp_path, full))).twin == \
        TwinSettings('mujoco', 2.5, 0.0005, 300.0)


@pytest.mark.parametrize(('twin', 'message'), [
    ({'model': 'mujoco', 'friction': -1}, r'twin\.friction: must be > 0, got -1\.$'),
    ({'friction': 0}, r'twin\.friction: must be > 0, got 0\.$'),
    ({'friction': '.nan'}, r'twin\.friction: must be a number'),
    ({'friction': 1e4}, r'twin\.friction: must be at most 1000, got 10000\.$'),
    ({'timestep': 0.5}, r'twin\.timestep: must be at most 0\.01 s, got 0\.5\.$'),
    ({'timestep': -0.001}, r'twin\.timestep: must be > 0'),
    ({'servo_bandwidth': -3}, r'twin\.servo_bandwidth: must be > 0'),
    ({'model': 'bullet'}, r"twin\.model: unknown twin 'bullet'; expected one of reduced, "
                          r'mujoco\.$'),
    ('full', r"twin: unknown twin 'full'; expected one of reduced, mujoco\.$"),
    ({'mu': 1}, r'twin: unknown key\(s\) mu; allowed: friction, model, servo_bandwidth, '
                r'timestep\.$'),
    ([1, 2], r'twin: must be a mapping'),
])
def test_bad_twin_values_are_one_line_naming_file_and_key(tmp_path, twin, message):
    path = _write(tmp_path, twin)
    with pytest.raises(RobotConfigError) as info:
        load_robot(str(path))
    text = str(info.value)
    assert '\n' not in text
    assert text.startswith(str(path)) or 'bad_twin.yaml' in text.split(':')[0]
    assert re.search(message, text), text


def test_suite_nodes_pass_the_twin_override_to_the_mock_bridge_only():
    from gait_bringup.suite import suite_nodes

    def bridge(**kw):
        return next(n for n in suite_nodes('sim_trikke', **kw) if n.role == 'mock_bridge')

    assert 'twin' not in bridge().parameters  # the robot file decides
    assert bridge(twin='mujoco').parameters['twin'] == 'mujoco'
    with pytest.raises(RobotConfigError, match=r"^twin: unknown twin 'bullet'"):
        suite_nodes('sim_trikke', twin='bullet')
    real = suite_nodes('lego_kinematic_snake', twin='mujoco')  # the serial bridge: no twin
    assert all('twin' not in n.parameters for n in real)
