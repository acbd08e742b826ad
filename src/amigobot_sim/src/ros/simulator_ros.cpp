#include "amigobot_sim/ros/simulator_ros.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/UInt32.h>

#include "amigobot_sim/scenario.h"

namespace amigobot_sim
{
namespace
{
constexpr double DEG = M_PI / 180.0;

geometry_msgs::Quaternion yawToQuaternion(double yaw)
{
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

ros::Time toRosTime(double seconds)
{
  ros::Time stamp;
  stamp.fromSec(seconds);
  return stamp;
}

bool asNumber(const XmlRpc::XmlRpcValue& value, double& out)
{
  if (value.getType() == XmlRpc::XmlRpcValue::TypeDouble)
  {
    out = static_cast<double>(const_cast<XmlRpc::XmlRpcValue&>(value));
    return true;
  }
  if (value.getType() == XmlRpc::XmlRpcValue::TypeInt)
  {
    out = static_cast<int>(const_cast<XmlRpc::XmlRpcValue&>(value));
    return true;
  }
  return false;
}

// Parameter readers: a missing parameter keeps the default; a present one of the wrong type is an error.
class ParamReader
{
public:
  explicit ParamReader(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  bool number(const std::string& name, double& value, std::string& error) const
  {
    XmlRpc::XmlRpcValue raw;
    if (!pnh_.getParam(name, raw))
    {
      return true;
    }
    if (!asNumber(raw, value) || !std::isfinite(value))
    {
      error = "parameter " + pnh_.resolveName(name) + " must be a finite number";
      return false;
    }
    return true;
  }
  bool boolean(const std::string& name, bool& value, std::string& error) const
  {
    XmlRpc::XmlRpcValue raw;
    if (!pnh_.getParam(name, raw))
    {
      return true;
    }
    if (raw.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
    {
      error = "parameter " + pnh_.resolveName(name) + " must be true or false";
      return false;
    }
    value = static_cast<bool>(raw);
    return true;
  }
  bool text(const std::string& name, std::string& value, std::string& error) const
  {
    XmlRpc::XmlRpcValue raw;
    if (!pnh_.getParam(name, raw))
    {
      return true;
    }
    if (raw.getType() != XmlRpc::XmlRpcValue::TypeString)
    {
      error = "parameter " + pnh_.resolveName(name) + " must be a string";
      return false;
    }
    value = static_cast<std::string>(raw);
    return true;
  }
  std::string resolve(const std::string& name) const { return pnh_.resolveName(name); }

private:
  ros::NodeHandle pnh_;
};

bool readLimitsMap(XmlRpc::XmlRpcValue& raw, const std::string& where, MotionLimits& limits, std::string& error)
{
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeStruct)
  {
    error = "parameter " + where +
            " must be a map of max_linear_speed, max_angular_speed, max_linear_acceleration, max_angular_acceleration";
    return false;
  }
  for (auto& entry : raw)
  {
    double value = 0.0;
    if (!asNumber(entry.second, value) || !(value > 0.0) || !std::isfinite(value))
    {
      error = "parameter " + where + "/" + entry.first + " must be a positive number";
      return false;
    }
    if (entry.first == "max_linear_speed")
    {
      limits.max_linear_speed = value;
    }
    else if (entry.first == "max_angular_speed")
    {
      limits.max_angular_speed = value;
    }
    else if (entry.first == "max_linear_acceleration")
    {
      limits.max_linear_acceleration = value;
    }
    else if (entry.first == "max_angular_acceleration")
    {
      limits.max_angular_acceleration = value;
    }
    else
    {
      error = "unknown parameter " + where + "/" + entry.first +
              " (expected max_linear_speed, max_angular_speed, max_linear_acceleration, max_angular_acceleration)";
      return false;
    }
  }
  return true;
}

bool readOdometryNoise(XmlRpc::XmlRpcValue& raw, const std::string& where, OdometryNoise& noise, std::string& error)
{
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeBoolean)
  {
    noise.enabled = static_cast<bool>(raw);
    return true;
  }
  if (raw.getType() != XmlRpc::XmlRpcValue::TypeStruct)
  {
    error = "parameter " + where + " must be true, false, or a map of coefficients";
    return false;
  }
  noise.enabled = true;
  for (auto& entry : raw)
  {
    if (entry.first == "enabled")
    {
      if (entry.second.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
      {
        error = "parameter " + where + "/enabled must be true or false";
        return false;
      }
      noise.enabled = static_cast<bool>(entry.second);
      continue;
    }
    double value = 0.0;
    if (!asNumber(entry.second, value) || !(value >= 0.0) || !std::isfinite(value))
    {
      error = "parameter " + where + "/" + entry.first + " must be a number >= 0";
      return false;
    }
    if (entry.first == "linear_variance_per_meter")
    {
      noise.linear_variance_per_meter = value;
    }
    else if (entry.first == "linear_variance_per_radian")
    {
      noise.linear_variance_per_radian = value;
    }
    else if (entry.first == "angular_variance_per_radian")
    {
      noise.angular_variance_per_radian = value;
    }
    else if (entry.first == "angular_variance_per_meter")
    {
      noise.angular_variance_per_meter = value;
    }
    else if (entry.first == "linear_scale_error_std")
    {
      noise.linear_scale_error_std = value;
    }
    else if (entry.first == "angular_scale_error_std")
    {
      noise.angular_scale_error_std = value;
    }
    else
    {
      error = "unknown parameter " + where + "/" + entry.first +
              " (expected enabled, linear_variance_per_meter, linear_variance_per_radian, "
              "angular_variance_per_radian, angular_variance_per_meter, linear_scale_error_std, "
              "angular_scale_error_std)";
      return false;
    }
  }
  return true;
}

void setDiagonal(boost::array<double, 36>& covariance, const std::array<double, 6>& diagonal)
{
  covariance.fill(0.0);
  for (size_t i = 0; i < 6; ++i)
  {
    covariance[i * 7] = diagonal[i];
  }
}

diagnostic_msgs::KeyValue keyValue(const std::string& key, const std::string& value)
{
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

template <typename T>
std::string str(const T& value)
{
  std::ostringstream out;
  out << value;
  return out.str();
}
}  // namespace

/// Lock taken by ROS callbacks: announces itself so that the flat-out loop lets it in.
class SimulatorRos::WaitingLock
{
public:
  explicit WaitingLock(SimulatorRos& owner) : owner_(owner)
  {
    ++owner_.waiters_;
    owner_.mutex_.lock();
    --owner_.waiters_;
  }
  ~WaitingLock() { owner_.mutex_.unlock(); }
  WaitingLock(const WaitingLock&) = delete;
  WaitingLock& operator=(const WaitingLock&) = delete;

private:
  SimulatorRos& owner_;
};

template <typename M>
SimulatorRos::CountedPublisher SimulatorRos::advertiseCounted(ros::NodeHandle& nh, const std::string& topic,
                                                              uint32_t queue_size)
{
  CountedPublisher counted;
  auto subscribers = counted.subscribers;
  counted.pub = nh.advertise<M>(
      topic, queue_size, [subscribers](const ros::SingleSubscriberPublisher&) { ++*subscribers; },
      [subscribers](const ros::SingleSubscriberPublisher&) { --*subscribers; });
  return counted;
}

SimulatorRos::SimulatorRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {}

SimulatorRos::~SimulatorRos()
{
  stop();
}

bool SimulatorRos::readParameters(SimulatorConfig& config, std::vector<RobotSpec>& robots, std::string& world_file,
                                  std::string& error)
{
  const ParamReader params(pnh_);
  std::string scenario_file;
  if (!params.text("scenario", scenario_file, error))
  {
    return false;
  }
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
      robots = scenario.robots;
      config.limits = scenario.limits;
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
    if (!pnh_.getParam("robots", names_raw) || !pnh_.getParam("initial_poses", poses_raw))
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
        double value = 0.0;
        if (!asNumber(poses_raw[i][k], value))
        {
          pose.clear();
          break;
        }
        pose.push_back(value);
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
      robots = makeRobotSpecs(names, poses);
    }
    catch (const std::exception& e)
    {
      error = std::string("parameters ") + params.resolve("robots") + " / " + params.resolve("initial_poses") + ": " +
              e.what();
      return false;
    }
  }

  XmlRpc::XmlRpcValue raw;
  if (pnh_.getParam("limits", raw) && !readLimitsMap(raw, params.resolve("limits"), config.limits, error))
  {
    return false;
  }
  if (pnh_.getParam("odometry_noise", raw) &&
      !readOdometryNoise(raw, params.resolve("odometry_noise"), config.odometry_noise, error))
  {
    return false;
  }
  double beam_width_deg = config.sonar.beam_width / DEG;
  double ray_spacing_deg = config.sonar.ray_spacing / DEG;
  double seed = static_cast<double>(config.seed);
  double publish_rate = 50.0;
  if (!params.number("step", config.step, error) ||
      !params.number("watchdog_timeout", config.watchdog_timeout, error) ||
      !params.number("rate_factor", rate_factor_, error) || !params.number("publish_rate", publish_rate, error) ||
      !params.number("seed", seed, error) || !params.number("sonar_rate", config.sonar.rate, error) ||
      !params.number("sonar_beam_width_deg", beam_width_deg, error) ||
      !params.number("sonar_ray_spacing_deg", ray_spacing_deg, error) ||
      !params.number("sonar_max_range", config.sonar.max_range, error) ||
      !params.number("sonar_min_range", config.sonar.min_range, error) ||
      !params.number("sonar_noise_std", config.sonar.range_noise_std, error) ||
      !params.boolean("sonar_sequential", config.sonar.sequential, error) ||
      !params.boolean("lockstep", lockstep_, error) ||
      !params.boolean("motors_enabled", config.motors_enabled, error) || !params.text("world", world_file, error) ||
      !params.text("map_frame", map_frame_, error))
  {
    return false;
  }
  config.sonar.beam_width = beam_width_deg * DEG;
  config.sonar.ray_spacing = ray_spacing_deg * DEG;
  if (pnh_.getParam("sonar_firing_order", raw))
  {
    bool ok = raw.getType() == XmlRpc::XmlRpcValue::TypeArray && raw.size() == AMIGOBOT_SONAR_COUNT;
    for (int k = 0; ok && k < raw.size(); ++k)
    {
      ok = raw[k].getType() == XmlRpc::XmlRpcValue::TypeInt;
      if (ok)
      {
        config.sonar.firing_order[k] = static_cast<int>(raw[k]);
      }
    }
    if (!ok)
    {
      error = "parameter " + params.resolve("sonar_firing_order") + " must be a list of the 8 integers 0..7";
      return false;
    }
  }
  if (!(rate_factor_ >= 0.0))
  {
    error = "parameter " + params.resolve("rate_factor") + " must be >= 0 (1 = real time, 0 = as fast as possible)";
    return false;
  }
  if (!(seed >= 0.0) || seed != std::floor(seed))
  {
    error = "parameter " + params.resolve("seed") + " must be an integer >= 0";
    return false;
  }
  config.seed = static_cast<uint64_t>(seed);
  if (!(publish_rate > 0.0))
  {
    error = "parameter " + params.resolve("publish_rate") + " must be > 0 (Hz of simulated time)";
    return false;
  }
  if (config.step > 0.0)
  {
    publish_every_ = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / (publish_rate * config.step))));
    diagnostics_every_ = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / config.step)));
  }
  if (map_frame_.empty())
  {
    error = "parameter " + params.resolve("map_frame") + " must not be empty";
    return false;
  }
  return true;
}

bool SimulatorRos::init(std::string& error)
{
  SimulatorConfig config;
  std::vector<RobotSpec> robots;
  std::string world_file;
  if (!readParameters(config, robots, world_file, error))
  {
    return false;
  }
  try
  {
    world_ = world_file.empty() ? std::make_shared<World>() : std::make_shared<World>(loadWorldFile(world_file));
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
  ROS_INFO(
      "amigobot_sim: %zu robots, step %.4f s, rate_factor %g%s, odometry noise %s, sonar %g Hz per transducer"
      " (%s), world %s, limits v %.3f m/s w %.3f rad/s a %.3f m/s^2 alpha %.3f rad/s^2",
      robots.size(), config.step, rate_factor_, lockstep_ ? " (lock-step: advances only on ~step)" : "",
      config.odometry_noise.enabled ? "on" : "off", config.sonar.rate,
      config.sonar.sequential ? "sequential" : "simultaneous", world_file.empty() ? "empty" : world_file.c_str(),
      config.limits.max_linear_speed, config.limits.max_angular_speed, config.limits.max_linear_acceleration,
      config.limits.max_angular_acceleration);
  return true;
}

void SimulatorRos::advertise()
{
  const SimulatorConfig& config = sim_->config();
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("/map", 1, true);
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  collisions_pub_ = pnh_.advertise<std_msgs::UInt32>("collisions", 1, true);
  tf_pub_ = advertiseCounted<tf2_msgs::TFMessage>(nh_, "/tf", 100);
  static_broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  io_.resize(sim_->robotCount());
  transforms_.transforms.resize(sim_->robotCount());
  for (size_t i = 0; i < sim_->robotCount(); ++i)
  {
    RobotIo& io = io_[i];
    io.name = sim_->spec(i).name;
    ros::NodeHandle robot_nh(nh_, io.name);
    io.odom = advertiseCounted<nav_msgs::Odometry>(robot_nh, "odom", 10);
    io.ground_truth = advertiseCounted<nav_msgs::Odometry>(robot_nh, "ground_truth", 10);
    for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
    {
      io.sonar[k] = advertiseCounted<sensor_msgs::Range>(robot_nh, "sonar/" + std::to_string(k), 10);
      sensor_msgs::Range& range = io.range_msgs[k];
      range.header.frame_id = io.name + "/sonar_" + std::to_string(k);
      range.radiation_type = sensor_msgs::Range::ULTRASOUND;
      range.field_of_view = static_cast<float>(config.sonar.beam_width);
      range.min_range = static_cast<float>(config.sonar.min_range);
      range.max_range = static_cast<float>(config.sonar.max_range);
    }
    io.cmd_vel = robot_nh.subscribe<geometry_msgs::Twist>(
        "cmd_vel", 10, [this, i](const geometry_msgs::Twist::ConstPtr& msg) { onCommand(i, msg); }, ros::VoidConstPtr(),
        ros::TransportHints().tcpNoDelay());
    io.enable_motors = robot_nh.advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
        "enable_motors", [this, i](std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
          WaitingLock lock(*this);
          sim_->setMotorsEnabled(i, req.data);
          res.success = true;
          res.message = io_[i].name + (req.data ? ": motors enabled" : ": motors disabled");
          ROS_INFO("amigobot_sim: %s", res.message.c_str());
          return true;
        });
    const bool noisy = config.odometry_noise.enabled;
    io.odom_msg.header.frame_id = io.name + "/odom";
    io.odom_msg.child_frame_id = io.name + "/base_link";
    setDiagonal(io.odom_msg.twist.covariance,
                {noisy ? 1e-4 : 1e-9, 1e-9, 1e6, 1e6, 1e6, noisy ? 1e-3 : 1e-9});  // vy is known to be 0
    io.ground_truth_msg.header.frame_id = map_frame_;
    io.ground_truth_msg.child_frame_id = io.name + "/base_link";
    transforms_.transforms[i].header.frame_id = io.name + "/odom";
    transforms_.transforms[i].child_frame_id = io.name + "/base_link";
  }
  reset_srv_ = pnh_.advertiseService<std_srvs::Empty::Request, std_srvs::Empty::Response>(
      "reset", [this](std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
        WaitingLock lock(*this);
        sim_->resetRobots();
        ROS_INFO("amigobot_sim: robots reset to their initial poses at t = %.3f s", sim_->time());
        publishStates();
        return true;
      });
  set_pose_srv_ = pnh_.advertiseService<SetPose::Request, SetPose::Response>(
      "set_pose", [this](SetPose::Request& req, SetPose::Response& res) {
        WaitingLock lock(*this);
        const long index = sim_->find(req.robot);
        if (index < 0)
        {
          res.success = false;
          res.message = "unknown robot '" + req.robot + "'";
        }
        else if (!sim_->setPose(static_cast<size_t>(index), {req.x, req.y, req.theta}))
        {
          res.success = false;
          res.message = "pose must be finite";
        }
        else
        {
          res.success = true;
          res.message = req.robot + " moved";
          publishStates();
        }
        if (!res.success)
        {
          ROS_ERROR("amigobot_sim: set_pose refused: %s", res.message.c_str());
        }
        return true;
      });
  step_srv_ =
      pnh_.advertiseService<Step::Request, Step::Response>("step", [this](Step::Request& req, Step::Response& res) {
        WaitingLock lock(*this);
        uint64_t steps = req.steps;
        if (steps == 0 && std::isfinite(req.duration) && req.duration > 0.0)
        {
          steps = static_cast<uint64_t>(std::llround(req.duration / sim_->config().step));
        }
        if (!lockstep_)
        {
          res.success = false;
          res.message = "not in lock-step mode (set ~lockstep: true)";
        }
        else if (steps == 0)
        {
          res.success = false;
          res.message = "give steps > 0 or a finite duration > 0";
        }
        else
        {
          for (uint64_t k = 0; k < steps; ++k)
          {
            stepAndPublish();
          }
          res.success = true;
          res.message = "advanced " + std::to_string(steps) + " steps";
        }
        res.time = sim_->time();
        return true;
      });
}

void SimulatorRos::publishStatic()
{
  std::vector<geometry_msgs::TransformStamped> statics;
  const ros::Time stamp = toRosTime(sim_->time());
  const auto& transducers = sim_->config().sonar.transducers;
  for (size_t i = 0; i < sim_->robotCount(); ++i)
  {
    const std::string& name = io_[i].name;
    const Pose2D& start = sim_->spec(i).initial_pose;
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = map_frame_;
    t.child_frame_id = name + "/odom";
    t.transform.translation.x = start.x;
    t.transform.translation.y = start.y;
    t.transform.rotation = yawToQuaternion(start.theta);
    statics.push_back(t);
    for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
    {
      t.header.frame_id = name + "/base_link";
      t.child_frame_id = name + "/sonar_" + std::to_string(k);
      t.transform.translation.x = transducers[k].x;
      t.transform.translation.y = transducers[k].y;
      t.transform.rotation = yawToQuaternion(transducers[k].theta);
      statics.push_back(t);
    }
  }
  static_broadcaster_->sendTransform(statics);
}

void SimulatorRos::publishMap()
{
  nav_msgs::OccupancyGrid map;
  map.header.frame_id = map_frame_;
  map.header.stamp = toRosTime(sim_->time());
  const World& world = *world_;
  if (!world.empty())
  {
    map.info.resolution = static_cast<float>(world.resolution());
    map.info.width = static_cast<uint32_t>(world.sizeX());
    map.info.height = static_cast<uint32_t>(world.sizeY());
    map.info.origin.position.x = world.minX();
    map.info.origin.position.y = world.minY();
    map.info.origin.orientation.w = 1.0;
    map.data.resize(static_cast<size_t>(world.sizeX()) * world.sizeY());
    for (int cy = 0; cy < world.sizeY(); ++cy)
    {
      for (int cx = 0; cx < world.sizeX(); ++cx)
      {
        int8_t value = 0;
        if (world.isObstacleCell(cx, cy))
        {
          value = 100;
        }
        else if (std::abs(world.grid()->getCell(cx, cy) - 0.5f) < 0.15f)
        {
          value = -1;  // unknown in the source map (rays pass through it)
        }
        map.data[static_cast<size_t>(cy) * world.sizeX() + cx] = value;
      }
    }
  }
  else
  {
    // Empty world: an all-free map around the robots, so that map consumers (rviz, costmaps) have a frame.
    double lo_x = 0, lo_y = 0, hi_x = 0, hi_y = 0;
    for (size_t i = 0; i < sim_->robotCount(); ++i)
    {
      const Pose2D& p = sim_->spec(i).initial_pose;
      lo_x = i == 0 ? p.x : std::min(lo_x, p.x);
      lo_y = i == 0 ? p.y : std::min(lo_y, p.y);
      hi_x = i == 0 ? p.x : std::max(hi_x, p.x);
      hi_y = i == 0 ? p.y : std::max(hi_y, p.y);
    }
    const double margin = 10.0;
    const double resolution = 0.1;
    map.info.resolution = static_cast<float>(resolution);
    map.info.width = static_cast<uint32_t>(std::ceil((hi_x - lo_x + 2 * margin) / resolution));
    map.info.height = static_cast<uint32_t>(std::ceil((hi_y - lo_y + 2 * margin) / resolution));
    map.info.origin.position.x = std::floor(lo_x - margin);
    map.info.origin.position.y = std::floor(lo_y - margin);
    map.info.origin.orientation.w = 1.0;
    map.data.assign(static_cast<size_t>(map.info.width) * map.info.height, 0);
  }
  map.info.map_load_time = map.header.stamp;
  map_pub_.publish(map);
}

void SimulatorRos::onCommand(size_t robot, const geometry_msgs::Twist::ConstPtr& msg)
{
  WaitingLock lock(*this);
  if (!sim_->setCommand(robot, msg->linear.x, msg->angular.z))
  {
    ROS_ERROR_THROTTLE(1.0,
                       "amigobot_sim: %s: rejected cmd_vel with a non-finite value (linear.x %f, angular.z %f);"
                       " stopping the robot",
                       io_[robot].name.c_str(), msg->linear.x, msg->angular.z);
  }
}

void SimulatorRos::start()
{
  if (!sim_ || running_)
  {
    return;
  }
  running_ = true;
  thread_ = std::thread([this] { loop(); });
}

void SimulatorRos::stop()
{
  running_ = false;
  if (thread_.joinable())
  {
    thread_.join();
  }
}

void SimulatorRos::setCommand(size_t robot, double v, double omega)
{
  WaitingLock lock(*this);
  sim_->setCommand(robot, v, omega);
}

void SimulatorRos::runSteps(uint64_t n)
{
  std::lock_guard<std::mutex> lock(mutex_);
  for (uint64_t k = 0; k < n; ++k)
  {
    stepAndPublish();
  }
}

void SimulatorRos::loop()
{
  using Clock = std::chrono::steady_clock;
  const double dt = sim_->config().step;
  Clock::time_point wall_anchor = Clock::now();
  double sim_anchor = sim_->time();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rtf_wall_start_ = wall_anchor;
    rtf_sim_start_ = sim_anchor;
  }
  while (running_ && ros::ok())
  {
    if (lockstep_)
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    if (rate_factor_ <= 0.0)
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        stepAndPublish();
      }
      while (waiters_.load() > 0 && running_)
      {
        std::this_thread::yield();
      }
      continue;
    }
    const Clock::time_point now = Clock::now();
    const double target = sim_anchor + std::chrono::duration<double>(now - wall_anchor).count() * rate_factor_;
    std::unique_lock<std::mutex> lock(mutex_);
    const double next = sim_->time() + dt;
    if (next <= target + 1e-12)
    {
      stepAndPublish();
      lock.unlock();
      // More than 0.5 s (wall) behind: the machine cannot keep up; re-anchor instead of racing to catch up.
      if ((target - next) / rate_factor_ > 0.5)
      {
        wall_anchor = Clock::now();
        sim_anchor = next;
      }
      continue;
    }
    lock.unlock();
    const auto due = wall_anchor + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>((next - sim_anchor) / rate_factor_));
    std::this_thread::sleep_until(due);
  }
}

void SimulatorRos::stepAndPublish()
{
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  sim_->step();
  const auto t1 = Clock::now();
  const ros::Time stamp = toRosTime(sim_->time());
  rosgraph_msgs::Clock clock;
  clock.clock = stamp;
  clock_pub_.publish(clock);
  if (sim_->stepCount() % publish_every_ == 0)
  {
    publishStates();
  }
  for (const SonarReading& reading : sim_->lastSonarReadings())
  {
    RobotIo& io = io_[reading.robot];
    if (!io.sonar[reading.transducer].wanted())
    {
      continue;
    }
    sensor_msgs::Range& msg = io.range_msgs[reading.transducer];
    msg.header.stamp = toRosTime(reading.stamp);
    msg.range = std::isfinite(reading.range) ? static_cast<float>(reading.range) :
                                               std::numeric_limits<float>::infinity();  // REP 117: no echo
    io.sonar[reading.transducer].pub.publish(msg);
  }
  if (!sim_->lastCollisions().empty())
  {
    for (const CollisionEvent& event : sim_->lastCollisions())
    {
      ROS_WARN("amigobot_sim: collision at t = %.3f s: %s hit %s", event.time, io_[event.robot].name.c_str(),
               event.other < 0 ? "a wall" : io_[static_cast<size_t>(event.other)].name.c_str());
    }
    publishCollisions();
  }
  if (sim_->stepCount() % diagnostics_every_ == 0)
  {
    publishDiagnostics();
  }
  const auto t2 = Clock::now();
  core_seconds_ += std::chrono::duration<double>(t1 - t0).count();
  publish_seconds_ += std::chrono::duration<double>(t2 - t1).count();
}

void SimulatorRos::publishStates()
{
  const ros::Time stamp = toRosTime(sim_->time());
  const bool noisy = sim_->config().odometry_noise.enabled;
  for (size_t i = 0; i < io_.size(); ++i)
  {
    RobotIo& io = io_[i];
    const RobotState& state = sim_->state(i);
    const Odometry& odometry = sim_->odometry(i);
    const Pose2D& odom_pose = odometry.pose();

    nav_msgs::Odometry& odom = io.odom_msg;
    odom.header.stamp = stamp;
    odom.pose.pose.position.x = odom_pose.x;
    odom.pose.pose.position.y = odom_pose.y;
    odom.pose.pose.orientation = yawToQuaternion(odom_pose.theta);
    const double position_variance = noisy ? odometry.distanceVariance() + 1e-6 : 1e-9;
    setDiagonal(odom.pose.covariance, {position_variance, position_variance, 1e6, 1e6, 1e6,
                                       noisy ? odometry.headingVariance() + 1e-6 : 1e-9});
    odom.twist.twist.linear.x = state.v * odometry.linearScale();
    odom.twist.twist.angular.z = state.omega * odometry.angularScale();
    if (io.odom.wanted())
    {
      io.odom.pub.publish(odom);
    }

    nav_msgs::Odometry& truth = io.ground_truth_msg;
    truth.header.stamp = stamp;
    truth.pose.pose.position.x = state.ground_truth.x;
    truth.pose.pose.position.y = state.ground_truth.y;
    truth.pose.pose.orientation = yawToQuaternion(state.ground_truth.theta);
    truth.twist.twist.linear.x = state.v;
    truth.twist.twist.angular.z = state.omega;
    if (io.ground_truth.wanted())
    {
      io.ground_truth.pub.publish(truth);
    }

    geometry_msgs::TransformStamped& t = transforms_.transforms[i];
    t.header.stamp = stamp;
    t.transform.translation.x = odom_pose.x;
    t.transform.translation.y = odom_pose.y;
    t.transform.rotation = odom.pose.pose.orientation;
  }
  if (tf_pub_.wanted())
  {
    tf_pub_.pub.publish(transforms_);
  }
}

void SimulatorRos::publishCollisions()
{
  std_msgs::UInt32 count;
  count.data = static_cast<uint32_t>(sim_->collisionCount());
  collisions_pub_.publish(count);
}

void SimulatorRos::publishDiagnostics()
{
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - rtf_wall_start_).count();
  if (wall > 0.0 && !lockstep_)
  {
    real_time_factor_ = (sim_->time() - rtf_sim_start_) / wall;
  }
  rtf_wall_start_ = now;
  rtf_sim_start_ = sim_->time();

  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = toRosTime(sim_->time());
  diagnostic_msgs::DiagnosticStatus global;
  global.name = "amigobot_sim: simulator";
  global.hardware_id = "amigobot_sim";
  global.level = diagnostic_msgs::DiagnosticStatus::OK;
  global.message = "running";
  if (sim_->collisionCount() > 0)
  {
    global.level = diagnostic_msgs::DiagnosticStatus::WARN;
    global.message = str(sim_->collisionCount()) + " collisions";
  }
  else if (!lockstep_ && rate_factor_ > 0.0 && real_time_factor_ < 0.9 * rate_factor_)
  {
    global.level = diagnostic_msgs::DiagnosticStatus::WARN;
    global.message = "slower than requested";
  }
  global.values.push_back(keyValue("sim_time", str(sim_->time())));
  global.values.push_back(keyValue("real_time_factor", str(real_time_factor_)));
  global.values.push_back(keyValue("requested_rate_factor", lockstep_ ? "lockstep" : str(rate_factor_)));
  global.values.push_back(keyValue("collisions", str(sim_->collisionCount())));
  global.values.push_back(keyValue("robots", str(sim_->robotCount())));
  array.status.push_back(global);
  for (size_t i = 0; i < io_.size(); ++i)
  {
    const RobotState& state = sim_->state(i);
    diagnostic_msgs::DiagnosticStatus status;
    status.name = "amigobot_sim: " + io_[i].name;
    status.hardware_id = io_[i].name;
    status.level = diagnostic_msgs::DiagnosticStatus::OK;
    status.message = "ok";
    if (state.in_contact)
    {
      status.level = diagnostic_msgs::DiagnosticStatus::ERROR;
      status.message = "in contact (stalled)";
    }
    else if (!state.motors_enabled)
    {
      status.level = diagnostic_msgs::DiagnosticStatus::WARN;
      status.message = "motors disabled";
    }
    else if (state.watchdog_stopped && state.last_command_time >= 0.0)
    {
      status.level = diagnostic_msgs::DiagnosticStatus::WARN;
      status.message =
          "stopped by the watchdog: no cmd_vel for more than " + str(sim_->config().watchdog_timeout) + " s";
    }
    else if (state.last_command_time < 0.0)
    {
      status.message = "idle: no cmd_vel yet";
    }
    status.values.push_back(keyValue("collisions", str(state.collisions)));
    status.values.push_back(keyValue("watchdog_stops", str(state.watchdog_stops)));
    status.values.push_back(keyValue("rejected_commands", str(state.rejected_commands)));
    status.values.push_back(keyValue("motors_enabled", state.motors_enabled ? "true" : "false"));
    status.values.push_back(keyValue("linear_velocity", str(state.v)));
    status.values.push_back(keyValue("angular_velocity", str(state.omega)));
    array.status.push_back(status);
  }
  diagnostics_pub_.publish(array);
}

}  // namespace amigobot_sim
