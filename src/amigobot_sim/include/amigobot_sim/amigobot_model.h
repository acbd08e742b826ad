// AmigoBot figures (docs/simulator.md: the AmigoBot's published geometry and limits).
#ifndef AMIGOBOT_SIM_AMIGOBOT_MODEL_H
#define AMIGOBOT_SIM_AMIGOBOT_MODEL_H

#include <array>
#include <cmath>

#include "amigobot_sim/geometry.h"

#include <formation_design/amigobot.h>
#include <formation_design/types.h>

namespace amigobot_sim
{
using formation_design::AMIGOBOT_RADIUS;  ///< swing radius [m], used for collisions and sonar echoes
using formation_design::AMIGOBOT_SONAR_COUNT;
constexpr double AMIGOBOT_SONAR_MAX_RANGE = 5.0;  ///< ARIA ArSonarDevice max range [m]

/// Velocity and acceleration limits: the one definition shared with the design and the controllers
/// (defaults: AmigoBot absolute maxima, ARIA's fallback accelerations).
using MotionLimits = formation_design::Limits;

/// Transducer poses of the classic AmigoBot, in base_link: x, y [m], heading [rad] (the one definition is
/// formation_design's amigobotSonarMounts(), shared with the controllers' safety layer).
inline std::array<Pose2D, AMIGOBOT_SONAR_COUNT> amigobotSonarPoses()
{
  std::array<Pose2D, AMIGOBOT_SONAR_COUNT> poses;
  const auto mounts = formation_design::amigobotSonarMounts();
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    poses[k] = {mounts[k].x, mounts[k].y, mounts[k].heading};
  }
  return poses;
}

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_AMIGOBOT_MODEL_H
