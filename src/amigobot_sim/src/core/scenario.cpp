#include "amigobot_sim/scenario.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>

#include <formation_design/design_file.h>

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
  // The one reader of what specs and designs share (formation_design); the simulator needs poses.
  const formation_design::FormationBasics basics = formation_design::loadFormationBasics(path, defaults);
  const std::string where = "scenario file '" + path + "': ";
  if (basics.scenario.initial_poses.empty())
  {
    throw std::runtime_error(where + "'scenario.initial_poses' must be a list of [x, y, theta], one per robot " +
                             "(docs/spec_format.md)");
  }
  std::vector<std::vector<double>> poses;
  for (const auto& pose : basics.scenario.initial_poses)
  {
    poses.push_back({pose.x, pose.y, pose.theta});
  }
  Scenario scenario;
  scenario.limits = basics.limits;
  try
  {
    scenario.robots = makeRobotSpecs(basics.robots, poses);
  }
  catch (const std::invalid_argument& e)
  {
    throw std::runtime_error(where + e.what());
  }
  scenario.world = basics.scenario.world;
  return scenario;
}

namespace
{
bool isBareWorldName(const std::string& world)
{
  const std::string extension = ".yaml";
  const bool has_extension = world.size() >= extension.size() &&
                             world.compare(world.size() - extension.size(), extension.size(), extension) == 0;
  return world.find('/') == std::string::npos && !has_extension;
}
}  // namespace

std::string resolveWorldPath(const std::string& world, const std::string& worlds_directory,
                             const std::string& spec_path)
{
  if (isBareWorldName(world))
  {
    return worlds_directory + "/" + world + ".yaml";
  }
  if (world[0] == '/')
  {
    return world;
  }
  const auto slash = spec_path.find_last_of('/');
  const std::string spec_directory = slash == std::string::npos ? std::string(".") : spec_path.substr(0, slash);
  return spec_directory + "/" + world;
}

std::string locateScenarioWorld(const std::string& world, const std::string& worlds_directory,
                                const std::string& spec_path)
{
  if (world.empty())
  {
    throw std::runtime_error("'scenario.world' is empty: name a world or leave the key out (docs/spec_format.md)");
  }
  std::string path = resolveWorldPath(world, worlds_directory, spec_path);  // not const: returned by move
  if (std::ifstream(path).good())
  {
    return path;
  }
  if (isBareWorldName(world))
  {
    throw std::runtime_error("'scenario.world': unknown world '" + world + "' (no " + world + ".yaml in " +
                             worlds_directory + ")");
  }
  throw std::runtime_error("'scenario.world': world file '" + path + "' (from '" + world +
                           "'; a relative path is relative to the spec's directory) does not exist");
}

}  // namespace amigobot_sim
