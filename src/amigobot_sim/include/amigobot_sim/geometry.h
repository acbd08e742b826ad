// Plain 2D pose and exact unicycle integration shared by the simulator core.
#ifndef AMIGOBOT_SIM_GEOMETRY_H
#define AMIGOBOT_SIM_GEOMETRY_H

#include <cmath>

namespace amigobot_sim
{
/// Pose in the plane: x, y [m], theta [rad] (REP 103: x forward, y left, counter-clockwise positive).
struct Pose2D
{
  double x{0.0};
  double y{0.0};
  double theta{0.0};
};

/// Wraps an angle to (-pi, pi].
double wrapAngle(double angle);

/// a (+) b: b expressed in a's frame, composed into a's parent frame.
Pose2D compose(const Pose2D& a, const Pose2D& b);

/// a^-1 (+) b: pose b expressed in the frame of pose a.
Pose2D relative(const Pose2D& a, const Pose2D& b);

/// Exact arc for constant forward speed v [m/s] and turn rate omega [rad/s] held for dt [s] (closed form with a
/// stable sinc, so omega -> 0 is exact straight motion). The heading is wrapped.
Pose2D integrateArc(const Pose2D& start, double v, double omega, double dt);

/// One step of a rate-limited (trapezoidal) approach of `current` to `target`.
struct RampStep
{
  double end{0.0};   ///< value at the end of the step
  double mean{0.0};  ///< exact time average over the step (linear ramp, then hold at the target)
};

/// Moves `current` toward `target` by at most max_rate * dt; max_rate <= 0 or infinite means "jump".
RampStep rampToward(double current, double target, double max_rate, double dt);

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_GEOMETRY_H
