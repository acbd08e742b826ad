#include "amigobot_driver/robot_params.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace amigobot_driver
{
namespace
{
std::string lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

SonarPose pose(double x_mm, double y_mm, double heading_deg)
{
  return SonarPose{x_mm / 1000.0, y_mm / 1000.0, heading_deg * M_PI / 180.0};
}

RobotParams amigo()
{
  RobotParams p;
  p.subtype = "amigo";
  p.dist_conv_mm = 0.5083;
  p.vel_conv_mm_s = 0.6154;
  p.sonar = {pose(76, 100, 90),   pose(125, 75, 41),   pose(150, 30, 15),     pose(150, -30, -15),
             pose(125, -75, -41), pose(76, -100, -90), pose(-140, -58, -145), pose(-140, 58, 145)};
  return p;
}

RobotParams amigoSh(const std::string& subtype)
{
  RobotParams p;
  p.subtype = subtype;
  p.sonar = {pose(70, 100, 90),   pose(125, 75, 41),   pose(144, 30, 15),     pose(144, -30, -15),
             pose(120, -75, -41), pose(70, -100, -90), pose(-146, -58, -145), pose(-146, 58, 145)};
  return p;
}
}  // namespace

std::vector<std::string> knownSubtypes()
{
  return {"amigo", "amigo-sh", "amigo-sh-tim3xx", "amigo-sh-tim5xx"};
}

std::optional<RobotParams> robotParamsForSubtype(const std::string& subtype)
{
  const std::string s = lower(subtype);
  if (s == "amigo")
  {
    return amigo();
  }
  if (s == "amigo-sh" || s == "amigo-sh-tim3xx" || s == "amigo-sh-tim5xx")
  {
    return amigoSh(s);
  }
  return std::nullopt;
}

std::optional<RobotParams> selectRobotParams(const std::string& reported_subtype, const std::string& override_subtype,
                                             std::string* error, std::string* warning)
{
  std::string known;
  for (const auto& s : knownSubtypes())
  {
    known += (known.empty() ? "" : ", ") + s;
  }
  if (!override_subtype.empty())
  {
    auto params = robotParamsForSubtype(override_subtype);
    if (!params)
    {
      *error = "parameter subtype '" + override_subtype + "' is not an AmigoBot subtype (known: " + known + ")";
      return std::nullopt;
    }
    if (lower(reported_subtype) != params->subtype)
    {
      *warning = "robot reports subtype '" + reported_subtype + "' but parameter subtype forces '" + params->subtype +
                 "' conversion factors";
    }
    return params;
  }
  auto params = robotParamsForSubtype(reported_subtype);
  if (!params)
  {
    *error = "robot reports subtype '" + reported_subtype + "', which is not an AmigoBot (known: " + known +
             "); refusing to guess its conversion factors. Set the parameter subtype to one of them to override";
  }
  return params;
}

}  // namespace amigobot_driver
