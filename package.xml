<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>panhard_ros</name>
  <version>0.1.0</version>
  <description>
    Real-time roll-plane dynamics of a beam-axle vehicle located by a Panhard rod (Yin 1997):
    kinetostatic, 5-DOF and 9-DOF models, a simulation node, MCAP recording and offline analysis.
  </description>
  <maintainer email="panhard-ros@example.com">panhard_ros developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- The launch files find the share directory and the packages they start in the index. -->
  <exec_depend>ament_index_python</exec_depend>
  <!-- view.launch.py: TF from joint_states, and RViz (rviz:=false without it). -->
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz2</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- model.kind nonlinear: its integrator is compiled by numba -->
  <exec_depend>python3-numba</exec_depend>
  <!-- From PyPI (pip install mcap mcap-ros2-support): recording and replay. -->
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-mcap-ros2-support-pip</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- The robot model's test reads the URDF with ROS's own parser (urdf_parser_py). -->
  <test_depend>urdfdom_py</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
