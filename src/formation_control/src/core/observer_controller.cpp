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

VelocityCommand laneNominal(double nominal_speed, double curvature, double lane)
{
  return VelocityCommand{nominal_speed * (1.0 - curvature * lane), nominal_speed * curvature};
}

double laneCurvature(const formation_design::Track& track, const Limits& limits, double nominal_speed, double s,
                     double lane)
{
  double largest_step = 0.0;  // [1/m], the largest curvature change at a joint
  for (const formation_design::TrackPiece& piece : track.pieces())
  {
    largest_step = std::max(largest_step, std::abs(piece.curvature));
  }
  // Time to change speed by a kappa q and turn rate by a kappa at the acceleration limits; the ramp covers it.
  const double ramp_time = std::max(nominal_speed * largest_step * std::abs(lane) / limits.max_linear_acceleration,
                                    nominal_speed * largest_step / limits.max_angular_acceleration);
  const double window = std::max(nominal_speed * ramp_time, 1e-3);  // [m]
  // The mean of kappa over [s - w/2, s + w/2] is the heading change across it (at() keeps the heading continuous).
  return (track.at(s + 0.5 * window).heading - track.at(s - 0.5 * window).heading) / window;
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
  nominal_ = VelocityCommand{design.nominal_speed, 0.0};
  for (int m = 0; m < design.modeCount(); ++m)
  {
    const ControlMode& design_mode = design.mode(m);
    if (design_mode.robot_block_loaded.size() == design.robots.size() && !design_mode.robot_block_loaded[robot_index])
    {
      throw std::invalid_argument("ObserverController: mode " + std::to_string(m) + " of robot '" +
                                  design.robots[robot_index] + "' was not read");
    }
    ModeObserver o;
    o.gains = design_mode.observers[robot_index];
    const Matrix& c = design_mode.C[robot_index];
    const int p = o.gains.order;
    o.LB = o.gains.L * design_mode.B[robot_index];
    o.init_map =
        p > 0 ? Matrix(o.gains.L * c.completeOrthogonalDecomposition().pseudoInverse()) : Matrix(0, measurement_count_);
    Matrix stacked(p + c.rows(), c.cols());
    stacked << o.gains.L, c;
    o.estimate_map = stacked.completeOrthogonalDecomposition().pseudoInverse();
    modes_.push_back(o);
  }
  limiter_ = VelocityLimiter(design.limits);
  activate(0);
}

void ObserverController::activate(int mode)
{
  mode_ = mode;
  const int p = active().gains.order;
  zoh_ = ZohDiscretisation();
  retime_zoh_ = ZohDiscretisation();
  z_ = Vector::Zero(p);
  forcing_ = Vector::Zero(p);
  retimable_ = false;  // the forcing belonged to the other mode's observer
}

void ObserverController::setMode(int mode, const Vector& y)
{
  if (mode < 0 || mode >= static_cast<int>(modes_.size()))
  {
    throw std::out_of_range("ObserverController " + robot_ + ": no control mode " + std::to_string(mode));
  }
  if (mode == mode_)
  {
    return;
  }
  const ModeObserver& old_mode = modes_[static_cast<size_t>(mode_)];
  Vector zy(z_.size() + y.size());
  zy << z_, y;
  const Vector s_estimate = old_mode.estimate_map * zy;
  activate(mode);
  if (initialized_)
  {
    z_.noalias() = active().gains.L * s_estimate;
  }
}

void ObserverController::reset()
{
  initialized_ = false;
  retimable_ = false;
}

void ObserverController::retimeLastStep(double elapsed)
{
  if (!initialized_ || !retimable_ || order() == 0 || !std::isfinite(elapsed) || elapsed <= 0.0)
  {
    return;
  }
  retimable_ = false;
  const double difference = elapsed - zoh_.dt;
  if (std::abs(difference) <= 1e-9 * elapsed)
  {
    return;  // the interval predicted was the true one (the usual case: no broadcast lost)
  }
  // z(t + elapsed) = Phi(elapsed - dt) z(t + dt) + Gamma(elapsed - dt) w for the held forcing w: the flow of a
  // constant input composes, so this equals one exact step over `elapsed`.
  if (retime_zoh_.dt != difference)
  {
    retime_zoh_.compute(active().gains.E, difference);
  }
  z_ = retime_zoh_.Ad * z_ + retime_zoh_.Gamma * forcing_;
}

ControllerStep ObserverController::step(const Vector& y, double dt)
{
  if (!initialized_)
  {
    z_.noalias() = active().init_map * y;
    initialized_ = true;
  }
  ControllerStep result;
  const ModeObserver& o = active();
  Eigen::Vector2d u = o.gains.W * y;
  if (o.gains.order > 0)
  {
    u.noalias() += o.gains.K * z_;
  }
  result.demand.linear = nominal_.linear + u(0);
  result.demand.angular = nominal_.angular + u(1);
  result.applied = limiter_.limit(result.demand, dt, &result.saturated);
  if (o.gains.order > 0)
  {
    if (std::abs(zoh_.dt - dt) > 1e-9 * dt)
    {
      zoh_.compute(o.gains.E, dt);
    }
    const Eigen::Vector2d u_applied(result.applied.linear - nominal_.linear, result.applied.angular - nominal_.angular);
    forcing_.noalias() = o.LB * u_applied;
    forcing_.noalias() += o.gains.G * y;
    z_ = zoh_.Ad * z_ + zoh_.Gamma * forcing_;
    retimable_ = true;
  }
  return result;
}

void ObserverController::applyEventJump(const Vector& h_jump, double heading_change)
{
  if (!initialized_ || order() == 0)
  {
    return;
  }
  Vector s_jump(robot_count_ + h_jump.size());
  s_jump.head(robot_count_).setConstant(wrapAngle(-heading_change));
  s_jump.tail(h_jump.size()) = h_jump;
  z_.noalias() += active().gains.L * s_jump;
}

void ObserverController::applyStateJump(const Vector& s_jump)
{
  if (!initialized_ || order() == 0)
  {
    return;
  }
  z_.noalias() += active().gains.L * s_jump;
}

void ObserverController::correctApplied(const VelocityCommand& applied)
{
  if (!std::isfinite(applied.linear) || !std::isfinite(applied.angular) || !initialized_)
  {
    return;
  }
  const VelocityCommand& integrated = limiter_.last();
  if (order() > 0 && zoh_.dt > 0.0)
  {
    const Eigen::Vector2d du(applied.linear - integrated.linear, applied.angular - integrated.angular);
    const Vector forcing_change = active().LB * du;
    z_.noalias() += zoh_.Gamma * forcing_change;
    forcing_ += forcing_change;  // a retime of this step integrates what was applied too
  }
  limiter_.reset(applied);
}

CentralizedController::CentralizedController(const Design& design)
  : nominals_(design.robotCount(), VelocityCommand{design.nominal_speed, 0.0})
  , limiters_(design.robotCount(), VelocityLimiter(design.limits))
{
  for (int m = 0; m < design.modeCount(); ++m)
  {
    mode_feedbacks_.push_back(design.mode(m).F);
  }
}

void CentralizedController::setMode(int mode)
{
  if (mode < 0 || mode >= static_cast<int>(mode_feedbacks_.size()))
  {
    throw std::out_of_range("CentralizedController: no control mode " + std::to_string(mode));
  }
  mode_ = mode;
}

std::vector<ControllerStep> CentralizedController::step(const Vector& s, double dt)
{
  const Vector u = mode_feedbacks_[static_cast<size_t>(mode_)] * s;
  std::vector<ControllerStep> result(limiters_.size());
  for (std::size_t i = 0; i < limiters_.size(); ++i)
  {
    const auto row = static_cast<Eigen::Index>(2 * i);
    result[i].demand.linear = nominals_[i].linear + u(row);
    result[i].demand.angular = nominals_[i].angular + u(row + 1);
    result[i].applied = limiters_[i].limit(result[i].demand, dt, &result[i].saturated);
  }
  return result;
}

}  // namespace formation_control
