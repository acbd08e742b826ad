// Failing and reviving robots (Simulator::failRobot / reviveRobot): a stalled robot is still an obstacle for the
// others' sonar and collisions, a removed one is not; revival in place and at a pose; every bad request is refused
// and changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "amigobot_sim/simulator.h"
#include "amigobot_sim/start_gate.h"
#include "amigobot_sim/world.h"

using namespace amigobot_sim;

namespace
{
constexpr double INF = std::numeric_limits<double>::infinity();
constexpr double NaN = std::numeric_limits<double>::quiet_NaN();

SimulatorConfig quietConfig()
{
  SimulatorConfig config;
  config.odometry_noise.enabled = false;
  config.sonar.rate = 0.0;
  return config;
}

// Every transducer fires at every 0.1 s (all at once), so one step at a multiple of 0.1 s gives all eight.
SimulatorConfig sonarConfig()
{
  SimulatorConfig config = quietConfig();
  config.sonar.rate = 10.0;
  config.sonar.sequential = false;
  return config;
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

// Steps to the next 0.1 s firing and returns robot's readings of that step (transducer -> range; NaN: none).
std::vector<double> nextFiring(Simulator& sim, size_t robot)
{
  std::vector<double> ranges(AMIGOBOT_SONAR_COUNT, NaN);
  for (int k = 0; k < 10; ++k)
  {
    sim.step();
    if (!sim.lastSonarReadings().empty())
    {
      break;
    }
  }
  for (const SonarReading& reading : sim.lastSonarReadings())
  {
    if (reading.robot == robot)
    {
      ranges[reading.transducer] = reading.range;
    }
  }
  return ranges;
}

size_t readingsOf(const Simulator& sim, size_t robot)
{
  size_t count = 0;
  for (const SonarReading& reading : sim.lastSonarReadings())
  {
    count += reading.robot == robot ? 1 : 0;
  }
  return count;
}

// Front echo of robot a (at the origin, heading +x) from a disc of radius r centred at (d, 0): transducer 2 at
// (0.15, 0.03) looks at 15 deg with a 30 deg cone, so its cone's right edge is the ray y = 0.03 straight ahead,
// which meets the disc at x = d - sqrt(r^2 - 0.03^2).
double frontEcho(double d)
{
  return d - 0.150 - std::sqrt(AMIGOBOT_RADIUS * AMIGOBOT_RADIUS - 0.030 * 0.030);
}

// The fields a refused request must leave alone.
struct Snapshot
{
  explicit Snapshot(const Simulator& sim)
  {
    for (size_t i = 0; i < sim.robotCount(); ++i)
    {
      conditions.push_back(sim.condition(i));
      poses.push_back(sim.state(i).ground_truth);
      odometry.push_back(sim.odometryPose(i));
      failures.push_back(sim.state(i).failures);
    }
  }
  bool operator==(const Snapshot& other) const
  {
    if (conditions != other.conditions || failures != other.failures)
    {
      return false;
    }
    for (size_t i = 0; i < poses.size(); ++i)
    {
      const bool same = poses[i].x == other.poses[i].x && poses[i].y == other.poses[i].y &&
                        poses[i].theta == other.poses[i].theta && odometry[i].x == other.odometry[i].x &&
                        odometry[i].y == other.odometry[i].y && odometry[i].theta == other.odometry[i].theta;
      if (!same)
      {
        return false;
      }
    }
    return true;
  }
  std::vector<RobotCondition> conditions;
  std::vector<Pose2D> poses;
  std::vector<Pose2D> odometry;
  std::vector<uint64_t> failures;
};
}  // namespace

TEST(FailRobot, ModesParse)
{
  EXPECT_EQ(parseFailMode("stall"), FailMode::STALL);
  EXPECT_EQ(parseFailMode("remove"), FailMode::REMOVE);
  EXPECT_FALSE(parseFailMode(""));
  EXPECT_FALSE(parseFailMode("Stall"));
  EXPECT_FALSE(parseFailMode("kill"));
  EXPECT_STREQ(conditionName(RobotCondition::STALLED), "stalled");
}

TEST(FailRobot, StalledRobotIsStillSeenBySonarAndRemovedOneIsNot)
{
  Simulator sim(sonarConfig(), {{"a", {0.0, 0.0, 0.0}}, {"b", {2.0, 0.0, M_PI}}});
  const std::vector<double> before = nextFiring(sim, 0);
  EXPECT_NEAR(before[2], frontEcho(2.0), 1e-9);
  EXPECT_NEAR(before[2], 2.0 - 2 * AMIGOBOT_RADIUS, 0.05);  // the rostest's rule: within 5 cm of the gap

  const RequestResult stalled = sim.failRobot("b", "stall");
  ASSERT_TRUE(stalled.success) << stalled.message;
  EXPECT_EQ(sim.condition(1), RobotCondition::STALLED);
  EXPECT_TRUE(sim.present(1));
  EXPECT_FALSE(sim.active(1));
  const std::vector<double> seen = nextFiring(sim, 0);
  EXPECT_EQ(seen[2], before[2]);  // the same echo, bit for bit
  EXPECT_EQ(seen[3], before[3]);
  EXPECT_EQ(readingsOf(sim, 1), 0u);  // its own sonar is silent
  EXPECT_EQ(readingsOf(sim, 0), static_cast<size_t>(AMIGOBOT_SONAR_COUNT));

  ASSERT_TRUE(sim.reviveRobot("b").success);
  const std::vector<double> revived = nextFiring(sim, 1);
  EXPECT_NEAR(revived[2], frontEcho(2.0), 1e-9);  // b sees a again (the geometry is symmetric)

  ASSERT_TRUE(sim.failRobot("b", "remove").success);
  EXPECT_FALSE(sim.present(1));
  const std::vector<double> gone = nextFiring(sim, 0);
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    EXPECT_EQ(gone[k], INF) << "transducer " << k;  // empty world: no echo at all once b is gone
  }
  EXPECT_EQ(readingsOf(sim, 1), 0u);
}

TEST(FailRobot, StalledRobotIgnoresCommandsAndIsAnObstacleForCollisions)
{
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}, {"b", {1.0, 0.0, 0.0}}});
  drive(sim, 1, 0.3, 0.0, 1.0);  // b moving away at 0.3 m/s when it fails
  ASSERT_GT(sim.state(1).v, 0.29);
  ASSERT_TRUE(sim.failRobot("b", "stall").success);
  EXPECT_EQ(sim.state(1).v, 0.0);  // stops at once
  const Pose2D stall_pose = sim.state(1).ground_truth;
  const Pose2D stall_odometry = sim.odometryPose(1);
  drive(sim, 1, 0.5, 0.5, 2.0);  // ignored
  EXPECT_EQ(sim.state(1).ground_truth.x, stall_pose.x);
  EXPECT_EQ(sim.state(1).ground_truth.theta, stall_pose.theta);
  EXPECT_EQ(sim.odometryPose(1).x, stall_odometry.x);
  EXPECT_EQ(sim.state(1).last_command_time, -1.0);
  EXPECT_EQ(sim.state(1).watchdog_stops, 0u);  // a failed robot's watchdog does not count

  // a drives into it: stopped at contact, one collision counted against both; b does not budge.
  drive(sim, 0, 0.3, 0.0, 8.0);
  const double gap = sim.state(1).ground_truth.x - sim.state(0).ground_truth.x;
  EXPECT_GE(gap, 2 * AMIGOBOT_RADIUS);
  EXPECT_LT(gap, 2 * AMIGOBOT_RADIUS + 0.01);
  EXPECT_EQ(sim.collisionCount(), 1u);
  EXPECT_EQ(sim.state(0).collisions, 1u);
  EXPECT_EQ(sim.state(1).collisions, 1u);
  EXPECT_TRUE(sim.state(1).in_contact);
  EXPECT_EQ(sim.state(1).ground_truth.x, stall_pose.x);
}

TEST(FailRobot, RemovedRobotIsNoObstacleAndItsContactsEnd)
{
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}, {"b", {1.0, 0.0, 0.0}}});
  drive(sim, 0, 0.3, 0.0, 6.0);  // into b (at rest)
  ASSERT_EQ(sim.collisionCount(), 1u);
  ASSERT_TRUE(sim.state(0).in_contact);
  ASSERT_TRUE(sim.failRobot("b", "remove").success);
  EXPECT_FALSE(sim.state(1).in_contact);
  drive(sim, 0, 0.3, 0.0, 5.0);  // straight through where b stood
  EXPECT_GT(sim.state(0).ground_truth.x, 1.5);
  EXPECT_FALSE(sim.state(0).in_contact);
  EXPECT_EQ(sim.collisionCount(), 1u);
  EXPECT_EQ(sim.state(1).ground_truth.x, 1.0);  // kept for a revival in place
}

TEST(FailRobot, RemovedRobotIsNoObstacleNearWallsEither)
{
  // b removed next to a wall: a robot may take its place; b's closest approach so far stands.
  auto world = std::make_shared<World>(World::fromShapes({{2.05, -5.0, 2.05, 5.0, 0.1}}, {}, 0.01, 0.5));
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}, {"b", {1.7, 0.0, 0.0}}}, world);
  sim.step();
  const double b_closest = sim.state(1).closest_wall;
  EXPECT_NEAR(b_closest, 2.0 - 1.7 - AMIGOBOT_RADIUS, 0.011);
  ASSERT_TRUE(sim.failRobot("b", "remove").success);
  drive(sim, 0, 0.4, 0.0, 10.0);  // a to the wall, through b's place
  EXPECT_NEAR(sim.state(0).ground_truth.x + AMIGOBOT_RADIUS, 2.0, 0.011);
  EXPECT_EQ(sim.collisionCount(), 1u);  // the wall only
  EXPECT_EQ(sim.state(1).collisions, 0u);
  EXPECT_EQ(sim.state(1).closest_wall, b_closest);
  // b cannot come back where a now is, but elsewhere it can.
  const RequestResult blocked = sim.reviveRobot("b");
  EXPECT_FALSE(blocked.success);
  EXPECT_NE(blocked.message.find("overlap a"), std::string::npos) << blocked.message;
  EXPECT_EQ(sim.condition(1), RobotCondition::REMOVED);
  EXPECT_TRUE(sim.reviveRobot("b", {0.0, 1.0, 0.0}).success);
}

TEST(ReviveRobot, InPlaceOdometryContinuesFromWhereItWas)
{
  SimulatorConfig config = quietConfig();
  config.odometry_noise.enabled = true;  // odometry differs from the truth: it must still continue
  const Pose2D start{1.0, -1.0, 0.3};
  Simulator sim(config, {{"a", start}, {"b", {-3.0, 0.0, 0.0}}});
  drive(sim, 0, 0.4, 0.2, 3.0);
  ASSERT_TRUE(sim.failRobot("a", "stall").success);
  const Pose2D truth = sim.state(0).ground_truth;
  const Pose2D odometry = sim.odometryPose(0);
  drive(sim, 0, 0.4, 0.0, 2.0);
  const RequestResult revived = sim.reviveRobot("a", {});
  ASSERT_TRUE(revived.success) << revived.message;
  EXPECT_TRUE(sim.active(0));
  EXPECT_EQ(sim.state(0).ground_truth.x, truth.x);
  EXPECT_EQ(sim.state(0).ground_truth.y, truth.y);
  EXPECT_EQ(sim.odometryPose(0).x, odometry.x);  // continuous: map -> odom unchanged
  EXPECT_EQ(sim.odometryPose(0).y, odometry.y);
  EXPECT_EQ(sim.odometryPose(0).theta, odometry.theta);
  EXPECT_EQ(sim.state(0).v, 0.0);
  // At rest until commanded, then it obeys again.
  drive(sim, 0, 0.0, 0.0, 0.5);
  EXPECT_EQ(sim.state(0).ground_truth.x, truth.x);
  drive(sim, 0, 0.3, 0.0, 2.0);
  EXPECT_GT(std::hypot(sim.state(0).ground_truth.x - truth.x, sim.state(0).ground_truth.y - truth.y), 0.3);

  // The same after `remove`.
  ASSERT_TRUE(sim.failRobot("b", "remove").success);
  const Pose2D b_odometry = sim.odometryPose(1);
  ASSERT_TRUE(sim.reviveRobot("b").success);
  EXPECT_EQ(sim.odometryPose(1).x, b_odometry.x);
  EXPECT_EQ(sim.state(1).failures, 1u);
}

TEST(ReviveRobot, AtAPoseOdometryAgreesWithTheStaticMapToOdom)
{
  const Pose2D start{1.0, 2.0, 0.5};
  Simulator sim(quietConfig(), {{"a", start}, {"b", {-2.0, 0.0, 0.0}}});
  drive(sim, 0, 0.4, 0.3, 2.0);
  ASSERT_TRUE(sim.failRobot("a", "stall").success);
  const RequestResult revived = sim.reviveRobot("a", {4.0, -1.0, 7.0});  // theta is wrapped
  ASSERT_TRUE(revived.success) << revived.message;
  EXPECT_EQ(sim.state(0).ground_truth.x, 4.0);
  EXPECT_NEAR(sim.state(0).ground_truth.theta, 7.0 - 2 * M_PI, 1e-12);
  const Pose2D via_odom = compose(start, sim.odometryPose(0));
  EXPECT_NEAR(via_odom.x, 4.0, 1e-12);
  EXPECT_NEAR(via_odom.y, -1.0, 1e-12);
  EXPECT_NEAR(wrapAngle(via_odom.theta - 7.0), 0.0, 1e-12);
  drive(sim, 0, 0.3, 0.0, 2.0);  // exact odometry keeps agreeing
  const Pose2D later = compose(start, sim.odometryPose(0));
  EXPECT_NEAR(later.x, sim.state(0).ground_truth.x, 1e-12);
  EXPECT_NEAR(later.y, sim.state(0).ground_truth.y, 1e-12);
}

TEST(FailRobot, BadRequestsAreRefusedAndChangeNothing)
{
  auto world = std::make_shared<World>(World::fromShapes({{2.05, -5.0, 2.05, 5.0, 0.1}}, {}, 0.01, 0.5));
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}, {"b", {1.0, 0.0, 0.0}}, {"c", {0.0, 1.0, 0.0}}}, world);
  auto refused = [&sim](const RequestResult& result, const std::string& expected, const Snapshot& before) {
    EXPECT_FALSE(result.success);
    EXPECT_NE(result.message.find(expected), std::string::npos) << result.message;
    EXPECT_TRUE(Snapshot(sim) == before) << result.message;
  };
  Snapshot initial(sim);
  refused(sim.failRobot("nobody", "stall"), "unknown robot 'nobody'", initial);
  refused(sim.failRobot("a", "explode"), "unknown mode 'explode' (expected 'stall' or 'remove')", initial);
  refused(sim.failRobot("a", ""), "unknown mode ''", initial);
  refused(sim.reviveRobot("nobody"), "unknown robot 'nobody'", initial);
  refused(sim.reviveRobot("a"), "a is not failed", initial);
  refused(sim.reviveRobot("a", {3.0, 3.0, 0.0}), "a is not failed", initial);

  ASSERT_TRUE(sim.failRobot("b", "stall").success);
  Snapshot stalled(sim);
  refused(sim.failRobot("b", "stall"), "b is already failed (stalled)", stalled);
  refused(sim.failRobot("b", "remove"), "b is already failed (stalled)", stalled);
  EXPECT_FALSE(sim.setPose(1, {3.0, 3.0, 0.0}));  // teleporting a failed robot: revive it with a pose instead
  EXPECT_TRUE(Snapshot(sim) == stalled);
  refused(sim.reviveRobot("b", {NaN, 0.0, 0.0}), "is not finite", stalled);
  refused(sim.reviveRobot("b", {0.0, 0.0, INF}), "is not finite", stalled);
  refused(sim.reviveRobot("b", {1.0, 2.0}), "got 2 numbers", stalled);
  refused(sim.reviveRobot("b", {1.0, 2.0, 0.0, 0.0}), "got 4 numbers", stalled);
  refused(sim.reviveRobot("b", {0.2, 0.9, 0.0}), "overlap c (active", stalled);
  refused(sim.reviveRobot("b", {0.1, 0.1, 0.0}), "overlap a (active", stalled);
  refused(sim.reviveRobot("b", {1.9, 0.0, 0.0}), "overlap an obstacle of the world", stalled);
  refused(sim.reviveRobot("b", {2.05, 0.0, 0.0}), "overlap an obstacle of the world", stalled);  // in the wall

  // Another failed robot: reviving next to the stalled b is refused, next to a removed one is allowed.
  ASSERT_TRUE(sim.failRobot("c", "remove").success);
  Snapshot both(sim);
  refused(sim.reviveRobot("c", {1.0, 0.3, 0.0}), "overlap b (stalled", both);
  ASSERT_TRUE(sim.reviveRobot("b", {0.0, 1.0, 0.0}).success);  // where c (removed) stands
  refused(sim.reviveRobot("c"), "overlap b (active", Snapshot(sim));
  EXPECT_EQ(sim.condition(2), RobotCondition::REMOVED);
}

TEST(FailRobot, ResetRevivesEveryRobotAndSetPoseWorksAgain)
{
  Simulator sim(quietConfig(), {{"a", {0.0, 0.0, 0.0}}, {"b", {1.0, 0.0, 0.0}}});
  ASSERT_TRUE(sim.failRobot("a", "stall").success);
  ASSERT_TRUE(sim.failRobot("b", "remove").success);
  sim.resetRobots();
  EXPECT_TRUE(sim.active(0));
  EXPECT_TRUE(sim.active(1));
  EXPECT_EQ(sim.state(1).failures, 1u);  // counters survive a reset
  EXPECT_TRUE(sim.setPose(1, {2.0, 0.0, 0.0}));
}

TEST(StartGate, AFailedRobotIsLeftOutOfTheRequirements)
{
  StartGateOptions options;
  options.robot_topics = {{"ground_truth", 1}};
  options.topics = {{"/platoon/state", {1, 1}}};
  StartGate gate(expandRequirements(options, {"r1", "r2", "r3"}), 10.0, 2.0);
  std::string report;
  // r2's listener never comes (its robot was removed before the start): waiting, with r2 named.
  EXPECT_EQ(gate.update(1.0, {1, 0, 1, 3}, report), StartGate::Verdict::WAIT);
  EXPECT_EQ(gate.update(2.5, {1, 0, 1, 3}, report), StartGate::Verdict::WAIT);
  EXPECT_NE(report.find("r2/ground_truth 0 of 1"), std::string::npos) << report;
  EXPECT_NE(report.find("/platoon/state 3 of 4"), std::string::npos) << report;
  // Without r2: r1, r3 and the broadcast with 1 + 2 subscribers suffice.
  gate.setRequirements(expandRequirements(options, {"r1", "r3"}));
  ASSERT_EQ(gate.requirements().size(), 3u);
  EXPECT_EQ(gate.requirements()[2].minimum, 3);
  EXPECT_EQ(gate.update(3.0, {1, 1, 3}, report), StartGate::Verdict::START);
  // The timeout still counts from when waiting began.
  StartGate late(expandRequirements(options, {"r1"}), 10.0, 2.0);
  late.setRequirements(expandRequirements(options, {"r1"}));
  EXPECT_EQ(late.update(10.0, {0, 0}, report), StartGate::Verdict::GIVE_UP);
}
