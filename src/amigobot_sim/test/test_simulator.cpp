// Simulator behaviour: collisions, watchdog, bad commands, odometry noise, determinism, sonar timing, specs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amigobot_sim/scenario.h"
#include "amigobot_sim/simulator.h"
#include "amigobot_sim/world.h"

using namespace amigobot_sim;

namespace
{
SimulatorConfig quietConfig()
{
  SimulatorConfig config;
  config.odometry_noise.enabled = false;
  config.sonar.rate = 0.0;
  return config;
}

double distance(const Pose2D& a, const Pose2D& b)
{
  return std::hypot(a.x - b.x, a.y - b.y);
}

void drive(Simulator& sim, size_t robot, double v, double w, double seconds)
{
  const int steps = static_cast<int>(std::lround(seconds / sim.config().step));
  for (int k = 0; k < steps; ++k)
  {
    sim.setCommand(robot, v, w);
    sim.step();
  }
}
}  // namespace

TEST(Collisions, HeadOnRobotsStopAndAreCountedOnce)
{
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}, {"b", {1.0, 0.0, M_PI}}});
  for (int k = 0; k < 500; ++k)  // 5 s of both pushing toward each other
  {
    sim.setCommand(0, 0.3, 0.0);
    sim.setCommand(1, 0.3, 0.0);
    sim.step();
  }
  const double gap = distance(sim.state(0).ground_truth, sim.state(1).ground_truth);
  EXPECT_GE(gap, 2 * AMIGOBOT_RADIUS);
  EXPECT_LT(gap, 2 * AMIGOBOT_RADIUS + 0.01);  // stopped within one step's travel of contact
  EXPECT_EQ(sim.collisionCount(), 1u);
  EXPECT_EQ(sim.state(0).collisions, 1u);
  EXPECT_EQ(sim.state(1).collisions, 1u);
  EXPECT_TRUE(sim.state(0).in_contact);
  EXPECT_DOUBLE_EQ(sim.state(0).v, 0.0);
  // Backing off ends the contact; driving in again is a second event.
  drive(sim, 0, -0.3, 0.0, 1.0);
  EXPECT_FALSE(sim.state(0).in_contact);
  for (int k = 0; k < 300; ++k)
  {
    sim.setCommand(0, 0.3, 0.0);
    sim.setCommand(1, 0.0, 0.0);
    sim.step();
  }
  EXPECT_EQ(sim.collisionCount(), 2u);
  ASSERT_FALSE(sim.state(1).collisions == 0u);
}

TEST(Collisions, RobotStopsAtAWall)
{
  auto world = std::make_shared<World>(World::fromShapes({{2.05, -5.0, 2.05, 5.0, 0.1}}, {}, 0.01, 0.5));
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}}, world);
  drive(sim, 0, 0.5, 0.0, 8.0);
  const double front = sim.state(0).ground_truth.x + AMIGOBOT_RADIUS;
  EXPECT_LE(front, 2.0);
  EXPECT_GT(front, 2.0 - 0.011);
  EXPECT_EQ(sim.collisionCount(), 1u);
  ASSERT_EQ(sim.state(0).collisions, 1u);
  EXPECT_DOUBLE_EQ(sim.state(0).v, 0.0);
  // It can still turn away and leave.
  drive(sim, 0, 0.0, 1.0, M_PI);
  drive(sim, 0, 0.5, 0.0, 2.0);
  EXPECT_LT(sim.state(0).ground_truth.x, 1.5);
  EXPECT_EQ(sim.collisionCount(), 1u);
}

TEST(Clearance, ClosestApproachToAWallIsTracked)
{
  // Wall face at x = 2.0; the robot stops 0.3 m short of it (surface), so the closest approach is 0.3 m capped at
  // WALL_CLEARANCE_REACH, then 0.12 m after creeping closer.
  auto world = std::make_shared<World>(World::fromShapes({{2.05, -5.0, 2.05, 5.0, 0.1}}, {}, 0.01, 0.5));
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}}, world);
  EXPECT_EQ(sim.state(0).closest_wall, std::numeric_limits<double>::infinity());
  sim.step();
  EXPECT_NEAR(sim.state(0).closest_wall, WALL_CLEARANCE_REACH, 1e-9);  // 1.82 m away: beyond the reach
  const double target_x = 2.0 - AMIGOBOT_RADIUS - 0.12;
  for (int k = 0; k < 4000 && sim.state(0).ground_truth.x < target_x; ++k)
  {
    sim.setCommand(0, 0.2, 0.0);
    sim.step();
  }
  drive(sim, 0, 0.0, 0.0, 2.0);
  const double surface = 2.0 - (sim.state(0).ground_truth.x + AMIGOBOT_RADIUS);
  EXPECT_NEAR(sim.state(0).closest_wall, surface, 0.011);  // the grid's 1 cm cells
  EXPECT_LT(sim.state(0).closest_wall, 0.125);
  EXPECT_EQ(sim.collisionCount(), 0u);
  // Empty world: nothing to approach.
  Simulator open_plane(quietConfig(), {{"a", {0.0, 0.0, 0.0}}});
  drive(open_plane, 0, 0.5, 0.0, 1.0);
  EXPECT_EQ(open_plane.state(0).closest_wall, std::numeric_limits<double>::infinity());
}

TEST(Watchdog, StaleCommandStopsTheRobot)
{
  SimulatorConfig config = quietConfig();
  Simulator sim(config, {{"a", {}}});
  sim.setCommand(0, 0.5, 0.3);
  sim.runUntil(3.0);
  EXPECT_EQ(sim.state(0).v, 0.0);
  EXPECT_EQ(sim.state(0).omega, 0.0);
  EXPECT_TRUE(sim.state(0).watchdog_stopped);
  EXPECT_EQ(sim.state(0).watchdog_stops, 1u);
  // Accelerates for 0.51 s (the command is fresh up to and including t = 0.5) to 0.153 m/s, then brakes: about
  // 0.078 m.
  const double travelled = std::hypot(sim.state(0).ground_truth.x, sim.state(0).ground_truth.y);
  EXPECT_NEAR(travelled, 0.078, 0.003);
  // A fresh command moves it again.
  drive(sim, 0, 0.2, 0.0, 1.0);
  EXPECT_GT(sim.state(0).v, 0.19);
  EXPECT_FALSE(sim.state(0).watchdog_stopped);
}

TEST(Commands, NonFiniteCommandIsRejectedAndStops)
{
  Simulator sim(quietConfig(), {{"a", {}}});
  drive(sim, 0, 0.5, 0.0, 2.0);
  ASSERT_GT(sim.state(0).v, 0.49);
  EXPECT_FALSE(sim.setCommand(0, std::numeric_limits<double>::quiet_NaN(), 0.0));
  EXPECT_FALSE(sim.setCommand(0, 0.1, std::numeric_limits<double>::infinity()));
  EXPECT_EQ(sim.state(0).rejected_commands, 2u);
  for (int k = 0; k < 200; ++k)
  {
    sim.step();
  }
  EXPECT_EQ(sim.state(0).v, 0.0);
  EXPECT_TRUE(std::isfinite(sim.state(0).ground_truth.x));
}

TEST(Motors, DisabledMotorsDoNotMove)
{
  Simulator sim(quietConfig(), {{"a", {}}});
  sim.setMotorsEnabled(0, false);
  drive(sim, 0, 0.5, 0.5, 1.0);
  EXPECT_EQ(sim.state(0).ground_truth.x, 0.0);
  sim.setMotorsEnabled(0, true);
  drive(sim, 0, 0.5, 0.0, 1.0);
  EXPECT_GT(sim.state(0).ground_truth.x, 0.1);
}

TEST(Odometry, ExactWithoutNoiseAndAgreesWithMapToOdom)
{
  const Pose2D start{1.0, 2.0, 0.5};
  Simulator sim(quietConfig(), {{"a", start}});
  drive(sim, 0, 0.4, 0.3, 5.0);
  drive(sim, 0, -0.2, -0.8, 2.0);
  const Pose2D via_odom = compose(start, sim.odometryPose(0));
  EXPECT_NEAR(via_odom.x, sim.state(0).ground_truth.x, 1e-12);
  EXPECT_NEAR(via_odom.y, sim.state(0).ground_truth.y, 1e-12);
  EXPECT_NEAR(via_odom.theta, sim.state(0).ground_truth.theta, 1e-12);
}

TEST(Odometry, StillRobotDoesNotDrift)
{
  SimulatorConfig config = quietConfig();
  config.odometry_noise.enabled = true;
  Simulator sim(config, {{"a", {}}});
  sim.runUntil(10.0);
  EXPECT_EQ(sim.odometryPose(0).x, 0.0);
  EXPECT_EQ(sim.odometryPose(0).y, 0.0);
  EXPECT_EQ(sim.odometryPose(0).theta, 0.0);
}

TEST(Odometry, ErrorGrowsWithDistanceAsConfigured)
{
  SimulatorConfig config = quietConfig();
  config.odometry_noise.enabled = true;
  config.limits.max_linear_acceleration = 1e9;
  std::vector<RobotSpec> robots;
  const int count = 400;
  for (int i = 0; i < count; ++i)
  {
    robots.push_back({"r" + std::to_string(i), {0.0, 1.0 * i, 0.0}});  // 1 m apart: no contacts
  }
  Simulator sim(config, robots);
  for (int k = 0; k < 200; ++k)  // 2 s at 0.5 m/s: 1 m each
  {
    for (int i = 0; i < count; ++i)
    {
      sim.setCommand(i, 0.5, 0.0);
    }
    sim.step();
  }
  double sum_sq_distance = 0.0;
  double sum_sq_heading = 0.0;
  for (int i = 0; i < count; ++i)
  {
    ASSERT_NEAR(sim.state(i).ground_truth.x, 1.0, 1e-9);
    sum_sq_distance += std::pow(sim.odometryPose(i).x - 1.0, 2);
    sum_sq_heading += std::pow(sim.odometryPose(i).theta, 2);
  }
  const auto& n = config.odometry_noise;
  const double expected_distance =
      std::sqrt(n.linear_variance_per_meter * 1.0 + std::pow(n.linear_scale_error_std, 2));  // 1.12 cm
  const double expected_heading = std::sqrt(n.angular_variance_per_meter * 1.0);             // 0.99 deg
  EXPECT_NEAR(std::sqrt(sum_sq_distance / count), expected_distance, 0.15 * expected_distance);
  EXPECT_NEAR(std::sqrt(sum_sq_heading / count), expected_heading, 0.15 * expected_heading);
}

TEST(Determinism, SameSeedSameRunBitForBit)
{
  auto run = [](uint64_t seed) {
    SimulatorConfig config;
    config.seed = seed;
    config.sonar.range_noise_std = 0.01;
    auto world = std::make_shared<World>(World::fromShapes({}, {{1.0, 1.0, 0.5, 0.5, 0.3}}, 0.02, 3.0));
    Simulator sim(config, {{"a", {0, 0, 0}}, {"b", {-1, 0.5, 1.0}}, {"c", {0.5, -1, 2.0}}}, world);
    std::vector<double> trace;
    for (int k = 0; k < 1500; ++k)
    {
      for (size_t i = 0; i < 3; ++i)
      {
        sim.setCommand(i, 0.3 + 0.1 * std::sin(0.01 * k + i), 0.5 * std::cos(0.013 * k * (i + 1)));
      }
      sim.step();
      for (size_t i = 0; i < 3; ++i)
      {
        trace.push_back(sim.state(i).ground_truth.x);
        trace.push_back(sim.odometryPose(i).x);
        trace.push_back(sim.odometryPose(i).theta);
      }
      for (const auto& reading : sim.lastSonarReadings())
      {
        trace.push_back(reading.range);
      }
    }
    trace.push_back(static_cast<double>(sim.collisionCount()));
    return trace;
  };
  const auto first = run(42);
  const auto second = run(42);
  const auto other = run(43);
  ASSERT_EQ(first.size(), second.size());
  EXPECT_TRUE(first == second);  // exact equality, element by element
  EXPECT_FALSE(first == other);
}

TEST(Sonar, SequentialFiringOrderAndRate)
{
  SimulatorConfig config = quietConfig();
  config.sonar.rate = 10.0;
  config.sonar.sequential = true;
  config.sonar.firing_order = {{0, 1, 2, 3, 4, 5, 6, 7}};
  Simulator sim(config, {{"a", {}}, {"b", {3.0, 0.0, 0.0}}});
  std::vector<SonarReading> all;
  while (sim.time() < 0.99 - 1e-9)  // steps ending at 0.01 .. 0.99 s: slots 0..79
  {
    sim.step();
    all.insert(all.end(), sim.lastSonarReadings().begin(), sim.lastSonarReadings().end());
  }
  ASSERT_EQ(all.size(), 2u * 80u);  // 10 Hz x 8 transducers x 2 robots
  for (size_t i = 0; i < all.size(); i += 2)
  {
    const size_t slot = i / 2;
    EXPECT_EQ(all[i].robot, 0u);
    EXPECT_EQ(all[i].transducer, static_cast<int>(slot % 8));
    // Slot j is due at j / 80 s and reported at the first step ending at or after it.
    EXPECT_GE(all[i].stamp + 1e-9, slot / 80.0);
    EXPECT_LT(all[i].stamp, slot / 80.0 + config.step + 1e-9);
  }
}

TEST(Sonar, DisabledWhenRateIsZero)
{
  Simulator sim(quietConfig(), {{"a", {}}});
  sim.runUntil(1.0);
  EXPECT_TRUE(sim.lastSonarReadings().empty());
}

TEST(Services, SetPoseAndReset)
{
  const Pose2D start{1.0, 0.0, 0.0};
  Simulator sim(quietConfig(), {{"a", start}});
  drive(sim, 0, 0.5, 0.0, 1.0);
  ASSERT_TRUE(sim.setPose(0, {-2.0, 3.0, 1.0}));
  EXPECT_EQ(sim.state(0).v, 0.0);
  const Pose2D via_odom = compose(start, sim.odometryPose(0));
  EXPECT_NEAR(via_odom.x, -2.0, 1e-12);
  EXPECT_NEAR(via_odom.y, 3.0, 1e-12);
  EXPECT_FALSE(sim.setPose(0, {std::nan(""), 0.0, 0.0}));
  const double before_reset = sim.time();
  sim.resetRobots();
  EXPECT_EQ(sim.state(0).ground_truth.x, 1.0);
  EXPECT_EQ(sim.odometryPose(0).x, 0.0);
  EXPECT_EQ(sim.time(), before_reset);  // time never goes back
  EXPECT_EQ(sim.find("a"), 0);
  EXPECT_EQ(sim.find("zz"), -1);
}

TEST(Config, InvalidConfigurationsThrow)
{
  SimulatorConfig config;
  config.step = 0.0;
  EXPECT_THROW(Simulator(config, {{"a", {}}}), std::invalid_argument);
  config = SimulatorConfig();
  config.limits.max_linear_speed = -1.0;
  EXPECT_THROW(Simulator(config, {{"a", {}}}), std::invalid_argument);
  config = SimulatorConfig();
  config.sonar.firing_order = {{0, 1, 2, 3, 4, 5, 6, 6}};
  EXPECT_THROW(Simulator(config, {{"a", {}}}), std::invalid_argument);
  config = SimulatorConfig();
  EXPECT_THROW(Simulator(config, {{"a", {}}, {"a", {}}}), std::invalid_argument);
  EXPECT_THROW(Simulator(config, {{"a", {std::nan(""), 0, 0}}}), std::invalid_argument);
}

TEST(Scenario, ReadsRobotsPosesAndLimitsFromASpec)
{
  const Scenario s = loadScenarioFile(TEST_DATA_DIR "/two_robots.yaml");
  ASSERT_EQ(s.robots.size(), 2u);
  EXPECT_EQ(s.robots[1].name, "beta");
  EXPECT_DOUBLE_EQ(s.robots[1].initial_pose.x, -1.0);
  EXPECT_DOUBLE_EQ(s.robots[1].initial_pose.theta, M_PI / 2);
  EXPECT_DOUBLE_EQ(s.limits.max_linear_speed, 0.75);
  EXPECT_DOUBLE_EQ(s.limits.max_angular_speed, 1.5);
  EXPECT_DOUBLE_EQ(s.limits.max_linear_acceleration, 0.3);  // default kept
}

TEST(Scenario, ReadsTheWorldAsWritten)
{
  EXPECT_EQ(loadScenarioFile(TEST_DATA_DIR "/room_spec.yaml").world, "room_8x6");
  EXPECT_EQ(loadScenarioFile(TEST_DATA_DIR "/two_robots.yaml").world, "");  // absent: an empty world
}

TEST(Scenario, WorldNamesResolveToThePackageWorldsAndPathsToTheSpecDirectory)
{
  const std::string worlds = "/pkg/config/worlds";
  const std::string spec = "/home/me/specs/lab.yaml";
  EXPECT_EQ(resolveWorldPath("room_8x6", worlds, spec), "/pkg/config/worlds/room_8x6.yaml");
  EXPECT_EQ(resolveWorldPath("room_8x6_pillar", worlds, spec), "/pkg/config/worlds/room_8x6_pillar.yaml");
  // With a '/' or a .yaml ending it is a path: absolute as is, relative to the spec's directory.
  EXPECT_EQ(resolveWorldPath("/maps/lab.yaml", worlds, spec), "/maps/lab.yaml");
  EXPECT_EQ(resolveWorldPath("lab.yaml", worlds, spec), "/home/me/specs/lab.yaml");
  EXPECT_EQ(resolveWorldPath("../maps/lab", worlds, spec), "/home/me/specs/../maps/lab");
  EXPECT_EQ(resolveWorldPath("lab.yaml", worlds, "lab_spec.yaml"), "./lab.yaml");  // spec in the working directory
}

TEST(Scenario, EveryShippedRoomIsFoundAndAnUnknownWorldNamesTheKeyAndTheDirectory)
{
  for (const char* name : {"arena16", "room_8x6", "room_8x6_pillar"})
  {
    const std::string path = locateScenarioWorld(name, WORLDS_DIR, TEST_DATA_DIR "/room_spec.yaml");
    EXPECT_EQ(path, std::string(WORLDS_DIR "/") + name + ".yaml");
    EXPECT_FALSE(loadWorldFile(path).empty()) << name;
  }
  EXPECT_EQ(locateScenarioWorld("arena_world.yaml", WORLDS_DIR, TEST_DATA_DIR "/room_spec.yaml"),
            TEST_DATA_DIR "/arena_world.yaml");
  auto message = [](const std::string& world) {
    try
    {
      locateScenarioWorld(world, WORLDS_DIR, TEST_DATA_DIR "/room_spec.yaml");
    }
    catch (const std::runtime_error& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string unknown = message("room_9x9");
  EXPECT_NE(unknown.find("'scenario.world'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("room_9x9"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find(WORLDS_DIR), std::string::npos) << unknown;
  const std::string missing_path = message("maps/none.yaml");
  EXPECT_NE(missing_path.find(TEST_DATA_DIR "/maps/none.yaml"), std::string::npos) << missing_path;
}

TEST(Scenario, BadSpecsNameTheKey)
{
  auto message = [](const std::string& file) {
    try
    {
      loadScenarioFile(std::string(TEST_DATA_DIR) + "/" + file);
    }
    catch (const std::runtime_error& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("bad_limits.yaml").find("limits.max_speed_typo"), std::string::npos);
  EXPECT_NE(message("bad_poses.yaml").find("initial_poses[1]"), std::string::npos);
  EXPECT_NE(message("missing.yaml").find("cannot read"), std::string::npos);
  EXPECT_THROW(makeRobotSpecs({"1bad"}, {{0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(makeRobotSpecs({"a", "b"}, {{0, 0, 0}}), std::invalid_argument);
}
