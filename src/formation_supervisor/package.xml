<?xml version="1.0"?>
<package format="3">
  <name>formation_supervisor</name>
  <version>0.1.0</version>
  <description>
    The formation supervisor's ROS-free core, for the central machine only: the spec reduced to the robots
    that remain (keep_slots, close_ranks), the online redesign with observer_design's pipeline and
    formation_design's writer (numbered designs), and the clock-injected decisions that declare robots lost
    and rejoined. Robots' machines never need it.
  </description>
  <maintainer email="maintainers@example.com">Formation observers maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>amigobot_sim</depend>
  <depend>diagnostic_msgs</depend>
  <depend>formation_control</depend>
  <depend>formation_design</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>roscpp</depend>
  <exec_depend>rospy</exec_depend>
  <depend>observer_design</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
</package>
