<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hk_prepost</name>
  <version>0.1.0</version>
  <description>Pre- and post-processing framework: sensors divided by b, motor commands multiplied by b</description>
  <maintainer email="maintainers@homeokinesis-ros.org">homeokinesis-ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>hk_common</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>hk_h1</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
