"""Conversions between the planner's pure records and ROS messages (used by the planner node)."""

from __future__ import annotations

from typing import Any

from builtin_interfaces.msg import Duration, Time
from gait_interfaces.msg import GaitInfo, GaitPrediction, GaitRequest
from gait_mechanics.poses import pose_fields_array, to_pose_fields
from gait_planner import planning
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
import numpy as np
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

__all__ = ['duration_msg', 'gait_info_msg', 'path_msg', 'pose_to_xy_yaw', 'prediction_msg',
           'request_from_msg', 'trajectory_msg', 'twist_values']


def duration_msg(seconds: float) -> Duration:
    """Return a builtin_interfaces/Duration of ``seconds`` (>= 0)."""
    ns = round(seconds * 1e9)
    return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def request_from_msg(msg: GaitRequest) -> planning.PlanRequest:
    """Return the PlanRequest of a GaitRequest (of a PlanGait request or an ExecuteGait goal)."""
    return planning.PlanRequest(
        robot=str(msg.robot).strip(), system=str(msg.system).strip(),
        gait=str(msg.gait).strip(), expressions=tuple(str(e) for e in msg.expressions),
        period=float(msg.period), cycles=int(msg.cycles),
        amplitude_scale=float(msg.amplitude_scale),
        direction_goal=str(msg.direction_goal).strip())


def twist_values(msg: Any) -> tuple[float, ...]:
    """Return (vx, vy, vz, wx, wy, wz) of a nav_msgs/Odometry twist (in its child frame)."""
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return (float(lin.x), float(lin.y), float(lin.z), float(ang.x), float(ang.y),
            float(ang.z))


def gait_info_msg(gait: planning.GaitSummary) -> GaitInfo:
    """Return the GaitInfo message of a library gait."""
    return GaitInfo(name=gait.name, system=gait.system, description=gait.description,
                    source=gait.source, claim=gait.claim, gait_type=gait.gait_type,
                    reconstruction=gait.reconstruction, expressions=list(gait.expressions))


def trajectory_msg(plan: planning.Plan) -> JointTrajectory:
    """
    Return the plan as a JointTrajectory with stamp 0 (= start when received).

    Every point has positions, velocities and accelerations (quintic interpolation in the
    executor).
    """
    msg = JointTrajectory()
    msg.header.frame_id = ''
    msg.header.stamp = Time(sec=0, nanosec=0)
    msg.joint_names = list(plan.joint_names)
    # Whole arrays to Python floats at once (the per-element float() loop was most of it).
    ns = np.round(np.asarray(plan.times, float) * 1e9).astype(np.int64)
    sec, nanosec = np.divmod(ns, 1_000_000_000)
    msg.points = [
        JointTrajectoryPoint(positions=p, velocities=v, accelerations=a,
                             time_from_start=Duration(sec=s, nanosec=n))
        for p, v, a, s, n in zip(np.asarray(plan.positions, float).tolist(),
                                 np.asarray(plan.velocities, float).tolist(),
                                 np.asarray(plan.accelerations, float).tolist(),
                                 sec.tolist(), nanosec.tolist(), strict=True)]
    return msg


def pose_to_xy_yaw(group: str, pose: Any) -> tuple[float, float, float, tuple[float, ...]]:
    """
    Return (x, y, yaw, quaternion xyzw) of a fiber pose for a planar picture of the motion.

    SE(2): (x, y, theta); SO(2): (0, 0, theta); SO(3) with L_g = Rz(gamma) Ry(beta) Rx(alpha):
    the quaternion of that rotation and yaw = gamma (:func:`gait_mechanics.poses.to_pose_fields`;
    the yaw is the pose's last coordinate, unwrapped as it is).
    """
    x, y, quat = to_pose_fields(group, pose)
    return x, y, float(np.asarray(pose, dtype=float).reshape(-1)[-1]), quat


def path_msg(plan: planning.Plan, stamp: Time, frame_id: str = 'odom') -> Path:
    """Return the predicted body path over the whole trajectory as a nav_msgs/Path."""
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    xs, ys, quats = pose_fields_array(plan.group, plan.path_poses)
    for x, y, quat in zip(xs.tolist(), ys.tolist(), quats.tolist(), strict=True):
        ps = PoseStamped()
        ps.header.frame_id = frame_id
        ps.header.stamp = stamp
        ps.pose.position.x = x
        ps.pose.position.y = y
        (ps.pose.orientation.x, ps.pose.orientation.y, ps.pose.orientation.z,
         ps.pose.orientation.w) = quat
        msg.poses.append(ps)
    return msg


def prediction_msg(plan: planning.Plan) -> GaitPrediction:
    """Return the GaitPrediction of a plan."""
    return GaitPrediction(
        fiber_coordinates=list(plan.fiber_coordinates),
        net_displacement_per_cycle=[float(v) for v in plan.net_displacement_per_cycle],
        net_displacement=[float(v) for v in plan.net_displacement],
        i_geo=[float(v) for v in plan.i_geo], i_dyn=[float(v) for v in plan.i_dyn],
        gait_type=plan.gait_type, min_singular_distance=float(plan.min_singular_distance),
        system=plan.system, gait=plan.gait, cycles=int(plan.cycles), period=float(plan.period),
        approach_duration=float(plan.approach_duration),
        cycle_displacements=[float(v) for v in np.asarray(plan.cycle_displacements).ravel()]
        if plan.cycle_displacements is not None else [])
