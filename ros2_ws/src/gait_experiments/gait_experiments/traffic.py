"""
Synthetic traffic for recorder and replay tests: JointState messages at a fixed rate.

Run ``python -m gait_experiments.traffic --rate 1000 --topics 1 --duration 5``. Message ``k``
of a topic carries ``k`` in ``position[0]`` and ``header.stamp`` holds its deadline, so a
reader of a bag can check that nothing is duplicated or damaged and compare timings.
Messages are published at absolute deadlines ``t0 + k / rate``.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

__all__ = ['main', 'publish_traffic']


def publish_traffic(node: Any, *, rate: float, topics: int, duration: float,
                    joints: int = 6, prefix: str = '/traffic_', wait_subscribers: int = 0,
                    wait_timeout: float = 20.0) -> tuple[int, float]:
    """
    Publish ``sensor_msgs/JointState`` on ``topics`` topics at ``rate`` Hz for ``duration`` s.

    :param node: An rclpy node.
    :param wait_subscribers: First wait (up to ``wait_timeout`` s) until every topic has
        this many subscribers.
    :returns: The number of messages published per topic and the seconds publishing took.
    """
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import JointState

    pubs = [node.create_publisher(JointState, f'{prefix}{i}', QoSProfile(depth=1000))
            for i in range(topics)]
    end = time.monotonic() + wait_timeout
    while wait_subscribers and time.monotonic() < end and any(
            p.get_subscription_count() < wait_subscribers for p in pubs):
        time.sleep(0.05)
    print('traffic: started', flush=True)
    msg = JointState()
    msg.name = [f'joint_{j}' for j in range(joints)]
    period = 1e9 / rate
    count = int(duration * rate)
    t0 = time.time_ns() + 100_000_000
    for k in range(count):
        deadline = t0 + int(k * period)
        delay = (deadline - time.time_ns()) * 1e-9
        if delay > 0:
            time.sleep(delay)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(deadline, 1_000_000_000)
        msg.position = [float(k)] + [0.1 * j for j in range(1, joints)]
        msg.velocity = [0.0] * joints
        for pub in pubs:
            pub.publish(msg)
    return count, (time.time_ns() - t0) * 1e-9


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments, wait for the given subscriber count, publish, exit 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--rate', type=float, default=1000.0)
    parser.add_argument('--topics', type=int, default=1)
    parser.add_argument('--duration', type=float, default=5.0)
    parser.add_argument('--prefix', default='/traffic_')
    parser.add_argument('--wait-subscribers', type=int, default=0,
                        help='wait (up to 20 s) until every topic has this many subscribers')
    args = parser.parse_args(argv)
    import rclpy

    rclpy.init()
    node = rclpy.create_node('traffic')
    try:
        sent, took = publish_traffic(node, rate=args.rate, topics=args.topics,
                                     duration=args.duration, prefix=args.prefix,
                                     wait_subscribers=args.wait_subscribers)
        print(f'traffic: published {sent} messages on each of {args.topics} topic(s) in '
              f'{took:.3f} s', flush=True)
        time.sleep(0.5)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
