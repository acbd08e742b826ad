cmake_minimum_required(VERSION 3.10)
project(formation_control)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs formation_design geometry_msgs message_generation nav_msgs nodelet pluginlib roscpp sensor_msgs std_msgs tf2 tf2_msgs tf2_ros
  topic_tools visualization_msgs)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_message_files(FILES DesignUpdate.msg FormationCommand.msg ObserverState.msg PlatoonState.msg)
add_service_files(FILES SwitchFormation.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  CATKIN_DEPENDS diagnostic_msgs formation_design geometry_msgs message_runtime nav_msgs nodelet pluginlib roscpp sensor_msgs std_msgs tf2
    tf2_msgs tf2_ros topic_tools visualization_msgs
  DEPENDS EIGEN3 YAML_CPP
)

# GCC 12 reports false stringop-overflow warnings in inlined Eigen 3.4 packet stores: not an error here.
set(FC_WARNINGS -Wall -Wextra -Werror -Wno-error=stringop-overflow)
include_directories(include ${catkin_INCLUDE_DIRS})
# SYSTEM: GCC 12 also reports false maybe-uninitialized warnings inside Eigen templates.
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIR})

# ROS-free core: design file, platoon functions, schedule geometry, observer controller, centralised law, the
# broadcast protocol (encoder and tracker), parameter rules, the wireless link model.
add_library(${PROJECT_NAME}_core
  src/core/broadcast_tracker.cpp
  src/core/design.cpp
  src/core/link_model.cpp
  src/core/observer_controller.cpp
  src/core/parameter_rules.cpp
  src/core/platoon_broadcast.cpp
  src/core/platoon_functions.cpp
  src/core/safety_layer.cpp
)
target_link_libraries(${PROJECT_NAME}_core ${formation_design_LIBRARIES} yaml-cpp)
target_compile_options(${PROJECT_NAME}_core PRIVATE ${FC_WARNINGS})

# Thin ROS shell: the six components, as nodelets (one library) and as nodes (one small main each).
add_library(${PROJECT_NAME}_ros
  src/ros/centralized_controller_ros.cpp
  src/ros/common.cpp
  src/ros/formation_sequencer.cpp
  src/ros/link_emulator.cpp
  src/ros/nodelets.cpp
  src/ros/observer_controller_ros.cpp
  src/ros/parameter_reader.cpp
  src/ros/platoon_broadcaster.cpp
  src/ros/safety_layer_ros.cpp
  src/ros/sync_port.cpp
)
target_link_libraries(${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_ros ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
target_compile_options(${PROJECT_NAME}_ros PRIVATE ${FC_WARNINGS})

set(FC_NODES centralized_controller formation_sequencer link_emulator observer_controller platoon_broadcaster spawn_controllers)
foreach(node ${FC_NODES})
  add_executable(${node} src/nodes/${node}_node.cpp)
  target_link_libraries(${node} ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
  add_dependencies(${node} ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
  target_compile_options(${node} PRIVATE ${FC_WARNINGS})
endforeach()

# Benchmark (prints figures, not a test): controller step cost per robot for N = 2 .. 50.
add_executable(bench_step_cost bench/bench_step_cost.cpp)
target_link_libraries(bench_step_cost ${PROJECT_NAME}_core)
target_compile_options(bench_step_cost PRIVATE ${FC_WARNINGS})

# Benchmark: from design text to a ready controller, per robot (scripts/bench.sh runs it on design_bench's designs).
add_executable(bench_design_load bench/bench_design_load.cpp)
target_link_libraries(bench_design_load ${PROJECT_NAME}_core)
target_compile_options(bench_design_load PRIVATE ${FC_WARNINGS})

# Benchmark nodelet: broadcast-to-cmd_vel latency inside one manager (bench/latency.launch).
add_library(${PROJECT_NAME}_bench bench/latency_probe.cpp)
target_link_libraries(${PROJECT_NAME}_bench ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_bench ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
target_compile_options(${PROJECT_NAME}_bench PRIVATE ${FC_WARNINGS})

install(TARGETS bench_design_load bench_step_cost centralized_controller ${PROJECT_NAME}_bench ${PROJECT_NAME}_core ${PROJECT_NAME}_ros formation_sequencer
  link_emulator observer_controller platoon_broadcaster spawn_controllers
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES bench/latency.launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/bench)
catkin_install_python(PROGRAMS bench/fleet_benchmark.py bench/link_benchmark.py bench/measure_rtf.py
  bench/perturbation_benchmark.py scripts/fleet_launch
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS bench/bench_system.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_${PROJECT_NAME}_core test/unit/test_broadcast.cpp test/unit/test_controller.cpp
                   test/unit/test_design.cpp test/unit/test_link_model.cpp test/unit/test_safety_layer.cpp)
  target_link_libraries(test_${PROJECT_NAME}_core ${PROJECT_NAME}_core)
  target_compile_definitions(test_${PROJECT_NAME}_core PRIVATE FIXTURE_DIR="${PROJECT_SOURCE_DIR}/test/fixtures")
  target_compile_options(test_${PROJECT_NAME}_core PRIVATE ${FC_WARNINGS})

  # Interface rostest of one controller (no simulator).
  add_rostest_gtest(test_controller_io test/rostest/controller_io.test test/rostest/test_controller_io.cpp)
  target_link_libraries(test_controller_io ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  add_dependencies(test_controller_io ${${PROJECT_NAME}_EXPORTED_TARGETS} observer_controller)
  target_compile_options(test_controller_io PRIVATE ${FC_WARNINGS})

  # Broadcasts that do not fit the design, to one observer controller and the centralised controller (no simulator).
  add_rostest_gtest(test_broadcast_mismatch test/rostest/broadcast_mismatch.test
                    test/rostest/test_broadcast_mismatch.cpp)
  target_link_libraries(test_broadcast_mismatch ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
  add_dependencies(test_broadcast_mismatch ${${PROJECT_NAME}_EXPORTED_TARGETS} observer_controller
                   centralized_controller)
  target_compile_options(test_broadcast_mismatch PRIVATE ${FC_WARNINGS})

  # The broadcaster's topic pose sources: newest pose, reordered, NaN and silent robots (no simulator).
  add_rostest_gtest(test_pose_sources test/rostest/pose_sources.test test/rostest/test_pose_sources.cpp)
  target_link_libraries(test_pose_sources ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
  add_dependencies(test_pose_sources ${${PROJECT_NAME}_EXPORTED_TARGETS} platoon_broadcaster)
  target_compile_options(test_pose_sources PRIVATE ${FC_WARNINGS})
  add_rostest(test/rostest/pose_sources.test ARGS source:=odometry_topic DEPENDENCIES test_pose_sources)

  # Parameters of a wrong type: every component refuses to start, naming the parameter.
  add_rostest_gtest(test_parameter_types test/rostest/parameter_types.test test/rostest/test_parameter_types.cpp)
  target_link_libraries(test_parameter_types ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
  add_dependencies(test_parameter_types ${${PROJECT_NAME}_EXPORTED_TARGETS} observer_controller)
  target_compile_options(test_parameter_types PRIVATE ${FC_WARNINGS})

  # The link emulator node on the wall clock: loss, delay, reordering, a declared type advertised at start.
  add_rostest_gtest(test_link_emulator test/rostest/link_emulator.test test/rostest/test_link_emulator.cpp)
  target_link_libraries(test_link_emulator ${catkin_LIBRARIES})
  add_dependencies(test_link_emulator ${${PROJECT_NAME}_EXPORTED_TARGETS} link_emulator)
  target_compile_options(test_link_emulator PRIVATE ${FC_WARNINGS})

  # The sonar safety layer in the simulator: a robot at a wall ahead at top speed (1.0 and 0.75 m/s), one reversing
  # at a wall, two head-on (test/rostest/safety_stop.test).
  if(EXISTS "${PROJECT_SOURCE_DIR}/../amigobot_sim/package.xml"
     AND EXISTS "${PROJECT_SOURCE_DIR}/../observer_design/src/cli/design_formation_main.cpp")
    catkin_add_executable_with_gtest(test_safety_stop test/rostest/test_safety_stop.cpp EXCLUDE_FROM_ALL)
    target_link_libraries(test_safety_stop ${catkin_LIBRARIES})
    add_dependencies(test_safety_stop ${${PROJECT_NAME}_EXPORTED_TARGETS} ${PROJECT_NAME}_ros)
    add_dependencies(tests test_safety_stop)
    target_compile_options(test_safety_stop PRIVATE ${FC_WARNINGS})
    add_rostest(test/rostest/safety_stop.test ARGS case:=wall speed:=1.0 DEPENDENCIES test_safety_stop)
    add_rostest(test/rostest/safety_stop.test ARGS case:=wall speed:=0.75 DEPENDENCIES test_safety_stop)
    add_rostest(test/rostest/safety_stop.test ARGS case:=headon speed:=0.75 DEPENDENCIES test_safety_stop)
    add_rostest(test/rostest/safety_stop.test ARGS case:=headon speed:=1.0 DEPENDENCIES test_safety_stop)
  endif()

  # System rostests of the workspace (test/ at the repository root, not a package): the formations in
  # amigobot_sim, designed at launch by observer_design's design_formation. Registered only when those
  # packages are in the workspace. amigobot_sim and amigobot_driver are deliberately no test_depend of
  # package.xml: both depend on formation_control (its ParameterReader), so a test_depend would make a cycle;
  # these tests only launch their nodes at run time (roslaunch finds them) and never find_package() them.
  set(FC_SYSTEM_TEST_DIR "${PROJECT_SOURCE_DIR}/../../test")
  if(EXISTS "${FC_SYSTEM_TEST_DIR}/formation.test" AND EXISTS "${PROJECT_SOURCE_DIR}/../amigobot_sim/package.xml"
     AND EXISTS "${PROJECT_SOURCE_DIR}/../observer_design/src/cli/design_formation_main.cpp")
    # The design file across packages: design_formation writes it, the runtime and the Python reader read it.
    catkin_add_gtest(test_design_readers test/system/test_design_readers.cpp)
    target_link_libraries(test_design_readers ${PROJECT_NAME}_core yaml-cpp)
    add_dependencies(test_design_readers design_formation design_file_dump)
    target_compile_definitions(test_design_readers PRIVATE
      SCENARIO_DIR="${PROJECT_SOURCE_DIR}/../../scenarios"
      DESIGN_FORMATION_BIN="$<TARGET_FILE:design_formation>"
      DESIGN_FILE_DUMP_BIN="$<TARGET_FILE:design_file_dump>"
      PYTHON_READER="${PROJECT_SOURCE_DIR}/../../scripts/design_file.py")
    target_compile_options(test_design_readers PRIVATE ${FC_WARNINGS})

    catkin_add_gtest(test_track_loop test/system/test_track_loop.cpp)
    target_link_libraries(test_track_loop ${PROJECT_NAME}_core)
    add_dependencies(test_track_loop design_formation)
    target_compile_definitions(test_track_loop PRIVATE DESIGN_FORMATION_BIN="$<TARGET_FILE:design_formation>")
    target_compile_options(test_track_loop PRIVATE ${FC_WARNINGS})

    # The checker node of those tests (judges from ground truth).
    catkin_add_executable_with_gtest(formation_checker test/system/formation_checker.cpp EXCLUDE_FROM_ALL)
    target_link_libraries(formation_checker ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
    add_dependencies(formation_checker ${${PROJECT_NAME}_EXPORTED_TARGETS})
    # EXCLUDE_FROM_ALL keeps it out of the plain build; `catkin_make tests` (what ctest runs after) must build it.
    add_dependencies(tests formation_checker)
    target_compile_options(formation_checker PRIVATE ${FC_WARNINGS})
    # Every spec of scenarios/ (the paper's published observers are not a formation), with the safety layer on.
    file(GLOB FC_SCENARIOS CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/../../scenarios" "${PROJECT_SOURCE_DIR}/../../scenarios/*.yaml")
    list(REMOVE_ITEM FC_SCENARIOS paper_section4_published_observers.yaml)
    foreach(spec_file ${FC_SCENARIOS})
      get_filename_component(spec ${spec_file} NAME_WE)
      foreach(mode centralized decentralized)
        # The room track also judges the observers from ground truth, while the safety layer intervenes too.
        set(fc_observer_args "")
        if(spec STREQUAL "room_track3" AND mode STREQUAL "decentralized")
          set(fc_observer_args max_observer_error:=0.02)
        endif()
        # The paper's example is not an AmigoBot (2 m/s, unconstrained accelerations, as the paper simulates it):
        # no robot's command path to model (docs/simulator.md, "Command model"). Every other spec runs with it.
        if(spec STREQUAL "paper_section4")
          set(fc_observer_args command_model:=ideal)
        endif()
        add_rostest(${FC_SYSTEM_TEST_DIR}/formation.test ARGS scenario:=${spec} mode:=${mode} ${fc_observer_args}
                    DEPENDENCIES formation_checker)
      endforeach()
    endforeach()
    # cross3 (a scenario, registered above with the layer): without the safety layer its outer robots, swapping
    # sides, must collide, which shows that the layer is what keeps them apart.
    add_rostest(${FC_SYSTEM_TEST_DIR}/formation.test ARGS scenario:=cross3 mode:=decentralized safety:=false
                expect_collision:=true DEPENDENCIES formation_checker)
    # Sync mode: two runs of a spec, one beside two busy loops, give the same ground truth to 1e-9.
    catkin_run_tests_target("python" "sync_determinism" "rosunit-test_sync_determinism.xml"
      COMMAND "/usr/bin/python3 ${FC_SYSTEM_TEST_DIR}/sync/test_sync_determinism.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/rosunit-test_sync_determinism.xml"
      DEPENDENCIES design_formation)
    add_rostest(${FC_SYSTEM_TEST_DIR}/formation_tf_noise.test DEPENDENCIES formation_checker)
    add_rostest(${FC_SYSTEM_TEST_DIR}/formation_stale.test DEPENDENCIES formation_checker)
    # Over a lossy wireless link (50 ms mean delay, 20 ms jitter, 10 % loss on /platoon/state and every cmd_vel):
    # converged within 1.5 x settle_time; a 1 s outage of the broadcast stops every robot within 0.5 s, and the
    # formation recovers (docs/link_emulator.md).
    # room_track3 with the link on the broadcast only: with the cmd_vel links too its corners peak at 0.045-0.054
    # (decentralized), above the tolerance in some runs (docs/link_emulator.md, "What is not met").
    foreach(mode centralized decentralized)
      add_rostest(${FC_SYSTEM_TEST_DIR}/formation_link.test ARGS scenario:=switch3 mode:=${mode}
                  DEPENDENCIES formation_checker link_emulator)
      add_rostest(${FC_SYSTEM_TEST_DIR}/formation_link.test ARGS scenario:=room_track3 mode:=${mode} link_cmd_vel:=false
                  DEPENDENCIES formation_checker link_emulator)
    endforeach()
    add_rostest(${FC_SYSTEM_TEST_DIR}/formation_link.test ARGS scenario:=wedge3 check:=outage outage_at:=40
                DEPENDENCIES formation_checker link_emulator)
    add_rostest(${FC_SYSTEM_TEST_DIR}/formation_kill.test DEPENDENCIES formation_checker)
    # fleet_launch's checks and the launch file it writes (roslaunch loads it; no robots).
    catkin_run_tests_target("python" "test_fleet_launch" "rosunit-test_fleet_launch.xml"
      COMMAND "/usr/bin/python3 ${PROJECT_SOURCE_DIR}/test/unit/test_fleet_launch.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/rosunit-test_fleet_launch.xml"
      DEPENDENCIES design_formation)
    # The stand-in fleet (test/fleet): `fleet_launch` with four amigobot_driver emulators over TCP, wall clock,
    # poses from a motion-capture stand-in or from the drivers' odometry through tf; then Ctrl-C.
    if(EXISTS "${PROJECT_SOURCE_DIR}/../amigobot_driver/package.xml")
      add_rostest(${FC_SYSTEM_TEST_DIR}/fleet/fleet.test ARGS pose_source:=pose_topic DEPENDENCIES formation_checker)
      add_rostest(${FC_SYSTEM_TEST_DIR}/fleet/fleet.test ARGS pose_source:=tf DEPENDENCIES formation_checker)
      add_rostest(${FC_SYSTEM_TEST_DIR}/fleet/fleet.test ARGS pose_source:=pose_topic mode:=centralized
                  DEPENDENCIES formation_checker)
      # Over an emulated wireless link (50 ms, 20 ms jitter, 10 % loss) on the broadcast and on every command.
      add_rostest(${FC_SYSTEM_TEST_DIR}/fleet/fleet.test ARGS variant:=link mode:=centralized
                  DEPENDENCIES formation_checker)
      # What the robots execute: one spec in the simulator's command model and on the stand-in fleet, with and
      # without the driver's remainder carrying; turn5 and switch3 on the fleet, one driver connecting late.
      catkin_run_tests_target("python" "command_path" "rosunit-test_command_path.xml"
        COMMAND "/usr/bin/python3 ${FC_SYSTEM_TEST_DIR}/fleet/test_command_path.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/rosunit-test_command_path.xml"
        DEPENDENCIES formation_checker design_formation)
      # The commands of docs/deployment.md, read from the page, against emulated robots.
      catkin_run_tests_target("python" "deployment_commands" "rosunit-test_deployment_commands.xml"
        COMMAND "/usr/bin/python3 ${FC_SYSTEM_TEST_DIR}/fleet/test_deployment_commands.py --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/rosunit-test_deployment_commands.xml"
        DEPENDENCIES formation_checker)
      # The same fleet with every robot on its own machine: network namespaces joined by veth links to a bridge,
      # an sshd in each, roslaunch <machine> tags (needs root; test/fleet/netns_fleet.py).
      catkin_run_tests_target("netns" "fleet_netns" "fleet_netns.xml"
        COMMAND "/usr/bin/python3 ${FC_SYSTEM_TEST_DIR}/fleet/netns_fleet.py --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/fleet_netns.xml"
        DEPENDENCIES formation_checker)
    endif()
  else()
    message(STATUS "${PROJECT_NAME}: system rostests skipped (need amigobot_sim and observer_design's design_formation)")
  endif()
endif()
