#include "formation_control/platoon_functions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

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

FrenetPoint ArcLengthFollower::update(const Track& track, double x, double y)
{
  const FrenetPoint f = started_ ? track.projectNear(x, y, s_, window_) : track.project(x, y);
  s_ = f.s;
  started_ = true;
  return f;
}

void ArcLengthFollower::resetTo(double s)
{
  s_ = s;
  started_ = true;
}

PlatoonEvaluation evaluatePlatoonOnTrack(const Matrix& H, const Matrix& offsets, const Track& track,
                                         const std::vector<Pose2D>& poses, std::vector<ArcLengthFollower>* followers)
{
  const int robot_count = static_cast<int>(poses.size());
  if (static_cast<int>(followers->size()) != robot_count)
  {
    followers->assign(poses.size(), ArcLengthFollower());
  }
  // Fresh followers (every one at the start; a robot that rejoins the formation later) project globally.
  std::vector<bool> fresh(poses.size());
  int anchor = -1;  // the first robot whose follower has run: the fresh ones are put on its lap
  for (int j = 0; j < robot_count; ++j)
  {
    fresh[j] = !(*followers)[j].started();
    if (!fresh[j] && anchor < 0)
    {
      anchor = j;
    }
  }
  anchor = std::max(anchor, 0);
  PlatoonEvaluation result;
  result.xi.resize(robot_count);
  result.eta.resize(robot_count);
  result.theta_bar.resize(robot_count);
  result.curvature.resize(robot_count);
  for (int j = 0; j < robot_count; ++j)
  {
    const FrenetPoint f = (*followers)[j].update(track, poses[j].x, poses[j].y);
    result.curvature(j) = f.curvature;
    result.xi(j) = f.s;
    result.eta(j) = f.d;
    result.theta_bar(j) = wrapAngle(poses[j].theta - f.heading);
  }
  if (track.closed())
  {
    // Global projections fall in [0, L): put each fresh robot on the anchor's lap, so s_j - s_a is near p_j - p_a.
    const double lap = track.length();
    for (int j = 0; j < robot_count; ++j)
    {
      if (!fresh[j] || j == anchor)
      {
        continue;
      }
      const double gap = (result.xi(j) - offsets(j, 0)) - (result.xi(anchor) - offsets(anchor, 0));
      result.xi(j) -= lap * std::round(gap / lap);
      (*followers)[j].resetTo(result.xi(j));
    }
  }
  Vector errors(3 * robot_count);
  errors.head(robot_count) = result.xi - offsets.col(0);
  errors.segment(robot_count, robot_count) = result.eta - offsets.col(1);
  errors.tail(robot_count) = result.theta_bar;
  result.h = H * errors;
  return result;
}

double formationArcLength(const Matrix& offsets, const PlatoonEvaluation& evaluation)
{
  return (evaluation.xi - offsets.col(0)).mean();
}

FormationState initialFormationState(const Design& design, const std::string& shape, double point_x, double point_y)
{
  FormationState state;
  state.shape = shape;
  state.segment = PathSegment{design.path_heading, point_x, point_y};
  if (design.scenario.track)
  {
    state.track = std::make_shared<const Track>(Track::build(*design.scenario.track));
  }
  return state;
}

Matrix slotOffsets(const Design& design, const FormationState& state)
{
  const Matrix& offsets = design.shapeOffsets(state.shape);
  if (state.slot_shift.size() == 0)
  {
    return offsets;
  }
  if (state.slot_shift.rows() != offsets.rows() || state.slot_shift.cols() != offsets.cols())
  {
    throw std::invalid_argument("slot_shift is " + std::to_string(state.slot_shift.rows()) + " x " +
                                std::to_string(state.slot_shift.cols()) + ", the shape's offsets " +
                                std::to_string(offsets.rows()) + " x " + std::to_string(offsets.cols()));
  }
  return offsets + state.slot_shift;
}

PlatoonEvaluation evaluateFormation(const Design& design, FormationState* state, const std::vector<Pose2D>& poses)
{
  const Matrix offsets = slotOffsets(design, *state);
  if (state->track)
  {
    return evaluatePlatoonOnTrack(design.H(), offsets, *state->track, poses, &state->arc_followers);
  }
  return evaluatePlatoon(design.H(), offsets, state->segment, poses);
}

TrackReference trackReference(const Design& design, const FormationState& state, const PlatoonEvaluation& evaluation)
{
  TrackReference reference;
  reference.arc_length = formationArcLength(slotOffsets(design, state), evaluation);
  reference.point = state.track->at(reference.arc_length);
  reference.mode = design.modeIndex(state.shape, reference.point.curvature);
  return reference;
}

TrackPoint trackSlot(const Track& track, double reference_arc_length, double along, double across)
{
  TrackPoint point = track.at(reference_arc_length + along);
  point.x -= across * std::sin(point.heading);
  point.y += across * std::cos(point.heading);
  return point;
}

std::vector<TrackPoint> sampleTrack(const Track& track, double spacing)
{
  const int count = std::max(2, static_cast<int>(std::ceil(track.length() / spacing)) + 1);
  std::vector<TrackPoint> points;
  points.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i)
  {
    points.push_back(track.at(track.length() * i / (count - 1)));
  }
  return points;
}

bool applyFormationEvent(const Design& design, const FormationEvent& event, const std::vector<Pose2D>& poses,
                         FormationState* state, EventJump* jump, std::string* error)
{
  if (event.has_heading && state->track)
  {
    *error = "a heading event has no meaning on a track (the track gives the heading)";
    return false;
  }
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
  const Matrix old_offsets = slotOffsets(design, *state);
  const PlatoonEvaluation before = evaluateFormation(design, state, poses);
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
  const PlatoonEvaluation after = evaluateFormation(design, &next, poses);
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
