cmake_minimum_required(VERSION 3.10)
project(amigobot_driver)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs formation_control formation_design geometry_msgs nav_msgs nodelet pluginlib roscpp sensor_msgs
  std_msgs std_srvs tf2 tf2_ros)
find_package(Threads REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  CATKIN_DEPENDS diagnostic_msgs formation_control formation_design geometry_msgs nav_msgs nodelet pluginlib roscpp
                 sensor_msgs std_msgs std_srvs tf2 tf2_ros
)

set(AMIGOBOT_WARNINGS -Wall -Wextra -Werror)
include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core: codec, parser, SIP/CONFIG, odometry, transports, session, client, emulator.
set(AMIGOBOT_CODEC_SOURCES src/packet_parser.cpp src/protocol.cpp src/robot_params.cpp src/sip.cpp)
add_library(${PROJECT_NAME}_core
  src/byte_stream.cpp src/emulator.cpp src/packet_parser.cpp src/protocol.cpp src/robot_client.cpp
  src/robot_params.cpp src/session.cpp src/sip.cpp)
target_compile_options(${PROJECT_NAME}_core PRIVATE ${AMIGOBOT_WARNINGS})
# formation_design: the command resolution (remainder carrying) shared with the simulator's command model.
target_link_libraries(${PROJECT_NAME}_core PUBLIC ${formation_design_LIBRARIES} Threads::Threads)

add_executable(amigobot_emulator src/emulator_main.cpp)
target_compile_options(amigobot_emulator PRIVATE ${AMIGOBOT_WARNINGS})
target_link_libraries(amigobot_emulator ${PROJECT_NAME}_core)

# Thin ROS shell: the Driver class, as a nodelet (amigobot_driver/Driver) and as a node. Parameters are read with
# formation_control's ParameterReader (the one reader of every shell; a robot's machine has formation_control).
add_library(${PROJECT_NAME}_ros src/ros/driver.cpp src/ros/driver_nodelet.cpp)
target_compile_options(${PROJECT_NAME}_ros PRIVATE ${AMIGOBOT_WARNINGS})
target_link_libraries(${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_ros ${catkin_EXPORTED_TARGETS})

add_executable(${PROJECT_NAME}_node src/ros/driver_node.cpp)
target_compile_options(${PROJECT_NAME}_node PRIVATE ${AMIGOBOT_WARNINGS})
target_link_libraries(${PROJECT_NAME}_node ${PROJECT_NAME}_ros ${catkin_LIBRARIES})

# Benchmarks: print numbers, never fail (bench/, launch/benchmark.launch).
add_executable(${PROJECT_NAME}_benchmark bench/benchmark_core.cpp)
target_compile_options(${PROJECT_NAME}_benchmark PRIVATE ${AMIGOBOT_WARNINGS})
target_link_libraries(${PROJECT_NAME}_benchmark ${PROJECT_NAME}_core)
add_executable(${PROJECT_NAME}_ros_benchmark bench/benchmark_ros.cpp)
target_compile_options(${PROJECT_NAME}_ros_benchmark PRIVATE ${AMIGOBOT_WARNINGS})
target_link_libraries(${PROJECT_NAME}_ros_benchmark ${PROJECT_NAME}_core ${catkin_LIBRARIES})

install(TARGETS ${PROJECT_NAME}_benchmark ${PROJECT_NAME}_core ${PROJECT_NAME}_node ${PROJECT_NAME}_ros
  ${PROJECT_NAME}_ros_benchmark amigobot_emulator
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
catkin_install_python(PROGRAMS scripts/emulator_state_bridge DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_amigobot_codec test/gtest_main.cpp test/test_protocol.cpp test/test_parser.cpp test/test_sip.cpp)
  target_compile_options(test_amigobot_codec PRIVATE ${AMIGOBOT_WARNINGS})
  target_link_libraries(test_amigobot_codec ${PROJECT_NAME}_core)

  catkin_add_gtest(test_amigobot_link test/gtest_main.cpp test/test_link.cpp)
  target_compile_options(test_amigobot_link PRIVATE ${AMIGOBOT_WARNINGS})
  target_link_libraries(test_amigobot_link ${PROJECT_NAME}_core)

  # Driver node + in-process emulator on a pty: cmd_vel, odometry over a 5 m drive, watchdog, sonar, services.
  add_rostest_gtest(test_driver_emulator test/rostest/driver_emulator.test test/gtest_main_ros.cpp
    test/rostest/test_driver_emulator.cpp)
  target_compile_options(test_driver_emulator PRIVATE ${AMIGOBOT_WARNINGS})
  target_link_libraries(test_driver_emulator ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  add_dependencies(test_driver_emulator ${PROJECT_NAME}_node)
  # The nodelet form of the same class.
  add_rostest_gtest(test_driver_nodelet test/rostest/driver_nodelet.test test/gtest_main_ros.cpp
    test/rostest/test_driver_nodelet.cpp)
  target_compile_options(test_driver_nodelet PRIVATE ${AMIGOBOT_WARNINGS})
  target_link_libraries(test_driver_nodelet ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  add_dependencies(test_driver_nodelet ${PROJECT_NAME}_ros)
  # Bad parameters: the node refuses to start and never opens the port.
  add_rostest_gtest(test_driver_bad_params test/rostest/driver_bad_params.test test/gtest_main_ros.cpp
    test/rostest/test_driver_bad_params.cpp)
  target_compile_options(test_driver_bad_params PRIVATE ${AMIGOBOT_WARNINGS})
  target_link_libraries(test_driver_bad_params ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  add_dependencies(test_driver_bad_params ${PROJECT_NAME}_node)
  target_compile_definitions(test_driver_bad_params PRIVATE DRIVER_NODE_BIN="$<TARGET_FILE:${PROJECT_NAME}_node>")

  # libFuzzer target for the parser, built with clang when it and the libFuzzer runtime are available
  # (test/fuzz/README.md); test_fuzz_parser runs it for ~10 s on the seed corpus, or reports SKIPPED.
  find_program(AMIGOBOT_CLANGXX clang++)
  set(AMIGOBOT_FUZZER "")
  if(AMIGOBOT_CLANGXX)
    set(probe_source ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp)
    file(WRITE ${probe_source} "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
    execute_process(
      COMMAND ${AMIGOBOT_CLANGXX} -fsanitize=fuzzer,address ${probe_source} -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
      RESULT_VARIABLE probe_result OUTPUT_QUIET ERROR_QUIET)
    if(probe_result EQUAL 0)
      set(AMIGOBOT_FUZZER ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_LIB_DESTINATION}/fuzz_packet_parser)
      set(fuzz_sources test/fuzz/fuzz_packet_parser.cpp ${AMIGOBOT_CODEC_SOURCES})
      add_custom_command(OUTPUT ${AMIGOBOT_FUZZER}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_LIB_DESTINATION}
        COMMAND ${AMIGOBOT_CLANGXX} -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined
                -fno-sanitize-recover=undefined -I${CMAKE_CURRENT_SOURCE_DIR}/include ${fuzz_sources} -o ${AMIGOBOT_FUZZER}
        DEPENDS ${fuzz_sources} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
        COMMENT "Building libFuzzer target fuzz_packet_parser with clang")
      add_custom_target(fuzz_packet_parser DEPENDS ${AMIGOBOT_FUZZER})
      add_dependencies(tests fuzz_packet_parser)
    else()
      message(STATUS "${PROJECT_NAME}: clang++ cannot link -fsanitize=fuzzer (install libclang-rt-14-dev); "
                     "skipping the fuzz target")
    endif()
  else()
    message(STATUS "${PROJECT_NAME}: no clang++; skipping the fuzz target")
  endif()
  catkin_add_gtest(test_fuzz_parser test/gtest_main.cpp test/test_fuzz_parser.cpp)
  target_compile_options(test_fuzz_parser PRIVATE ${AMIGOBOT_WARNINGS})
  target_compile_definitions(test_fuzz_parser PRIVATE AMIGOBOT_FUZZER_BINARY="${AMIGOBOT_FUZZER}"
                                                      AMIGOBOT_FUZZ_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/fuzz_corpus")
endif()
