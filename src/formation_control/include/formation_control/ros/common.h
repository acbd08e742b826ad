// Helpers shared by the formation_control nodelets: the design as a parameter, validated parameters, diagnostics.
#ifndef FORMATION_CONTROL_ROS_COMMON_H
#define FORMATION_CONTROL_ROS_COMMON_H

#include "formation_control/PlatoonState.h"
#include "formation_control/design.h"
#include "formation_control/platoon_broadcast.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <sstream>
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
/// `~robots` or `/formation/spec/robots` list is set (the launch files load the spec there). With `~design_wait`
/// [s] > 0 it first waits that long for one of them to be set (a robot started by hand before the central machine).
/// Throws ConfigurationError.
Design loadDesignParameter(const ros::NodeHandle& pnh, const ReadOptions& options = ReadOptions());

/// Reads a component's parameters with type checks (a parameter that is set must have the right type; an unset one
/// takes its default) and the value rules of parameter_rules.h. Collects every problem, each with the parameter's
/// full name; throwIfAnyProblem() then refuses the configuration. A parameter with a problem reads as its default.
class ParameterReader
{
public:
  explicit ParameterReader(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  double number(const std::string& name, double default_value);  ///< an integer or a double, finite
  double positiveNumber(const std::string& name, double default_value);
  int integer(const std::string& name, int default_value);
  bool boolean(const std::string& name, bool default_value);
  std::string text(const std::string& name, const std::string& default_value);
  /// A text that must be one of `allowed`.
  std::string choice(const std::string& name, const std::string& default_value,
                     const std::vector<std::string>& allowed);
  /// A list of `size` finite numbers; `meaning` says what they are, e.g. "[x, y] in metres".
  std::vector<double> numbers(const std::string& name, const std::vector<double>& default_value, std::size_t size,
                              const std::string& meaning);

  /// A list of any length (none if unset) of lists of `width` finite numbers, e.g. [[start, duration], ...].
  std::vector<std::vector<double>> numberRows(const std::string& name, std::size_t width, const std::string& meaning);
  /// Records that parameter `name` breaks `rule` ("must ..."); an empty rule is no problem.
  void fail(const std::string& name, const std::string& rule);
  /// Throws ConfigurationError listing every problem, one a line.
  void throwIfAnyProblem() const;

private:
  bool get(const std::string& name, XmlRpc::XmlRpcValue* raw) const;
  /// True when the parameter is set and of `type`; a set value of another type is recorded as a problem.
  bool getOfType(const std::string& name, XmlRpc::XmlRpcValue::Type type, const char* expected,
                 XmlRpc::XmlRpcValue* raw);

  ros::NodeHandle pnh_;
  std::ostringstream problems_;
};

/// PlatoonState and its plain mirror (the core's protocol types).
PlatoonBroadcast fromMessage(const PlatoonState& msg);
PlatoonState::Ptr toMessage(const PlatoonBroadcast& broadcast, const std::string& frame_id);

/// Publishes one diagnostic status (OK / WARN / ERROR) with key-value pairs.
void publishDiagnostic(ros::Publisher& publisher, const std::string& name, const std::string& hardware_id,
                       unsigned char level, const std::string& message,
                       const std::vector<std::pair<std::string, std::string>>& values = {});

/// Yaw [rad] of a quaternion (x, y, z, w) about z.
double yawOf(double x, double y, double z, double w);

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_COMMON_H
