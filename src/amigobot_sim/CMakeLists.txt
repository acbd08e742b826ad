cmake_minimum_required(VERSION 3.10)
project(amigobot_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs
  formation_control
  formation_design
  geometry_msgs
  message_generation
  nav_msgs
  nodelet
  pluginlib
  roscpp
  rosgraph_msgs
  roslib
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

add_service_files(FILES FailRobot.srv ReviveRobot.srv SetPose.srv Step.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  CATKIN_DEPENDS
    diagnostic_msgs
    formation_control
    formation_design
    geometry_msgs
    message_runtime
    nav_msgs
    nodelet
    pluginlib
    roscpp
    rosgraph_msgs
    roslib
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

# ROS-free core: world, kinematics, odometry, sonar, simulator, spec reading, the shell's options and their
# rules, the start-paused decision, the pacing thread.
add_library(${PROJECT_NAME}_core
  src/core/geometry.cpp
  src/core/odometry.cpp
  src/core/pacer.cpp
  src/core/scenario.cpp
  src/core/sim_options.cpp
  src/core/simulator.cpp
  src/core/sonar.cpp
  src/core/start_gate.cpp
  src/core/world.cpp
)
find_package(Threads REQUIRED)
target_link_libraries(${PROJECT_NAME}_core PUBLIC mrpt::maps ${formation_design_LIBRARIES} yaml-cpp Threads::Threads)
target_compile_options(${PROJECT_NAME}_core PRIVATE ${OWN_WARNINGS})

# Thin ROS shell: the SimulatorRos class and its nodelet (library), the node, and the benchmark. Parameters are read
# with formation_control's ParameterReader (the one reader of every shell).
add_library(${PROJECT_NAME}_ros
  src/ros/simulator_nodelet.cpp
  src/ros/simulator_parameters.cpp
  src/ros/simulator_publishing.cpp
  src/ros/simulator_ros.cpp
  src/ros/simulator_services.cpp
  src/ros/simulator_start.cpp
  src/ros/sync_stepping.cpp
)
add_dependencies(${PROJECT_NAME}_ros ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
target_link_libraries(${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
target_compile_options(${PROJECT_NAME}_ros PRIVATE ${OWN_WARNINGS})

add_executable(${PROJECT_NAME}_node src/ros/simulator_node.cpp)
target_link_libraries(${PROJECT_NAME}_node ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
target_compile_options(${PROJECT_NAME}_node PRIVATE ${OWN_WARNINGS})

add_executable(${PROJECT_NAME}_bench src/bench/sim_bench.cpp)
target_link_libraries(${PROJECT_NAME}_bench ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
target_compile_options(${PROJECT_NAME}_bench PRIVATE ${OWN_WARNINGS})

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(TARGETS ${PROJECT_NAME}_bench ${PROJECT_NAME}_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/run_bench.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_sim_core
    test/test_kinematics.cpp
    test/test_sonar_world.cpp
    test/test_exact_sonar.cpp
    test/test_simulator.cpp
    test/test_command_model.cpp
    test/test_mrpt_traps.cpp
    test/test_sim_options.cpp
    test/test_start_gate.cpp
    test/test_fail_revive.cpp
    test/test_main.cpp
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/test
  )
  target_link_libraries(test_sim_core ${PROJECT_NAME}_core mrpt::kinematics)
  target_compile_options(test_sim_core PRIVATE ${OWN_WARNINGS})
  target_compile_definitions(test_sim_core PRIVATE TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data"
                                                   WORLDS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config/worlds")

  find_package(rostest REQUIRED)
  add_rostest_gtest(test_sim_ros test/sim_ros.test test/test_sim_ros.cpp test/test_main_ros.cpp)
  target_link_libraries(test_sim_ros ${catkin_LIBRARIES})
  add_dependencies(test_sim_ros ${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  target_compile_options(test_sim_ros PRIVATE ${OWN_WARNINGS})

  add_rostest_gtest(test_sim_lockstep test/sim_lockstep.test test/test_sim_lockstep.cpp test/test_main_ros.cpp)
  target_link_libraries(test_sim_lockstep ${catkin_LIBRARIES})
  add_dependencies(test_sim_lockstep ${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  target_compile_options(test_sim_lockstep PRIVATE ${OWN_WARNINGS})
  target_compile_definitions(test_sim_lockstep PRIVATE SIM_NODE_PATH="$<TARGET_FILE:${PROJECT_NAME}_node>"
                                                       TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")

  add_rostest_gtest(test_sim_start_paused test/sim_start_paused.test test/test_sim_start_paused.cpp
                    test/test_main_ros.cpp)
  target_link_libraries(test_sim_start_paused ${catkin_LIBRARIES})
  add_dependencies(test_sim_start_paused ${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  target_compile_options(test_sim_start_paused PRIVATE ${OWN_WARNINGS})
  target_compile_definitions(test_sim_start_paused PRIVATE SIM_NODE_PATH="$<TARGET_FILE:${PROJECT_NAME}_node>")

  add_rostest_gtest(test_sim_fail test/sim_fail.test test/test_sim_fail.cpp test/test_main_ros.cpp)
  target_link_libraries(test_sim_fail ${catkin_LIBRARIES})
  add_dependencies(test_sim_fail ${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  target_compile_options(test_sim_fail PRIVATE ${OWN_WARNINGS})
  target_compile_definitions(test_sim_fail PRIVATE SIM_NODE_PATH="$<TARGET_FILE:${PROJECT_NAME}_node>")
endif()
