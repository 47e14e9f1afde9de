"""
Replay a bag with its recorded timing (the ROS side of ``gaitctl replay``).

Each message is published at an absolute deadline ``t_wall0 + (t_msg - t_first) / rate``
(never relative to the previous publish, so delays do not accumulate), on a publisher whose
QoS matches what was offered during the recording (reliability, durability, depth).
Optionally ``/clock`` (rosgraph_msgs/Clock) carries the bag time, for nodes with
``use_sim_time``. Replaying ``/joint_commands`` into a bridge re-runs an experiment.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
import math
from pathlib import Path
import threading
import time
from typing import Any

from gait_common.ros.names import name_problem, shown
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosReliability

from .bag.errors import BagError
from .bag.reader import BagReader
from .recorder import import_message_class

__all__ = ['Player', 'ReplaySettings', 'ReplayStats', 'check_settings', 'parse_remaps',
           'replay_qos']


def parse_remaps(items: Iterable[str]) -> dict[str, str]:
    """
    Parse ``from:=to`` topic remappings.

    :raises BagError: When an item is not of the form ``a:=b`` with two valid topic names
        (rclpy's rules).
    """
    out: dict[str, str] = {}
    for item in items:
        src, sep, dst = item.partition(':=')
        if not sep or not src.strip() or not dst.strip():
            raise BagError(f'remap {shown(item)} is not of the form /from:=/to.')
        for name in (src.strip(), dst.strip()):
            problem = name_problem(name)
            if problem:
                raise BagError(f'remap {shown(item)}: {shown(name)} is not a valid topic name: '
                               f'{problem}.')
        out[src.strip()] = dst.strip()
    return out


def replay_qos(offered: Sequence[Qos]) -> QoSProfile:
    """
    Return the publisher QoS for a topic recorded with the ``offered`` profiles.

    Reliable unless a recorded publisher was best effort; transient local when every
    recorded publisher was (the planner's latched trajectory); depth as recorded (at least 10
    for volatile topics). Without recorded profiles: reliable, volatile, depth 10.
    """
    reliable = all(q.reliability != QosReliability.BEST_EFFORT for q in offered)
    latched = bool(offered) and all(q.durability == QosDurability.TRANSIENT_LOCAL
                                    for q in offered)
    depth = max((q.depth for q in offered), default=10)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(1, depth) if latched else max(10, depth),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


@dataclass(frozen=True)
class ReplaySettings:
    """What and how to replay."""

    bag: Path
    rate: float = 1.0
    #: Topics to replay (None: all the bag's topics).
    topics: tuple[str, ...] | None = None
    #: Recorded topic name to published topic name.
    remap: Mapping[str, str] = field(default_factory=dict)
    loop: bool = False
    #: Skip the first ``start`` seconds of the bag.
    start: float = 0.0
    #: Publish ``/clock`` with the bag time at ``clock_frequency`` Hz.
    clock: bool = False
    clock_frequency: float = 100.0
    #: Wait this long after creating the publishers (DDS discovery) before the first message.
    delay: float = 0.5
    #: Before the delay, wait (at most ``wait_timeout`` s) until every replayed topic has at
    #: least this many subscribers.
    wait_for_subscribers: int = 0
    wait_timeout: float = 20.0


@dataclass(frozen=True)
class ReplayStats:
    """What a replay did: counts and lateness of the publish calls behind their deadlines."""

    published: int
    loops: int
    lateness_p50: float
    lateness_p99: float
    lateness_max: float
    skipped_topics: tuple[str, ...] = ()


#: Bounds of the replay speed factor and of the /clock frequency (Hz): beyond them the
#: deadlines and the clock period leave the range of integer nanoseconds.
RATE_RANGE = (1e-3, 1e3)
CLOCK_RANGE = (0.01, 1e4)


def check_settings(settings: ReplaySettings) -> None:
    """
    Check the numbers of ``settings`` (not the bag).

    :raises BagError: When the rate or the clock frequency is out of its range, or start,
        delay or the subscriber count is negative or not finite.
    """
    lo, hi = RATE_RANGE
    if not lo <= settings.rate <= hi:  # also refuses nan
        raise BagError(f'rate must be in [{lo:g}, {hi:g}], got {settings.rate!r}.')
    if not 0.0 <= settings.start < math.inf:
        raise BagError(f'start must be >= 0 s, got {settings.start!r}.')
    if not 0.0 <= settings.delay < math.inf:
        raise BagError(f'delay must be >= 0 s, got {settings.delay!r}.')
    lo, hi = CLOCK_RANGE
    if settings.clock and not lo <= settings.clock_frequency <= hi:
        raise BagError(f'clock_frequency must be in [{lo:g}, {hi:g}] Hz, got '
                       f'{settings.clock_frequency!r}.')
    if settings.wait_for_subscribers < 0:
        raise BagError('wait_for_subscribers must be >= 0, got '
                       f'{settings.wait_for_subscribers!r}.')


class Player:
    """Replay a bag on a node's publishers; :meth:`play` blocks until done or stopped."""

    def __init__(self, node: Node, settings: ReplaySettings) -> None:
        """
        Open the bag and create one publisher per replayed topic (and ``/clock``).

        :raises BagError: When the bag cannot be read, a number is out of range
            (:func:`check_settings`), a topic or a remap source is not in the bag, or
            ``start`` is outside the bag.
        """
        check_settings(settings)
        self.node = node
        self.settings = settings
        self.bag = BagReader(settings.bag).open()
        try:
            topics = self.bag.topics()
            wanted = list(settings.topics) if settings.topics is not None else list(topics)
            unknown = [t for t in [*wanted, *settings.remap] if t not in topics]
            if unknown:
                raise BagError(f'topic(s) {unknown} not in bag {str(settings.bag)!r}; it has '
                               f'{sorted(topics)}.')
            duration = (self.bag.end_time - self.bag.start_time) * 1e-9
            if self.bag.message_count and settings.start > duration:
                raise BagError(f'start {settings.start} s is past the end of the bag '
                               f'({duration:.3f} s).')
            self.publishers: dict[str, Any] = {}
            skipped = []
            for name in wanted:
                info = topics[name]
                try:
                    cls = import_message_class(info.type)
                except BagError as err:
                    node.get_logger().warning(f'not replaying {name}: {err}')
                    skipped.append(name)
                    continue
                self.publishers[name] = node.create_publisher(
                    cls, settings.remap.get(name, name), replay_qos(info.offered_qos_profiles))
            self.skipped = tuple(skipped)
            self.clock_publisher = None
            if settings.clock:
                from rosgraph_msgs.msg import Clock
                self.clock_publisher = node.create_publisher(Clock, '/clock', QoSProfile(
                    depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        except BaseException:
            self.bag.close()
            raise

    def close(self) -> None:
        """Close the bag (the publishers belong to the node)."""
        self.bag.close()

    def _publish_clock(self, bag_ns: int) -> None:
        from rosgraph_msgs.msg import Clock
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(int(bag_ns), 1_000_000_000)
        self.clock_publisher.publish(msg)  # type: ignore[union-attr]

    def play(self, stop: threading.Event | None = None,
             on_publish: Callable[[str, int, int], None] | None = None) -> ReplayStats:
        """
        Publish the bag's messages at their deadlines; return the statistics.

        :param stop: Set it (from another thread or a signal handler) to stop early.
        :param on_publish: Called as ``on_publish(topic, bag_time_ns, wall_ns)`` after each
            publish (for tests and benchmarks).
        """
        stop = stop or threading.Event()
        settings = self.settings
        rate = settings.rate
        first = self.bag.start_time + int(settings.start * 1e9)
        clock_period = int(1e9 / settings.clock_frequency / rate) if settings.clock else 0
        lateness: list[int] = []
        published = 0
        loops = 0
        end = time.monotonic() + settings.wait_timeout
        while settings.wait_for_subscribers and time.monotonic() < end and any(
                p.get_subscription_count() < settings.wait_for_subscribers
                for p in self.publishers.values()):
            if stop.wait(0.02):
                return self._stats(published, loops, lateness)
        if stop.wait(settings.delay):
            return self._stats(published, loops, lateness)
        topics = list(self.publishers)
        while not stop.is_set():
            wall0 = time.monotonic_ns()
            next_clock = wall0
            for message in self.bag.messages(topics, start=first):
                deadline = wall0 + int((message.timestamp - first) / rate)
                while True:
                    now = time.monotonic_ns()
                    if clock_period and next_clock <= now:
                        self._publish_clock(first + int((now - wall0) * rate))
                        next_clock = max(next_clock + clock_period, now)
                        continue
                    if now >= deadline:
                        break
                    target = min(deadline, next_clock) if clock_period else deadline
                    if stop.wait(min((target - now) * 1e-9, 0.1)):
                        return self._stats(published, loops, lateness)
                self.publishers[message.topic].publish(message.data)
                wall = time.monotonic_ns()
                lateness.append(wall - deadline)
                published += 1
                if on_publish is not None:
                    on_publish(message.topic, message.timestamp, wall)
                if stop.is_set():
                    return self._stats(published, loops, lateness)
            loops += 1
            if not settings.loop:
                break
        self.drain()
        return self._stats(published, loops, lateness)

    def drain(self, timeout: float = 2.0) -> bool:
        """
        Wait until the reliable subscribers have acknowledged every message (up to ``timeout``).

        A replay that ends and destroys its publishers at once can otherwise take its last
        messages with it before a loaded subscriber has taken them. Returns False on timeout.
        """
        deadline = time.monotonic() + timeout
        ok = True
        for publisher in self.publishers.values():
            left = max(0.0, deadline - time.monotonic())
            ok = publisher.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))) and ok
        return ok

    def _stats(self, published: int, loops: int, lateness: list[int]) -> ReplayStats:
        if lateness:
            ordered = sorted(lateness)
            p50 = ordered[len(ordered) // 2] * 1e-9
            p99 = ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))] * 1e-9
            worst = ordered[-1] * 1e-9
        else:
            p50 = p99 = worst = 0.0
        return ReplayStats(published, loops, p50, p99, worst, self.skipped)
