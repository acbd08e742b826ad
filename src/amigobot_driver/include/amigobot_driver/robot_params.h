// AmigoBot parameters per SYNC2 subtype (ARIA params/amigo.p, amigo-sh.p; docs/amigobot_protocol.md, "Robot parameters
// per subtype").
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace amigobot_driver
{
struct SonarPose
{
  double x_m = 0.0;          // forward of the robot centre
  double y_m = 0.0;          // left of the robot centre
  double heading_rad = 0.0;  // counter-clockwise from forward
};

constexpr int AMIGOBOT_SONAR_COUNT = 8;

struct RobotParams
{
  std::string subtype;                      // lower case, as selected
  double angle_conv_rad = 0.001534;         // rad per THPOS unit (2 pi / 4096)
  double dist_conv_mm = 1.0;                // mm per XPOS/YPOS unit
  double vel_conv_mm_s = 1.0;               // mm/s per wheel velocity unit
  double range_conv_mm = 1.0;               // mm per sonar range unit
  double diff_conv = 0.011;                 // rad/s per (R - L)/2 mm/s; effective half wheel base = 1/diff_conv mm
  int vel2_divisor = 20;                    // mm/s per VEL2 unit
  double max_vel_mm_s = 1000.0;             // absolute limit (MaxVelocity)
  double max_rot_vel_deg_s = 300.0;         // absolute limit (MaxRVelocity)
  int switch_to_baud = 38400;               // SwitchToBaudRate
  double sonar_min_range_m = 0.1;           // AMRISim ranger model
  double sonar_max_range_m = 5.0;           // ARIA ArSonarDevice default / AMRISim
  double sonar_field_of_view_rad = 0.5236;  // 30 degrees
  std::array<SonarPose, AMIGOBOT_SONAR_COUNT> sonar{};
};

// Subtypes this driver knows: amigo, amigo-sh, amigo-sh-tim3xx, amigo-sh-tim5xx (case-insensitive).
std::vector<std::string> knownSubtypes();
std::optional<RobotParams> robotParamsForSubtype(const std::string& subtype);

// Chooses the parameters for a connected robot. override_subtype (may be empty) wins over the reported one.
// Returns nullopt and fills *error for an unknown subtype; *warning is set when an override contradicts the
// robot's report.
std::optional<RobotParams> selectRobotParams(const std::string& reported_subtype, const std::string& override_subtype,
                                             std::string* error, std::string* warning);

}  // namespace amigobot_driver
