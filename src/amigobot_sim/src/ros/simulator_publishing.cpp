// What SimulatorRos publishes: the topics advertised (advertise), the latched and static data (/map, the static
// transforms, ~collisions, ~closest_wall), and after steps /clock, the robots' states (odom, ground_truth, /tf),
// sonar ranges and /diagnostics. When each is sent is the stepping's (simulator_start.cpp, sync_stepping.cpp).
#include <cmath>
#include <limits>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>
#include <std_msgs/UInt32.h>

#include "amigobot_sim/ros/simulator_ros.h"

#include <formation_control/ros/diagnostics.h>

namespace amigobot_sim
{
using formation_control::keyValue;
using formation_control::toText;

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

void setDiagonal(boost::array<double, 36>& covariance, const std::array<double, 6>& diagonal)
{
  covariance.fill(0.0);
  for (size_t i = 0; i < 6; ++i)
  {
    covariance[i * 7] = diagonal[i];
  }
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
    io.cmd_vel_applied = advertiseCounted<geometry_msgs::Twist>(robot_nh, "cmd_vel_applied", queue);
    io.cmd_vel_applied_key = io.cmd_vel_applied.pub.getTopic();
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

void SimulatorRos::publishClock()
{
  rosgraph_msgs::Clock clock;
  clock.clock = toRosTime(sim_->time());
  clock_pub_.publish(clock);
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
      ++tf_sent_;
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
        ++tf_sent_;
      }
    }
  }
}

void SimulatorRos::publishSonar()
{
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
    global.message = toText(sim_->collisionCount()) + " collisions";
  }
  else if (!options_.lockstep && options_.rate_factor > 0.0 && real_time_factor_ < 0.9 * options_.rate_factor)
  {
    global.level = diagnostic_msgs::DiagnosticStatus::WARN;
    global.message = "slower than requested";
  }
  global.values.push_back(keyValue("sim_time", toText(sim_->time())));
  global.values.push_back(keyValue("real_time_factor", toText(real_time_factor_)));
  global.values.push_back(
      keyValue("requested_rate_factor", options_.lockstep ? "lockstep" : toText(options_.rate_factor)));
  global.values.push_back(keyValue("collisions", toText(sim_->collisionCount())));
  global.values.push_back(keyValue("robots", toText(sim_->robotCount())));
  size_t failed = 0;
  for (size_t i = 0; i < sim_->robotCount(); ++i)
  {
    failed += sim_->active(i) ? 0 : 1;
  }
  global.values.push_back(keyValue("failed_robots", toText(failed)));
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
                       " by ~fail_robot at t = " + toText(state.failed_at) + " s): its topics are silent";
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
          "stopped by the watchdog: no cmd_vel for more than " + toText(sim_->config().watchdog_timeout) + " s";
    }
    else if (state.last_command_time < 0.0)
    {
      status.message = "idle: no cmd_vel yet";
    }
    status.values.push_back(keyValue("collisions", toText(state.collisions)));
    status.values.push_back(keyValue("closest_wall", toText(state.closest_wall)));
    status.values.push_back(keyValue("watchdog_stops", toText(state.watchdog_stops)));
    status.values.push_back(keyValue("rejected_commands", toText(state.rejected_commands)));
    status.values.push_back(keyValue("motors_enabled", state.motors_enabled ? "true" : "false"));
    status.values.push_back(keyValue("condition", conditionName(state.condition)));
    status.values.push_back(keyValue("failures", toText(state.failures)));
    status.values.push_back(keyValue("linear_velocity", toText(state.v)));
    status.values.push_back(keyValue("angular_velocity", toText(state.omega)));
    array.status.push_back(status);
  }
  diagnostics_pub_.publish(array);
}

}  // namespace amigobot_sim
