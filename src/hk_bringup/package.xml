<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hk_bringup</name>
  <version>0.1.0</version>
  <description>Starts and runs the homeokinesis graph: graph descriptions, the supervisor, recording, the composed container, the experiment parameters, the batch runner and the run directory</description>
  <maintainer email="maintainers@homeokinesis-ros.org">homeokinesis-ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>hk_common</exec_depend>
  <exec_depend>hk_sim</exec_depend>
  <exec_depend>hk_h1</exec_depend>
  <exec_depend>hk_prepost</exec_depend>
  <exec_depend>hk_h2</exec_depend>
  <exec_depend>hk_view</exec_depend>
  <exec_depend>hk_robot</exec_depend>
  <exec_depend>hk_mujoco</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-psutil</exec_depend>
  <!-- mcap (the recording format) comes from PyPI: see requirements.txt -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
