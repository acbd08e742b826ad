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
  LIBRARIES observer_design_core observer_design_numerics
  DEPENDS EIGEN3
)

# Control numerics (SLICOT/Eigen/Ceres): library observer_design_numerics and its tests.
include(cmake/numerics.cmake)

# Spec parsing, model building, design pipeline, design file I/O, report: library observer_design_core,
# the design_formation CLI, design_bench, and their tests are defined below.

install(TARGETS observer_design_numerics
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
