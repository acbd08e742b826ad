// The resolution of the motion commands a driver can send over the robot protocol (docs/amigobot_protocol.md,
// "Command resolution"): VEL in whole mm/s, RVEL in whole deg/s, VEL2 in whole counts of the robot's divisor per
// wheel. Rounding each command alone loses every correction below half a unit: a formation's small turn-rate
// corrections (0.1-0.5 deg/s) are all sent as zero and the feedback stalls at a plateau. Carrying each cycle's
// rounding remainder into the next command (error feedback) keeps the mean of what is sent equal to the mean asked.
// One definition for the driver (what it sends) and the simulator (what its command model executes). ROS-free.
#ifndef FORMATION_DESIGN_COMMAND_RESOLUTION_H
#define FORMATION_DESIGN_COMMAND_RESOLUTION_H

#include <cmath>

namespace formation_design
{
/// One command channel in whole units of its resolution, with or without remainder carrying.
class RemainderCarry
{
public:
  explicit RemainderCarry(bool carry = true) : carry_(carry) {}

  /// The whole number to send for `value` [units of the resolution]; |result| <= limit [units]. With carrying it
  /// rounds value + what was carried and carries the rest. An exact zero, a non-finite value, a sign change and a
  /// command at the limit send what they ask at once and clear the carry (a stop is a stop; a remainder carried
  /// across a reversal or a saturation would be a kick the controller did not ask for).
  long next(double value, long limit);
  /// Forgets the carry (commands stopped coming, the link was re-opened, the robot was reset).
  void reset()
  {
    carried_ = 0.0;
    last_sign_ = 0;
  }
  /// [units] what the next command will add; always within [-0.5, 0.5].
  double carried() const { return carried_; }
  bool carrying() const { return carry_; }

private:
  bool carry_;
  double carried_ = 0.0;
  int last_sign_ = 0;
};

/// How many whole steps fit in max (>= 0; a hair of round-off tolerated): a limit in units that what is sent never
/// exceeds.
long wholeSteps(double max, double step);

/// A unicycle command as VEL + RVEL carry it: linear in steps of linear_step [m/s] (VEL: 1 mm/s), angular in steps
/// of angular_step [rad/s] (RVEL: 1 deg/s).
struct CommandResolution
{
  double linear_step = 0.001;          ///< [m/s]
  double angular_step = M_PI / 180.0;  ///< [rad/s]
  bool carry = true;                   ///< remainder carrying (off: each command rounded alone, as ARIA does)
};

struct QuantizedCommand
{
  long linear_units = 0;   ///< what VEL carries [linear steps]
  long angular_units = 0;  ///< what RVEL carries [angular steps]
  double linear = 0.0;     ///< the same in SI [m/s]
  double angular = 0.0;    ///< [rad/s]
};

class CommandQuantizer
{
public:
  explicit CommandQuantizer(const CommandResolution& resolution = CommandResolution());

  /// The command to send for (linear [m/s], angular [rad/s]), each within +-max (>= 0, SI). Non-finite: a stop.
  QuantizedCommand next(double linear, double angular, double max_linear, double max_angular);
  void reset();
  const CommandResolution& resolution() const { return resolution_; }

private:
  CommandResolution resolution_;
  RemainderCarry linear_, angular_;
};

}  // namespace formation_design

#endif  // FORMATION_DESIGN_COMMAND_RESOLUTION_H
