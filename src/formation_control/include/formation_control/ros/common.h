// Helpers shared by the formation_control nodelets: the design as a parameter, validated parameters (the reader is
// parameter_reader.h, included here), diagnostics.
#ifndef FORMATION_CONTROL_ROS_COMMON_H
#define FORMATION_CONTROL_ROS_COMMON_H

#include "formation_control/PlatoonState.h"
#include "formation_control/design.h"
#include "formation_control/platoon_broadcast.h"
#include "formation_control/ros/parameter_reader.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <string>
#include <vector>

namespace formation_control
{
/// Loads the design: private `~design_yaml` (the file's text) or `~design` (a path), else the same names under
/// the global `/formation` namespace (where the launch files put them). Checks the launched robots when a
/// `~robots` or `/formation/spec/robots` list is set (the launch files load the spec there). With `~design_wait`
/// [s] > 0 it first waits that long for one of them to be set (a robot started by hand before the central machine).
/// Throws ConfigurationError.
Design loadDesignParameter(const ros::NodeHandle& pnh, const ReadOptions& options = ReadOptions());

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
