// The ROS-free simulator: N AmigoBots in a World, stepped at a fixed physics step. Time only advances through
// step()/runUntil(); the core never reads a clock, so a run is reproducible bit for bit from its seed.
//
// Per step, for each robot in order: watchdog, command clamping, trapezoidal velocity ramp (acceleration limits),
// exact arc integration of the ground truth, odometry from the true increments; then collision resolution (a robot
// whose move would bring it into, or deeper into, contact with a wall or another robot is put back and stopped);
// then the sonars due at this step fire.
#ifndef AMIGOBOT_SIM_SIMULATOR_H
#define AMIGOBOT_SIM_SIMULATOR_H

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "amigobot_sim/amigobot_model.h"
#include "amigobot_sim/geometry.h"
#include "amigobot_sim/odometry.h"
#include "amigobot_sim/sonar.h"
#include "amigobot_sim/world.h"

namespace amigobot_sim
{
struct RobotSpec
{
  std::string name;
  Pose2D initial_pose;  ///< in the map frame
};

struct SimulatorConfig
{
  double step{0.01};  ///< physics step [s]
  MotionLimits limits;
  OdometryNoise odometry_noise;
  SonarConfig sonar;
  double watchdog_timeout{0.5};  ///< s without a command before the robot is stopped
  uint64_t seed{1};
  double robot_radius{AMIGOBOT_RADIUS};
  bool motors_enabled{true};  ///< initial state of every robot's motors
};

/// Throws std::invalid_argument naming the offending field.
void validate(const SimulatorConfig& config);

struct RobotState
{
  Pose2D ground_truth;    ///< map frame
  double v{0.0};          ///< actual forward speed [m/s]
  double omega{0.0};      ///< actual turn rate [rad/s]
  double command_v{0.0};  ///< last accepted command (clamped)
  double command_omega{0.0};
  double last_command_time{-1.0};  ///< s; < 0: never commanded
  bool watchdog_stopped{true};     ///< no fresh command: target speed is zero
  bool motors_enabled{true};
  bool in_contact{false};  ///< touching a wall or a robot after the last step
  uint64_t collisions{0};  ///< contact events involving this robot
  /// Smallest surface distance [m] to a wall or box since the start, looked for up to WALL_CLEARANCE_REACH
  /// (that value when nothing came closer; +infinity in an empty world).
  double closest_wall{std::numeric_limits<double>::infinity()};
  uint64_t watchdog_stops{0};     ///< times the watchdog stopped a commanded robot
  uint64_t rejected_commands{0};  ///< non-finite commands
};

/// How far beyond its surface a robot's distance to the walls is tracked (RobotState::closest_wall) [m].
constexpr double WALL_CLEARANCE_REACH = 0.2;

struct SonarReading
{
  size_t robot;
  int transducer;
  double stamp;  ///< s, the step at which it fired
  double range;  ///< m from the transducer face; +infinity: no echo within max range
};

struct CollisionEvent
{
  double time;
  size_t robot;
  long other;  ///< index of the other robot, or -1 for a wall
};

class Simulator
{
public:
  /// Throws std::invalid_argument on a bad configuration or robot list (names must be unique and non-empty).
  Simulator(const SimulatorConfig& config, const std::vector<RobotSpec>& robots,
            std::shared_ptr<const World> world = std::make_shared<World>());

  /// Sets a robot's velocity command (clamped to the limits). Non-finite values are rejected: the robot is
  /// commanded to stop instead and false is returned.
  bool setCommand(size_t robot, double v, double omega);
  void setMotorsEnabled(size_t robot, bool enabled);
  /// Teleports a robot (map frame); its odometry is moved to agree with the static map -> odom transform (the
  /// initial pose) and its velocity is zeroed. Returns false for a non-finite pose.
  bool setPose(size_t robot, const Pose2D& pose);
  /// Puts every robot back at its initial pose at rest, clears commands and counters' contact state, re-seeds the
  /// odometry. Time keeps running forward (ROS nodes do not like time going backwards).
  void resetRobots();

  /// Advances one physics step.
  void step();
  /// Steps while the next step ends at or before `time` [s]; returns the number of steps taken.
  uint64_t runUntil(double time);

  double time() const { return static_cast<double>(steps_) * config_.step; }
  uint64_t stepCount() const { return steps_; }
  const SimulatorConfig& config() const { return config_; }
  size_t robotCount() const { return robots_.size(); }
  const RobotSpec& spec(size_t robot) const { return specs_.at(robot); }
  /// Index of a robot by name, or -1.
  long find(const std::string& name) const;
  const RobotState& state(size_t robot) const { return robots_.at(robot); }
  /// Odometry pose in the robot's odom frame (which starts at its initial pose).
  const Pose2D& odometryPose(size_t robot) const { return odometry_.at(robot).pose(); }
  const Odometry& odometry(size_t robot) const { return odometry_.at(robot); }
  const World& world() const { return *world_; }

  /// Sonar readings and collision events produced by the last step only.
  const std::vector<SonarReading>& lastSonarReadings() const { return sonar_readings_; }
  const std::vector<CollisionEvent>& lastCollisions() const { return new_collisions_; }
  uint64_t collisionCount() const { return collision_count_; }

private:
  uint64_t robotSeed(size_t robot) const;
  void resolveCollisions(const std::vector<RobotState>& before, const std::vector<Odometry>& odometry_before);
  void fireSonars();
  double wallClearance(const Pose2D& pose) const;

  SimulatorConfig config_;
  std::vector<RobotSpec> specs_;
  std::shared_ptr<const World> world_;
  std::vector<RobotState> robots_;
  std::vector<Odometry> odometry_;
  std::vector<std::vector<char>> robot_contacts_;  ///< pairwise contact state, [i][j] with i < j
  std::vector<char> wall_contacts_;
  std::mt19937_64 sonar_noise_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  uint64_t steps_{0};
  uint64_t next_sonar_slot_{0};
  std::vector<SonarReading> sonar_readings_;
  std::vector<CollisionEvent> new_collisions_;
  std::vector<Disc> discs_scratch_;
  uint64_t collision_count_{0};
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_SIMULATOR_H
