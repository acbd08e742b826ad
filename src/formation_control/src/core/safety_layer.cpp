#include "formation_control/safety_layer.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace formation_control
{
namespace
{
constexpr double INF = std::numeric_limits<double>::infinity();
/// Directions sampled across each transducer's cone: the echo may come from anywhere in it.
constexpr int BEAM_SAMPLES = 7;

std::string number(double value)
{
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << value;
  return out.str();
}

void rule(std::ostringstream& out, bool ok, const std::string& field, double value, const std::string& what)
{
  if (!ok)
  {
    out << field << " = " << value << " must be " << what << "\n";
  }
}
}  // namespace

std::string describeReasons(unsigned reasons)
{
  static const std::vector<std::pair<unsigned, const char*>> NAMES = {
      {SAFETY_OBSTACLE_AHEAD, "obstacle ahead"},
      {SAFETY_OBSTACLE_SIDE, "obstacle at a side"},
      {SAFETY_OBSTACLE_BEHIND, "obstacle behind"},
      {SAFETY_STALE_FRONT, "stale front sonar"},
      {SAFETY_STALE_REAR, "stale rear sonar"},
      {SAFETY_INVALID_DEMAND, "invalid demand"},
      {SAFETY_SPEED_LIMIT, "demand beyond the speed limits"}};
  std::string text;
  for (const auto& [bit, name] : NAMES)
  {
    if ((reasons & bit) != 0u)
    {
      text += (text.empty() ? "" : ", ") + std::string(name);
    }
  }
  return text;
}

std::string SafetyConfig::validate() const
{
  std::ostringstream out;
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  rule(out, finite_positive(limits.max_linear_speed), "limits.max_linear_speed", limits.max_linear_speed,
       "finite and > 0");
  rule(out, finite_positive(limits.max_angular_speed), "limits.max_angular_speed", limits.max_angular_speed,
       "finite and > 0");
  rule(out, finite_positive(deceleration) && deceleration <= limits.max_linear_acceleration, "deceleration",
       deceleration,
       "> 0 and at most limits.max_linear_acceleration (" + number(limits.max_linear_acceleration) +
           " m/s^2: the robot cannot brake harder)");
  rule(out, finite_non_negative(margin), "margin", margin, "finite and >= 0 [m]");
  rule(out, finite_non_negative(latency) && latency < 5.0, "latency", latency, "in [0, 5) s");
  rule(out, finite_positive(robot_radius), "robot_radius", robot_radius, "finite and > 0 [m]");
  rule(out, finite_non_negative(corridor_margin), "corridor_margin", corridor_margin, "finite and >= 0 [m]");
  rule(out, finite_positive(side_distance), "side_distance", side_distance, "finite and > 0 [m]");
  rule(out, finite_non_negative(side_slowdown) && side_slowdown <= 1.0, "side_slowdown", side_slowdown, "in [0, 1]");
  rule(out, finite_non_negative(side_turn_rate), "side_turn_rate", side_turn_rate, "finite and >= 0 [rad/s]");
  rule(out, finite_non_negative(ahead_turn_distance), "ahead_turn_distance", ahead_turn_distance,
       "finite and >= 0 [m]");
  rule(out, finite_non_negative(ahead_turn_rate), "ahead_turn_rate", ahead_turn_rate, "finite and >= 0 [rad/s]");
  rule(out, finite_positive(sonar_timeout), "sonar_timeout", sonar_timeout, "finite and > 0 [s]");
  rule(out, finite_positive(beam_width) && beam_width < M_PI, "beam_width", beam_width, "in (0, pi) rad");
  rule(out, finite_non_negative(approach_threshold), "approach_threshold", approach_threshold, "finite and >= 0 [m/s]");
  rule(out, std::isfinite(rear_heading) && rear_heading > 0.0 && rear_heading < M_PI, "rear_heading", rear_heading,
       "in (0, pi) rad");
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    const SonarMount& m = mounts[k];
    if (!std::isfinite(m.x) || !std::isfinite(m.y) || !std::isfinite(m.heading))
    {
      out << "mounts[" << k << "] must be finite\n";
    }
  }
  std::string text = out.str();
  if (!text.empty())
  {
    text.pop_back();
  }
  return text;
}

SafetyLayer::SafetyLayer(const SafetyConfig& config) : config_(config)
{
  const std::string problems = config_.validate();
  if (!problems.empty())
  {
    throw std::invalid_argument("safety layer configuration: " + problems);
  }
}

double SafetyLayer::stoppingSpeed(double distance) const
{
  const double room = distance - config_.margin;
  if (!(room > 0.0))  // also NaN
  {
    return 0.0;
  }
  if (std::isinf(room))
  {
    return INF;
  }
  // v T + v^2 / (2 a) = room  ->  v = -a T + sqrt((a T)^2 + 2 a room)
  const double a = config_.deceleration;
  const double at = a * config_.latency;
  return std::max(0.0, -at + std::sqrt(at * at + 2.0 * a * room));
}

SafetyOutput SafetyLayer::filter(const VelocityCommand& demand, const SonarReadings& readings,
                                 double current_speed) const
{
  const SafetyConfig& c = config_;
  SafetyOutput out;
  if (!std::isfinite(demand.linear) || !std::isfinite(demand.angular))
  {
    out.reasons = SAFETY_INVALID_DEMAND;
    out.text = "invalid demand (not finite): stop";
    return out;  // zero command
  }
  // Unknown speed: assume the fastest for the travel since each reading.
  const double speed = std::isfinite(current_speed) ? current_speed : c.limits.max_linear_speed;
  const double corridor = c.robot_radius + c.corridor_margin;
  bool stale_front = false, stale_rear = false, approaching_ahead = false;
  double ahead = INF, behind = INF, press_left = 0.0, press_right = 0.0;
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    const SonarMount& m = c.mounts[k];
    const SonarReading& r = readings[k];
    const bool rear = std::abs(m.heading) > c.rear_heading;
    if (std::isnan(r.range) || !std::isfinite(r.age) || r.age < 0.0 || r.age > c.sonar_timeout)
    {
      (rear ? stale_rear : stale_front) = true;
      continue;
    }
    if (r.range == INF)
    {
      continue;  // no echo within range
    }
    const double range = std::max(0.0, r.range);  // -Inf: closer than the minimum range
    // Travel towards the echo since it was measured.
    const double own = rear ? std::max(0.0, -speed) : std::max(0.0, speed);
    const double travelled = own * r.age;
    // An obstacle moving towards the robot (faster than its own motion explains): it travels too, and shares the gap.
    const double approach = r.closing_speed - own * std::abs(std::cos(m.heading));
    // Only the transducers that look along the path (|heading| < 30 deg, or > 150 deg): an echo at the side closes
    // as a neighbour manoeuvres, which is the side rule's business.
    const double along = std::abs(std::cos(m.heading));
    const bool approaching =
        along > std::cos(30.0 * M_PI / 180.0) && std::isfinite(approach) && approach > c.approach_threshold;
    const double share = approaching ? 0.5 : 1.0;
    const double other = approaching ? approach * r.age : 0.0;
    for (int s = 0; s < BEAM_SAMPLES; ++s)
    {
      const double angle = m.heading + c.beam_width * (static_cast<double>(s) / (BEAM_SAMPLES - 1) - 0.5);
      const double px = m.x + range * std::cos(angle);
      const double py = m.y + range * std::sin(angle);
      if (rear)
      {
        // The rear sonars do not see straight behind: any echo they see may lie on the reverse path.
        behind = std::min(behind, share * (-px - c.robot_radius - travelled - other));
        continue;
      }
      // In the swept path (a point beside the robot in the corridor's margin is at a side, not ahead).
      if (px > 0.0 && std::abs(py) < corridor && (std::abs(py) < c.robot_radius || px > c.robot_radius))
      {
        ahead = std::min(ahead, share * (px - c.robot_radius - travelled - other));
        approaching_ahead = approaching_ahead || approaching;
      }
      else if (px > -c.robot_radius)
      {
        const double clearance = std::hypot(px, py) - c.robot_radius;
        const double pressure = std::clamp(1.0 - clearance / c.side_distance, 0.0, 1.0);
        (py > 0.0 ? press_left : press_right) = std::max(py > 0.0 ? press_left : press_right, pressure);
      }
    }
  }
  out.distance_ahead = ahead;
  out.distance_behind = behind;
  out.max_forward = stale_front ? 0.0 : std::min(c.limits.max_linear_speed, stoppingSpeed(ahead));
  out.max_backward = stale_rear ? 0.0 : std::min(c.limits.max_linear_speed, stoppingSpeed(behind));

  double v = demand.linear;
  double w = demand.angular;
  std::ostringstream text;
  const auto say = [&text](const std::string& what) { text << (text.tellp() > 0 ? "; " : "") << what; };
  if (std::abs(v) > c.limits.max_linear_speed || std::abs(w) > c.limits.max_angular_speed)
  {
    out.reasons |= SAFETY_SPEED_LIMIT;
    v = std::clamp(v, -c.limits.max_linear_speed, c.limits.max_linear_speed);
    w = std::clamp(w, -c.limits.max_angular_speed, c.limits.max_angular_speed);
    say("demand beyond the speed limits");
  }
  const double side = std::max(press_left, press_right);
  if (v > 0.0 && side > 0.0)
  {
    const double v_side = v * (1.0 - c.side_slowdown * side);
    const double w_side = std::clamp(w + c.side_turn_rate * (press_right - press_left), -c.limits.max_angular_speed,
                                     c.limits.max_angular_speed);
    if (v_side < v || w_side != w)
    {
      out.reasons |= SAFETY_OBSTACLE_SIDE;
      say(std::string("obstacle close at the ") + (press_left >= press_right ? "left" : "right") + ": slowed to " +
          number(v_side) + " m/s, turning " + number(w_side - w) + " rad/s away");
      v = v_side;
      w = w_side;
    }
  }
  if (v > 0.0 && c.ahead_turn_rate > 0.0 && ahead < c.ahead_turn_distance && !stale_front)
  {
    const double pressure = std::clamp(1.0 - ahead / c.ahead_turn_distance, 0.0, 1.0);
    const double w_right =
        std::clamp(w - c.ahead_turn_rate * pressure, -c.limits.max_angular_speed, c.limits.max_angular_speed);
    if (w_right != w)
    {
      out.reasons |= SAFETY_OBSTACLE_AHEAD;
      say("obstacle ahead at " + number(ahead) + " m: keeping right, turning " + number(w_right - w) + " rad/s");
      w = w_right;
    }
  }
  if (v > out.max_forward)
  {
    if (stale_front)
    {
      out.reasons |= SAFETY_STALE_FRONT;
      say("stale front sonar (none within " + number(c.sonar_timeout) + " s): no forward motion");
    }
    else
    {
      out.reasons |= SAFETY_OBSTACLE_AHEAD;
      say(std::string(approaching_ahead ? "approaching obstacle ahead, " : "obstacle ahead, ") + number(ahead) +
          " m to stop" + (approaching_ahead ? " (half the gap)" : "") + ": forward speed limited to " +
          number(out.max_forward) + " m/s");
    }
    v = out.max_forward;
  }
  if (v < -out.max_backward)
  {
    if (stale_rear)
    {
      out.reasons |= SAFETY_STALE_REAR;
      say("stale rear sonar (none within " + number(c.sonar_timeout) + " s): no reverse motion");
    }
    else
    {
      out.reasons |= SAFETY_OBSTACLE_BEHIND;
      say("obstacle behind, " + number(behind) + " m to stop: reverse speed limited to " + number(out.max_backward) +
          " m/s");
    }
    v = -out.max_backward;
  }
  out.command.linear = v;
  out.command.angular = w;
  out.text = text.str();
  return out;
}

}  // namespace formation_control
