// Reads what the simulator needs from a formation spec or design (docs/spec_format.md): `robots`, `limits`
// and `scenario.initial_poses`, through formation_design's reader. Everything else is ignored here.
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
};

/// Throws std::runtime_error naming the file and the key path (e.g. "scenario.initial_poses[1]") on any problem.
Scenario loadScenarioFile(const std::string& path, const MotionLimits& defaults = MotionLimits());

/// Checks a robot name: non-empty, starts with a letter, then letters, digits or '_' (a valid ROS name).
bool isValidRobotName(const std::string& name);

/// Builds robot specs from names and [x, y, theta] triples; throws std::invalid_argument on a size mismatch, an
/// invalid or duplicate name, or a non-finite or badly sized pose.
std::vector<RobotSpec> makeRobotSpecs(const std::vector<std::string>& names,
                                      const std::vector<std::vector<double>>& poses);

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_SCENARIO_H
