<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gait_bringup</name>
  <version>0.1.0</version>
  <description>Robot configurations, launch files and gaitctl, the command line of the running gait suite.</description>
  <maintainer email="gait-suite@example.org">Gait suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <depend>gait_interfaces</depend>
  <depend>gait_mechanics</depend>
  <depend>gait_common</depend>
  <depend>gait_planner</depend>
  <depend>gait_executor</depend>
  <depend>gait_experiments</depend>
  <depend>servo_bridge</depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>trajectory_msgs</depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
