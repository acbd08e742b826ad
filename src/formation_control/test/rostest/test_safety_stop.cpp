// The sonar safety layer against the simulator (test/rostest/safety_stop.test): constant demands on each robot's
// safety_demand; from ground truth, every robot must reach the demanded speed, stop, and stop short (>= 0.05 m,
// surface to wall or surface to surface) of what it was driven at, without a collision.
#include <formation_design/types.h>
#include "../sim_clock.h"

#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_msgs/UInt32.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <mutex>
#include <string>
#include <vector>

namespace
{
constexpr double R = formation_design::AMIGOBOT_RADIUS;
constexpr double WALL_AHEAD = 5.95;    ///< [m] face of the wall ahead of robot1 (fixtures/safety_world.yaml)
constexpr double WALL_BEHIND = -2.95;  ///< [m] face of the wall behind robot2

struct Track
{
  double x = 0.0, y = 0.0, speed = 0.0, peak_speed = 0.0, last_moving = 0.0;
  double safety_time = -1.0;
  bool seen = false;
};

class SafetyStop : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ros::NodeHandle pnh("~");
    pnh.param("case", case_, std::string("wall"));
    pnh.param("speed", speed_, 1.0);
    demands_ = case_ == "wall" ? std::vector<double>{speed_, -0.5} : std::vector<double>{speed_, speed_};
    tracks_.resize(2);
    for (int i = 0; i < 2; ++i)
    {
      const std::string robot = "robot" + std::to_string(i + 1);
      pubs_.push_back(nh_.advertise<geometry_msgs::Twist>(robot + "/safety_demand", 5));
      subs_.push_back(nh_.subscribe<nav_msgs::Odometry>(robot + "/ground_truth", 20,
                                                        [this, i](const nav_msgs::Odometry::ConstPtr& m) {
                                                          std::lock_guard<std::mutex> lock(mutex_);
                                                          Track& t = tracks_[i];
                                                          t.x = m->pose.pose.position.x;
                                                          t.y = m->pose.pose.position.y;
                                                          t.speed = m->twist.twist.linear.x;
                                                          t.peak_speed = std::max(t.peak_speed, std::abs(t.speed));
                                                          if (std::abs(t.speed) > 1e-3)
                                                          {
                                                            t.last_moving = m->header.stamp.toSec();
                                                          }
                                                          t.seen = true;
                                                        }));
      subs_.push_back(nh_.subscribe<std_msgs::Float64>(robot + "/safety_intervention_time", 5,
                                                       [this, i](const std_msgs::Float64::ConstPtr& m) {
                                                         std::lock_guard<std::mutex> lock(mutex_);
                                                         tracks_[i].safety_time = m->data;
                                                       }));
    }
    subs_.push_back(
        nh_.subscribe<std_msgs::UInt32>("/amigobot_sim/collisions", 1, [this](const std_msgs::UInt32::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          collisions_ = m->data;
        }));
    timer_ = nh_.createTimer(ros::Duration(0.05), [this](const ros::TimerEvent&) {
      for (std::size_t i = 0; i < pubs_.size(); ++i)
      {
        geometry_msgs::Twist cmd;
        cmd.linear.x = demands_[i];
        pubs_[i].publish(cmd);
      }
    });
  }

  void TearDown() override
  {
    timer_.stop();
    for (auto& s : subs_)
    {
      s.shutdown();
    }
  }

  bool runUntil(double until) { return formation_control::runUntilSimTime(until); }

  ros::NodeHandle nh_;
  std::string case_;
  double speed_ = 1.0;
  std::vector<double> demands_;
  std::vector<ros::Publisher> pubs_;
  std::vector<ros::Subscriber> subs_;
  ros::Timer timer_;
  std::mutex mutex_;
  std::vector<Track> tracks_;
  uint32_t collisions_ = 0;
};

TEST_F(SafetyStop, StopsShortOfWhatItIsDrivenAt)
{
  const double until = 28.0;
  ASSERT_TRUE(runUntil(until)) << "the simulated clock stopped";
  ros::WallDuration(0.5).sleep();  // the last latched intervention times
  std::lock_guard<std::mutex> lock(mutex_);
  for (int i = 0; i < 2; ++i)
  {
    const Track& t = tracks_[i];
    ASSERT_TRUE(t.seen) << "no ground truth of robot" << i + 1;
    std::cout << "robot" << i + 1 << " demanded " << demands_[i] << " m/s: peak speed " << t.peak_speed
              << " m/s, stopped at x = " << t.x << " m (last moving at t = " << t.last_moving
              << " s), safety layer intervention time " << t.safety_time << " s" << std::endl;
    EXPECT_GE(t.peak_speed, 0.95 * std::abs(demands_[i])) << "robot" << i + 1 << " never reached the demanded speed";
    EXPECT_LT(t.last_moving, until - 2.0) << "robot" << i + 1 << " did not stop";
    EXPECT_GT(t.safety_time, 0.0) << "robot" << i + 1 << ": the layer reported no intervention";
  }
  if (case_ == "wall")
  {
    const double ahead = WALL_AHEAD - tracks_[0].x - R;
    const double behind = tracks_[1].x - WALL_BEHIND - R;
    std::cout << "wall case at " << speed_ << " m/s: robot1 stopped " << ahead
              << " m (surface to wall) short of the wall ahead; robot2 reversing at 0.5 m/s stopped " << behind
              << " m short of the wall behind" << std::endl;
    EXPECT_GE(ahead, 0.05);
    EXPECT_GE(behind, 0.05);
    EXPECT_GT(tracks_[0].x, 3.0) << "robot1 stopped far too early";
    EXPECT_LT(tracks_[1].x, -1.5) << "robot2 stopped far too early";
  }
  else
  {
    const double gap = std::hypot(tracks_[1].x - tracks_[0].x, tracks_[1].y - tracks_[0].y) - 2.0 * R;
    std::cout << "head-on at " << speed_ << " m/s each: the robots stopped " << gap << " m apart (surfaces)"
              << std::endl;
    EXPECT_GE(gap, 0.05);
    EXPECT_LT(gap, 2.0) << "stopped far too early";
  }
  EXPECT_EQ(collisions_, 0u);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_safety_stop");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
