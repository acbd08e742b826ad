cmake_minimum_required(VERSION 3.10)
project(observer_design)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(LAPACK REQUIRED)
find_package(BLAS REQUIRED)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_numerics
  DEPENDS EIGEN3
)

# Control numerics (SLICOT/Eigen/Ceres): library observer_design_numerics and its tests.
include(cmake/numerics.cmake)
get_target_property(OBSERVER_DESIGN_NUMERICS_SOURCES ${PROJECT_NAME}_numerics SOURCES)
if(NOT OBSERVER_DESIGN_NUMERICS_SOURCES)
  # Until the numerics part lists its sources, give its target an empty translation unit so the package
  # still configures (CMake rejects a library without sources).
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/numerics_placeholder.cpp "// placeholder\n")
  target_sources(${PROJECT_NAME}_numerics PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/numerics_placeholder.cpp)
endif()

# Spec parsing, model building, design file I/O (ROS-free).
add_library(${PROJECT_NAME}_core
  src/core/design_file.cpp
  src/core/model.cpp
  src/core/spec.cpp
  src/core/yaml_reader.cpp
)
target_include_directories(${PROJECT_NAME}_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(${PROJECT_NAME}_core PRIVATE ${YAML_CPP_LIBRARIES})
target_compile_options(${PROJECT_NAME}_core PRIVATE -Wall -Wextra -Werror)

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_numerics
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Scenario specs live at the workspace root (CMAKE_SOURCE_DIR is the workspace's src/ under catkin_make).
  set(OBSERVER_DESIGN_SCENARIO_DIR "${CMAKE_SOURCE_DIR}/../scenarios")

  catkin_add_gtest(test_spec test/test_spec.cpp)
  target_link_libraries(test_spec ${PROJECT_NAME}_core)
  target_compile_definitions(test_spec PRIVATE SCENARIO_DIR="${OBSERVER_DESIGN_SCENARIO_DIR}")
  target_compile_options(test_spec PRIVATE -Wall -Wextra -Werror)

  catkin_add_gtest(test_model test/test_model.cpp)
  target_link_libraries(test_model ${PROJECT_NAME}_core)
  target_compile_definitions(test_model PRIVATE SCENARIO_DIR="${OBSERVER_DESIGN_SCENARIO_DIR}")
  target_compile_options(test_model PRIVATE -Wall -Wextra -Werror)

  catkin_add_gtest(test_design_file test/test_design_file.cpp)
  target_link_libraries(test_design_file ${PROJECT_NAME}_core)
  target_compile_options(test_design_file PRIVATE -Wall -Wextra -Werror)
endif()
