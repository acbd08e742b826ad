// SimulatorRos's construction and init(): the parameters read (simulator_parameters.cpp), the world and the robots
// built, everything advertised and the latched data published (simulator_publishing.cpp). The services are in
// simulator_services.cpp, the start-paused wait and the stepping in simulator_start.cpp (sync mode's periods in
// sync_stepping.cpp).
#include "amigobot_sim/ros/simulator_ros.h"

#include <cmath>

namespace amigobot_sim
{
SimulatorRos::SimulatorRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {}

SimulatorRos::~SimulatorRos()
{
  stop();
}

bool SimulatorRos::init(std::string& error)
{
  if (!readParameters(options_, error))
  {
    return false;
  }
  const SimulatorConfig& config = options_.simulator;
  const std::vector<RobotSpec>& robots = options_.robots;
  try
  {
    world_ = options_.world_file.empty() ? std::make_shared<World>() :
                                           std::make_shared<World>(loadWorldFile(options_.world_file));
  }
  catch (const std::exception& e)
  {
    error = "parameter " + pnh_.resolveName("world") + ": " + e.what();
    return false;
  }
  try
  {
    sim_ = std::make_unique<Simulator>(config, robots, world_);
  }
  catch (const std::exception& e)
  {
    error = std::string("invalid simulator parameters: ") + e.what();
    return false;
  }
  publish_every_ = options_.publishEvery();
  diagnostics_every_ = options_.diagnosticsEvery();
  for (size_t i = 0; i < robots.size(); ++i)
  {
    for (size_t j = i + 1; j < robots.size(); ++j)
    {
      const auto& a = robots[i].initial_pose;
      const auto& b = robots[j].initial_pose;
      if (std::hypot(a.x - b.x, a.y - b.y) < 2.0 * config.robot_radius)
      {
        ROS_WARN("amigobot_sim: %s and %s start overlapping (%.3f m apart < %.2f m)", robots[i].name.c_str(),
                 robots[j].name.c_str(), std::hypot(a.x - b.x, a.y - b.y), 2.0 * config.robot_radius);
      }
    }
    if (world_->nearestObstacle(robots[i].initial_pose.x, robots[i].initial_pose.y, config.robot_radius) <
        config.robot_radius)
    {
      ROS_WARN("amigobot_sim: %s starts touching an obstacle of the world", robots[i].name.c_str());
    }
  }
  bool use_sim_time = false;
  ros::param::get("/use_sim_time", use_sim_time);
  if (!use_sim_time)
  {
    ROS_WARN("amigobot_sim: /use_sim_time is not true; other nodes will not follow the simulated /clock");
  }
  advertise();
  publishStatic();
  publishMap();
  publishCollisions();
  publishClosestWall(true);
  ROS_INFO(
      "amigobot_sim: %zu robots, step %.4f s, rate_factor %g%s%s, odometry noise %s, sonar %g Hz per transducer"
      " (%s), world %s, limits v %.3f m/s w %.3f rad/s a %.3f m/s^2 alpha %.3f rad/s^2",
      robots.size(), config.step, options_.rate_factor, options_.lockstep ? " (lock-step: advances only on ~step)" : "",
      options_.start.start_paused ? " (start paused)" : "", config.odometry_noise.enabled ? "on" : "off",
      config.sonar.rate, config.sonar.sequential ? "sequential" : "simultaneous",
      options_.world_file.empty() ? "empty" : options_.world_file.c_str(), config.limits.max_linear_speed,
      config.limits.max_angular_speed, config.limits.max_linear_acceleration, config.limits.max_angular_acceleration);
  return true;
}

}  // namespace amigobot_sim
