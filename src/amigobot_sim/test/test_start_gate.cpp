// The start-paused decision: which topics, how many subscribers, when to report and when to give up.
#include <gtest/gtest.h>

#include "amigobot_sim/start_gate.h"

using amigobot_sim::expandRequirements;
using amigobot_sim::StartGate;
using amigobot_sim::StartGateOptions;
using amigobot_sim::SubscriberRequirement;

TEST(StartGate, RequirementsExpandPerRobotAndScaleWithTheRobotCount)
{
  StartGateOptions options;
  options.robot_topics = {{"ground_truth", 2}, {"odom", 1}, {"sonar/0", 0}};
  options.topics = {{"/platoon/state", {1, 1}}, {"/tf", {0, 0}}};
  const auto requirements = expandRequirements(options, {"r1", "r2", "r3"});
  ASSERT_EQ(requirements.size(), 7u);  // 3 robots x 2 topics, the broadcast; zero minimums left out
  EXPECT_EQ(requirements[0].topic, "r1/ground_truth");
  EXPECT_EQ(requirements[0].minimum, 2);
  EXPECT_EQ(requirements[1].topic, "r1/odom");
  EXPECT_EQ(requirements[5].topic, "r3/odom");
  EXPECT_EQ(requirements[6].topic, "/platoon/state");
  EXPECT_EQ(requirements[6].minimum, 4);  // one per robot (the controllers) plus one
}

TEST(StartGate, StartsWhenEveryCountIsReachedAndNamesWhatIsMissing)
{
  StartGate gate({{"r1/odom", 1}, {"/platoon/state", 3}}, 0.0, 2.0);
  std::string report;
  EXPECT_EQ(gate.update(0.0, {0, 3}, report), StartGate::Verdict::WAIT);
  EXPECT_EQ(report, "");  // the first report only after report_period
  EXPECT_EQ(gate.update(2.1, {0, 2}, report), StartGate::Verdict::WAIT);
  EXPECT_NE(report.find("r1/odom 0 of 1, /platoon/state 2 of 3"), std::string::npos) << report;
  EXPECT_NE(report.find("held at 0 for 2 s"), std::string::npos) << report;
  EXPECT_EQ(gate.update(2.2, {0, 2}, report), StartGate::Verdict::WAIT);
  EXPECT_EQ(report, "");  // not again before 4 s
  EXPECT_EQ(gate.update(4.0, {1, 2}, report), StartGate::Verdict::WAIT);
  EXPECT_EQ(report.find("r1/odom"), std::string::npos) << report;
  EXPECT_EQ(gate.update(4.1, {1, 4}, report), StartGate::Verdict::START);  // more than needed is fine
}

TEST(StartGate, WaitsForeverWithoutATimeoutAndGivesUpAfterOne)
{
  std::string report;
  StartGate forever({{"a", 1}}, 0.0, 2.0);
  EXPECT_EQ(forever.update(1e6, {0}, report), StartGate::Verdict::WAIT);
  StartGate limited({{"a", 1}}, 5.0, 2.0);
  EXPECT_EQ(limited.update(4.9, {0}, report), StartGate::Verdict::WAIT);
  EXPECT_EQ(limited.update(5.0, {0}, report), StartGate::Verdict::GIVE_UP);
  EXPECT_NE(report.find("start_timeout"), std::string::npos) << report;
  EXPECT_NE(report.find("a 0 of 1"), std::string::npos) << report;
  EXPECT_THROW(limited.update(6.0, {}, report), std::invalid_argument);
}

TEST(StartGate, NothingRequiredStartsAtOnce)
{
  std::string report;
  StartGate gate({}, 1.0, 2.0);
  EXPECT_EQ(gate.update(0.0, {}, report), StartGate::Verdict::START);
}
