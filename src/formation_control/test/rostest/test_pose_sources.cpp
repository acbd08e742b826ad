// The broadcaster with a topic pose source: what it broadcasts is the core's evaluation of the newest pose of
// every robot; a reordered (older) pose is dropped, a NaN pose or a robot silent for longer than the timeout stops
// the broadcast with diagnostics that name the robot and the cause, and the broadcast resumes with the poses.
#include "formation_control/PlatoonState.h"
#include "formation_control/platoon_functions.h"
#include "formation_control/ros/common.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <cmath>
#include <limits>
#include <mutex>

namespace formation_control
{
namespace
{
class PoseSources : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ros::NodeHandle pnh("~");
    design_ = loadDesignParameter(pnh);
    pnh.param("source", source_, std::string("pose_topic"));
    for (const auto& robot : design_.robots)
    {
      publishers_.push_back(source_ == "pose_topic" ?
                                nh_.advertise<geometry_msgs::PoseStamped>("/mocap/" + robot + "/pose", 5) :
                                nh_.advertise<nav_msgs::Odometry>(robot + "/odometry/filtered", 5));
    }
    state_sub_ = nh_.subscribe("/platoon/state", 50, &PoseSources::onState, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 50, &PoseSources::onDiagnostics, this);
  }

  void onState(const PlatoonState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    last_state_ = *msg;
    last_state_receipt_ = ros::WallTime::now();
    ++states_;
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : msg->status)
    {
      if (s.name.find("platoon broadcaster") != std::string::npos)
      {
        last_diagnostic_ = s;
      }
    }
  }

  void publish(int robot, const Pose2D& pose, const ros::Time& stamp)
  {
    std_msgs::Header header;
    header.stamp = stamp;
    header.frame_id = "map";
    geometry_msgs::Pose p;
    p.position.x = pose.x;
    p.position.y = pose.y;
    p.orientation.z = std::sin(pose.theta / 2.0);
    p.orientation.w = std::cos(pose.theta / 2.0);
    if (source_ == "pose_topic")
    {
      geometry_msgs::PoseStamped msg;
      msg.header = header;
      msg.pose = p;
      publishers_[robot].publish(msg);
    }
    else
    {
      nav_msgs::Odometry msg;
      msg.header = header;
      msg.child_frame_id = design_.robots[robot] + "/base_link";
      msg.pose.pose = p;
      publishers_[robot].publish(msg);
    }
  }

  /// Publishes `poses` for every robot except `silent` (-1: none) at 20 Hz for `seconds`.
  void drive(const std::vector<Pose2D>& poses, double seconds, int silent = -1)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end)
    {
      for (int i = 0; i < static_cast<int>(poses.size()); ++i)
      {
        if (i != silent)
        {
          publish(i, poses[i], ros::Time::now());
        }
      }
      ros::WallDuration(0.05).sleep();
    }
  }

  bool waitForConnections()
  {
    for (int i = 0; i < 200; ++i)
    {
      bool connected = state_sub_.getNumPublishers() > 0;
      for (const auto& p : publishers_)
      {
        connected = connected && p.getNumSubscribers() > 0;
      }
      if (connected)
      {
        return true;
      }
      ros::WallDuration(0.05).sleep();
    }
    return false;
  }

  /// The broadcast's h as the core evaluates it on `poses` (the broadcaster's initial shape and path).
  Vector expectedH(const std::vector<Pose2D>& poses)
  {
    FormationState frame = initialFormationState(design_, design_.scenario.schedule.front().shape.value(), 0.0, 0.0);
    return evaluateFormation(design_, &frame, poses).h;
  }

  double secondsSinceLastState()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_ == 0 ? std::numeric_limits<double>::infinity() :
                          (ros::WallTime::now() - last_state_receipt_).toSec();
  }

  ros::NodeHandle nh_;
  Design design_;
  std::string source_;
  std::vector<ros::Publisher> publishers_;
  ros::Subscriber state_sub_, diag_sub_;
  std::mutex mutex_;
  PlatoonState last_state_;
  ros::WallTime last_state_receipt_;
  int states_ = 0;
  diagnostic_msgs::DiagnosticStatus last_diagnostic_;
};

TEST_F(PoseSources, BroadcastsTheNewestPosesAndStopsOnBadOnes)
{
  ASSERT_TRUE(waitForConnections()) << "the broadcaster did not connect to the " << source_ << " topics";
  const std::vector<Pose2D> poses = {{-0.4, -0.5, 1.2}, {-0.6, 0.6, 0.1}};
  drive(poses, 1.0);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ASSERT_GT(states_, 10) << "no broadcast from " << source_;
    const Vector expected = expectedH(poses);
    ASSERT_EQ(last_state_.h.size(), static_cast<size_t>(expected.size()));
    for (int k = 0; k < expected.size(); ++k)
    {
      EXPECT_NEAR(last_state_.h[k], expected[k], 1e-9) << "h[" << k << "]";
    }
  }

  // A pose stamped before the last one (reordered on the way) is dropped: the broadcast keeps the newer pose.
  publish(0, Pose2D{3.0, 3.0, 0.0}, ros::Time::now() - ros::Duration(0.2));
  drive(poses, 0.3);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Vector expected = expectedH(poses);
    for (int k = 0; k < expected.size(); ++k)
    {
      EXPECT_NEAR(last_state_.h[k], expected[k], 1e-9) << "h[" << k << "] after a reordered pose";
    }
  }

  // A NaN pose: nothing is broadcast (every controller's watchdog stops its robot), diagnostics say why.
  std::vector<Pose2D> bad = poses;
  bad[1].x = std::nan("");
  drive(bad, 0.6);
  EXPECT_GT(secondsSinceLastState(), 0.4) << "a NaN pose was broadcast";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_EQ(last_diagnostic_.level, diagnostic_msgs::DiagnosticStatus::ERROR);
    EXPECT_NE(last_diagnostic_.message.find("robot2: pose is not finite"), std::string::npos)
        << last_diagnostic_.message;
  }

  drive(poses, 0.5);
  EXPECT_LT(secondsSinceLastState(), 0.2) << "the broadcast did not resume";

  // robot1 silent: the broadcast stops once its pose is older than the timeout (0.3 s).
  drive(poses, 1.0, 0);
  EXPECT_GT(secondsSinceLastState(), 0.5);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_NE(last_diagnostic_.message.find("robot1: pose (" + source_ + ")"), std::string::npos)
        << last_diagnostic_.message;
    EXPECT_NE(last_diagnostic_.message.find("s old"), std::string::npos) << last_diagnostic_.message;
  }
  drive(poses, 0.5);
  EXPECT_LT(secondsSinceLastState(), 0.2) << "the broadcast did not resume";
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_pose_sources");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
