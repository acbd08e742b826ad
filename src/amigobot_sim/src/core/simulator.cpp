#include "amigobot_sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace amigobot_sim
{
namespace
{
constexpr double TIME_EPSILON = 1e-9;  // s, absorbs rounding of step multiples

uint64_t splitMix64(uint64_t x)
{
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

void requirePositive(double value, const char* name)
{
  if (!(value > 0.0) || !std::isfinite(value))
  {
    throw std::invalid_argument(std::string(name) + " must be a positive finite number (got " + std::to_string(value) +
                                ")");
  }
}

void requireNonNegative(double value, const char* name)
{
  if (!(value >= 0.0) || !std::isfinite(value))
  {
    throw std::invalid_argument(std::string(name) + " must be a finite number >= 0 (got " + std::to_string(value) +
                                ")");
  }
}

double distance2d(const Pose2D& a, const Pose2D& b)
{
  return std::hypot(a.x - b.x, a.y - b.y);
}

bool finitePose(const Pose2D& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

/// At rest with no command: a robot that fails, or comes back, moves again only at its next cmd_vel.
void holdStill(RobotState* r)
{
  r->v = 0.0;
  r->omega = 0.0;
  r->command_v = 0.0;
  r->command_omega = 0.0;
  r->last_command_time = -1.0;
  r->watchdog_stopped = true;
}

RequestResult refused(const std::string& message)
{
  return {false, message};
}

std::string poseText(const Pose2D& p)
{
  std::ostringstream out;
  out << "[" << p.x << ", " << p.y << ", " << p.theta << "]";
  return out.str();
}
}  // namespace

const char* conditionName(RobotCondition condition)
{
  switch (condition)
  {
    case RobotCondition::ACTIVE:
      return "active";
    case RobotCondition::STALLED:
      return "stalled";
    case RobotCondition::REMOVED:
      return "removed";
  }
  return "unknown";
}

std::optional<FailMode> parseFailMode(const std::string& mode)
{
  if (mode == "stall")
  {
    return FailMode::STALL;
  }
  if (mode == "remove")
  {
    return FailMode::REMOVE;
  }
  return std::nullopt;
}

void validate(const SimulatorConfig& config)
{
  requirePositive(config.step, "step");
  if (config.step > 0.1)
  {
    throw std::invalid_argument("step must be at most 0.1 s (got " + std::to_string(config.step) + ")");
  }
  requirePositive(config.limits.max_linear_speed, "limits.max_linear_speed");
  requirePositive(config.limits.max_angular_speed, "limits.max_angular_speed");
  requirePositive(config.limits.max_linear_acceleration, "limits.max_linear_acceleration");
  requirePositive(config.limits.max_angular_acceleration, "limits.max_angular_acceleration");
  requirePositive(config.watchdog_timeout, "watchdog_timeout");
  const CommandModel& m = config.command_model;
  requirePositive(m.resolution.linear_step, "command_model.resolution.linear_step");
  requirePositive(m.resolution.angular_step, "command_model.resolution.angular_step");
  requireNonNegative(m.latency, "command_model.latency");
  requirePositive(m.trans_accel, "command_model.trans_accel");
  requirePositive(m.rot_accel, "command_model.rot_accel");
  requirePositive(config.robot_radius, "robot_radius");
  const auto& n = config.odometry_noise;
  requireNonNegative(n.linear_variance_per_meter, "odometry_noise.linear_variance_per_meter");
  requireNonNegative(n.linear_variance_per_radian, "odometry_noise.linear_variance_per_radian");
  requireNonNegative(n.angular_variance_per_radian, "odometry_noise.angular_variance_per_radian");
  requireNonNegative(n.angular_variance_per_meter, "odometry_noise.angular_variance_per_meter");
  requireNonNegative(n.linear_scale_error_std, "odometry_noise.linear_scale_error_std");
  requireNonNegative(n.angular_scale_error_std, "odometry_noise.angular_scale_error_std");
  const auto& s = config.sonar;
  requireNonNegative(s.beam_width, "sonar beam width");
  if (s.beam_width >= M_PI)
  {
    throw std::invalid_argument("sonar beam width must be below 180 deg");
  }
  requirePositive(s.ray_spacing, "sonar ray spacing");
  requirePositive(s.max_range, "sonar_max_range");
  requireNonNegative(s.min_range, "sonar_min_range");
  if (s.min_range >= s.max_range)
  {
    throw std::invalid_argument("sonar_min_range must be below sonar_max_range");
  }
  requireNonNegative(s.rate, "sonar_rate");
  requireNonNegative(s.range_noise_std, "sonar_noise_std");
  std::set<int> order(s.firing_order.begin(), s.firing_order.end());
  if (order.size() != AMIGOBOT_SONAR_COUNT || *order.begin() != 0 || *order.rbegin() != AMIGOBOT_SONAR_COUNT - 1)
  {
    throw std::invalid_argument("sonar_firing_order must be a permutation of 0..7");
  }
  for (const auto& pose : s.transducers)
  {
    if (!finitePose(pose))
    {
      throw std::invalid_argument("sonar transducer poses must be finite");
    }
  }
}

Simulator::Simulator(const SimulatorConfig& config, const std::vector<RobotSpec>& robots,
                     std::shared_ptr<const World> world)
  : config_(config), specs_(robots), world_(std::move(world))
{
  validate(config_);
  if (!world_)
  {
    throw std::invalid_argument("world must not be null (use an empty World)");
  }
  std::set<std::string> names;
  for (const auto& robot : specs_)
  {
    if (robot.name.empty() || !names.insert(robot.name).second)
    {
      throw std::invalid_argument("robot names must be non-empty and unique ('" + robot.name + "')");
    }
    if (!finitePose(robot.initial_pose))
    {
      throw std::invalid_argument("initial pose of '" + robot.name + "' is not finite");
    }
  }
  robots_.resize(specs_.size());
  command_paths_.assign(specs_.size(),
                        CommandPath{formation_design::CommandQuantizer(config_.command_model.resolution), {}});
  for (size_t i = 0; i < specs_.size(); ++i)
  {
    odometry_.emplace_back(config_.odometry_noise, robotSeed(i));
  }
  resetRobots();
}

uint64_t Simulator::robotSeed(size_t robot) const
{
  return splitMix64(config_.seed ^ splitMix64(robot + 1));
}

long Simulator::find(const std::string& name) const
{
  for (size_t i = 0; i < specs_.size(); ++i)
  {
    if (specs_[i].name == name)
    {
      return static_cast<long>(i);
    }
  }
  return -1;
}

void Simulator::resetRobots()
{
  for (size_t i = 0; i < robots_.size(); ++i)
  {
    RobotState fresh;
    fresh.ground_truth = specs_[i].initial_pose;
    fresh.ground_truth.theta = wrapAngle(fresh.ground_truth.theta);
    fresh.motors_enabled = config_.motors_enabled;
    fresh.collisions = robots_[i].collisions;  // counters survive a reset
    fresh.watchdog_stops = robots_[i].watchdog_stops;
    fresh.rejected_commands = robots_[i].rejected_commands;
    fresh.failed_at = robots_[i].failed_at;
    fresh.failures = robots_[i].failures;
    robots_[i] = fresh;  // condition ACTIVE: a reset revives failed robots
    clearCommandPath(i);
    odometry_[i].reset(robotSeed(i));
  }
  robot_contacts_.assign(robots_.size(), std::vector<char>(robots_.size(), 0));
  wall_contacts_.assign(robots_.size(), 0);
  sonar_noise_.seed(splitMix64(config_.seed ^ 0x5A5A5A5AULL));
  unit_normal_.reset();
}

bool Simulator::setCommand(size_t robot, double v, double omega)
{
  RobotState& r = robots_.at(robot);
  if (r.condition != RobotCondition::ACTIVE)
  {
    return true;  // a failed robot hears nothing
  }
  r.last_command_time = time();
  const bool finite = std::isfinite(v) && std::isfinite(omega);
  if (!finite)
  {
    ++r.rejected_commands;
    v = omega = 0.0;
  }
  const MotionLimits& limits = config_.limits;
  const CommandModel& model = config_.command_model;
  if (!model.protocol)
  {
    r.command_v = r.sent_v = std::clamp(v, -limits.max_linear_speed, limits.max_linear_speed);
    r.command_omega = r.sent_omega = std::clamp(omega, -limits.max_angular_speed, limits.max_angular_speed);
    return finite;
  }
  CommandPath& path = command_paths_[robot];
  const formation_design::QuantizedCommand sent =
      path.quantizer.next(v, omega, limits.max_linear_speed, limits.max_angular_speed);
  r.sent_v = sent.linear;
  r.sent_omega = sent.angular;
  path.pending.push_back({time() + model.latency, sent.linear, sent.angular});
  return finite;
}

void Simulator::clearCommandPath(size_t robot)
{
  command_paths_[robot].pending.clear();
  command_paths_[robot].quantizer.reset();
  robots_[robot].sent_v = robots_[robot].sent_omega = 0.0;
}

void Simulator::setMotorsEnabled(size_t robot, bool enabled)
{
  robots_.at(robot).motors_enabled = enabled;
}

bool Simulator::setPose(size_t robot, const Pose2D& pose)
{
  RobotState& r = robots_.at(robot);
  if (!finitePose(pose) || r.condition != RobotCondition::ACTIVE)
  {
    return false;
  }
  r.ground_truth = {pose.x, pose.y, wrapAngle(pose.theta)};
  r.v = 0.0;
  r.omega = 0.0;
  odometry_.at(robot).setPose(relative(specs_[robot].initial_pose, r.ground_truth));
  return true;
}

std::string Simulator::placementConflict(size_t robot, const Pose2D& pose) const
{
  const double contact_distance = 2.0 * config_.robot_radius;
  for (size_t j = 0; j < robots_.size(); ++j)
  {
    if (j == robot || !present(j))
    {
      continue;
    }
    const double gap = distance2d(pose, robots_[j].ground_truth);
    if (gap < contact_distance)
    {
      std::ostringstream out;
      out << "it would overlap " << specs_[j].name << " (" << conditionName(robots_[j].condition) << ", centres " << gap
          << " m apart < " << contact_distance << " m)";
      return out.str();
    }
  }
  const double clearance = world_->nearestObstacle(pose.x, pose.y, config_.robot_radius);
  if (clearance < config_.robot_radius)
  {
    std::ostringstream out;
    out << "it would overlap an obstacle of the world (centre " << clearance << " m from it < radius "
        << config_.robot_radius << " m)";
    return out.str();
  }
  return "";
}

RequestResult Simulator::failRobot(const std::string& robot, const std::string& mode)
{
  const long index = find(robot);
  if (index < 0)
  {
    return refused("fail_robot: unknown robot '" + robot + "'");
  }
  const std::optional<FailMode> parsed = parseFailMode(mode);
  if (!parsed)
  {
    return refused("fail_robot: unknown mode '" + mode + "' (expected 'stall' or 'remove')");
  }
  const auto i = static_cast<size_t>(index);
  RobotState& r = robots_[i];
  if (r.condition != RobotCondition::ACTIVE)
  {
    return refused("fail_robot: " + robot + " is already failed (" + conditionName(r.condition) + "); revive it first");
  }
  r.condition = *parsed == FailMode::STALL ? RobotCondition::STALLED : RobotCondition::REMOVED;
  holdStill(&r);
  clearCommandPath(i);
  r.failed_at = time();
  ++r.failures;
  if (r.condition == RobotCondition::REMOVED)
  {
    // Out of the world: its contacts end (without a release distance: there is nothing left to touch).
    r.in_contact = false;
    wall_contacts_[i] = 0;
    for (size_t j = 0; j < robots_.size(); ++j)
    {
      robot_contacts_[std::min(i, j)][std::max(i, j)] = 0;
    }
  }
  std::ostringstream out;
  out << robot << " " << conditionName(r.condition) << " at t = " << time() << " s at " << poseText(r.ground_truth)
      << (r.condition == RobotCondition::STALLED ? " (an obstacle; its topics are silent)" :
                                                   " (out of the world; its topics are silent)");
  return {true, out.str()};
}

RequestResult Simulator::reviveRobot(const std::string& robot, const std::vector<double>& pose)
{
  const long index = find(robot);
  if (index < 0)
  {
    return refused("revive_robot: unknown robot '" + robot + "'");
  }
  const auto i = static_cast<size_t>(index);
  RobotState& r = robots_[i];
  if (r.condition == RobotCondition::ACTIVE)
  {
    return refused("revive_robot: " + robot + " is not failed");
  }
  if (!pose.empty() && pose.size() != 3)
  {
    return refused("revive_robot: pose must be empty (where it failed) or [x, y, theta], got " +
                   std::to_string(pose.size()) + " numbers");
  }
  const bool in_place = pose.empty();
  const Pose2D target = in_place ? r.ground_truth : Pose2D{pose[0], pose[1], pose[2]};
  if (!finitePose(target))
  {
    return refused("revive_robot: pose " + poseText(target) + " is not finite");
  }
  // A stalled robot revived where it stands never left the world: nothing can have moved into it.
  if (!(in_place && r.condition == RobotCondition::STALLED))
  {
    const std::string conflict = placementConflict(i, target);
    if (!conflict.empty())
    {
      return refused("revive_robot: " + robot + " cannot come back at " + poseText(target) + ": " + conflict);
    }
  }
  const RobotCondition was = r.condition;
  r.condition = RobotCondition::ACTIVE;
  holdStill(&r);
  clearCommandPath(i);
  if (!in_place)
  {
    r.ground_truth = {target.x, target.y, wrapAngle(target.theta)};
    odometry_[i].setPose(relative(specs_[i].initial_pose, r.ground_truth));
  }
  std::ostringstream out;
  out << robot << " revived (was " << conditionName(was) << ") at t = " << time() << " s at "
      << poseText(r.ground_truth)
      << (in_place ? " where it failed; odometry continues" : "; odometry moved to agree with map -> odom");
  return {true, out.str()};
}

uint64_t Simulator::runUntil(double time)
{
  uint64_t taken = 0;
  while (static_cast<double>(steps_ + 1) * config_.step <= time + TIME_EPSILON)
  {
    step();
    ++taken;
  }
  return taken;
}

double Simulator::wallClearance(const Pose2D& pose) const
{
  // Distance from the centre to the nearest obstacle, looked for only slightly beyond the footprint.
  return world_->nearestObstacle(pose.x, pose.y, config_.robot_radius + 0.05);
}

void Simulator::step()
{
  const double dt = config_.step;
  const double now = time();
  struct Saved
  {
    Pose2D ground_truth;
    Pose2D odometry;
  };
  std::vector<Saved> before(robots_.size());
  for (size_t i = 0; i < robots_.size(); ++i)
  {
    RobotState& r = robots_[i];
    before[i] = {r.ground_truth, odometry_[i].pose()};
    if (r.condition != RobotCondition::ACTIVE)
    {
      continue;  // a failed robot does not move (and its watchdog does not count)
    }
    std::deque<CommandPath::Pending>& pending = command_paths_[i].pending;
    while (!pending.empty() && pending.front().due <= now + TIME_EPSILON)
    {
      r.command_v = pending.front().v;  // the firmware acts on what was sent one latency ago
      r.command_omega = pending.front().omega;
      pending.pop_front();
    }
    double target_v = 0.0;
    double target_omega = 0.0;
    const bool fresh =
        r.last_command_time >= 0.0 && now - r.last_command_time <= config_.watchdog_timeout + TIME_EPSILON;
    if (!fresh && !r.watchdog_stopped)
    {
      ++r.watchdog_stops;
    }
    r.watchdog_stopped = !fresh;
    if (fresh && r.motors_enabled)
    {
      target_v = r.command_v;
      target_omega = r.command_omega;
    }
    if (!r.motors_enabled)
    {
      // Motors off: the wheels are not driven; the robot stops at once rather than coasting.
      r.v = 0.0;
      r.omega = 0.0;
    }
    // With the command model the firmware's acceleration limits, otherwise the design's.
    const CommandModel& model = config_.command_model;
    const double linear_acceleration = model.protocol ? model.trans_accel : config_.limits.max_linear_acceleration;
    const double angular_acceleration = model.protocol ? model.rot_accel : config_.limits.max_angular_acceleration;
    const RampStep v = rampToward(r.v, target_v, linear_acceleration, dt);
    const RampStep w = rampToward(r.omega, target_omega, angular_acceleration, dt);
    r.ground_truth = integrateArc(r.ground_truth, v.mean, w.mean, dt);
    odometry_[i].addIncrement(v.mean * dt, w.mean * dt, dt);
    r.v = v.end;
    r.omega = w.end;
  }
  ++steps_;

  // Collisions: put back (and stop) every robot whose move brought it closer to something it touches. Repeat,
  // because putting one robot back can uncover a contact with another one that also moved.
  new_collisions_.clear();
  const size_t n = robots_.size();
  std::vector<char> reverted(n, 0);
  std::vector<char> wall_touch(n, 0);
  pair_touch_.assign(n * n, 0);  // [i * n + j], i < j; a member so that a step allocates no n rows
  auto pair_touch = [this, n](size_t i, size_t j) -> char& { return pair_touch_[i * n + j]; };
  auto revert = [&](size_t i) {
    if (!reverted[i])
    {
      reverted[i] = 1;
      robots_[i].ground_truth = before[i].ground_truth;
      odometry_[i].setPose(before[i].odometry);
      robots_[i].v = 0.0;
      robots_[i].omega = 0.0;
      return true;
    }
    return false;
  };
  const double contact_distance = 2.0 * config_.robot_radius;
  const double contact_distance_sq_margin = contact_distance * contact_distance * (1.0 + 1e-9);
  for (size_t pass = 0; pass <= n; ++pass)
  {
    bool changed = false;
    for (size_t i = 0; i < n; ++i)
    {
      for (size_t j = i + 1; j < n; ++j)
      {
        if (!present(i) || !present(j))
        {
          continue;  // a removed robot is out of the world
        }
        const Pose2D& a = robots_[i].ground_truth;
        const Pose2D& b = robots_[j].ground_truth;
        const double dx = a.x - b.x;
        const double dy = a.y - b.y;
        if (dx * dx + dy * dy > contact_distance_sq_margin)
        {
          continue;  // clearly apart: skip the exact (and costly) hypot below, which decides at the boundary
        }
        const double distance = std::hypot(dx, dy);
        if (distance >= contact_distance)
        {
          continue;
        }
        const Pose2D& a0 = before[i].ground_truth;
        const Pose2D& b0 = before[j].ground_truth;
        const double distance_before = std::hypot(a0.x - b0.x, a0.y - b0.y);
        if (distance < distance_before - 1e-12)
        {
          pair_touch(i, j) = 1;
          changed = revert(i) || changed;
          changed = revert(j) || changed;
        }
      }
    }
    if (!world_->empty())
    {
      for (size_t i = 0; i < n; ++i)
      {
        if (reverted[i] || !active(i))
        {
          continue;  // a failed robot does not move toward a wall
        }
        const double clearance = wallClearance(robots_[i].ground_truth);
        if (clearance < config_.robot_radius && clearance < wallClearance(before[i].ground_truth) - 1e-12)
        {
          wall_touch[i] = 1;
          changed = revert(i) || changed;
        }
      }
    }
    if (!changed)
    {
      break;
    }
  }
  // A contact lasts until the robot has moved clear by CONTACT_RELEASE, so a robot stalled against an obstacle (which
  // creeps up to it again and again) is one event, not one per bounce.
  constexpr double CONTACT_RELEASE = 0.02;  // m
  for (size_t i = 0; i < n; ++i)
  {
    if (!present(i))
    {
      continue;  // contacts were cleared when it was removed
    }
    const bool wall_now = wall_touch[i] || (wall_contacts_[i] && wallClearance(robots_[i].ground_truth) <
                                                                     config_.robot_radius + CONTACT_RELEASE);
    if (wall_touch[i] && !wall_contacts_[i])
    {
      new_collisions_.push_back({time(), i, -1});
      ++robots_[i].collisions;
      ++collision_count_;
    }
    wall_contacts_[i] = static_cast<char>(wall_now);
    robots_[i].in_contact = wall_now;
  }
  for (size_t i = 0; i < n; ++i)
  {
    for (size_t j = i + 1; j < n; ++j)
    {
      if (!present(i) || !present(j))
      {
        continue;
      }
      const bool pair_now =
          pair_touch(i, j) || (robot_contacts_[i][j] && distance2d(robots_[i].ground_truth, robots_[j].ground_truth) <
                                                            contact_distance + CONTACT_RELEASE);
      if (pair_touch(i, j) && !robot_contacts_[i][j])
      {
        new_collisions_.push_back({time(), i, static_cast<long>(j)});
        ++robots_[i].collisions;
        ++robots_[j].collisions;
        ++collision_count_;
      }
      robot_contacts_[i][j] = static_cast<char>(pair_now);
      if (pair_now)
      {
        robots_[i].in_contact = true;
        robots_[j].in_contact = true;
      }
    }
  }
  if (!world_->empty())
  {
    for (RobotState& r : robots_)
    {
      if (r.condition != RobotCondition::ACTIVE)
      {
        continue;  // a failed robot does not move: its closest approach so far stands
      }
      const double centre =
          world_->nearestObstacle(r.ground_truth.x, r.ground_truth.y, config_.robot_radius + WALL_CLEARANCE_REACH);
      r.closest_wall = std::min(r.closest_wall, centre - config_.robot_radius);
    }
  }
  fireSonars();
}

void Simulator::fireSonars()
{
  sonar_readings_.clear();
  const SonarConfig& sonar = config_.sonar;
  if (!(sonar.rate > 0.0) || robots_.empty())
  {
    return;
  }
  const double slots_per_second = sonar.sequential ? sonar.rate * AMIGOBOT_SONAR_COUNT : sonar.rate;
  const double now = time();
  bool discs_ready = false;
  while (static_cast<double>(next_sonar_slot_) / slots_per_second <= now + TIME_EPSILON)
  {
    if (!discs_ready)
    {
      // Stalled robots are obstacles the others' sonar sees; removed ones are not in the world.
      discs_scratch_.clear();
      disc_of_robot_.assign(robots_.size(), SIZE_MAX);
      for (size_t i = 0; i < robots_.size(); ++i)
      {
        if (present(i))
        {
          disc_of_robot_[i] = discs_scratch_.size();
          discs_scratch_.push_back({robots_[i].ground_truth.x, robots_[i].ground_truth.y, config_.robot_radius});
        }
      }
      discs_ready = true;
    }
    const uint64_t slot = next_sonar_slot_++;
    const int first = sonar.sequential ? static_cast<int>(slot % AMIGOBOT_SONAR_COUNT) : 0;
    const int count = sonar.sequential ? 1 : AMIGOBOT_SONAR_COUNT;
    for (size_t i = 0; i < robots_.size(); ++i)
    {
      if (!active(i))
      {
        continue;  // a failed robot's sonar is silent (the firing schedule runs on: a revived robot is in step)
      }
      for (int k = first; k < first + count; ++k)
      {
        const int transducer = sonar.firing_order[k];
        const Pose2D sensor = compose(robots_[i].ground_truth, sonar.transducers[transducer]);
        double range = sonarEcho(*world_, discs_scratch_, disc_of_robot_[i], sensor, sonar);
        if (std::isfinite(range) && sonar.range_noise_std > 0.0)
        {
          range =
              std::clamp(range + sonar.range_noise_std * unit_normal_(sonar_noise_), sonar.min_range, sonar.max_range);
        }
        sonar_readings_.push_back({i, transducer, now, range});
      }
    }
  }
}

}  // namespace amigobot_sim
