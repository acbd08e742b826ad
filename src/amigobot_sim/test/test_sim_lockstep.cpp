// rostest against the nodelet in lock-step mode (sim_lockstep.test), and bad parameters for the node.
#include <gtest/gtest.h>

#include "ros_test_helpers.h"

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <amigobot_sim/SetPose.h>
#include <amigobot_sim/Step.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Empty.h>

namespace
{

struct Latest
{
  Latest()
  {
    ros::NodeHandle nh;
    clock_sub = nh.subscribe<rosgraph_msgs::Clock>("/clock", 1000,
                                                   [this](const rosgraph_msgs::Clock::ConstPtr& m) { clock = m; });
    truth_sub = nh.subscribe<nav_msgs::Odometry>("a/ground_truth", 1000,
                                                 [this](const nav_msgs::Odometry::ConstPtr& m) { truth = m; });
    odom_sub =
        nh.subscribe<nav_msgs::Odometry>("a/odom", 1000, [this](const nav_msgs::Odometry::ConstPtr& m) { odom = m; });
  }
  ros::Subscriber clock_sub, truth_sub, odom_sub;
  rosgraph_msgs::Clock::ConstPtr clock;
  nav_msgs::Odometry::ConstPtr truth;
  nav_msgs::Odometry::ConstPtr odom;
};

amigobot_sim::Step::Response step(uint32_t steps, double duration = 0.0)
{
  amigobot_sim::Step srv;
  srv.request.steps = steps;
  srv.request.duration = duration;
  EXPECT_TRUE(ros::service::call("/amigobot_sim/step", srv));
  spinFor(0.3);  // let the messages of those steps arrive
  return srv.response;
}

}  // namespace

TEST(SimLockstep, TimeAdvancesOnlyByTheStepService)
{
  ASSERT_TRUE(ros::service::waitForService("/amigobot_sim/step", ros::Duration(10.0)));
  Latest latest;
  spinFor(0.5);
  const auto first = step(1);
  ASSERT_TRUE(first.success) << first.message;
  const double t0 = first.time;
  spinFor(0.5);
  ASSERT_TRUE(latest.clock);
  EXPECT_DOUBLE_EQ(latest.clock->clock.toSec(), t0);  // frozen between calls

  const auto hundred = step(100);
  ASSERT_TRUE(hundred.success);
  EXPECT_NEAR(hundred.time - t0, 1.0, 1e-9);
  EXPECT_NEAR(latest.clock->clock.toSec(), hundred.time, 1e-9);
  const auto quarter = step(0, 0.25);
  EXPECT_NEAR(quarter.time - hundred.time, 0.25, 1e-9);
  const auto bad = step(0, -1.0);
  EXPECT_FALSE(bad.success);
  EXPECT_NEAR(bad.time, quarter.time, 1e-12);
}

TEST(SimLockstep, CommandFollowsTheTrapezoidThenTheWatchdogStops)
{
  Latest latest;
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<geometry_msgs::Twist>("a/cmd_vel", 10);
  while (pub.getNumSubscribers() == 0)
  {
    spinFor(0.05);
  }
  std_srvs::Empty reset;
  ASSERT_TRUE(ros::service::call("/amigobot_sim/reset", reset));
  geometry_msgs::Twist twist;
  twist.linear.x = 0.3;
  pub.publish(twist);
  spinFor(0.3);  // delivered: time is frozen, so the command is fresh at the next step
  // 0.3 m/s at 0.3 m/s^2: 0.5 s of ramp-up covers 0.5 * 0.3 * 0.25 = 0.0375 m, then (watchdog) 0.5 s braking.
  step(50);
  ASSERT_TRUE(latest.truth);
  EXPECT_NEAR(latest.truth->pose.pose.position.x, 0.0375, 1e-9);
  EXPECT_NEAR(latest.truth->twist.twist.linear.x, 0.15, 1e-9);
  step(200);
  EXPECT_EQ(latest.truth->twist.twist.linear.x, 0.0);
  // The command is fresh for 51 steps (up to and including age 0.5 s): 0.51 s up to 0.153 m/s, 0.51 s down.
  EXPECT_NEAR(latest.truth->pose.pose.position.x, 2.0 * 0.5 * 0.3 * 0.51 * 0.51, 1e-6);
  // Odometry is exact here (odometry_noise: false) and starts at the initial pose (0, 0, 0).
  ASSERT_TRUE(latest.odom);
  EXPECT_NEAR(latest.odom->pose.pose.position.x, latest.truth->pose.pose.position.x, 1e-12);
}

TEST(SimLockstep, SetPoseAndReset)
{
  Latest latest;
  spinFor(0.5);  // connected before anything is published
  amigobot_sim::SetPose srv;
  srv.request.robot = "a";
  srv.request.x = 2.0;
  srv.request.y = -1.0;
  srv.request.theta = 0.5;
  ASSERT_TRUE(ros::service::call("/amigobot_sim/set_pose", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  step(2);  // states go out every 2 steps (publish_rate 50 Hz)
  ASSERT_TRUE(latest.truth);
  EXPECT_NEAR(latest.truth->pose.pose.position.x, 2.0, 1e-9);
  EXPECT_NEAR(latest.truth->pose.pose.position.y, -1.0, 1e-9);
  EXPECT_NEAR(latest.odom->pose.pose.position.x, 2.0, 1e-9);  // map -> a/odom is the identity here
  srv.request.robot = "nobody";
  ASSERT_TRUE(ros::service::call("/amigobot_sim/set_pose", srv));
  EXPECT_FALSE(srv.response.success);
  std_srvs::Empty reset;
  ASSERT_TRUE(ros::service::call("/amigobot_sim/reset", reset));
  step(2);
  EXPECT_NEAR(latest.truth->pose.pose.position.x, 0.0, 1e-12);
}

TEST(SimLockstep, BadParametersAreRefusedWithTheParameterNamed)
{
  // roscpp's _name:=value arguments carry only scalars, so lists go through the parameter server.
  XmlRpc::XmlRpcValue names;
  names[0] = std::string("a");
  XmlRpc::XmlRpcValue short_pose;
  short_pose[0][0] = 1.0;
  short_pose[0][1] = 2.0;
  XmlRpc::XmlRpcValue good_pose;
  good_pose[0][0] = 0.0;
  good_pose[0][1] = 0.0;
  good_pose[0][2] = 0.0;
  ros::param::set("/bad_sim_poses/robots", names);
  ros::param::set("/bad_sim_poses/initial_poses", short_pose);
  auto result = runNode("__name:=bad_sim_poses");
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("initial_poses[0]"), std::string::npos) << result.second;

  result = runNode("__name:=bad_sim_scenario _scenario:=/nonexistent/spec.yaml");
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("scenario"), std::string::npos) << result.second;

  ros::param::set("/bad_sim_rate/robots", names);
  ros::param::set("/bad_sim_rate/initial_poses", good_pose);
  result = runNode("__name:=bad_sim_rate _rate_factor:=-2.0");
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("rate_factor"), std::string::npos) << result.second;

  // A wrong type is an error naming the parameter, not the default (roscpp reads _rate_factor:=fast as a string).
  ros::param::set("/bad_sim_type/robots", names);
  ros::param::set("/bad_sim_type/initial_poses", good_pose);
  result = runNode("__name:=bad_sim_type _rate_factor:=fast _lockstep:=1");
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("parameter /bad_sim_type/rate_factor must be a number, got the string 'fast'"),
            std::string::npos)
      << result.second;
  EXPECT_NE(result.second.find("parameter /bad_sim_type/lockstep must be true or false, got the integer 1"),
            std::string::npos)
      << result.second;

  ros::param::set("/bad_sim_noise/robots", names);
  ros::param::set("/bad_sim_noise/initial_poses", good_pose);
  ros::param::set("/bad_sim_noise/odometry_noise/linear_variance_per_metre", 1e-4);  // misspelt key
  result = runNode("__name:=bad_sim_noise");
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("linear_variance_per_metre"), std::string::npos) << result.second;

  // An unknown scenario.world: refused, naming the key and the directory searched.
  result = runNode("__name:=bad_sim_world _scenario:=" TEST_DATA_DIR "/unknown_world_spec.yaml");
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("'scenario.world': unknown world 'room_9x9'"), std::string::npos) << result.second;
  EXPECT_NE(result.second.find("amigobot_sim/config/worlds"), std::string::npos) << result.second;

  result = runNode("__name:=bad_sim_none");
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("robots"), std::string::npos) << result.second;
}
