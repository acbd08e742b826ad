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

}  // namespace formation_control

#endif  // FORMATION_CONTROL_PARAMETER_RULES_H
