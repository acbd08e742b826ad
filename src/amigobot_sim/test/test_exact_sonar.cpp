// The exact sonar cone and contact distance of shapes worlds (rectangles), against hand-computed geometry, dense
// ray sampling, brute force over all rectangles, and the grid's ray fan on the shipped worlds; image worlds keep
// the grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "amigobot_sim/sonar.h"
#include "amigobot_sim/world.h"

using namespace amigobot_sim;

namespace
{
constexpr double INF = std::numeric_limits<double>::infinity();
constexpr double DEG = M_PI / 180.0;

SonarConfig gridRays()
{
  SonarConfig config;
  config.grid_rays_on_shapes = true;
  return config;
}

// First hit t >= 0 of the ray from (x, y) at `angle` with the rectangle (0 from inside), or +infinity: slabs in the
// rectangle's frame.
double rayRectangle(double x, double y, double angle, const Rectangle& r)
{
  const double dx = x - r.centre_x;
  const double dy = y - r.centre_y;
  const double origin[2] = {r.cos_yaw * dx + r.sin_yaw * dy, -r.sin_yaw * dx + r.cos_yaw * dy};
  const double direction[2] = {r.cos_yaw * std::cos(angle) + r.sin_yaw * std::sin(angle),
                               -r.sin_yaw * std::cos(angle) + r.cos_yaw * std::sin(angle)};
  const double half[2] = {r.half_x, r.half_y};
  double t0 = 0.0;
  double t1 = INF;
  for (int k = 0; k < 2; ++k)
  {
    if (std::abs(direction[k]) < 1e-15)
    {
      if (std::abs(origin[k]) > half[k])
      {
        return INF;
      }
      continue;
    }
    double ta = (-half[k] - origin[k]) / direction[k];
    double tb = (half[k] - origin[k]) / direction[k];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : INF;
}

// Minimum first hit over `rays` evenly spaced rays spanning the cone, both edges included.
double sampledCone(double x, double y, double heading, double half_width, const Rectangle& r, int rays)
{
  double nearest = INF;
  for (int k = 0; k < rays; ++k)
  {
    const double angle = heading - half_width + 2.0 * half_width * k / (rays - 1);
    nearest = std::min(nearest, rayRectangle(x, y, angle, r));
  }
  return nearest;
}

Rectangle boxRectangle(double x, double y, double size_x, double size_y, double yaw)
{
  return {x, y, 0.5 * size_x, 0.5 * size_y, std::cos(yaw), std::sin(yaw)};
}
}  // namespace

TEST(ExactSonar, AWallStraightAheadReadsItsDistance)
{
  const World world = World::fromShapes({{2.05, -20.0, 2.05, 20.0, 0.1}}, {}, 0.01, 0.2);  // face at x = 2
  ASSERT_TRUE(world.hasShapes());
  ASSERT_EQ(world.shapes().size(), 1u);
  SonarConfig config;
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 0.0}, config), 2.0, 1e-12);
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {1.234, -7.0, 0.0}, config), 0.766, 1e-12);
  // Turned 10 deg (inside the 15 deg half cone): the perpendicular foot is in the cone, still 2 m. The grid's ray
  // fan (rays at 1 deg from the edge) has a ray exactly on the normal here too.
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 10.0 * DEG}, config), 2.0, 1e-12);
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 10.0 * DEG}, gridRays()), 2.0, 1e-5);
  // Turned 10.5 deg the fan's nearest rays are 0.5 deg off the normal: it reads 2 / cos(0.5 deg), 0.08 mm more.
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 10.5 * DEG}, config), 2.0, 1e-12);
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 10.5 * DEG}, gridRays()), 2.0 / std::cos(0.5 * DEG), 1e-5);
}

TEST(ExactSonar, AWallAtAnAngleIsNearestAtTheConeEdge)
{
  const World world = World::fromShapes({{2.05, -20.0, 2.05, 20.0, 0.1}}, {}, 0.01, 0.2);
  SonarConfig config;
  // Turned 20 deg from the normal: the nearest point of the wall inside the cone is on the edge 5 deg off it.
  for (double heading : {20.0 * DEG, -20.0 * DEG, 40.0 * DEG})
  {
    const double edge_off_normal = std::abs(heading) - 15.0 * DEG;
    const double expected = 2.0 / std::cos(edge_off_normal);
    EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, heading}, config), expected, 1e-12) << heading / DEG;
    EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, heading}, gridRays()), expected, 1e-4) << heading / DEG;
  }
  // A narrower cone (10 deg half angle) turned 50 deg: edge 40 deg off the normal, 2 / cos(40 deg) = 2.611 m.
  config.beam_width = 20.0 * DEG;
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 50.0 * DEG}, config), 2.0 / std::cos(40.0 * DEG), 1e-12);
  // Turned more than 90 deg + 15 deg from the wall: nothing.
  EXPECT_EQ(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 106.0 * DEG}, config), INF);
}

TEST(ExactSonar, ABoxCornerInsideTheConeIsTheEcho)
{
  // A 0.4 m square turned 45 deg at (2, 0): its west corner (2 - 0.2 sqrt 2, 0) points at the sensor.
  const World world = World::fromShapes({}, {{2.0, 0.0, 0.4, 0.4, 45.0 * DEG}}, 0.01, 0.2);
  const double corner = 2.0 - 0.2 * std::sqrt(2.0);
  SonarConfig config;
  for (double heading : {0.0, 0.5 * DEG, 7.0 * DEG, -14.9 * DEG})
  {
    EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, heading}, config), corner, 1e-12) << heading / DEG;
  }
  // Turned 0.5 deg, the fan's two nearest rays pass 0.5 deg either side of the corner and meet the faces (at
  // 45 deg to them) corner * sin 45 / sin 44.5 = 0.015 m further on; the exact cone does not miss the corner.
  const Rectangle box = world.shapes().front();
  const double fan = sampledCone(0.0, 0.0, 0.5 * DEG, 15.0 * DEG, box, 31);
  EXPECT_NEAR(fan, corner * std::sin(45.0 * DEG) / std::sin(44.5 * DEG), 1e-9);
  EXPECT_GT(fan - corner, 0.01);
  // The corner is outside the cone turned 16 deg: the nearest point is where the edge ray meets the face.
  const double edge_hit = rayRectangle(0.0, 0.0, 1.0 * DEG, box);
  ASSERT_TRUE(std::isfinite(edge_hit));
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 16.0 * DEG}, config), edge_hit, 1e-12);
  EXPECT_GT(edge_hit, corner + 0.01);
}

TEST(ExactSonar, NothingWithinRangeIsNoEcho)
{
  const World world = World::fromShapes({{6.05, -20.0, 6.05, 20.0, 0.1}}, {{0.0, -3.0, 0.5, 0.5, 0.0}}, 0.01, 0.2);
  SonarConfig config;
  EXPECT_EQ(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 0.0}, config), INF);                    // face at 6 m > 5 m
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {1.0 + 1e-9, 0.0, 0.0}, config), 5.0, 1e-8);     // at max range
  EXPECT_EQ(sonarEcho(world, {}, SIZE_MAX, {0.999, 0.0, 0.0}, config), INF);                  // 1 mm beyond
  EXPECT_EQ(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, M_PI}, config), INF);                   // facing away
  EXPECT_EQ(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, 0.5 * M_PI}, config), INF);             // the box is behind
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {0.0, 0.0, -0.5 * M_PI}, config), 2.75, 1e-12);  // its north face
  // Outside every shape's bounding box altogether.
  EXPECT_EQ(sonarEcho(world, {}, SIZE_MAX, {-50.0, 40.0, 0.0}, config), INF);
}

TEST(ExactSonar, EchoesCloserThanTheMinimumRangeReadTheMinimum)
{
  const World world = World::fromShapes({{2.05, -20.0, 2.05, 20.0, 0.1}}, {}, 0.01, 0.2);
  SonarConfig config;
  config.min_range = 0.2;
  EXPECT_DOUBLE_EQ(sonarEcho(world, {}, SIZE_MAX, {1.9, 0.0, 0.0}, config), 0.2);  // 0.1 m away
  EXPECT_NEAR(sonarEcho(world, {}, SIZE_MAX, {1.7, 0.0, 0.0}, config), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(sonarEcho(world, {}, SIZE_MAX, {2.05, 0.0, 0.0}, config), 0.2);  // inside the wall: 0, raised
  config.min_range = 0.0;
  EXPECT_EQ(sonarEcho(world, {}, SIZE_MAX, {2.05, 0.0, M_PI}, config), 0.0);
  // A robot nearer than the wall wins, and the minimum applies to it too.
  config.min_range = 0.2;
  EXPECT_NEAR(sonarEcho(world, {{1.0, 0.0, 0.18}}, SIZE_MAX, {0.0, 0.0, 0.0}, config), 0.82, 1e-12);
  EXPECT_DOUBLE_EQ(sonarEcho(world, {{0.25, 0.0, 0.18}}, SIZE_MAX, {0.0, 0.0, 0.0}, config), 0.2);
}

TEST(ExactSonar, RectangleInConeIsTheLimitOfDenseRaySampling)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> position(-3.0, 3.0);
  std::uniform_real_distribution<double> size(0.05, 2.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> half_width(0.0, 40.0 * DEG);
  int met = 0;
  for (int i = 0; i < 400; ++i)
  {
    const Rectangle rect = boxRectangle(position(rng), position(rng), size(rng), size(rng), angle(rng));
    const double x = position(rng);
    const double y = position(rng);
    const double heading = angle(rng);
    const double half = half_width(rng);
    const double exact = rectangleInCone(x, y, heading, half, rect);
    const double dense = sampledCone(x, y, heading, half, rect, 20001);
    if (std::isinf(dense))
    {
      // A rectangle meeting the cone but no ray of the fan (edges included) would lie whole between two rays,
      // 7e-5 rad apart: none of these (sides >= 5 cm, closer than 10 m) fits.
      EXPECT_EQ(exact, INF) << i;
      continue;
    }
    ++met;
    EXPECT_LE(exact, dense + 1e-12) << i;  // the continuous minimum is never above a sampled one
    EXPECT_NEAR(exact, dense, 2e-4) << i;  // 20001 rays over at most 80 deg: 7e-5 rad apart
  }
  EXPECT_GT(met, 80);
}

TEST(ExactSonar, TheBucketIndexFindsWhatBruteForceFinds)
{
  // 300 random boxes and walls over 60 m x 60 m: the cone must see exactly what the minimum over all of them sees.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> position(-30.0, 30.0);
  std::uniform_real_distribution<double> size(0.05, 3.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::vector<Box> boxes;
  std::vector<Wall> walls;
  for (int i = 0; i < 200; ++i)
  {
    boxes.push_back({position(rng), position(rng), size(rng), size(rng), angle(rng)});
  }
  for (int i = 0; i < 100; ++i)
  {
    const double x = position(rng), y = position(rng), a = angle(rng), length = 4.0 * size(rng);
    walls.push_back({x, y, x + length * std::cos(a), y + length * std::sin(a), 0.1});
  }
  const World world = World::fromShapes(walls, boxes, 0.05, 0.5);
  ASSERT_EQ(world.shapes().size(), 300u);
  const double half = 15.0 * DEG;
  const double range = 5.0;
  int echoes = 0;
  for (int i = 0; i < 3000; ++i)
  {
    const double x = position(rng), y = position(rng), heading = angle(rng);
    double brute = INF;
    double brute_near = range;
    for (const Rectangle& rect : world.shapes())
    {
      brute = std::min(brute, rectangleInCone(x, y, heading, half, rect));
      brute_near = std::min(brute_near, pointToRectangle(x, y, rect));
    }
    const double expected = brute <= range ? brute : INF;
    ASSERT_EQ(world.nearestShapeInCone(x, y, heading, half, range), expected) << i;
    ASSERT_EQ(world.nearestObstacle(x, y, range), brute_near) << i;
    echoes += std::isfinite(expected) ? 1 : 0;
  }
  EXPECT_GT(echoes, 1000);
}

TEST(ExactSonar, NearestObstacleOnShapesIsExactAndAgreesWithTheGrid)
{
  // A box turned 0.3 rad: the exact distance is to the rectangle, the grid's to its jagged cells (centres inside).
  const Rectangle rect = boxRectangle(1.0, 0.5, 0.4, 0.6, 0.3);
  const World world = World::fromShapes({}, {{1.0, 0.5, 0.4, 0.6, 0.3}}, 0.01, 2.0);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> position(-1.0, 3.0);
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i)
  {
    const double x = position(rng), y = position(rng);
    const double exact = world.nearestObstacle(x, y, 1.0);
    ASSERT_EQ(exact, std::min(1.0, pointToRectangle(x, y, rect))) << i;
    const double grid = world.nearestGridObstacle(x, y, 1.0);
    if (exact < 0.99 && grid < 0.99)
    {
      worst = std::max(worst, std::abs(exact - grid));
    }
  }
  EXPECT_LT(worst, 0.01);  // the cells are 1 cm: a jag is at most half a cell diagonal
  EXPECT_EQ(world.nearestObstacle(1.0, 0.5, 0.3), 0.0);
}

TEST(ExactSonar, AgreesWithTheGridOnTheShippedWorlds)
{
  // Random sensor poses over each shipped world: the exact cone against the grid's fan of 31 rays on 1 cm cells.
  // Axis-aligned faces on round coordinates are cell boundaries, so in the rooms the fan can only read more: it
  // samples the cone, and its rays 1 deg apart pass beside a convex corner (the pillar's) and meet the faces behind
  // it, at most 0.9 % of the range further (a right-angle corner seen along its diagonal: sin 45 / sin 44.5 - 1).
  // arena16's box is turned 0.2 rad: its cells (centres inside) are jagged by up to half a cell diagonal, which a
  // ray nearly parallel to a face meets centimetres earlier or later, and a cone edge that only grazes a corner
  // (a chord shorter than a cell) misses it on the grid altogether; there only the share of close agreement is
  // asserted.
  constexpr double FAN_SAMPLING = 0.009;  // of the range
  constexpr double CELL_JAG = 0.0075;     // m, half a 1 cm cell's diagonal and a little
  for (const std::string name : {"room_8x6", "room_8x6_pillar", "arena16"})
  {
    const World world = loadWorldFile(WORLDS_DIR "/" + name + ".yaml");
    ASSERT_TRUE(world.hasShapes()) << name;
    const bool arena = name == "arena16";
    std::uniform_real_distribution<double> xs(arena ? -8.0 : -4.0, arena ? 8.0 : 4.0);
    std::uniform_real_distribution<double> ys(arena ? -8.0 : -3.0, arena ? 8.0 : 3.0);
    std::uniform_real_distribution<double> headings(-M_PI, M_PI);
    std::mt19937 rng(21);
    const SonarConfig exact_config;
    const SonarConfig grid_config = gridRays();
    double worst_above = 0.0;        // grid - exact
    double worst_above_near = 0.0;   // the same for echoes within 2 m
    double worst_below = 0.0;        // exact - grid
    double worst_above_share = 0.0;  // (grid - exact) / exact
    double sum = 0.0;
    int both = 0;
    int one_only = 0;
    int within_cm = 0;
    int within_2cm = 0;
    int within_tenth_mm = 0;
    int beyond_sampling = 0;  // farther apart than the fan's sampling and the box's jags explain
    for (int i = 0; i < 20000; ++i)
    {
      const Pose2D sensor{xs(rng), ys(rng), headings(rng)};
      if (world.nearestObstacle(sensor.x, sensor.y, 0.02) < 0.02)
      {
        continue;  // a transducer is at least 2.4 cm inside its robot's disc, which stays out of the obstacles
      }
      const double exact = sonarEcho(world, {}, SIZE_MAX, sensor, exact_config);
      const double grid = sonarEcho(world, {}, SIZE_MAX, sensor, grid_config);
      if (std::isinf(exact) && std::isinf(grid))
      {
        continue;
      }
      if (std::isinf(exact) || std::isinf(grid))
      {
        ++one_only;
        if (!arena)  // in the rooms only near the range limit may one of them see an echo the other does not
        {
          ASSERT_GT(std::min(exact, grid), exact_config.max_range * (1.0 - FAN_SAMPLING)) << name << " " << i;
        }
        continue;
      }
      ++both;
      const double above = grid - exact;
      worst_above = std::max(worst_above, above);
      worst_above_near = exact < 2.0 ? std::max(worst_above_near, above) : worst_above_near;
      worst_below = std::max(worst_below, -above);
      if (exact > 0.1)
      {
        worst_above_share = std::max(worst_above_share, above / exact);
      }
      sum += std::abs(above);
      within_tenth_mm += std::abs(above) < 1e-4 ? 1 : 0;
      within_cm += std::abs(above) < 0.01 ? 1 : 0;
      within_2cm += std::abs(above) < 0.02 ? 1 : 0;
      beyond_sampling += above > FAN_SAMPLING * exact + CELL_JAG || -above > CELL_JAG ? 1 : 0;
    }
    std::printf(
        "[ %-15s] %d echoes (+%d seen by one only): |grid - exact| mean %.5f m, < 0.1 mm %.1f %%, < 1 cm %.2f %%, "
        "< 2 cm %.2f %%, beyond sampling and jags %d; grid - exact max %.4f m (%.4f m within 2 m, %.3f %% of the "
        "range), exact - grid max %.4f m\n",
        name.c_str(), both, one_only, sum / both, 100.0 * within_tenth_mm / both, 100.0 * within_cm / both,
        100.0 * within_2cm / both, beyond_sampling, worst_above, worst_above_near, 100.0 * worst_above_share,
        worst_below);
    EXPECT_GT(both, 5000) << name;
    EXPECT_GT(within_2cm, 0.98 * both) << name;
    EXPECT_GT(within_cm, 0.95 * both) << name;
    EXPECT_GT(within_tenth_mm, 0.75 * both) << name;
    EXPECT_LT(sum / both, 0.002) << name;
    if (!arena)
    {
      EXPECT_LT(worst_above_share, FAN_SAMPLING) << name;
      EXPECT_LT(worst_above_near, 0.02) << name;
      EXPECT_LT(worst_below, 1e-5) << name;  // faces on cell boundaries: the exact cone is never farther
      EXPECT_EQ(one_only, 0) << name;
      EXPECT_EQ(beyond_sampling, 0) << name;
    }
    else
    {
      EXPECT_LT(one_only, 0.002 * both) << name;
      EXPECT_LT(beyond_sampling, 0.005 * both) << name;
    }
  }
}

TEST(ExactSonar, ImageWorldsKeepTheGrid)
{
  const World image = loadWorldFile(TEST_DATA_DIR "/small_map.yaml");
  ASSERT_FALSE(image.empty());
  EXPECT_FALSE(image.hasShapes());
  EXPECT_TRUE(image.shapes().empty());
  EXPECT_EQ(image.nearestShapeInCone(0.0, 0.0, 0.0, 0.3, 5.0), INF);
  // The reading is the fan of castRay on the grid, ray for ray; the grid flag changes nothing.
  const SonarConfig config;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> position(-1.4, 1.4);
  std::uniform_real_distribution<double> headings(-M_PI, M_PI);
  int echoes = 0;
  for (int i = 0; i < 500; ++i)
  {
    const Pose2D sensor{position(rng), position(rng), headings(rng)};
    double fan = INF;
    const double half = 0.5 * config.beam_width;
    for (int k = 0; k <= 30; ++k)
    {
      fan = std::min(fan, image.castRay(sensor.x, sensor.y, sensor.theta - half + k * (config.beam_width / 30.0),
                                        config.max_range));
    }
    const double echo = sonarEcho(image, {}, SIZE_MAX, sensor, config);
    ASSERT_EQ(echo, fan) << i;
    ASSERT_EQ(echo, sonarEcho(image, {}, SIZE_MAX, sensor, gridRays())) << i;
    ASSERT_EQ(image.nearestObstacle(sensor.x, sensor.y, 1.0), image.nearestGridObstacle(sensor.x, sensor.y, 1.0));
    echoes += std::isfinite(echo) ? 1 : 0;
  }
  EXPECT_GT(echoes, 100);
}
