// AmigoBot figures (docs/simulator.md: the AmigoBot's published geometry and limits).
#ifndef AMIGOBOT_SIM_AMIGOBOT_MODEL_H
#define AMIGOBOT_SIM_AMIGOBOT_MODEL_H

#include <array>
#include <cmath>

#include "amigobot_sim/geometry.h"

#include <formation_design/types.h>

namespace amigobot_sim
{
using formation_design::AMIGOBOT_RADIUS;  ///< swing radius [m], used for collisions and sonar echoes
constexpr int AMIGOBOT_SONAR_COUNT = 8;
constexpr double AMIGOBOT_SONAR_MAX_RANGE = 5.0;  ///< ARIA ArSonarDevice max range [m]

/// Velocity and acceleration limits: the one definition shared with the design and the controllers
/// (defaults: AmigoBot absolute maxima, ARIA's fallback accelerations).
using MotionLimits = formation_design::Limits;

/// Transducer poses of the classic AmigoBot (amigo.p SonarUnit lines), in base_link: x, y [m], heading [rad].
inline std::array<Pose2D, AMIGOBOT_SONAR_COUNT> amigobotSonarPoses()
{
  constexpr double DEG = M_PI / 180.0;
  return {{{0.076, 0.100, 90 * DEG},
           {0.125, 0.075, 41 * DEG},
           {0.150, 0.030, 15 * DEG},
           {0.150, -0.030, -15 * DEG},
           {0.125, -0.075, -41 * DEG},
           {0.076, -0.100, -90 * DEG},
           {-0.140, -0.058, -145 * DEG},
           {-0.140, 0.058, 145 * DEG}}};
}

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_AMIGOBOT_MODEL_H
