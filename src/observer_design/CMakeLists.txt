cmake_minimum_required(VERSION 3.10)
project(observer_design)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS formation_design)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_numerics
  CATKIN_DEPENDS formation_design
  DEPENDS EIGEN3
)

# Control numerics (SLICOT/Eigen/Ceres): library observer_design_numerics and its tests.
include(cmake/numerics.cmake)

# Spec parsing, model building, design pipeline, given-observer check, report, design file I/O, CLI logic.
add_library(${PROJECT_NAME}_core
  src/core/cli.cpp
  src/core/given_check.cpp
  src/core/model.cpp
  src/core/pipeline.cpp
  src/core/report.cpp
  src/core/spec.cpp
  src/core/yaml_reader.cpp
)
# formation_design's headers (catkin_INCLUDE_DIRS) are part of the core's interface inside this package.
include_directories(${catkin_INCLUDE_DIRS})
target_include_directories(${PROJECT_NAME}_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(${PROJECT_NAME}_core PUBLIC ${PROJECT_NAME}_numerics ${formation_design_LIBRARIES} PRIVATE ${YAML_CPP_LIBRARIES})
target_compile_options(${PROJECT_NAME}_core PRIVATE -Wall -Wextra -Werror)

# The CLI; in devel space rosrun finds it in devel/lib/observer_design.
add_executable(design_formation src/cli/design_formation_main.cpp)
target_link_libraries(design_formation ${PROJECT_NAME}_core)
target_compile_options(design_formation PRIVATE -Wall -Wextra -Werror)

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_numerics
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
# Benchmark: prints the time per stage for chains of N robots (never fails on time).
add_executable(design_bench bench/design_bench.cpp)
target_link_libraries(design_bench ${PROJECT_NAME}_core)
target_compile_options(design_bench PRIVATE -Wall -Wextra -Werror)

install(TARGETS design_bench design_formation RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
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

  catkin_add_gtest(test_pipeline test/test_pipeline.cpp)
  target_link_libraries(test_pipeline ${PROJECT_NAME}_core)
  target_compile_definitions(test_pipeline PRIVATE SCENARIO_DIR="${OBSERVER_DESIGN_SCENARIO_DIR}")
  target_compile_options(test_pipeline PRIVATE -Wall -Wextra -Werror)

  # Runs the real binary.
  catkin_add_gtest(test_cli test/test_cli.cpp)
  target_link_libraries(test_cli ${PROJECT_NAME}_core)
  add_dependencies(test_cli design_formation)
  target_compile_definitions(test_cli PRIVATE SCENARIO_DIR="${OBSERVER_DESIGN_SCENARIO_DIR}"
                                              DESIGN_FORMATION_BIN="$<TARGET_FILE:design_formation>")
  target_compile_options(test_cli PRIVATE -Wall -Wextra -Werror)
endif()
