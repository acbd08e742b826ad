// The supervisor's rules (supervisor.h, README.md "Supervisor rules").
#include <formation_supervisor/supervisor.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

namespace formation_supervisor
{
namespace
{
std::string seconds(double value)
{
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g", value);
  return text;
}

bool positiveFinite(double value)
{
  return std::isfinite(value) && value > 0.0;
}

}  // namespace

const char* toString(LossCause cause)
{
  switch (cause)
  {
    case LossCause::NONE:
      return "none";
    case LossCause::POSE_STALE:
      return "pose_stale";
    case LossCause::HEARTBEAT_STOPPED:
      return "heartbeat_stopped";
    case LossCause::LINK_LOST:
      return "link_lost";
    case LossCause::REMOVED_BY_HAND:
      return "removed_by_hand";
  }
  return "?";
}

const char* toString(EventKind kind)
{
  return kind == EventKind::LOST ? "lost" : "rejoined";
}

Supervisor::Supervisor(std::vector<std::string> team, double start_time, SupervisorConfig config)
  : team_(std::move(team)), config_(config), active_(team_)
{
  if (team_.empty())
  {
    throw std::invalid_argument("formation_supervisor: the team has no robot");
  }
  for (size_t i = 0; i < team_.size(); ++i)
  {
    if (std::find(team_.begin(), team_.begin() + static_cast<std::ptrdiff_t>(i), team_[i]) !=
        team_.begin() + static_cast<std::ptrdiff_t>(i))
    {
      throw std::invalid_argument("formation_supervisor: robot '" + team_[i] + "' is named twice in the team");
    }
  }
  if (!positiveFinite(config_.loss_timeout) || !positiveFinite(config_.heartbeat_timeout) ||
      !(std::isfinite(config_.rejoin_after) && config_.rejoin_after >= 0.0) ||
      !positiveFinite(config_.rejoin_max_gap) || !std::isfinite(start_time))
  {
    throw std::invalid_argument(
        "formation_supervisor: loss_timeout, heartbeat_timeout and rejoin_max_gap must be finite and > 0, "
        "rejoin_after finite and >= 0, the start time finite");
  }
  RobotState initial;
  initial.last_pose = initial.pose_since = start_time;
  initial.last_heartbeat = initial.heartbeat_since = start_time;
  initial.link_since = start_time;
  robots_.assign(team_.size(), initial);
}

int Supervisor::indexOf(const std::string& robot) const
{
  const auto it = std::find(team_.begin(), team_.end(), robot);
  return it == team_.end() ? -1 : static_cast<int>(it - team_.begin());
}

bool Supervisor::notePose(const std::string& robot, double stamp)
{
  const int i = indexOf(robot);
  if (i < 0 || !std::isfinite(stamp))
  {
    return false;
  }
  RobotState& s = robots_[i];
  if (stamp > s.last_pose)
  {
    if (stamp - s.last_pose > config_.rejoin_max_gap)
    {
      s.pose_since = stamp;  // the run of poses broke: continuity starts again here
    }
    s.last_pose = stamp;
  }
  return true;
}

bool Supervisor::noteHeartbeat(const std::string& robot, double stamp)
{
  const int i = indexOf(robot);
  if (i < 0 || !std::isfinite(stamp))
  {
    return false;
  }
  RobotState& s = robots_[i];
  if (stamp > s.last_heartbeat)
  {
    if (stamp - s.last_heartbeat > config_.rejoin_max_gap)
    {
      s.heartbeat_since = stamp;
    }
    s.last_heartbeat = stamp;
  }
  return true;
}

bool Supervisor::noteLink(const std::string& robot, bool connected, double stamp)
{
  const int i = indexOf(robot);
  if (i < 0 || !std::isfinite(stamp))
  {
    return false;
  }
  RobotState& s = robots_[i];
  if (connected && !s.connected)
  {
    s.link_since = stamp;
  }
  s.connected = connected;
  return true;
}

bool Supervisor::requestRemove(const std::string& robot, std::string* error)
{
  const int i = indexOf(robot);
  if (i < 0)
  {
    if (error)
    {
      *error = "unknown robot '" + robot + "'";
    }
    return false;
  }
  robots_[i].removed_by_hand = true;
  robots_[i].added_by_hand = false;
  return true;
}

bool Supervisor::requestAdd(const std::string& robot, std::string* error)
{
  const int i = indexOf(robot);
  if (i < 0)
  {
    if (error)
    {
      *error = "unknown robot '" + robot + "'";
    }
    return false;
  }
  if (robots_[i].removed_by_hand)
  {
    robots_[i].removed_by_hand = false;
    robots_[i].added_by_hand = true;
  }
  return true;
}

LossCause Supervisor::unhealthy(const RobotState& s, double now, std::string* why) const
{
  if (!s.connected)
  {
    *why = "its driver reports the connection lost";
    return LossCause::LINK_LOST;
  }
  const double pose_age = now - s.last_pose;
  if (pose_age > config_.loss_timeout)
  {
    *why = "pose stale for " + seconds(pose_age) + " s (loss_timeout " + seconds(config_.loss_timeout) + " s)";
    return LossCause::POSE_STALE;
  }
  const double heartbeat_age = now - s.last_heartbeat;
  if (config_.monitor_heartbeat && heartbeat_age > config_.heartbeat_timeout)
  {
    *why = "controller heartbeat stopped " + seconds(heartbeat_age) + " s ago (heartbeat_timeout " +
           seconds(config_.heartbeat_timeout) + " s)";
    return LossCause::HEARTBEAT_STOPPED;
  }
  return LossCause::NONE;
}

double Supervisor::seenSince(const RobotState& s, double now) const
{
  const double never = std::numeric_limits<double>::infinity();
  if (!s.connected || now - s.last_pose > config_.rejoin_max_gap)
  {
    return never;
  }
  double since = std::max(s.pose_since, s.link_since);
  if (config_.monitor_heartbeat)
  {
    if (now - s.last_heartbeat > config_.rejoin_max_gap)
    {
      return never;
    }
    since = std::max(since, s.heartbeat_since);
  }
  return since;
}

Decision Supervisor::update(double now, const Observations& observations)
{
  for (const auto& p : observations.poses)
  {
    notePose(p.robot, p.time);
  }
  for (const auto& h : observations.heartbeats)
  {
    noteHeartbeat(h.robot, h.time);
  }
  for (const auto& l : observations.links)
  {
    noteLink(l.robot, l.connected, l.time);
  }
  for (const auto& r : observations.remove_requests)
  {
    requestRemove(r);
  }
  for (const auto& a : observations.add_requests)
  {
    requestAdd(a);
  }
  return update(now);
}

Decision Supervisor::update(double now)
{
  Decision d;
  for (size_t i = 0; i < team_.size(); ++i)
  {
    RobotState& s = robots_[i];
    const std::string& name = team_[i];
    std::string why;
    const LossCause cause = unhealthy(s, now, &why);
    if (!s.lost)
    {
      if (s.removed_by_hand || cause != LossCause::NONE)
      {
        s.lost = true;
        s.cause = s.removed_by_hand ? LossCause::REMOVED_BY_HAND : cause;
        d.events.push_back({now, EventKind::LOST, name, s.cause,
                            name + " lost: " + (s.removed_by_hand ? std::string("removed by hand") : why)});
      }
    }
    else if (!s.removed_by_hand && cause == LossCause::NONE)
    {
      const double seen_for = now - seenSince(s, now);
      if (s.added_by_hand || seen_for >= config_.rejoin_after)
      {
        s.lost = false;
        d.events.push_back({now, EventKind::REJOINED, name,
                            s.added_by_hand ? LossCause::REMOVED_BY_HAND : LossCause::NONE,
                            name + " rejoined: " +
                                (s.added_by_hand ? std::string("added by hand") :
                                                   "seen continuously for " + seconds(seen_for) + " s (rejoin_after " +
                                                       seconds(config_.rejoin_after) + " s)")});
        s.cause = LossCause::NONE;
      }
    }
    s.added_by_hand = false;
    if (!s.lost)
    {
      d.wanted.push_back(name);
    }
  }
  if (failed_robots_ && *failed_robots_ != d.wanted)
  {
    failed_robots_.reset();  // the wanted set moved on: a new attempt is allowed
  }
  const bool enough = static_cast<int>(d.wanted.size()) >= std::max(1, config_.min_robots);
  d.halt = !enough;
  if (!in_flight_ && enough && d.wanted != active_ && !(failed_robots_ && *failed_robots_ == d.wanted))
  {
    in_flight_ = true;
    in_flight_robots_ = d.wanted;
    d.redesign = true;
    d.redesign_robots = d.wanted;
  }
  d.in_flight = in_flight_;
  d.pending = in_flight_ && d.wanted != in_flight_robots_;
  d.active = active_;
  d.active_version = active_version_;
  return d;
}

void Supervisor::redesignFinished(bool ok, int version)
{
  if (!in_flight_)
  {
    return;
  }
  in_flight_ = false;
  if (ok)
  {
    active_ = in_flight_robots_;
    active_version_ = version;
    failed_robots_.reset();
  }
  else
  {
    failed_robots_ = in_flight_robots_;
  }
  in_flight_robots_.clear();
}

bool Supervisor::isLost(const std::string& robot) const
{
  const int i = indexOf(robot);
  return i >= 0 && robots_[i].lost;
}

LossCause Supervisor::lossCause(const std::string& robot) const
{
  const int i = indexOf(robot);
  return i >= 0 && robots_[i].lost ? robots_[i].cause : LossCause::NONE;
}

}  // namespace formation_supervisor
