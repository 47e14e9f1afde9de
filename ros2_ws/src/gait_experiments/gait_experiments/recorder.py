"""
Record the suite's topics into a crash-safe rosbag2 bag (ROS side of :mod:`gait_experiments.bag`).

:class:`Recorder` attaches to a node: it discovers the wanted topics on the ROS graph (every
``discovery_period`` seconds, so topics that appear later are recorded too), subscribes to
each with the message type the graph reports and ``raw=True`` (the CDR bytes go to the bag
without deserialising), with a QoS compatible with every publisher (as ``ros2 bag record``
does), and stores the publishers' offered QoS in the bag. The experiment's context (software
versions, robot configuration, gait request, the planner's prediction) goes into the bag's
custom_data.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import contextlib
from dataclasses import dataclass, field
import datetime
import importlib
from importlib import metadata as importlib_metadata
import platform
import sys
import threading
import time
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from rosbags.interfaces import (
    Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime)
import yaml

from .bag.errors import BagError
from .bag.writer import BagWriter

__all__ = [
    'DEFAULT_TOPICS',
    'RecordResult',
    'Recorder',
    'RecorderSettings',
    'default_bag_name',
    'drain',
    'import_message_class',
    'qos_from_rclpy',
    'recorder_argv',
    'run_recorder',
    'software_versions',
    'subscription_qos',
]

#: Topics recorded by default (those that do not exist are waited for, not required).
DEFAULT_TOPICS: tuple[str, ...] = (
    '/joint_commands', '/joint_states', '/odom', '/gait_planner/joint_trajectory',
    '/gait_planner/predicted_path', '/gait_planner/prediction', '/gait_executor/state',
    '/diagnostics')
_CONTEXT_TOPICS = {'/gait_planner/prediction': 'gait_suite/prediction',
                   '/gait_planner/joint_trajectory': 'gait_suite/trajectory'}
_SUITE_PACKAGES = ('gait_mechanics', 'gait_common', 'gait_planner', 'gait_executor',
                   'gait_experiments', 'servo_bridge', 'gait_bringup', 'gait_interfaces',
                   'rosbags', 'numpy')


def default_bag_name() -> str:
    """Return a bag directory name like ``ros2 bag record``'s: ``rosbag2_YYYY_MM_DD-HH_MM_SS``."""
    return datetime.datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S')


def software_versions() -> dict[str, str]:
    """Return the versions of the suite's packages and of Python (for the bag's context)."""
    out = {'python': platform.python_version()}
    for name in _SUITE_PACKAGES:
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            continue
    return out


def import_message_class(msgtype: str) -> type:
    """
    Return the Python class of a ROS message type name such as ``sensor_msgs/msg/JointState``.

    :raises BagError: When the name is malformed or the package is not installed.
    """
    parts = msgtype.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise BagError(f'message type {msgtype!r} is not of the form pkg/msg/Name.')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError) as err:
        raise BagError(f'message type {msgtype!r} is not installed: {err}.') from err


def _qos_time(duration: Any) -> QosTime:
    ns = int(getattr(duration, 'nanoseconds', 0))
    return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)


def qos_from_rclpy(profile: QoSProfile) -> Qos:
    """Return an rclpy QoS profile as a rosbags ``Qos`` (the enums share rmw's numbering)."""
    return Qos(
        QosHistory(int(profile.history)), int(profile.depth),
        QosReliability(int(profile.reliability)), QosDurability(int(profile.durability)),
        _qos_time(profile.deadline), _qos_time(profile.lifespan),
        QosLiveliness(int(profile.liveliness)), _qos_time(profile.liveliness_lease_duration),
        bool(profile.avoid_ros_namespace_conventions))


def subscription_qos(offered: Sequence[QoSProfile], depth: int = 5000) -> QoSProfile:
    """
    Return a subscription QoS that matches every offered publisher QoS.

    Reliable only if every publisher is reliable; transient local only if every publisher is
    transient local (then late-joining the recorder still gets the latched trajectory).
    """
    reliable = bool(offered) and all(
        p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


@dataclass(frozen=True)
class RecorderSettings:
    """What and how to record."""

    output: Path
    topics: tuple[str, ...] = DEFAULT_TOPICS
    #: Record every topic of the graph instead of ``topics``.
    all_topics: bool = False
    max_split_duration: float = 1.0
    discovery_period: float = 0.5
    #: Subscription queue depth (messages kept while the recorder is starved of CPU).
    depth: int = 5000
    #: Extra experiment context (string to string) for the bag's custom_data.
    custom_data: Mapping[str, str] = field(default_factory=dict)
    #: A robot configuration file whose text goes into custom_data.
    robot_config: Path | None = None
    #: The gait request (YAML or JSON text) for custom_data.
    gait_request: str = ''


class Recorder:
    """Subscribe to topics on ``node`` and write them to a bag; :meth:`close` finishes it."""

    def __init__(self, node: Node, settings: RecorderSettings,
                 on_error: Callable[[BagError], None] | None = None) -> None:
        """
        Open the bag and start discovering topics.

        :param node: The node that owns the subscriptions and timers.
        :param settings: What to record and where.
        :param on_error: Called once when the bag fails (disk full, ...); recording stops.
        :raises BagError: When the bag cannot be created.
        """
        self.node = node
        self.settings = settings
        self.on_error = on_error
        context = {'gait_suite/software_version': yaml.safe_dump(software_versions()),
                   'gait_suite/started': datetime.datetime.now(datetime.UTC).isoformat(),
                   'gait_suite/recorder': f'gait_experiments recorder ({sys.platform})'}
        if settings.robot_config is not None:
            try:
                context['gait_suite/robot_config'] = Path(settings.robot_config).read_text(
                    encoding='utf-8')
            except OSError as err:
                raise BagError(f'cannot read robot_config {str(settings.robot_config)!r}: '
                               f'{err}.') from err
            context['gait_suite/robot_config_path'] = str(settings.robot_config)
        if settings.gait_request:
            context['gait_suite/gait_request'] = settings.gait_request
        context.update(settings.custom_data)
        self.writer = BagWriter(settings.output, max_split_duration=settings.max_split_duration,
                                custom_data=context)
        self.writer.open()
        self.error: BagError | None = None
        self.subscriptions: dict[str, Any] = {}
        self._skipped: set[str] = set()
        self._lock = threading.Lock()
        self._closed = False
        self._discover()
        self._discovery_timer = node.create_timer(settings.discovery_period, self._discover)
        self._tick_timer = node.create_timer(0.1, self._tick)

    @property
    def message_count(self) -> int:
        """Return the number of messages written so far."""
        return self.writer.message_count

    def _wanted(self, name: str) -> bool:
        return self.settings.all_topics or name in self.settings.topics

    def _discover(self) -> None:
        if self._closed or self.error is not None:
            return
        for name, types in self.node.get_topic_names_and_types():
            if name in self.subscriptions or name in self._skipped or not self._wanted(name):
                continue
            if self.settings.all_topics and name in ('/rosout', '/parameter_events'):
                continue
            self._subscribe(name, types[0])

    def _subscribe(self, name: str, msgtype: str) -> None:
        try:
            cls = import_message_class(msgtype)
            infos = self.node.get_publishers_info_by_topic(name)
            offered = [i.qos_profile for i in infos]
            with self._lock:
                topic_id = self.writer.add_topic(
                    name, msgtype, offered_qos_profiles=[qos_from_rclpy(p) for p in offered])
        except BagError as err:
            if self.writer.failed is not None:
                self._report(self.writer.failed)
                return
            self.node.get_logger().warning(f'not recording {name}: {err}')
            self._skipped.add(name)
            return
        qos = subscription_qos(offered, self.settings.depth)
        context_key = _CONTEXT_TOPICS.get(name)

        def callback(data: bytes, topic_id: int = topic_id, key: str | None = context_key,
                     msgtype: str = msgtype) -> None:
            self._on_message(topic_id, data, key, msgtype)

        self.subscriptions[name] = self.node.create_subscription(cls, name, callback, qos,
                                                                 raw=True)
        self.node.get_logger().info(f'recording {name} [{msgtype}]')

    def _on_message(self, topic_id: int, data: bytes, context_key: str | None,
                    msgtype: str) -> None:
        if self._closed or self.error is not None:
            return
        try:
            with self._lock:
                self.writer.write(topic_id, time.time_ns(), data)
        except BagError as err:
            self._report(err)
            return
        if context_key is not None:
            self._store_context(context_key, data, msgtype)

    def _store_context(self, key: str, data: bytes, msgtype: str) -> None:
        from .bag.types import suite_typestore
        try:
            msg = suite_typestore().deserialize_cdr(data, msgtype)
        except (KeyError, ValueError, IndexError, TypeError):
            return
        if msgtype == 'trajectory_msgs/msg/JointTrajectory':
            last = msg.points[-1].time_from_start if len(msg.points) else None
            summary: dict[str, Any] = {
                'joint_names': list(msg.joint_names), 'points': len(msg.points),
                'duration': (last.sec + last.nanosec * 1e-9) if last is not None else 0.0}
        else:
            summary = _plain(msg)
        with self._lock:
            self.writer.set_custom_data(key, yaml.safe_dump(summary, sort_keys=False))

    def _report(self, err: BagError) -> None:
        if self.error is None:
            self.error = err
            self.node.get_logger().error(f'recording stopped: {err}')
            if self.on_error is not None:
                self.on_error(err)

    def _tick(self) -> None:
        if self._closed or self.error is not None:
            return
        try:
            with self._lock:
                self.writer.tick()
        except BagError as err:
            self._report(err)

    def close(self) -> Path:
        """Stop recording, finish the bag (last file, metadata) and return its path."""
        if not self._closed:
            self._closed = True
            for timer in (self._discovery_timer, self._tick_timer):
                with contextlib.suppress(Exception):  # the context may be shut down
                    timer.cancel()
            with self._lock:
                if self.writer.failed is None:
                    self.writer.close()
        return self.writer.path


def _plain(msg: Any) -> Any:
    """Return a rosbags message as plain Python data (for YAML)."""
    if hasattr(msg, '__dataclass_fields__'):
        return {k: _plain(getattr(msg, k)) for k in msg.__dataclass_fields__
                if k != '__msgtype__'}
    if hasattr(msg, 'tolist'):
        return msg.tolist()
    if isinstance(msg, list | tuple):
        return [_plain(v) for v in msg]
    return msg


def recorder_argv(output: Path | str, *, topics: Sequence[str] | None = None,
                  all_topics: bool = False, max_split_duration: float = 1.0,
                  robot_config: Path | str | None = None,
                  context_file: Path | str | None = None) -> list[str]:
    """
    Return the ``recorder_node`` arguments (after the executable) for these settings.

    Use it to start the recorder as its own process (``[exe, *recorder_argv(...)]``); stop it
    with SIGINT or SIGTERM to finish the bag.

    :param context_file: A YAML file mapping strings to strings (e.g. ``gait_suite/
        gait_request``) that goes into the bag's custom_data.
    """
    args = ['--ros-args', '-p', f'output:={output}', '-p',
            f'max_split_duration:={float(max_split_duration)}']
    if topics is not None:
        args += ['-p', 'topics:=[' + ','.join(f"'{t}'" for t in topics) + ']']
    if all_topics:
        args += ['-p', 'all_topics:=true']
    if robot_config is not None:
        args += ['-p', f'robot_config:={robot_config}']
    if context_file is not None:
        args += ['-p', f'context_file:={context_file}']
    return args


def drain(executor: Any, recorder: Recorder, *, quiet: float = 0.2,
          limit: float = 3.0) -> None:
    """
    Keep spinning until no message arrived for ``quiet`` s (at most ``limit`` s).

    Called on a stop request before :meth:`Recorder.close`, so messages already delivered to
    the subscriptions' queues still reach the bag.
    """
    end = time.monotonic() + limit
    last_count, last_change = recorder.message_count, time.monotonic()
    while time.monotonic() < end and time.monotonic() - last_change < quiet:
        executor.spin_once(timeout_sec=0.02)
        if recorder.message_count != last_count:
            last_count, last_change = recorder.message_count, time.monotonic()


@dataclass(frozen=True)
class RecordResult:
    """What :func:`run_recorder` recorded."""

    path: Path
    message_count: int
    topics: tuple[str, ...]
    error: str = ''


def run_recorder(settings: RecorderSettings, *, duration: float | None = None,
                 stop: threading.Event | None = None,
                 ready: threading.Event | None = None) -> RecordResult:
    """
    Record in this thread, in a fresh rclpy context, until ``duration`` s, ``stop`` or Ctrl-C.

    Use it to record a running experiment into ``settings.output`` from a script (start it
    in a thread and set ``stop`` to finish the bag), or run ``recorder_node`` as a process.

    :param settings: What to record and where.
    :param duration: Stop after this many seconds (None: until stopped).
    :param stop: Set it to stop and finish the bag.
    :param ready: Set once the bag is open and discovery has started.
    :returns: A :class:`RecordResult` (``error`` non-empty when the bag failed).
    :raises BagError: When the bag cannot be created.
    """
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    from rclpy.signals import SignalHandlerOptions

    stop = stop or threading.Event()
    context = Context()
    # No rclpy signal handlers: the caller owns SIGINT/SIGTERM (set ``stop``), so the
    # subscriptions can still be drained into the bag before it closes.
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('gait_recorder', context=context, enable_rosout=False,
                             start_parameter_services=False)
    recorder: Recorder | None = None
    try:
        recorder = Recorder(node, settings, on_error=lambda _err: stop.set())
        if ready is not None:
            ready.set()
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        end = None if duration is None else time.monotonic() + duration
        try:
            while not stop.is_set() and context.ok() and (end is None or time.monotonic() < end):
                executor.spin_once(timeout_sec=0.1)
            if context.ok() and recorder.error is None:
                drain(executor, recorder)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            executor.shutdown()
    finally:
        path = settings.output
        count, topics, error = 0, (), ''
        if recorder is not None:
            path = recorder.close()
            count, topics = recorder.message_count, tuple(recorder.subscriptions)
            error = str(recorder.error) if recorder.error is not None else ''
        node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
    return RecordResult(Path(path), count, topics, error)
