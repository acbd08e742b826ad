cmake_minimum_required(VERSION 3.10)
project(amigobot_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs
  geometry_msgs
  message_generation
  nav_msgs
  nodelet
  pluginlib
  roscpp
  rosgraph_msgs
  sensor_msgs
  std_msgs
  std_srvs
  tf2
  tf2_msgs
  tf2_ros
)
# mrpt-maps brings obs, poses and math; kinematics is only used by the tests that demonstrate MRPT's traps.
find_package(mrpt-maps REQUIRED)
find_package(mrpt-kinematics REQUIRED)
find_package(yaml-cpp REQUIRED)

add_service_files(FILES SetPose.srv Step.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS
    diagnostic_msgs
    geometry_msgs
    message_runtime
    nav_msgs
    nodelet
    pluginlib
    roscpp
    rosgraph_msgs
    sensor_msgs
    std_msgs
    std_srvs
    tf2
    tf2_msgs
    tf2_ros
  DEPENDS YAML_CPP
)

include_directories(include ${catkin_INCLUDE_DIRS})
set(OWN_WARNINGS -Wall -Wextra -Werror)

# ROS-free core: world, kinematics, odometry, sonar, simulator, spec reading.
add_library(${PROJECT_NAME}_core
  src/core/geometry.cpp
  src/core/odometry.cpp
  src/core/scenario.cpp
  src/core/simulator.cpp
  src/core/sonar.cpp
  src/core/world.cpp
)
target_link_libraries(${PROJECT_NAME}_core PUBLIC mrpt::maps yaml-cpp)
target_compile_options(${PROJECT_NAME}_core PRIVATE ${OWN_WARNINGS})

install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_sim_core
    test/test_kinematics.cpp
    test/test_sonar_world.cpp
    test/test_simulator.cpp
    test/test_mrpt_traps.cpp
    test/test_main.cpp
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test
  )
  target_link_libraries(test_sim_core ${PROJECT_NAME}_core mrpt::kinematics)
  target_compile_options(test_sim_core PRIVATE ${OWN_WARNINGS})
  target_compile_definitions(test_sim_core PRIVATE TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
endif()
