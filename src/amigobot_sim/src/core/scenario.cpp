#include "amigobot_sim/scenario.h"

#include <cctype>
#include <cmath>
#include <set>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace amigobot_sim
{
bool isValidRobotName(const std::string& name)
{
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0])))
  {
    return false;
  }
  for (char c : name)
  {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
    {
      return false;
    }
  }
  return true;
}

std::vector<RobotSpec> makeRobotSpecs(const std::vector<std::string>& names,
                                      const std::vector<std::vector<double>>& poses)
{
  if (names.empty())
  {
    throw std::invalid_argument("robots: at least one robot name is required");
  }
  if (names.size() != poses.size())
  {
    throw std::invalid_argument("initial_poses: expected one [x, y, theta] per robot (" + std::to_string(names.size()) +
                                " robots, " + std::to_string(poses.size()) + " poses)");
  }
  std::set<std::string> seen;
  std::vector<RobotSpec> specs;
  for (size_t i = 0; i < names.size(); ++i)
  {
    if (!isValidRobotName(names[i]))
    {
      throw std::invalid_argument("robots[" + std::to_string(i) + "] = '" + names[i] +
                                  "' is not a valid name (a letter, then letters, digits or '_')");
    }
    if (!seen.insert(names[i]).second)
    {
      throw std::invalid_argument("robots: duplicate name '" + names[i] + "'");
    }
    const auto& p = poses[i];
    if (p.size() != 3 || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    {
      throw std::invalid_argument("initial_poses[" + std::to_string(i) + "] must be 3 finite numbers [x, y, theta]");
    }
    specs.push_back({names[i], {p[0], p[1], p[2]}});
  }
  return specs;
}

Scenario loadScenarioFile(const std::string& path, const MotionLimits& defaults)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    throw std::runtime_error("cannot read scenario file '" + path + "': " + e.what());
  }
  const std::string where = "scenario file '" + path + "': ";
  if (!root.IsMap())
  {
    throw std::runtime_error(where + "must be a YAML map (a formation spec)");
  }
  Scenario scenario;
  scenario.limits = defaults;
  std::vector<std::string> names;
  std::vector<std::vector<double>> poses;
  try
  {
    if (!root["robots"] || !root["robots"].IsSequence())
    {
      throw std::runtime_error("'robots' must be a list of names");
    }
    for (const auto& name : root["robots"])
    {
      names.push_back(name.as<std::string>());
    }
    const YAML::Node initial = root["scenario"] ? root["scenario"]["initial_poses"] : YAML::Node();
    if (!initial || !initial.IsSequence())
    {
      throw std::runtime_error("'scenario.initial_poses' must be a list of [x, y, theta], one per robot");
    }
    for (size_t i = 0; i < initial.size(); ++i)
    {
      if (!initial[i].IsSequence())
      {
        throw std::runtime_error("'scenario.initial_poses[" + std::to_string(i) + "]' must be [x, y, theta]");
      }
      poses.push_back(initial[i].as<std::vector<double>>());
    }
    if (const YAML::Node limits = root["limits"])
    {
      if (!limits.IsMap())
      {
        throw std::runtime_error("'limits' must be a map");
      }
      for (const auto& entry : limits)
      {
        const std::string key = entry.first.as<std::string>();
        const double value = entry.second.as<double>();
        if (!(value > 0.0) || !std::isfinite(value))
        {
          throw std::runtime_error("'limits." + key + "' must be a positive number");
        }
        if (key == "max_linear_speed")
        {
          scenario.limits.max_linear_speed = value;
        }
        else if (key == "max_angular_speed")
        {
          scenario.limits.max_angular_speed = value;
        }
        else if (key == "max_linear_acceleration")
        {
          scenario.limits.max_linear_acceleration = value;
        }
        else if (key == "max_angular_acceleration")
        {
          scenario.limits.max_angular_acceleration = value;
        }
        else
        {
          throw std::runtime_error("unknown key 'limits." + key +
                                   "' (expected max_linear_speed, max_angular_speed, max_linear_acceleration, "
                                   "max_angular_acceleration)");
        }
      }
    }
    scenario.robots = makeRobotSpecs(names, poses);
  }
  catch (const YAML::Exception& e)
  {
    throw std::runtime_error(where + e.what());
  }
  catch (const std::exception& e)
  {
    throw std::runtime_error(where + e.what());
  }
  return scenario;
}

}  // namespace amigobot_sim
