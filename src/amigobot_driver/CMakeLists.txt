cmake_minimum_required(VERSION 3.10)
project(amigobot_driver)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs geometry_msgs nav_msgs nodelet pluginlib roscpp sensor_msgs std_msgs std_srvs tf2 tf2_ros)
find_package(Threads REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core
  CATKIN_DEPENDS diagnostic_msgs geometry_msgs nav_msgs nodelet pluginlib roscpp sensor_msgs std_msgs std_srvs tf2
                 tf2_ros
)

set(AMIGOBOT_WARNINGS -Wall -Wextra -Werror)
include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core: codec, parser, SIP/CONFIG, odometry, transports, session, client, emulator.
set(AMIGOBOT_CODEC_SOURCES src/packet_parser.cpp src/protocol.cpp src/robot_params.cpp src/sip.cpp)
add_library(${PROJECT_NAME}_core
  src/byte_stream.cpp src/emulator.cpp src/packet_parser.cpp src/protocol.cpp src/robot_client.cpp
  src/robot_params.cpp src/session.cpp src/sip.cpp)
target_compile_options(${PROJECT_NAME}_core PRIVATE ${AMIGOBOT_WARNINGS})
target_link_libraries(${PROJECT_NAME}_core PUBLIC Threads::Threads)

add_executable(amigobot_emulator src/emulator_main.cpp)
target_compile_options(amigobot_emulator PRIVATE ${AMIGOBOT_WARNINGS})
target_link_libraries(amigobot_emulator ${PROJECT_NAME}_core)

install(TARGETS ${PROJECT_NAME}_core amigobot_emulator
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_amigobot_codec test/gtest_main.cpp test/test_protocol.cpp test/test_parser.cpp test/test_sip.cpp)
  target_compile_options(test_amigobot_codec PRIVATE ${AMIGOBOT_WARNINGS})
  target_link_libraries(test_amigobot_codec ${PROJECT_NAME}_core)

  catkin_add_gtest(test_amigobot_link test/gtest_main.cpp test/test_link.cpp TIMEOUT 120)
  target_compile_options(test_amigobot_link PRIVATE ${AMIGOBOT_WARNINGS})
  target_link_libraries(test_amigobot_link ${PROJECT_NAME}_core)
endif()
