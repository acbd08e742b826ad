<?xml version="1.0"?>
<package format="2">
  <name>amigobot_driver</name>
  <version>0.1.0</version>
  <description>
    AmigoBot driver speaking the ARIA/P2OS/AmigOS protocol to real robots over serial and to MobileSim-style
    simulators over TCP: checksummed framing with resynchronisation, ARIA-like handshake with recovery,
    odometry, sonar, battery, a real cmd_vel watchdog, and a robot emulator for tests.
  </description>
  <maintainer email="maintainers@example.com">Formation observers maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>formation_control</depend>
  <depend>formation_design</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <exec_depend>rospy</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
