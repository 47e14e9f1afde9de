"""Gait experiments: rosbag2 recording, replay and analysis (predicted against measured)."""
