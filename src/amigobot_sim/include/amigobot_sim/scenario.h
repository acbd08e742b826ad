// Reads what the simulator needs from a formation spec or design (docs/spec_format.md): `robots`, `limits`,
// `scenario.initial_poses` and `scenario.world`, through formation_design's reader. Everything else is ignored
// here.
#ifndef AMIGOBOT_SIM_SCENARIO_H
#define AMIGOBOT_SIM_SCENARIO_H

#include <string>
#include <vector>

#include "amigobot_sim/amigobot_model.h"
#include "amigobot_sim/simulator.h"

namespace amigobot_sim
{
struct Scenario
{
  std::vector<RobotSpec> robots;
  MotionLimits limits;  ///< the spec's limits; missing keys keep the defaults passed in
  std::string world;    ///< `scenario.world` as written ("" when absent); see locateScenarioWorld
};

/// Throws std::runtime_error naming the file and the key path (e.g. "scenario.initial_poses[1]") on any problem.
Scenario loadScenarioFile(const std::string& path, const MotionLimits& defaults = MotionLimits());

/// Where a `scenario.world` value points (no file system access). A bare world name (no '/' and not ending in
/// ".yaml") is <worlds_directory>/<name>.yaml; anything else is a path, a relative one relative to the directory
/// of spec_path (the spec that names it).
std::string resolveWorldPath(const std::string& world, const std::string& worlds_directory,
                             const std::string& spec_path);

/// resolveWorldPath, and the file must exist: otherwise std::runtime_error naming `scenario.world`, the value and
/// the directory searched (a bare name) or the path tried.
std::string locateScenarioWorld(const std::string& world, const std::string& worlds_directory,
                                const std::string& spec_path);

/// Checks a robot name: non-empty, starts with a letter, then letters, digits or '_' (a valid ROS name).
bool isValidRobotName(const std::string& name);

/// Builds robot specs from names and [x, y, theta] triples; throws std::invalid_argument on a size mismatch, an
/// invalid or duplicate name, or a non-finite or badly sized pose.
std::vector<RobotSpec> makeRobotSpecs(const std::vector<std::string>& names,
                                      const std::vector<std::vector<double>>& poses);

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_SCENARIO_H
