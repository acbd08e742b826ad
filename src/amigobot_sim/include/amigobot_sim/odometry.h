// Odometry error model on body-frame increments (not MRPT's setOdometryErrors, which in 2.5.8 adds world-frame
// noise to the ground truth at every 0.5 ms sub-step, so a robot at rest drifts by metres per second).
//
// Per step with true increments ds [m] and dtheta [rad]:
//   ds'     = ds (1 + e_s)     + N(0, linear_variance_per_meter |ds| + linear_variance_per_radian |dtheta|)
//   dtheta' = dtheta (1 + e_t) + N(0, angular_variance_per_radian |dtheta| + angular_variance_per_meter |ds|)
// The variances grow linearly with distance and angle (a random walk independent of the step size); a robot that
// does not move gets no error. e_s, e_t are per-robot systematic scale errors drawn once from the robot's seed.
#ifndef AMIGOBOT_SIM_ODOMETRY_H
#define AMIGOBOT_SIM_ODOMETRY_H

#include <cstdint>
#include <random>

#include "amigobot_sim/geometry.h"

namespace amigobot_sim
{
struct OdometryNoise
{
  bool enabled{true};
  double linear_variance_per_meter{1e-4};    ///< m^2/m: 1 cm standard deviation after 1 m
  double linear_variance_per_radian{1e-6};   ///< m^2/rad
  double angular_variance_per_radian{2e-4};  ///< rad^2/rad: about 2 deg after one revolution
  double angular_variance_per_meter{3e-4};   ///< rad^2/m: about 1 deg after 1 m straight
  double linear_scale_error_std{0.005};      ///< systematic distance scale error (fraction)
  double angular_scale_error_std{0.01};      ///< systematic turn scale error (fraction)
};

/// Integrates a robot's odometry from its true per-step increments. Deterministic for a given seed.
class Odometry
{
public:
  Odometry(const OdometryNoise& noise, uint64_t seed);

  /// Back to the origin of the odom frame with the generator re-seeded and new systematic errors drawn.
  void reset(uint64_t seed);
  /// Sets the pose without touching the generator (teleport).
  void setPose(const Pose2D& pose) { pose_ = pose; }

  /// Adds one step of true motion (distance ds [m], turn dtheta [rad] over dt [s]).
  void addIncrement(double ds, double dtheta, double dt);

  const Pose2D& pose() const { return pose_; }
  double linearScale() const { return 1.0 + linear_scale_error_; }
  double angularScale() const { return 1.0 + angular_scale_error_; }
  /// Accumulated variances of the distance [m^2] and heading [rad^2] errors (for the message covariance).
  double distanceVariance() const { return distance_variance_; }
  double headingVariance() const { return heading_variance_; }

private:
  OdometryNoise noise_;
  std::mt19937_64 generator_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  Pose2D pose_;
  double linear_scale_error_{0.0};
  double angular_scale_error_{0.0};
  double distance_variance_{0.0};
  double heading_variance_{0.0};
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_ODOMETRY_H
