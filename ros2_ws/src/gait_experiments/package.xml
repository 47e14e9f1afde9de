<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gait_experiments</name>
  <version>0.1.0</version>
  <description>rosbag2 recording (recorder node), replay and analysis (predicted against measured, per cycle) of gait experiments, and the bag library they use.</description>
  <maintainer email="gait-suite@example.org">Gait suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <depend>rcl_interfaces</depend>
  <depend>rosgraph_msgs</depend>
  <!-- The message types of the recorded suite topics (imported by name at run time). -->
  <depend>gait_interfaces</depend>
  <exec_depend>gait_mechanics</exec_depend>
  <exec_depend>gait_common</exec_depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>builtin_interfaces</depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosbags (the bag library's MCAP/rosbag2 reader and type store) has no rosdep key:
       install it with pip (README, "On a full ROS 2 Jazzy install"). -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
