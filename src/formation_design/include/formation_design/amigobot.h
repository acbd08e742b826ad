// The AmigoBot's sonar geometry: the one definition used by the simulator (amigobot_sim) and the controllers'
// sonar safety layer (formation_control). Plain data, no ROS.
#ifndef FORMATION_DESIGN_AMIGOBOT_H
#define FORMATION_DESIGN_AMIGOBOT_H

#include <array>
#include <cmath>

namespace formation_design
{
constexpr int AMIGOBOT_SONAR_COUNT = 8;

/// One sonar transducer's mounting pose in base_link: x, y [m], heading [rad] (REP 103).
struct SonarMount
{
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
};

/// Transducer poses of the classic AmigoBot (amigo.p SonarUnit lines): six face forward (0 left ... 5 right),
/// two backward (6 right, 7 left). amigobot_driver publishes the poses of the subtype a robot reports as the
/// static transforms <robot>/base_link -> <robot>/sonar_<k>; for the subtype "amigo" they are these.
inline std::array<SonarMount, AMIGOBOT_SONAR_COUNT> amigobotSonarMounts()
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

}  // namespace formation_design

#endif  // FORMATION_DESIGN_AMIGOBOT_H
