// What every shell's /diagnostics needs, defined once (formation_control, amigobot_sim, amigobot_driver): a
// key-value pair and a value as text.
#ifndef FORMATION_CONTROL_ROS_DIAGNOSTICS_H
#define FORMATION_CONTROL_ROS_DIAGNOSTICS_H

#include <diagnostic_msgs/KeyValue.h>

#include <sstream>
#include <string>

namespace formation_control
{
inline diagnostic_msgs::KeyValue keyValue(const std::string& key, const std::string& value)
{
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

/// The value as operator<< writes it (default precision: what a reader of /diagnostics needs).
template <typename T>
std::string toText(const T& value)
{
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_DIAGNOSTICS_H
