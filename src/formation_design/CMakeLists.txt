cmake_minimum_required(VERSION 3.10)
project(formation_design)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}
  DEPENDS EIGEN3 YAML_CPP
)

# GCC 12 reports false stringop-overflow/maybe-uninitialized warnings inside Eigen 3.4 templates.
set(FD_WARNINGS -Wall -Wextra -Werror -Wno-error=stringop-overflow)
include_directories(include)
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIR})

# The design file library: types, tracks, number formatting, writer, reader, atomic file writes.
add_library(${PROJECT_NAME}
  src/atomic_file.cpp
  src/command_resolution.cpp
  src/design_reader.cpp
  src/design_writer.cpp
  src/number_format.cpp
  src/sync.cpp
  src/track.cpp
  src/types.cpp
  src/yaml_text.cpp
)
target_link_libraries(${PROJECT_NAME} ${YAML_CPP_LIBRARIES})
target_compile_options(${PROJECT_NAME} PRIVATE ${FD_WARNINGS})

# design_file_dump DESIGN [--robot NAME]: what the C++ reader reads, as JSON (the Python reader is
# compared against it in formation_control's cross-package test).
add_executable(design_file_dump tools/design_file_dump.cpp)
target_link_libraries(design_file_dump ${PROJECT_NAME})
target_compile_options(design_file_dump PRIVATE ${FD_WARNINGS})

install(TARGETS ${PROJECT_NAME}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(TARGETS design_file_dump RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_${PROJECT_NAME} test/test_main.cpp test/test_command_resolution.cpp test/test_design_file.cpp test/test_number_format.cpp
    test/test_sync.cpp test/test_track.cpp)
  target_link_libraries(test_${PROJECT_NAME} ${PROJECT_NAME})
  target_compile_options(test_${PROJECT_NAME} PRIVATE ${FD_WARNINGS})
endif()
