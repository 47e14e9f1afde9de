"""Repository-wide lint (ruff) and the suite's generated interfaces."""

from __future__ import annotations

from pathlib import Path
import shutil
import subprocess

ROOT = Path(__file__).resolve().parents[2]


def test_ruff_check_is_clean() -> None:
    ruff = shutil.which('ruff')
    assert ruff is not None, 'ruff is not installed in the suite environment'
    result = subprocess.run([ruff, 'check', '--no-cache', str(ROOT)], capture_output=True,
                            text=True, cwd=ROOT, check=False, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr


def test_plan_gait_has_the_documented_fields() -> None:
    from gait_interfaces.msg import GaitPrediction, GaitRequest
    from gait_interfaces.srv import PlanGait
    from nav_msgs.msg import Path as PathMsg
    from trajectory_msgs.msg import JointTrajectory

    request = PlanGait.Request(request=GaitRequest(
        robot='sim_floating_snake', gait='phi1', period=4.0, cycles=2, amplitude_scale=1.0,
        direction_goal='+theta', expressions=['sin(t)', 'cos(t)']))
    assert request.request.cycles == 2
    assert request.request.expressions == ['sin(t)', 'cos(t)']
    response = PlanGait.Response()
    assert isinstance(response.trajectory, JointTrajectory)
    assert isinstance(response.predicted_path, PathMsg)
    assert isinstance(response.prediction, GaitPrediction)
    for field in ('fiber_coordinates', 'net_displacement_per_cycle', 'i_geo', 'i_dyn',
                  'gait_type'):
        assert hasattr(response.prediction, field)
    assert {'success', 'message'} <= set(response.get_fields_and_field_types())


def test_plan_gait_and_execute_gait_share_one_gait_request() -> None:
    from gait_interfaces.action import ExecuteGait
    from gait_interfaces.srv import PlanGait

    # One message, not two copies kept equal: each carries a GaitRequest and nothing else.
    for what in (PlanGait.Request, ExecuteGait.Goal):
        assert what.get_fields_and_field_types() == {'request': 'gait_interfaces/GaitRequest'}
    feedback = set(ExecuteGait.Feedback.get_fields_and_field_types())
    assert {'cycle', 'progress', 'predicted_pose', 'measured_pose'} <= feedback
    result = set(ExecuteGait.Result.get_fields_and_field_types())
    assert {'success', 'message', 'predicted_net_displacement',
            'measured_net_displacement'} <= result


def test_the_planner_reads_every_field_of_a_gait_request() -> None:
    """A GaitRequest field the planner does not carry into its PlanRequest fails here."""
    from dataclasses import fields

    from gait_interfaces.msg import GaitRequest
    from gait_planner.planner_node_msgs import request_from_msg
    from gait_planner.planning import PlanRequest

    assert set(GaitRequest.get_fields_and_field_types()) == {f.name for f in fields(PlanRequest)}
    msg = GaitRequest(robot=' sim_trikke ', system='trikke', gait=' phi1', expressions=['t', '0'],
                      period=2.5, cycles=7, amplitude_scale=0.5, direction_goal='+x ')
    assert request_from_msg(msg) == PlanRequest(
        robot='sim_trikke', system='trikke', gait='phi1', expressions=('t', '0'), period=2.5,
        cycles=7, amplitude_scale=0.5, direction_goal='+x')


def _documented_calls() -> list[tuple[str, str, str, str]]:
    """Return (file, kind, interface type, YAML) of every ros2 service/action call in the docs."""
    import re

    call = re.compile(r'ros2 (service call|action send_goal) \S+ (gait_interfaces/\S+) "([^"]*)"')
    found = []
    for path in [ROOT / 'README.md', *sorted((ROOT / 'docs').glob('*.md'))]:
        for match in call.finditer(path.read_text(encoding='utf-8')):
            found.append((path.name, *match.groups()))
    return found


def _fill(message: object, data: dict) -> None:
    """Set a message's fields from a YAML mapping as ``ros2 service call`` does (nested)."""
    fields = message.get_fields_and_field_types()
    for key, value in data.items():
        if key not in fields:
            raise AttributeError(f'{type(message).__name__} has no field {key!r} '
                                 f'(its fields: {", ".join(fields)})')
        if isinstance(value, dict):
            _fill(getattr(message, key), value)
        else:
            setattr(message, key, value)  # the message's setter checks the type


def test_documented_ros2_calls_fill_their_interfaces() -> None:
    """Each YAML of a documented ``ros2 service call`` / ``action send_goal`` fills its type."""
    import importlib

    import yaml

    calls = _documented_calls()
    kinds = {(kind, kind_type) for _, kind, kind_type, _ in calls}
    assert ('service call', 'gait_interfaces/srv/PlanGait') in kinds
    assert ('action send_goal', 'gait_interfaces/action/ExecuteGait') in kinds
    for name, kind, type_name, text in calls:
        package, sub, cls = type_name.split('/')
        interface = getattr(importlib.import_module(f'{package}.{sub}'), cls)
        message = interface.Request() if kind == 'service call' else interface.Goal()
        try:  # a flat {robot: ..., gait: ...} for PlanGait or ExecuteGait fails here
            _fill(message, yaml.safe_load(text))
        except (AttributeError, TypeError, ValueError, AssertionError) as exc:
            raise AssertionError(f'{name}: {kind} {type_name} "{text}": {exc}') from exc


def test_executor_state_carries_timing_statistics() -> None:
    from gait_interfaces.msg import ExecutorState

    fields = ExecutorState.get_fields_and_field_types()
    for name in ('mode', 'trajectory_id', 'progress', 'ticks', 'misses', 'lateness_p50',
                 'lateness_p99', 'lateness_max'):
        assert name in fields
    assert ExecutorState.MODE_HOLDING != ExecutorState.MODE_RUNNING
