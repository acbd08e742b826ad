#include "formation_control/broadcast_tracker.h"

#include <algorithm>
#include <sstream>

namespace formation_control
{
BroadcastTracker::BroadcastTracker(const Design& design, double period, double timeout)
  : design_(design), period_(period), timeout_(timeout)
{}

BroadcastDecision BroadcastTracker::stop(const std::string& reason)
{
  running_ = false;
  BroadcastDecision decision;
  decision.action = BroadcastDecision::Action::STOP;
  decision.reason = reason;
  return decision;
}

BroadcastDecision BroadcastTracker::offer(const PlatoonBroadcast& broadcast, double now)
{
  if (broadcast.halt)
  {
    return stop("halted by the broadcaster: " + broadcast.halt_reason);
  }
  const std::string mismatch = findBroadcastMismatch(design_, broadcast);
  if (!mismatch.empty())
  {
    return stop("broadcast rejected: " + mismatch);
  }
  if (now - broadcast.stamp > timeout_)
  {
    std::ostringstream out;
    out << "broadcast stale: older than the timeout of " << timeout_ << " s";
    return stop(out.str());
  }
  BroadcastDecision decision;
  if (!running_)
  {
    decision.action = BroadcastDecision::Action::USE;
    decision.initialise = true;
    decision.dt = period_;
    running_ = true;
    last_ = broadcast;
    return decision;
  }
  // Serial-number arithmetic: the sequence may wrap past 2^32 (after 6.8 years at 20 Hz).
  const int32_t ahead = static_cast<int32_t>(broadcast.sequence - last_.sequence);
  if (ahead <= 0)
  {
    decision.reason = ahead == 0 ? "a duplicate of the last used broadcast" : "older than the last used broadcast";
    return decision;  // a broadcaster restarted from sequence 1 ends here too, until its robots time out
  }
  const double since = broadcast.stamp - last_.stamp;
  if (since <= 0.0)
  {
    decision.reason = "stamped no later than the last used broadcast";
    return decision;
  }
  const int32_t new_events = static_cast<int32_t>(broadcast.event_id - last_.event_id);
  if (new_events < 0)
  {
    std::ostringstream out;
    out << "broadcast rejected: event_id went back from " << last_.event_id << " to " << broadcast.event_id;
    return stop(out.str());
  }
  decision.action = BroadcastDecision::Action::USE;
  decision.state_jump = stateJumpBetween(design_, last_, broadcast);
  // The true time since the last used broadcast: the observer integrates what was held over it (a lost broadcast
  // makes it longer). It is bounded by the timeout: a broadcast older than that has stopped the robot above.
  decision.dt = since;
  decision.missed = static_cast<uint32_t>(ahead - 1);
  decision.new_events = static_cast<uint32_t>(new_events);
  last_ = broadcast;
  return decision;
}

bool StatusAnnouncer::shouldAnnounce(bool ok, const std::string& message, double now)
{
  const bool changed = !announced_any_ || ok != last_ok_ || message != last_message_;
  const bool heartbeat = ok && (now - last_time_ >= heartbeat_ || now < last_time_);
  if (!changed && !heartbeat)
  {
    return false;
  }
  announced_any_ = true;
  last_ok_ = ok;
  last_message_ = message;
  last_time_ = now;
  return true;
}

DesignSwitch::DesignSwitch(std::string robot, uint32_t version, std::vector<std::string> team,
                           std::optional<ReadOptions> options)
  : robot_(std::move(robot)), team_(std::move(team)), options_(std::move(options)), version_(version)
{}

std::string DesignSwitch::offer(uint32_t version, const std::vector<std::string>& robots,
                                const std::string& design_yaml)
{
  const std::string name = "design version " + std::to_string(version);
  if (version == 0 || (any_offer_ && version <= offered_version_) || (!any_offer_ && version <= version_))
  {
    return name + " refused: not newer than the newest one (" +
           std::to_string(any_offer_ ? offered_version_ : version_) + ")";
  }
  if (!team_.empty())
  {
    auto next = team_.begin();
    const std::string* misfit = nullptr;
    for (const std::string& robot : robots)
    {
      const auto it = std::find(next, team_.end(), robot);
      if (it == team_.end())
      {
        misfit = &robot;
        break;
      }
      next = it + 1;
    }
    if (misfit)
    {
      return name + " refused: robot '" + *misfit + "' is not in the team, or not in the team's order";
    }
  }
  const bool present = robot_.empty() || std::find(robots.begin(), robots.end(), robot_) != robots.end();
  std::shared_ptr<Design> design;
  if (present)
  {
    design = std::make_shared<Design>();
    std::string error;
    const ReadOptions options = options_ ? *options_ : robot_.empty() ? ReadOptions() : ReadOptions::robotOnly(robot_);
    if (!parseDesign(design_yaml, design.get(), &error, options))
    {
      return name + " refused: " + error;
    }
    if (design->robots != robots)
    {
      return name + " refused: its file's robots are not the update's robots";
    }
  }
  any_offer_ = true;
  offered_version_ = version;
  offered_robots_ = robots;
  offered_ = design;
  return "";
}

DesignSwitch::Step DesignSwitch::onBroadcast(uint32_t broadcast_version)
{
  Step step;
  step.version = broadcast_version;
  if (broadcast_version == version_)
  {
    step.kind = left_out_ ? Step::Kind::LEFT_OUT : Step::Kind::SAME;
    if (left_out_)
    {
      step.reason = "not in design version " + std::to_string(version_);
    }
    return step;
  }
  if (!any_offer_ || broadcast_version != offered_version_)
  {
    step.kind = Step::Kind::WAITING;
    step.reason = "the broadcast carries design version " + std::to_string(broadcast_version) +
                  ", not received here (running " + std::to_string(version_) + ")";
    return step;
  }
  version_ = broadcast_version;
  left_out_ = !offered_;
  if (left_out_)
  {
    step.kind = Step::Kind::LEFT_OUT;
    step.reason = "not in design version " + std::to_string(version_);
    return step;
  }
  step.kind = Step::Kind::SWITCH;
  step.design = offered_;
  return step;
}

}  // namespace formation_control
