// Helpers shared by the formation_control nodelets: the design as a parameter, validated parameters, diagnostics.
#ifndef FORMATION_CONTROL_ROS_COMMON_H
#define FORMATION_CONTROL_ROS_COMMON_H

#include "formation_control/design.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace formation_control
{
/// Thrown by a component's constructor when its parameters are unusable; the message says which and why.
class ConfigurationError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Loads the design: private `~design_yaml` (the file's text) or `~design` (a path), else the same names under
/// the global `/formation` namespace (where the launch files put them). Checks the launched robots when a
/// `~robots` or `/formation/spec/robots` list is set (the launch files load the spec there). Throws ConfigurationError.
Design loadDesignParameter(const ros::NodeHandle& pnh, const ReadOptions& options = ReadOptions());

/// A positive finite double parameter with a default; throws ConfigurationError naming it.
double positiveParam(const ros::NodeHandle& pnh, const std::string& name, double default_value);

/// Publishes one diagnostic status (OK / WARN / ERROR) with key-value pairs.
void publishDiagnostic(ros::Publisher& publisher, const std::string& name, const std::string& hardware_id,
                       unsigned char level, const std::string& message,
                       const std::vector<std::pair<std::string, std::string>>& values = {});

/// Yaw [rad] of a quaternion (x, y, z, w) about z.
double yawOf(double x, double y, double z, double w);

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_COMMON_H
