<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gait_common</name>
  <version>0.1.0</version>
  <description>What every node of the gait suite shares, without sympy: the one robot-file schema (planner and hardware sections, one protocol list) and its loader and the nodes' spin helper (gait_common.ros).</description>
  <maintainer email="gait-suite@example.org">Gait suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <depend>gait_mechanics</depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
