// The supervisor's decisions: which robots are lost, which are back, and when to redesign. ROS-free and
// clock-injected: every input carries its time stamp and update(now) decides, so the same rules run on wall
// clock, simulated time or a test's numbers (README.md, "Supervisor rules").
//
//   Supervisor supervisor(spec.robots, now);              // the full team's design is active at the start
//   supervisor.notePose("robot2", stamp);                  // from the pose source, per robot
//   supervisor.noteHeartbeat("robot2", stamp);             // from the controller's observer_state
//   supervisor.noteLink("robot2", false, stamp);           // the driver reports its connection lost
//   supervisor.requestRemove("robot3", now, &error);       // ~remove_robot / ~add_robot
//   Decision d = supervisor.update(now);                   // at the supervisor's rate
//   for (const auto& e : d.events) diagnose(e.message);
//   if (d.redesign) { RedesignResult r = redesigner.redesign(d.redesign_robots);   // at most one in flight
//                     supervisor.redesignFinished(r.ok(), r.version, now); }
//
// Not thread-safe: one owner calls it (the ROS shell serialises callbacks, or buffers them in Observations).
#ifndef FORMATION_SUPERVISOR_SUPERVISOR_H
#define FORMATION_SUPERVISOR_SUPERVISOR_H

#include <optional>
#include <string>
#include <vector>

namespace formation_supervisor
{
struct SupervisorConfig
{
  double loss_timeout = 1.0;       ///< [s] a pose older than this (strictly) makes the robot lost
  double heartbeat_timeout = 1.0;  ///< [s] a controller heartbeat older than this (strictly) makes it lost
  bool monitor_heartbeat = true;   ///< false: heartbeats are ignored (e.g. the centralised baseline)
  double rejoin_after = 2.0;       ///< [s] a lost robot rejoins after being seen continuously this long
  /// [s] "continuously" for rejoin_after: no two consecutive poses (and heartbeats) further apart than this, and
  /// the newest not older than this
  double rejoin_max_gap = 0.5;
  int min_robots = 1;  ///< fewer wanted robots than this: no redesign, Decision::halt
};

/// Why a robot was declared lost.
enum class LossCause
{
  NONE,
  POSE_STALE,         ///< its pose is older than loss_timeout
  HEARTBEAT_STOPPED,  ///< its controller's heartbeat is older than heartbeat_timeout
  LINK_LOST,          ///< its driver reports the connection lost
  REMOVED_BY_HAND     ///< requestRemove (~remove_robot)
};

enum class EventKind
{
  LOST,
  REJOINED
};

struct SupervisorEvent
{
  double time = 0.0;  ///< the update's time [s]
  EventKind kind = EventKind::LOST;
  std::string robot;
  LossCause cause = LossCause::NONE;  ///< LOST: why; REJOINED: NONE (seen again) or REMOVED_BY_HAND (added by hand)
  std::string message;                ///< e.g. "robot3 lost: pose stale for 1.01 s (loss_timeout 1 s)"
};

/// Inputs gathered between two updates (what a ROS shell's callbacks collect); update(now, observations) applies
/// them in this order (poses, heartbeats, links, removals, additions), then decides.
struct Observations
{
  struct Stamp
  {
    std::string robot;
    double time = 0.0;
  };
  struct Link
  {
    std::string robot;
    bool connected = true;
    double time = 0.0;
  };
  std::vector<Stamp> poses;
  std::vector<Stamp> heartbeats;
  std::vector<Link> links;
  std::vector<std::string> remove_requests;
  std::vector<std::string> add_requests;
};

struct Decision
{
  std::vector<SupervisorEvent> events;  ///< what changed in this update
  std::vector<std::string> wanted;      ///< robots that are not lost, in the team's order
  std::vector<std::string> active;      ///< robots of the design in force
  int active_version = 0;               ///< its version (0: the initial design)
  bool redesign = false;                ///< start a redesign for redesign_robots now (then redesignFinished)
  std::vector<std::string> redesign_robots;
  bool in_flight = false;  ///< a redesign is running (started now or before)
  bool pending = false;    ///< the wanted set differs from the one in flight: merged into the next redesign
  /// Fewer than min_robots wanted (e.g. every robot lost): nothing to design; every robot should stop.
  bool halt = false;
};

class Supervisor
{
public:
  /// `team`: the spec's robots (unique names), all active at `start_time` (the full design is in force; a robot
  /// never heard of is lost loss_timeout after start_time). Throws std::invalid_argument for an empty team, a
  /// repeated name or a non-positive/non-finite timeout.
  Supervisor(std::vector<std::string> team, double start_time, SupervisorConfig config = SupervisorConfig());

  /// A pose of `robot` stamped `stamp`; older stamps than the newest are ignored. False for an unknown robot.
  bool notePose(const std::string& robot, double stamp);
  /// A heartbeat of `robot`'s controller (e.g. its observer_state). False for an unknown robot.
  bool noteHeartbeat(const std::string& robot, double stamp);
  /// The driver's connection state of `robot`. False for an unknown robot.
  bool noteLink(const std::string& robot, bool connected, double stamp);
  /// By hand: `robot` is lost from the next update on, and stays out until requestAdd. False (error set) for an
  /// unknown robot.
  bool requestRemove(const std::string& robot, std::string* error = nullptr);
  /// By hand: undo a removal; the robot rejoins at the next update if it is healthy then (no hysteresis), else
  /// by the normal rule. A robot that is not removed: no effect. False (error set) for an unknown robot.
  bool requestAdd(const std::string& robot, std::string* error = nullptr);

  /// Applies the rules at `now` (README.md, "Supervisor rules").
  Decision update(double now);
  Decision update(double now, const Observations& observations);

  /// The redesign started by the last Decision::redesign has ended: on success its robots' design (`version`) is in
  /// force; on failure the previous design stays and the same set is not asked for again until the wanted set
  /// changes.
  void redesignFinished(bool ok, int version);

  bool redesignInFlight() const { return in_flight_; }
  const std::vector<std::string>& team() const { return team_; }
  const std::vector<std::string>& activeRobots() const { return active_; }
  /// Whether `robot` is currently lost (false for an unknown robot).
  bool isLost(const std::string& robot) const;
  /// Why `robot` was lost (NONE if it is not).
  LossCause lossCause(const std::string& robot) const;
  const SupervisorConfig& config() const { return config_; }

private:
  struct RobotState
  {
    double last_pose;        ///< newest pose stamp (start_time before any)
    double pose_since;       ///< start of the current run of poses without a gap > rejoin_max_gap
    double last_heartbeat;   ///< newest heartbeat stamp (start_time before any)
    double heartbeat_since;  ///< start of the current run of heartbeats without a gap > rejoin_max_gap
    bool connected = true;
    double link_since;  ///< when the link was last reported connected again (start_time before)
    bool lost = false;
    LossCause cause = LossCause::NONE;
    bool removed_by_hand = false;
    bool added_by_hand = false;  ///< requestAdd since the last update
  };

  int indexOf(const std::string& robot) const;
  /// The first reason `robot` is unhealthy at `now` (NONE: healthy), with a message.
  LossCause unhealthy(const RobotState& s, double now, std::string* why) const;
  /// Since when a lost robot has been seen continuously (rejoin_max_gap); +inf if it is not seen now.
  double seenSince(const RobotState& s, double now) const;

  std::vector<std::string> team_;
  SupervisorConfig config_;
  std::vector<RobotState> robots_;
  std::vector<std::string> active_;
  int active_version_ = 0;
  bool in_flight_ = false;
  std::vector<std::string> in_flight_robots_;
  std::optional<std::vector<std::string>> failed_robots_;
};

const char* toString(LossCause cause);
const char* toString(EventKind kind);

}  // namespace formation_supervisor

#endif  // FORMATION_SUPERVISOR_SUPERVISOR_H
