// The shell's range rules without a roscore: every bad value is reported with its parameter's name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "amigobot_sim/sim_options.h"

using amigobot_sim::SimOptions;

TEST(SimOptions, DefaultsAreValid)
{
  EXPECT_EQ(SimOptions().validate(), "");
}

TEST(SimOptions, EveryBadValueIsNamed)
{
  SimOptions o;
  o.rate_factor = -2.0;
  o.publish_rate = 0.0;
  o.seed = 1.5;
  o.map_frame = "";
  o.start.start_timeout = -1.0;
  o.simulator.step = 0.5;
  o.sonar_beam_width_deg = 200.0;
  const std::string problems = o.validate();
  EXPECT_NE(problems.find("rate_factor = -2 is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("publish_rate = 0 is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("seed = 1.5 is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("map_frame = '' is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("start_timeout = -1 is invalid"), std::string::npos) << problems;
  // The simulator's own rules (validate(SimulatorConfig)) come through, with the first it finds named.
  EXPECT_NE(problems.find("step must be at most 0.1 s"), std::string::npos) << problems;
  EXPECT_EQ(std::count(problems.begin(), problems.end(), '\n'), 6) << problems;
}

TEST(SimOptions, SonarAnglesAreCheckedInDegreesAsGiven)
{
  SimOptions o;
  o.sonar_beam_width_deg = 200.0;
  EXPECT_NE(o.validate().find("sonar beam width must be below 180 deg"), std::string::npos) << o.validate();
  o.sonar_beam_width_deg = 20.0;
  o.applyDerived();
  EXPECT_NEAR(o.simulator.sonar.beam_width, 20.0 * M_PI / 180.0, 1e-15);
}

TEST(SimOptions, StartPausedNeedsSomethingToWaitForAndNoLockstep)
{
  SimOptions o;
  o.start.start_paused = true;
  EXPECT_NE(o.validate().find("nothing would be waited for"), std::string::npos) << o.validate();
  o.start.robot_topics["odom"] = 1;
  EXPECT_EQ(o.validate(), "");
  o.lockstep = true;
  EXPECT_NE(o.validate().find("start_paused = true is invalid with lockstep = true"), std::string::npos);
  o.lockstep = false;
  o.start.robot_topics["/odom"] = 1;
  o.start.topics["~private"] = {1, 0};
  o.start.topics["/platoon/state"] = {-1, 1};
  const std::string problems = o.validate();
  EXPECT_NE(problems.find("wait_for_robot_subscribers/'/odom' is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("wait_for_subscribers/'~private' is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("wait_for_subscribers//platoon/state = {fixed: -1, per_robot: 1} is invalid"),
            std::string::npos)
      << problems;
}

TEST(SimOptions, PublishingPeriodsInSteps)
{
  SimOptions o;
  o.simulator.step = 0.01;
  o.publish_rate = 50.0;
  EXPECT_EQ(o.publishEvery(), 2u);
  EXPECT_EQ(o.diagnosticsEvery(), 100u);
  o.publish_rate = 1000.0;  // faster than the physics: every step
  EXPECT_EQ(o.publishEvery(), 1u);
}

TEST(SimOptions, CommandModelIsCheckedByParameterName)
{
  SimOptions o;
  o.command_model = "exact";
  o.firmware_latency = -0.1;
  o.firmware_trans_accel = 0.0;
  o.firmware_rot_accel_deg = std::nan("");
  const std::string problems = o.validate();
  EXPECT_NE(problems.find("command_model = 'exact' is invalid: must be 'protocol'"), std::string::npos) << problems;
  EXPECT_NE(problems.find("firmware_latency = -0.1 is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("firmware_trans_accel = 0 is invalid"), std::string::npos) << problems;
  EXPECT_NE(problems.find("firmware_rot_accel_deg = nan is invalid"), std::string::npos) << problems;
  EXPECT_EQ(std::count(problems.begin(), problems.end(), '\n'), 4) << problems;
  o = SimOptions();
  o.command_model = "protocol";
  o.command_carry = false;
  o.firmware_latency = 0.2;
  o.applyDerived();
  EXPECT_TRUE(o.simulator.command_model.protocol);
  EXPECT_FALSE(o.simulator.command_model.resolution.carry);
  EXPECT_DOUBLE_EQ(o.simulator.command_model.latency, 0.2);
  EXPECT_NEAR(o.simulator.command_model.rot_accel, 100.0 * M_PI / 180.0, 1e-12);
}
