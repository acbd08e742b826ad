// Benchmark nodelet (prints, never fails): broadcast-to-cmd_vel latency inside one nodelet manager. Plays the
// broadcaster and every robot's odometry for the observer controllers loaded beside it, stamps each broadcast
// with the steady clock, and measures until each robot's cmd_vel arrives. Wall time (use_sim_time false).
// Private parameters: broadcasts (400), rate [Hz] (20).
#include "formation_control/PlatoonState.h"
#include "formation_control/parameter_rules.h"
#include "formation_control/ros/common.h"

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <numeric>

namespace formation_control
{
class LatencyProbeNodelet : public nodelet::Nodelet
{
  using Clock = std::chrono::steady_clock;

  void onInit() override
  {
    ros::NodeHandle nh = getNodeHandle(), pnh = getPrivateNodeHandle();
    design_ = loadDesignParameter(pnh);
    ParameterReader params(pnh);
    broadcasts_ = params.integer("broadcasts", 400);
    params.fail("broadcasts", nonNegativeIntegerRule(broadcasts_));
    rate_ = params.positiveNumber("rate", 20.0);
    params.throwIfAnyProblem();  // onInit's exception fails the load, naming the parameter
    platoon_pub_ = nh.advertise<PlatoonState>("/platoon/state", 5);
    tf_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    tf2_msgs::TFMessage statics;
    for (int i = 0; i < design_.robotCount(); ++i)
    {
      const std::string& robot = design_.robots[i];
      odom_pubs_.push_back(nh.advertise<nav_msgs::Odometry>(robot + "/odom", 5));
      cmd_subs_.push_back(nh.subscribe<geometry_msgs::Twist>(
          robot + "/cmd_vel", 5, [this, i](const geometry_msgs::Twist::ConstPtr&) { onCmd(i); }));
      geometry_msgs::TransformStamped t;
      t.header.stamp = ros::Time::now();
      t.header.frame_id = "map";
      t.child_frame_id = robot + "/odom";
      t.transform.rotation.w = 1.0;
      statics.transforms.push_back(t);
    }
    tf_pub_.publish(statics);
    arrived_.assign(design_.robotCount(), false);
    timer_ = nh.createWallTimer(ros::WallDuration(1.0 / rate_), &LatencyProbeNodelet::onTimer, this);
  }

  void onCmd(int robot)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!in_flight_ || arrived_[robot])
    {
      return;
    }
    arrived_[robot] = true;
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - sent_).count();
    if (++arrivals_ == design_.robotCount())
    {
      last_us_.push_back(us);
      in_flight_ = false;
    }
    if (arrivals_ == 1)
    {
      first_us_.push_back(us);
    }
  }

  void onTimer(const ros::WallTimerEvent&)
  {
    for (auto& pub : odom_pubs_)
    {
      nav_msgs::Odometry::Ptr odom(new nav_msgs::Odometry);
      odom->header.stamp = ros::Time::now();
      odom->pose.pose.orientation.w = 1.0;
      pub.publish(odom);
    }
    if (++ticks_ < 20)
    {
      return;  // let every controller see odometry and the static transform first
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (sent_count_ >= broadcasts_)
    {
      report();
      return;
    }
    PlatoonState::Ptr state(new PlatoonState);
    state->header.stamp = ros::Time::now();
    state->shape = design_.shapes.front().name;
    state->robots = design_.robots;
    state->theta_bar.assign(design_.robotCount(), 0.0);
    state->h.assign(design_.functionCount(), 0.01);
    state->event_jump_h.assign(design_.functionCount(), 0.0);
    // A complete broadcast (the controllers refuse one that does not fit the design), no wraps, no events.
    state->wrap_theta_bar.assign(design_.robotCount(), 0.0);
    state->wrap_turns.assign(design_.robotCount(), 0);
    state->wrap_h.assign(design_.functionCount(), 0.0);
    state->event_jump_h_total.assign(design_.functionCount(), 0.0);
    std::fill(arrived_.begin(), arrived_.end(), false);
    arrivals_ = 0;
    in_flight_ = true;
    sent_ = Clock::now();
    ++sent_count_;
    state->sequence = static_cast<uint32_t>(sent_count_);  // a repeated sequence is a duplicate: not used
    platoon_pub_.publish(state);
  }

  static double percentile(std::vector<double> v, double p)
  {
    if (v.empty())
    {
      return 0.0;
    }
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
  }

  void report()
  {
    if (reported_)
    {
      return;
    }
    reported_ = true;
    timer_.stop();
    auto line = [&](const char* what, const std::vector<double>& v) {
      const double mean = v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
      std::printf("latency %-28s N=%-3d samples %4zu  mean %8.1f us  median %8.1f us  p99 %8.1f us  max %8.1f us\n",
                  what, design_.robotCount(), v.size(), mean, percentile(v, 0.5), percentile(v, 0.99),
                  percentile(v, 1.0));
    };
    line("broadcast -> first cmd_vel", first_us_);
    line("broadcast -> last cmd_vel", last_us_);
    std::fflush(stdout);
    ros::shutdown();
  }

  Design design_;
  int broadcasts_ = 400, ticks_ = 0, sent_count_ = 0, arrivals_ = 0;
  double rate_ = 20.0;
  ros::Publisher platoon_pub_, tf_pub_;
  std::vector<ros::Publisher> odom_pubs_;
  std::vector<ros::Subscriber> cmd_subs_;
  ros::WallTimer timer_;
  std::mutex mutex_;
  std::vector<bool> arrived_;
  bool in_flight_ = false, reported_ = false;
  Clock::time_point sent_;
  std::vector<double> first_us_, last_us_;
};
}  // namespace formation_control

PLUGINLIB_EXPORT_CLASS(formation_control::LatencyProbeNodelet, nodelet::Nodelet)
