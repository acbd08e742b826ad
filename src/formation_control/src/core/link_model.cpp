#include "formation_control/link_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace formation_control
{
namespace
{
void checkNonNegative(std::ostringstream& out, const char* name, double value, const char* unit)
{
  if (!std::isfinite(value) || value < 0.0)
  {
    out << "link parameter " << name << " = " << value << " is invalid: must be a finite number >= 0 " << unit << "\n";
  }
}

void checkProbability(std::ostringstream& out, const char* name, double value)
{
  if (!std::isfinite(value) || value < 0.0 || value > 1.0)
  {
    out << "link parameter " << name << " = " << value << " is invalid: must be a probability in [0, 1]\n";
  }
}
}  // namespace

std::string findLinkParameterProblems(const LinkParameters& parameters)
{
  std::ostringstream out;
  checkNonNegative(out, "delay", parameters.delay, "[s]");
  checkNonNegative(out, "jitter", parameters.jitter, "[s]");
  checkProbability(out, "loss", parameters.loss);
  checkProbability(out, "reorder", parameters.reorder);
  checkNonNegative(out, "reorder_delay", parameters.reorder_delay, "[s]");
  for (std::size_t i = 0; i < parameters.outages.size(); ++i)
  {
    const LinkOutage& outage = parameters.outages[i];
    if (!std::isfinite(outage.start) || (!parameters.outages_absolute && outage.start < 0.0))
    {
      out << "link parameter outages[" << i << "] start = " << outage.start << " is invalid: must be a finite number"
          << (parameters.outages_absolute ? "" : " >= 0 (seconds after the first message)") << "\n";
    }
    if (!std::isfinite(outage.duration) || outage.duration <= 0.0)
    {
      out << "link parameter outages[" << i << "] duration = " << outage.duration
          << " is invalid: must be a finite number > 0 [s]\n";
    }
  }
  return out.str();
}

LinkModel::LinkModel(const LinkParameters& parameters) : parameters_(parameters), random_(parameters.seed)
{
  const std::string problems = findLinkParameterProblems(parameters);
  if (!problems.empty())
  {
    throw LinkParameterError(problems + "(docs/link_emulator.md)");
  }
  if (parameters_.outages_absolute)
  {
    have_origin_ = true;
    origin_ = 0.0;
  }
}

bool LinkModel::inOutage(double time) const
{
  if (!have_origin_)
  {
    return false;
  }
  const double since_origin = time - origin_;
  return std::any_of(parameters_.outages.begin(), parameters_.outages.end(), [&](const LinkOutage& outage) {
    return since_origin >= outage.start && since_origin < outage.start + outage.duration;
  });
}

LinkFate LinkModel::offer(double send_time)
{
  if (!have_origin_)
  {
    have_origin_ = true;
    origin_ = send_time;
  }
  // Every draw is made for every message, so one message's fate does not shift the next one's random numbers.
  const bool lost = uniform_(random_) < parameters_.loss;
  const double jitter = parameters_.jitter * normal_(random_);
  const bool held_back = uniform_(random_) < parameters_.reorder;
  ++counters_.offered;
  LinkFate fate;
  if (inOutage(send_time))
  {
    fate.outcome = LinkFate::Outcome::OUTAGE;
    ++counters_.outage;
    return fate;
  }
  if (lost)
  {
    fate.outcome = LinkFate::Outcome::LOST;
    ++counters_.lost;
    return fate;
  }
  double delay = std::max(0.0, parameters_.delay + jitter);
  if (held_back)
  {
    delay += parameters_.reorder_delay;
    fate.held_back = true;
    ++counters_.held_back;
  }
  fate.delivery_time = send_time + delay;
  ++counters_.delivered;
  return fate;
}

}  // namespace formation_control
