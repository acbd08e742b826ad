// The sonar safety layer (formation_control_core, no ROS) and the observer's correction by the applied input.
#include "formation_control/design.h"
#include "formation_control/observer_controller.h"
#include "formation_control/safety_layer.h"

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

namespace formation_control
{
namespace
{
constexpr double INF = std::numeric_limits<double>::infinity();
constexpr double NAN_VALUE = std::numeric_limits<double>::quiet_NaN();

SonarReadings noEchoes()
{
  SonarReadings readings;
  for (auto& r : readings)
  {
    r.range = INF;
    r.age = 0.0;
  }
  return readings;
}

/// The reading each transducer would give of a wall perpendicular to the robot's heading at `distance` [m] from
/// the centre, ahead (distance > 0) or behind (< 0): the nearest point of the wall inside its cone.
SonarReadings wall(double distance, double beam_width = 30.0 * M_PI / 180.0)
{
  SonarReadings readings = noEchoes();
  const auto mounts = formation_design::amigobotSonarMounts();
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    const double gap = distance > 0.0 ? distance - mounts[k].x : mounts[k].x - distance;  // along the normal
    const double normal = distance > 0.0 ? 0.0 : M_PI;
    double off = std::abs(std::remainder(mounts[k].heading - normal, 2.0 * M_PI));
    off = std::max(0.0, off - beam_width / 2.0);  // the ray closest to the normal
    if (off < M_PI / 2.0 - 1e-6 && gap > 0.0)
    {
      readings[k].range = std::min(5.0, gap / std::cos(off));
      readings[k].range = readings[k].range >= 5.0 ? INF : readings[k].range;
    }
  }
  return readings;
}

SafetyConfig config(double max_speed = 1.0)
{
  SafetyConfig c;
  c.limits.max_linear_speed = max_speed;
  c.ahead_turn_rate = 0.0;  // keep-right has its own test
  return c;
}

TEST(SafetyLayer, KeepsRightBeforeAnObstacleAhead)
{
  SafetyConfig c = config();
  c.ahead_turn_rate = 0.5;
  const SafetyLayer layer(c);
  const SafetyOutput out = layer.filter({0.3, 0.0}, wall(0.4), 0.3);
  EXPECT_LT(out.command.angular, 0.0) << out.text;
  EXPECT_NE(out.text.find("keeping right"), std::string::npos) << out.text;
  EXPECT_FALSE(layer.filter({0.3, 0.0}, wall(3.0), 0.3).command.angular < 0.0);  // keep-right is off by default
}

TEST(SafetyLayer, PassesTheDemandThroughWhenNothingIsNear)
{
  const SafetyLayer layer(config());
  const SafetyOutput out = layer.filter({0.5, 0.2}, noEchoes(), 0.5);
  EXPECT_FALSE(out.intervened());
  EXPECT_DOUBLE_EQ(out.command.linear, 0.5);
  EXPECT_DOUBLE_EQ(out.command.angular, 0.2);
  EXPECT_EQ(out.text, "");
}

TEST(SafetyLayer, StoppingSpeedLeavesTheMarginAfterLatencyAndBraking)
{
  const SafetyConfig c = config();
  const SafetyLayer layer(c);
  for (double d : {0.2, 0.5, 1.0, 3.0})
  {
    const double v = layer.stoppingSpeed(d);
    EXPECT_NEAR(v * c.latency + v * v / (2.0 * c.deceleration), std::max(0.0, d - c.margin), 1e-12) << d;
  }
  EXPECT_EQ(layer.stoppingSpeed(c.margin), 0.0);
  EXPECT_EQ(layer.stoppingSpeed(-1.0), 0.0);
  EXPECT_EQ(layer.stoppingSpeed(NAN_VALUE), 0.0);
  EXPECT_EQ(layer.stoppingSpeed(INF), INF);
}

TEST(SafetyLayer, LimitsTheForwardSpeedBeforeAWallAhead)
{
  const SafetyLayer layer(config());
  const SafetyOutput out = layer.filter({1.0, 0.0}, wall(1.0), 1.0);
  EXPECT_TRUE(out.reasons & SAFETY_OBSTACLE_AHEAD) << out.text;
  // The free travel is at most the true 1.0 - 0.18 m, and never far less (the cone's worst case).
  EXPECT_LE(out.distance_ahead, 1.0 - 0.18 + 1e-9);
  EXPECT_GT(out.distance_ahead, 0.6);
  EXPECT_LT(out.command.linear, 1.0);
  EXPECT_DOUBLE_EQ(out.command.linear, layer.stoppingSpeed(out.distance_ahead));
  EXPECT_NE(out.text.find("obstacle ahead"), std::string::npos);
  // Reversing away from the wall is untouched.
  EXPECT_FALSE(layer.filter({-0.3, 0.0}, wall(1.0), 0.0).intervened());
}

TEST(SafetyLayer, TakesOffTheTravelSinceTheReading)
{
  const SafetyLayer layer(config());
  SonarReadings readings = wall(2.0);
  const double fresh = layer.filter({1.0, 0.0}, readings, 1.0).distance_ahead;
  for (auto& r : readings)
  {
    r.age = 0.2;
  }
  EXPECT_NEAR(layer.filter({1.0, 0.0}, readings, 1.0).distance_ahead, fresh - 0.2, 1e-12);
}

TEST(SafetyLayer, AnApproachingObstacleSharesTheGap)
{
  const SafetyLayer layer(config());
  SonarReadings readings = wall(3.0);
  const SafetyOutput still = layer.filter({1.0, 0.0}, readings, 0.5);
  for (auto& r : readings)
  {
    r.closing_speed = r.range < INF ? 1.5 : NAN_VALUE;  // closing at 1.5 m/s while the robot does 0.5
  }
  const SafetyOutput moving = layer.filter({1.0, 0.0}, readings, 0.5);
  EXPECT_NEAR(moving.distance_ahead, 0.5 * still.distance_ahead, 1e-12);
  EXPECT_NE(moving.text.find("approaching obstacle ahead"), std::string::npos) << moving.text;
  for (auto& r : readings)
  {
    r.closing_speed = 0.5;  // only the robot's own motion
  }
  EXPECT_NEAR(layer.filter({1.0, 0.0}, readings, 0.5).distance_ahead, still.distance_ahead, 1e-12);
}

/// A kinematic robot (the simulator's ramp at the acceleration limit) driven at `speed` towards a wall, sonar fired
/// every 0.1 s, control at 20 Hz: where does it stop?
double stopGap(double speed, double wall_distance, double sign)
{
  SafetyConfig c = config(std::max(1.0, speed));
  const SafetyLayer layer(c);
  double x = 0.0, v = 0.0, cmd = 0.0;
  SonarReadings readings = noEchoes();
  const double dt = 0.01;
  for (int step = 0; step < 3000; ++step)
  {
    const double t = step * dt;
    for (auto& r : readings)
    {
      r.age += dt;
    }
    if (step % 10 == 0)
    {
      const SonarReadings now = wall(sign * (wall_distance - sign * x));
      for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
      {
        readings[k] = {now[k].range, 0.0};
      }
    }
    if (step % 5 == 0)
    {
      cmd = layer.filter({sign * speed, 0.0}, readings, cmd).command.linear;
    }
    const double dv =
        std::clamp(cmd - v, -c.limits.max_linear_acceleration * dt, c.limits.max_linear_acceleration * dt);
    x += (v + 0.5 * dv) * dt;
    v += dv;
    (void)t;
  }
  EXPECT_NEAR(v, 0.0, 1e-9);
  return wall_distance - sign * x - c.robot_radius;  // surface to wall
}

TEST(SafetyLayer, AKinematicRobotAtTopSpeedStopsShortOfAWall)
{
  for (double speed : {0.75, 1.0})
  {
    const double gap = stopGap(speed, 4.0, 1.0);
    std::cout << "kinematic robot at " << speed << " m/s towards a wall: stops " << gap << " m short" << std::endl;
    EXPECT_GE(gap, 0.05) << speed;
    EXPECT_LT(gap, 0.5) << speed;
  }
  const double reverse = stopGap(0.5, 3.0, -1.0);
  std::cout << "kinematic robot reversing at 0.5 m/s towards a wall: stops " << reverse << " m short" << std::endl;
  EXPECT_GE(reverse, 0.05);
}

TEST(SafetyLayer, SlowsAndTurnsAwayFromAnEchoCloseAtASideWhenAskedTo)
{
  SafetyConfig c = config();
  c.side_slowdown = 0.6;
  c.side_turn_rate = 0.6;
  const SafetyLayer layer(c);
  SonarReadings left = noEchoes();
  left[0].range = 0.1;  // the left transducer: something 0.1 m from its face
  const SafetyOutput out = layer.filter({0.4, 0.0}, left, 0.4);
  EXPECT_TRUE(out.reasons & SAFETY_OBSTACLE_SIDE) << out.text;
  EXPECT_LT(out.command.linear, 0.4);
  EXPECT_LT(out.command.angular, 0.0);  // away from the left: clockwise
  SonarReadings right = noEchoes();
  right[5].range = 0.1;
  EXPECT_GT(layer.filter({0.4, 0.0}, right, 0.4).command.angular, 0.0);
  // Turning in place is not touched.
  EXPECT_FALSE(layer.filter({0.0, 0.5}, left, 0.0).intervened());
}

// A neighbour abreast 0.15 m from the left transducer's face (about 0.08 m from the robot's surface): driving
// straight past it, or turning away, sweeps nothing of it; turning towards it at a radius of 0.5 m sweeps it.
TEST(SafetyLayer, SlowsOnlyForASideEchoThatTheDemandedArcSweeps)
{
  const SafetyLayer layer(config());
  SonarReadings left = noEchoes();
  left[0].range = 0.15;
  const SafetyOutput straight = layer.filter({0.4, 0.0}, left, 0.4);
  EXPECT_FALSE(straight.intervened()) << straight.text;
  EXPECT_FALSE(layer.filter({0.4, -0.8}, left, 0.4).intervened());
  const SafetyOutput towards = layer.filter({0.4, 0.8}, left, 0.4);
  EXPECT_TRUE(towards.reasons & SAFETY_OBSTACLE_AHEAD) << towards.text;
  EXPECT_LT(towards.command.linear, 0.2) << towards.text;
  EXPECT_DOUBLE_EQ(towards.command.angular, 0.8);  // turning is never limited: it sweeps nothing
  // What the layer applies passes unchanged: its own arc stops in time.
  EXPECT_FALSE(layer.filter(towards.command, left, towards.command.linear).intervened());
}

// A wall 1.0 m ahead limits a robot driving at it; a hard turn away (radius 0.5 m) never reaches it (its centre
// stays within 0.5 m of the start along the wall's normal, its surface within 0.73 m).
TEST(SafetyLayer, AWallAheadDoesNotLimitAHardTurnAwayFromIt)
{
  const SafetyLayer layer(config());
  const SonarReadings ahead = wall(1.0);
  EXPECT_LT(layer.filter({1.0, 0.0}, ahead, 1.0).command.linear, 1.0);
  const SafetyOutput turning = layer.filter({0.5, -1.0}, ahead, 0.5);
  EXPECT_FALSE(turning.intervened()) << turning.text;
}

// An echo 0.6 m from the front-right transducer (-15 deg) while the robot turns left at 0.45 rad/s, as on the outer
// lane of a corner with the wall ahead to the right: at the demanded 0.6 m/s the arc (radius 1.33 m) still grazes
// it, slower the same turn rate bends the arc away. The layer keeps the fastest speed whose own arc can stop in
// time (more than a straight approach allows), and that command then passes unchanged.
TEST(SafetyLayer, KeepsTheSpeedWhoseOwnArcStopsInTime)
{
  const SafetyLayer layer(config());
  SonarReadings right_ahead = noEchoes();
  right_ahead[3].range = 0.6;
  const SafetyOutput straight = layer.filter({0.6, 0.0}, right_ahead, 0.6);
  const SafetyOutput turning = layer.filter({0.6, 0.45}, right_ahead, 0.6);
  std::cout << "echo 0.6 m ahead-right: straight " << straight.command.linear << " m/s, turning left at 0.45 rad/s "
            << turning.command.linear << " m/s (" << turning.text << ")" << std::endl;
  EXPECT_TRUE(straight.reasons & SAFETY_OBSTACLE_AHEAD) << straight.text;
  EXPECT_TRUE(turning.reasons & SAFETY_OBSTACLE_AHEAD) << turning.text;
  EXPECT_LT(turning.command.linear, 0.6);
  EXPECT_GT(turning.command.linear, straight.command.linear + 0.05);
  EXPECT_DOUBLE_EQ(turning.command.angular, 0.45);
  const SafetyOutput again = layer.filter(turning.command, right_ahead, turning.command.linear);
  EXPECT_FALSE(again.intervened()) << again.text;
}

// Held by a wall 0.3 m ahead while the demand drives straight at it: after yield_after the robot turns right
// (whatever turn was demanded) for yield_duration, as fast forward as that arc allows, then obeys the demand again.
TEST(SafetyLayer, AHeldRobotGivesWayByTurningRight)
{
  SafetyLayer layer(config());
  const SafetyConfig& c = layer.config();
  const SonarReadings ahead = wall(0.3);
  const double dt = 0.05;
  double t = dt;
  SafetyOutput out;
  for (; t < c.yield_after - 0.5 * dt; t += dt)  // held for t after this step
  {
    out = layer.step({0.3, 0.1}, ahead, 0.0, dt);
    ASSERT_FALSE(out.reasons & SAFETY_YIELD) << "t = " << t;
    ASSERT_LT(out.command.linear, c.yield_speed);
    ASSERT_DOUBLE_EQ(out.command.angular, 0.1);
  }
  int yielding = 0;
  for (; t < c.yield_after + c.yield_duration + 0.5; t += dt)
  {
    out = layer.step({0.3, 0.1}, ahead, 0.0, dt);
    if (out.reasons & SAFETY_YIELD)
    {
      ++yielding;
      EXPECT_DOUBLE_EQ(out.command.angular, -c.yield_turn_rate) << out.text;
      EXPECT_NE(out.text.find("giving way"), std::string::npos) << out.text;
    }
  }
  EXPECT_NEAR(yielding * dt, c.yield_duration, 1.5 * dt);
  // Free again: the demand passes; a gap in the commands (more than 1 s) forgets the time held.
  EXPECT_FALSE(layer.step({0.3, 0.1}, noEchoes(), 0.3, dt).intervened());
  for (int i = 0; i < 20; ++i)
  {
    layer.step({0.3, 0.1}, ahead, 0.0, dt);
  }
  EXPECT_FALSE(layer.step({0.3, 0.1}, ahead, 0.0, 5.0).reasons & SAFETY_YIELD);
  // Off with yield_after = 0.
  SafetyConfig off = config();
  off.yield_after = 0.0;
  SafetyLayer never(off);
  for (int i = 0; i < 200; ++i)
  {
    ASSERT_FALSE(never.step({0.3, 0.1}, ahead, 0.0, dt).reasons & SAFETY_YIELD);
  }
}

TEST(SafetyLayer, LateDemandsLengthenTheLatencyAssumed)
{
  SafetyLayer layer(config());
  const SafetyConfig& c = layer.config();
  const SonarReadings ahead = wall(1.0);
  const double on_time = layer.step({1.0, 0.0}, ahead, 1.0, 0.05).command.linear;
  EXPECT_DOUBLE_EQ(layer.latency(), c.latency);  // at the 20 Hz rate: the configured latency
  EXPECT_DOUBLE_EQ(on_time, layer.stoppingSpeed(layer.filter({1.0, 0.0}, ahead, 1.0).distance_ahead));
  // A demand 0.4 s after the previous one: the robot may run 0.4 s on this command too.
  const SafetyOutput late = layer.step({1.0, 0.0}, ahead, 1.0, 0.4);
  EXPECT_DOUBLE_EQ(layer.latency(), 0.4 + 0.5 * c.latency);
  EXPECT_LT(late.command.linear, on_time - 0.05);
  // The stop still leaves the margin with that latency (v T + v^2 / 2a = d - margin).
  const double v = late.command.linear;
  EXPECT_NEAR(v * layer.latency() + v * v / (2.0 * c.deceleration), late.distance_ahead - c.margin, 1e-12);
  EXPECT_NE(late.text.find("latency 0.500 s assumed"), std::string::npos) << late.text;
  // Back on time, the memory fades: after latency_memory the assumption has shrunk by e, after 5 of it, gone.
  double t = 0.0;
  for (; t < c.latency_memory - 1e-9; t += 0.05)
  {
    layer.step({1.0, 0.0}, ahead, 1.0, 0.05);
  }
  EXPECT_NEAR(layer.latency(), 0.4 / std::exp(1.0) + 0.5 * c.latency, 0.01);
  for (; t < 5.0 * c.latency_memory; t += 0.05)
  {
    layer.step({1.0, 0.0}, ahead, 1.0, 0.05);
  }
  EXPECT_DOUBLE_EQ(layer.latency(), c.latency);
  EXPECT_DOUBLE_EQ(layer.step({1.0, 0.0}, ahead, 1.0, 0.05).command.linear, on_time);
  // A gap over a second is a restart, not a late demand.
  layer.step({1.0, 0.0}, ahead, 1.0, 5.0);
  EXPECT_DOUBLE_EQ(layer.latency(), c.latency);
}

TEST(SafetyLayer, NeverReversesIntoWhatTheRearSonarsSee)
{
  const SafetyLayer layer(config());
  const SafetyOutput near = layer.filter({-0.5, 0.0}, wall(-0.3), -0.5);
  EXPECT_TRUE(near.reasons & SAFETY_OBSTACLE_BEHIND) << near.text;
  EXPECT_DOUBLE_EQ(near.command.linear, 0.0);
  const SafetyOutput far = layer.filter({-0.5, 0.0}, wall(-1.0), -0.5);
  EXPECT_LT(far.command.linear, 0.0);
  EXPECT_GT(far.command.linear, -0.5);
  EXPECT_FALSE(layer.filter({0.5, 0.0}, wall(-0.3), 0.5).intervened());
}

TEST(SafetyLayer, StaleSonarsHoldTheDirectionTheyGuard)
{
  const SafetyLayer layer(config());
  SonarReadings readings = noEchoes();
  readings[2].age = 1.0;  // a front transducer older than the timeout
  SafetyOutput out = layer.filter({0.5, 0.1}, readings, 0.5);
  EXPECT_EQ(out.reasons, SAFETY_STALE_FRONT) << out.text;
  EXPECT_EQ(out.command.linear, 0.0);
  EXPECT_EQ(out.command.angular, 0.1);
  EXPECT_NE(out.text.find("stale front sonar"), std::string::npos);
  EXPECT_FALSE(layer.filter({-0.2, 0.0}, readings, 0.0).intervened());
  readings = noEchoes();
  readings[6].age = INF;  // never heard
  out = layer.filter({-0.2, 0.0}, readings, 0.0);
  EXPECT_EQ(out.reasons, SAFETY_STALE_REAR);
  EXPECT_EQ(out.command.linear, 0.0);
  EXPECT_FALSE(layer.filter({0.2, 0.0}, readings, 0.0).intervened());
}

TEST(SafetyLayer, NonFiniteInputsGiveASafeState)
{
  const SafetyLayer layer(config());
  SafetyOutput out = layer.filter({NAN_VALUE, 0.0}, noEchoes(), 0.0);
  EXPECT_EQ(out.reasons, SAFETY_INVALID_DEMAND);
  EXPECT_EQ(out.command.linear, 0.0);
  EXPECT_EQ(out.command.angular, 0.0);
  out = layer.filter({0.1, INF}, noEchoes(), 0.0);
  EXPECT_EQ(out.reasons, SAFETY_INVALID_DEMAND);
  SonarReadings readings = noEchoes();
  readings[3].range = NAN_VALUE;
  out = layer.filter({0.3, 0.0}, readings, NAN_VALUE);
  EXPECT_TRUE(out.reasons & SAFETY_STALE_FRONT);
  EXPECT_EQ(out.command.linear, 0.0);
  readings = noEchoes();
  readings[3].range = -INF;  // closer than the minimum range
  out = layer.filter({0.3, 0.0}, readings, 0.3);
  EXPECT_TRUE(out.reasons & SAFETY_OBSTACLE_AHEAD);
  EXPECT_EQ(out.command.linear, 0.0);
  readings = noEchoes();
  readings[1].age = NAN_VALUE;
  EXPECT_TRUE(layer.filter({0.3, 0.0}, readings, 0.3).reasons & SAFETY_STALE_FRONT);
}

TEST(SafetyLayer, ClampsADemandBeyondTheLimits)
{
  const SafetyLayer layer(config(0.75));
  const SafetyOutput out = layer.filter({2.0, -9.0}, noEchoes(), 0.0);
  EXPECT_EQ(out.reasons, SAFETY_SPEED_LIMIT);
  EXPECT_DOUBLE_EQ(out.command.linear, 0.75);
  EXPECT_DOUBLE_EQ(out.command.angular, -config().limits.max_angular_speed);
}

TEST(SafetyLayer, ConfigurationProblemsAreNamed)
{
  SafetyConfig c = config();
  c.deceleration = 0.5;  // above the 0.3 m/s^2 limit
  c.margin = -0.1;
  c.sonar_timeout = NAN_VALUE;
  const std::string problems = c.validate();
  EXPECT_NE(problems.find("deceleration = 0.5 must be"), std::string::npos) << problems;
  EXPECT_NE(problems.find("margin = -0.1"), std::string::npos) << problems;
  EXPECT_NE(problems.find("sonar_timeout"), std::string::npos) << problems;
  EXPECT_THROW(SafetyLayer{c}, std::invalid_argument);
  EXPECT_EQ(config().validate(), "");
}

TEST(SafetyLayer, DescribesEveryReason)
{
  EXPECT_EQ(describeReasons(SAFETY_NONE), "");
  EXPECT_EQ(describeReasons(SAFETY_OBSTACLE_AHEAD | SAFETY_STALE_REAR), "obstacle ahead, stale rear sonar");
}

// ---- The observer integrates what the safety layer applied (ObserverController::correctApplied) ----

Design paperDesign()
{
  Design design;
  std::string error;
  EXPECT_TRUE(loadDesignFile(std::string(FIXTURE_DIR) + "/paper_section4_p1.yaml", &design, &error)) << error;
  return design;
}

TEST(CorrectApplied, OneStepMatchesTheReferenceIntegrationOfTheAppliedInput)
{
  const Design design = paperDesign();
  ObserverController controller(design, 0);
  const Vector s = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  const Vector y = design.C[0] * s;
  const double dt = 0.05;
  controller.resetApplied({design.nominal_speed, 0.0});
  const ControllerStep step = controller.step(y, dt);
  const VelocityCommand safety{step.applied.linear - 0.3, step.applied.angular + 0.2};
  controller.correctApplied(safety);
  ZohDiscretisation zoh;
  zoh.compute(design.observers[0].E, dt);
  const ObserverGains& g = design.observers[0];
  const Eigen::Vector2d u(safety.linear - design.nominal_speed, safety.angular);
  const Vector z0 = Vector::Constant(1, s(3));  // L pinv(C) y for this design
  const Vector expected = zoh.Ad * z0 + zoh.Gamma * (g.L * design.B[0] * u + g.G * y);
  EXPECT_NEAR((controller.observerState() - expected).norm(), 0.0, 1e-12);
  // The acceleration limits now ramp from what was applied.
  const ControllerStep next = controller.step(y, dt);
  EXPECT_LE(std::abs(next.applied.linear - safety.linear), design.limits.max_linear_acceleration * dt + 1e-12);
}

TEST(CorrectApplied, IgnoredBeforeTheFirstStepAndForNonFiniteCommands)
{
  const Design design = paperDesign();
  ObserverController controller(design, 0);
  controller.correctApplied({1.0, 1.0});
  EXPECT_EQ(controller.observerState().norm(), 0.0);
  const Vector y = design.C[0] * Vector::Constant(4, 0.1);
  controller.step(y, 0.05);
  const Vector z = controller.observerState();
  controller.correctApplied({NAN_VALUE, 0.0});
  EXPECT_EQ((controller.observerState() - z).norm(), 0.0);
}

/// A closed loop on the linear plant in which robot 0's input is overridden for 2 s (a safety intervention): the
/// observer with correctApplied follows the exact reference integration of the applied inputs to round-off, the
/// observer without it drifts by the intervention.
TEST(CorrectApplied, ObserverErrorStaysAtRoundOffWhileTheLayerIntervenes)
{
  const Design design = paperDesign();
  const double dt = 0.05;
  const ObserverGains& g = design.observers[0];
  ZohDiscretisation zoh;
  zoh.compute(g.E, dt);
  const Matrix lb = g.L * design.B[0];
  ObserverController corrected(design, 0), uncorrected(design, 0), other(design, 1);
  // Plant: exact ZOH of S' = A S + B u.
  const int n = design.stateCount();
  Matrix aug = Matrix::Zero(n + 4, n + 4);
  aug.topLeftCorner(n, n) = design.A * dt;
  aug.block(0, n, n, 2) = design.B[0] * dt;
  aug.block(0, n + 2, n, 2) = design.B[1] * dt;
  const Matrix e = aug.exp();
  const Matrix phi = e.topLeftCorner(n, n), gamma = e.topRightCorner(n, 4);
  Vector s = (Vector(4) << 0.3, -0.2, 0.5, -0.4).finished();
  Vector z_ref;
  double worst_corrected = 0.0, worst_uncorrected = 0.0;
  for (int k = 0; k < 200; ++k)
  {
    const Vector y0 = design.C[0] * s, y1 = design.C[1] * s;
    if (k == 0)
    {
      z_ref = g.L * design.C[0].completeOrthogonalDecomposition().pseudoInverse() * y0;
    }
    const ControllerStep a = corrected.step(y0, dt);
    uncorrected.step(y0, dt);
    const ControllerStep b = other.step(y1, dt);
    VelocityCommand applied = a.applied;
    if (k >= 40 && k < 80)  // the layer slows the robot and turns it
    {
      applied.linear = std::min(applied.linear, 0.5 * design.nominal_speed);
      applied.angular += 0.3;
      corrected.correctApplied(applied);
    }
    const Eigen::Vector2d u0(applied.linear - design.nominal_speed, applied.angular);
    z_ref = zoh.Ad * z_ref + zoh.Gamma * (lb * u0 + g.G * y0);
    worst_corrected = std::max(worst_corrected, (corrected.observerState() - z_ref).norm());
    worst_uncorrected = std::max(worst_uncorrected, (uncorrected.observerState() - z_ref).norm());
    Vector u(4);
    u << u0, b.applied.linear - design.nominal_speed, b.applied.angular;
    s = phi * s + gamma * u;
  }
  std::cout << "observer deviation from the reference integration of the applied input: with correctApplied "
            << worst_corrected << ", without " << worst_uncorrected << std::endl;
  EXPECT_GT(worst_uncorrected, 1e-2);
  EXPECT_LE(worst_corrected, 1e-6 * worst_uncorrected);
}

}  // namespace
}  // namespace formation_control
