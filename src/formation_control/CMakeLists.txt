cmake_minimum_required(VERSION 3.10)
project(formation_control)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs geometry_msgs message_generation nav_msgs nodelet pluginlib roscpp std_msgs tf2 tf2_ros)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_message_files(FILES FormationCommand.msg ObserverState.msg PlatoonState.msg)
add_service_files(FILES SwitchFormation.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS diagnostic_msgs geometry_msgs message_runtime nav_msgs nodelet pluginlib roscpp std_msgs tf2 tf2_ros
  DEPENDS EIGEN3 YAML_CPP
)

# GCC 12 reports false stringop-overflow warnings in inlined Eigen 3.4 packet stores: not an error here.
set(FC_WARNINGS -Wall -Wextra -Werror -Wno-error=stringop-overflow)
include_directories(include ${catkin_INCLUDE_DIRS})
# SYSTEM: GCC 12 also reports false maybe-uninitialized warnings inside Eigen templates.
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIR})

# ROS-free core: design file, platoon functions, schedule geometry, observer controller, centralised law.
add_library(${PROJECT_NAME}_core
  src/core/design.cpp
  src/core/observer_controller.cpp
  src/core/platoon_functions.cpp
)
target_link_libraries(${PROJECT_NAME}_core yaml-cpp)
target_compile_options(${PROJECT_NAME}_core PRIVATE ${FC_WARNINGS})

install(TARGETS ${PROJECT_NAME}_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_${PROJECT_NAME}_core test/unit/test_controller.cpp test/unit/test_design.cpp)
  target_link_libraries(test_${PROJECT_NAME}_core ${PROJECT_NAME}_core)
  target_compile_definitions(test_${PROJECT_NAME}_core PRIVATE FIXTURE_DIR="${PROJECT_SOURCE_DIR}/test/fixtures")
  target_compile_options(test_${PROJECT_NAME}_core PRIVATE ${FC_WARNINGS})
endif()
