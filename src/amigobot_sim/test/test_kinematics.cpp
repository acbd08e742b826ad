// Kinematics against analytic trajectories: exact arcs, trapezoidal speed ramps, clamping.
#include <gtest/gtest.h>

#include <cmath>

#include "amigobot_sim/geometry.h"
#include "amigobot_sim/simulator.h"

using amigobot_sim::Pose2D;
using amigobot_sim::RobotSpec;
using amigobot_sim::Simulator;
using amigobot_sim::SimulatorConfig;

namespace
{
SimulatorConfig exactConfig()
{
  SimulatorConfig config;
  config.odometry_noise.enabled = false;
  config.sonar.rate = 0.0;
  return config;
}
}  // namespace

TEST(Geometry, WrapAngleIsHalfOpen)
{
  EXPECT_DOUBLE_EQ(amigobot_sim::wrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(amigobot_sim::wrapAngle(-M_PI), M_PI);
  EXPECT_NEAR(amigobot_sim::wrapAngle(3.0 * M_PI / 2.0), -M_PI / 2.0, 1e-15);
  EXPECT_NEAR(amigobot_sim::wrapAngle(-7.0), -7.0 + 2.0 * M_PI, 1e-15);
}

TEST(Geometry, ComposeAndRelativeAreInverse)
{
  const Pose2D a{1.0, -2.0, 0.7};
  const Pose2D b{0.3, 0.4, -2.0};
  const Pose2D c = amigobot_sim::relative(a, amigobot_sim::compose(a, b));
  EXPECT_NEAR(c.x, b.x, 1e-12);
  EXPECT_NEAR(c.y, b.y, 1e-12);
  EXPECT_NEAR(c.theta, b.theta, 1e-12);
}

TEST(Geometry, RampMeanIsExact)
{
  // From 0 toward 1 at 10 /s over 0.05 s: ramps for the whole step.
  auto r = amigobot_sim::rampToward(0.0, 1.0, 10.0, 0.05);
  EXPECT_DOUBLE_EQ(r.end, 0.5);
  EXPECT_DOUBLE_EQ(r.mean, 0.25);
  // Reaches the target after 0.02 s of a 0.1 s step: mean = (0.1 * 0.02 + 0.2 * 0.08) / 0.1 = 0.18.
  r = amigobot_sim::rampToward(0.0, 0.2, 10.0, 0.1);
  EXPECT_DOUBLE_EQ(r.end, 0.2);
  EXPECT_NEAR(r.mean, 0.18, 1e-15);
  // No limit: jumps.
  r = amigobot_sim::rampToward(0.0, 0.2, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(r.mean, 0.2);
}

TEST(Kinematics, StraightRunFollowsTheTrapezoid)
{
  SimulatorConfig config = exactConfig();
  const double a = config.limits.max_linear_acceleration;  // 0.3 m/s^2
  const double v = 0.5;
  const Pose2D start{1.0, -2.0, 0.3};
  Simulator sim(config, {{"r", start}});
  const double ramp_time = v / a;
  double worst = 0.0;
  for (int k = 0; k < 400; ++k)
  {
    sim.setCommand(0, v, 0.0);
    sim.step();
    const double t = sim.time();
    const double s = t <= ramp_time ? 0.5 * a * t * t : 0.5 * v * ramp_time + v * (t - ramp_time);
    const Pose2D& p = sim.state(0).ground_truth;
    worst = std::max(
        worst, std::hypot(p.x - (start.x + s * std::cos(start.theta)), p.y - (start.y + s * std::sin(start.theta))));
    ASSERT_NEAR(p.theta, start.theta, 1e-12);
    // Exact odometry (noise off) is the same path in the odom frame.
    const Pose2D& o = sim.odometryPose(0);
    ASSERT_NEAR(o.x, s, 1e-9);
    ASSERT_NEAR(o.y, 0.0, 1e-9);
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(sim.state(0).v, v, 1e-12);
}

TEST(Kinematics, CircleIsExact)
{
  SimulatorConfig config = exactConfig();
  config.limits.max_linear_acceleration = 1e9;  // no ramp: constant twist from the first step
  config.limits.max_angular_acceleration = 1e9;
  const double v = 0.4;
  const double w = 0.8;
  const double radius = v / w;
  const Pose2D start{-1.0, 0.5, 0.0};
  Simulator sim(config, {{"r", start}});
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k)  // 20 s: more than two laps
  {
    sim.setCommand(0, v, w);
    sim.step();
    const double t = sim.time();
    const Pose2D& p = sim.state(0).ground_truth;
    worst = std::max(worst, std::hypot(p.x - (start.x + radius * std::sin(w * t)),
                                       p.y - (start.y + radius * (1.0 - std::cos(w * t)))));
    ASSERT_NEAR(std::remainder(p.theta - w * t, 2.0 * M_PI), 0.0, 1e-9);
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Kinematics, CommandsAreClampedToTheLimits)
{
  SimulatorConfig config = exactConfig();
  config.limits.max_linear_speed = 0.75;
  config.limits.max_angular_speed = 1.5;
  Simulator sim(config, {{"r", {}}});
  for (int k = 0; k < 1000; ++k)
  {
    sim.setCommand(0, 5.0, -100.0);
    sim.step();
  }
  EXPECT_DOUBLE_EQ(sim.state(0).v, 0.75);
  EXPECT_DOUBLE_EQ(sim.state(0).omega, -1.5);
  // Angular acceleration limit: from -1.5 to +1.5 rad/s at 1.75 rad/s^2 takes 3/1.75 s.
  int steps_to_flip = 0;
  while (sim.state(0).omega < 1.5 && steps_to_flip < 1000)
  {
    sim.setCommand(0, 0.75, 100.0);
    sim.step();
    ++steps_to_flip;
  }
  EXPECT_NEAR(steps_to_flip * config.step, 3.0 / 1.75, config.step + 1e-9);
}
