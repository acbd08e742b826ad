<?xml version="1.0"?>
<package format="2">
  <name>amigobot_sim</name>
  <version>0.1.0</version>
  <description>
    Lightweight MRPT-based 2D world that simulates N AmigoBots (unicycle kinematics with acceleration limits,
    odometry with distance-proportional noise, 8 sonars, collisions) faster than real time, behind the same
    per-robot ROS interface as amigobot_driver. ROS-free core library amigobot_sim_core plus a nodelet/node.
  </description>
  <maintainer email="maintainers@example.com">Formation observers maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>diagnostic_msgs</depend>
  <depend>formation_control</depend>
  <depend>formation_design</depend>
  <depend>geometry_msgs</depend>
  <depend>libmrpt-dev</depend>
  <depend>nav_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>rosgraph_msgs</depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>yaml-cpp</depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
