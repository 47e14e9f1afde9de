"""Fixed-rate trajectory streaming to the joints, and rosbag2 recording, replay and analysis of gait experiments.."""
