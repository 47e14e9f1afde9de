"""
Node ``recorder``: record the suite's topics into a crash-safe rosbag2 bag (MCAP, v9).

Parameters (all read-only, read at start):
- ``output`` (string): bag directory to create (default ``rosbag2_YYYY_MM_DD-HH_MM_SS``).
- ``topics`` (string array): topics to record (default: the suite's topics).
- ``all_topics`` (bool): record every topic of the graph instead.
- ``max_split_duration`` (double, s): longest span of one bag file (default 1.0).
- ``robot_config`` (string): robot configuration file stored in the bag's custom_data.
- ``context_file`` (string): YAML mapping of strings stored in the bag's custom_data.

SIGINT and SIGTERM finish the bag cleanly; after ``kill -9`` run ``gaitctl bag recover``.
The process exits 1 when the bag cannot be written (the message says why).
"""

from __future__ import annotations

from pathlib import Path
import signal
import sys
import threading

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from gait_common.robot_file import path_label, read_yaml, RobotConfigError
import yaml

from .bag.errors import BagError
from .recorder import DEFAULT_TOPICS, default_bag_name, drain, Recorder, RecorderSettings

__all__ = ['RecorderNode', 'load_context_file', 'main']


def load_context_file(path: Path | str) -> dict[str, str]:
    """
    Return the string-to-string mapping of a YAML context file.

    Values that are not strings are dumped as YAML text. The file is read by the suite's one
    bounded YAML reader (:func:`gait_common.robot_file.read_yaml`: size, UTF-8, no aliases,
    no duplicate keys, bounded nesting), as robot files are.

    :raises BagError: When the file cannot be read or is not a mapping.
    """
    try:
        data = read_yaml(path)
    except RobotConfigError as err:
        raise BagError(f'context_file: {err}') from err
    if not isinstance(data, dict):
        raise BagError(f'context_file {path_label(path)} must hold a YAML mapping, '
                       f'got {type(data).__name__}.')
    return {str(k): v if isinstance(v, str) else yaml.safe_dump(v, sort_keys=False)
            for k, v in data.items()}


class RecorderNode(Node):
    """A node that owns a :class:`Recorder` configured from its parameters."""

    def __init__(self) -> None:
        """Declare the parameters and start recording."""
        super().__init__('recorder')
        ro = ParameterDescriptor(read_only=True)
        self.declare_parameter('output', '', ro)
        self.declare_parameter('topics', list(DEFAULT_TOPICS), ro)
        self.declare_parameter('all_topics', False, ro)
        self.declare_parameter('max_split_duration', 1.0, ro)
        self.declare_parameter('robot_config', '', ro)
        self.declare_parameter('context_file', '', ro)
        get = self.get_parameter
        split = float(get('max_split_duration').value)
        if not split > 0:
            raise BagError(f'parameter max_split_duration must be > 0 s, got {split!r}.')
        context_file = str(get('context_file').value)
        robot_config = str(get('robot_config').value)
        settings = RecorderSettings(
            output=Path(str(get('output').value) or default_bag_name()),
            topics=tuple(get('topics').value or ()),
            all_topics=bool(get('all_topics').value),
            max_split_duration=split,
            custom_data=load_context_file(context_file) if context_file else {},
            robot_config=Path(robot_config) if robot_config else None)
        self.failed: BagError | None = None
        self.recorder = Recorder(self, settings, on_error=self._on_error)
        self.get_logger().info(f'recording into {settings.output}')

    def _on_error(self, err: BagError) -> None:
        self.failed = err


def main(args: list[str] | None = None) -> int:
    """Run the recorder until SIGINT/SIGTERM (or a write error); return the exit code."""
    stop = threading.Event()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    previous = {sig: signal.signal(sig, lambda *_: stop.set())
                for sig in (signal.SIGINT, signal.SIGTERM)}
    node: RecorderNode | None = None
    code = 0
    try:
        node = RecorderNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while rclpy.ok() and node.failed is None and not stop.is_set():
            executor.spin_once(timeout_sec=0.2)
        if rclpy.ok() and node.failed is None:
            drain(executor, node.recorder)  # what DDS delivered already goes in the bag
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except BagError as err:
        print(f'recorder_node: {err}', file=sys.stderr)
        code = 1
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if node is not None:
            path = node.recorder.close()
            if node.failed is not None:
                print(f'recorder_node: {node.failed}', file=sys.stderr)
                code = 1
            else:
                print(f'recorder_node: bag written to {path} '
                      f'({node.recorder.message_count} messages)', file=sys.stderr)
            node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
