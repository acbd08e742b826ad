<?xml version="1.0"?>
<package format="3">
  <name>formation_control</name>
  <version>0.1.0</version>
  <description>
    Runtime of the decentralised functional-observer formation controller: the platoon broadcaster
    (exogenous unit), one observer controller per robot, the centralised baseline u = F S and the
    formation sequencer, as nodelets that also run as nodes; a ROS-free core library.
  </description>
  <maintainer email="maintainers@example.com">Formation observers maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>formation_design</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>topic_tools</depend>
  <depend>visualization_msgs</depend>

  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>observer_design</test_depend>
  <!-- The system tests also launch amigobot_sim and amigobot_driver, which depend on this package: no test_depend
       on them (a cycle); CMakeLists.txt registers those tests only when their directories exist. -->

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
