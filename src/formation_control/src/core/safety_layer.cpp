#include "formation_control/safety_layer.h"

#include <algorithm>
#include <cmath>
#include <functional>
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
/// Forward speeds tried (fractions of the demand) when the demand's own arc is blocked while turning.
constexpr int FORWARD_CANDIDATES = 8;
/// [m/s] a forward demand below this is a robot that means to stand: it is never held, so it never gives way.
constexpr double MIN_FORWARD_DEMAND = 1e-3;

std::string number(double value)
{
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << value;
  return out.str();
}

/// A point (x, y) in the robot's frame in the coordinates of the path the robot sweeps when it keeps the
/// curvature `curvature` [1/m]: `along` the arc length of its projection on the centre's path, `lateral` its offset
/// from it (left positive). On a straight path they are x and y. Points more than half a turn ahead are never
/// reached on this arc (the controller changes the turn long before): along = Inf.
struct SweptCoordinates
{
  double along = INF;
  double lateral = 0.0;
};

SweptCoordinates sweptCoordinates(double x, double y, double curvature)
{
  if (curvature == 0.0)
  {
    SweptCoordinates straight;  // along stays Inf behind the robot
    if (x > 0.0)
    {
      straight.along = x;
    }
    straight.lateral = y;
    return straight;
  }
  // Mirror a right turn into a left one; the centre of the turn is then at (0, radius).
  const double side = curvature > 0.0 ? 1.0 : -1.0;
  const double radius = 1.0 / std::abs(curvature);
  const double my = side * y;
  // The robot starts below the centre (angle -pi/2) and goes round it counter-clockwise.
  double swept = std::atan2(my - radius, x) + M_PI / 2.0;
  swept = swept < 0.0 ? swept + 2.0 * M_PI : swept;
  SweptCoordinates out;
  out.along = swept > 0.0 && swept <= M_PI ? swept * radius : INF;
  out.lateral = side * (radius - std::hypot(x, my - radius));
  return out;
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
      {SAFETY_SPEED_LIMIT, "demand beyond the speed limits"},
      {SAFETY_YIELD, "giving way"}};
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
  rule(out, finite_positive(latency_memory), "latency_memory", latency_memory, "finite and > 0 [s]");
  rule(out, finite_positive(robot_radius), "robot_radius", robot_radius, "finite and > 0 [m]");
  rule(out, finite_non_negative(corridor_margin), "corridor_margin", corridor_margin, "finite and >= 0 [m]");
  rule(out, finite_positive(side_distance), "side_distance", side_distance, "finite and > 0 [m]");
  rule(out, finite_non_negative(side_slowdown) && side_slowdown <= 1.0, "side_slowdown", side_slowdown, "in [0, 1]");
  rule(out, finite_non_negative(side_turn_rate), "side_turn_rate", side_turn_rate, "finite and >= 0 [rad/s]");
  rule(out, finite_non_negative(ahead_turn_distance), "ahead_turn_distance", ahead_turn_distance,
       "finite and >= 0 [m]");
  rule(out, finite_non_negative(ahead_turn_rate), "ahead_turn_rate", ahead_turn_rate, "finite and >= 0 [rad/s]");
  rule(out, finite_non_negative(yield_after), "yield_after", yield_after, "finite and >= 0 [s] (0: off)");
  rule(out, finite_positive(yield_duration), "yield_duration", yield_duration, "finite and > 0 [s]");
  rule(out, finite_non_negative(yield_turn_rate) && yield_turn_rate <= limits.max_angular_speed, "yield_turn_rate",
       yield_turn_rate, "in [0, limits.max_angular_speed] [rad/s]");
  rule(out, finite_non_negative(yield_speed), "yield_speed", yield_speed, "finite and >= 0 [m/s]");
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

SafetyLayer::SafetyLayer(const SafetyConfig& config) : config_(config), latency_(config.latency)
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
  const double at = a * latency_;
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
  bool stale_front = false, stale_rear = false;
  double behind = INF;
  std::vector<EchoSample> front;
  front.reserve(static_cast<std::size_t>(AMIGOBOT_SONAR_COUNT) * BEAM_SAMPLES);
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
    // as a neighbour manoeuvres, which is no sign of a robot coming at this one.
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
      front.push_back({px, py, travelled + other, share, approaching});
    }
  }
  out.distance_behind = behind;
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
  const PathClearance demanded = clearanceOnArc(front, sweptCurvature(v, w));
  const double side = std::max(demanded.press_left, demanded.press_right);
  if (v > 0.0 && side > 0.0)
  {
    const double v_side = v * (1.0 - c.side_slowdown * side);
    const double w_side = std::clamp(w + c.side_turn_rate * (demanded.press_right - demanded.press_left),
                                     -c.limits.max_angular_speed, c.limits.max_angular_speed);
    if (v_side < v || w_side != w)
    {
      out.reasons |= SAFETY_OBSTACLE_SIDE;
      say(std::string("obstacle close at the ") + (demanded.press_left >= demanded.press_right ? "left" : "right") +
          ": slowed to " + number(v_side) + " m/s, turning " + number(w_side - w) + " rad/s away");
      v = v_side;
      w = w_side;
    }
  }
  if (v > 0.0 && c.ahead_turn_rate > 0.0 && demanded.ahead < c.ahead_turn_distance && !stale_front)
  {
    const double pressure = std::clamp(1.0 - demanded.ahead / c.ahead_turn_distance, 0.0, 1.0);
    const double w_right =
        std::clamp(w - c.ahead_turn_rate * pressure, -c.limits.max_angular_speed, c.limits.max_angular_speed);
    if (w_right != w)
    {
      out.reasons |= SAFETY_OBSTACLE_AHEAD;
      say("obstacle ahead at " + number(demanded.ahead) + " m: keeping right, turning " + number(w_right - w) +
          " rad/s");
      w = w_right;
    }
  }
  // The forward speed allowed: the fastest v (up to the demand's) that can stop before the nearest echo on the arc
  // v and w sweep together. Slowing at a constant turn rate tightens the arc, so the demand's arc alone may be the
  // wrong one: a robot on the outer lane of a corner that asks for more speed than the lane needs would be judged
  // on a straighter arc, towards the wall it never reaches. On a straight (w = 0) every v sweeps the same path.
  PathClearance driven = clearanceOnArc(front, v > 0.0 ? sweptCurvature(v, w) : 0.0);
  out.max_forward = stale_front ? 0.0 : std::min(c.limits.max_linear_speed, stoppingSpeed(driven.ahead));
  if (v > out.max_forward && !stale_front && w != 0.0)
  {
    // Candidates from the demand down to zero; the first whose own arc lets it stop in time is taken (v = 0, a turn
    // in place, sweeps nothing).
    std::vector<double> candidates = {out.max_forward};
    for (int i = FORWARD_CANDIDATES - 1; i > 0; --i)
    {
      candidates.push_back(v * i / FORWARD_CANDIDATES);
    }
    std::sort(candidates.begin(), candidates.end(), std::greater<double>());
    double allowed = 0.0;
    PathClearance allowed_clearance;  // v = 0: a turn in place sweeps nothing
    for (double candidate : candidates)
    {
      const PathClearance on_arc = clearanceOnArc(front, sweptCurvature(candidate, w));
      if (candidate <= stoppingSpeed(on_arc.ahead))
      {
        allowed = candidate;
        allowed_clearance = on_arc;
        break;
      }
    }
    out.max_forward = std::min(c.limits.max_linear_speed, allowed);
    driven = allowed_clearance;
  }
  out.distance_ahead = driven.ahead;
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
      if (std::isfinite(driven.ahead))
      {
        say(std::string(driven.approaching ? "approaching obstacle ahead, " : "obstacle ahead, ") +
            number(driven.ahead) + " m to stop" + (driven.approaching ? " (half the gap)" : "") +
            ": forward speed limited to " + number(out.max_forward) + " m/s");
      }
      else
      {
        say("obstacle ahead on the demanded arc: forward speed limited to " + number(out.max_forward) +
            " m/s, whose tighter arc is clear");
      }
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

SafetyOutput SafetyLayer::step(const VelocityCommand& demand, const SonarReadings& readings, double current_speed,
                               double dt)
{
  const SafetyConfig& c = config_;
  // A gap over a second (or no valid dt) is a restart (the robot was stopped), not the next command of a sequence.
  const bool in_sequence = std::isfinite(dt) && dt >= 0.0 && dt <= 1.0;
  // The interval this command follows is the best guess of how long it will be in force: the longest of the last
  // latency_memory seconds (decaying, so one late demand is not held against the robot for ever).
  if (in_sequence && dt > 0.0)
  {
    slowest_dt_ = std::max(dt, slowest_dt_ * std::exp(-dt / c.latency_memory));
  }
  latency_ = std::max(c.latency, slowest_dt_ + 0.5 * c.latency);
  SafetyOutput out = filter(demand, readings, current_speed);
  if (latency_ > c.latency && out.intervened())
  {
    out.text += "; demands up to " + number(slowest_dt_) + " s apart: latency " + number(latency_) + " s assumed";
  }
  if (c.yield_after <= 0.0 || !in_sequence)
  {
    held_for_ = 0.0;
    yield_left_ = 0.0;
    return out;
  }
  // Held: forward motion asked for, less than half of it and below yield_speed allowed. A controller that limits
  // its own acceleration from the speed applied asks for little more than that speed (one step's increment), so
  // the demand itself is not required to be fast.
  const bool held = (out.reasons & SAFETY_OBSTACLE_AHEAD) != 0u && demand.linear > MIN_FORWARD_DEMAND &&
                    out.command.linear < std::min(c.yield_speed, 0.5 * demand.linear);
  held_for_ = held ? held_for_ + dt : 0.0;
  if (held_for_ >= c.yield_after && yield_left_ <= 0.0)
  {
    yield_left_ = c.yield_duration;
  }
  if (yield_left_ <= 0.0)
  {
    return out;
  }
  yield_left_ -= dt;
  held_for_ = 0.0;
  // The demanded forward speed on a right turn: filter() limits it to what that arc allows.
  SafetyOutput turning = filter({demand.linear, -c.yield_turn_rate}, readings, current_speed);
  turning.reasons |= SAFETY_YIELD;
  turning.text = "held ahead for " + number(c.yield_after) + " s: giving way, turning right at " +
                 number(c.yield_turn_rate) + " rad/s" + (turning.text.empty() ? "" : "; " + turning.text);
  return turning;
}

double SafetyLayer::sweptCurvature(double linear, double angular)
{
  // Not clamped: a tight turn sweeps the points beside the robot that a wider arc misses, a wide one those ahead.
  return linear > 0.0 ? angular / linear : 0.0;
}

SafetyLayer::PathClearance SafetyLayer::clearanceOnArc(const std::vector<EchoSample>& samples, double curvature) const
{
  const SafetyConfig& c = config_;
  const double corridor = c.robot_radius + c.corridor_margin;
  PathClearance out;
  for (const EchoSample& e : samples)
  {
    // In the swept path (a point beside the robot in the corridor's margin is at a side, not ahead).
    const SweptCoordinates swept = sweptCoordinates(e.x, e.y, curvature);
    if (std::isfinite(swept.along) && std::abs(swept.lateral) < corridor &&
        (std::abs(swept.lateral) < c.robot_radius || swept.along > c.robot_radius))
    {
      const double free = e.share * (swept.along - c.robot_radius - e.offset);
      if (free < out.ahead)
      {
        out.ahead = free;
        out.approaching = e.approaching;
      }
    }
    else if (e.x > -c.robot_radius)
    {
      const double clearance = std::hypot(e.x, e.y) - c.robot_radius;
      const double pressure = std::clamp(1.0 - clearance / c.side_distance, 0.0, 1.0);
      double& press = e.y > 0.0 ? out.press_left : out.press_right;
      press = std::max(press, pressure);
    }
  }
  return out;
}

}  // namespace formation_control
