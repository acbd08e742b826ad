#include "formation_control/platoon_functions.h"

#include <cmath>
#include <limits>

namespace formation_control
{
double wrapAngle(double angle)
{
  double wrapped = std::remainder(angle, 2.0 * M_PI);  // in [-pi, pi]
  if (wrapped <= -M_PI)
  {
    wrapped += 2.0 * M_PI;
  }
  return wrapped;
}

Vector PlatoonEvaluation::state() const
{
  Vector s(theta_bar.size() + h.size());
  s << theta_bar, h;
  return s;
}

PlatoonEvaluation evaluatePlatoon(const Matrix& H, const Matrix& offsets, const PathSegment& segment,
                                  const std::vector<Pose2D>& poses)
{
  const int robot_count = static_cast<int>(poses.size());
  const double cos_b = std::cos(segment.heading);
  const double sin_b = std::sin(segment.heading);
  PlatoonEvaluation result;
  result.xi.resize(robot_count);
  result.eta.resize(robot_count);
  result.theta_bar.resize(robot_count);
  Vector errors(3 * robot_count);
  for (int j = 0; j < robot_count; ++j)
  {
    const double dx = poses[j].x - segment.point_x;
    const double dy = poses[j].y - segment.point_y;
    result.xi(j) = cos_b * dx + sin_b * dy;
    result.eta(j) = -sin_b * dx + cos_b * dy;
    result.theta_bar(j) = wrapAngle(poses[j].theta - segment.heading);
    errors(j) = result.xi(j) - offsets(j, 0);
    errors(robot_count + j) = result.eta(j) - offsets(j, 1);
    errors(2 * robot_count + j) = result.theta_bar(j);
  }
  result.h = H * errors;
  return result;
}

void formationReferencePoint(const Matrix& offsets, const PathSegment& segment, const std::vector<Pose2D>& poses,
                             double* x, double* y)
{
  const double cos_b = std::cos(segment.heading);
  const double sin_b = std::sin(segment.heading);
  double along = 0.0;
  for (std::size_t j = 0; j < poses.size(); ++j)
  {
    along += cos_b * (poses[j].x - segment.point_x) + sin_b * (poses[j].y - segment.point_y) -
             offsets(static_cast<Eigen::Index>(j), 0);
  }
  along /= static_cast<double>(poses.size());
  *x = segment.point_x + along * cos_b;
  *y = segment.point_y + along * sin_b;
}

bool applyFormationEvent(const Design& design, const FormationEvent& event, const std::vector<Pose2D>& poses,
                         FormationState* state, EventJump* jump, std::string* error)
{
  if (!event.shape.empty() && !design.hasShape(event.shape))
  {
    *error = "unknown shape '" + event.shape + "'";
    return false;
  }
  if (event.has_heading && !std::isfinite(event.heading))
  {
    *error = "heading is not finite";
    return false;
  }
  if (static_cast<int>(poses.size()) != design.robotCount())
  {
    *error = "need one pose per robot";
    return false;
  }
  const Matrix& old_offsets = design.shapeOffsets(state->shape);
  const PlatoonEvaluation before = evaluatePlatoon(design.H(), old_offsets, state->segment, poses);
  FormationState next = *state;
  if (!event.shape.empty())
  {
    next.shape = event.shape;
  }
  if (event.has_heading)
  {
    // The old line's point at the formation's along-track position, with the old shape's offsets:
    // the new line starts where the formation is now.
    formationReferencePoint(old_offsets, state->segment, poses, &next.segment.point_x, &next.segment.point_y);
    next.segment.heading = event.heading;
  }
  next.event_id = state->event_id + 1;
  const PlatoonEvaluation after = evaluatePlatoon(design.H(), design.shapeOffsets(next.shape), next.segment, poses);
  jump->h = after.h - before.h;
  jump->heading_change = wrapAngle(next.segment.heading - state->segment.heading);
  *state = next;
  return true;
}

ScheduleCursor::ScheduleCursor(std::vector<ScheduleEntry> entries) : entries_(std::move(entries)) {}

bool ScheduleCursor::takeDue(double now, FormationEvent* event)
{
  bool any = false;
  *event = FormationEvent();
  while (next_ < entries_.size() && entries_[next_].time <= now)
  {
    const ScheduleEntry& entry = entries_[next_++];
    if (entry.shape)
    {
      event->shape = *entry.shape;
    }
    if (entry.heading)
    {
      event->has_heading = true;
      event->heading = *entry.heading;
    }
    any = true;
  }
  return any;
}

double ScheduleCursor::nextTime() const
{
  return finished() ? std::numeric_limits<double>::infinity() : entries_[next_].time;
}

}  // namespace formation_control
