#include "amigobot_sim/odometry.h"

#include <cmath>

namespace amigobot_sim
{
Odometry::Odometry(const OdometryNoise& noise, uint64_t seed) : noise_(noise)
{
  reset(seed);
}

void Odometry::reset(uint64_t seed)
{
  generator_.seed(seed);
  unit_normal_.reset();
  pose_ = Pose2D{};
  distance_variance_ = 0.0;
  heading_variance_ = 0.0;
  linear_scale_error_ = 0.0;
  angular_scale_error_ = 0.0;
  if (noise_.enabled)
  {
    linear_scale_error_ = noise_.linear_scale_error_std * unit_normal_(generator_);
    angular_scale_error_ = noise_.angular_scale_error_std * unit_normal_(generator_);
  }
}

void Odometry::addIncrement(double ds, double dtheta, double dt)
{
  if (ds == 0.0 && dtheta == 0.0)
  {
    return;  // no motion, no error
  }
  double measured_ds = ds;
  double measured_dtheta = dtheta;
  if (noise_.enabled)
  {
    const double linear_variance =
        noise_.linear_variance_per_meter * std::abs(ds) + noise_.linear_variance_per_radian * std::abs(dtheta);
    const double angular_variance =
        noise_.angular_variance_per_radian * std::abs(dtheta) + noise_.angular_variance_per_meter * std::abs(ds);
    measured_ds = ds * (1.0 + linear_scale_error_) + std::sqrt(linear_variance) * unit_normal_(generator_);
    measured_dtheta = dtheta * (1.0 + angular_scale_error_) + std::sqrt(angular_variance) * unit_normal_(generator_);
    distance_variance_ += linear_variance;
    heading_variance_ += angular_variance;
  }
  pose_ = integrateArc(pose_, measured_ds / dt, measured_dtheta / dt, dt);
}

}  // namespace amigobot_sim
