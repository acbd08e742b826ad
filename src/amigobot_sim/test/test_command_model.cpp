// The command model (SimulatorConfig::command_model): what a driver sends over the protocol and what the firmware
// does with it. Figures from docs/simulator.md, "Command model".
#include <gtest/gtest.h>

#include <cmath>

#include "amigobot_sim/simulator.h"

using namespace amigobot_sim;

namespace
{
constexpr double DEG = M_PI / 180.0;

SimulatorConfig protocolConfig(bool carry)
{
  SimulatorConfig config;
  config.odometry_noise.enabled = false;
  config.sonar.rate = 0.0;
  config.command_model.protocol = true;
  config.command_model.resolution.carry = carry;
  return config;
}

/// Commands (v, w) every 0.05 s (a controller at 20 Hz) for `seconds`; returns the heading turned [rad].
double turnFor(Simulator& sim, double v, double w, double seconds)
{
  const double start = sim.state(0).ground_truth.theta;
  const int periods = static_cast<int>(std::lround(seconds / 0.05));
  for (int k = 0; k < periods; ++k)
  {
    sim.setCommand(0, v, w);
    sim.runUntil(sim.time() + 0.05);
  }
  return sim.state(0).ground_truth.theta - start;
}
}  // namespace

TEST(CommandModel, SmallTurnRateIsLostWithoutCarryingAndKeptWithIt)
{
  // 0.3 deg/s for 20 s: 6 deg asked. Rounded alone every RVEL is 0; carried, the mean is 0.3 deg/s.
  Simulator rounding(protocolConfig(false), {{"a", {0.0, 0.0, 0.0}}});
  Simulator carrying(protocolConfig(true), {{"a", {0.0, 0.0, 0.0}}});
  EXPECT_NEAR(turnFor(rounding, 0.3, 0.3 * DEG, 20.0), 0.0, 1e-12);
  // Within one whole unit over one SIP latency and a half-unit of carry: |error| < (0.1 + 0.05) s * 1 deg/s.
  EXPECT_NEAR(turnFor(carrying, 0.3, 0.3 * DEG, 20.0), 6.0 * DEG, 0.15 * DEG);
  EXPECT_NEAR(carrying.state(0).sent_omega / DEG, std::round(carrying.state(0).sent_omega / DEG), 1e-12);
}

TEST(CommandModel, SentIsWholeMillimetresAndDegreesPerSecond)
{
  Simulator sim(protocolConfig(true), {{"a", {0.0, 0.0, 0.0}}});
  sim.setCommand(0, 0.12345, 10.4 * DEG);
  EXPECT_NEAR(sim.state(0).sent_v, 0.123, 1e-12);
  EXPECT_NEAR(sim.state(0).sent_omega, 10.0 * DEG, 1e-12);
  sim.setCommand(0, 0.12345, 10.4 * DEG);  // the remainders carried: 123.45 + 0.45 -> 124, 10.4 + 0.4 -> 11
  EXPECT_NEAR(sim.state(0).sent_v, 0.124, 1e-12);
  EXPECT_NEAR(sim.state(0).sent_omega, 11.0 * DEG, 1e-12);
  sim.setCommand(0, 0.0, 0.0);
  EXPECT_EQ(sim.state(0).sent_v, 0.0);
  EXPECT_EQ(sim.state(0).sent_omega, 0.0);
}

TEST(CommandModel, FirmwareActsOneSipCycleLaterWithItsAccelerations)
{
  SimulatorConfig config = protocolConfig(true);
  config.limits.max_linear_acceleration = 10.0;  // the design's would be faster: the firmware's 0.3 m/s^2 rules
  Simulator sim(config, {{"a", {0.0, 0.0, 0.0}}});
  sim.setCommand(0, 0.3, 0.0);
  sim.runUntil(0.1);
  EXPECT_EQ(sim.state(0).v, 0.0);  // not yet: 0.1 s latency
  EXPECT_EQ(sim.state(0).ground_truth.x, 0.0);
  sim.setCommand(0, 0.3, 0.0);
  sim.runUntil(0.6);
  EXPECT_NEAR(sim.state(0).v, 0.3 * 0.5, 1e-9);  // 0.5 s at 0.3 m/s^2 after it took effect at t = 0.1
}

TEST(CommandModel, IdealExecutesTheCommandExactly)
{
  SimulatorConfig config = protocolConfig(true);
  config.command_model.protocol = false;
  Simulator sim(config, {{"a", {0.0, 0.0, 0.0}}});
  sim.setCommand(0, 0.12345, 0.3 * DEG);
  EXPECT_EQ(sim.state(0).sent_v, 0.12345);
  EXPECT_EQ(sim.state(0).sent_omega, 0.3 * DEG);
  sim.step();
  EXPECT_GT(sim.state(0).v, 0.0);  // from the next step
}

TEST(CommandModel, FailingARobotDropsWhatWasSentButNotActedOn)
{
  Simulator sim(protocolConfig(true), {{"a", {0.0, 0.0, 0.0}}});
  sim.setCommand(0, 0.3, 0.0);
  ASSERT_TRUE(sim.failRobot("a", "stall").success);
  ASSERT_TRUE(sim.reviveRobot("a").success);
  sim.runUntil(1.0);
  EXPECT_EQ(sim.state(0).v, 0.0);
  EXPECT_EQ(sim.state(0).ground_truth.x, 0.0);
}

TEST(CommandModel, InvalidModelIsRefusedByName)
{
  SimulatorConfig config = protocolConfig(true);
  config.command_model.latency = -0.1;
  EXPECT_THROW(validate(config), std::invalid_argument);
  config.command_model.latency = 0.1;
  config.command_model.trans_accel = 0.0;
  EXPECT_THROW(validate(config), std::invalid_argument);
}
