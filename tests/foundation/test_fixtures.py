"""The isolation fixtures themselves: domain ids, fresh contexts, reaped processes."""

from __future__ import annotations

import os
import signal
import sys


def test_domain_id_is_exported(ros_domain_id: int) -> None:
    assert 1 <= ros_domain_id <= 100
    assert os.environ['ROS_DOMAIN_ID'] == str(ros_domain_id)
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_rclpy_context_uses_the_test_domain(rclpy_context, ros_domain_id: int) -> None:
    assert rclpy_context.ok()
    assert rclpy_context.get_domain_id() == ros_domain_id


def test_process_that_ignores_sigint_and_sigterm_is_still_reaped(spawn, wait_until) -> None:
    code = ('import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
            'signal.signal(signal.SIGTERM, signal.SIG_IGN); print("up", flush=True); '
            'time.sleep(60)')
    proc = spawn([sys.executable, '-c', code])
    wait_until(lambda: 'up' in proc.output(), 10, what='child start')
    assert proc.stop(timeout=0.5) == -signal.SIGKILL
    assert not proc.alive()


def test_children_of_a_process_are_reaped_with_it(spawn, wait_until, tmp_path) -> None:
    """A launcher's children die with it (the whole process group is killed)."""
    pidfile = tmp_path / 'child.pid'
    code = ('import subprocess, sys, time; '
            'c = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"]); '
            f'open({str(pidfile)!r}, "w").write(str(c.pid)); time.sleep(60)')
    proc = spawn([sys.executable, '-c', code])
    wait_until(lambda: pidfile.exists() and pidfile.read_text() != '', 10, what='grandchild')
    child = int(pidfile.read_text())
    proc.stop(timeout=0.5)

    def gone() -> bool:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            return True
        # a zombie that init has not reaped yet counts as gone
        with open(f'/proc/{child}/stat') as fh:
            return fh.read().split()[2] == 'Z'

    wait_until(gone, 10, what='grandchild exit')
    assert gone()
