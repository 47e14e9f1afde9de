<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gait_executor</name>
  <version>0.1.0</version>
  <description>Fixed-rate trajectory streaming to the joints: the trajectory sampler, the fixed-rate loop and the executor node.</description>
  <maintainer email="gait-suite@example.org">Gait suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <depend>gait_interfaces</depend>
  <depend>rcl_interfaces</depend>
  <depend>gait_common</depend>
  <depend>gait_mechanics</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
