#include "amigobot_sim/ros/simulator_ros.h"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/network.h>
#include <ros/package.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>
#include <std_msgs/UInt32.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include "amigobot_sim/scenario.h"

namespace amigobot_sim
{
namespace
{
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

// The ROS layer's one validation helper: reads private parameters with type checks and collects every problem
// with the parameter's full name. A missing parameter keeps the default; a present one of the wrong type is an
// error (never the default). Range rules are SimOptions::validate's.
class ParamReader
{
public:
  explicit ParamReader(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  /// The raw value if the parameter is set.
  bool raw(const std::string& name, XmlRpc::XmlRpcValue& value) const { return pnh_.getParam(name, value); }
  void number(const std::string& name, double& value)
  {
    XmlRpc::XmlRpcValue raw;
    if (!pnh_.getParam(name, raw))
    {
      return;
    }
    double read = 0.0;
    if (!asNumber(raw, read) || !std::isfinite(read))
    {
      fail(name, "must be a finite number");
      return;
    }
    value = read;
  }
  void boolean(const std::string& name, bool& value)
  {
    XmlRpc::XmlRpcValue raw;
    if (!pnh_.getParam(name, raw))
    {
      return;
    }
    if (raw.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
    {
      fail(name, "must be true or false");
      return;
    }
    value = static_cast<bool>(raw);
  }
  void text(const std::string& name, std::string& value)
  {
    XmlRpc::XmlRpcValue raw;
    if (!pnh_.getParam(name, raw))
    {
      return;
    }
    if (raw.getType() != XmlRpc::XmlRpcValue::TypeString)
    {
      fail(name, "must be a string");
      return;
    }
    value = static_cast<std::string>(raw);
  }
  void texts(const std::string& name, std::vector<std::string>& value)
  {
    XmlRpc::XmlRpcValue raw;
    if (!pnh_.getParam(name, raw))
    {
      return;
    }
    std::vector<std::string> read;
    for (int i = 0; raw.getType() == XmlRpc::XmlRpcValue::TypeArray && i < raw.size(); ++i)
    {
      if (raw[i].getType() != XmlRpc::XmlRpcValue::TypeString)
      {
        break;
      }
      read.push_back(static_cast<std::string>(raw[i]));
    }
    if (raw.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<int>(read.size()) != raw.size())
    {
      fail(name, "must be a list of strings");
      return;
    }
    value = read;
  }
  void fail(const std::string& name, const std::string& rule)
  {
    errors_ << "parameter " << resolve(name) << " " << rule << "\n";
  }
  std::string resolve(const std::string& name) const { return pnh_.resolveName(name); }
  std::string errors() const { return errors_.str(); }

private:
  ros::NodeHandle pnh_;
  std::ostringstream errors_;
};

void readLimitsMap(ParamReader& params, MotionLimits& limits)
{
  XmlRpc::XmlRpcValue raw;
  if (!params.raw("limits", raw))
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
    double value = 0.0;
    if (field == fields.end())
    {
      params.fail("limits/" + entry.first,
                  "is unknown (expected max_linear_speed, max_angular_speed, max_linear_acceleration, "
                  "max_angular_acceleration)");
    }
    else if (!asNumber(entry.second, value) || !(value > 0.0) || !std::isfinite(value))
    {
      params.fail("limits/" + entry.first, "must be a positive number");
    }
    else
    {
      *field->second = value;
    }
  }
}

void readOdometryNoise(ParamReader& params, OdometryNoise& noise)
{
  XmlRpc::XmlRpcValue raw;
  if (!params.raw("odometry_noise", raw))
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
    double value = 0.0;
    if (field == fields.end())
    {
      params.fail(name,
                  "is unknown (expected enabled, linear_variance_per_meter, linear_variance_per_radian, "
                  "angular_variance_per_radian, angular_variance_per_meter, linear_scale_error_std, "
                  "angular_scale_error_std)");
    }
    else if (!asNumber(entry.second, value) || !(value >= 0.0) || !std::isfinite(value))
    {
      params.fail(name, "must be a number >= 0");
    }
    else
    {
      *field->second = value;
    }
  }
}

void readFiringOrder(ParamReader& params, SonarConfig& sonar)
{
  XmlRpc::XmlRpcValue raw;
  if (!params.raw("sonar_firing_order", raw))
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
void readStartGate(ParamReader& params, StartGateOptions& start)
{
  params.boolean("start_paused", start.start_paused);
  params.number("start_timeout", start.start_timeout);
  XmlRpc::XmlRpcValue raw;
  if (params.raw("wait_for_robot_subscribers", raw))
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
  if (!params.raw("wait_for_subscribers", raw))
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

template <typename M>
SimulatorRos::CountedPublisher SimulatorRos::advertiseCounted(ros::NodeHandle& nh, const std::string& topic,
                                                              uint32_t queue_size)
{
  CountedPublisher counted;
  auto subscribers = counted.subscribers;
  counted.pub = nh.advertise<M>(
      topic, queue_size, [subscribers](const ros::SingleSubscriberPublisher&) { ++*subscribers; },
      [subscribers](const ros::SingleSubscriberPublisher&) { --*subscribers; });
  own_subscriber_counts_[counted.pub.getTopic()] = subscribers;
  return counted;
}

SimulatorRos::SimulatorRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : nh_(nh), pnh_(pnh) {}

SimulatorRos::~SimulatorRos()
{
  stop();
}

bool SimulatorRos::readParameters(SimOptions& options, std::string& error)
{
  ParamReader params(pnh_);
  SimulatorConfig& config = options.simulator;
  std::string scenario_file;
  std::string scenario_world;  // the spec's scenario.world, as written
  params.text("scenario", scenario_file);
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
  params.number("step", config.step);
  params.number("watchdog_timeout", config.watchdog_timeout);
  params.number("rate_factor", options.rate_factor);
  params.number("publish_rate", options.publish_rate);
  params.number("seed", options.seed);
  params.number("sonar_rate", config.sonar.rate);
  params.number("sonar_beam_width_deg", options.sonar_beam_width_deg);
  params.number("sonar_ray_spacing_deg", options.sonar_ray_spacing_deg);
  params.number("sonar_max_range", config.sonar.max_range);
  params.number("sonar_min_range", config.sonar.min_range);
  params.number("sonar_noise_std", config.sonar.range_noise_std);
  params.boolean("sonar_sequential", config.sonar.sequential);
  params.boolean("lockstep", options.lockstep);
  params.boolean("sync", options.sync);
  params.number("sync_period", options.sync_period);
  params.number("sync_timeout", options.sync_timeout);
  params.texts("sync_nodes", options.sync_nodes);
  params.boolean("motors_enabled", config.motors_enabled);
  params.text("world", options.world_file);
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
  params.text("map_frame", options.map_frame);
  // Type errors first, then the range rules of the core (a parameter with a type error keeps its default there,
  // so it is reported once).
  std::string problems = params.errors();
  std::istringstream rules(options.validate());
  for (std::string line; std::getline(rules, line);)
  {
    problems += "parameter " + pnh_.getNamespace() + "/" + line + "\n";
  }
  if (!problems.empty())
  {
    problems.pop_back();  // the last newline
    error = problems;
    return false;
  }
  options.applyDerived();
  return true;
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

void SimulatorRos::advertise()
{
  const SimulatorConfig& config = sim_->config();
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("/map", 1, true);
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  collisions_pub_ = pnh_.advertise<std_msgs::UInt32>("collisions", 1, true);
  closest_wall_pub_ = pnh_.advertise<std_msgs::Float64>("closest_wall", 1, true);
  tf_pub_ = advertiseCounted<tf2_msgs::TFMessage>(nh_, "/tf", 100);
  static_broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  io_.resize(sim_->robotCount());
  transforms_.transforms.resize(sim_->robotCount());
  for (size_t i = 0; i < sim_->robotCount(); ++i)
  {
    RobotIo& io = io_[i];
    io.name = sim_->spec(i).name;
    ros::NodeHandle robot_nh(nh_, io.name);
    // Flat out in sync mode a recorder or a checker (not in the loop) may lag: deep queues, so that it loses nothing.
    const uint32_t queue = options_.sync ? 1000 : 10;
    io.odom = advertiseCounted<nav_msgs::Odometry>(robot_nh, "odom", queue);
    io.ground_truth = advertiseCounted<nav_msgs::Odometry>(robot_nh, "ground_truth", queue);
    for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
    {
      io.sonar[k] = advertiseCounted<sensor_msgs::Range>(robot_nh, "sonar/" + std::to_string(k), queue);
      sensor_msgs::Range& range = io.range_msgs[k];
      range.header.frame_id = io.name + "/sonar_" + std::to_string(k);
      range.radiation_type = sensor_msgs::Range::ULTRASOUND;
      range.field_of_view = static_cast<float>(config.sonar.beam_width);
      range.min_range = static_cast<float>(config.sonar.min_range);
      range.max_range = static_cast<float>(config.sonar.max_range);
    }
    io.odom_key = io.odom.pub.getTopic();
    io.ground_truth_key = io.ground_truth.pub.getTopic();
    io.sonar_key = robot_nh.resolveName("sonar");
    io.cmd_vel_key = robot_nh.resolveName("cmd_vel");
    io.cmd_vel = robot_nh.subscribe<geometry_msgs::Twist>(
        "cmd_vel", 10, [this, i](const geometry_msgs::Twist::ConstPtr& msg) { onCommand(i, msg); }, ros::VoidConstPtr(),
        ros::TransportHints().tcpNoDelay());
    io.enable_motors = robot_nh.advertiseService<std_srvs::SetBool::Request, std_srvs::SetBool::Response>(
        "enable_motors", [this, i](std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
          return onEnableMotors(i, req, res);
        });
    const bool noisy = config.odometry_noise.enabled;
    io.odom_msg.header.frame_id = io.name + "/odom";
    io.odom_msg.child_frame_id = io.name + "/base_link";
    setDiagonal(io.odom_msg.twist.covariance,
                {noisy ? 1e-4 : 1e-9, 1e-9, 1e6, 1e6, 1e6, noisy ? 1e-3 : 1e-9});  // vy is known to be 0
    io.ground_truth_msg.header.frame_id = options_.map_frame;
    io.ground_truth_msg.child_frame_id = io.name + "/base_link";
    transforms_.transforms[i].header.frame_id = io.name + "/odom";
    transforms_.transforms[i].child_frame_id = io.name + "/base_link";
  }
  reset_srv_ = pnh_.advertiseService("reset", &SimulatorRos::onReset, this);
  set_pose_srv_ = pnh_.advertiseService("set_pose", &SimulatorRos::onSetPose, this);
  step_srv_ = pnh_.advertiseService("step", &SimulatorRos::onStep, this);
  fail_robot_srv_ = pnh_.advertiseService("fail_robot", &SimulatorRos::onFailRobot, this);
  revive_robot_srv_ = pnh_.advertiseService("revive_robot", &SimulatorRos::onReviveRobot, this);
  if (options_.sync)
  {
    setUpSync();
  }
}

namespace
{
/// A fail/revive request's answer: the core's result in the response, and in the log (a refusal as an error).
template <typename Response>
bool answer(const RequestResult& result, Response* res, ros::console::levels::Level done_level)
{
  res->success = result.success;
  res->message = result.message;
  if (result.success)
  {
    ROS_LOG(done_level, ROSCONSOLE_DEFAULT_NAME, "amigobot_sim: %s", result.message.c_str());
  }
  else
  {
    ROS_ERROR("amigobot_sim: refused: %s", result.message.c_str());
  }
  return true;
}
}  // namespace

bool SimulatorRos::onFailRobot(FailRobot::Request& req, FailRobot::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  return answer(sim_->failRobot(req.robot, req.mode), &res, ros::console::levels::Warn);
}

bool SimulatorRos::onReviveRobot(ReviveRobot::Request& req, ReviveRobot::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  return answer(sim_->reviveRobot(req.robot, req.pose), &res, ros::console::levels::Info);
}

std::vector<std::string> SimulatorRos::activeRobotNames() const
{
  std::vector<std::string> names;
  for (size_t i = 0; i < io_.size(); ++i)
  {
    if (sim_->active(i))
    {
      names.push_back(io_[i].name);
    }
  }
  return names;
}

bool SimulatorRos::onEnableMotors(size_t robot, std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  if (!sim_->active(robot))
  {
    res.success = false;
    res.message = io_[robot].name + " is " + conditionName(sim_->condition(robot)) + " (~fail_robot): revive it first";
    ROS_ERROR("amigobot_sim: enable_motors refused: %s", res.message.c_str());
    return true;
  }
  sim_->setMotorsEnabled(robot, req.data);
  res.success = true;
  res.message = io_[robot].name + (req.data ? ": motors enabled" : ": motors disabled");
  ROS_INFO("amigobot_sim: %s", res.message.c_str());
  return true;
}

bool SimulatorRos::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  StepLock::CallbackLock lock(lock_);
  sim_->resetRobots();
  ROS_INFO("amigobot_sim: robots reset to their initial poses at t = %.3f s", sim_->time());
  publishStates();
  return true;
}

bool SimulatorRos::onSetPose(SetPose::Request& req, SetPose::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  const long index = sim_->find(req.robot);
  if (index < 0)
  {
    res.success = false;
    res.message = "unknown robot '" + req.robot + "'";
  }
  else if (!sim_->active(static_cast<size_t>(index)))
  {
    res.success = false;
    res.message = req.robot + " is " + conditionName(sim_->condition(static_cast<size_t>(index))) +
                  " (~fail_robot): revive it, with a pose if need be (~revive_robot)";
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
}

bool SimulatorRos::onStep(Step::Request& req, Step::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  uint64_t steps = req.steps;
  if (steps == 0 && std::isfinite(req.duration) && req.duration > 0.0)
  {
    steps = static_cast<uint64_t>(std::llround(req.duration / sim_->config().step));
  }
  if (!options_.lockstep)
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
    t.header.frame_id = options_.map_frame;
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
  map.header.frame_id = options_.map_frame;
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
  {
    StepLock::CallbackLock lock(lock_);
    if (!sim_->setCommand(robot, msg->linear.x, msg->angular.z))
    {
      ROS_ERROR_THROTTLE(1.0,
                         "amigobot_sim: %s: rejected cmd_vel with a non-finite value (linear.x %f, angular.z %f);"
                         " stopping the robot",
                         io_[robot].name.c_str(), msg->linear.x, msg->angular.z);
    }
    sync_gate_.onMessage(io_[robot].cmd_vel_key);
  }
  if (options_.sync && pacer_)
  {
    pacer_->notify();
  }
}

void SimulatorRos::start()
{
  if (!sim_ || pacer_ || options_.lockstep)
  {
    return;
  }
  Pacer::Hooks hooks;
  hooks.sim_time = [this] { return sim_->time(); };
  hooks.step = [this] { stepAndPublish(); };
  hooks.keep_running = [] { return ros::ok(); };
  hooks.before_start = [this] { return waitForStart(); };
  if (options_.sync)
  {
    Pacer::SyncHooks sync;
    sync.period_answered = [this](std::string* missing) { return periodAnswered(missing); };
    sync.step_period = [this] { stepPeriod(); };
    sync.on_timeout = [this](const std::string& missing) { onSyncTimeout(missing); };
    sync.period = options_.sync_period;
    sync.timeout = options_.sync_timeout;
    pacer_ =
        std::make_unique<Pacer>(lock_, sim_->config().step, options_.rate_factor, std::move(hooks), std::move(sync));
  }
  else
  {
    pacer_ = std::make_unique<Pacer>(lock_, sim_->config().step, options_.rate_factor, std::move(hooks));
  }
  pacer_->start();
}

void SimulatorRos::stop()
{
  if (pacer_)
  {
    pacer_->stop();
  }
}

void SimulatorRos::setCommand(size_t robot, double v, double omega)
{
  StepLock::CallbackLock lock(lock_);
  sim_->setCommand(robot, v, omega);
}

void SimulatorRos::runSteps(uint64_t n)
{
  std::lock_guard<std::mutex> lock(lock_.mutex());
  for (uint64_t k = 0; k < n; ++k)
  {
    stepAndPublish();
  }
}

bool SimulatorRos::waitForStart()
{
  using Clock = std::chrono::steady_clock;
  if (options_.start.start_paused)
  {
    // The requirements of the robots not failed: a robot failed while the clock is held (by ~fail_robot, which
    // is served during the wait) publishes nothing, so nobody needs to listen to it, and per_robot counts only
    // the others; revived before the start, it is waited for again.
    std::vector<std::string> active_names;
    std::vector<std::string> topics;
    std::string listing;
    auto requirementsNow = [&]() {
      std::vector<SubscriberRequirement> requirements;
      {
        StepLock::CallbackLock lock(lock_);
        active_names = activeRobotNames();
      }
      requirements = expandRequirements(options_.start, active_names);
      topics.clear();
      listing.clear();
      for (SubscriberRequirement& requirement : requirements)
      {
        requirement.topic = nh_.resolveName(requirement.topic);
        topics.push_back(requirement.topic);
        listing += (listing.empty() ? "" : ", ") + requirement.topic + " " + std::to_string(requirement.minimum);
      }
      return requirements;
    };
    StartGate gate(requirementsNow(), options_.start.start_timeout, options_.start.report_period);
    std::vector<std::string> waited_for = active_names;
    ROS_INFO("amigobot_sim: start paused: /clock held at 0 until these topics have connected subscribers: %s",
             listing.c_str());
    const Clock::time_point began = Clock::now();
    const Clock::duration poll_period = std::chrono::milliseconds(50);
    while (true)
    {
      if (!pacer_->running() || !ros::ok())
      {
        return false;
      }
      publishClock();  // at 0: nodes that wait for a valid time see that time is simulated
      gate.setRequirements(requirementsNow());
      if (active_names != waited_for)
      {
        waited_for = active_names;
        ROS_INFO("amigobot_sim: start paused: a robot was failed or revived; now waiting for: %s",
                 listing.empty() ? "nothing" : listing.c_str());
      }
      const double elapsed = std::chrono::duration<double>(Clock::now() - began).count();
      std::string report;
      const StartGate::Verdict verdict = gate.update(elapsed, countSubscribers(topics), report);
      if (verdict == StartGate::Verdict::START)
      {
        ROS_INFO("amigobot_sim: every required subscriber connected after %.2f s (wall); the clock starts", elapsed);
        break;
      }
      if (verdict == StartGate::Verdict::GIVE_UP)
      {
        ROS_FATAL("amigobot_sim: %s", report.c_str());
        start_failed_ = true;
        ros::requestShutdown();
        return false;
      }
      if (!report.empty())
      {
        ROS_INFO("amigobot_sim: %s", report.c_str());
      }
      std::this_thread::sleep_for(poll_period);
    }
  }
  std::lock_guard<std::mutex> lock(lock_.mutex());
  rtf_wall_start_ = Clock::now();
  rtf_sim_start_ = sim_->time();
  publishStates();  // the initial state, stamped with the start time, before the first step
  if (options_.sync)
  {
    publishSyncAnswer();  // period 0: the initial state
  }
  return true;
}

std::vector<int> SimulatorRos::countSubscribers(const std::vector<std::string>& topics)
{
  std::vector<int> counts(topics.size(), 0);
  std::set<std::string> foreign;
  for (size_t k = 0; k < topics.size(); ++k)
  {
    const auto own = own_subscriber_counts_.find(topics[k]);
    if (own != own_subscriber_counts_.end())
    {
      counts[k] = own->second->load();
    }
    else
    {
      foreign.insert(topics[k]);
    }
  }
  if (foreign.empty())
  {
    return counts;
  }
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, false))
  {
    return counts;  // no master answer this time: not ready
  }
  // Publishers per foreign topic, then each publisher's outgoing connections (bus info: [id, destination,
  // direction, transport, topic, connected, ...]) per topic.
  std::map<std::string, std::vector<std::string>> publishers;
  XmlRpc::XmlRpcValue& publications = payload[0];
  for (int i = 0; i < publications.size(); ++i)
  {
    const std::string topic = static_cast<std::string>(publications[i][0]);
    if (foreign.count(topic))
    {
      for (int j = 0; j < publications[i][1].size(); ++j)
      {
        publishers[topic].push_back(static_cast<std::string>(publications[i][1][j]));
      }
    }
  }
  std::map<std::string, std::map<std::string, int>> links;  // node -> topic -> outgoing connections
  for (const auto& entry : publishers)
  {
    for (const std::string& node : entry.second)
    {
      if (links.count(node))
      {
        continue;
      }
      std::map<std::string, int>& node_links = links[node];
      XmlRpc::XmlRpcValue lookup_args, lookup_result, uri;
      lookup_args[0] = ros::this_node::getName();
      lookup_args[1] = node;
      std::string host;
      uint32_t port = 0;
      if (!ros::master::execute("lookupNode", lookup_args, lookup_result, uri, false) ||
          !ros::network::splitURI(static_cast<std::string>(uri), host, port))
      {
        continue;
      }
      XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
      XmlRpc::XmlRpcValue info_args, info;
      info_args[0] = ros::this_node::getName();
      if (!client.execute("getBusInfo", info_args, info) || client.isFault() ||
          info.getType() != XmlRpc::XmlRpcValue::TypeArray || info.size() < 3 ||
          info[2].getType() != XmlRpc::XmlRpcValue::TypeArray)
      {
        continue;
      }
      for (int i = 0; i < info[2].size(); ++i)
      {
        XmlRpc::XmlRpcValue& connection = info[2][i];
        if (connection.getType() != XmlRpc::XmlRpcValue::TypeArray || connection.size() < 5 ||
            connection[2].getType() != XmlRpc::XmlRpcValue::TypeString ||
            connection[4].getType() != XmlRpc::XmlRpcValue::TypeString)
        {
          continue;
        }
        const bool connected = connection.size() < 6 || connection[5].getType() != XmlRpc::XmlRpcValue::TypeBoolean ||
                               static_cast<bool>(connection[5]);
        if (static_cast<std::string>(connection[2]) == "o" && connected)
        {
          ++node_links[static_cast<std::string>(connection[4])];
        }
      }
    }
  }
  for (size_t k = 0; k < topics.size(); ++k)
  {
    const auto entry = publishers.find(topics[k]);
    if (!foreign.count(topics[k]) || entry == publishers.end())
    {
      continue;
    }
    int smallest = std::numeric_limits<int>::max();
    for (const std::string& node : entry->second)
    {
      const auto& node_links = links[node];
      const auto count = node_links.find(topics[k]);
      smallest = std::min(smallest, count == node_links.end() ? 0 : count->second);
    }
    counts[k] = smallest;
  }
  return counts;
}

void SimulatorRos::publishClock()
{
  rosgraph_msgs::Clock clock;
  clock.clock = toRosTime(sim_->time());
  clock_pub_.publish(clock);
}

void SimulatorRos::stepAndPublish()
{
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  sim_->step();
  const auto t1 = Clock::now();
  publishClock();
  if (!options_.sync && sim_->stepCount() % publish_every_ == 0)
  {
    publishStates();  // in sync mode at the end of each period instead (stepPeriod)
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
    ++io.sonar_sent;
  }
  if (!sim_->lastCollisions().empty())
  {
    for (const CollisionEvent& event : sim_->lastCollisions())
    {
      ROS_WARN("amigobot_sim: collision at t = %.3f s: %s hit %s", event.time, io_[event.robot].name.c_str(),
               event.other < 0 ? "a wall" : io_[static_cast<size_t>(event.other)].name.c_str());
    }
    publishCollisions();
    publishClosestWall(true);
  }
  publishClosestWall(false);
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
    if (!sim_->active(i))
    {
      continue;  // a failed robot is silent: no odom, ground truth or tf (its last transform stays as it was)
    }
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
      ++io.odom_sent;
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
      ++io.ground_truth_sent;
    }

    geometry_msgs::TransformStamped& t = transforms_.transforms[i];
    t.header.stamp = stamp;
    t.transform.translation.x = odom_pose.x;
    t.transform.translation.y = odom_pose.y;
    t.transform.rotation = odom.pose.pose.orientation;
  }
  if (tf_pub_.wanted())
  {
    bool all_active = true;
    for (size_t i = 0; i < io_.size(); ++i)
    {
      all_active = all_active && sim_->active(i);
    }
    if (all_active)
    {
      tf_pub_.pub.publish(transforms_);
    }
    else
    {
      tf2_msgs::TFMessage active;
      for (size_t i = 0; i < io_.size(); ++i)
      {
        if (sim_->active(i))
        {
          active.transforms.push_back(transforms_.transforms[i]);
        }
      }
      if (!active.transforms.empty())
      {
        tf_pub_.pub.publish(active);
      }
    }
  }
}

void SimulatorRos::publishClosestWall(bool always)
{
  double closest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < sim_->robotCount(); ++i)
  {
    closest = std::min(closest, sim_->state(i).closest_wall);
  }
  // Latched, and sent again only when it drops by a millimetre: a checker reads the run's closest approach.
  if (always || closest < published_closest_wall_ - 1e-3)
  {
    published_closest_wall_ = closest;
    std_msgs::Float64 msg;
    msg.data = closest;
    closest_wall_pub_.publish(msg);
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
  if (wall > 0.0 && !options_.lockstep)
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
  else if (!options_.lockstep && options_.rate_factor > 0.0 && real_time_factor_ < 0.9 * options_.rate_factor)
  {
    global.level = diagnostic_msgs::DiagnosticStatus::WARN;
    global.message = "slower than requested";
  }
  global.values.push_back(keyValue("sim_time", str(sim_->time())));
  global.values.push_back(keyValue("real_time_factor", str(real_time_factor_)));
  global.values.push_back(
      keyValue("requested_rate_factor", options_.lockstep ? "lockstep" : str(options_.rate_factor)));
  global.values.push_back(keyValue("collisions", str(sim_->collisionCount())));
  global.values.push_back(keyValue("robots", str(sim_->robotCount())));
  size_t failed = 0;
  for (size_t i = 0; i < sim_->robotCount(); ++i)
  {
    failed += sim_->active(i) ? 0 : 1;
  }
  global.values.push_back(keyValue("failed_robots", str(failed)));
  array.status.push_back(global);
  for (size_t i = 0; i < io_.size(); ++i)
  {
    const RobotState& state = sim_->state(i);
    diagnostic_msgs::DiagnosticStatus status;
    status.name = "amigobot_sim: " + io_[i].name;
    status.hardware_id = io_[i].name;
    status.level = diagnostic_msgs::DiagnosticStatus::OK;
    status.message = "ok";
    if (state.condition != RobotCondition::ACTIVE)
    {
      status.level = diagnostic_msgs::DiagnosticStatus::ERROR;
      status.message = std::string("failed (") + conditionName(state.condition) +
                       " by ~fail_robot at t = " + str(state.failed_at) + " s): its topics are silent";
    }
    else if (state.in_contact)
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
    status.values.push_back(keyValue("closest_wall", str(state.closest_wall)));
    status.values.push_back(keyValue("watchdog_stops", str(state.watchdog_stops)));
    status.values.push_back(keyValue("rejected_commands", str(state.rejected_commands)));
    status.values.push_back(keyValue("motors_enabled", state.motors_enabled ? "true" : "false"));
    status.values.push_back(keyValue("condition", conditionName(state.condition)));
    status.values.push_back(keyValue("failures", str(state.failures)));
    status.values.push_back(keyValue("linear_velocity", str(state.v)));
    status.values.push_back(keyValue("angular_velocity", str(state.omega)));
    array.status.push_back(status);
  }
  diagnostics_pub_.publish(array);
}

}  // namespace amigobot_sim
