// The sonar safety layer (docs/architecture.md, "Sonar safety layer"): between a robot's controller and its
// cmd_vel, from the robot's own 8 sonar ranges only, it limits the forward speed so that the robot can always stop
// before the nearest echo on the arc it drives (v <= sqrt(2 a (d - margin)), with the latency's travel), turns a
// robot that has been held that way for a while to the right (give way), never reverses into what the rear sonars
// see, and holds the directions whose sonars are stale. Plain C++17, no ROS; the ROS shell is
// formation_control/SafetyLayer.
#ifndef FORMATION_CONTROL_SAFETY_LAYER_H
#define FORMATION_CONTROL_SAFETY_LAYER_H

#include "formation_control/observer_controller.h"

#include <formation_design/amigobot.h>
#include <formation_design/types.h>

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace formation_control
{
using formation_design::AMIGOBOT_SONAR_COUNT;
using formation_design::SonarMount;

/// One sonar's latest reading. REP 117: +Inf no echo within range, -Inf an echo closer than the minimum range;
/// NaN (or any age not finite) counts as no valid reading.
struct SonarReading
{
  double range = std::numeric_limits<double>::infinity();  ///< [m] from the transducer face
  double age = std::numeric_limits<double>::infinity();    ///< [s] since it was measured (Inf: never)
  /// [m/s] rate at which the range shrinks, from this transducer's last two readings (NaN: unknown).
  double closing_speed = std::numeric_limits<double>::quiet_NaN();
};
using SonarReadings = std::array<SonarReading, AMIGOBOT_SONAR_COUNT>;

/// Why the layer changed a command: bit flags, several at once.
enum SafetyReason : unsigned
{
  SAFETY_NONE = 0,
  SAFETY_OBSTACLE_AHEAD = 1u << 0,   ///< forward speed limited to stop before the nearest echo ahead
  SAFETY_OBSTACLE_SIDE = 1u << 1,    ///< slowed and turned away from an echo close at a side
  SAFETY_OBSTACLE_BEHIND = 1u << 2,  ///< reverse speed limited by the rear sonars
  SAFETY_STALE_FRONT = 1u << 3,      ///< a forward-looking sonar is stale: no forward motion
  SAFETY_STALE_REAR = 1u << 4,       ///< a rear sonar is stale: no reverse motion
  SAFETY_INVALID_DEMAND = 1u << 5,   ///< the demand was not finite: stop
  SAFETY_SPEED_LIMIT = 1u << 6,      ///< the demand exceeded the speed limits
  SAFETY_YIELD = 1u << 7,            ///< held ahead too long: turning right to give way (SafetyLayer::step)
};

/// "obstacle ahead, stale rear sonar" ("" for none).
std::string describeReasons(unsigned reasons);

struct SafetyConfig
{
  formation_design::Limits limits;  ///< the design's limits (speeds clamp the output)
  double deceleration = 0.24;       ///< [m/s^2] braking assumed; at most limits.max_linear_acceleration
  double margin = 0.1;              ///< [m] from the robot's surface to the echo when it has stopped
  /// [s] from an echo to the robot braking: the control period (0.05 s), the robot's command path (the firmware
  /// acts one SIP cycle, 0.1 s, after the command; docs/simulator.md, "Command model") and the sonar's age.
  /// SafetyLayer::step assumes more when the demands come further apart (a loaded machine, a lossy link): the
  /// longest interval of the last latency_memory [s] plus half of this.
  double latency = 0.2;
  double latency_memory = 2.0;
  double robot_radius = formation_design::AMIGOBOT_RADIUS;  ///< [m]
  /// [m] beyond the radius at each side: the swept path counted as ahead. The path follows the arc the command
  /// drives (curvature omega / v): a robot moving past a neighbour or along a wall is not slowed by it, one
  /// turning into it is.
  double corridor_margin = 0.05;
  /// Echoes outside the swept path but closer than side_distance [m] to the robot's surface may slow it (by
  /// side_slowdown of its speed at zero clearance) and turn it away (up to side_turn_rate [rad/s]). Off by
  /// default: the swept arc already guards a turn towards them, while slowing a robot that only passes beside
  /// another held cross3's robots abreast, and pushing robots 0.5 m apart off their lanes kept room_track5's line
  /// from forming (measured at 0.6 and 0.6 rad/s: errors 3.1 and 2.0 after settling).
  double side_distance = 0.3;
  double side_slowdown = 0.0;
  double side_turn_rate = 0.0;
  /// Keep right: with an echo ahead closer than ahead_turn_distance [m] while the demand drives forward, the robot
  /// turns clockwise at up to ahead_turn_rate [rad/s] (also when held still), so that two robots that block each
  /// other both give way to their right and pass; 0 disables it.
  double ahead_turn_distance = 0.3;
  double ahead_turn_rate = 0.0;
  /// Give way: a robot held ahead (forward speed limited below yield_speed [m/s] and half the demand)
  /// for yield_after [s] turns right at yield_turn_rate [rad/s], instead of the demanded turn, for yield_duration
  /// [s], moving as fast as that arc allows. Two or three robots that block each other (each one's demand points
  /// at the next, none moves) then all turn the same way and part; the formation's feedback brings them back,
  /// now one behind the other. yield_after = 0 disables it. Only SafetyLayer::step, which keeps the time, applies it.
  double yield_after = 1.5;
  double yield_duration = 2.0;
  double yield_turn_rate = 0.6;
  double yield_speed = 0.05;
  double sonar_timeout = 0.5;                  ///< [s] a sonar older than this is stale
  double beam_width = 30.0 * M_PI / 180.0;     ///< [rad] full cone of each transducer
  double rear_heading = 100.0 * M_PI / 180.0;  ///< [rad] transducers with |heading| above this guard reversing
  /// [m/s] an echo ahead that closes faster than the robot's own motion explains by more than this is a moving
  /// obstacle (another robot): the gap is shared, the robot stops within half of it (the other brakes too).
  double approach_threshold = 0.2;
  std::array<SonarMount, AMIGOBOT_SONAR_COUNT> mounts = formation_design::amigobotSonarMounts();

  /// "" when usable, else every problem, one a line, each naming the field, its value and the rule.
  std::string validate() const;
};

struct SafetyOutput
{
  VelocityCommand command;         ///< what to apply
  unsigned reasons = SAFETY_NONE;  ///< why it differs from the demand (SAFETY_NONE: it does not)
  std::string text;                ///< the reasons in words, with the distances
  double distance_ahead = std::numeric_limits<double>::infinity();   ///< [m] free travel ahead (surface)
  double distance_behind = std::numeric_limits<double>::infinity();  ///< [m] free travel behind (surface)
  double max_forward = 0.0;                                          ///< [m/s] forward speed allowed
  double max_backward = 0.0;                                         ///< [m/s] reverse speed allowed (magnitude)
  bool intervened() const { return reasons != SAFETY_NONE; }
};

class SafetyLayer
{
public:
  /// Throws std::invalid_argument with SafetyConfig::validate()'s text when the configuration is unusable.
  explicit SafetyLayer(const SafetyConfig& config);

  /// The command to apply for `demand` given the sonar readings. `current_speed` [m/s] is the robot's speed
  /// since the readings were taken (the last applied command): the distance travelled since each reading is
  /// taken off. Never throws; non-finite inputs give a safe state.
  SafetyOutput filter(const VelocityCommand& demand, const SonarReadings& readings, double current_speed) const;

  /// filter() with the give-way rule and the latency of the demands' own timing, for a command `dt` [s] after the
  /// previous one (the time the robot has been held ahead accumulates over the calls; a gap longer than a second
  /// resets it). A command stays in force until the next: a late one lets the robot travel further than
  /// `latency` allows, so the stopping speed assumes the longest recent interval (see SafetyConfig::latency).
  SafetyOutput step(const VelocityCommand& demand, const SonarReadings& readings, double current_speed, double dt);

  /// v such that v * latency + v^2 / (2 deceleration) <= distance - margin (0 when there is no room), with the
  /// latency now assumed (latency()).
  double stoppingSpeed(double distance) const;

  /// [s] the latency the stopping speed assumes now: SafetyConfig::latency, or more after late demands (step()).
  double latency() const { return latency_; }

  const SafetyConfig& config() const { return config_; }

private:
  /// One direction sampled in a forward transducer's cone: where the echo is (robot frame) and how to count it.
  struct EchoSample
  {
    double x = 0.0, y = 0.0;  ///< [m] the echo's point
    double offset = 0.0;      ///< [m] travel since the reading (own, and the obstacle's when it approaches)
    double share = 1.0;       ///< fraction of the gap this robot may use (0.5 for an approaching obstacle)
    bool approaching = false;
  };
  /// What the path swept along one arc leaves: the free travel to the nearest echo on it, and the pressure (0..1)
  /// of the echoes close beside it at each side.
  struct PathClearance
  {
    double ahead = std::numeric_limits<double>::infinity();  ///< [m]
    bool approaching = false;                                ///< the nearest is a moving obstacle
    double press_left = 0.0, press_right = 0.0;
  };
  /// Curvature [1/m] of the arc a command (v, w) sweeps forward (0 without forward motion).
  static double sweptCurvature(double linear, double angular);
  PathClearance clearanceOnArc(const std::vector<EchoSample>& samples, double curvature) const;

  SafetyConfig config_;
  double latency_ = 0.0;     ///< [s] assumed now (stoppingSpeed)
  double slowest_dt_ = 0.0;  ///< [s] longest recent interval between demands, decaying over latency_memory
  double held_for_ = 0.0;    ///< [s] the robot has been held ahead without a break
  double yield_left_ = 0.0;  ///< [s] of the current give-way turn still to go
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_SAFETY_LAYER_H
