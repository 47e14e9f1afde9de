"""
Shared fixtures of the suite's system tests: ROS isolation and node processes.

Every test gets its own ``ROS_DOMAIN_ID`` (reserved for the test's duration by binding a
local port, as ``domain_coordinator`` does) and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``,
so parallel runs and leftover processes cannot cross-talk. ``rclpy_context`` gives a fresh
rclpy context; ``ros_process`` starts an installed node executable (the file ``ros2 run``
would start) as a separate process and always reaps it, even when the test fails.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import os
from pathlib import Path
import random
import signal
import socket
import subprocess
import sys
import time
from typing import Any

import pytest
import contextlib

ROOT = Path(__file__).resolve().parents[1]
INSTALL = ROOT / 'ros2_ws' / 'install'
_PORT_BASE = 32768  # ephemeral range, clear of the DDS ports (as domain_coordinator)
_rng = random.Random(os.getpid() ^ int(time.time()))


def installed_executable(package: str, executable: str) -> Path:
    """
    Return the path of an executable installed by colcon for ``package``.

    :raises FileNotFoundError: When the workspace is not built or the executable is unknown.
    """
    path = INSTALL / package / 'lib' / package / executable
    if not path.is_file():
        raise FileNotFoundError(
            f'executable {executable!r} of package {package!r} not found at {path}; '
            'run ./scripts/setup.')
    return path


@pytest.fixture
def ros_domain_id(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """Reserve a ROS_DOMAIN_ID in 1..100 for this test and export it with LOCALHOST discovery."""
    start = _rng.randrange(100)
    for attempt in range(100):
        domain = (start + attempt) % 100 + 1
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        try:
            sock.bind(('127.0.0.1', _PORT_BASE + domain))
        except OSError:
            sock.close()
            continue
        try:
            monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
            monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
            monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
            yield domain
        finally:
            sock.close()
        return
    raise RuntimeError('no free ROS_DOMAIN_ID in 1..100')


@pytest.fixture
def rclpy_context(ros_domain_id: int) -> Iterator[Any]:
    """Yield a fresh, initialised rclpy context on the test's domain; shut it down after."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain_id)
    try:
        yield context
    finally:
        if context.ok():
            rclpy.shutdown(context=context)


class NodeProcess:
    """A node executable running as a child process, with its output captured to a file."""

    def __init__(self, argv: list[str], log_path: Path, env: dict[str, str]) -> None:
        self.argv = argv
        self.log_path = log_path
        self._log = open(log_path, 'wb')  # noqa: SIM115 (closed in stop())
        self.popen = subprocess.Popen(
            argv, stdout=self._log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            env=env, start_new_session=True)

    @property
    def pid(self) -> int:
        """Return the process id."""
        return self.popen.pid

    def alive(self) -> bool:
        """Return True while the process runs."""
        return self.popen.poll() is None

    def output(self) -> str:
        """Return everything the process printed so far."""
        if not self._log.closed:
            self._log.flush()
        return self.log_path.read_text(errors='replace')

    def signal(self, sig: int) -> None:
        """Send ``sig`` to the process group."""
        if self.alive():
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.popen.pid, sig)

    def stop(self, timeout: float = 5.0) -> int | None:
        """Stop the process group: SIGINT, then SIGTERM, then SIGKILL; return the exit code."""
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
            if not self.alive():
                break
            self.signal(sig)
            try:
                self.popen.wait(wait)
            except subprocess.TimeoutExpired:
                continue
        # Reap any children left in the group (a launcher's nodes, say).
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.popen.pid, signal.SIGKILL)
        self._log.close()
        return self.popen.returncode


@pytest.fixture
def spawn(tmp_path: Path, request: pytest.FixtureRequest) -> Iterator[Callable[..., NodeProcess]]:
    """
    Return a factory that starts any command as a process; every process is reaped at teardown.

    Usage: ``proc = spawn([sys.executable, '-c', 'print(1)'])``; keyword ``env`` adds
    environment variables. The processes' output is printed when the test fails.
    """
    started: list[NodeProcess] = []

    def start(argv: list[str], env: dict[str, str] | None = None) -> NodeProcess:
        full_env = dict(os.environ)
        full_env.update(env or {})
        full_env['PYTHONUNBUFFERED'] = '1'
        log = tmp_path / f'{Path(argv[min(1, len(argv) - 1)]).name}-{len(started)}.log'
        proc = NodeProcess(list(argv), log, full_env)
        started.append(proc)
        return proc

    yield start
    report = getattr(request.node, 'rep_call', None)
    for proc in reversed(started):
        proc.stop()
        if report is not None and report.failed:
            print(f'--- output of {" ".join(proc.argv)} ---\n{proc.output()}')


@pytest.fixture
def ros_process(ros_domain_id: int,
                spawn: Callable[..., NodeProcess]) -> Callable[..., NodeProcess]:
    """
    Return a factory that starts installed node executables on the test's ROS domain.

    Usage: ``proc = ros_process('gait_planner', 'planner_node', '--ros-args', '-p', 'a:=1')``.
    Keyword ``env`` adds environment variables. Every process is reaped at teardown.
    """

    def start(package: str, executable: str, *args: str,
              env: dict[str, str] | None = None) -> NodeProcess:
        exe = installed_executable(package, executable)
        return spawn([sys.executable, str(exe), *args], env=env)

    return start


@pytest.hookimpl(tryfirst=True, hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    """Record each phase's report on the item, so fixtures can tell whether the test failed."""
    outcome = yield
    rep = outcome.get_result()
    setattr(item, f'rep_{rep.when}', rep)


def wait_for(predicate: Callable[[], bool], timeout: float, interval: float = 0.02,
             what: str = 'condition') -> None:
    """
    Poll ``predicate`` until it is true.

    :raises AssertionError: When ``timeout`` seconds pass first (naming ``what``).
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(interval)
    raise AssertionError(f'timed out after {timeout} s waiting for {what}')


@pytest.fixture
def wait_until() -> Callable[..., None]:
    """Return :func:`wait_for` (poll a predicate with a timeout) for use in tests."""
    return wait_for
