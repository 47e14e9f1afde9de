"""
The mock bridge on MuJoCo, as real processes.

- End to end: ``gaitctl up sim_vi_snakeboard_mujoco --mock``, ``gaitctl execute --record``,
  ``gaitctl analyze``: the bag's analysis compares the planner's reduced prediction with the
  motion MuJoCo made (a model built from the description, nothing of the reduction in it).
  docs/physics.md: the remaining difference is the creep of MuJoCo's soft contacts, first
  order in the physics step and growing with the momentum. The executed trajectory (an
  approach that leaves the board moving, then KD phi1 at this robot's 4 s period; 0.47 m per
  cycle) shows 1.0-1.4 % per cycle at the file's 1 ms step. Replayed in-process, the same
  recorded commands end 1.7 % short of the reduced twin's replay at a 1 ms step, 0.8 % at
  0.5 ms and 0.4 % at 0.25 ms: first order in the step, as the docs' table. The test asserts
  3 % per cycle, twice what the 1 ms step costs here.
- Bad configuration: a friction of -1 in the robot file, a description MuJoCo cannot build,
  an unknown ``twin`` parameter: the bridge exits at start with one line, no traceback.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
import shutil
import subprocess
import sys
import time

import pytest
import yaml

pytest.importorskip('mujoco')

SRC = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src'
CONFIG_DIR = SRC / 'gait_bringup' / 'config' / 'robots'
#: Largest relative difference per cycle, prediction vs MuJoCo (see the module docstring).
TOLERANCE = 0.03


def _gaitctl() -> str:
    exe = shutil.which('gaitctl')
    assert exe, 'gaitctl is not on PATH (run the tests with scripts/env)'
    return exe


def _relative(pred: list[float], meas: list[float]) -> float:
    scale = math.sqrt(sum(p * p for p in pred))
    return math.sqrt(sum((p - m) ** 2 for p, m in zip(pred, meas, strict=True))) / scale


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.xdist_group('realtime')
def test_vi_snakeboard_in_mujoco_moves_as_predicted(tmp_path, ros_domain_id, spawn):
    gaitctl = _gaitctl()
    robot = 'sim_vi_snakeboard_mujoco'
    up = spawn([gaitctl, 'up', robot, '--mock'])
    deadline = time.monotonic() + 60.0
    while 'twin mujoco' not in up.output():
        assert up.alive(), up.output()
        assert time.monotonic() < deadline, 'the suite did not come up: ' + up.output()
        time.sleep(0.2)
    bag = tmp_path / 'bag'
    run = subprocess.run([gaitctl, 'execute', robot, 'KD_phi1', '--cycles', '2', '--record',
                          str(bag), '--json'], capture_output=True, text=True, timeout=120,
                         check=False)
    assert run.returncode == 0, run.stdout + run.stderr
    assert json.loads(run.stdout)['success'] is True
    up.stop()
    analysis = subprocess.run([gaitctl, 'analyze', str(bag), '--out', str(tmp_path / 'an'),
                               '--json'], capture_output=True, text=True, timeout=120,
                              check=False)
    assert analysis.returncode == 0, analysis.stderr
    summary = json.loads(analysis.stdout)
    assert summary['cycle_source'] == 'prediction'
    assert len(summary['cycles']) == 2
    for cycle in summary['cycles']:
        pred, meas = cycle['predicted'], cycle['measured']
        assert abs(pred[0]) > 0.4  # the board rolls backwards 0.47 m per cycle
        err = _relative(pred, meas)
        print(f'cycle {cycle["index"]}: predicted {pred} MuJoCo {meas}: {100 * err:.3f} %')
        assert err < TOLERANCE


def _bridge(*args: str, prelude: str = '') -> subprocess.CompletedProcess[str]:
    """Run the mock bridge's main() in a fresh interpreter (after ``prelude``) until it exits."""
    code = (f'{prelude}\nfrom servo_bridge.mock_bridge_node import main\n'
            f'main({["--ros-args", *args]!r})\n')
    return subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120, check=False)


def _one_line_error(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode != 0
    assert 'Traceback' not in result.stderr, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    return lines[0]


@pytest.mark.ros
def test_a_friction_of_minus_one_stops_the_bridge_with_one_line(tmp_path, ros_domain_id):
    data = yaml.safe_load((CONFIG_DIR / 'sim_trikke_mujoco.yaml').read_text())
    data['robot'] = 'slippery'
    data['twin']['friction'] = -1
    path = tmp_path / 'slippery.yaml'
    path.write_text(yaml.safe_dump(data))
    line = _one_line_error(_bridge('-p', f'robot:={path}'))
    assert line.startswith('mock_bridge: ') and 'slippery.yaml' in line
    assert line.endswith('twin.friction: must be > 0, got -1.'), line


@pytest.mark.ros
def test_an_unknown_twin_parameter_stops_the_bridge_with_one_line(ros_domain_id):
    line = _one_line_error(_bridge('-p', 'robot:=sim_trikke', '-p', 'twin:=bullet'))
    assert line == ("mock_bridge: parameter twin: unknown twin 'bullet'; expected one of "
                    'reduced, mujoco.')


@pytest.mark.ros
def test_a_description_mujoco_cannot_build_stops_the_bridge_with_one_line(ros_domain_id):
    # The trikke's second body turned by 2 alpha1 (a gearing MuJoCo has no hinge for), given
    # to the real model generator in place of the catalog's trikke.
    prelude = '\n'.join([
        'import sympy as sp',
        'import gait_mechanics.physics as physics',
        'from gait_mechanics.description import Body, Parameter, SystemDescription, symbol',
        "a = symbol('alpha1')",
        "geared = SystemDescription(id='trikke', title='geared', section='-', group='SE(2)',",
        "    base=(a,), parameters=(Parameter('m', 1.0),),",
        "    bodies=(Body('a', symbol('m'), 1, (0, 0), 0),",
        "            Body('b', symbol('m'), 1, (sp.cos(2 * a), sp.sin(2 * a)), 2 * a)))",
        'build = physics.build_physics_model',
        'physics.build_physics_model = lambda s, *x, **k: build(geared, *x, **k)',
    ])
    line = _one_line_error(_bridge('-p', 'robot:=sim_trikke_mujoco', prelude=prelude))
    assert line.startswith('mock_bridge: ') and 'sim_trikke_mujoco' in line
    assert 'twin mujoco: system trikke: MuJoCo cannot build it' in line, line


@pytest.mark.ros
def test_the_twin_parameter_runs_mujoco_for_a_reduced_robot_file(ros_process, rclpy_context,
                                                                  wait_until):
    """sim_trikke (reduced by its file) with twin:=mujoco: MuJoCo's joints follow a command."""
    import rclpy
    from sensor_msgs.msg import JointState

    node = rclpy.create_node('mujoco_probe', context=rclpy_context)
    states: list[JointState] = []
    node.create_subscription(JointState, '/joint_states', states.append, 50)
    pub = node.create_publisher(JointState, '/joint_commands', 10)
    executor = rclpy.executors.SingleThreadedExecutor(context=rclpy_context)
    executor.add_node(node)
    bridge = ros_process('servo_bridge', 'mock_bridge_node', '--ros-args', '-p',
                         'robot:=sim_trikke', '-p', 'twin:=mujoco')

    def spin_until(predicate, timeout, what):
        def check():
            executor.spin_once(timeout_sec=0.02)
            return predicate()
        wait_until(check, timeout, what=what)

    try:
        spin_until(lambda: states, 60, '/joint_states from the MuJoCo bridge')
        wait_until(lambda: 'twin mujoco (friction 10, step 0.001 s)' in bridge.output(), 10,
                   what="the bridge's start line")
        start = node.get_clock().now().nanoseconds * 1e-9
        for k in range(60):  # 0.6 s of a ramp to 0.3 rad at 0.5 rad/s, then held
            msg = JointState()
            t = start + 0.01 * k
            msg.header.stamp = rclpy.time.Time(seconds=t).to_msg()
            msg.name = ['joint1']
            msg.position = [min(0.3, 0.5 * 0.01 * k)]
            msg.velocity = [0.5 if 0.5 * 0.01 * k < 0.3 else 0.0]
            pub.publish(msg)
            executor.spin_once(timeout_sec=0.01)
        spin_until(lambda: states and abs(states[-1].position[0] - 0.3) < 1e-2, 20,
                   'the MuJoCo joint at the commanded 0.3 rad')
    finally:
        executor.shutdown()
        node.destroy_node()
