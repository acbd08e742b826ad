#include "formation_control/ros/common.h"

#include "formation_control/ros/diagnostics.h"

#include <algorithm>
#include <cmath>

namespace formation_control
{
namespace
{
/// The private parameter `name`, else the global `global_name`: true when one is set. A value of another type
/// than T is a ConfigurationError naming the parameter (it would otherwise read as "not set").
template <typename T>
bool getDesignParam(const ros::NodeHandle& pnh, const std::string& name, const std::string& global_name,
                    XmlRpc::XmlRpcValue::Type type, const char* expected, T* value)
{
  for (const std::string& resolved : {pnh.resolveName(name), global_name})
  {
    XmlRpc::XmlRpcValue raw;
    if (!ros::param::get(resolved, raw))
    {
      continue;
    }
    if (raw.getType() != type)
    {
      throw ConfigurationError("parameter " + resolved + " must be " + expected + ", got " + shownValue(raw));
    }
    return ros::param::get(resolved, *value);
  }
  return false;
}
}  // namespace

Design loadDesignParameter(const ros::NodeHandle& pnh, const ReadOptions& options)
{
  Design design;
  std::string error, text, path;
  // A robot's part started by hand may come up before the central machine has set the design: wait for it
  // (~design_wait [s] of wall time; 0, the default, does not wait).
  ParameterReader params(pnh);
  const double wait = params.number("design_wait", 0.0);
  if (wait < 0.0)
  {
    params.fail("design_wait", "must be >= 0 [s], got " + std::to_string(wait));
  }
  params.throwIfAnyProblem();
  const std::vector<std::string> design_params = {pnh.resolveName("design_yaml"), "/formation/design_yaml",
                                                  pnh.resolveName("design"), "/formation/design"};
  auto any_set = [&design_params] {
    return std::any_of(design_params.begin(), design_params.end(),
                       [](const std::string& name) { return ros::param::has(name); });
  };
  if (wait > 0.0 && !any_set())
  {
    ROS_INFO_STREAM(pnh.getNamespace() << ": waiting up to " << wait
                                       << " s for the design (/formation/design_yaml, set by the central machine)");
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wait);
    while (ros::ok() && !any_set() && ros::WallTime::now() < give_up)
    {
      ros::WallDuration(0.2).sleep();
    }
  }
  if (getDesignParam(pnh, "design_yaml", "/formation/design_yaml", XmlRpc::XmlRpcValue::TypeString,
                     "a string (the design file's text)", &text))
  {
    if (!parseDesign(text, &design, &error, options))
    {
      throw ConfigurationError("parameter design_yaml: " + error);
    }
  }
  else if (getDesignParam(pnh, "design", "/formation/design", XmlRpc::XmlRpcValue::TypeString,
                          "a string (a design file's path)", &path))
  {
    if (!loadDesignFile(path, &design, &error, options))
    {
      throw ConfigurationError("parameter design: " + error);
    }
  }
  else
  {
    throw ConfigurationError(
        "no design: set ~design_yaml (the design file's text) or ~design (its path), or "
        "/formation/design_yaml or /formation/design" +
        (wait > 0.0 ? " (waited " + std::to_string(wait) + " s: is the central machine's launch running?)" :
                      std::string()));
  }
  std::vector<std::string> robots;
  if (getDesignParam(pnh, "robots", "/formation/spec/robots", XmlRpc::XmlRpcValue::TypeArray, "a list of robot names",
                     &robots))
  {
    if (!checkRobotsMatch(design, robots, &error))
    {
      throw ConfigurationError(error);
    }
  }
  return design;
}

PlatoonBroadcast fromMessage(const PlatoonState& msg)
{
  PlatoonBroadcast b;
  b.stamp = msg.header.stamp.toSec();
  b.shape = msg.shape;
  b.path_heading = msg.path_heading;
  b.path_point_x = msg.path_point.x;
  b.path_point_y = msg.path_point.y;
  b.robots = msg.robots;
  b.theta_bar = msg.theta_bar;
  b.sequence = msg.sequence;
  b.wrap_theta_bar = msg.wrap_theta_bar;
  b.wrap_h = msg.wrap_h;
  b.wrap_turns = msg.wrap_turns;
  b.h = msg.h;
  b.event_id = msg.event_id;
  b.event = msg.event;
  b.event_stamp = msg.event_stamp.toSec();
  b.event_jump_h = msg.event_jump_h;
  b.event_heading_change = msg.event_heading_change;
  b.event_jump_h_total = msg.event_jump_h_total;
  b.event_heading_change_total = msg.event_heading_change_total;
  b.halt = msg.halt;
  b.halt_reason = msg.halt_reason;
  b.on_track = msg.on_track;
  b.mode = msg.mode;
  b.curvature = msg.curvature;
  b.reference_arc_length = msg.reference_arc_length;
  b.track_curvature = msg.track_curvature;
  b.design_version = msg.design_version;
  return b;
}

PlatoonState::Ptr toMessage(const PlatoonBroadcast& b, const std::string& frame_id)
{
  PlatoonState::Ptr msg(new PlatoonState);
  msg->header.stamp.fromSec(b.stamp);
  msg->header.frame_id = frame_id;
  msg->shape = b.shape;
  msg->path_heading = b.path_heading;
  msg->path_point.x = b.path_point_x;
  msg->path_point.y = b.path_point_y;
  msg->robots = b.robots;
  msg->theta_bar = b.theta_bar;
  msg->sequence = b.sequence;
  msg->wrap_theta_bar = b.wrap_theta_bar;
  msg->wrap_h = b.wrap_h;
  msg->wrap_turns = b.wrap_turns;
  msg->h = b.h;
  msg->event_id = b.event_id;
  msg->event = b.event;
  msg->event_stamp.fromSec(b.event_stamp);
  msg->event_jump_h = b.event_jump_h;
  msg->event_heading_change = b.event_heading_change;
  msg->event_jump_h_total = b.event_jump_h_total;
  msg->event_heading_change_total = b.event_heading_change_total;
  msg->halt = b.halt;
  msg->halt_reason = b.halt_reason;
  msg->on_track = b.on_track;
  msg->mode = b.mode;
  msg->curvature = b.curvature;
  msg->reference_arc_length = b.reference_arc_length;
  msg->track_curvature = b.track_curvature;
  msg->design_version = b.design_version;
  return msg;
}

void publishDiagnostic(ros::Publisher& publisher, const std::string& name, const std::string& hardware_id,
                       unsigned char level, const std::string& message,
                       const std::vector<std::pair<std::string, std::string>>& values)
{
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus status;
  status.level = level;
  status.name = name;
  status.hardware_id = hardware_id;
  status.message = message;
  for (const auto& kv : values)
  {
    status.values.push_back(keyValue(kv.first, kv.second));
  }
  array.status.push_back(status);
  publisher.publish(array);
}

double yawOf(double x, double y, double z, double w)
{
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

}  // namespace formation_control
