#include "formation_control/ros/common.h"

#include "formation_control/parameter_rules.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace formation_control
{
namespace
{
// A parameter's value in words, for a message that it has the wrong type.
std::string shown(XmlRpc::XmlRpcValue& raw)
{
  switch (raw.getType())
  {
    case XmlRpc::XmlRpcValue::TypeString:
      return "the string '" + static_cast<std::string>(raw) + "'";
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(raw) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return "the integer " + std::to_string(static_cast<int>(raw));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      std::ostringstream out;
      out << "the number " << static_cast<double>(raw);
      return out.str();
    }
    case XmlRpc::XmlRpcValue::TypeArray:
      return "a list of " + std::to_string(raw.size()) + " entries";
    case XmlRpc::XmlRpcValue::TypeStruct:
      return "a dictionary";
    default:
      return "a value of another type";
  }
}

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
      throw ConfigurationError("parameter " + resolved + " must be " + expected + ", got " + shown(raw));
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

bool ParameterReader::get(const std::string& name, XmlRpc::XmlRpcValue* raw) const
{
  return pnh_.getParam(name, *raw);
}

void ParameterReader::fail(const std::string& name, const std::string& rule)
{
  if (!rule.empty())
  {
    problems_ << "parameter " << pnh_.resolveName(name) << " " << rule << "\n";
  }
}

void ParameterReader::throwIfAnyProblem() const
{
  std::string problems = problems_.str();
  if (!problems.empty())
  {
    problems.pop_back();  // the last newline
    throw ConfigurationError(problems);
  }
}

namespace
{
/// An XML-RPC int or double as a double (rosparam writes 1 as an int); nothing for any other type.
std::optional<double> asNumber(XmlRpc::XmlRpcValue& raw)
{
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeDouble)
  {
    return static_cast<double>(raw);
  }
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeInt)
  {
    return static_cast<int>(raw);
  }
  return std::nullopt;
}
}  // namespace

bool ParameterReader::getOfType(const std::string& name, XmlRpc::XmlRpcValue::Type type, const char* expected,
                                XmlRpc::XmlRpcValue* raw)
{
  if (!get(name, raw))
  {
    return false;
  }
  if (raw->getType() != type)
  {
    fail(name, std::string("must be ") + expected + ", got " + shown(*raw));
    return false;
  }
  return true;
}

double ParameterReader::number(const std::string& name, double default_value)
{
  XmlRpc::XmlRpcValue raw;
  if (!get(name, &raw))
  {
    return default_value;
  }
  const std::optional<double> value = asNumber(raw);
  if (!value)
  {
    fail(name, "must be a number, got " + shown(raw));
    return default_value;
  }
  if (!std::isfinite(*value))
  {
    fail(name, "must be finite");
    return default_value;
  }
  return *value;
}

double ParameterReader::positiveNumber(const std::string& name, double default_value)
{
  const double value = number(name, default_value);
  const std::string rule = positiveNumberRule(value);
  fail(name, rule);
  return rule.empty() ? value : default_value;
}

int ParameterReader::integer(const std::string& name, int default_value)
{
  XmlRpc::XmlRpcValue raw;
  return getOfType(name, XmlRpc::XmlRpcValue::TypeInt, "an integer", &raw) ? static_cast<int>(raw) : default_value;
}

bool ParameterReader::boolean(const std::string& name, bool default_value)
{
  XmlRpc::XmlRpcValue raw;
  return getOfType(name, XmlRpc::XmlRpcValue::TypeBoolean, "true or false", &raw) ? static_cast<bool>(raw) :
                                                                                    default_value;
}

std::string ParameterReader::text(const std::string& name, const std::string& default_value)
{
  XmlRpc::XmlRpcValue raw;
  return getOfType(name, XmlRpc::XmlRpcValue::TypeString, "a string", &raw) ? static_cast<std::string>(raw) :
                                                                              default_value;
}

std::string ParameterReader::choice(const std::string& name, const std::string& default_value,
                                    const std::vector<std::string>& allowed)
{
  const std::string value = text(name, default_value);
  const std::string rule = choiceRule(value, allowed);
  fail(name, rule);
  return rule.empty() ? value : default_value;
}

std::vector<double> ParameterReader::numbers(const std::string& name, const std::vector<double>& default_value,
                                             std::size_t size, const std::string& meaning)
{
  XmlRpc::XmlRpcValue raw;
  if (!get(name, &raw))
  {
    return default_value;
  }
  const std::string rule = "must be a list of " + std::to_string(size) + " finite numbers " + meaning;
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<std::size_t>(raw.size()) != size)
  {
    fail(name, rule + ", got " + shown(raw));
    return default_value;
  }
  std::vector<double> values(size);
  for (int j = 0; j < raw.size(); ++j)
  {
    const std::optional<double> value = asNumber(raw[j]);
    if (!value || !std::isfinite(*value))
    {
      fail(name, rule + ", got " + shown(raw));
      return default_value;
    }
    values[j] = *value;
  }
  return values;
}

std::vector<std::vector<double>> ParameterReader::numberRows(const std::string& name, std::size_t width,
                                                             const std::string& meaning)
{
  XmlRpc::XmlRpcValue raw;
  if (!get(name, &raw))
  {
    return {};
  }
  const std::string rule =
      "must be a list of lists of " + std::to_string(width) + " finite numbers " + meaning + " (e.g. [] for none)";
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeArray)
  {
    fail(name, rule + ", got " + shown(raw));
    return {};
  }
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < raw.size(); ++i)
  {
    XmlRpc::XmlRpcValue& row = raw[i];
    if (row.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<std::size_t>(row.size()) != width)
    {
      fail(name, rule + ", got " + shown(raw));
      return {};
    }
    std::vector<double> values(width);
    for (int j = 0; j < row.size(); ++j)
    {
      const std::optional<double> value = asNumber(row[j]);
      if (!value || !std::isfinite(*value))
      {
        fail(name, rule + ", got " + shown(raw));
        return {};
      }
      values[j] = *value;
    }
    rows.push_back(values);
  }
  return rows;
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
    diagnostic_msgs::KeyValue pair;
    pair.key = kv.first;
    pair.value = kv.second;
    status.values.push_back(pair);
  }
  array.status.push_back(status);
  publisher.publish(array);
}

double yawOf(double x, double y, double z, double w)
{
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

}  // namespace formation_control
