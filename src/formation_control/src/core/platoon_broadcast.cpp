#include "formation_control/platoon_broadcast.h"

#include "formation_control/observer_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace formation_control
{
namespace
{
std::string joined(const std::vector<std::string>& names)
{
  std::string out;
  for (const auto& name : names)
  {
    out += (out.empty() ? "" : ", ") + name;
  }
  return out;
}

std::string sizeMismatch(const std::string& field, std::size_t size, int expected, const std::string& of)
{
  std::ostringstream out;
  out << field << " has " << size << " entries, the design has " << expected << " " << of;
  return out.str();
}

template <class Values>
std::string firstNonFinite(const std::string& field, const Values& values)
{
  for (std::size_t j = 0; j < values.size(); ++j)
  {
    if (!std::isfinite(values[j]))
    {
      std::ostringstream out;
      out << "a NaN/Inf value: " << field << "[" << j << "] = " << values[j];
      return out.str();
    }
  }
  return "";
}

Vector toVector(const std::vector<double>& values)
{
  return Vector::Map(values.data(), static_cast<Eigen::Index>(values.size()));
}
}  // namespace

std::string findBroadcastMismatch(const Design& design, const PlatoonBroadcast& broadcast)
{
  const int robot_count = design.robotCount();
  const int function_count = design.functionCount();
  if (static_cast<int>(broadcast.robots.size()) != robot_count)
  {
    return "robots lists " + std::to_string(broadcast.robots.size()) + " robots (" + joined(broadcast.robots) +
           "), the design has " + std::to_string(robot_count) + " (" + joined(design.robots) + ")";
  }
  for (int j = 0; j < robot_count; ++j)
  {
    const std::string& name = broadcast.robots[j];
    if (name == design.robots[j])
    {
      continue;
    }
    if (design.robotIndex(name) >= 0)
    {
      return "robots is in another order (" + joined(broadcast.robots) + ") than the design (" + joined(design.robots) +
             ")";
    }
    return "robots names '" + name + "', which is not in the design (" + joined(design.robots) + ")";
  }
  const std::pair<const char*, std::size_t> per_robot[] = {{"theta_bar", broadcast.theta_bar.size()},
                                                           {"wrap_theta_bar", broadcast.wrap_theta_bar.size()},
                                                           {"wrap_turns", broadcast.wrap_turns.size()}};
  for (const auto& field : per_robot)
  {
    if (static_cast<int>(field.second) != robot_count)
    {
      return sizeMismatch(field.first, field.second, robot_count, "robots");
    }
  }
  const std::pair<const char*, std::size_t> per_function[] = {
      {"h", broadcast.h.size()},
      {"wrap_h", broadcast.wrap_h.size()},
      {"event_jump_h", broadcast.event_jump_h.size()},
      {"event_jump_h_total", broadcast.event_jump_h_total.size()}};
  for (const auto& field : per_function)
  {
    if (static_cast<int>(field.second) != function_count)
    {
      return sizeMismatch(field.first, field.second, function_count, "functions");
    }
  }
  if (!design.hasShape(broadcast.shape))
  {
    return "shape '" + broadcast.shape + "' is not in the design";
  }
  const bool design_on_track = design.scenario.track.has_value();
  if (broadcast.on_track != design_on_track)
  {
    return std::string("on_track is ") + (broadcast.on_track ? "true" : "false") + " but the design " +
           (design_on_track ? "has" : "has no") + " track";
  }
  if (broadcast.track_curvature.size() != (broadcast.on_track ? static_cast<std::size_t>(robot_count) : 0U))
  {
    return sizeMismatch("track_curvature", broadcast.track_curvature.size(), broadcast.on_track ? robot_count : 0,
                        broadcast.on_track ? "robots (on a track)" : "(none on a straight path)");
  }
  if (static_cast<int>(broadcast.mode) >= design.modeCount())
  {
    return "mode " + std::to_string(broadcast.mode) + " is not in the design (it has " +
           std::to_string(design.modeCount()) + ")";
  }
  if (broadcast.mode > 0 && design.track_modes[broadcast.mode - 1].shape != broadcast.shape)
  {
    return "mode " + std::to_string(broadcast.mode) + " is for shape '" + design.track_modes[broadcast.mode - 1].shape +
           "', not '" + broadcast.shape + "'";
  }
  const std::vector<double> scalars{
      broadcast.stamp,        broadcast.path_heading,         broadcast.path_point_x,
      broadcast.path_point_y, broadcast.event_heading_change, broadcast.event_heading_change_total,
      broadcast.curvature,    broadcast.reference_arc_length};
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"theta_bar", &broadcast.theta_bar},
      {"h", &broadcast.h},
      {"wrap_theta_bar", &broadcast.wrap_theta_bar},
      {"wrap_h", &broadcast.wrap_h},
      {"event_jump_h", &broadcast.event_jump_h},
      {"event_jump_h_total", &broadcast.event_jump_h_total},
      {"track_curvature", &broadcast.track_curvature},
      {"(stamp, path_heading, path_point x, y, event_heading_change, event_heading_change_total, curvature, "
       "reference_arc_length)",
       &scalars}};
  for (const auto& field : arrays)
  {
    std::string problem = firstNonFinite(field.first, *field.second);
    if (!problem.empty())
    {
      return problem;
    }
  }
  return "";
}

Vector stateJumpBetween(const Design& design, const PlatoonBroadcast& from, const PlatoonBroadcast& to)
{
  const int robot_count = design.robotCount();
  Vector wraps(robot_count);
  for (int j = 0; j < robot_count; ++j)
  {
    // int64: the difference of two int32 counters cannot overflow.
    wraps(j) = 2.0 * M_PI * static_cast<double>(static_cast<int64_t>(to.wrap_turns[j]) - from.wrap_turns[j]);
  }
  Vector jump(robot_count + design.functionCount());
  // An event moves every theta_bar by -(b_after - b_before); the 2 pi it may add is in the wraps.
  jump.head(robot_count) = wraps.array() - (to.event_heading_change_total - from.event_heading_change_total);
  jump.tail(design.functionCount()) =
      design.H().rightCols(robot_count) * wraps + (toVector(to.event_jump_h_total) - toVector(from.event_jump_h_total));
  return jump;
}

Vector platoonState(const PlatoonBroadcast& broadcast)
{
  Vector s(broadcast.theta_bar.size() + broadcast.h.size());
  s << toVector(broadcast.theta_bar), toVector(broadcast.h);
  return s;
}

Vector observerMeasurement(const PlatoonBroadcast& broadcast, int robot_index, double own_theta_bar)
{
  Vector y(1 + broadcast.h.size());
  const double branch = broadcast.theta_bar[robot_index];
  y(0) = branch + wrapAngle(own_theta_bar - branch);
  y.tail(broadcast.h.size()) = toVector(broadcast.h);
  return y;
}

PlatoonBroadcastEncoder::PlatoonBroadcastEncoder(const Design& design, const FormationState& initial)
  : design_(design), state_(initial)
{
  if (!design_.hasShape(state_.shape))
  {
    throw std::invalid_argument("PlatoonBroadcastEncoder: unknown initial shape '" + state_.shape + "'");
  }
}

void PlatoonBroadcastEncoder::switchDesign(const Design& design, uint32_t version)
{
  if (!design.hasShape(state_.shape))
  {
    throw std::invalid_argument("design version " + std::to_string(version) + " has no shape '" + state_.shape +
                                "' (the active shape)");
  }
  for (const auto& command : pending_)
  {
    if (!command.second.shape.empty() && !design.hasShape(command.second.shape))
    {
      throw std::invalid_argument("design version " + std::to_string(version) + " has no shape '" +
                                  command.second.shape + "' (of a queued formation command)");
    }
  }
  if (static_cast<bool>(design.scenario.track) != static_cast<bool>(state_.track))
  {
    throw std::invalid_argument("design version " + std::to_string(version) +
                                (state_.track ? " has no track, the formation drives on one" :
                                                " has a track, the formation drives on a straight path"));
  }
  // A robot's arc length carries its laps: keep it; a robot new to the formation starts fresh (put on the others'
  // lap at its first evaluation). A robot that stays keeps the slot it has (its shift is the old slot minus the new
  // one); a new one is placed where it is at the first broadcast.
  const int robot_count = design.robotCount();
  std::vector<ArcLengthFollower> followers(static_cast<std::size_t>(robot_count));
  const Matrix old_slots = slotOffsets(design_, state_);
  const Matrix& new_slots = design.shapeOffsets(state_.shape);
  Matrix shift = Matrix::Zero(robot_count, 2);
  std::vector<int> joiners;
  for (int j = 0; j < robot_count; ++j)
  {
    const int old_index = design_.robotIndex(design.robots[static_cast<std::size_t>(j)]);
    if (old_index < 0)
    {
      joiners.push_back(j);
      continue;
    }
    if (static_cast<std::size_t>(old_index) < state_.arc_followers.size())
    {
      followers[static_cast<std::size_t>(j)] = state_.arc_followers[static_cast<std::size_t>(old_index)];
    }
    shift.row(j) = old_slots.row(old_index) - new_slots.row(j);
  }
  state_.arc_followers = std::move(followers);
  state_.slot_shift = shift;
  joiners_ = joiners.size() < static_cast<std::size_t>(robot_count) ? joiners : std::vector<int>();
  design_ = design;
  design_version_ = version;
  counters_restart_ = true;
}

void PlatoonBroadcastEncoder::setJoinSpeeds(double along, double across)
{
  if (!(along > 0.0) || !(across > 0.0) || !std::isfinite(along) || !std::isfinite(across))
  {
    throw std::invalid_argument("join speeds must be finite and > 0 [m/s], got " + std::to_string(along) + " and " +
                                std::to_string(across));
  }
  join_speed_along_ = along;
  join_speed_across_ = across;
}

void PlatoonBroadcastEncoder::placeJoiners(const std::vector<Pose2D>& poses)
{
  const PlatoonEvaluation current = evaluateFormation(design_, &state_, poses);
  const Matrix slots = slotOffsets(design_, state_);
  double along = 0.0, across = 0.0;
  int staying = 0;
  for (int j = 0; j < design_.robotCount(); ++j)
  {
    if (std::find(joiners_.begin(), joiners_.end(), j) == joiners_.end())
    {
      along += current.xi(j) - slots(j, 0);
      across += current.eta(j) - slots(j, 1);
      ++staying;
    }
  }
  along /= staying;
  across /= staying;
  for (const int j : joiners_)
  {
    state_.slot_shift(j, 0) = current.xi(j) - along - design_.shapeOffsets(state_.shape)(j, 0);
    state_.slot_shift(j, 1) = current.eta(j) - across - design_.shapeOffsets(state_.shape)(j, 1);
  }
  joiners_.clear();
}

Vector PlatoonBroadcastEncoder::rampSlotShift(const std::vector<Pose2D>& poses, double dt)
{
  const Vector before = evaluateFormation(design_, &state_, poses).h;
  bool any_left = false;
  for (int j = 0; j < state_.slot_shift.rows(); ++j)
  {
    const double along = std::abs(state_.slot_shift(j, 0)), across = std::abs(state_.slot_shift(j, 1));
    // Both components reach zero together: a straight line to the slot in the path frame, at the join speeds.
    const double time_left = std::max(along / join_speed_along_, across / join_speed_across_);
    if (time_left <= dt)
    {
      state_.slot_shift.row(j).setZero();
      continue;
    }
    state_.slot_shift.row(j) *= 1.0 - dt / time_left;
    any_left = true;
  }
  Vector jump = evaluateFormation(design_, &state_, poses).h - before;
  if (!any_left)
  {
    state_.slot_shift.resize(0, 0);
  }
  return jump;
}

bool PlatoonBroadcastEncoder::queueCommand(uint32_t command_id, const FormationEvent& event)
{
  if (any_command_ && command_id <= last_command_id_)
  {
    return false;
  }
  pending_.emplace_back(command_id, event);
  last_command_id_ = command_id;
  any_command_ = true;
  return true;
}

PlatoonBroadcast PlatoonBroadcastEncoder::encode(double stamp, const std::vector<Pose2D>& poses,
                                                 std::vector<CommandOutcome>* outcomes)
{
  const int robot_count = design_.robotCount();
  const int function_count = design_.functionCount();
  if (outcomes)
  {
    outcomes->clear();
  }
  // A new design's joiners are placed where they are; later broadcasts ramp the slot shifts to zero, each step a
  // known jump of h.
  Vector ramp_jump = Vector::Zero(function_count);
  if (counters_restart_ && !joiners_.empty())
  {
    placeJoiners(poses);
  }
  else if (state_.slot_shift.size() > 0 && any_broadcast_)
  {
    ramp_jump = rampSlotShift(poses, std::max(0.0, stamp - last_.stamp));
  }
  const FormationState start = state_;
  const PlatoonEvaluation before = evaluateFormation(design_, &state_, poses);
  int applied = 0;
  while (!pending_.empty())
  {
    const auto [command_id, event] = pending_.front();
    pending_.pop_front();
    CommandOutcome outcome;
    outcome.command_id = command_id;
    const bool same_shape = event.shape.empty() || event.shape == state_.shape;
    const bool same_heading = !event.has_heading || event.heading == state_.segment.heading;
    EventJump jump;
    if (same_shape && same_heading)
    {
      // e.g. the schedule's first entry names the initial shape
      outcome.kind = CommandOutcome::Kind::UNCHANGED;
      outcome.message = "changes nothing";
    }
    else if (!applyFormationEvent(design_, event, poses, &state_, &jump, &outcome.message))
    {
      outcome.kind = CommandOutcome::Kind::REJECTED;
    }
    else
    {
      ++applied;
      std::ostringstream out;
      out << "shape '" << state_.shape << "', heading " << state_.segment.heading << " rad through ("
          << state_.segment.point_x << ", " << state_.segment.point_y << ")";
      outcome.message = out.str();
    }
    if (outcomes)
    {
      outcomes->push_back(outcome);
    }
  }
  // Several commands in one period are one event.
  state_.event_id = start.event_id + (applied > 0 ? 1 : 0);
  // Without an event the formation state is unchanged: the same poses give the same evaluation.
  const PlatoonEvaluation now = applied > 0 ? evaluateFormation(design_, &state_, poses) : before;

  PlatoonBroadcast msg = last_;
  if (!any_broadcast_ || counters_restart_)
  {
    msg.wrap_turns.assign(robot_count, 0);
    msg.event_jump_h.assign(function_count, 0.0);
    msg.event_jump_h_total.assign(function_count, 0.0);
    msg.event_heading_change_total = 0.0;
    if (!any_broadcast_)
    {
      msg.event_stamp = stamp;
    }
  }
  msg.event = applied > 0;
  const Matrix theta_columns = design_.H().rightCols(robot_count);
  if (msg.event)
  {
    const double heading_change = wrapAngle(state_.segment.heading - start.segment.heading);
    const Vector h_jump = now.h - before.h;
    // The 2 pi wraps the event itself causes in theta_bar (same poses) are counted in wrap_turns below, with the
    // motion's: keep their share of h out of the event total so that they count once.
    Vector event_wraps(robot_count);
    for (int j = 0; j < robot_count; ++j)
    {
      const double change = now.theta_bar(j) - before.theta_bar(j) + heading_change;
      event_wraps(j) = 2.0 * M_PI * std::round(change / (2.0 * M_PI));
    }
    const Vector h_jump_net = h_jump - theta_columns * event_wraps;
    msg.event_jump_h.assign(h_jump.data(), h_jump.data() + function_count);
    msg.event_heading_change = heading_change;
    for (int j = 0; j < function_count; ++j)
    {
      msg.event_jump_h_total[j] += h_jump_net(j);
    }
    msg.event_heading_change_total += heading_change;
    msg.event_stamp = stamp;
  }
  for (int j = 0; j < function_count; ++j)
  {
    msg.event_jump_h_total[j] += ramp_jump(j);  // not an event: the slot ramp's known jump
  }
  // Wraps of theta_bar to (-pi, pi] since the previous broadcast, net of the event's heading change.
  Vector wraps = Vector::Zero(robot_count);
  if (any_broadcast_ && !counters_restart_)  // a new design's robots are not the last broadcast's
  {
    const double expected = msg.event ? -msg.event_heading_change : 0.0;
    for (int j = 0; j < robot_count; ++j)
    {
      const double change = now.theta_bar(j) - last_.theta_bar[j] - expected;
      const long turns = std::lround((change - wrapAngle(change)) / (2.0 * M_PI));
      msg.wrap_turns[j] += static_cast<int32_t>(turns);
      wraps(j) = 2.0 * M_PI * static_cast<double>(turns);
    }
  }
  const Vector wrap_h = theta_columns * wraps;
  msg.wrap_theta_bar.assign(wraps.data(), wraps.data() + robot_count);
  msg.wrap_h.assign(wrap_h.data(), wrap_h.data() + function_count);
  msg.sequence = any_broadcast_ ? last_.sequence + 1 : 1;
  msg.stamp = stamp;
  msg.shape = state_.shape;
  msg.path_heading = state_.segment.heading;
  msg.path_point_x = state_.segment.point_x;
  msg.path_point_y = state_.segment.point_y;
  msg.on_track = state_.track != nullptr;
  if (msg.on_track)
  {
    // The path is the track's tangent at the formation's reference point; the mode follows its curvature.
    const TrackReference reference = trackReference(design_, state_, now);
    msg.path_heading = wrapAngle(reference.point.heading);
    msg.path_point_x = reference.point.x;
    msg.path_point_y = reference.point.y;
    msg.curvature = reference.point.curvature;
    msg.reference_arc_length = reference.arc_length;
    msg.mode = reference.mode < 0 ? 0U : static_cast<uint32_t>(reference.mode);
    // What each robot feeds forward in its lane (the centralised baseline uses it; every observer controller
    // computes its own from its own projection).
    msg.track_curvature.resize(robot_count);
    const Matrix& offsets = design_.shapeOffsets(state_.shape);
    for (int j = 0; j < robot_count; ++j)
    {
      msg.track_curvature[j] =
          laneCurvature(*state_.track, design_.limits, design_.nominal_speed, now.xi(j), offsets(j, 1));
    }
    if (reference.mode < 0)
    {
      throw std::logic_error("the design has no mode for shape '" + state_.shape + "' at curvature " +
                             std::to_string(reference.point.curvature) + " 1/m");
    }
  }
  msg.robots = design_.robots;
  msg.theta_bar.assign(now.theta_bar.data(), now.theta_bar.data() + robot_count);
  msg.h.assign(now.h.data(), now.h.data() + function_count);
  msg.event_id = static_cast<uint32_t>(state_.event_id);
  msg.halt = false;
  msg.halt_reason.clear();
  msg.design_version = design_version_;
  last_ = msg;
  any_broadcast_ = true;
  counters_restart_ = false;
  return msg;
}

}  // namespace formation_control
