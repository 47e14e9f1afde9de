"""
The ``main()`` of a node: init, spin until Ctrl-C/SIGTERM, clean up, shut down.

Used by the planner, executor (and, optionally, the bridge) nodes so that every one of them
ends the same way: Ctrl-C, an external shutdown and the 'take interrupted by shutdown'
RuntimeError of a multi-threaded executor end the spin quietly; the node is destroyed and
the context shut down in every case.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import rclpy
from rclpy.executors import (ExternalShutdownException, MultiThreadedExecutor,
                             SingleThreadedExecutor)
from rclpy.node import Node

__all__ = ['spin_node']

N = TypeVar('N', bound=Node)


def spin_node(node_factory: Callable[[], N], args: list[str] | None = None, *,
              num_threads: int | None = None,
              before_destroy: Callable[[N], None] | None = None) -> None:
    """
    Run one node until Ctrl-C or SIGTERM.

    :param node_factory: builds the node (called after ``rclpy.init``); if it raises, the
        context is shut down and the error propagates.
    :param args: command-line arguments for ``rclpy.init``.
    :param num_threads: threads of a MultiThreadedExecutor; None for a
        SingleThreadedExecutor.
    :param before_destroy: called with the node first on the way out (e.g. to stop its own
        threads), before the executor is shut down and the node destroyed.
    :raises RuntimeError: from the spin while the context is still valid (a real error).
    """
    rclpy.init(args=args)
    try:
        node = node_factory()
    except BaseException:
        rclpy.try_shutdown()
        raise
    executor = (SingleThreadedExecutor() if num_threads is None
                else MultiThreadedExecutor(num_threads=num_threads))
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():  # a take interrupted by the shutdown is not an error
            raise
    finally:
        if before_destroy is not None:
            before_destroy(node)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
