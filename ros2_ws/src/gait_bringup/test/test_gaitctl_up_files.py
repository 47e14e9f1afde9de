"""gaitctl up with a robot file path: the nodes get that file; everything is validated first."""

from pathlib import Path

from gait_bringup.gaitctl._ros import GaitctlError
from gait_bringup.gaitctl.up import _parameter_text, suite_commands
from hypothesis import given, settings, strategies as st
import pytest
import yaml

CONFIG_DIR = Path(__file__).resolve().parents[1] / 'config' / 'robots'


def _copy(directory: Path, robot: str, name: str, edit=None) -> Path:
    data = yaml.safe_load((CONFIG_DIR / f'{robot}.yaml').read_text())
    data['robot'] = name
    if edit is not None:
        edit(data)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f'{name}.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_file_path_reaches_every_node_as_its_absolute_path(tmp_path, monkeypatch):
    path = _copy(tmp_path, 'sim_trikke', 'copy')
    monkeypatch.chdir(tmp_path)
    for given_as in (str(path), 'copy.yaml', './copy.yaml'):
        commands = suite_commands(given_as, mock=True, record=str(tmp_path / 'bag'))
        names = [name for name, _ in commands]
        assert names == ['planner', 'executor', 'mock_bridge', 'recorder']
        for _, argv in commands[:3]:
            assert f'robot:={path}' in argv, argv


def test_a_path_with_spaces_is_quoted_for_the_parameter_parser(tmp_path):
    path = _copy(tmp_path / "my robots: 'lab'", 'sim_trikke', 'copy')
    argv = suite_commands(str(path), mock=True)[0][1]
    value = argv[argv.index('-p') + 1].split(':=', 1)[1]
    assert yaml.safe_load(value) == str(path)


def test_a_robot_id_is_passed_as_the_id():
    for _, argv in suite_commands('sim_trikke', mock=True):
        assert 'robot:=sim_trikke' in argv


def test_the_hardware_section_is_validated_before_starting(tmp_path):
    # One schema: a file the serial bridge would refuse is refused with --mock too.
    path = _copy(tmp_path, 'lego_pivoting_snake', 'bad_channel',
                 lambda d: d['hardware']['channels'][1].update(channel=40))
    for mock in (False, True):
        with pytest.raises(GaitctlError, match=r'bad_channel\.yaml: hardware\.channels\[1\]\.'
                                               r'channel: must be in 0\.\.23'):
            suite_commands(str(path), mock=mock)


def test_an_invalid_file_is_refused_naming_the_file_and_key(tmp_path):
    path = _copy(tmp_path, 'sim_snakeboard', 'huge',
                 lambda d: d.update(parameters={'L': 1.0e+200}))
    with pytest.raises(GaitctlError, match=r'huge\.yaml: parameters\.L: must be at most'):
        suite_commands(str(path), mock=True)


@settings(max_examples=200, deadline=None)
@given(st.text(st.characters(blacklist_categories=('Cs',)), min_size=1, max_size=60))
def test_parameter_text_parses_back_to_the_same_string(text):
    assert yaml.safe_load(_parameter_text(text)) == text
