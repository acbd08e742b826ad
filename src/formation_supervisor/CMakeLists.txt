cmake_minimum_required(VERSION 3.10)
project(formation_supervisor)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS amigobot_sim diagnostic_msgs formation_control formation_design geometry_msgs
  message_generation nav_msgs observer_design roscpp)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_service_files(FILES ChangeRobot.srv)
generate_messages()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS amigobot_sim diagnostic_msgs formation_control formation_design geometry_msgs message_runtime nav_msgs
    observer_design roscpp
  DEPENDS EIGEN3 YAML_CPP
)

# GCC 12 reports false stringop-overflow/maybe-uninitialized warnings inside Eigen 3.4 templates.
set(FS_WARNINGS -Wall -Wextra -Werror -Wno-error=stringop-overflow -Wno-error=maybe-uninitialized)
include_directories(include ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIR})

# The ROS-free core: spec reduction, redesign, supervisor decisions.
add_library(${PROJECT_NAME}_core
  src/redesign.cpp
  src/spec_reduction.cpp
  src/supervisor.cpp
)
target_link_libraries(${PROJECT_NAME}_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
target_compile_options(${PROJECT_NAME}_core PRIVATE ${FS_WARNINGS})

# The ROS shell: the supervisor node (docs/dropout.md).
add_executable(${PROJECT_NAME}_node src/ros/supervisor_node.cpp src/ros/supervisor_ros.cpp)
set_target_properties(${PROJECT_NAME}_node PROPERTIES OUTPUT_NAME ${PROJECT_NAME})
target_link_libraries(${PROJECT_NAME}_node ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_node ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
target_compile_options(${PROJECT_NAME}_node PRIVATE ${FS_WARNINGS})

# Benchmark: redesign latency (reduce + design + verify + serialise) for chains; prints, never fails.
add_executable(redesign_bench bench/redesign_bench.cpp)
target_link_libraries(redesign_bench ${PROJECT_NAME}_core ${catkin_LIBRARIES})
target_compile_options(redesign_bench PRIVATE ${FS_WARNINGS})

install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
catkin_install_python(PROGRAMS scripts/failure_schedule DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS ${PROJECT_NAME}_node redesign_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Scenario specs live at the workspace root (CMAKE_SOURCE_DIR is the workspace's src/ under catkin_make).
  set(FORMATION_SUPERVISOR_SCENARIO_DIR "${CMAKE_SOURCE_DIR}/../scenarios")

  catkin_add_gtest(test_spec_reduction test/test_main.cpp test/test_spec_reduction.cpp)
  target_link_libraries(test_spec_reduction ${PROJECT_NAME}_core)
  target_compile_definitions(test_spec_reduction PRIVATE SCENARIO_DIR="${FORMATION_SUPERVISOR_SCENARIO_DIR}")
  target_compile_options(test_spec_reduction PRIVATE ${FS_WARNINGS})

  catkin_add_gtest(test_redesign test/test_main.cpp test/test_redesign.cpp)
  target_link_libraries(test_redesign ${PROJECT_NAME}_core)
  target_compile_definitions(test_redesign PRIVATE SCENARIO_DIR="${FORMATION_SUPERVISOR_SCENARIO_DIR}")
  target_compile_options(test_redesign PRIVATE ${FS_WARNINGS})

  catkin_add_gtest(test_supervisor test/test_main.cpp test/test_supervisor.cpp)
  target_link_libraries(test_supervisor ${PROJECT_NAME}_core)
  target_compile_options(test_supervisor PRIVATE ${FS_WARNINGS})

  # The runtime's side of a design switch with the supervisor's designs (formation_control's encoder, tracker and
  # DesignSwitch).
  catkin_add_gtest(test_design_switch test/test_main.cpp test/test_design_switch.cpp)
  target_link_libraries(test_design_switch ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  target_compile_definitions(test_design_switch PRIVATE SCENARIO_DIR="${FORMATION_SUPERVISOR_SCENARIO_DIR}")
  target_compile_options(test_design_switch PRIVATE ${FS_WARNINGS})

  # The driver's connection state reaches the supervisor (the real driver and emulator over TCP).
  add_rostest(test/rostest/supervisor_link.test DEPENDENCIES ${PROJECT_NAME}_node)

  # Drop-out system tests (test/formation_dropout.test at the workspace root, cases in test/dropout_cases.yaml):
  # the formation in amigobot_sim with the supervisor; dropout_checker fails, revives, kills and removes robots.
  set(FS_SYSTEM_TEST_DIR "${PROJECT_SOURCE_DIR}/../../test")
  find_package(rostest REQUIRED)
  if(EXISTS "${FS_SYSTEM_TEST_DIR}/formation_dropout.test")
    catkin_add_executable_with_gtest(dropout_checker test/system/dropout_checker.cpp EXCLUDE_FROM_ALL)
    target_link_libraries(dropout_checker ${catkin_LIBRARIES})
    add_dependencies(dropout_checker ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
    add_dependencies(tests dropout_checker)
    target_compile_options(dropout_checker PRIVATE ${FS_WARNINGS})
    # turn5 unless named; the kill case runs each controller as its own node (one can be killed).
    foreach(fs_case stall_revive remove_revive two_losses during_switch short_failure by_hand)
      add_rostest(${FS_SYSTEM_TEST_DIR}/formation_dropout.test ARGS case:=${fs_case} DEPENDENCIES dropout_checker)
    endforeach()
    add_rostest(${FS_SYSTEM_TEST_DIR}/formation_dropout.test ARGS case:=stall_revive mode:=centralized
                DEPENDENCIES dropout_checker)
    add_rostest(${FS_SYSTEM_TEST_DIR}/formation_dropout.test ARGS case:=kill_controller spawn_controllers:=false
                DEPENDENCIES dropout_checker)
    add_rostest(${FS_SYSTEM_TEST_DIR}/formation_dropout.test ARGS case:=down_to_one scenario:=wedge3
                DEPENDENCIES dropout_checker)
    add_rostest(${FS_SYSTEM_TEST_DIR}/formation_dropout.test ARGS case:=shape_switch scenario:=switch3
                DEPENDENCIES dropout_checker)
    add_rostest(${FS_SYSTEM_TEST_DIR}/formation_dropout.test ARGS case:=close_ranks on_loss:=close_ranks
                DEPENDENCIES dropout_checker)
    # Not registered: column_blocked (a robot stalled in another's lane); the safety layer does not take the follower
    # round it (docs/dropout.md, "Limits").
  endif()
endif()
