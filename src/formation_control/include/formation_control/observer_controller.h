// Robot i's decentralised controller (docs/design_file.md, runtime law): y_i = [theta_bar_i; h], u_i = K z + W y,
// v = a + u(0), omega = u(1), clamped to the velocity and acceleration limits; the observer
// z' = E z + L B_i u_applied + G y is discretised exactly (zero-order hold) at the step's dt and is
// driven by the input actually applied. Also the centralised baseline u = F S with the same clamps.
#ifndef FORMATION_CONTROL_OBSERVER_CONTROLLER_H
#define FORMATION_CONTROL_OBSERVER_CONTROLLER_H

#include "formation_control/design.h"

#include <formation_design/track.h>

#include <string>
#include <vector>

namespace formation_control
{
/// A unicycle command.
struct VelocityCommand
{
  double linear = 0.0;   ///< v [m/s]
  double angular = 0.0;  ///< omega [rad/s]
};

/// The nominal command of a robot in lane q [m] (the shape's cross-track offset, left positive) where the path has
/// curvature kappa [1/m], the formation advancing at a [m/s]: (a (1 - kappa q), kappa a); (a, 0) on a straight.
VelocityCommand laneNominal(double nominal_speed, double curvature, double lane);

/// The curvature a robot in lane q [m] feeds forward at arc length s [m] of a track: the track's curvature averaged
/// over the arc length in which the lane's speed and turn rate can change within the acceleration limits, centred
/// on s. A step of curvature at a joint becomes a ramp the robot can follow, centred on the joint, so the robot
/// neither lags nor leads its lane (its heading change over the ramp is the track's).
double laneCurvature(const formation_design::Track& track, const Limits& limits, double nominal_speed, double s,
                     double lane);

/// Clamps a demanded command to |v| <= v_max, |omega| <= omega_max and to the acceleration limits
/// relative to the previously applied command over dt [s].
class VelocityLimiter
{
public:
  explicit VelocityLimiter(const Limits& limits = Limits()) : limits_(limits) {}
  /// Returns the command to apply; `saturated` says whether any limit was active.
  VelocityCommand limit(const VelocityCommand& demand, double dt, bool* saturated = nullptr);
  /// The last applied command (the reference for the acceleration limits).
  const VelocityCommand& last() const { return last_; }
  void reset(const VelocityCommand& current) { last_ = current; }

private:
  Limits limits_;
  VelocityCommand last_;
};

/// Exact zero-order-hold discretisation of z' = E z + w: z+ = Ad z + Gamma w over dt.
struct ZohDiscretisation
{
  double dt = 0.0;
  Matrix Ad;     ///< exp(E dt)
  Matrix Gamma;  ///< int_0^dt exp(E s) ds
  void compute(const Matrix& e, double step);
};

struct ControllerStep
{
  VelocityCommand demand;   ///< before the clamps
  VelocityCommand applied;  ///< what the robot is told (and what the observer integrates)
  bool saturated = false;
};

class ObserverController
{
public:
  /// `robot_index` in design.robots; throws std::invalid_argument if out of range.
  ObserverController(const Design& design, int robot_index);

  /// Forgets the observer state: the next step re-initialises z = L pinv(C) y.
  void reset();
  bool initialized() const { return initialized_; }

  /// One control step with y = [theta_bar_i; h] (size 1 + k, finite; the caller checks): the command from z and y,
  /// its acceleration limited against the last command over dt [s] > 0 (the time since it), then z integrated over
  /// dt with this step's input and y held (exact ZOH), as the prediction of z at the next step; if the next step
  /// comes after another time, retimeLastStep corrects the prediction.
  ControllerStep step(const Vector& y, double dt);

  /// The last step's input and measurement were held for `elapsed` [s] (the true time since that step, e.g. a
  /// broadcast lost or late), not the dt that step predicted with: integrates z over the difference with the same
  /// held input and y (backwards if shorter). The ZOH is exact for any interval, so z is then the exact
  /// integration over the true intervals and no sub-stepping is needed. Call once, before the jumps and setMode of
  /// the step that follows; ignored before the first step, after reset(), or twice for one step.
  void retimeLastStep(double elapsed);

  /// At a schedule event: shifts z by L times the jump of S the robot can infer, i.e. the broadcast's
  /// jump of h and its own heading jump (-heading_change [rad], the same for every robot).
  void applyEventJump(const Vector& h_jump, double heading_change);

  /// Shifts z by L times a known jump of S (size n), e.g. the 2 pi wraps of the headings the broadcast reports,
  /// so that wrapping theta_bar to (-pi, pi] never shows up as an observer error.
  void applyStateJump(const Vector& s_jump);

  /// Sets the last applied command (e.g. from odometry when (re)starting), the acceleration reference.
  void resetApplied(const VelocityCommand& current) { limiter_.reset(current); }

  /// The nominal command the feedback is added to: (a, 0) on a straight path; on a track the robot's lane speed and
  /// turn rate a (1 - kappa q_i), kappa a at its own projection (docs/architecture.md, "Curved tracks").
  void setNominal(const VelocityCommand& nominal) { nominal_ = nominal; }
  const VelocityCommand& nominal() const { return nominal_; }

  /// Switches to the design's control mode `mode` (0 straight, m > 0 a track mode; out of range: throws
  /// std::out_of_range). S is continuous across the switch, so z is carried over as z_new = L_new S_est with
  /// S_est = pinv([L_old; C]) [z; y]: exact when L_new's rows lie in the span of L_old's and C's, otherwise the
  /// transient decays at the new observer's poles. y is the measurement of the step that follows.
  void setMode(int mode, const Vector& y);
  int mode() const { return mode_; }

  const Vector& observerState() const { return z_; }
  int order() const { return active().gains.order; }
  int measurementCount() const { return measurement_count_; }
  const std::string& robot() const { return robot_; }

  /// Replaces the last step's applied input by `applied`, what a layer after the controller (the sonar safety
  /// layer) actually sent: shifts z by Gamma L B_i (applied - u_step), as if the step had integrated it, and
  /// makes it the acceleration limits' reference. Ignored before the first step and for a non-finite command.
  void correctApplied(const VelocityCommand& applied);

private:
  /// One control mode's observer, and the maps the controller needs.
  struct ModeObserver
  {
    ObserverGains gains;
    Matrix LB;            ///< L_i B_i, p x 2
    Matrix init_map;      ///< L_i pinv(C_i), p x r
    Matrix estimate_map;  ///< pinv([L_i; C_i]), n x (p + r): S from (z, y)
  };
  void activate(int mode);
  const ModeObserver& active() const { return modes_[static_cast<size_t>(mode_)]; }

  std::string robot_;
  int robot_count_;
  int measurement_count_;
  VelocityCommand nominal_;
  std::vector<ModeObserver> modes_;
  int mode_ = 0;
  VelocityLimiter limiter_;
  ZohDiscretisation zoh_;
  ZohDiscretisation retime_zoh_;  ///< over the last retime's difference of intervals
  Vector z_;
  Vector forcing_;          ///< p: L B_i u_applied + G y of the last step (held until the next one)
  bool retimable_ = false;  ///< a step was made whose interval retimeLastStep may still correct
  bool initialized_ = false;
};

/// The centralised baseline: u = F S for all robots, each clamped like the observer controller.
class CentralizedController
{
public:
  explicit CentralizedController(const Design& design);
  /// S = [theta_bar; h] (size n); returns one command per robot.
  std::vector<ControllerStep> step(const Vector& s, double dt);
  void resetApplied(int robot_index, const VelocityCommand& current) { limiters_[robot_index].reset(current); }
  /// Robot i's nominal command (see ObserverController::setNominal).
  void setNominal(int robot_index, const VelocityCommand& nominal) { nominals_[robot_index] = nominal; }
  /// The design's control mode (0 straight, m > 0 a track mode); throws std::out_of_range.
  void setMode(int mode);
  int mode() const { return mode_; }

private:
  std::vector<Matrix> mode_feedbacks_;  ///< F of every mode
  int mode_ = 0;
  std::vector<VelocityCommand> nominals_;
  std::vector<VelocityLimiter> limiters_;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_OBSERVER_CONTROLLER_H
