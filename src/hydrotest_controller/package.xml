<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hydrotest_controller</name>
  <version>0.1.0</version>
  <description>Exact (feedback) linearization control laws Case I-IV of the multi-axis servo-hydraulic test facility: closed-form Cases I/II in numba, Cases III/IV by CasADi automatic differentiation compiled to C (pure core, no ROS imports).</description>
  <maintainer email="hydrotest@example.com">hydrotest developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>hydrotest_model</exec_depend>
  <exec_depend>hydrotest_msgs</exec_depend>
  <exec_depend>hydrotest_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <!-- CasADi (>= 3.6) and a C compiler (gcc) are also needed, for Cases III/IV; CasADi
       has no rosdep key and comes from PyPI (requirements/direct.in). -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
