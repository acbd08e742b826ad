#include "amigobot_sim/sim_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace amigobot_sim
{
namespace
{
constexpr double DEG = M_PI / 180.0;
}

std::string SimOptions::validate() const
{
  std::ostringstream out;
  if (!(rate_factor >= 0.0) || !std::isfinite(rate_factor))
  {
    out << "rate_factor = " << rate_factor << " is invalid: must be >= 0 (1 = real time, 0 = as fast as possible)\n";
  }
  if (!(publish_rate > 0.0) || !std::isfinite(publish_rate))
  {
    out << "publish_rate = " << publish_rate << " is invalid: must be > 0 (Hz of simulated time)\n";
  }
  if (!(seed >= 0.0) || seed != std::floor(seed) || !(seed < 1.8e19))
  {
    out << "seed = " << seed << " is invalid: must be an integer >= 0\n";
  }
  if (map_frame.empty())
  {
    out << "map_frame = '' is invalid: must not be empty\n";
  }
  if (start.start_paused && lockstep)
  {
    out << "start_paused = true is invalid with lockstep = true: in lock-step mode the ~step caller decides when "
           "time starts\n";
  }
  if (!(start.start_timeout >= 0.0) || !std::isfinite(start.start_timeout))
  {
    out << "start_timeout = " << start.start_timeout << " is invalid: must be >= 0 s (0 = wait forever)\n";
  }
  for (const auto& [topic, minimum] : start.robot_topics)
  {
    if (topic.empty() || topic.front() == '/' || topic.front() == '~')
    {
      out << "wait_for_robot_subscribers/'" << topic
          << "' is invalid: must be a topic relative to the robot's namespace (e.g. odom)\n";
    }
    if (minimum < 0)
    {
      out << "wait_for_robot_subscribers/" << topic << " = " << minimum << " is invalid: must be >= 0\n";
    }
  }
  for (const auto& [topic, count] : start.topics)
  {
    if (topic.empty() || topic.front() == '~')
    {
      out << "wait_for_subscribers/'" << topic << "' is invalid: must be a topic name (private names are not)\n";
    }
    if (count.fixed < 0 || count.per_robot < 0)
    {
      out << "wait_for_subscribers/" << topic << " = {fixed: " << count.fixed << ", per_robot: " << count.per_robot
          << "} is invalid: counts must be >= 0\n";
    }
  }
  if (start.start_paused && expandRequirements(start, {"robot"}).empty())
  {
    out << "start_paused = true is invalid without wait_for_subscribers or wait_for_robot_subscribers: nothing "
           "would be waited for\n";
  }
  SimOptions derived = *this;
  derived.applyDerived();
  try
  {
    amigobot_sim::validate(derived.simulator);
  }
  catch (const std::exception& e)
  {
    out << e.what() << "\n";
  }
  return out.str();
}

void SimOptions::applyDerived()
{
  simulator.seed = seed >= 0.0 && seed < 1.8e19 ? static_cast<uint64_t>(seed) : 0;
  simulator.sonar.beam_width = sonar_beam_width_deg * DEG;
  simulator.sonar.ray_spacing = sonar_ray_spacing_deg * DEG;
}

uint64_t SimOptions::publishEvery() const
{
  return std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / (publish_rate * simulator.step))));
}

uint64_t SimOptions::diagnosticsEvery() const
{
  return std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / simulator.step)));
}

}  // namespace amigobot_sim
