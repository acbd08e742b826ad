#include "amigobot_sim/geometry.h"

#include <algorithm>

namespace amigobot_sim
{
double wrapAngle(double angle)
{
  if (angle > -M_PI && angle <= M_PI)
  {
    return angle;  // what remainder() would return, without its cost (most angles are already wrapped)
  }
  double wrapped = std::remainder(angle, 2.0 * M_PI);  // [-pi, pi]
  if (wrapped <= -M_PI)
  {
    wrapped += 2.0 * M_PI;
  }
  return wrapped;
}

Pose2D compose(const Pose2D& a, const Pose2D& b)
{
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapAngle(a.theta + b.theta)};
}

Pose2D relative(const Pose2D& a, const Pose2D& b)
{
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrapAngle(b.theta - a.theta)};
}

Pose2D integrateArc(const Pose2D& start, double v, double omega, double dt)
{
  const double half_turn = 0.5 * omega * dt;
  // sin(h)/h, with its Taylor series near 0 so that straight motion is exact and smooth.
  const double sinc = std::abs(half_turn) < 1e-6 ? 1.0 - half_turn * half_turn / 6.0 : std::sin(half_turn) / half_turn;
  const double chord = v * dt * sinc;
  const double mid_heading = start.theta + half_turn;
  return {start.x + chord * std::cos(mid_heading), start.y + chord * std::sin(mid_heading),
          wrapAngle(start.theta + omega * dt)};
}

RampStep rampToward(double current, double target, double max_rate, double dt)
{
  if (!(max_rate > 0.0) || std::isinf(max_rate) || dt <= 0.0)
  {
    return {target, target};
  }
  const double gap = target - current;
  const double max_change = max_rate * dt;
  if (std::abs(gap) >= max_change)
  {
    const double end = current + std::copysign(max_change, gap);
    return {end, 0.5 * (current + end)};
  }
  // Reaches the target after ramp_time, then holds it for the rest of the step.
  const double ramp_time = std::abs(gap) / max_rate;
  const double mean = (0.5 * (current + target) * ramp_time + target * (dt - ramp_time)) / dt;
  return {target, mean};
}

}  // namespace amigobot_sim
