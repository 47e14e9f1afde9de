<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>gait_mechanics</name>
  <version>0.1.0</version>
  <description>Geometric-mechanics core of the gait suite (Lie groups, system descriptions, the reduction, compiled and cached evaluators, the system catalog, gaits, their evaluation and simulation, plotting, the MuJoCo physics twin built from the descriptions) and its command line gaitplan; pure Python, no ROS, also installable with pip.</description>
  <maintainer email="gait-suite@example.org">Gait suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-sympy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- optional, pip only (no rosdep key): mujoco, for gait_mechanics.physics (README) -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
