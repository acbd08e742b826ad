#include "formation_control/ros/observer_controller_ros.h"

#include "formation_control/ObserverState.h"
#include "formation_control/platoon_functions.h"
#include "formation_control/ros/common.h"

#include <geometry_msgs/Twist.h>

#include <cmath>

namespace formation_control
{
namespace
{
bool allFinite(const std::vector<double>& values)
{
  for (double v : values)
  {
    if (!std::isfinite(v))
    {
      return false;
    }
  }
  return true;
}

std::string lastName(const std::string& ns)
{
  const auto slash = ns.find_last_of('/');
  return slash == std::string::npos ? ns : ns.substr(slash + 1);
}
}  // namespace

ObserverControllerRos::ObserverControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh)
{
  pnh.param<std::string>("robot", robot_, lastName(nh.getNamespace()));
  // Only this robot's block of the design is parsed (the reader says so when the robot is not in it).
  Design design;
  try
  {
    design = loadDesignParameter(pnh, ReadOptions::robotOnly(robot_));
  }
  catch (const ConfigurationError& e)
  {
    throw ConfigurationError(std::string(e.what()) + " [robot from parameter ~robot, default: the namespace]");
  }
  robot_index_ = design.robotIndex(robot_);
  function_count_ = design.functionCount();
  period_ = 1.0 / positiveParam(pnh, "rate", 20.0);
  timeout_ = positiveParam(pnh, "timeout", 0.3);
  pnh.param<std::string>("map_frame", map_frame_, "map");
  pnh.param<std::string>("odom_frame", odom_frame_, robot_ + "/odom");
  std::string platoon_topic;
  pnh.param<std::string>("platoon_topic", platoon_topic, "/platoon/state");
  controller_ = std::make_unique<ObserverController>(design, robot_index_);
  ROS_INFO_STREAM("observer_controller " << robot_ << ": design '" << design.name << "', observer order "
                                         << controller_->order() << ", rate " << 1.0 / period_ << " Hz, timeout "
                                         << timeout_ << " s, heading from odom + " << map_frame_ << " -> "
                                         << odom_frame_);

  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  state_pub_ = nh.advertise<ObserverState>("observer_state", 10);
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  odom_sub_ = nh.subscribe("odom", 5, &ObserverControllerRos::onOdom, this, ros::TransportHints().tcpNoDelay());
  tf_static_sub_ = nh.subscribe("/tf_static", 10, &ObserverControllerRos::onStaticTf, this);
  platoon_sub_ =
      nh.subscribe(platoon_topic, 5, &ObserverControllerRos::onPlatoon, this, ros::TransportHints().tcpNoDelay());
  watchdog_ = nh.createTimer(ros::Duration(period_), &ObserverControllerRos::onWatchdog, this);
}

void ObserverControllerRos::onStaticTf(const tf2_msgs::TFMessage::ConstPtr& msg)
{
  for (const auto& transform : msg->transforms)
  {
    static_tf_.setTransform(transform, "tf_static", true);
  }
  if (!have_map_offset_ && static_tf_.canTransform(map_frame_, odom_frame_, ros::Time(0)))
  {
    const auto t = static_tf_.lookupTransform(map_frame_, odom_frame_, ros::Time(0));
    const auto& q = t.transform.rotation;
    map_offset_yaw_ = yawOf(q.x, q.y, q.z, q.w);
    have_map_offset_ = true;
  }
}

void ObserverControllerRos::onOdom(const nav_msgs::Odometry::ConstPtr& msg)
{
  odom_ = msg;
  last_odom_receipt_ = ros::Time::now();
}

bool ObserverControllerRos::mapHeading(double* theta)
{
  if (!odom_ || !have_map_offset_)
  {
    return false;
  }
  const auto& q = odom_->pose.pose.orientation;
  *theta = wrapAngle(map_offset_yaw_ + yawOf(q.x, q.y, q.z, q.w));
  return std::isfinite(*theta);
}

void ObserverControllerRos::onPlatoon(const PlatoonState::ConstPtr& msg)
{
  const ros::Time now = ros::Time::now();
  if (msg->halt)
  {
    stop("halted by the broadcaster: " + msg->halt_reason);
    return;
  }
  if (static_cast<int>(msg->h.size()) != function_count_ || !allFinite(msg->h) || !std::isfinite(msg->path_heading) ||
      !allFinite(msg->event_jump_h) || !std::isfinite(msg->event_heading_change))
  {
    stop("broadcast rejected: " + std::to_string(msg->h.size()) + " functions (expected " +
         std::to_string(function_count_) + ") or a NaN/Inf value");
    return;
  }
  if ((now - msg->header.stamp).toSec() > timeout_)
  {
    stop("broadcast stale: older than the timeout of " + std::to_string(timeout_) + " s");
    return;
  }
  if (!odom_ || (now - last_odom_receipt_).toSec() > timeout_)
  {
    stop("odometry stale or missing on " + odom_sub_.getTopic());
    return;
  }
  double theta = 0.0;
  if (!mapHeading(&theta))
  {
    stop("no heading: waiting for odometry and the static transform " + map_frame_ + " -> " + odom_frame_);
    return;
  }
  Vector y(1 + function_count_);
  y(0) = wrapAngle(theta - msg->path_heading);
  if (static_cast<int>(msg->theta_bar.size()) > robot_index_ && std::isfinite(msg->theta_bar[robot_index_]))
  {
    // Own heading, on the same 2 pi branch as the broadcast's theta_bar_i, so both wrap together.
    y(0) = msg->theta_bar[robot_index_] + wrapAngle(y(0) - msg->theta_bar[robot_index_]);
  }
  for (int j = 0; j < function_count_; ++j)
  {
    y(1 + j) = msg->h[j];
  }
  double dt = period_;
  if (running_)
  {
    const double since = (msg->header.stamp - last_broadcast_stamp_).toSec();
    if (since <= 0.0)
    {
      return;  // a repeated or reordered broadcast: nothing new to integrate
    }
    dt = std::min(since, 2.0 * period_);
    const int robot_count = static_cast<int>(msg->theta_bar.size());
    if (msg->sequence != last_sequence_ + 1)
    {
      controller_->reset();  // missed broadcasts: wraps or events may be unknown, re-initialise from y
    }
    else if (static_cast<int>(msg->wrap_theta_bar.size()) == robot_count &&
             static_cast<int>(msg->wrap_h.size()) == function_count_ && allFinite(msg->wrap_h) &&
             allFinite(msg->wrap_theta_bar))
    {
      Vector jump(robot_count + function_count_);
      for (int j = 0; j < robot_count; ++j)
      {
        jump(j) = msg->wrap_theta_bar[j];
      }
      for (int j = 0; j < function_count_; ++j)
      {
        jump(robot_count + j) = msg->wrap_h[j];
      }
      if (jump.cwiseAbs().maxCoeff() > 0.0)
      {
        controller_->applyStateJump(jump);
      }
    }
    if (msg->event_id == last_event_id_ + 1 && static_cast<int>(msg->event_jump_h.size()) == function_count_)
    {
      controller_->applyEventJump(Vector::Map(msg->event_jump_h.data(), function_count_), msg->event_heading_change);
    }
    else if (msg->event_id != last_event_id_)
    {
      controller_->reset();  // missed an event: the jump is unknown, re-initialise from y
    }
  }
  else
  {
    controller_->reset();
    controller_->resetApplied({odom_->twist.twist.linear.x, odom_->twist.twist.angular.z});
    ROS_INFO_STREAM("observer_controller " << robot_ << ": running (observer initialised from the broadcast)");
  }
  last_event_id_ = msg->event_id;
  last_sequence_ = msg->sequence;
  last_broadcast_stamp_ = msg->header.stamp;
  running_ = true;
  status_ = "running";
  const ControllerStep step = controller_->step(y, dt);
  geometry_msgs::Twist cmd;
  cmd.linear.x = step.applied.linear;
  cmd.angular.z = step.applied.angular;
  cmd_pub_.publish(cmd);
  publishState(msg->header.stamp, y, step);
  reportStatus(false);
}

void ObserverControllerRos::onWatchdog(const ros::TimerEvent&)
{
  const ros::Time now = ros::Time::now();
  if (running_ && (now - last_broadcast_stamp_).toSec() > timeout_)
  {
    stop("broadcast stale: none for more than the timeout of " + std::to_string(timeout_) + " s");
  }
  else if (running_ && (now - last_odom_receipt_).toSec() > timeout_)
  {
    stop("odometry stale: none for more than the timeout of " + std::to_string(timeout_) + " s");
  }
  else if (!running_)
  {
    // Keep telling a stopped robot to stand still (its own cmd_vel watchdog may be longer than ours).
    cmd_pub_.publish(geometry_msgs::Twist());
  }
  reportStatus(false);
}

void ObserverControllerRos::stop(const std::string& why)
{
  if (running_ || status_ != why)
  {
    ROS_WARN_STREAM_THROTTLE(1.0, "observer_controller " << robot_ << ": stopping: " << why);
  }
  running_ = false;
  status_ = why;
  controller_->reset();
  cmd_pub_.publish(geometry_msgs::Twist());
  ControllerStep zero;
  publishState(ros::Time::now(), Vector(), zero);
  reportStatus(false);
}

void ObserverControllerRos::publishState(const ros::Time& stamp, const Vector& y, const ControllerStep& step)
{
  ObserverState::Ptr state(new ObserverState);
  state->header.stamp = stamp;
  state->robot = robot_;
  state->running = running_;
  state->status = status_;
  const Vector& z = controller_->observerState();
  if (running_)
  {
    state->z.assign(z.data(), z.data() + z.size());
    state->y.assign(y.data(), y.data() + y.size());
  }
  state->demand.linear.x = step.demand.linear;
  state->demand.angular.z = step.demand.angular;
  state->applied.linear.x = step.applied.linear;
  state->applied.angular.z = step.applied.angular;
  state->saturated = step.saturated;
  state->event_id = last_event_id_;
  state_pub_.publish(state);
}

void ObserverControllerRos::reportStatus(bool force)
{
  const ros::Time now = ros::Time::now();
  const bool changed = status_ != reported_status_;
  if (!force && !changed && (now - last_status_report_).toSec() < 1.0)
  {
    return;
  }
  last_status_report_ = now;
  reported_status_ = status_;
  publishDiagnostic(diagnostics_pub_, "formation_control: " + robot_ + " observer controller", robot_,
                    running_ ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
                    status_, {{"event_id", std::to_string(last_event_id_)}});
}

}  // namespace formation_control
