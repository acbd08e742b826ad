// Platoon-level functions (docs/design_file.md "Semantics"): from robot poses in map, the active
// shape's offsets and the active path segment, the wrapped headings theta_bar and h = H [xi-p; eta-q; theta_bar].
// Also the formation schedule's geometry: what a shape or heading event does to the path segment and to h.
#ifndef FORMATION_CONTROL_PLATOON_FUNCTIONS_H
#define FORMATION_CONTROL_PLATOON_FUNCTIONS_H

#include "formation_control/design.h"

#include <string>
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

/// Which shape and which path segment are active.
struct FormationState
{
  std::string shape;
  PathSegment segment;
  int event_id = 0;  ///< incremented by every applied event
};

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
