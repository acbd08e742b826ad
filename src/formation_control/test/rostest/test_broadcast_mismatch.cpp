// Broadcasts that do not fit the design: wrong h size, theta_bar or wrap arrays one short, robots in another order or
// with another robot, a NaN. Each must stop robot1's observer controller and the centralised controller (zero
// cmd_vel within 0.3 s), be reported on /diagnostics exactly once per episode with the reason, crash nothing, and
// end cleanly when valid broadcasts return (the controllers run again, the observer re-initialised).
#include "formation_control/ObserverState.h"
#include "formation_control/PlatoonState.h"
#include "formation_control/platoon_broadcast.h"
#include "formation_control/ros/common.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>

namespace formation_control
{
namespace
{
constexpr double kPeriod = 0.05;  // [s] the broadcaster's period

// The command topics this test watches, and what each controller's diagnostics are called.
const char* const kCmdTopics[] = {"/robot1/cmd_vel", "/central/robot1/cmd_vel", "/central/robot2/cmd_vel"};
constexpr int kCmdTopicCount = 3;
const char* const kDiagnosticNames[] = {"formation_control: robot1 observer controller",
                                        "formation_control: centralized controller"};
constexpr int kControllerCount = 2;

struct Received
{
  double time = 0.0;  // [s] wall clock
  geometry_msgs::Twist cmd;
};

struct Diagnostic
{
  double time = 0.0;  // [s] wall clock
  diagnostic_msgs::DiagnosticStatus status;
};

double wallNow()
{
  return ros::WallTime::now().toSec();
}

class BroadcastMismatch : public ::testing::Test
{
protected:
  void SetUp() override
  {
    std::string error;
    ASSERT_TRUE(loadDesignFile(ros::package::getPath("formation_control") + "/test/fixtures/paper_section4_p1.yaml",
                               &design_, &error))
        << error;
    FormationState initial;
    initial.shape = design_.shapes.front().name;
    encoder_ = std::make_unique<PlatoonBroadcastEncoder>(design_, initial);
    platoon_pub_ = nh_.advertise<PlatoonState>("/platoon/state", 5);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("/robot1/odom", 5);
    for (int c = 0; c < kCmdTopicCount; ++c)
    {
      cmd_subs_.push_back(
          nh_.subscribe<geometry_msgs::Twist>(kCmdTopics[c], 50, [this, c](const geometry_msgs::Twist::ConstPtr& msg) {
            std::lock_guard<std::mutex> lock(mutex_);
            cmds_[c].push_back(Received{wallNow(), *msg});
          }));
    }
    diag_sub_ = nh_.subscribe("/diagnostics", 100, &BroadcastMismatch::onDiagnostics, this);
    state_sub_ = nh_.subscribe("/robot1/observer_state", 50, &BroadcastMismatch::onState, this);
    geometry_msgs::TransformStamped map_to_odom;
    map_to_odom.header.stamp = ros::Time::now();
    map_to_odom.header.frame_id = "map";
    map_to_odom.child_frame_id = "robot1/odom";
    map_to_odom.transform.rotation.w = 1.0;
    static_tf_.sendTransform(map_to_odom);
  }

  void TearDown() override
  {
    for (auto& subscriber : cmd_subs_)
    {
      subscriber.shutdown();
    }
    diag_sub_.shutdown();
    state_sub_.shutdown();
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : msg->status)
    {
      for (int c = 0; c < kControllerCount; ++c)
      {
        if (status.name == kDiagnosticNames[c])
        {
          diagnostics_[c].push_back(Diagnostic{wallNow(), status});
        }
      }
    }
  }

  void onState(const ObserverState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_state_ = *msg;
  }

  // One period: robot1's odometry (heading 0.4, at rest) and a broadcast of the formation at rest, made by the
  // broadcaster's own encoder, then changed by `corrupt` if given.
  void cycle(const std::function<void(PlatoonState*)>& corrupt = nullptr)
  {
    nav_msgs::Odometry odom;
    odom.header.stamp = ros::Time::now();
    odom.header.frame_id = "robot1/odom";
    odom.pose.pose.orientation.z = std::sin(0.2);
    odom.pose.pose.orientation.w = std::cos(0.2);
    odom_pub_.publish(odom);
    const std::vector<Pose2D> poses{{0.0, 0.0, 0.4}, {-1.0, 0.5, 0.0}};
    const ros::Time now = ros::Time::now();
    PlatoonState::Ptr msg = toMessage(encoder_->encode(now.toSec(), poses, nullptr), "map");
    msg->header.stamp = now;
    if (corrupt)
    {
      corrupt(msg.get());
    }
    platoon_pub_.publish(msg);
    ros::WallDuration(kPeriod).sleep();
  }

  bool waitForSubscribers()
  {
    for (int i = 0; i < 200; ++i)
    {
      if (platoon_pub_.getNumSubscribers() >= 2 && odom_pub_.getNumSubscribers() >= 1 &&
          cmd_subs_[0].getNumPublishers() > 0 && cmd_subs_[1].getNumPublishers() > 0 &&
          cmd_subs_[2].getNumPublishers() > 0)
      {
        return true;
      }
      ros::WallDuration(0.05).sleep();
    }
    return false;
  }

  // The last command on each topic is a drive command (the formation at rest is far from its slots).
  void expectDriving(const std::string& when)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (int c = 0; c < kCmdTopicCount; ++c)
    {
      ASSERT_FALSE(cmds_[c].empty()) << when << ": nothing on " << kCmdTopics[c];
      const auto& cmd = cmds_[c].back().cmd;
      EXPECT_GT(std::abs(cmd.linear.x) + std::abs(cmd.angular.z), 0.1) << when << ": " << kCmdTopics[c];
    }
    EXPECT_TRUE(last_state_.running) << when << ": " << last_state_.status;
    EXPECT_EQ(last_state_.z.size(), 1u) << when;  // the observer runs, initialised
  }

  ros::NodeHandle nh_;
  Design design_;
  std::unique_ptr<PlatoonBroadcastEncoder> encoder_;
  ros::Publisher platoon_pub_, odom_pub_;
  std::vector<ros::Subscriber> cmd_subs_;
  ros::Subscriber diag_sub_, state_sub_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  std::mutex mutex_;
  std::vector<Received> cmds_[kCmdTopicCount];
  std::vector<Diagnostic> diagnostics_[kControllerCount];
  ObserverState last_state_;
};

struct BadBroadcast
{
  std::string kind;
  std::function<void(PlatoonState*)> corrupt;
  std::string reason;  // what the diagnostics must say
};

TEST_F(BroadcastMismatch, EachKindStopsTheRobotsSaysWhyOnceAndEndsWhenGoodBroadcastsReturn)
{
  ASSERT_TRUE(waitForSubscribers());
  const std::vector<BadBroadcast> kinds{
      {"h one short", [](PlatoonState* m) { m->h.pop_back(); }, "h has 1 entries, the design has 2 functions"},
      {"h one long", [](PlatoonState* m) { m->h.push_back(0.0); }, "h has 3 entries, the design has 2 functions"},
      {"theta_bar one short", [](PlatoonState* m) { m->theta_bar.pop_back(); },
       "theta_bar has 1 entries, the design has 2 robots"},
      {"theta_bar and the wrap arrays one short",
       [](PlatoonState* m) {
         m->theta_bar.pop_back();
         m->wrap_theta_bar.pop_back();
         m->wrap_turns.pop_back();
       },
       "theta_bar has 1 entries"},
      {"wrap_theta_bar one short", [](PlatoonState* m) { m->wrap_theta_bar.pop_back(); }, "wrap_theta_bar has 1"},
      {"no wrap_turns (an older broadcaster)", [](PlatoonState* m) { m->wrap_turns.clear(); }, "wrap_turns has 0"},
      {"robots in another order", [](PlatoonState* m) { std::swap(m->robots[0], m->robots[1]); }, "another order"},
      {"another robot", [](PlatoonState* m) { m->robots[1] = "robot7"; }, "'robot7', which is not in the design"},
      {"a NaN in h", [](PlatoonState* m) { m->h[0] = std::nan(""); }, "NaN/Inf value: h[0]"},
  };
  for (int i = 0; i < 40; ++i)
  {
    cycle();
  }
  expectDriving("before the first bad broadcast");
  for (const BadBroadcast& bad : kinds)
  {
    std::size_t cmds_before[kCmdTopicCount], diagnostics_before[kControllerCount];
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (int c = 0; c < kCmdTopicCount; ++c)
      {
        cmds_before[c] = cmds_[c].size();
      }
      for (int c = 0; c < kControllerCount; ++c)
      {
        diagnostics_before[c] = diagnostics_[c].size();
      }
    }
    // 1.5 s of bad broadcasts: longer than the 1 s heartbeat, so a repeated report would show.
    const double first_bad = wallNow();
    while (wallNow() - first_bad < 1.5)
    {
      cycle(bad.corrupt);
    }
    const double first_good = wallNow();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (int c = 0; c < kCmdTopicCount; ++c)
      {
        // Zero within 0.3 s, and zero from then on.
        double stopped_at = -1.0;
        for (std::size_t k = cmds_before[c]; k < cmds_[c].size(); ++k)
        {
          const auto& r = cmds_[c][k];
          const bool zero = r.cmd.linear.x == 0.0 && r.cmd.angular.z == 0.0;
          if (stopped_at < 0.0 && zero)
          {
            stopped_at = r.time;
          }
          if (stopped_at >= 0.0)
          {
            EXPECT_TRUE(zero) << bad.kind << ": " << kCmdTopics[c] << " moved again while broadcasts were bad";
          }
        }
        ASSERT_GE(stopped_at, 0.0) << bad.kind << ": " << kCmdTopics[c] << " never stopped";
        EXPECT_LT(stopped_at - first_bad, 0.3) << bad.kind << ": " << kCmdTopics[c];
      }
      for (int c = 0; c < kControllerCount; ++c)
      {
        int errors = 0;
        for (std::size_t k = diagnostics_before[c]; k < diagnostics_[c].size(); ++k)
        {
          const Diagnostic& d = diagnostics_[c][k];
          if (d.time >= first_good || d.status.level != diagnostic_msgs::DiagnosticStatus::ERROR)
          {
            continue;  // the running heartbeat of before, or the report of the resumption
          }
          ++errors;
          EXPECT_NE(d.status.message.find(bad.reason), std::string::npos)
              << bad.kind << ": " << kDiagnosticNames[c] << " said '" << d.status.message << "'";
        }
        EXPECT_EQ(errors, 1) << bad.kind << ": " << kDiagnosticNames[c] << " (exactly one report per episode)";
      }
      EXPECT_FALSE(last_state_.running) << bad.kind;
      EXPECT_NE(last_state_.status.find(bad.reason), std::string::npos) << bad.kind << ": " << last_state_.status;
    }
    // Good broadcasts again: both controllers run again, the observer re-initialised from the broadcast.
    for (int i = 0; i < 10; ++i)
    {
      cycle();
    }
    expectDriving("after '" + bad.kind + "'");
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (int c = 0; c < kControllerCount; ++c)
      {
        ASSERT_FALSE(diagnostics_[c].empty());
        const Diagnostic& d = diagnostics_[c].back();
        EXPECT_EQ(d.status.level, diagnostic_msgs::DiagnosticStatus::OK) << bad.kind << ": " << d.status.message;
      }
    }
  }
  // Nothing crashed (the launch file's required nodes would have ended the test): both are still registered.
  std::vector<std::string> nodes;
  ASSERT_TRUE(ros::master::getNodes(nodes));
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), "/robot1/observer_controller"), nodes.end());
  EXPECT_NE(std::find(nodes.begin(), nodes.end(), "/central/centralized_controller"), nodes.end());
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_broadcast_mismatch");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
