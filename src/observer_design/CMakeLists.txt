cmake_minimum_required(VERSION 3.10)
project(observer_design)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(LAPACK REQUIRED)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES observer_design_core
  DEPENDS EIGEN3
)

include(cmake/numerics.cmake)

add_library(observer_design_core
  ${OBSERVER_DESIGN_NUMERICS_SOURCES}
)
target_include_directories(observer_design_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(observer_design_core PUBLIC Ceres::ceres yaml-cpp ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} gfortran)
target_compile_options(observer_design_core PRIVATE -Wall -Wextra -Werror)

install(TARGETS observer_design_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(test_name ${OBSERVER_DESIGN_NUMERICS_TESTS})
    catkin_add_gtest(${test_name} test/${test_name}.cpp)
    target_link_libraries(${test_name} observer_design_core)
  endforeach()
endif()
