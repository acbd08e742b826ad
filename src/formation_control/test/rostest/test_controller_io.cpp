// Wiring of one observer controller: it computes what the core computes from its own odometry and the
// broadcast, stops within 0.5 s on a stale broadcast, a NaN or a halt (and says why), and resumes.
#include "formation_control/ObserverState.h"
#include "formation_control/PlatoonState.h"
#include "formation_control/observer_controller.h"
#include "formation_control/platoon_functions.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <cmath>
#include <mutex>

namespace formation_control
{
namespace
{
class ControllerIo : public ::testing::Test
{
protected:
  void SetUp() override
  {
    std::string error;
    ASSERT_TRUE(loadDesignFile(ros::package::getPath("formation_control") + "/test/fixtures/paper_section4_p1.yaml",
                               &design_, &error))
        << error;
    platoon_pub_ = nh_.advertise<PlatoonState>("/platoon/state", 5);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("/robot1/odom", 5);
    cmd_sub_ = nh_.subscribe("/robot1/cmd_vel", 50, &ControllerIo::onCmd, this);
    state_sub_ = nh_.subscribe("/robot1/observer_state", 50, &ControllerIo::onState, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 50, &ControllerIo::onDiagnostics, this);
    geometry_msgs::TransformStamped map_to_odom;
    map_to_odom.header.stamp = ros::Time::now();
    map_to_odom.header.frame_id = "map";
    map_to_odom.child_frame_id = "robot1/odom";
    map_to_odom.transform.rotation.z = std::sin(0.15);  // yaw 0.3
    map_to_odom.transform.rotation.w = std::cos(0.15);
    static_tf_.sendTransform(map_to_odom);
  }

  void onCmd(const geometry_msgs::Twist::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_cmd_ = *msg;
    ++cmd_count_;
  }
  void onState(const ObserverState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    states_.push_back(*msg);
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status)
    {
      if (s.hardware_id == "robot1")
      {
        last_diagnostic_ = s;
      }
    }
  }

  // One 20 Hz period: odometry (yaw 0.1 in odom, at rest) and, if asked, a broadcast.
  void cycle(bool broadcast, double h1 = 0.2, uint32_t event_id = 0, bool halt = false)
  {
    nav_msgs::Odometry odom;
    odom.header.stamp = ros::Time::now();
    odom.header.frame_id = "robot1/odom";
    odom.pose.pose.orientation.z = std::sin(0.05);
    odom.pose.pose.orientation.w = std::cos(0.05);
    odom_pub_.publish(odom);
    if (broadcast)
    {
      PlatoonState state;
      state.header.stamp = ros::Time::now();
      state.shape = "paper";
      state.robots = design_.robots;
      state.theta_bar = {0.4, 0.0};
      state.h = {h1, -0.1};
      state.event_jump_h = {0.0, 0.0};
      state.wrap_theta_bar = {0.0, 0.0};
      state.wrap_turns = {0, 0};
      state.wrap_h = {0.0, 0.0};
      state.event_jump_h_total = {0.0, 0.0};
      state.event_id = event_id;
      state.sequence = ++sequence_;
      state.halt = halt;
      state.halt_reason = halt ? "robot2 controller silent" : "";
      platoon_pub_.publish(state);
    }
    ros::Duration(0.05).sleep();
  }

  bool waitForSubscribers()
  {
    for (int i = 0; i < 100; ++i)
    {
      if (platoon_pub_.getNumSubscribers() > 0 && odom_pub_.getNumSubscribers() > 0 && cmd_sub_.getNumPublishers() > 0)
      {
        return true;
      }
      ros::Duration(0.05).sleep();
    }
    return false;
  }

  geometry_msgs::Twist lastCmd()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_cmd_;
  }

  ros::NodeHandle nh_;
  Design design_;
  ros::Publisher platoon_pub_, odom_pub_;
  ros::Subscriber cmd_sub_, state_sub_, diag_sub_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  std::mutex mutex_;
  geometry_msgs::Twist last_cmd_;
  int cmd_count_ = 0;
  uint32_t sequence_ = 0;
  std::vector<ObserverState> states_;
  diagnostic_msgs::DiagnosticStatus last_diagnostic_;
};

TEST_F(ControllerIo, ComputesTheCoreLawStopsOnBadInputsAndResumes)
{
  ASSERT_TRUE(waitForSubscribers());
  for (int i = 0; i < 10; ++i)
  {
    cycle(false);  // odometry and the static transform first
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    states_.clear();
  }
  cycle(true);
  cycle(false);
  ObserverState first;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ASSERT_FALSE(states_.empty());
    first = states_.front();
  }
  ASSERT_TRUE(first.running) << first.status;
  // The same step computed by the core: heading 0.3 (map -> odom) + 0.1 (odom), path heading 0.
  ObserverController reference(design_, 0);
  Vector y(3);
  y << 0.4, 0.2, -0.1;
  const ControllerStep expected = reference.step(y, 0.05);
  ASSERT_EQ(first.y.size(), 3u);
  EXPECT_NEAR(first.y[0], 0.4, 1e-9);
  EXPECT_NEAR(first.applied.linear.x, expected.applied.linear, 1e-9);
  EXPECT_NEAR(first.applied.angular.z, expected.applied.angular, 1e-9);
  ASSERT_EQ(first.z.size(), 1u);
  EXPECT_NEAR(first.z[0], reference.observerState()(0), 1e-9);

  for (int i = 0; i < 10; ++i)
  {
    cycle(true);
  }
  EXPECT_GT(std::abs(lastCmd().linear.x), 0.1);
  // Stale broadcast: zero command within 0.5 s, diagnostics say why.
  const ros::WallTime cut = ros::WallTime::now();
  double stopped_after = -1.0;
  while ((ros::WallTime::now() - cut).toSec() < 1.0)
  {
    cycle(false);
    if (stopped_after < 0.0 && lastCmd().linear.x == 0.0 && lastCmd().angular.z == 0.0)
    {
      stopped_after = (ros::WallTime::now() - cut).toSec();
    }
  }
  EXPECT_GT(stopped_after, 0.0);
  EXPECT_LT(stopped_after, 0.5);
  std::cout << "stale broadcast: robot stopped after " << stopped_after << " s" << std::endl;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_EQ(last_diagnostic_.level, diagnostic_msgs::DiagnosticStatus::ERROR);
    EXPECT_NE(last_diagnostic_.message.find("stale"), std::string::npos) << last_diagnostic_.message;
  }
  // Resume: running again, observer re-initialised from the broadcast.
  for (int i = 0; i < 5; ++i)
  {
    cycle(true);
  }
  EXPECT_GT(std::abs(lastCmd().linear.x), 0.1);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_TRUE(states_.back().running);
  }
  // A NaN in the broadcast: stop at once.
  cycle(true, std::nan(""));
  cycle(false);
  EXPECT_EQ(lastCmd().linear.x, 0.0);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_FALSE(states_.back().running);
    EXPECT_NE(states_.back().status.find("NaN"), std::string::npos) << states_.back().status;
  }
  for (int i = 0; i < 5; ++i)
  {
    cycle(true);
  }
  EXPECT_GT(std::abs(lastCmd().linear.x), 0.1);
  // The broadcaster's halt stops the robot and the reason is passed on.
  cycle(true, 0.2, 0, true);
  cycle(false);
  EXPECT_EQ(lastCmd().linear.x, 0.0);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_NE(states_.back().status.find("robot2 controller silent"), std::string::npos) << states_.back().status;
  }
}

TEST_F(ControllerIo, ARobotOutsideTheDesignRefusesToStart)
{
  ros::Duration(1.0).sleep();
  std::vector<std::string> nodes;
  ASSERT_TRUE(ros::master::getNodes(nodes));
  bool robot1 = false, robot9 = false;
  for (const auto& node : nodes)
  {
    robot1 |= node == "/robot1/observer_controller";
    robot9 |= node == "/robot9/observer_controller";
  }
  EXPECT_TRUE(robot1);
  EXPECT_FALSE(robot9);
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_controller_io");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
