#include "amigobot_sim/sim_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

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
  if (command_model != "protocol" && command_model != "ideal")
  {
    out << "command_model = '" << command_model
        << "' is invalid: must be 'protocol' (as a driver and the robot's firmware execute cmd_vel) or 'ideal' "
           "(exactly)\n";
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
  if (sync && lockstep)
  {
    out << "sync = true is invalid with lockstep = true: choose one way of advancing time\n";
  }
  if (sync)
  {
    const double steps = sync_period / simulator.step;
    if (!(sync_period > 0.0) || !std::isfinite(sync_period) || std::abs(steps - std::round(steps)) > 1e-9 * steps)
    {
      out << "sync_period = " << sync_period
          << " is invalid: must be a positive whole number of steps (step = " << simulator.step << " s)\n";
    }
    if (!(sync_timeout > 0.0) || !std::isfinite(sync_timeout))
    {
      out << "sync_timeout = " << sync_timeout << " is invalid: must be > 0 s (wall time)\n";
    }
    if (sync_nodes.empty())
    {
      out << "sync_nodes = [] is invalid with sync = true: name the answer topics of the nodes in the loop (e.g. "
             "/platoon_broadcaster/sync, /{robot}/safety_layer/sync)\n";
    }
    for (const std::string& node : sync_nodes)
    {
      if (node.empty() || node.front() != '/')
      {
        out << "sync_nodes/'" << node << "' is invalid: must be a global topic name (starting with '/')\n";
      }
    }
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
  if (!(firmware_latency >= 0.0) || !std::isfinite(firmware_latency))
  {
    out << "firmware_latency = " << firmware_latency << " is invalid: must be >= 0 [s]\n";
  }
  for (const auto& [name, value] : {std::pair<const char*, double>{"firmware_trans_accel", firmware_trans_accel},
                                    {"firmware_rot_accel_deg", firmware_rot_accel_deg}})
  {
    if (!(value > 0.0) || !std::isfinite(value))
    {
      out << name << " = " << value << " is invalid: must be > 0\n";
    }
  }
  SimOptions derived = *this;
  const SimOptions defaults;
  derived.firmware_latency = defaults.firmware_latency;  // judged above, by their parameter names
  derived.firmware_trans_accel = defaults.firmware_trans_accel;
  derived.firmware_rot_accel_deg = defaults.firmware_rot_accel_deg;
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
  CommandModel& model = simulator.command_model;
  model.protocol = command_model == "protocol";
  model.resolution.carry = command_carry;
  model.latency = firmware_latency;
  model.trans_accel = firmware_trans_accel;
  model.rot_accel = firmware_rot_accel_deg * DEG;
}

uint64_t SimOptions::publishEvery() const
{
  return std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / (publish_rate * simulator.step))));
}

uint64_t SimOptions::stepsPerPeriod() const
{
  return std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(sync_period / simulator.step)));
}

std::vector<std::string> SimOptions::expandSyncNodes(const std::vector<std::string>& robots) const
{
  std::vector<std::string> topics;
  auto add = [&topics](const std::string& topic) {
    if (std::find(topics.begin(), topics.end(), topic) == topics.end())
    {
      topics.push_back(topic);
    }
  };
  const std::string placeholder = "{robot}";
  for (const std::string& node : sync_nodes)
  {
    const auto at = node.find(placeholder);
    if (at == std::string::npos)
    {
      add(node);
      continue;
    }
    for (const std::string& robot : robots)
    {
      add(node.substr(0, at) + robot + node.substr(at + placeholder.size()));
    }
  }
  return topics;
}

uint64_t SimOptions::diagnosticsEvery() const
{
  return std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / simulator.step)));
}

}  // namespace amigobot_sim
