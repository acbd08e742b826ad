cmake_minimum_required(VERSION 3.10)
project(formation_supervisor)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS formation_design observer_design)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS formation_design observer_design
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

# Benchmark: redesign latency (reduce + design + verify + serialise) for chains; prints, never fails.
add_executable(redesign_bench bench/redesign_bench.cpp)
target_link_libraries(redesign_bench ${PROJECT_NAME}_core)
target_compile_options(redesign_bench PRIVATE ${FS_WARNINGS})

install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(TARGETS redesign_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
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
endif()
