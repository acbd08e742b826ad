// World loading, exact ray casting, and the sonar cone against walls and other robots.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "amigobot_sim/simulator.h"
#include "amigobot_sim/sonar.h"
#include "amigobot_sim/world.h"

using namespace amigobot_sim;

namespace
{
constexpr double INF = std::numeric_limits<double>::infinity();
constexpr double DEG = M_PI / 180.0;

SimulatorConfig quietConfig()
{
  SimulatorConfig config;
  config.odometry_noise.enabled = false;
  config.sonar.rate = 100.0;  // with sequential = false: all 8 fire at the first step
  config.sonar.sequential = false;
  return config;
}

// Readings of the first step, by transducer.
std::array<double, AMIGOBOT_SONAR_COUNT> firstReadings(Simulator& sim, size_t robot)
{
  sim.step();
  std::array<double, AMIGOBOT_SONAR_COUNT> ranges{};
  ranges.fill(-1.0);
  for (const auto& reading : sim.lastSonarReadings())
  {
    if (reading.robot == robot)
    {
      ranges[reading.transducer] = reading.range;
    }
  }
  return ranges;
}
}  // namespace

TEST(World, EmptyWorldHasNoEchoes)
{
  World world;
  EXPECT_TRUE(world.empty());
  EXPECT_EQ(world.castRay(0, 0, 0.3, 5.0), INF);
  EXPECT_EQ(world.nearestObstacle(0, 0, 1.0), 1.0);
}

TEST(World, RayCastMatchesAnalyticBoxes)
{
  // Axis-aligned boxes with faces on the 1 cm grid: every hit must be the analytic slab intersection.
  const std::vector<Box> boxes{{1.0, 0.5, 0.4, 0.6, 0.0}, {-1.5, -1.0, 1.0, 0.2, 0.0}, {0.0, 2.0, 2.0, 0.1, 0.0}};
  const World world = World::fromShapes({}, boxes, 0.01, 0.5);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-0.3, 0.3);
  std::uniform_real_distribution<double> ang(-M_PI, M_PI);
  double worst = 0.0;
  int hits = 0;
  for (int i = 0; i < 3000; ++i)
  {
    const double x = pos(rng);
    const double y = pos(rng);
    const double a = ang(rng);
    double expected = INF;
    for (const auto& b : boxes)
    {
      const double dx = std::cos(a), dy = std::sin(a);
      double t0 = 0.0, t1 = INF;
      const double lo[2] = {b.x - b.size_x / 2, b.y - b.size_y / 2};
      const double hi[2] = {b.x + b.size_x / 2, b.y + b.size_y / 2};
      const double o[2] = {x, y};
      const double d[2] = {dx, dy};
      bool ok = true;
      for (int k = 0; k < 2 && ok; ++k)
      {
        double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
        if (ta > tb)
        {
          std::swap(ta, tb);
        }
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        ok = t0 <= t1;
      }
      if (ok)
      {
        expected = std::min(expected, t0);
      }
    }
    const double got = world.castRay(x, y, a, 4.0);
    if (expected > 4.0)
    {
      ASSERT_EQ(got, INF) << "ray " << i;
    }
    else
    {
      ++hits;
      worst = std::max(worst, std::abs(got - expected));
    }
  }
  EXPECT_GT(hits, 500);
  EXPECT_LT(worst, 1e-5);  // float grid bounds; far below the 1 cm requirement
}

TEST(World, NearestObstacleIsExact)
{
  const World world = World::fromShapes({}, {{1.0, 0.0, 0.2, 0.2, 0.0}}, 0.01, 0.5);
  EXPECT_NEAR(world.nearestObstacle(0.5, 0.0, 1.0), 0.4, 1e-5);                   // to the face at x = 0.9
  EXPECT_NEAR(world.nearestObstacle(0.5, 0.5, 1.0), std::hypot(0.4, 0.4), 1e-5);  // to the corner (0.9, 0.1)
  EXPECT_EQ(world.nearestObstacle(0.5, 0.0, 0.3), 0.3);                           // capped
  EXPECT_EQ(world.nearestObstacle(1.0, 0.0, 0.3), 0.0);                           // inside
}

TEST(World, ClearanceLowerBoundNeverExceedsTheTrueDistance)
{
  const World world = World::fromShapes({}, {{1.0, 0.5, 0.4, 0.6, 0.3}, {-1.0, -1.0, 0.2, 0.2, 0.0}}, 0.01, 2.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-2.5, 2.5);
  for (int i = 0; i < 2000; ++i)
  {
    const double x = pos(rng);
    const double y = pos(rng);
    const double exact = world.nearestGridObstacle(x, y, 10.0);  // a bound on the grid (a shape's cells)
    const double bound = world.clearanceLowerBound(x, y);
    ASSERT_LE(bound, exact + 1e-9) << x << ", " << y;
    ASSERT_GE(bound, exact - 0.03) << x << ", " << y;  // and it is tight to within about 2 cells
  }
  EXPECT_EQ(World().clearanceLowerBound(0.0, 0.0), INF);
}

TEST(World, LoadsShapesFile)
{
  const World world = loadWorldFile(TEST_DATA_DIR "/arena_world.yaml");
  ASSERT_FALSE(world.empty());
  EXPECT_NEAR(world.castRay(0, 0, 0.0, 5.0), 3.0, 1e-5);
  EXPECT_NEAR(world.castRay(0, 0, -M_PI / 2, 5.0), 3.0, 1e-5);
  EXPECT_NEAR(world.castRay(1.5, 0.0, M_PI / 2, 5.0), 1.2, 1e-5);  // the box's lower face at y = 1.2
}

TEST(World, LoadsMapServerYamlAndTreatsUnknownAsFree)
{
  const World world = loadWorldFile(TEST_DATA_DIR "/small_map.yaml");
  ASSERT_FALSE(world.empty());
  EXPECT_EQ(world.sizeX(), 100);
  EXPECT_EQ(world.sizeY(), 60);
  EXPECT_EQ(world.obstacleCellCount(), 60u);
  EXPECT_NEAR(world.castRay(0.0, 0.0, 0.0, 5.0), 1.5, 1e-5);
  EXPECT_NEAR(world.castRay(0.0, 1.2, 0.0, 5.0), 1.5, 1e-5);
  // Through the unknown patch (top left: x < -1.5, y > 1.0) and out of the map: no echo.
  EXPECT_EQ(world.castRay(-1.0, 1.2, M_PI, 5.0), INF);
}

TEST(World, BadWorldFilesThrowWithTheirName)
{
  EXPECT_THROW(loadWorldFile(TEST_DATA_DIR "/does_not_exist.yaml"), std::runtime_error);
  try
  {
    loadWorldFile(TEST_DATA_DIR "/bad_limits.yaml");  // not a world: unknown keys
    FAIL() << "expected an exception";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("bad_limits.yaml"), std::string::npos) << e.what();
  }
}

TEST(Sonar, EachTransducerAgainstAWallAtKnownDistances)
{
  // A long wall whose face is at x = 3.0; each transducer is turned to face it squarely at distance d.
  auto world = std::make_shared<World>(World::fromShapes({{3.05, -20.0, 3.05, 20.0, 0.1}}, {}, 0.01, 0.2));
  const auto transducers = amigobotSonarPoses();
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    for (double d : {0.2, 0.731, 1.5, 2.345, 4.5, 4.99})
    {
      const double theta = -transducers[k].theta;  // world heading of transducer k becomes 0
      const Pose2D mount = compose({0, 0, theta}, transducers[k]);
      const Pose2D robot{3.0 - d - mount.x, 0.3 - mount.y, theta};
      Simulator sim(quietConfig(), {{"r", robot}}, world);
      const auto ranges = firstReadings(sim, 0);
      EXPECT_NEAR(ranges[k], d, 0.01) << "transducer " << k << " at " << d << " m";
      EXPECT_NEAR(ranges[k], d, 1e-4) << "transducer " << k << " (exact walk)";
    }
  }
}

TEST(Sonar, TiltedTransducerSeesTheWallAtItsPerpendicularDistance)
{
  // Transducer turned 10 deg away from the wall normal (inside the 15 deg half cone): the nearest echo is the
  // perpendicular one; turned 20 deg, the nearest ray is the cone edge at 5 deg off the normal.
  const World world = World::fromShapes({{2.05, -20.0, 2.05, 20.0, 0.1}}, {}, 0.01, 0.2);
  SonarConfig config;
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 10.0 * DEG}, config), 2.0, 1e-4);
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, -20.0 * DEG}, config), 2.0 / std::cos(5.0 * DEG), 1e-4);
}

TEST(Sonar, OutOfRangeGivesNoEcho)
{
  auto world = std::make_shared<World>(World::fromShapes({{6.05, -20.0, 6.05, 20.0, 0.1}}, {}, 0.01, 0.2));
  SonarConfig config;
  EXPECT_EQ(sonarEcho(*world, {}, SIZE_MAX, {0.0, 0.0, 0.0}, config), INF);            // face at 6 m > 5 m
  EXPECT_NEAR(sonarEcho(*world, {}, SIZE_MAX, {1.05, 0.0, 0.0}, config), 4.95, 1e-4);  // within range
  EXPECT_EQ(sonarEcho(*world, {}, SIZE_MAX, {0.0, 0.0, M_PI}, config), INF);           // facing away
  // A robot beyond the maximum range is not seen either.
  EXPECT_EQ(sonarEcho(World(), {{5.3, 0.0, 0.18}}, SIZE_MAX, {0.0, 0.0, 0.0}, config), INF);
}

TEST(Sonar, EchoesFromAnotherRobot)
{
  SimulatorConfig config = quietConfig();
  // Robot b 2 m away along the axis of robot a's sonar 2 (at (0.15, 0.03), 15 deg): echo at 2 - 0.18 m.
  const Pose2D s2 = amigobotSonarPoses()[2];
  const Pose2D b{s2.x + 2.0 * std::cos(s2.theta), s2.y + 2.0 * std::sin(s2.theta), 0.0};
  Simulator sim(config, {{"a", {0.0, 0.0, 0.0}}, {"b", b}});
  const auto ranges = firstReadings(sim, 0);
  EXPECT_NEAR(ranges[2], 2.0 - AMIGOBOT_RADIUS, 1e-9);
  // Sonar 3 (at -15 deg): b is 30 deg off its axis and spans only 5.2 deg, so it is outside that cone. Sonar 1
  // (41 deg) has b 26 deg off-axis: also outside.
  EXPECT_EQ(ranges[3], INF);
  EXPECT_EQ(ranges[1], INF);
  EXPECT_EQ(ranges[0], INF);
  EXPECT_EQ(ranges[5], INF);
  EXPECT_EQ(ranges[6], INF);
  // Robot a is 37 deg off the axes of b's rear sonars 6 and 7 (the disc spans 5.5 deg): outside their cones.
  for (const auto& reading : sim.lastSonarReadings())
  {
    if (reading.robot == 1 && (reading.transducer == 6 || reading.transducer == 7))
    {
      EXPECT_EQ(reading.range, INF);
    }
  }
}

TEST(Sonar, OffAxisRobotIsSeenByTheConeEdge)
{
  // Disc centre 20 deg off the axis at 1 m: outside the 15 deg half cone, but the disc (10.4 deg half span)
  // reaches the edge ray, where the echo comes from.
  const double off = 20.0 * DEG;
  const Disc disc{std::cos(off), std::sin(off), AMIGOBOT_RADIUS};
  SonarConfig config;
  const double echo = sonarEcho(World(), {disc}, SIZE_MAX, {0.0, 0.0, 0.0}, config);
  double t = 0.0;  // brute force along the edge ray
  const double edge = 15.0 * DEG;
  while (std::hypot(t * std::cos(edge) - disc.x, t * std::sin(edge) - disc.y) > disc.radius && t < 2.0)
  {
    t += 1e-6;
  }
  EXPECT_LT(t, 1.0);
  EXPECT_NEAR(echo, t, 2e-6);
  // The sensor's own robot is skipped.
  EXPECT_EQ(sonarEcho(World(), {disc}, 0, {0.0, 0.0, 0.0}, config), INF);
}

TEST(Sonar, DiscInConeMatchesDenseRaySampling)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-2.0, 2.0);
  const double half = 15.0 * DEG;
  for (int i = 0; i < 300; ++i)
  {
    const Disc disc{pos(rng), pos(rng), 0.18};
    const double exact = discInCone(0.0, 0.0, 0.3, half, disc);
    double sampled = INF;
    for (int k = 0; k <= 3000; ++k)
    {
      const double a = 0.3 - half + 2.0 * half * k / 3000.0;
      const double dx = std::cos(a), dy = std::sin(a);
      const double along = disc.x * dx + disc.y * dy;
      const double across_sq = disc.x * disc.x + disc.y * disc.y - along * along;
      if (across_sq <= disc.radius * disc.radius && along + std::sqrt(disc.radius * disc.radius - across_sq) >= 0)
      {
        sampled = std::min(sampled, std::max(0.0, along - std::sqrt(disc.radius * disc.radius - across_sq)));
      }
    }
    if (std::isinf(sampled))
    {
      EXPECT_EQ(exact, INF) << i;
    }
    else
    {
      EXPECT_NEAR(exact, sampled, 1e-4) << i;
      EXPECT_LE(exact, sampled + 1e-12) << i;
    }
  }
}

TEST(RoomWorld, EachTransducerReadsTheWallsOfRoom8x6)
{
  // config/worlds/room_8x6.yaml: inner wall faces at x = +-4 m and y = +-3 m. Each transducer is turned to face
  // the east wall, then the south wall, squarely at distance d (the cone's other rays reach no other wall first).
  auto room = std::make_shared<World>(loadWorldFile(WORLDS_DIR "/room_8x6.yaml"));
  const auto transducers = amigobotSonarPoses();
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    for (double d : {0.2, 1.0, 2.345, 3.5})
    {
      const double east = -transducers[k].theta;  // world heading of transducer k becomes 0
      const Pose2D east_mount = compose({0, 0, east}, transducers[k]);
      Simulator facing_east(quietConfig(), {{"r", {4.0 - d - east_mount.x, 0.3 - east_mount.y, east}}}, room);
      EXPECT_NEAR(firstReadings(facing_east, 0)[k], d, 0.01) << "transducer " << k << ", east wall at " << d;

      const double south = -M_PI / 2 - transducers[k].theta;
      const Pose2D south_mount = compose({0, 0, south}, transducers[k]);
      Simulator facing_south(quietConfig(), {{"r", {-0.4 - south_mount.x, -3.0 + d - south_mount.y, south}}}, room);
      EXPECT_NEAR(firstReadings(facing_south, 0)[k], d, 0.01) << "transducer " << k << ", south wall at " << d;
    }
  }
}

TEST(RoomWorld, ThePillarOfRoom8x6PillarIsSeenFromTheTrack)
{
  // A 0.4 m x 0.4 m pillar at the centre; from the track's west side (x = -2.5) a front sonar sees its west face
  // at x = -0.2; in room_8x6 the east wall, 6.5 m away, is beyond the 5 m range.
  auto pillar_room = std::make_shared<World>(loadWorldFile(WORLDS_DIR "/room_8x6_pillar.yaml"));
  auto room = std::make_shared<World>(loadWorldFile(WORLDS_DIR "/room_8x6.yaml"));
  const int front = 3;  // at -15 deg on the robot; the robot is turned so that it faces +x
  const Pose2D transducer = amigobotSonarPoses()[front];
  const double heading = -transducer.theta;
  const Pose2D mount = compose({0, 0, heading}, transducer);
  const Pose2D robot{-2.5 - mount.x, 0.0 - mount.y, heading};
  Simulator with_pillar(quietConfig(), {{"r", robot}}, pillar_room);
  EXPECT_NEAR(firstReadings(with_pillar, 0)[front], 2.3, 0.01);
  Simulator without(quietConfig(), {{"r", robot}}, room);
  EXPECT_EQ(firstReadings(without, 0)[front], INF);
}

TEST(RoomWorld, ARobotDrivenAtTheWallOfRoom8x6CollidesOnce)
{
  auto room = std::make_shared<World>(loadWorldFile(WORLDS_DIR "/room_8x6.yaml"));
  SimulatorConfig config = quietConfig();
  config.sonar.rate = 0.0;
  Simulator sim(config, {{"r", {2.0, 1.0, 0.0}}}, room);
  for (int k = 0; k < 1000; ++k)  // 10 s at 0.5 m/s: far more than the 1.82 m to the east wall
  {
    sim.setCommand(0, 0.5, 0.0);
    sim.step();
  }
  const double front = sim.state(0).ground_truth.x + AMIGOBOT_RADIUS;
  EXPECT_LE(front, 4.0);
  EXPECT_GT(front, 4.0 - 0.011);  // stopped within one step's travel (plus a cell) of the face
  EXPECT_EQ(sim.collisionCount(), 1u);
  EXPECT_EQ(sim.state(0).collisions, 1u);
  EXPECT_DOUBLE_EQ(sim.state(0).v, 0.0);
}
