#include "formation_control/parameter_rules.h"

#include <cctype>
#include <cmath>
#include <sstream>

namespace formation_control
{
std::string positiveNumberRule(double value)
{
  if (std::isfinite(value) && value > 0.0)
  {
    return "";
  }
  std::ostringstream out;
  out << "must be a positive number, got " << value;
  return out.str();
}

std::string nonNegativeIntegerRule(int value)
{
  return value >= 0 ? "" : "must not be negative, got " + std::to_string(value);
}

std::string choiceRule(const std::string& value, const std::vector<std::string>& allowed)
{
  for (const auto& option : allowed)
  {
    if (value == option)
    {
      return "";
    }
  }
  std::string options;
  for (std::size_t j = 0; j < allowed.size(); ++j)
  {
    options += (j == 0 ? "'" : j + 1 == allowed.size() ? " or '" : ", '") + allowed[j] + "'";
  }
  return "must be " + options + ", got '" + value + "'";
}

std::string nonEmptyRule(const std::string& value)
{
  return value.empty() ? "must not be empty" : "";
}

std::string topicPatternRule(const std::string& pattern)
{
  const std::string placeholder = "{robot}";
  if (pattern.find(placeholder) == std::string::npos)
  {
    return "must contain {robot} (one topic per robot), got '" + pattern + "'";
  }
  const std::string example = expandTopicPattern(pattern, "robot1");
  for (char c : example)
  {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == '~'))
    {
      return "must be a ROS topic name with {robot} in it, got '" + pattern + "'";
    }
  }
  return "";
}

std::string expandTopicPattern(const std::string& pattern, const std::string& robot)
{
  const std::string placeholder = "{robot}";
  std::string out = pattern;
  for (size_t at = out.find(placeholder); at != std::string::npos; at = out.find(placeholder, at + robot.size()))
  {
    out.replace(at, placeholder.size(), robot);
  }
  return out;
}

}  // namespace formation_control
