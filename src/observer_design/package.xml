<?xml version="1.0"?>
<package format="2">
  <name>observer_design</name>
  <version>0.1.0</version>
  <description>
    Offline synthesis of decentralised functional observers that reproduce a global state feedback u = F S
    for a formation of unicycle robots. ROS-free at run time (Eigen, SLICOT, Ceres, yaml-cpp).
  </description>
  <maintainer email="maintainers@example.com">Formation observers maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>formation_design</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>ceres-solver</depend>
  <depend>slicot</depend>
  <depend>lapack</depend>
  <test_depend>gtest</test_depend>
</package>
