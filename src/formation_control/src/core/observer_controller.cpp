#include "formation_control/observer_controller.h"

#include "formation_control/platoon_functions.h"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace formation_control
{
namespace
{
double clampSymmetric(double value, double bound)
{
  return std::max(-bound, std::min(bound, value));
}
}  // namespace

VelocityCommand VelocityLimiter::limit(const VelocityCommand& demand, double dt, bool* saturated)
{
  VelocityCommand out;
  out.linear = clampSymmetric(demand.linear, limits_.max_linear_speed);
  out.angular = clampSymmetric(demand.angular, limits_.max_angular_speed);
  const double max_dv = limits_.max_linear_acceleration * dt;
  const double max_dw = limits_.max_angular_acceleration * dt;
  out.linear = last_.linear + clampSymmetric(out.linear - last_.linear, max_dv);
  out.angular = last_.angular + clampSymmetric(out.angular - last_.angular, max_dw);
  // The previous command may itself be outside the speed limits (e.g. odometry at a restart).
  out.linear = clampSymmetric(out.linear, limits_.max_linear_speed);
  out.angular = clampSymmetric(out.angular, limits_.max_angular_speed);
  if (saturated)
  {
    *saturated = out.linear != demand.linear || out.angular != demand.angular;
  }
  last_ = out;
  return out;
}

void ZohDiscretisation::compute(const Matrix& e, double step)
{
  const int p = static_cast<int>(e.rows());
  dt = step;
  if (p == 0)
  {
    Ad.resize(0, 0);
    Gamma.resize(0, 0);
    return;
  }
  // exp([[E, I], [0, 0]] dt) = [[exp(E dt), int_0^dt exp(E s) ds], [0, I]]
  const Eigen::Index augmented_size = 2 * static_cast<Eigen::Index>(p);
  Matrix augmented = Matrix::Zero(augmented_size, augmented_size);
  augmented.topLeftCorner(p, p) = e * step;
  augmented.topRightCorner(p, p) = Matrix::Identity(p, p) * step;
  const Matrix exponential = augmented.exp();
  Ad = exponential.topLeftCorner(p, p);
  Gamma = exponential.topRightCorner(p, p);
}

ObserverController::ObserverController(const Design& design, int robot_index)
{
  if (robot_index < 0 || robot_index >= design.robotCount())
  {
    throw std::invalid_argument("ObserverController: robot index out of range");
  }
  if (design.robot_block_loaded.size() == design.robots.size() && !design.robot_block_loaded[robot_index])
  {
    throw std::invalid_argument("ObserverController: the design's block of robot '" + design.robots[robot_index] +
                                "' was not read");
  }
  robot_ = design.robots[robot_index];
  robot_count_ = design.robotCount();
  measurement_count_ = design.measurementCount();
  nominal_speed_ = design.nominal_speed;
  gains_ = design.observers[robot_index];
  const int p = gains_.order;
  LB_ = gains_.L * design.B[robot_index];
  init_map_ = p > 0 ? Matrix(gains_.L * design.C[robot_index].completeOrthogonalDecomposition().pseudoInverse()) :
                      Matrix(0, measurement_count_);
  limiter_ = VelocityLimiter(design.limits);
  z_ = Vector::Zero(p);
  forcing_ = Vector::Zero(p);
}

void ObserverController::reset()
{
  initialized_ = false;
}

ControllerStep ObserverController::step(const Vector& y, double dt)
{
  if (!initialized_)
  {
    z_.noalias() = init_map_ * y;
    initialized_ = true;
  }
  ControllerStep result;
  Eigen::Vector2d u = gains_.W * y;
  if (gains_.order > 0)
  {
    u.noalias() += gains_.K * z_;
  }
  result.demand.linear = nominal_speed_ + u(0);
  result.demand.angular = u(1);
  result.applied = limiter_.limit(result.demand, dt, &result.saturated);
  if (gains_.order > 0)
  {
    if (std::abs(zoh_.dt - dt) > 1e-9 * dt)
    {
      zoh_.compute(gains_.E, dt);
    }
    const Eigen::Vector2d u_applied(result.applied.linear - nominal_speed_, result.applied.angular);
    forcing_.noalias() = LB_ * u_applied;
    forcing_.noalias() += gains_.G * y;
    z_ = zoh_.Ad * z_ + zoh_.Gamma * forcing_;
  }
  return result;
}

void ObserverController::applyEventJump(const Vector& h_jump, double heading_change)
{
  if (!initialized_ || gains_.order == 0)
  {
    return;
  }
  Vector s_jump(robot_count_ + h_jump.size());
  s_jump.head(robot_count_).setConstant(wrapAngle(-heading_change));
  s_jump.tail(h_jump.size()) = h_jump;
  z_.noalias() += gains_.L * s_jump;
}

void ObserverController::applyStateJump(const Vector& s_jump)
{
  if (!initialized_ || gains_.order == 0)
  {
    return;
  }
  z_.noalias() += gains_.L * s_jump;
}

void ObserverController::correctApplied(const VelocityCommand& applied)
{
  if (!std::isfinite(applied.linear) || !std::isfinite(applied.angular) || !initialized_)
  {
    return;
  }
  const VelocityCommand& integrated = limiter_.last();
  if (gains_.order > 0 && zoh_.dt > 0.0)
  {
    const Eigen::Vector2d du(applied.linear - integrated.linear, applied.angular - integrated.angular);
    z_.noalias() += zoh_.Gamma * (LB_ * du);
  }
  limiter_.reset(applied);
}

CentralizedController::CentralizedController(const Design& design)
  : F_(design.F), nominal_speed_(design.nominal_speed), limiters_(design.robotCount(), VelocityLimiter(design.limits))
{}

std::vector<ControllerStep> CentralizedController::step(const Vector& s, double dt)
{
  const Vector u = F_ * s;
  std::vector<ControllerStep> result(limiters_.size());
  for (std::size_t i = 0; i < limiters_.size(); ++i)
  {
    const auto row = static_cast<Eigen::Index>(2 * i);
    result[i].demand.linear = nominal_speed_ + u(row);
    result[i].demand.angular = u(row + 1);
    result[i].applied = limiters_[i].limit(result[i].demand, dt, &result[i].saturated);
  }
  return result;
}

}  // namespace formation_control
