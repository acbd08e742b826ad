#include "formation_control/ros/centralized_controller_ros.h"

#include "formation_control/ObserverState.h"
#include "formation_control/ros/common.h"

#include <geometry_msgs/Twist.h>

#include <cmath>

namespace formation_control
{
CentralizedControllerRos::CentralizedControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh)
  : design_(loadDesignParameter(pnh))
{
  period_ = 1.0 / positiveParam(pnh, "rate", 20.0);
  timeout_ = positiveParam(pnh, "timeout", 0.3);
  std::string platoon_topic;
  pnh.param<std::string>("platoon_topic", platoon_topic, "/platoon/state");
  controller_ = std::make_unique<CentralizedController>(design_);
  for (const auto& robot : design_.robots)
  {
    cmd_pubs_.push_back(nh.advertise<geometry_msgs::Twist>(robot + "/cmd_vel", 1));
    state_pubs_.push_back(nh.advertise<ObserverState>(robot + "/observer_state", 10));
  }
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  platoon_sub_ =
      nh.subscribe(platoon_topic, 5, &CentralizedControllerRos::onPlatoon, this, ros::TransportHints().tcpNoDelay());
  watchdog_ = nh.createTimer(ros::Duration(period_), &CentralizedControllerRos::onWatchdog, this);
  ROS_INFO_STREAM("centralized_controller: design '" << design_.name << "', " << design_.robotCount()
                                                     << " robots, u = F S, timeout " << timeout_ << " s");
}

void CentralizedControllerRos::onPlatoon(const PlatoonState::ConstPtr& msg)
{
  const ros::Time now = ros::Time::now();
  const int n = design_.stateCount(), robot_count = design_.robotCount();
  if (msg->halt)
  {
    stop("halted by the broadcaster: " + msg->halt_reason);
    return;
  }
  Vector s(n);
  bool ok = static_cast<int>(msg->theta_bar.size()) == robot_count &&
            static_cast<int>(msg->h.size()) == design_.functionCount();
  for (int j = 0; ok && j < n; ++j)
  {
    s(j) = j < robot_count ? msg->theta_bar[j] : msg->h[j - robot_count];
    ok = std::isfinite(s(j));
  }
  if (!ok)
  {
    stop("broadcast rejected: wrong sizes or a NaN/Inf value");
    return;
  }
  if ((now - msg->header.stamp).toSec() > timeout_)
  {
    stop("broadcast stale: older than the timeout of " + std::to_string(timeout_) + " s");
    return;
  }
  double dt = period_;
  if (running_)
  {
    const double since = (msg->header.stamp - last_stamp_).toSec();
    if (since <= 0.0)
    {
      return;
    }
    dt = std::min(since, 2.0 * period_);
  }
  else
  {
    for (int i = 0; i < robot_count; ++i)
    {
      controller_->resetApplied(i, VelocityCommand());  // the robots were told to stand still
    }
  }
  running_ = true;
  status_ = "running";
  last_stamp_ = msg->header.stamp;
  event_id_ = msg->event_id;
  publish(msg->header.stamp, controller_->step(s, dt), s);
}

void CentralizedControllerRos::publish(const ros::Time& stamp, const std::vector<ControllerStep>& steps,
                                       const Vector& s)
{
  const int robot_count = design_.robotCount();
  for (int i = 0; i < robot_count; ++i)
  {
    geometry_msgs::Twist cmd;
    cmd.linear.x = steps[i].applied.linear;
    cmd.angular.z = steps[i].applied.angular;
    cmd_pubs_[i].publish(cmd);
    ObserverState::Ptr state(new ObserverState);
    state->header.stamp = stamp;
    state->robot = design_.robots[i];
    state->running = running_;
    state->status = status_;
    if (running_)
    {
      state->y.push_back(s(i));
      state->y.insert(state->y.end(), s.data() + robot_count, s.data() + s.size());
    }
    state->demand.linear.x = steps[i].demand.linear;
    state->demand.angular.z = steps[i].demand.angular;
    state->applied = cmd;
    state->saturated = steps[i].saturated;
    state->event_id = event_id_;
    state_pubs_[i].publish(state);
  }
  const ros::Time now = ros::Time::now();
  if (status_ != reported_ || (now - last_report_).toSec() >= 1.0)
  {
    reported_ = status_;
    last_report_ = now;
    publishDiagnostic(diagnostics_pub_, "formation_control: centralized controller", "platoon",
                      running_ ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
                      status_);
  }
}

void CentralizedControllerRos::onWatchdog(const ros::TimerEvent&)
{
  const ros::Time now = ros::Time::now();
  if (running_ && (now - last_stamp_).toSec() > timeout_)
  {
    stop("broadcast stale: none for more than the timeout of " + std::to_string(timeout_) + " s");
  }
  else if (!running_)
  {
    stop(status_);
  }
}

void CentralizedControllerRos::stop(const std::string& why)
{
  if (running_ || why != status_)
  {
    ROS_WARN_STREAM_THROTTLE(1.0, "centralized_controller: stopping: " << why);
  }
  running_ = false;
  status_ = why;
  publish(ros::Time::now(), std::vector<ControllerStep>(design_.robotCount()), Vector());
}

}  // namespace formation_control
