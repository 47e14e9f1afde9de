"""
Robot files checked against their system and read safely (gait_common.robot_config).

The base variables, parameters and parameter set must be the system's, the numbers finite and
in range; hostile files (billion laughs, binary, deep nesting, oversized) are refused in one
short line that names the file.
"""

import contextlib
import copy
import math
import os
from pathlib import Path
import re
import subprocess
import sys

from gait_common.robot_config import load_robot, parse_robot, RobotConfigError
from gait_common.robot_file import MAX_FILE_BYTES, MAX_NODES, read_yaml
from gait_common.text import brief
from hypothesis import given, HealthCheck, settings, strategies as st
import pytest
import yaml

CONFIG_DIR = Path(__file__).resolve().parents[1] / 'config' / 'robots'


def _raw(robot: str) -> dict:
    return yaml.safe_load((CONFIG_DIR / f'{robot}.yaml').read_text())


def _write(tmp_path: Path, data: dict, name: str = 'mine') -> Path:
    data = dict(data, robot=name)
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def _error(path: Path) -> str:
    with pytest.raises(RobotConfigError) as info:
        load_robot(str(path))
    message = str(info.value)
    assert '\n' not in message and len(message) < 400, message
    assert message.startswith(f'{path}: '), message
    return message


# --- the file against its system (item 9) -------------------------------------------------


def test_swapped_base_variables_are_honoured():
    data = _raw('sim_snakeboard')
    data['joints'][0]['base_variable'], data['joints'][1]['base_variable'] = 'alpha2', 'alpha1'
    data['joints'][1]['scale'] = 2.0  # joint2 = 2 alpha1
    config = parse_robot(data)
    assert config.base_variables == ('alpha1', 'alpha2')
    assert config.joint_names == ('joint2', 'joint1')
    assert config.to_joints([0.25, 1.0]) == pytest.approx([0.5, 1.0])
    assert config.to_base([0.5, 1.0]) == pytest.approx([0.25, 1.0])


@pytest.mark.parametrize('edit, message', [
    (lambda d: d['joints'][1].update(base_variable='beta'),
     r"^joints\[1\]\.base_variable: 'beta' is not a base variable of snakeboard; its base "
     r'variables: alpha1, alpha2\.$'),
    (lambda d: d['joints'].pop(),
     r'^joints: snakeboard has 2 base variable\(s\) \(alpha1, alpha2\), one joint each; no '
     r'joint drives alpha2\.$'),
    (lambda d: d['joints'][1].update(base_variable='alpha1'),
     r"^joints\[1\]\.base_variable: duplicate 'alpha1'"),
    (lambda d: d.update(parameters={'Q': 1.0}),
     r'^parameters\.Q: not a parameter of snakeboard; its parameters: M, L, J, J_r, J_w\.$'),
    (lambda d: d.update(parameter_set='ch8_robot'),
     r"^parameter_set: unknown parameter set 'ch8_robot' of snakeboard; known: default\.$"),
    (lambda d: d.update(parameters={'L': 1.0e+200}),
     r'^parameters\.L: must be at most 1e\+06 in magnitude, got 1e\+200\.$'),
    (lambda d: d.update(parameters={'L': 5000.0}),
     r'^parameters\.L: must be in \[0\.001, 1000\] m, got 5000\.$'),
    (lambda d: d.update(parameters={'M': 0.0}), r'^parameters\.M: must be in \[0\.001, 1000\] kg'),
    (lambda d: d.update(parameters={'J_r': -1.0}), r'^parameters\.J_r: must be in \[0\.001'),
    (lambda d: d.update(parameters={'L': 10 ** 400}),
     r'^parameters\.L: must be at most 1e\+06 in magnitude, got an integer of about 400 '
     r'digits\.$'),
    (lambda d: d['joints'][0].update(offset=1.0e200), r'^joints\[0\]\.offset: must be at most'),
    (lambda d: d['joints'][0].update(scale=1e-9), r'^joints\[0\]\.scale: must be at least 1e-06'),
    (lambda d: d['joints'][0]['limits'].update(velocity=float('inf')),
     r'^joints\[0\]\.limits\.velocity: must be finite'),
    (lambda d: d['planner'].update(default_period=1e6),
     r'^planner\.default_period: must be in \[0\.01, 600\] seconds, got 1e\+06\.$'),
    (lambda d: d['planner'].update(knot_spacing=5.0),
     r'^planner\.knot_spacing: must be at most 1 s'),
    (lambda d: d['planner'].update(max_cycles=10 ** 9),
     r'^planner\.max_cycles: must be an integer >= 1 and <= 100000'),
])
def test_what_the_nodes_use_is_checked_against_the_system(edit, message):
    data = copy.deepcopy(_raw('sim_snakeboard'))
    edit(data)
    with pytest.raises(RobotConfigError, match=message):
        parse_robot(data)


def test_point_masses_may_be_zero_but_not_negative():
    data = _raw('sim_vi_snakeboard')
    data['parameters'] = {'m_c': 0.0, 'j_c': 0.0}
    assert parse_robot(data).parameters == {'m_c': 0.0, 'j_c': 0.0}
    data['parameters'] = {'m_c': -0.5}
    with pytest.raises(RobotConfigError, match=r'^parameters\.m_c: must be in \[0, 1000\] kg'):
        parse_robot(data)


def test_the_system_parameter_set_and_overrides_are_kept():
    data = _raw('vi_snakeboard')
    data['parameters'] = {'L': 0.25}
    config = parse_robot(data)
    assert config.parameter_set == 'ch8_robot' and config.parameters == {'L': 0.25}


def test_load_errors_name_the_file(tmp_path):
    data = _raw('sim_snakeboard')
    data['parameters'] = {'L': 1.0e+200}
    message = _error(_write(tmp_path, data))
    assert message.endswith('parameters.L: must be at most 1e+06 in magnitude, got 1e+200.')


# --- hostile files (item 10) ----------------------------------------------------------------


def _laughs(levels: int) -> str:
    text = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for prev, name in zip('abcdefghi'[:levels - 1], 'bcdefghij'[:levels - 1], strict=True):
        text += f'{name}: &{name} [' + ', '.join([f'*{prev}'] * 9) + ']\n'
    return text


HOSTILE = {
    'small_laughs': (_laughs(4), r': line 1: not valid YAML: anchors \(&name\) are not allowed'),
    'alias_only': ('robot: *x\n', r': line 1: not valid YAML: aliases \(\*name\) are not '),
    'binary': (bytes(range(256)) * 8, r': not UTF-8 text \(byte 128\); is it a binary file\?$'),
    'nul': (b'robot: x\n\x00\n', r': line 2: NUL byte; is it a binary file\?$'),
    'control_char': ('robot: x\x07\n', r': line 1: not valid YAML: unacceptable character '
                                       r'#x0007\.$'),
    'deep': ('[' * 100_000 + ']' * 100_000, r': line 1: not valid YAML: nested deeper than 16'),
    'oversized': ('#' * (MAX_FILE_BYTES + 1), rf': larger than {MAX_FILE_BYTES} bytes'),
    'many_values': ('[' + '1, ' * (MAX_NODES + 1) + ']',
                    r': not valid YAML: more than 10000 values\.$'),
    'duplicate_key': ('robot: mine\nsystem: trikke\nrobot: other\n',
                      r": line 3: not valid YAML: duplicate key 'robot'\.$"),
    'huge_integer': ('robot: ' + '9' * 5000 + '\n',
                     r': not valid YAML: a value cannot be read: Exceeds the limit'),
    'python_tag': ('robot: !!python/object/apply:os.system ["true"]\n',
                   r': line 1: not valid YAML: could not determine a constructor for the tag'),
    'long_value': ('robot: mine\njoints: []\nhardware: {}\nsystem: "' + 'x' * 100_000 +
                   '"\n', r": system: unknown system 'x+\.\.\.x+'; known systems: floating_snake"),
    'many_keys': (''.join(f'k{i}: 1\n' for i in range(500)),
                  r'robot configuration: unknown key\(s\) k0, k1, k10 and 497 more; allowed:'),
}


@pytest.mark.parametrize('name', sorted(HOSTILE))
def test_hostile_files_are_refused_in_one_short_line(tmp_path, name):
    content, message = HOSTILE[name]
    path = tmp_path / 'mine.yaml'
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    assert re.search(message, _error(path)), _error(path)


def test_billion_laughs_is_refused_at_once_in_bounded_memory(tmp_path):
    # The 9-level file (about 400 bytes, 3.3 GB expanded), loaded in a child limited
    # to 1 GiB of address space so that a regression cannot take the machine down.
    path = tmp_path / 'mine.yaml'
    path.write_text(_laughs(9))
    assert len(path.read_bytes()) < 500
    code = ('import resource, sys\n'
            'resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))\n'
            'from gait_common.robot_config import load_robot, RobotConfigError\n'
            'try:\n    load_robot(sys.argv[1])\n'
            'except RobotConfigError as exc:\n    print(exc)\n')
    result = subprocess.run([sys.executable, '-c', code, str(path)], capture_output=True,
                            text=True, timeout=120, env=dict(os.environ))
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout == f'{path}: line 1: not valid YAML: anchors (&name) are not allowed ' \
                            'in a robot file.\n'


def test_read_yaml_reads_a_shipped_file_like_safe_load():
    path = CONFIG_DIR / 'lego_pivoting_snake.yaml'
    assert read_yaml(path) == yaml.safe_load(path.read_text())


def test_brief_elides_and_stays_on_one_line():
    assert brief('a\nb') == "'a\\nb'"
    assert len(brief('x' * 10_000)) <= 60
    assert brief(10 ** 5000) == 'an integer of about 5000 digits'
    assert len(brief([list(range(1000))] * 1000)) <= 60
    assert math.isfinite(float(brief(1.5)))


_KEYS = st.sampled_from(['robot', 'system', 'parameter_set', 'parameters', 'joints', 'planner',
                         'hardware', 'description', 'name', 'base_variable', 'scale', 'offset',
                         'direction', 'limits', 'position', 'velocity', 'acceleration', 'L',
                         'alpha1', 'x' * 300])
_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=300),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_KEYS, inner, max_size=4),
    max_leaves=12)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.integers(0, 40), _VALUES), min_size=1, max_size=3))
def test_fuzzed_robot_mappings_give_a_config_or_one_short_error(edits):
    data = _raw('lego_pivoting_snake')
    paths = _paths(data)
    for index, value in edits:
        node, key = paths[index % len(paths)]
        # (an earlier edit may have replaced the container)
        with contextlib.suppress(KeyError, IndexError, TypeError):
            _at(data, node)[key] = value
    try:
        parse_robot(data)
    except RobotConfigError as exc:
        assert '\n' not in str(exc) and len(str(exc)) < 400, str(exc)


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=400) | st.text(max_size=400)
       | st.builds(lambda a, b: a + b, st.sampled_from(['robot: ', '[', '{a: ', '&a ', '!!',
                                                        '- ', '? ', '%YAML 1.1\n', '---\n']),
                   st.text(max_size=200)))
def test_fuzzed_files_give_a_config_or_one_short_error(tmp_path, content):
    path = tmp_path / 'mine.yaml'
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding='utf-8', errors='surrogatepass')
    try:
        load_robot(str(path))
    except RobotConfigError as exc:
        assert '\n' not in str(exc) and len(str(exc)) < 400 + len(str(path)), str(exc)


def _paths(data, prefix=()):
    out = []
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        out.append((prefix, key))
        if isinstance(value, dict | list):
            out += _paths(value, (*prefix, key))
    return out


def _at(data, keys):
    for key in keys:
        data = data[key]
    return data
