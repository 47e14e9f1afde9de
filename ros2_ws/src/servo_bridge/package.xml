<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>servo_bridge</name>
  <version>0.1.0</version>
  <description>Serial bridge to the robots' servo and motor controllers (Pololu Maestro, Lynxmotion SSC-32, Basicmicro RoboClaw), device emulators, and the mock bridge (digital twin).</description>
  <maintainer email="gait-suite@example.org">Gait suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <depend>gait_interfaces</depend>
  <depend>rcl_interfaces</depend>
  <depend>gait_common</depend>
  <!-- The mock bridge (digital twin) integrates the compiled model. -->
  <depend>gait_mechanics</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>lifecycle_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <!-- optional, pip only (no rosdep key): mujoco, for the MuJoCo twin (gait_mechanics.physics) -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-sympy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
