#include "formation_control/ros/common.h"

#include <cmath>

namespace formation_control
{
namespace
{
bool getStringParam(const ros::NodeHandle& pnh, const std::string& name, std::string* value)
{
  return pnh.getParam(name, *value) || ros::param::get("/formation/" + name, *value);
}
}  // namespace

Design loadDesignParameter(const ros::NodeHandle& pnh, const ReadOptions& options)
{
  Design design;
  std::string error, text, path;
  if (getStringParam(pnh, "design_yaml", &text))
  {
    if (!parseDesign(text, &design, &error, options))
    {
      throw ConfigurationError("parameter design_yaml: " + error);
    }
  }
  else if (getStringParam(pnh, "design", &path))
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
        "/formation/design_yaml or /formation/design");
  }
  std::vector<std::string> robots;
  if (pnh.getParam("robots", robots) || ros::param::get("/formation/spec/robots", robots))
  {
    if (!checkRobotsMatch(design, robots, &error))
    {
      throw ConfigurationError(error);
    }
  }
  return design;
}

double positiveParam(const ros::NodeHandle& pnh, const std::string& name, double default_value)
{
  double value = default_value;
  pnh.param(name, value, default_value);
  if (!std::isfinite(value) || value <= 0.0)
  {
    throw ConfigurationError("parameter ~" + name + " must be a positive number, got " + std::to_string(value));
  }
  return value;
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
