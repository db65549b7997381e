<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ghv_ros</name>
  <version>0.1.0</version>
  <description>
    Software-in-the-loop setup for NDI adaptive flight control of hypersonic vehicles (GHV, F-16):
    plant, sensors, estimators, position- and velocity-level NDI and the inlet unstart monitor as
    separate rclpy nodes, runs recorded to MCAP.
  </description>
  <maintainer email="ghv-ros@example.org">ghv_ros developers</maintainer>
  <license>Apache-2.0</license>

  <depend>rclpy</depend>
  <depend>std_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>rosgraph_msgs</depend>
  <depend>ghv_msgs</depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
