"""
rosbag2 bags for gait experiments, without rclpy: write, read, recover, describe.

The bags are rosbag2 version 9 with MCAP storage and the Jazzy message definitions, the
format ``ros2 bag record`` writes on a full ROS 2 install, split into files of bounded
duration so that a killed recorder loses at most the file being written (see
:mod:`gait_experiments.bag.writer` and :mod:`gait_experiments.bag.recover`).
"""

from .errors import BagError
from .info import format_info
from .metadata import FileInfo, load_metadata, REQUIRED_KEYS, TopicInfo, update_custom_data
from .reader import BagMessage, BagReader
from .recover import recover_bag, RecoverReport
from .types import default_message, message_definition, suite_typestore
from .writer import BagWriter

__all__ = [
    'REQUIRED_KEYS',
    'BagError',
    'BagMessage',
    'BagReader',
    'BagWriter',
    'FileInfo',
    'RecoverReport',
    'TopicInfo',
    'default_message',
    'format_info',
    'load_metadata',
    'message_definition',
    'recover_bag',
    'suite_typestore',
    'update_custom_data',
]
