<?xml version="1.0"?>
<package format="3">
  <name>formation_design</name>
  <version>0.1.0</version>
  <description>
    The formation design file: the types shared by the design tool (observer_design), the runtime
    (formation_control) and the simulator (amigobot_sim), and the one reader and writer of the file
    (docs/design_file.md). Plain C++17 on Eigen and yaml-cpp only, so a robot's machine needs no
    SLICOT, Ceres or ROS to read a design.
  </description>
  <maintainer email="maintainers@example.com">Formation observers maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <test_depend>gtest</test_depend>
</package>
