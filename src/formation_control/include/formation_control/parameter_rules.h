// The value rules of formation_control's parameters, ROS-free: each returns the rule a value breaks, in words
// that follow the parameter's name ("must be ..."), or an empty string if the value is fine.
#ifndef FORMATION_CONTROL_PARAMETER_RULES_H
#define FORMATION_CONTROL_PARAMETER_RULES_H

#include <string>
#include <vector>

namespace formation_control
{
std::string positiveNumberRule(double value);
std::string nonNegativeIntegerRule(int value);
std::string choiceRule(const std::string& value, const std::vector<std::string>& allowed);
std::string nonEmptyRule(const std::string& value);
/// A per-robot topic name pattern: contains "{robot}" (replaced by each robot's name), otherwise a valid name.
std::string topicPatternRule(const std::string& pattern);
/// The pattern with every "{robot}" replaced by `robot`.
std::string expandTopicPattern(const std::string& pattern, const std::string& robot);

}  // namespace formation_control

#endif  // FORMATION_CONTROL_PARAMETER_RULES_H
