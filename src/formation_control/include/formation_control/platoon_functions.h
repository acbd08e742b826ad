// Platoon-level functions (docs/design_file.md "Semantics"): from robot poses in map, the active
// shape's offsets and the active path segment, the wrapped headings theta_bar and h = H [xi-p; eta-q; theta_bar].
// Also the formation schedule's geometry: what a shape or heading event does to the path segment and to h.
#ifndef FORMATION_CONTROL_PLATOON_FUNCTIONS_H
#define FORMATION_CONTROL_PLATOON_FUNCTIONS_H

#include "formation_control/design.h"

#include <formation_design/track.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace formation_control
{
/// Wraps an angle [rad] to (-pi, pi].
double wrapAngle(double angle);

/// A straight path: heading b [rad] and one point (c_x, c_y) [m] in map on the line.
struct PathSegment
{
  double heading = 0.0;
  double point_x = 0.0;
  double point_y = 0.0;
};

struct PlatoonEvaluation
{
  Vector xi;         ///< N along-track coordinates [m] relative to the segment's point
  Vector eta;        ///< N cross-track coordinates [m]
  Vector theta_bar;  ///< N headings relative to b, wrapped to (-pi, pi] [rad]
  Vector h;          ///< k platoon functions
  Vector curvature;  ///< on a track: N curvatures kappa(s_j) at the robots' projections [1/m]; else empty
  /// S = [theta_bar; h], the controlled state.
  Vector state() const;
};

/// Evaluates the platoon functions. `offsets` is N x 2 (p, q). Poses must be finite and N long.
PlatoonEvaluation evaluatePlatoon(const Matrix& H, const Matrix& offsets, const PathSegment& segment,
                                  const std::vector<Pose2D>& poses);

/// The formation's current reference point on the segment's line: the line's point at the
/// formation's along-track position mean_j(xi_j - p_j).
void formationReferencePoint(const Matrix& offsets, const PathSegment& segment, const std::vector<Pose2D>& poses,
                             double* x, double* y);

using formation_design::FrenetPoint;
using formation_design::Track;
using formation_design::TrackPoint;

/// Follows one point's arc length along a track (docs/architecture.md, "Curved tracks"): the first update projects
/// globally, later ones search within `window` [m] of the previous s, so s is continuous and laps accumulate.
class ArcLengthFollower
{
public:
  explicit ArcLengthFollower(double window = 1.0) : window_(window) {}
  FrenetPoint update(const Track& track, double x, double y);
  /// Continue from arc length s [m] (e.g. after unwrapping a first projection into the formation's lap).
  void resetTo(double s);
  void reset() { started_ = false; }
  bool started() const { return started_; }

private:
  double window_;
  double s_ = 0.0;
  bool started_ = false;
};

/// The platoon functions on a track (Frenet frame): xi_j = s_j (unwrapped arc length), eta_j = d_j (left positive),
/// theta_bar_j = wrap(theta_j - psi(s_j)) to the local tangent. `followers` (one per robot) carry each s_j from
/// one evaluation to the next; fresh ones project globally and put every s_j - p_j within half a lap of robot 1's.
PlatoonEvaluation evaluatePlatoonOnTrack(const Matrix& H, const Matrix& offsets, const Track& track,
                                         const std::vector<Pose2D>& poses, std::vector<ArcLengthFollower>* followers);

/// The formation's along-track position on a track: mean_j(s_j - p_j) [m] of an evaluation.
double formationArcLength(const Matrix& offsets, const PlatoonEvaluation& evaluation);

/// Which shape and which path are active: a straight segment (moved by heading events), or a track.
struct FormationState
{
  FormationState() = default;
  FormationState(std::string shape_name, const PathSegment& path, int event)
    : shape(std::move(shape_name)), segment(path), event_id(event)
  {}
  std::string shape;
  PathSegment segment;
  int event_id = 0;                              ///< incremented by every applied event
  std::shared_ptr<const Track> track;            ///< set: the functions live on this track (no heading events)
  std::vector<ArcLengthFollower> arc_followers;  ///< track: per robot
  /// Per robot, (p, q) [m] added to the shape's slot while the robot joins the formation (docs/dropout.md, "Joining
  /// without a jump"): empty, or one row per robot. The broadcaster ramps it to zero.
  Matrix slot_shift;
};

/// The slots the functions are evaluated against: the active shape's offsets plus the state's slot_shift.
Matrix slotOffsets(const Design& design, const FormationState& state);

/// The formation's initial state: `shape`, the design's first path segment through (point_x, point_y), and the
/// design's track when its scenario has one.
FormationState initialFormationState(const Design& design, const std::string& shape, double point_x, double point_y);

/// The platoon functions for the current state: on its segment, or on its track (which advances the followers).
PlatoonEvaluation evaluateFormation(const Design& design, FormationState* state, const std::vector<Pose2D>& poses);

/// What a track formation's broadcast says about the path (see PlatoonState.msg): the reference arc length
/// s_ref = mean_j(s_j - p_j), the track's point there (its tangent heading and curvature), and the control mode
/// for (shape, curvature) (-1 when the design has none).
struct TrackReference
{
  double arc_length = 0.0;
  TrackPoint point{};
  int mode = 0;
};
TrackReference trackReference(const Design& design, const FormationState& state, const PlatoonEvaluation& evaluation);

/// Where a slot (p along-track, q cross-track) [m] of a formation at reference arc length s_ref [m] lies on a
/// track: the point q to the left of the track at s_ref + p, with the tangent's heading.
TrackPoint trackSlot(const Track& track, double reference_arc_length, double along, double across);

/// Points of a track's centre line every `spacing` [m] (closed tracks end where they start), for drawing.
std::vector<TrackPoint> sampleTrack(const Track& track, double spacing);

/// A request to change shape and/or heading (either may be absent; both take effect together).
struct FormationEvent
{
  std::string shape;  ///< empty: keep the shape
  bool has_heading = false;
  double heading = 0.0;  ///< [rad] new path heading b
};

/// What an event changed in the broadcast, evaluated on the same poses before and after.
struct EventJump
{
  Vector h;                     ///< h_after - h_before
  double heading_change = 0.0;  ///< wrap(b_after - b_before) [rad]; every theta_bar jumps by -heading_change
};

/// Applies an event: a shape change only swaps offsets; a heading change starts a segment whose line passes
/// through the formation's current reference point (so the lateral error does not jump from the along-track
/// travel). Returns false (state unchanged) with a reason for an unknown shape or a non-finite heading.
bool applyFormationEvent(const Design& design, const FormationEvent& event, const std::vector<Pose2D>& poses,
                         FormationState* state, EventJump* jump, std::string* error);

/// Cursor over a time-ordered schedule: hands out each entry once, when its time has come.
class ScheduleCursor
{
public:
  explicit ScheduleCursor(std::vector<ScheduleEntry> entries);
  /// Entries with time <= now [s] not handed out yet, merged into one event (later entries win).
  /// Returns false if none are due.
  bool takeDue(double now, FormationEvent* event);
  bool finished() const { return next_ >= entries_.size(); }
  /// Time of the next entry [s], +inf when finished.
  double nextTime() const;

private:
  std::vector<ScheduleEntry> entries_;
  std::size_t next_ = 0;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_PLATOON_FUNCTIONS_H
