// The controllers' side of the /platoon/state protocol (docs in platoon_broadcast.h), shared by the observer
// controller and the centralised baseline: decides per broadcast whether to use it (and with which state jump),
// ignore it (a duplicate or a late one) or stop the robots (and why). ROS-free.
#ifndef FORMATION_CONTROL_BROADCAST_TRACKER_H
#define FORMATION_CONTROL_BROADCAST_TRACKER_H

#include "formation_control/design.h"
#include "formation_control/platoon_broadcast.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace formation_control
{
struct BroadcastDecision
{
  enum class Action
  {
    USE,     ///< step the controller on this broadcast
    IGNORE,  ///< nothing new (a duplicate, or older than the last one used): keep the current command
    STOP     ///< stop the robots; `reason` says why
  };
  Action action = Action::IGNORE;
  std::string reason;  ///< ignore / stop: why, in words stable for the same cause (fit to show once)
  /// use: the first broadcast of a run (after construction or reset()): initialise the observer from it; no jump.
  bool initialise = false;
  /// use, not initialise: the jump of S (size n) the wraps and events since the last used broadcast caused; the
  /// observer shifts by L times it.
  Vector state_jump;
  double dt = 0.0;      ///< use: the true time [s] since the last used broadcast (stamp difference); first: the period
  uint32_t missed = 0;  ///< use: broadcasts missed since the last used one (their jumps are in state_jump)
  uint32_t new_events = 0;  ///< use: schedule events since the last used broadcast
};

class BroadcastTracker
{
public:
  /// period: the nominal control period [s] (the first step's dt; later ones are the stamp differences);
  /// timeout: the broadcast age [s] at which the robots stop.
  BroadcastTracker(const Design& design, double period, double timeout);

  /// Judges `broadcast`, received at `now` [s]. A stop also resets the tracker, so the next valid broadcast
  /// starts a new run (decision use with initialise).
  BroadcastDecision offer(const PlatoonBroadcast& broadcast, double now);

  /// Forgets the last used broadcast (e.g. when the robot stopped for another reason).
  void reset() { running_ = false; }

  bool running() const { return running_; }
  /// Stamp [s] of the last used broadcast (valid while running()).
  double lastUsedStamp() const { return last_.stamp; }
  uint32_t lastEventId() const { return last_.event_id; }

private:
  BroadcastDecision stop(const std::string& reason);

  Design design_;
  double period_;
  double timeout_;
  bool running_ = false;
  PlatoonBroadcast last_;  ///< the last used broadcast
};

/// The controllers' side of the supervisor's design switch (docs/dropout.md), ROS-free: keeps the newest design
/// offered (DesignUpdate on /platoon/design) and tells, per broadcast, whether the controller runs on, switches to
/// the design the broadcast carries, is left out of it, or has to wait for it.
class DesignSwitch
{
public:
  /// `robot`: the controller's robot ("" for the centralised baseline and the broadcaster, which serve every
  /// robot); `version`: the design it runs at the start (0: the launch design); `team`: when not empty, every
  /// design's robots must be of it, in its order (the launch design's robots, which the node has topics for);
  /// `options`: what of a design file to read (default: the robot's block, or the whole file for robot "";
  /// the broadcaster reads the header only).
  explicit DesignSwitch(std::string robot, uint32_t version = 0, std::vector<std::string> team = {},
                        std::optional<ReadOptions> options = std::nullopt);

  /// A new design `version` for `robots` (the file's text `design_yaml`). Returns "" when accepted, otherwise why
  /// it is refused (the robot keeps what it has): not newer than the newest offered, a robot not of the team or
  /// out of its order, robots not the file's, the file unreadable (the one design reader's message). A design
  /// without this robot is accepted without reading the file: the controller will stop its robot when the
  /// broadcast switches to it.
  std::string offer(uint32_t version, const std::vector<std::string>& robots, const std::string& design_yaml);

  struct Step
  {
    enum class Kind
    {
      SAME,      ///< the broadcast carries the design the controller runs
      SWITCH,    ///< switch to `design` (version `version`) now, at this broadcast
      LEFT_OUT,  ///< the broadcast's design has no place for this robot: stop it (keep the heartbeat)
      /// the broadcast carries a design not (yet) offered here (its update is on the way): treat the broadcast as
      /// lost; the controller's timeout stops the robot if the design does not come
      WAITING
    };
    Kind kind = Kind::SAME;
    uint32_t version = 0;
    std::shared_ptr<const Design> design;  ///< SWITCH: the design to run
    std::string reason;                    ///< LEFT_OUT, WAITING: in words
  };
  /// The decision for a broadcast carrying `broadcast_version`. SWITCH and LEFT_OUT make that version current.
  Step onBroadcast(uint32_t broadcast_version);

  uint32_t version() const { return version_; }
  bool leftOut() const { return left_out_; }

private:
  std::string robot_;
  std::vector<std::string> team_;       ///< empty: any robots
  std::optional<ReadOptions> options_;  ///< empty: by robot_
  uint32_t version_ = 0;                ///< the design in force for this controller
  bool left_out_ = false;
  bool any_offer_ = false;
  uint32_t offered_version_ = 0;  ///< the newest offered design
  std::vector<std::string> offered_robots_;
  std::shared_ptr<const Design> offered_;  ///< null when the robot is not in it
};

/// When a controller publishes its status on /diagnostics: at once when it changes, and while it is OK again every
/// `heartbeat` [s]; a stop's reason only once per episode, so a robot stopped for one cause does not flood the log.
class StatusAnnouncer
{
public:
  explicit StatusAnnouncer(double heartbeat = 1.0) : heartbeat_(heartbeat) {}
  /// True if the status `message` (ok: the robot runs) is to be published now [s].
  bool shouldAnnounce(bool ok, const std::string& message, double now);

private:
  double heartbeat_;
  bool announced_any_ = false;
  bool last_ok_ = false;
  std::string last_message_;
  double last_time_ = 0.0;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_BROADCAST_TRACKER_H
