// The one reader of private parameters for every ROS shell of the workspace (formation_control's components,
// formation_supervisor, amigobot_sim's simulator, amigobot_driver's driver): type checks, every problem collected
// with the parameter's full name ("parameter /ns/node/name must be ..."), a wrong type an error and never the
// default. The value rules stay with each package's core (parameter_rules.h, SimOptions::validate,
// ClientOptions::validate); failEach() and fail() add their findings to the same list.
#ifndef FORMATION_CONTROL_ROS_PARAMETER_READER_H
#define FORMATION_CONTROL_ROS_PARAMETER_READER_H

#include <ros/ros.h>

#include <optional>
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

/// An XML-RPC int or double as a double (rosparam writes 1 as an int); nothing for any other type.
std::optional<double> asNumber(const XmlRpc::XmlRpcValue& raw);
/// A parameter's value in words, for a message that it has the wrong type ("the string 'fast'", "a dictionary").
std::string shownValue(const XmlRpc::XmlRpcValue& raw);

/// Reads a component's parameters with type checks (a parameter that is set must have the right type; an unset one
/// takes its default). Collects every problem, each with the parameter's full name; throwIfAnyProblem() then refuses
/// the configuration (or problems() hands the list to a shell that reports it otherwise). A parameter with a problem
/// reads as its default. The default is the value passed in, so a field reads in place as
/// `field = params.number("name", field)`.
class ParameterReader
{
public:
  explicit ParameterReader(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  double number(const std::string& name, double default_value);  ///< an integer or a double, finite
  double positiveNumber(const std::string& name, double default_value);
  int integer(const std::string& name, int default_value);
  bool boolean(const std::string& name, bool default_value);
  std::string text(const std::string& name, const std::string& default_value);
  /// A list of strings (of any length).
  std::vector<std::string> texts(const std::string& name, const std::vector<std::string>& default_value);
  /// A text that must be one of `allowed`.
  std::string choice(const std::string& name, const std::string& default_value,
                     const std::vector<std::string>& allowed);
  /// A list of `size` finite numbers; `meaning` says what they are, e.g. "[x, y] in metres".
  std::vector<double> numbers(const std::string& name, const std::vector<double>& default_value, std::size_t size,
                              const std::string& meaning);

  /// A list of any length (none if unset) of lists of `width` finite numbers, e.g. [[start, duration], ...].
  std::vector<std::vector<double>> numberRows(const std::string& name, std::size_t width, const std::string& meaning);

  /// The raw value, if the parameter is set, for a structure the typed readers above do not cover (a map of
  /// fields, a list of maps); its problems go through fail().
  bool raw(const std::string& name, XmlRpc::XmlRpcValue* value) const;
  /// The parameter's full name, for a message about it.
  std::string resolve(const std::string& name) const { return pnh_.resolveName(name); }

  /// Records that parameter `name` breaks `rule` ("must ..."); an empty rule is no problem.
  void fail(const std::string& name, const std::string& rule);
  /// Records each line "name rule" of a core's validation (e.g. SimOptions::validate) as a problem of the private
  /// parameter `name`.
  void failEach(const std::string& lines);
  /// Every problem so far, one a line (no newline after the last); empty when there is none.
  std::string problems() const;
  /// Throws ConfigurationError listing every problem, one a line.
  void throwIfAnyProblem() const;

private:
  /// True when the parameter is set and of `type`; a set value of another type is recorded as a problem.
  bool getOfType(const std::string& name, XmlRpc::XmlRpcValue::Type type, const char* expected,
                 XmlRpc::XmlRpcValue* raw);

  ros::NodeHandle pnh_;
  std::ostringstream problems_;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_PARAMETER_READER_H
