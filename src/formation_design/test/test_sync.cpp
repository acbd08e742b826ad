#include "formation_design/sync.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace formation_design
{
namespace
{
SyncAnswer answer(uint64_t period, std::vector<std::pair<std::string, uint64_t>> published, bool final = true)
{
  SyncAnswer a;
  a.node = "node";
  a.period = period;
  a.stamp_ns = static_cast<int64_t>(period) * 50000000;
  a.final = final;
  a.published = std::move(published);
  return a;
}

// The stand-ins of a decentralized robot: what a safety layer waits for.
TEST(SyncGate, WaitsForEveryProducerAndEveryAnnouncedMessage)
{
  SyncGate gate;
  gate.addProducer("/sim/sync");
  gate.addProducer("/robot1/observer_controller/sync");
  gate.addInput("/robot1/sonar");
  gate.addInput("/robot1/safety_demand");
  std::string missing;
  EXPECT_FALSE(gate.ready(0, &missing));
  EXPECT_NE(missing.find("none yet"), std::string::npos) << missing;

  gate.onAnswer("/sim/sync", answer(0, {{"/robot1/sonar", 2}, {"/robot2/sonar", 5}}));
  gate.onAnswer("/robot1/observer_controller/sync", answer(0, {{"/robot1/safety_demand", 1}}, false));
  EXPECT_FALSE(gate.ready(0, &missing));
  EXPECT_EQ(missing,
            "/robot1/safety_demand: 0 of 1 messages (announced by /robot1/observer_controller/sync for period 0)");
  gate.onMessage("/robot1/safety_demand");
  EXPECT_FALSE(gate.ready(0, &missing));
  EXPECT_EQ(missing, "/robot1/sonar: 0 of 2 messages (announced by /sim/sync for period 0)");
  gate.onMessage("/robot1/sonar");
  gate.onMessage("/robot2/sonar");  // not an input: not counted, not needed
  EXPECT_FALSE(gate.ready(0, &missing));
  EXPECT_EQ(missing, "/robot1/sonar: 1 of 2 messages (announced by /sim/sync for period 0)");
  gate.onMessage("/robot1/sonar");
  EXPECT_TRUE(gate.ready(0, &missing));
  EXPECT_FALSE(gate.ready(1, &missing));
  EXPECT_EQ(gate.stampOf(0), 0);
  EXPECT_EQ(gate.received("/robot2/sonar"), 0u);
}

TEST(SyncGate, LaggedProducerNeedsOnlyThePeriodBefore)
{
  SyncGate gate;
  gate.addProducer("/sim/sync");
  gate.addProducer("/robot1/observer_controller/sync", 1);
  gate.addInput("/robot1/observer_state");
  gate.onAnswer("/sim/sync", answer(0, {}));
  EXPECT_TRUE(gate.ready(0));  // nothing before the first period
  gate.onAnswer("/sim/sync", answer(1, {}));
  EXPECT_FALSE(gate.ready(1));
  gate.onAnswer("/robot1/observer_controller/sync", answer(0, {{"/robot1/observer_state", 1}}));
  EXPECT_FALSE(gate.ready(1));
  gate.onMessage("/robot1/observer_state");
  EXPECT_TRUE(gate.ready(1));
  EXPECT_EQ(gate.stampOf(1), 50000000);
}

TEST(SyncGate, FinalProducerIgnoresPartialAnswersAndOldOnesNeverWin)
{
  SyncGate gate;
  gate.addProducer("/robot1/observer_controller/sync", 0, true);
  gate.onAnswer("/robot1/observer_controller/sync", answer(3, {}, false));
  std::string missing;
  EXPECT_FALSE(gate.ready(3, &missing));
  EXPECT_NE(missing.find("answer for period 3 (none yet)"), std::string::npos) << missing;
  gate.onAnswer("/robot1/observer_controller/sync", answer(3, {}));
  EXPECT_TRUE(gate.ready(3));
  gate.onAnswer("/robot1/observer_controller/sync", answer(2, {}));  // a re-delivery of an older answer
  EXPECT_TRUE(gate.ready(3));
  gate.onAnswer("/someone/else", answer(9, {}));  // not a producer
  EXPECT_FALSE(gate.ready(4, &missing));
  EXPECT_NE(missing.find("(last: 3)"), std::string::npos) << missing;
}

TEST(SyncGate, IdsCountTheNewestNotTheDeliveries)
{
  SyncGate gate;
  gate.addProducer("/formation_sequencer/sync");
  gate.addInput("/platoon/command");
  gate.onAnswer("/formation_sequencer/sync", answer(10, {{"/platoon/command", 2}}));
  gate.onMessageId("/platoon/command", 1);
  gate.onMessageId("/platoon/command", 1);  // latched again
  EXPECT_FALSE(gate.ready(10));
  gate.onMessageId("/platoon/command", 2);
  EXPECT_TRUE(gate.ready(10));
  EXPECT_THROW(gate.addProducer("/x", 2), std::invalid_argument);
}

TEST(SyncGate, SecondStageProducersAreAwaitedOnlyAtTheSecondStage)
{
  // An observer controller: its demand needs the simulator; its observer also needs its layer's answer.
  SyncGate gate;
  gate.addProducer("/sim/sync");
  gate.addProducer("/robot1/safety_layer/sync", 0, false, 1);
  gate.addInput("/robot1/safety_applied");
  gate.onAnswer("/sim/sync", answer(0, {}));
  EXPECT_TRUE(gate.ready(0, nullptr, 0));
  std::string missing;
  EXPECT_FALSE(gate.ready(0, &missing, 1));
  EXPECT_NE(missing.find("/robot1/safety_layer/sync"), std::string::npos) << missing;
  gate.onAnswer("/robot1/safety_layer/sync", answer(0, {{"/robot1/safety_applied", 1}}));
  EXPECT_FALSE(gate.ready(0, nullptr, 1));
  gate.onMessage("/robot1/safety_applied");
  EXPECT_TRUE(gate.ready(0, nullptr, 1));
}

struct FakeKeyValue
{
  std::string key, value;
};
struct FakeStatus
{
  unsigned char level = 2;
  std::string name, message, hardware_id;
  std::vector<FakeKeyValue> values;
};

TEST(SyncAnswer, RoundTripsThroughADiagnosticStatus)
{
  SyncAnswer a = answer(123456789012ULL, {{"/robot1/cmd_vel", 17}, {"/robot1/safety_applied", 16}}, false);
  a.node = "/robot1/safety_layer";
  a.robot = "robot1";
  a.compute_ns = 12345;
  FakeStatus status;
  toStatus(a, &status);
  EXPECT_EQ(status.level, 0);
  EXPECT_EQ(status.message, "period 123456789012 partial");
  SyncAnswer b;
  std::string error;
  ASSERT_TRUE(fromStatus(status, &b, &error)) << error;
  EXPECT_EQ(b.node, a.node);
  EXPECT_EQ(b.robot, a.robot);
  EXPECT_EQ(b.period, a.period);
  EXPECT_EQ(b.stamp_ns, a.stamp_ns);
  EXPECT_FALSE(b.final);
  EXPECT_EQ(b.compute_ns, 12345);
  EXPECT_EQ(b.published, a.published);  // compute_ns is not a topic
  uint64_t value = 0;
  EXPECT_TRUE(b.count("/robot1/cmd_vel", &value));
  EXPECT_EQ(value, 17u);
  EXPECT_FALSE(b.count("/robot2/cmd_vel", &value));
}

TEST(SyncAnswer, MalformedStatusIsRefusedWithAReason)
{
  FakeStatus status;
  status.values = {{"period", "3"}, {"stamp_ns", "0"}, {"final", "1"}, {"/robot1/cmd_vel", "-1"}};
  SyncAnswer b;
  std::string error;
  EXPECT_FALSE(fromStatus(status, &b, &error));
  EXPECT_EQ(error, "value of '/robot1/cmd_vel' is not a count: '-1'");
  status.values = {{"period", "3"}, {"final", "1"}};
  EXPECT_FALSE(fromStatus(status, &b, &error));
  EXPECT_EQ(error, "a sync answer needs the values period, stamp_ns and final");
  status.values = {{"period", "99999999999999999999999"}, {"stamp_ns", "0"}, {"final", "1"}};
  EXPECT_FALSE(fromStatus(status, &b, &error));
}

}  // namespace
}  // namespace formation_design
