"""
A stand-in for the planner node whose first requests are never answered (run as a script).

``python stand_in_planner.py --ignore N`` offers ``/gait_planner/list_gaits`` and
``/gait_planner/plan_gait``; it holds the first N requests (their callbacks wait until the node
stops, as if the request or its answer were lost) and answers every later one at once with
``success=True`` and the message ``stand-in answer K``. It prints ``request K`` on stdout for
each request it receives, so a test can count how often a client asked.
"""

from __future__ import annotations

import argparse
import threading
from typing import Any


def make_node(ignore: int) -> Any:
    """Return the stand-in node (rclpy already initialised)."""
    from gait_interfaces.srv import ListGaits, PlanGait
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.node import Node

    class StandIn(Node):
        def __init__(self) -> None:
            super().__init__('gait_planner')
            self.release = threading.Event()
            self._lock = threading.Lock()
            self._count = 0
            group = ReentrantCallbackGroup()
            self.create_service(ListGaits, '~/list_gaits', self.answer, callback_group=group)
            self.create_service(PlanGait, '~/plan_gait', self.answer, callback_group=group)

        def answer(self, request: Any, response: Any) -> Any:
            with self._lock:
                self._count += 1
                count = self._count
            print(f'request {count}', flush=True)
            if count <= ignore:
                self.release.wait()
            response.success = True
            response.message = f'stand-in answer {count}'
            return response

    return StandIn()


def main() -> None:
    """Run the stand-in until Ctrl-C or SIGTERM."""
    from gait_common.ros import spin_node

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--ignore', type=int, default=1, help='requests never answered')
    args = parser.parse_args()
    spin_node(lambda: make_node(args.ignore), num_threads=4,
              before_destroy=lambda node: node.release.set())


if __name__ == '__main__':
    main()
