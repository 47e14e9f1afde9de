"""Fixed-rate trajectory executor and rosbag2 experiment tools."""
