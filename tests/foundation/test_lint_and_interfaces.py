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
    from gait_interfaces.msg import GaitPrediction
    from gait_interfaces.srv import PlanGait
    from nav_msgs.msg import Path as PathMsg
    from trajectory_msgs.msg import JointTrajectory

    request = PlanGait.Request(robot='sim_floating_snake', gait='phi1', period=4.0, cycles=2,
                               amplitude_scale=1.0, direction_goal='+theta',
                               expressions=['sin(t)', 'cos(t)'])
    assert request.cycles == 2 and request.expressions == ['sin(t)', 'cos(t)']
    response = PlanGait.Response()
    assert isinstance(response.trajectory, JointTrajectory)
    assert isinstance(response.predicted_path, PathMsg)
    assert isinstance(response.prediction, GaitPrediction)
    for field in ('fiber_coordinates', 'net_displacement_per_cycle', 'i_geo', 'i_dyn',
                  'gait_type'):
        assert hasattr(response.prediction, field)
    assert {'success', 'message'} <= set(response.get_fields_and_field_types())


def test_execute_gait_goal_matches_plan_gait_request() -> None:
    from gait_interfaces.action import ExecuteGait
    from gait_interfaces.srv import PlanGait

    goal = set(ExecuteGait.Goal.get_fields_and_field_types())
    request = set(PlanGait.Request.get_fields_and_field_types())
    assert goal == request
    feedback = set(ExecuteGait.Feedback.get_fields_and_field_types())
    assert {'cycle', 'progress', 'predicted_pose', 'measured_pose'} <= feedback
    result = set(ExecuteGait.Result.get_fields_and_field_types())
    assert {'success', 'message', 'predicted_net_displacement',
            'measured_net_displacement'} <= result


def test_executor_state_carries_timing_statistics() -> None:
    from gait_interfaces.msg import ExecutorState

    fields = ExecutorState.get_fields_and_field_types()
    for name in ('mode', 'trajectory_id', 'progress', 'ticks', 'misses', 'lateness_p50',
                 'lateness_p99', 'lateness_max'):
        assert name in fields
    assert ExecutorState.MODE_HOLDING != ExecutorState.MODE_RUNNING
