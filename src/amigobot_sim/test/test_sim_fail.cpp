// rostest of ~fail_robot and ~revive_robot (sim_fail.test): three robots at 4x real time in the test arena (inner
// faces at +-3 m, a box at (1.5, 1.5)); robot1 at (-2, -1) and robot2 at (0, -1) both face +x, robot3 at (-1, 1.5).
// The tests run in order and share the simulator's state.
#include <gtest/gtest.h>

#include "ros_test_helpers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <amigobot_sim/FailRobot.h>
#include <amigobot_sim/ReviveRobot.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/UInt32.h>
#include <std_srvs/SetBool.h>
#include <tf2_msgs/TFMessage.h>

namespace
{
constexpr double RADIUS = 0.18;  // AmigoBot swing radius [m]

// Everything published about one robot: the latest message and how many arrived since reset().
struct RobotWatch
{
  explicit RobotWatch(const std::string& robot) : name(robot) {}
  // The start-paused wait counts ground_truth subscribers: robot2's is subscribed only after it was removed.
  void watchTruth()
  {
    ros::NodeHandle nh;
    truth_sub =
        nh.subscribe<nav_msgs::Odometry>(name + "/ground_truth", 100, [this](const nav_msgs::Odometry::ConstPtr& m) {
          truth = m;
          ++truth_count;
        });
  }
  void watchAll()
  {
    ros::NodeHandle nh;
    if (!truth_sub)
    {
      watchTruth();
    }
    odom_sub = nh.subscribe<nav_msgs::Odometry>(name + "/odom", 100, [this](const nav_msgs::Odometry::ConstPtr& m) {
      odom = m;
      ++odom_count;
    });
    for (int k = 0; k < 8; ++k)
    {
      sonar_subs.push_back(nh.subscribe<sensor_msgs::Range>(name + "/sonar/" + std::to_string(k), 100,
                                                            [this, k](const sensor_msgs::Range::ConstPtr& m) {
                                                              sonar[k] = m;
                                                              ++sonar_count;
                                                            }));
    }
    tf_sub = nh.subscribe<tf2_msgs::TFMessage>("/tf", 100, [this](const tf2_msgs::TFMessage::ConstPtr& m) {
      for (const auto& t : m->transforms)
      {
        tf_count += t.child_frame_id == name + "/base_link" ? 1 : 0;
      }
    });
  }
  void reset() { truth_count = odom_count = sonar_count = tf_count = 0; }
  std::string name;
  ros::Subscriber truth_sub, odom_sub, tf_sub;
  std::vector<ros::Subscriber> sonar_subs;
  nav_msgs::Odometry::ConstPtr truth, odom;
  sensor_msgs::Range::ConstPtr sonar[8];
  int truth_count{0}, odom_count{0}, sonar_count{0}, tf_count{0};
};

struct World
{
  World() : robot1("robot1"), robot2("robot2"), robot3("robot3")
  {
    ros::NodeHandle nh;
    clock_sub = nh.subscribe<rosgraph_msgs::Clock>("/clock", 100,
                                                   [this](const rosgraph_msgs::Clock::ConstPtr& m) { clock = m; });
    collisions_sub = nh.subscribe<std_msgs::UInt32>("/amigobot_sim/collisions", 10,
                                                    [this](const std_msgs::UInt32::ConstPtr& m) { collisions = m; });
    cmd1 = nh.advertise<geometry_msgs::Twist>("robot1/cmd_vel", 10);
    cmd2 = nh.advertise<geometry_msgs::Twist>("robot2/cmd_vel", 10);
    robot1.watchTruth();
    robot3.watchTruth();
  }
  double now() const { return clock ? clock->clock.toSec() : -1.0; }
  RobotWatch robot1, robot2, robot3;
  ros::Subscriber clock_sub, collisions_sub;
  rosgraph_msgs::Clock::ConstPtr clock;
  std_msgs::UInt32::ConstPtr collisions;
  ros::Publisher cmd1, cmd2;
};

World& world()
{
  static World instance;
  return instance;
}

amigobot_sim::FailRobot::Response fail(const std::string& robot, const std::string& mode)
{
  amigobot_sim::FailRobot srv;
  srv.request.robot = robot;
  srv.request.mode = mode;
  EXPECT_TRUE(ros::service::call("/amigobot_sim/fail_robot", srv));
  return srv.response;
}

amigobot_sim::ReviveRobot::Response revive(const std::string& robot, const std::vector<double>& pose = {})
{
  amigobot_sim::ReviveRobot srv;
  srv.request.robot = robot;
  srv.request.pose = pose;
  EXPECT_TRUE(ros::service::call("/amigobot_sim/revive_robot", srv));
  return srv.response;
}

void publish(ros::Publisher& pub, double v)
{
  geometry_msgs::Twist twist;
  twist.linear.x = v;
  pub.publish(twist);
}

// Waits (wall) until robot1 is at rest and its front transducers 2 and 3 have both fired since; returns the
// closer of their ranges and the ground-truth distance between the centres of robot1 and robot2 (robot2's last
// published pose: it is stalled or removed, so it has not moved).
double frontRangeAtRest(const nav_msgs::Odometry robot2_pose, double& centres)
{
  World& w = world();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::ok() && ros::WallTime::now() < deadline && w.robot1.truth->twist.twist.linear.x != 0.0)
  {
    publish(w.cmd1, 0.0);
    spinFor(0.05);
  }
  const double rest = w.now();
  while (ros::ok() && ros::WallTime::now() < deadline &&
         !(w.robot1.sonar[2] && w.robot1.sonar[2]->header.stamp.toSec() > rest + 0.05 && w.robot1.sonar[3] &&
           w.robot1.sonar[3]->header.stamp.toSec() > rest + 0.05))
  {
    spinFor(0.02);
  }
  const auto& a = w.robot1.truth->pose.pose.position;
  const auto& b = robot2_pose.pose.pose.position;
  centres = std::hypot(b.x - a.x, b.y - a.y);
  const double range = std::min(w.robot1.sonar[2]->range, w.robot1.sonar[3]->range);
  std::printf("[sim_fail] t = %.2f s: robot1 centre %.4f m from robot2's: front sonar %.4f m, gap %.4f m\n", w.now(),
              centres, range, centres - 2 * RADIUS);
  return range;
}

// Drives robot1 forward at v until its x reaches `x` (or `until` says stop), commands at 20 Hz wall (5 Hz simulated).
template <typename Stop>
void driveRobot1(double v, double x, double wall_limit, Stop until)
{
  World& w = world();
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_limit);
  while (ros::ok() && ros::WallTime::now() < deadline && w.robot1.truth->pose.pose.position.x < x && !until())
  {
    publish(w.cmd1, v);
    publish(w.cmd2, 0.5);  // robot2 is failed: it must ignore this
    spinFor(0.05);
  }
}
}  // namespace

TEST(SimFail, RobotRemovedBeforeTheStartDoesNotHoldThePausedClock)
{
  World& w = world();
  ASSERT_TRUE(ros::service::waitForService("/amigobot_sim/fail_robot", ros::Duration(20.0)));
  ASSERT_TRUE(ros::service::waitForService("/amigobot_sim/revive_robot", ros::Duration(5.0)));
  spinFor(1.5);  // robot1 and robot3 have their listener, robot2 has none: the clock is held
  ASSERT_TRUE(w.clock) << "no /clock while paused";
  EXPECT_EQ(w.now(), 0.0) << "the clock started without robot2's listener";

  const auto removed = fail("robot2", "remove");
  ASSERT_TRUE(removed.success) << removed.message;
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::ok() && ros::WallTime::now() < deadline && w.now() < 1.0)
  {
    spinFor(0.05);
  }
  EXPECT_GE(w.now(), 1.0) << "the clock did not start once robot2 was removed";
  ASSERT_TRUE(w.robot1.truth);
  ASSERT_TRUE(w.robot3.truth);

  // Removed: nothing of robot2 is published, and robot1's front sonar sees the walls beyond it (the bottom wall
  // at about 3.9 m through transducer 3's cone edge, the right one at 4.85 m), not robot2 at 1.64 m.
  w.robot1.watchAll();
  w.robot2.watchAll();
  spinFor(1.0);
  w.robot1.reset();
  w.robot2.reset();
  spinFor(1.0);  // 4 s simulated
  EXPECT_EQ(w.robot2.truth_count, 0);
  EXPECT_EQ(w.robot2.odom_count, 0);
  EXPECT_EQ(w.robot2.sonar_count, 0);
  EXPECT_EQ(w.robot2.tf_count, 0);
  EXPECT_GT(w.robot1.truth_count, 50);
  EXPECT_GT(w.robot1.tf_count, 50);
  ASSERT_TRUE(w.robot1.sonar[2] && w.robot1.sonar[3]);
  EXPECT_GT(std::min(w.robot1.sonar[2]->range, w.robot1.sonar[3]->range), 3.5);
}

TEST(SimFail, RevivedInPlaceItsTopicsResumeAndItsOdometryIsUnchanged)
{
  World& w = world();
  const auto revived = revive("robot2");
  ASSERT_TRUE(revived.success) << revived.message;
  w.robot2.reset();
  spinFor(1.0);
  EXPECT_GT(w.robot2.truth_count, 50);
  EXPECT_GT(w.robot2.odom_count, 50);
  EXPECT_GT(w.robot2.sonar_count, 100);  // 8 transducers at 10 Hz simulated
  EXPECT_GT(w.robot2.tf_count, 50);
  ASSERT_TRUE(w.robot2.truth && w.robot2.odom);
  EXPECT_NEAR(w.robot2.truth->pose.pose.position.x, 0.0, 1e-9);
  EXPECT_NEAR(w.robot2.truth->pose.pose.position.y, -1.0, 1e-9);
  EXPECT_NEAR(w.robot2.odom->pose.pose.position.x, 0.0, 1e-9);  // map -> robot2/odom is its initial pose
  EXPECT_NEAR(w.robot2.odom->pose.pose.position.y, 0.0, 1e-9);
  // robot1 sees it again.
  double centres = 0.0;
  const double range = frontRangeAtRest(*w.robot2.truth, centres);
  EXPECT_NEAR(centres, 2.0, 1e-6);
  EXPECT_NEAR(range, centres - 2 * RADIUS, 0.05);
}

TEST(SimFail, StalledRobotGoesSilentAndRobot1sSonarSeesItUpToTheCollision)
{
  World& w = world();
  const nav_msgs::Odometry robot2_pose = *w.robot2.truth;
  const auto stalled = fail("robot2", "stall");
  ASSERT_TRUE(stalled.success) << stalled.message;
  spinFor(0.3);  // messages already under way
  w.robot1.reset();
  w.robot2.reset();
  spinFor(1.0);
  EXPECT_EQ(w.robot2.truth_count, 0);
  EXPECT_EQ(w.robot2.odom_count, 0);
  EXPECT_EQ(w.robot2.sonar_count, 0);
  EXPECT_EQ(w.robot2.tf_count, 0);
  EXPECT_GT(w.robot1.truth_count, 50);

  // robot1 drives up to it; at rest at three distances its front sonar reads the gap between the discs.
  ASSERT_TRUE(w.collisions);
  const uint32_t collisions_before = w.collisions->data;
  for (const double x : {-1.2, -0.7})
  {
    driveRobot1(0.4, x - 0.2, 20.0, [] { return false; });  // braking takes about 0.27 m from 0.4 m/s
    double centres = 0.0;
    const double range = frontRangeAtRest(robot2_pose, centres);
    EXPECT_NEAR(range, centres - 2 * RADIUS, 0.05) << "robot1 " << centres << " m from robot2";
    EXPECT_LT(centres, 2.0 - 0.5);
  }
  // Then on into it: stopped at contact, one collision.
  driveRobot1(0.2, 1.0, 30.0, [&w, collisions_before] { return w.collisions->data > collisions_before; });
  EXPECT_EQ(w.collisions->data, collisions_before + 1);
  double centres = 0.0;
  const double range = frontRangeAtRest(robot2_pose, centres);
  EXPECT_GE(centres, 2 * RADIUS - 1e-9);
  EXPECT_LT(centres, 2 * RADIUS + 0.02);
  EXPECT_NEAR(range, centres - 2 * RADIUS, 0.05);
  EXPECT_EQ(w.robot2.truth_count, 0);  // silent all along
  EXPECT_EQ(w.robot2.tf_count, 0);
}

TEST(SimFail, BadRequestsAreRefusedAndChangeNothing)
{
  World& w = world();
  struct Case
  {
    std::string what;
    bool is_fail;
    std::string robot;
    std::string mode;
    std::vector<double> pose;
    std::string expected;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases{
      {"unknown robot", true, "robot9", "stall", {}, "unknown robot 'robot9'"},
      {"unknown mode", true, "robot1", "explode", {}, "unknown mode 'explode'"},
      {"already stalled", true, "robot2", "stall", {}, "robot2 is already failed (stalled)"},
      {"stalled, then remove", true, "robot2", "remove", {}, "robot2 is already failed (stalled)"},
      {"revive unknown", false, "robot9", "", {}, "unknown robot 'robot9'"},
      {"revive not failed", false, "robot1", "", {}, "robot1 is not failed"},
      {"NaN pose", false, "robot2", "", {nan, 0.0, 0.0}, "is not finite"},
      {"short pose", false, "robot2", "", {1.0, 0.0}, "got 2 numbers"},
      {"inside robot3", false, "robot2", "", {-0.9, 1.4, 0.0}, "overlap robot3"},
      {"inside a wall", false, "robot2", "", {3.0, 0.0, 0.0}, "overlap an obstacle of the world"},
      {"inside the box", false, "robot2", "", {1.5, 1.5, 0.0}, "overlap an obstacle of the world"},
  };
  for (const Case& c : cases)
  {
    std::string message;
    bool success = true;
    if (c.is_fail)
    {
      const auto res = fail(c.robot, c.mode);
      success = res.success;
      message = res.message;
    }
    else
    {
      const auto res = revive(c.robot, c.pose);
      success = res.success;
      message = res.message;
    }
    EXPECT_FALSE(success) << c.what;
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.what << ": " << message;
  }
  std_srvs::SetBool motors;
  motors.request.data = true;
  ASSERT_TRUE(ros::service::call("robot2/enable_motors", motors));
  EXPECT_FALSE(motors.response.success) << motors.response.message;
  // Nothing changed: robot2 still stalled and silent, robot1 still active.
  w.robot2.reset();
  w.robot1.reset();
  spinFor(0.5);
  EXPECT_EQ(w.robot2.truth_count, 0);
  EXPECT_GT(w.robot1.truth_count, 20);
}

TEST(SimFail, RemoveTakesTheEchoAwayAndARevivalAtAPoseMovesTheOdometry)
{
  World& w = world();
  // robot2 revived in place (it ignored every cmd_vel while stalled) and removed: robot1, touching it, no longer
  // sees it.
  const auto in_place = revive("robot2");
  ASSERT_TRUE(in_place.success) << in_place.message;
  w.robot2.reset();
  spinFor(0.5);
  ASSERT_GT(w.robot2.truth_count, 0);
  EXPECT_NEAR(w.robot2.truth->pose.pose.position.x, 0.0, 1e-9);
  EXPECT_NEAR(w.robot2.odom->pose.pose.position.x, 0.0, 1e-9);
  const auto removed = fail("robot2", "remove");
  ASSERT_TRUE(removed.success) << removed.message;
  double centres = 0.0;
  const nav_msgs::Odometry robot2_pose = *w.robot2.truth;
  const double range = frontRangeAtRest(robot2_pose, centres);
  EXPECT_LT(centres, 2 * RADIUS + 0.02);
  EXPECT_GT(range, 3.0) << "robot1 still sees the removed robot2";

  // Revived at a pose: its ground truth is there and its odometry agrees with map -> robot2/odom = (0, -1, 0).
  const auto at_pose = revive("robot2", {1.5, -2.0, 1.0});
  ASSERT_TRUE(at_pose.success) << at_pose.message;
  w.robot2.reset();
  spinFor(0.5);
  ASSERT_GT(w.robot2.odom_count, 0);
  EXPECT_NEAR(w.robot2.truth->pose.pose.position.x, 1.5, 1e-9);
  EXPECT_NEAR(w.robot2.truth->pose.pose.position.y, -2.0, 1e-9);
  EXPECT_NEAR(w.robot2.odom->pose.pose.position.x, 1.5, 1e-9);
  EXPECT_NEAR(w.robot2.odom->pose.pose.position.y, -1.0, 1e-9);
  EXPECT_NEAR(2.0 * std::atan2(w.robot2.odom->pose.pose.orientation.z, w.robot2.odom->pose.pose.orientation.w), 1.0,
              1e-9);
  // And it obeys cmd_vel again.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(1.0);
  while (ros::ok() && ros::WallTime::now() < deadline)
  {
    publish(w.cmd2, 0.3);
    spinFor(0.05);
  }
  EXPECT_GT(std::hypot(w.robot2.truth->pose.pose.position.x - 1.5, w.robot2.truth->pose.pose.position.y + 2.0), 0.2);
}
