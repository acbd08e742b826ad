// Sonar cone model: the nearest obstacle point inside the cone. Against the exact rectangles of a shapes world and
// the other robots' discs it is computed in closed form (the minimum over the whole cone); against the grid of an
// image world it is the minimum echo over a fan of rays (every ray_spacing, both edges included).
//
// Why not COccupancyGridMap2D::sonarSimulator: in MRPT 2.5.8 it reports "no echo" whenever the first (clockwise
// edge) ray misses, even if other rays of the cone hit, and it inherits the ray tracer's 80 % range limit.
#ifndef AMIGOBOT_SIM_SONAR_H
#define AMIGOBOT_SIM_SONAR_H

#include <array>
#include <cstddef>
#include <vector>

#include "amigobot_sim/amigobot_model.h"
#include "amigobot_sim/geometry.h"
#include "amigobot_sim/world.h"

namespace amigobot_sim
{
struct SonarConfig
{
  std::array<Pose2D, AMIGOBOT_SONAR_COUNT> transducers{amigobotSonarPoses()};  ///< in base_link
  double beam_width{30.0 * M_PI / 180.0};                                      ///< full cone angle [rad]
  double ray_spacing{1.0 * M_PI / 180.0};      ///< maximum angle between grid rays in the cone [rad] (image worlds)
  double max_range{AMIGOBOT_SONAR_MAX_RANGE};  ///< m, measured from the transducer face
  double min_range{0.0};                       ///< m; closer echoes read as min_range
  double rate{10.0};                           ///< firings per second of each transducer; 0 disables sonar
  bool sequential{true};                       ///< fire one transducer at a time (staggered), else all at once
  std::array<int, AMIGOBOT_SONAR_COUNT> firing_order{{0, 1, 2, 3, 4, 5, 6, 7}};
  double range_noise_std{0.0};  ///< m, Gaussian, on echoes only
  /// Cast the ray fan on the rasterised grid even in a shapes world (to compare the two models; not a parameter).
  bool grid_rays_on_shapes{false};
};

/// A disc (another robot) in the world frame.
struct Disc
{
  double x, y, radius;
};

/// Nearest distance [m] from `origin` to the part of a disc inside the cone of half angle half_width around
/// `heading`, or +infinity when the disc does not meet the cone. 0 when the origin is inside the disc.
double discInCone(double origin_x, double origin_y, double heading, double half_width, const Disc& disc);

/// Echo range [m] (before noise) of one transducer at world pose `sensor`, or +infinity for no echo within
/// max_range: the nearest of the discs and the world (its rectangles exactly, or the ray fan on its grid), from the
/// sensor's origin (the transducer face), raised to min_range. `discs` are the robots; the one at index `own_disc`
/// (the robot carrying the sensor, or SIZE_MAX for none) is ignored.
double sonarEcho(const World& world, const std::vector<Disc>& discs, size_t own_disc, const Pose2D& sensor,
                 const SonarConfig& config);

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_SONAR_H
