// The controllers' side of the /platoon/state protocol (docs in platoon_broadcast.h), shared by the observer
// controller and the centralised baseline: decides per broadcast whether to use it (and with which state jump),
// ignore it (a duplicate or a late one) or stop the robots (and why). ROS-free.
#ifndef FORMATION_CONTROL_BROADCAST_TRACKER_H
#define FORMATION_CONTROL_BROADCAST_TRACKER_H

#include "formation_control/design.h"
#include "formation_control/platoon_broadcast.h"

#include <cstdint>
#include <string>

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
