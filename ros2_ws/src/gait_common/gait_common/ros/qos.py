"""QoS profiles shared by the suite's nodes."""

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

__all__ = ['SERVICE_QOS']

#: QoS of every service the suite serves (and of its actions' goal, cancel and result
#: services). rclpy's default services QoS keeps only the last 10 waiting requests: a burst of
#: more callers than that lost the oldest requests silently (never answered, never seen by the
#: callback), as 20 concurrent PlanGait clients showed. 100 waiting requests fit.
SERVICE_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
