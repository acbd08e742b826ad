// The broadcast protocol of /platoon/state, ROS-free: a plain mirror of PlatoonState.msg, the broadcaster's side
// (PlatoonBroadcastEncoder: merges formation commands into one event per broadcast, counts heading wraps, numbers
// the broadcasts) and the controllers' side (BroadcastTracker: validates a broadcast against the design, drops
// duplicates and reordered ones, and says what state jump to apply, or why to stop).
//
// Gap policy: the broadcast carries cumulative counters (wrap_turns per robot, event_jump_h_total,
// event_heading_change_total). The jump of S between any two broadcasts is their difference, so a controller that
// misses broadcasts (and the events or wraps they carried) shifts its observer by the sum of what it missed and keeps
// its state; it does not re-initialise. The per-broadcast fields (wrap_theta_bar, wrap_h, event_jump_h, ...) stay
// for monitoring and bags.
#ifndef FORMATION_CONTROL_PLATOON_BROADCAST_H
#define FORMATION_CONTROL_PLATOON_BROADCAST_H

#include "formation_control/design.h"
#include "formation_control/platoon_functions.h"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace formation_control
{
/// Field for field what PlatoonState.msg carries (times in seconds on the ROS clock).
struct PlatoonBroadcast
{
  double stamp = 0.0;  ///< [s] time of the poses used
  std::string shape;
  double path_heading = 0.0;  ///< b [rad]
  double path_point_x = 0.0;  ///< [m]
  double path_point_y = 0.0;  ///< [m]
  std::vector<std::string> robots;
  std::vector<double> theta_bar;  ///< [rad], per robot, in (-pi, pi]
  uint32_t sequence = 0;
  std::vector<double> wrap_theta_bar;  ///< [rad], per robot, wraps since the previous broadcast
  std::vector<double> wrap_h;          ///< per function, H's theta_bar columns times wrap_theta_bar
  std::vector<int32_t> wrap_turns;     ///< per robot, cumulative wraps of theta_bar (multiples of 2 pi)
  std::vector<double> h;
  uint32_t event_id = 0;
  bool event = false;
  double event_stamp = 0.0;                 ///< [s]
  std::vector<double> event_jump_h;         ///< latest event: h_after - h_before on the same poses
  double event_heading_change = 0.0;        ///< latest event: wrap(b_after - b_before) [rad]
  std::vector<double> event_jump_h_total;   ///< per function, cumulative jump of h by events, net of wraps
  double event_heading_change_total = 0.0;  ///< cumulative event_heading_change [rad]
  bool halt = false;
  std::string halt_reason;
  // A track (docs/architecture.md, "Curved tracks"); all zero / false on a straight path.
  bool on_track = false;
  uint32_t mode = 0;                    ///< control mode: 0 straight (every shape), m > 0 the design's track mode m
  double curvature = 0.0;               ///< kappa at the formation's reference point [1/m]
  double reference_arc_length = 0.0;    ///< s_ref = mean_j(s_j - p_j), unwrapped [m]
  std::vector<double> track_curvature;  ///< on a track, per robot: kappa at its projection [1/m]; else empty
  /// The design in force: 0 the launch design, k > 0 the supervisor's design k (docs/dropout.md).
  uint32_t design_version = 0;
};

/// The jump of S = [theta_bar; h] (size n) from broadcast `from` to broadcast `to` that the wraps and events between
/// them caused (not the motion), from their cumulative counters. Both must be valid for the design.
Vector stateJumpBetween(const Design& design, const PlatoonBroadcast& from, const PlatoonBroadcast& to);

/// Empty if the broadcast fits the design (robots the design's, in its order; every per-robot and per-function
/// array of the right size; every number finite), else the first mismatch found, in words.
std::string findBroadcastMismatch(const Design& design, const PlatoonBroadcast& broadcast);

/// S = [theta_bar; h] of a valid broadcast.
Vector platoonState(const PlatoonBroadcast& broadcast);

/// Robot `robot_index`'s measurement y = [theta_bar_i; h] of a valid broadcast, with its own heading relative to the
/// path `own_theta_bar` [rad] put on the broadcast's 2 pi branch of theta_bar_i (so both wrap together).
Vector observerMeasurement(const PlatoonBroadcast& broadcast, int robot_index, double own_theta_bar);

/// What became of a formation command at the broadcast that took it.
struct CommandOutcome
{
  enum class Kind
  {
    APPLIED,    ///< part of this broadcast's event
    UNCHANGED,  ///< asks for the current shape and heading: not an event
    REJECTED    ///< unusable (message says why); the formation is unchanged
  };
  uint32_t command_id = 0;
  Kind kind = Kind::APPLIED;
  std::string message;
};

/// The broadcaster's side of the protocol, for one formation from the broadcaster's start.
class PlatoonBroadcastEncoder
{
public:
  /// `initial` names a shape of the design. Throws std::invalid_argument otherwise.
  PlatoonBroadcastEncoder(const Design& design, const FormationState& initial);

  /// Queues a formation command for the next broadcast. False (ignored) if its id is not newer than the last queued
  /// one: the sequencer's topic is latched, so a reconnect re-delivers commands already applied.
  bool queueCommand(uint32_t command_id, const FormationEvent& event);

  /// The next broadcast, from poses (finite, one per robot in the design's order) taken at `stamp` [s]. Every queued
  /// command takes effect in it: several become one event (one event_id, jumps summed). `outcomes` (optional)
  /// receives what became of each. halt is false; the caller decides about halting.
  PlatoonBroadcast encode(double stamp, const std::vector<Pose2D>& poses, std::vector<CommandOutcome>* outcomes);

  /// From the next broadcast on, the functions of `design` (the supervisor's design `version`, for the robots that
  /// remain or rejoin; docs/dropout.md), in the same formation state: shape, path or track, events and sequence
  /// numbers continue; the cumulative counters restart (sized for the new design: every controller re-initialises
  /// at a new version); each robot in both designs keeps its track follower. Poses are then the new design's robots,
  /// in its order. Throws std::invalid_argument (nothing changed) when the design lacks the current shape or the
  /// queued commands' shapes, or has a track where the formation has none or the other way round.
  /// A robot new to the formation (one that rejoins) gets its slot shifted to where it is, relative to the robots
  /// that stay, and a robot whose slot the new design moves (close_ranks) keeps its old one: the broadcast that
  /// switches shows no jump to anyone, and the shifts then ramp to zero at the join speeds (docs/dropout.md,
  /// "Joining without a jump").
  void switchDesign(const Design& design, uint32_t version);

  /// [m/s] along and across the path at which a slot shift ramps to zero (both > 0; default 0.4 and 0.2). The ramp's
  /// steps reach the observers as known jumps of h (event_jump_h_total), so they stay exact.
  void setJoinSpeeds(double along, double across);

  const FormationState& state() const { return state_; }
  const Design& design() const { return design_; }
  uint32_t designVersion() const { return design_version_; }

private:
  Design design_;
  uint32_t design_version_ = 0;
  bool counters_restart_ = false;  ///< the next broadcast is the first of a new design
  std::vector<int> joiners_;       ///< robots of a new design to be placed where they are at its first broadcast
  double join_speed_along_ = 0.4, join_speed_across_ = 0.2;  ///< [m/s]
  /// At the first broadcast of a new design: shifts the joiners' slots to their current positions relative to the
  /// robots that stay (their mean along- and cross-track error).
  void placeJoiners(const std::vector<Pose2D>& poses);
  /// Moves every slot shift towards zero by the join speeds over dt [s]; returns the jump of h it causes.
  Vector rampSlotShift(const std::vector<Pose2D>& poses, double dt);
  FormationState state_;
  std::deque<std::pair<uint32_t, FormationEvent>> pending_;
  uint32_t last_command_id_ = 0;
  bool any_command_ = false;
  PlatoonBroadcast last_;  ///< carries the latest event's fields and the counters
  bool any_broadcast_ = false;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_PLATOON_BROADCAST_H
