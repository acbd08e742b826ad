// The ROS-free simulator: N AmigoBots in a World, stepped at a fixed physics step. Time only advances through
// step()/runUntil(); the core never reads a clock, so a run is reproducible bit for bit from its seed.
//
// Per step, for each robot in order: watchdog, command clamping, trapezoidal velocity ramp (acceleration limits),
// exact arc integration of the ground truth, odometry from the true increments; then collision resolution (a robot
// whose move would bring it into, or deeper into, contact with a wall or another robot is put back and stopped);
// then the sonars due at this step fire.
//
// A robot can be failed (failRobot) and revived (reviveRobot): a stalled robot stands still for good, ignores
// commands, fires no sonar and is still a disc the others' sonar sees and collide with; a removed one is out of the
// world (no disc, no contacts). The ROS shell stops publishing a failed robot's topics (docs/simulator.md).
#ifndef AMIGOBOT_SIM_SIMULATOR_H
#define AMIGOBOT_SIM_SIMULATOR_H

#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amigobot_sim/amigobot_model.h"
#include "amigobot_sim/geometry.h"
#include "amigobot_sim/odometry.h"
#include "amigobot_sim/sonar.h"
#include "amigobot_sim/world.h"

#include <formation_design/command_resolution.h>

namespace amigobot_sim
{
struct RobotSpec
{
  std::string name;
  Pose2D initial_pose;  ///< in the map frame
};

/// What a robot's command path does to a cmd_vel before the wheels follow it (docs/simulator.md, "Command model").
/// Off (ideal), the command is executed exactly from the next step, ramped with the design's accelerations. On
/// (protocol), as a driver and the firmware would: the driver sends whole mm/s and deg/s (VEL, RVEL) with its
/// remainder carrying (formation_design::CommandQuantizer), the firmware acts on it one SIP cycle later and ramps
/// towards it with its own acceleration limits (CONFIG's transAccel, rotAccel).
struct CommandModel
{
  bool protocol{false};
  formation_design::CommandResolution resolution;  ///< VEL / RVEL steps and the driver's remainder carrying
  double latency{0.1};                             ///< [s] command to effect: one AmigoBot SIP cycle
  double trans_accel{0.3};                         ///< [m/s^2] firmware transAccel (AmigoBot: 300 mm/s^2)
  double rot_accel{100.0 * M_PI / 180.0};          ///< [rad/s^2] firmware rotAccel (AmigoBot: 100 deg/s^2)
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
  CommandModel command_model;
};

/// Throws std::invalid_argument naming the offending field.
void validate(const SimulatorConfig& config);

/// Whether a robot takes part in the simulation (failRobot / reviveRobot).
enum class RobotCondition
{
  ACTIVE,   ///< normal
  STALLED,  ///< failed in place: motors stopped for good, still an obstacle, sensors silent
  REMOVED   ///< failed and out of the world: no obstacle, no sensors
};

/// "active", "stalled", "removed".
const char* conditionName(RobotCondition condition);

/// How failRobot fails a robot.
enum class FailMode
{
  STALL,
  REMOVE
};

/// "stall" -> STALL, "remove" -> REMOVE; anything else (also "") -> nullopt.
std::optional<FailMode> parseFailMode(const std::string& mode);

/// Outcome of a request that may be refused (failRobot, reviveRobot): on refusal nothing changed and the message
/// says why; on success it says what was done.
struct RequestResult
{
  bool success{false};
  std::string message;
};

struct RobotState
{
  Pose2D ground_truth;    ///< map frame
  double v{0.0};          ///< actual forward speed [m/s]
  double omega{0.0};      ///< actual turn rate [rad/s]
  double command_v{0.0};  ///< the command the wheels follow now (clamped; with the command model: sent, delayed)
  double command_omega{0.0};
  double sent_v{0.0};  ///< what the last cmd_vel became on the way to the robot (clamped; quantised with the model)
  double sent_omega{0.0};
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
  RobotCondition condition{RobotCondition::ACTIVE};
  double failed_at{-1.0};  ///< s: when it was last failed (< 0: never)
  uint64_t failures{0};    ///< times it was failed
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

  /// Sets a robot's velocity command (clamped to the limits; with the command model quantised as the driver sends
  /// it, and acted on one latency later: state().sent_v/sent_omega say what was sent). Non-finite values are
  /// rejected: the robot is commanded to stop instead and false is returned. A failed robot ignores every command
  /// (returns true).
  bool setCommand(size_t robot, double v, double omega);
  void setMotorsEnabled(size_t robot, bool enabled);
  /// Teleports a robot (map frame); its odometry is moved to agree with the static map -> odom transform (the
  /// initial pose) and its velocity is zeroed. Returns false for a non-finite pose or a failed robot.
  bool setPose(size_t robot, const Pose2D& pose);
  /// Puts every robot back at its initial pose at rest, clears commands and counters' contact state, re-seeds the
  /// odometry; failed robots are revived. Time keeps running forward (ROS nodes do not like time going backwards).
  void resetRobots();

  /// Fails a robot. mode "stall": it stops at once and for good (commands ignored), stays in the world as an
  /// obstacle for the others' sonar and collisions, and fires no sonar of its own. mode "remove": it leaves the
  /// world (no obstacle, no contacts, no sonar). Its ground truth and odometry are kept for reviveRobot. Refused
  /// (nothing changes) for an unknown robot, an unknown mode, or a robot already failed.
  RequestResult failRobot(const std::string& robot, const std::string& mode);
  /// Revives a failed robot at rest, its command cleared (it moves at the next command), its motors as they were.
  /// `pose` empty: where it failed; its odometry continues from where it was (map -> odom unchanged). `pose`
  /// [x, y, theta] (map frame): it is put there and its odometry moved to agree with the static map -> odom (the
  /// initial pose), as setPose does. Refused (nothing changes) for an unknown robot, one not failed, a pose of
  /// another size than 0 or 3 or not finite, or a pose where its disc would overlap another robot in the world or
  /// an obstacle of the world (a stalled robot revived in place is not checked: it never left).
  RequestResult reviveRobot(const std::string& robot, const std::vector<double>& pose = {});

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
  RobotCondition condition(size_t robot) const { return robots_.at(robot).condition; }
  /// Not failed: moves, obeys commands, its topics are published.
  bool active(size_t robot) const { return condition(robot) == RobotCondition::ACTIVE; }
  /// In the world (active or stalled): an obstacle for the others.
  bool present(size_t robot) const { return condition(robot) != RobotCondition::REMOVED; }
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
  /// Why a robot's disc cannot be at `pose` (another robot in the world or an obstacle overlaps it), or "".
  std::string placementConflict(size_t robot, const Pose2D& pose) const;

  /// Commands sent, not yet acted on (command model), and the driver's quantiser, per robot.
  struct CommandPath
  {
    struct Pending
    {
      double due;  ///< [s] when the firmware acts on it
      double v, omega;
    };
    formation_design::CommandQuantizer quantizer;
    std::deque<Pending> pending;
  };
  void clearCommandPath(size_t robot);

  SimulatorConfig config_;
  std::vector<RobotSpec> specs_;
  std::vector<CommandPath> command_paths_;
  std::shared_ptr<const World> world_;
  std::vector<RobotState> robots_;
  std::vector<Odometry> odometry_;
  std::vector<std::vector<char>> robot_contacts_;  ///< pairwise contact state, [i][j] with i < j
  std::vector<char> wall_contacts_;
  std::vector<char> pair_touch_;  ///< step's scratch: pairs that touched in this step, [i * n + j]
  std::mt19937_64 sonar_noise_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  uint64_t steps_{0};
  uint64_t next_sonar_slot_{0};
  std::vector<SonarReading> sonar_readings_;
  std::vector<CollisionEvent> new_collisions_;
  std::vector<Disc> discs_scratch_;    ///< the discs of the robots in the world
  std::vector<size_t> disc_of_robot_;  ///< robot -> its index in discs_scratch_ (SIZE_MAX: removed)
  uint64_t collision_count_{0};
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_SIMULATOR_H
