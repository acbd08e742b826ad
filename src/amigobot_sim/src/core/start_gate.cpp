#include "amigobot_sim/start_gate.h"

#include <sstream>
#include <stdexcept>
#include <utility>

namespace amigobot_sim
{
std::vector<SubscriberRequirement> expandRequirements(const StartGateOptions& options,
                                                      const std::vector<std::string>& robots)
{
  std::vector<SubscriberRequirement> requirements;
  for (const std::string& robot : robots)
  {
    for (const auto& [topic, minimum] : options.robot_topics)
    {
      if (minimum > 0)
      {
        requirements.push_back({std::string(robot).append("/").append(topic), minimum});
      }
    }
  }
  for (const auto& [topic, count] : options.topics)
  {
    const int minimum = count.fixed + count.per_robot * static_cast<int>(robots.size());
    if (minimum > 0)
    {
      requirements.push_back({topic, minimum});
    }
  }
  return requirements;
}

std::string describeMissing(const std::vector<SubscriberRequirement>& requirements, const std::vector<int>& counts)
{
  if (counts.size() != requirements.size())
  {
    throw std::invalid_argument("describeMissing: one count per requirement");
  }
  std::ostringstream out;
  for (size_t k = 0; k < requirements.size(); ++k)
  {
    if (counts[k] < requirements[k].minimum)
    {
      out << (out.tellp() > 0 ? ", " : "") << requirements[k].topic << " " << counts[k] << " of "
          << requirements[k].minimum;
    }
  }
  return out.str();
}

StartGate::StartGate(std::vector<SubscriberRequirement> requirements, double timeout, double report_period)
  : requirements_(std::move(requirements))
  , timeout_(timeout)
  , report_period_(report_period)
  , next_report_(report_period)
{}

StartGate::Verdict StartGate::update(double elapsed, const std::vector<int>& counts, std::string& report)
{
  report.clear();
  const std::string missing = describeMissing(requirements_, counts);
  if (missing.empty())
  {
    return Verdict::START;
  }
  if (timeout_ > 0.0 && elapsed >= timeout_)
  {
    std::ostringstream out;
    out << "gave up after " << timeout_ << " s (start_timeout) waiting for subscribers: " << missing;
    report = out.str();
    return Verdict::GIVE_UP;
  }
  if (elapsed >= next_report_)
  {
    std::ostringstream out;
    out << "clock held at 0 for " << static_cast<int>(elapsed) << " s, waiting for subscribers: " << missing;
    report = out.str();
    while (next_report_ <= elapsed)
    {
      next_report_ += report_period_;
    }
  }
  return Verdict::WAIT;
}

}  // namespace amigobot_sim
