"""
The ``main()`` of a node: init, spin until Ctrl-C/SIGTERM, clean up, shut down.

Used by the planner, executor (and, optionally, the bridge) nodes so that every one of them
ends the same way: Ctrl-C, an external shutdown and the 'take interrupted by shutdown'
RuntimeError of a multi-threaded executor end the spin quietly; the node is destroyed and
the context shut down in every case. A second Ctrl-C during that clean-up is ignored (it
would only interrupt the clean-up with a traceback); SIGTERM and SIGKILL still end the process.

:class:`SteadyMultiThreadedExecutor` replaces rclpy's MultiThreadedExecutor in Jazzy's rclpy
7.1.6, which re-submits a callback that waits in the thread pool's queue on every wake-up and so
spins a core at 100 % whenever the node is busy (ros2/rclpy#1452, fixed in rclpy 10.0.4 by
ros2/rclpy#1547, not in Jazzy). The planner burned a whole core while it ran an ExecuteGait
goal, and the executor's loop thread, starved of the GIL, missed a third of its 100 Hz ticks.
"""

from __future__ import annotations

from collections.abc import Callable
import signal
import threading
from typing import Any, TypeVar

import rclpy
from rclpy.executors import (ConditionReachedException, ExternalShutdownException,
                             MultiThreadedExecutor, ShutdownException,
                             SingleThreadedExecutor, TimeoutException)
from rclpy.node import Node

__all__ = ['SteadyMultiThreadedExecutor', 'spin_node']


class SteadyMultiThreadedExecutor(MultiThreadedExecutor):
    """
    A MultiThreadedExecutor that hands each callback to a worker before it waits again.

    rclpy 7.1.6 yields every callback task that has not started executing; a task still in
    the pool's queue is yielded (and submitted) again at once, so the spin never blocks while
    the workers are busy. Here the spin thread waits until a worker has taken the task it just
    submitted: the next wait then blocks in the middleware as it should.
    """

    def _spin_once_impl(self, timeout_sec: Any = None,
                        wait_condition: Callable[[], bool] = lambda: False) -> None:
        try:
            handler, _, _ = self.wait_for_ready_callbacks(timeout_sec, None, wait_condition)
        except (ExternalShutdownException, ShutdownException, TimeoutException,
                ConditionReachedException):
            return
        taken = threading.Event()

        def run() -> None:
            taken.set()
            handler()

        self._executor.submit(run)
        self._futures.append(handler)
        for future in self._futures[:]:
            if future.done():
                self._futures.remove(future)
                future.result()  # raise any exceptions, as rclpy does
        while not taken.wait(0.05):
            if self._is_shutdown or not self._context.ok():
                return


N = TypeVar('N', bound=Node)


def spin_node(node_factory: Callable[[], N], args: list[str] | None = None, *,
              num_threads: int | None = None,
              before_destroy: Callable[[N], None] | None = None) -> None:
    """
    Run one node until Ctrl-C or SIGTERM.

    :param node_factory: builds the node (called after ``rclpy.init``); if it raises, the
        context is shut down and the error propagates.
    :param args: command-line arguments for ``rclpy.init``.
    :param num_threads: threads of a :class:`SteadyMultiThreadedExecutor`; None for a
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
                else SteadyMultiThreadedExecutor(num_threads=num_threads))
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():  # a take interrupted by the shutdown is not an error
            raise
    finally:
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # let the clean-up finish
        if before_destroy is not None:
            before_destroy(node)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
