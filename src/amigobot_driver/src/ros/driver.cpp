#include "amigobot_driver/ros/driver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <formation_control/ros/diagnostics.h>
#include <formation_control/ros/parameter_reader.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/BatteryState.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/Bool.h>
#include <tf2/LinearMath/Quaternion.h>

namespace amigobot_driver
{
struct Driver::Settings
{
  ClientOptions client;
};

using formation_control::toText;

namespace
{
geometry_msgs::Quaternion yawToQuaternion(double yaw)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  geometry_msgs::Quaternion msg;
  msg.x = q.x();
  msg.y = q.y();
  msg.z = q.z();
  msg.w = q.w();
  return msg;
}

void addValue(diagnostic_msgs::DiagnosticStatus* status, const std::string& key, const std::string& value)
{
  status->values.push_back(formation_control::keyValue(key, value));
}
}  // namespace

Driver::Driver(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(std::move(nh)), pnh_(std::move(pnh))
{
  params_ = robotParamsForSubtype("amigo-sh").value();
}

Driver::~Driver()
{
  diagnostics_timer_.stop();
  if (client_)
  {
    client_->stop();  // stop, ENABLE 0, CLOSE
  }
}

std::string Driver::frame(const std::string& name) const
{
  return robot_.empty() ? name : robot_ + "/" + name;
}

bool Driver::readSettings(Settings* settings, std::string* error)
{
  ClientOptions& c = settings->client;
  formation_control::ParameterReader p(pnh_);
  robot_ = nh_.getNamespace();
  while (!robot_.empty() && robot_.front() == '/')
  {
    robot_.erase(robot_.begin());
  }
  robot_ = p.text("robot", robot_);
  c.port = p.text("port", c.port);
  c.baud = p.integer("baud", c.baud);
  c.cmd_vel_timeout_s = p.number("cmd_vel_timeout", c.cmd_vel_timeout_s);
  c.session.use_vel2 = p.boolean("use_vel2", c.session.use_vel2);
  c.session.carry_remainder = p.boolean("carry_remainder", c.session.carry_remainder);
  const std::vector<double> pose =
      p.numbers("initial_pose", {initial_pose_.begin(), initial_pose_.end()}, 3, "[x, y, theta] (m, m, rad)");
  std::copy(pose.begin(), pose.end(), initial_pose_.begin());
  map_frame_ = p.text("map_frame", map_frame_);
  c.session.subtype_override = p.text("subtype", c.session.subtype_override);
  c.session.switch_baud = p.integer("switch_baud", c.session.switch_baud);
  c.session.sync_timeout_s = p.number("sync_timeout", c.session.sync_timeout_s);
  c.session.link_timeout_s = p.number("link_timeout", c.session.link_timeout_s);
  c.reconnect_delay_s = p.number("reconnect_delay", c.reconnect_delay_s);
  c.session.max_linear_m_s = p.number("max_linear_speed", c.session.max_linear_m_s);
  c.session.max_angular_rad_s = p.number("max_angular_speed", c.session.max_angular_rad_s);
  c.enable_motors_on_connect = p.boolean("enable_motors", c.enable_motors_on_connect);
  c.enable_sonar = p.boolean("enable_sonar", c.enable_sonar);
  publish_tf_ = p.boolean("publish_tf", publish_tf_);
  publish_map_transform_ = p.boolean("publish_map_transform", publish_map_transform_);
  battery_warn_v_ = p.number("battery_warn_voltage", battery_warn_v_);
  battery_error_v_ = p.number("battery_error_voltage", battery_error_v_);
  // Type errors first, then the range rules of the core (ClientOptions::validate; a parameter with a type
  // error keeps its default there, so it is reported once).
  p.failEach(c.validate());
  if (map_frame_.empty())
  {
    p.fail("map_frame", "must not be empty");
  }
  if (!(battery_error_v_ < battery_warn_v_))
  {
    p.fail("battery_error_voltage", "must be below battery_warn_voltage");
  }
  const std::string problems = p.problems();
  if (!problems.empty())
  {
    *error = problems;
    return false;
  }
  cmd_vel_timeout_s_ = c.cmd_vel_timeout_s;
  port_ = c.port;
  return true;
}

bool Driver::start(std::string* error)
{
  Settings settings;
  if (!readSettings(&settings, error))
  {
    return false;
  }
  if (robot_.empty())
  {
    ROS_WARN(
        "amigobot_driver: no robot name (global namespace and no ~robot): frames are unprefixed odom, "
        "base_link, sonar_<k>");
  }
  bool use_sim_time = false;
  if (ros::param::get("/use_sim_time", use_sim_time) && use_sim_time)
  {
    ROS_WARN("amigobot_driver: /use_sim_time is true, but a robot runs in real time; stamps use ROS time");
  }
  ROS_INFO_STREAM("amigobot_driver: robot '"
                  << robot_ << "' on " << settings.client.port << " (baud " << settings.client.baud
                  << "), cmd_vel_timeout " << settings.client.cmd_vel_timeout_s << " s, "
                  << (settings.client.session.use_vel2 ? "VEL2" : "VEL/RVEL")
                  << (settings.client.session.carry_remainder ? " with remainder carrying" :
                                                                " rounded without remainder carrying")
                  << ", initial pose [" << initial_pose_[0] << ", " << initial_pose_[1] << ", " << initial_pose_[2]
                  << "] in " << map_frame_);
  if (!settings.client.session.subtype_override.empty())
  {
    params_ = robotParamsForSubtype(settings.client.session.subtype_override).value();
  }

  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 20);
  cmd_vel_applied_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel_applied", 20);
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    sonar_pubs_[static_cast<size_t>(k)] = nh_.advertise<sensor_msgs::Range>("sonar/" + std::to_string(k), 10);
  }
  battery_pub_ = nh_.advertise<sensor_msgs::BatteryState>("battery", 5);
  motor_state_pub_ = nh_.advertise<std_msgs::Bool>("motor_state", 1, true);
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 5);
  publishStaticTransforms(params_);

  ClientCallbacks callbacks;
  callbacks.on_log = [](LogLevel level, const std::string& message) {
    switch (level)
    {
      case LogLevel::INFO:
        ROS_INFO_STREAM("amigobot_driver: " << message);
        break;
      case LogLevel::WARN:
        ROS_WARN_STREAM("amigobot_driver: " << message);
        break;
      case LogLevel::ERROR:
        ROS_ERROR_STREAM("amigobot_driver: " << message);
        break;
    }
  };
  callbacks.on_connected = [this](const ConnectInfo& info) { onConnected(info); };
  callbacks.on_sip = [this](const SipData& sip, const OdometryIntegrator& odometry, double) { onSip(sip, odometry); };
  try
  {
    client_ = std::make_unique<RobotClient>(settings.client, callbacks);
  }
  catch (const std::exception& e)
  {
    *error = e.what();
    return false;
  }
  cmd_vel_sub_ = nh_.subscribe("cmd_vel", 10, &Driver::onCmdVel, this, ros::TransportHints().tcpNoDelay());
  enable_motors_srv_ = nh_.advertiseService("enable_motors", &Driver::onEnableMotors, this);
  diagnostics_timer_ = nh_.createTimer(ros::Duration(1.0), &Driver::publishDiagnostics, this);
  client_->start();
  return true;
}

void Driver::publishStaticTransforms(const RobotParams& params)
{
  std::vector<geometry_msgs::TransformStamped> transforms;
  const ros::Time now = ros::Time::now();
  geometry_msgs::TransformStamped t;
  t.header.stamp = now;
  t.header.frame_id = map_frame_;
  t.child_frame_id = frame("odom");
  t.transform.translation.x = initial_pose_[0];
  t.transform.translation.y = initial_pose_[1];
  t.transform.rotation = yawToQuaternion(initial_pose_[2]);
  if (publish_map_transform_)
  {
    transforms.push_back(t);
  }
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    const SonarPose& s = params.sonar[static_cast<size_t>(k)];
    t.header.frame_id = frame("base_link");
    t.child_frame_id = frame("sonar_" + std::to_string(k));
    t.transform.translation.x = s.x_m;
    t.transform.translation.y = s.y_m;
    t.transform.rotation = yawToQuaternion(s.heading_rad);
    transforms.push_back(t);
  }
  static_broadcaster_.sendTransform(transforms);
}

void Driver::onConnected(const ConnectInfo& info)
{
  {
    std::lock_guard<std::mutex> lock(sip_mutex_);
    params_ = info.params;
  }
  publishStaticTransforms(info.params);  // sonar poses of the subtype the robot reported
}

void Driver::onCmdVel(const geometry_msgs::Twist::ConstPtr& msg)
{
  if (!std::isfinite(msg->linear.x) || !std::isfinite(msg->angular.z))
  {
    ROS_WARN_THROTTLE(1.0, "amigobot_driver: cmd_vel with NaN/Inf (linear.x %f, angular.z %f) rejected: stopping",
                      msg->linear.x, msg->angular.z);
    publishApplied(client_->command(0.0, 0.0));
    return;
  }
  const VelocityCommand applied = client_->command(msg->linear.x, msg->angular.z);
  publishApplied(applied);
  if (applied.clamped)
  {
    ROS_WARN_THROTTLE(5.0, "amigobot_driver: cmd_vel (%.3f m/s, %.3f rad/s) clamped to (%.3f, %.3f)", msg->linear.x,
                      msg->angular.z, applied.linear_m_s, applied.angular_rad_s);
  }
}

void Driver::publishApplied(const VelocityCommand& applied)
{
  // For the observer, which integrates what the robot was told (a command that found no link sends zeros).
  geometry_msgs::Twist::Ptr msg(new geometry_msgs::Twist);
  msg->linear.x = applied.sent_linear_m_s;
  msg->angular.z = applied.sent_angular_rad_s;
  cmd_vel_applied_pub_.publish(msg);
}

bool Driver::onEnableMotors(std_srvs::SetBool::Request& request, std_srvs::SetBool::Response& response)
{
  response.success = client_->setMotorsEnabled(request.data, &response.message);
  return true;
}

void Driver::onSip(const SipData& sip, const OdometryIntegrator& odometry)
{
  const ros::Time stamp = ros::Time::now();
  RobotParams params;
  bool publish_motor_state = false;
  bool publish_battery = false;
  {
    std::lock_guard<std::mutex> lock(sip_mutex_);
    params = params_;
    have_sip_ = true;
    last_sip_ = sip;
    const int motors = sip.motorsEnabled() ? 1 : 0;
    publish_motor_state = motors != last_motor_state_;
    last_motor_state_ = motors;
    if (last_battery_publish_.isZero() || (stamp - last_battery_publish_).toSec() >= 1.0)
    {
      publish_battery = true;
      last_battery_publish_ = stamp;
    }
  }
  const Pose2D& pose = odometry.pose();
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = frame("odom");
  odom.child_frame_id = frame("base_link");
  odom.pose.pose.position.x = pose.x;
  odom.pose.pose.position.y = pose.y;
  odom.pose.pose.orientation = yawToQuaternion(pose.theta);
  odom.twist.twist.linear.x = odometry.linearVelocity();
  odom.twist.twist.angular.z = odometry.angularVelocity();
  // Planar robot: z, roll and pitch are not observed (large variance); x, y, yaw from wheel odometry.
  const double planar = 1e-3;
  const double unobserved = 1e6;
  for (int i = 0; i < 6; ++i)
  {
    const bool observed = i == 0 || i == 1 || i == 5;
    odom.pose.covariance[static_cast<size_t>(i * 7)] = observed ? planar : unobserved;
    odom.twist.covariance[static_cast<size_t>(i * 7)] = observed ? planar : unobserved;
  }
  odom_pub_.publish(odom);
  if (publish_tf_)
  {
    geometry_msgs::TransformStamped t;
    t.header = odom.header;
    t.child_frame_id = odom.child_frame_id;
    t.transform.translation.x = pose.x;
    t.transform.translation.y = pose.y;
    t.transform.rotation = odom.pose.pose.orientation;
    tf_broadcaster_.sendTransform(t);
  }
  for (size_t i = 0; i < sip.sonar_count; ++i)
  {
    const SonarReading& reading = sip.sonar[i];
    if (reading.transducer >= AMIGOBOT_SONAR_COUNT)
    {
      continue;  // not one of the AmigoBot's 8 (the count is checked by decodeSip; the number is not)
    }
    sensor_msgs::Range range;
    range.header.stamp = stamp;
    range.header.frame_id = frame("sonar_" + std::to_string(reading.transducer));
    range.radiation_type = sensor_msgs::Range::ULTRASOUND;
    range.field_of_view = static_cast<float>(params.sonar_field_of_view_rad);
    range.min_range = static_cast<float>(params.sonar_min_range_m);
    range.max_range = static_cast<float>(params.sonar_max_range_m);
    const double metres = reading.range * params.range_conv_mm / 1000.0;
    // REP 117: +Inf for no echo within range, -Inf for an object closer than the minimum.
    range.range = metres >= params.sonar_max_range_m ? std::numeric_limits<float>::infinity() :
                  metres < params.sonar_min_range_m  ? -std::numeric_limits<float>::infinity() :
                                                       static_cast<float>(metres);
    sonar_pubs_[reading.transducer].publish(range);
  }
  if (publish_motor_state)
  {
    std_msgs::Bool motors;
    motors.data = sip.motorsEnabled();
    motor_state_pub_.publish(motors);
  }
  if (publish_battery)
  {
    sensor_msgs::BatteryState battery;
    battery.header.stamp = stamp;
    battery.voltage = static_cast<float>(sip.batteryVolts());
    battery.current = battery.charge = battery.capacity = battery.design_capacity = battery.percentage =
        std::numeric_limits<float>::quiet_NaN();
    battery.temperature = std::numeric_limits<float>::quiet_NaN();
    battery.power_supply_health = sensor_msgs::BatteryState::POWER_SUPPLY_HEALTH_UNKNOWN;
    battery.power_supply_technology = sensor_msgs::BatteryState::POWER_SUPPLY_TECHNOLOGY_UNKNOWN;
    battery.power_supply_status = !sip.has_charge_state ? sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_UNKNOWN :
                                  sip.charge_state == 0 ? sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_DISCHARGING :
                                  sip.charge_state <= 4 ? sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_CHARGING :
                                                          sensor_msgs::BatteryState::POWER_SUPPLY_STATUS_UNKNOWN;
    battery.present = true;
    battery_pub_.publish(battery);
  }
}

void Driver::publishDiagnostics(const ros::TimerEvent&)
{
  const ClientStatus status = client_->status();
  bool have_sip = false;
  SipData sip;
  uint64_t previous_errors = 0;
  const uint64_t errors = status.link.parser.errors() + status.link.sip_decode_errors;
  {
    std::lock_guard<std::mutex> lock(sip_mutex_);
    have_sip = have_sip_;
    sip = last_sip_;
    previous_errors = last_error_count_;
    last_error_count_ = errors;
  }
  using diagnostic_msgs::DiagnosticStatus;
  const std::string prefix = "amigobot_driver " + (robot_.empty() ? std::string("robot") : robot_) + ": ";
  const std::string hardware_id = status.ever_connected ?
                                      status.info.identity.name + " (" + status.info.identity.robot_class + "/" +
                                          status.info.identity.subtype + ")" :
                                      port_;
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  const bool connected = status.state == LinkState::CONNECTED;

  DiagnosticStatus link;
  link.name = prefix + "connection";
  link.hardware_id = hardware_id;
  link.level = connected                                           ? DiagnosticStatus::OK :
               status.failed_attempts > 0 || status.ever_connected ? DiagnosticStatus::ERROR :
                                                                     DiagnosticStatus::WARN;
  link.message = connected ? "connected" :
                             std::string(linkStateName(status.state)) +
                                 (status.last_error.empty() ? "" : ": " + status.last_error);
  addValue(&link, "port", port_);
  addValue(&link, "state", linkStateName(status.state));
  addValue(&link, "connections", toText(status.connections));
  addValue(&link, "failed attempts since last success", toText(status.failed_attempts));
  if (status.ever_connected)
  {
    addValue(&link, "subtype", status.info.params.subtype);
    addValue(&link, "baud", toText(status.info.baud));
    addValue(&link, "firmware", status.info.has_config ? status.info.config.firmware_version : "(no CONFIG)");
    addValue(&link, "closed a stale session", status.info.closed_stale_session ? "yes" : "no");
  }
  array.status.push_back(link);

  DiagnosticStatus packets;
  packets.name = prefix + "packets";
  packets.hardware_id = hardware_id;
  const bool slow = connected && status.link.sip_rate_hz < 5.0;
  packets.level = !connected                       ? DiagnosticStatus::STALE :
                  slow || errors > previous_errors ? DiagnosticStatus::WARN :
                                                     DiagnosticStatus::OK;
  packets.message = !connected               ? "not connected" :
                    slow                     ? "SIP rate low" :
                    errors > previous_errors ? "packet errors in the last second (line noise or baud?)" :
                                               "ok";
  addValue(&packets, "SIP rate [Hz]", toText(status.link.sip_rate_hz));
  addValue(&packets, "SIPs", toText(status.link.sips));
  addValue(&packets, "bad checksums", toText(status.link.parser.bad_checksums));
  addValue(&packets, "truncated", toText(status.link.parser.truncated));
  addValue(&packets, "bad counts", toText(status.link.parser.bad_counts));
  addValue(&packets, "garbage bytes", toText(status.link.parser.garbage_bytes));
  addValue(&packets, "undecodable SIPs", toText(status.link.sip_decode_errors));
  addValue(&packets, "commands sent", toText(status.link.commands_sent));
  array.status.push_back(packets);

  DiagnosticStatus watchdog;
  watchdog.name = prefix + "cmd_vel watchdog";
  watchdog.hardware_id = hardware_id;
  watchdog.level = status.watchdog_stopped ? DiagnosticStatus::WARN : DiagnosticStatus::OK;
  watchdog.message = status.watchdog_stopped ? "cmd_vel stale: robot stopped" : "ok";
  addValue(&watchdog, "cmd_vel age [s]", std::isfinite(status.command_age_s) ? toText(status.command_age_s) : "never");
  addValue(&watchdog, "cmd_vel_timeout [s]", toText(cmd_vel_timeout_s_));
  addValue(&watchdog, "stops", toText(status.watchdog_stops));
  addValue(&watchdog, "applied linear [m/s]", toText(status.applied.linear_m_s));
  addValue(&watchdog, "applied angular [rad/s]", toText(status.applied.angular_rad_s));
  array.status.push_back(watchdog);

  DiagnosticStatus robot;
  robot.name = prefix + "battery and motors";
  robot.hardware_id = hardware_id;
  if (!have_sip)
  {
    robot.level = DiagnosticStatus::STALE;
    robot.message = "no SIP yet";
  }
  else
  {
    const double volts = sip.batteryVolts();
    robot.level = volts < battery_error_v_ ? DiagnosticStatus::ERROR :
                  volts < battery_warn_v_ || sip.estopPressed() || sip.leftStalled() || sip.rightStalled() ?
                                             DiagnosticStatus::WARN :
                                             DiagnosticStatus::OK;
    robot.message = volts < battery_error_v_                ? "battery critically low" :
                    volts < battery_warn_v_                 ? "battery low" :
                    sip.estopPressed()                      ? "e-stop pressed" :
                    sip.leftStalled() || sip.rightStalled() ? "motor stall" :
                    !sip.motorsEnabled()                    ? "motors disabled" :
                                                              "ok";
    addValue(&robot, "battery [V]", toText(volts));
    addValue(&robot, "motors enabled", sip.motorsEnabled() ? "yes" : "no");
    addValue(&robot, "e-stop", sip.estopPressed() ? "pressed" : "released");
    addValue(&robot, "stall left/right",
             std::string(sip.leftStalled() ? "yes" : "no") + "/" + (sip.rightStalled() ? "yes" : "no"));
  }
  array.status.push_back(robot);
  diagnostics_pub_.publish(array);
}

}  // namespace amigobot_driver
