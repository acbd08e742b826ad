// SimulatorRos::readParameters: every private parameter of the simulator, read with formation_control's
// ParameterReader (a wrong type is an error naming the parameter, never the default; every problem is collected),
// then the value rules of the core (SimOptions::validate). The structured parameters (limits, odometry_noise,
// sonar_firing_order, the start-paused requirements) have their own readers here.
#include <cmath>
#include <map>
#include <optional>

#include <formation_control/ros/parameter_reader.h>
#include <ros/package.h>

#include "amigobot_sim/ros/simulator_ros.h"
#include "amigobot_sim/scenario.h"

namespace amigobot_sim
{
namespace
{
using formation_control::asNumber;
using formation_control::ParameterReader;

void readLimitsMap(ParameterReader& params, MotionLimits& limits)
{
  XmlRpc::XmlRpcValue raw;
  if (!params.raw("limits", &raw))
  {
    return;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeStruct)
  {
    params.fail("limits",
                "must be a map of max_linear_speed, max_angular_speed, max_linear_acceleration, "
                "max_angular_acceleration");
    return;
  }
  const std::map<std::string, double*> fields{{"max_linear_speed", &limits.max_linear_speed},
                                              {"max_angular_speed", &limits.max_angular_speed},
                                              {"max_linear_acceleration", &limits.max_linear_acceleration},
                                              {"max_angular_acceleration", &limits.max_angular_acceleration}};
  for (auto& entry : raw)
  {
    const auto field = fields.find(entry.first);
    const std::optional<double> value = asNumber(entry.second);
    if (field == fields.end())
    {
      params.fail("limits/" + entry.first,
                  "is unknown (expected max_linear_speed, max_angular_speed, max_linear_acceleration, "
                  "max_angular_acceleration)");
    }
    else if (!value || !(*value > 0.0) || !std::isfinite(*value))
    {
      params.fail("limits/" + entry.first, "must be a positive number");
    }
    else
    {
      *field->second = *value;
    }
  }
}

void readOdometryNoise(ParameterReader& params, OdometryNoise& noise)
{
  XmlRpc::XmlRpcValue raw;
  if (!params.raw("odometry_noise", &raw))
  {
    return;
  }
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeBoolean)
  {
    noise.enabled = static_cast<bool>(raw);
    return;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeStruct)
  {
    params.fail("odometry_noise", "must be true, false, or a map of coefficients");
    return;
  }
  noise.enabled = true;
  const std::map<std::string, double*> fields{{"linear_variance_per_meter", &noise.linear_variance_per_meter},
                                              {"linear_variance_per_radian", &noise.linear_variance_per_radian},
                                              {"angular_variance_per_radian", &noise.angular_variance_per_radian},
                                              {"angular_variance_per_meter", &noise.angular_variance_per_meter},
                                              {"linear_scale_error_std", &noise.linear_scale_error_std},
                                              {"angular_scale_error_std", &noise.angular_scale_error_std}};
  for (auto& entry : raw)
  {
    const std::string name = "odometry_noise/" + entry.first;
    if (entry.first == "enabled")
    {
      if (entry.second.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
      {
        params.fail(name, "must be true or false");
        continue;
      }
      noise.enabled = static_cast<bool>(entry.second);
      continue;
    }
    const auto field = fields.find(entry.first);
    const std::optional<double> value = asNumber(entry.second);
    if (field == fields.end())
    {
      params.fail(name,
                  "is unknown (expected enabled, linear_variance_per_meter, linear_variance_per_radian, "
                  "angular_variance_per_radian, angular_variance_per_meter, linear_scale_error_std, "
                  "angular_scale_error_std)");
    }
    else if (!value || !(*value >= 0.0) || !std::isfinite(*value))
    {
      params.fail(name, "must be a number >= 0");
    }
    else
    {
      *field->second = *value;
    }
  }
}

void readFiringOrder(ParameterReader& params, SonarConfig& sonar)
{
  XmlRpc::XmlRpcValue raw;
  if (!params.raw("sonar_firing_order", &raw))
  {
    return;
  }
  bool ok = raw.getType() == XmlRpc::XmlRpcValue::TypeArray && raw.size() == AMIGOBOT_SONAR_COUNT;
  for (int k = 0; ok && k < raw.size(); ++k)
  {
    ok = raw[k].getType() == XmlRpc::XmlRpcValue::TypeInt;
    if (ok)
    {
      sonar.firing_order[k] = static_cast<int>(raw[k]);
    }
  }
  if (!ok)
  {
    params.fail("sonar_firing_order", "must be a list of the 8 integers 0..7");
  }
}

// ~wait_for_robot_subscribers: {odom: 1, ground_truth: 2} (topics relative to each robot's namespace; `sonar`
// stands for every sonar/<k>).
// ~wait_for_subscribers: [{topic: /platoon/state, per_robot: 1, fixed: 1}, ...] (a list: rosparam would take a
// map key with a slash for a parameter path).
void readStartGate(ParameterReader& params, StartGateOptions& start)
{
  start.start_paused = params.boolean("start_paused", start.start_paused);
  start.start_timeout = params.number("start_timeout", start.start_timeout);
  XmlRpc::XmlRpcValue raw;
  if (params.raw("wait_for_robot_subscribers", &raw))
  {
    if (raw.getType() != XmlRpc::XmlRpcValue::TypeStruct)
    {
      params.fail("wait_for_robot_subscribers", "must be a map of topic (relative to each robot) -> subscribers");
    }
    else
    {
      for (auto& entry : raw)
      {
        if (entry.second.getType() != XmlRpc::XmlRpcValue::TypeInt)
        {
          params.fail("wait_for_robot_subscribers/" + entry.first, "must be an integer (minimum subscribers)");
          continue;
        }
        if (entry.first == "sonar")
        {
          // Every transducer's topic (a map key cannot hold the slash of "sonar/0": rosparam reads it as a path).
          for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
          {
            start.robot_topics["sonar/" + std::to_string(k)] = static_cast<int>(entry.second);
          }
          continue;
        }
        start.robot_topics[entry.first] = static_cast<int>(entry.second);
      }
    }
  }
  if (!params.raw("wait_for_subscribers", &raw))
  {
    return;
  }
  const std::string rule = "must be a list of {topic: name, fixed: n, per_robot: m} (counts: integers)";
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeArray)
  {
    params.fail("wait_for_subscribers", rule);
    return;
  }
  for (int i = 0; i < raw.size(); ++i)
  {
    const std::string name = "wait_for_subscribers[" + std::to_string(i) + "]";
    XmlRpc::XmlRpcValue& item = raw[i];
    if (item.getType() != XmlRpc::XmlRpcValue::TypeStruct || !item.hasMember("topic") ||
        item["topic"].getType() != XmlRpc::XmlRpcValue::TypeString)
    {
      params.fail(name, rule);
      continue;
    }
    SubscriberCount count;
    bool ok = true;
    for (auto& field : item)
    {
      if (field.first == "topic")
      {
        continue;
      }
      if ((field.first != "fixed" && field.first != "per_robot") ||
          field.second.getType() != XmlRpc::XmlRpcValue::TypeInt)
      {
        params.fail(name + "/" + field.first, "is invalid: " + rule);
        ok = false;
        continue;
      }
      (field.first == "fixed" ? count.fixed : count.per_robot) = static_cast<int>(field.second);
    }
    const std::string topic = static_cast<std::string>(item["topic"]);
    if (ok && !start.topics.emplace(topic, count).second)
    {
      params.fail(name, "repeats topic '" + topic + "'");
    }
  }
}
}  // namespace

bool SimulatorRos::readParameters(SimOptions& options, std::string& error)
{
  ParameterReader params(pnh_);
  SimulatorConfig& config = options.simulator;
  const std::string scenario_file = params.text("scenario", "");
  std::string scenario_world;  // the spec's scenario.world, as written
  const bool has_robots = pnh_.hasParam("robots") || pnh_.hasParam("initial_poses");
  if (!scenario_file.empty())
  {
    if (has_robots)
    {
      error = "give either " + params.resolve("scenario") + " or " + params.resolve("robots") + " + " +
              params.resolve("initial_poses") + ", not both";
      return false;
    }
    try
    {
      const Scenario scenario = loadScenarioFile(scenario_file, config.limits);
      options.robots = scenario.robots;
      config.limits = scenario.limits;
      scenario_world = scenario.world;
    }
    catch (const std::exception& e)
    {
      error = "parameter " + params.resolve("scenario") + ": " + e.what();
      return false;
    }
  }
  else
  {
    XmlRpc::XmlRpcValue names_raw;
    XmlRpc::XmlRpcValue poses_raw;
    if (!params.raw("robots", &names_raw) || !params.raw("initial_poses", &poses_raw))
    {
      error = "missing robots: set " + params.resolve("scenario") + " (path of a formation spec) or " +
              params.resolve("robots") + " (list of names) and " + params.resolve("initial_poses") +
              " (list of [x, y, theta])";
      return false;
    }
    std::vector<std::string> names;
    std::vector<std::vector<double>> poses;
    if (names_raw.getType() != XmlRpc::XmlRpcValue::TypeArray)
    {
      error = "parameter " + params.resolve("robots") + " must be a list of names";
      return false;
    }
    for (int i = 0; i < names_raw.size(); ++i)
    {
      if (names_raw[i].getType() != XmlRpc::XmlRpcValue::TypeString)
      {
        error = "parameter " + params.resolve("robots") + "[" + std::to_string(i) + "] must be a string";
        return false;
      }
      names.push_back(static_cast<std::string>(names_raw[i]));
    }
    if (poses_raw.getType() != XmlRpc::XmlRpcValue::TypeArray)
    {
      error = "parameter " + params.resolve("initial_poses") + " must be a list of [x, y, theta]";
      return false;
    }
    for (int i = 0; i < poses_raw.size(); ++i)
    {
      std::vector<double> pose;
      const bool is_list = poses_raw[i].getType() == XmlRpc::XmlRpcValue::TypeArray;
      for (int k = 0; is_list && k < poses_raw[i].size(); ++k)
      {
        const std::optional<double> value = asNumber(poses_raw[i][k]);
        if (!value)
        {
          pose.clear();
          break;
        }
        pose.push_back(*value);
      }
      if (!is_list || pose.size() != 3)
      {
        error = "parameter " + params.resolve("initial_poses") + "[" + std::to_string(i) +
                "] must be a list of 3 numbers [x, y, theta]";
        return false;
      }
      poses.push_back(pose);
    }
    try
    {
      options.robots = makeRobotSpecs(names, poses);
    }
    catch (const std::exception& e)
    {
      error = std::string("parameters ") + params.resolve("robots") + " / " + params.resolve("initial_poses") + ": " +
              e.what();
      return false;
    }
  }

  readLimitsMap(params, config.limits);
  readOdometryNoise(params, config.odometry_noise);
  readFiringOrder(params, config.sonar);
  readStartGate(params, options.start);
  config.step = params.number("step", config.step);
  config.watchdog_timeout = params.number("watchdog_timeout", config.watchdog_timeout);
  options.rate_factor = params.number("rate_factor", options.rate_factor);
  options.publish_rate = params.number("publish_rate", options.publish_rate);
  options.seed = params.number("seed", options.seed);
  config.sonar.rate = params.number("sonar_rate", config.sonar.rate);
  options.sonar_beam_width_deg = params.number("sonar_beam_width_deg", options.sonar_beam_width_deg);
  options.sonar_ray_spacing_deg = params.number("sonar_ray_spacing_deg", options.sonar_ray_spacing_deg);
  config.sonar.max_range = params.number("sonar_max_range", config.sonar.max_range);
  config.sonar.min_range = params.number("sonar_min_range", config.sonar.min_range);
  config.sonar.range_noise_std = params.number("sonar_noise_std", config.sonar.range_noise_std);
  config.sonar.sequential = params.boolean("sonar_sequential", config.sonar.sequential);
  options.command_model = params.text("command_model", options.command_model);
  options.command_carry = params.boolean("command_carry", options.command_carry);
  options.firmware_latency = params.number("firmware_latency", options.firmware_latency);
  options.firmware_trans_accel = params.number("firmware_trans_accel", options.firmware_trans_accel);
  options.firmware_rot_accel_deg = params.number("firmware_rot_accel_deg", options.firmware_rot_accel_deg);
  options.lockstep = params.boolean("lockstep", options.lockstep);
  options.sync = params.boolean("sync", options.sync);
  options.sync_period = params.number("sync_period", options.sync_period);
  options.sync_timeout = params.number("sync_timeout", options.sync_timeout);
  options.sync_nodes = params.texts("sync_nodes", options.sync_nodes);
  config.motors_enabled = params.boolean("motors_enabled", config.motors_enabled);
  options.world_file = params.text("world", options.world_file);
  // An explicit (non-empty) ~world overrides the spec's scenario.world.
  if (options.world_file.empty() && !scenario_world.empty())
  {
    const std::string package = ros::package::getPath("amigobot_sim");
    if (package.empty())
    {
      error = "parameter " + params.resolve("scenario") + ": 'scenario.world' is '" + scenario_world +
              "' but the package amigobot_sim (its config/worlds/) is not on ROS_PACKAGE_PATH";
      return false;
    }
    try
    {
      options.world_file = locateScenarioWorld(scenario_world, package + "/config/worlds", scenario_file);
    }
    catch (const std::exception& e)
    {
      error = "parameter " + params.resolve("scenario") + ": scenario file '" + scenario_file + "': " + e.what();
      return false;
    }
  }
  options.map_frame = params.text("map_frame", options.map_frame);
  // Type errors first, then the range rules of the core (a parameter with a type error keeps its default there,
  // so it is reported once).
  params.failEach(options.validate());
  const std::string problems = params.problems();
  if (!problems.empty())
  {
    error = problems;
    return false;
  }
  options.applyDerived();
  return true;
}

}  // namespace amigobot_sim
