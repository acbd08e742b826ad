// rostest of the start-paused mode (sim_start_paused.test): the clock stays at 0 while a required subscriber is
// missing and starts when the last one appears; the node gives up after ~start_timeout.
#include <gtest/gtest.h>

#include "ros_test_helpers.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Empty.h>

namespace
{

struct ClockLog
{
  ClockLog()
  {
    sub = ros::NodeHandle().subscribe<rosgraph_msgs::Clock>(
        "/clock", 10000, [this](const rosgraph_msgs::Clock::ConstPtr& m) { stamps.push_back(m->clock.toSec()); });
  }
  double latest() const { return stamps.empty() ? -1.0 : stamps.back(); }
  ros::Subscriber sub;
  std::vector<double> stamps;
};

}  // namespace

TEST(SimStartPaused, ClockHeldAtZeroUntilTheLastRequiredSubscriberConnects)
{
  ros::NodeHandle nh;
  ClockLog clock;
  spinFor(1.5);
  ASSERT_GT(clock.stamps.size(), 5u) << "the clock must be published while paused";
  for (double t : clock.stamps)
  {
    ASSERT_EQ(t, 0.0);
  }

  // Each robot's odom, one at a time: still paused.
  std::vector<double> stamps_a, stamps_b;
  auto recorder = [](std::vector<double>& stamps) {
    return boost::function<void(const nav_msgs::Odometry::ConstPtr&)>(
        [&stamps](const nav_msgs::Odometry::ConstPtr& m) { stamps.push_back(m->header.stamp.toSec()); });
  };
  ros::Subscriber odom_a = nh.subscribe<nav_msgs::Odometry>("a/odom", 1000, recorder(stamps_a));
  spinFor(1.0);
  ros::Subscriber odom_b = nh.subscribe<nav_msgs::Odometry>("b/odom", 1000, recorder(stamps_b));
  spinFor(1.0);
  // /probe has a publisher but no subscriber yet: a topic the simulator does not publish, counted through its
  // publisher's bus info.
  ros::Publisher probe = nh.advertise<std_msgs::Empty>("/probe", 1);
  spinFor(1.0);
  EXPECT_EQ(clock.latest(), 0.0);
  EXPECT_TRUE(stamps_a.empty() && stamps_b.empty()) << "no state before the clock starts";
  for (double t : clock.stamps)
  {
    ASSERT_EQ(t, 0.0);
  }

  const ros::WallTime connected = ros::WallTime::now();
  ros::Subscriber probe_listener = nh.subscribe<std_msgs::Empty>(
      "/probe", 1, boost::function<void(const std_msgs::Empty::ConstPtr&)>([](const std_msgs::Empty::ConstPtr&) {}));
  while (ros::ok() && clock.latest() < 1.0 && (ros::WallTime::now() - connected).toSec() < 10.0)
  {
    spinFor(0.01);
  }
  ASSERT_GE(clock.latest(), 1.0) << "the clock did not start when the last subscriber connected";
  std::cout << "clock at " << clock.latest() << " s " << (ros::WallTime::now() - connected).toSec()
            << " s (wall) after the last subscriber connected" << std::endl;
  // The run starts at 0 with everybody listening: the first states are the initial ones, stamped 0.
  ASSERT_FALSE(stamps_a.empty());
  ASSERT_FALSE(stamps_b.empty());
  EXPECT_EQ(stamps_a.front(), 0.0);
  EXPECT_EQ(stamps_b.front(), 0.0);
  // The clock never went backwards and its first value past 0 is the first step (10 ms).
  double first_step = 0.0;
  for (size_t k = 1; k < clock.stamps.size(); ++k)
  {
    ASSERT_GE(clock.stamps[k], clock.stamps[k - 1]);
    if (first_step == 0.0 && clock.stamps[k] > 0.0)
    {
      first_step = clock.stamps[k];
    }
  }
  EXPECT_NEAR(first_step, 0.01, 1e-12);
}

TEST(SimStartPaused, GivesUpAfterTheTimeoutNamingWhatWasMissing)
{
  ros::param::set("/paused_timeout/robots", std::vector<std::string>{"lonely"});
  XmlRpc::XmlRpcValue pose;
  pose[0][0] = 0.0;
  pose[0][1] = 0.0;
  pose[0][2] = 0.0;
  ros::param::set("/paused_timeout/initial_poses", pose);
  std::map<std::string, int> wait{{"cmd_vel", 1}};
  ros::param::set("/paused_timeout/wait_for_robot_subscribers", wait);
  const ros::WallTime began = ros::WallTime::now();
  const auto result = runNode("__name:=paused_timeout _start_paused:=true _start_timeout:=1.5 _sonar_rate:=0");
  const double took = (ros::WallTime::now() - began).toSec();
  EXPECT_EQ(result.first, 1) << result.second;
  EXPECT_NE(result.second.find("start_timeout"), std::string::npos) << result.second;
  EXPECT_NE(result.second.find("/lonely/cmd_vel 0 of 1"), std::string::npos) << result.second;
  EXPECT_GT(took, 1.4);
  EXPECT_LT(took, 15.0);
}
