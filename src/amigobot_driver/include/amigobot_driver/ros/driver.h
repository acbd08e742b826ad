// ROS shell of the AmigoBot driver (docs/architecture.md, topics and parameters): cmd_vel in; odom, tf, sonar/<k>,
// battery, motor_state, enable_motors and /diagnostics out. All protocol work is in RobotClient (ROS-free).
#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include "amigobot_driver/robot_client.h"

namespace amigobot_driver
{
class Driver
{
public:
  // nh: the robot's namespace (topics); pnh: private parameters.
  Driver(ros::NodeHandle nh, ros::NodeHandle pnh);
  Driver(const Driver&) = delete;
  Driver& operator=(const Driver&) = delete;
  // Stops the robot, ENABLE 0, CLOSE.
  ~Driver();

  // Reads and validates the parameters, advertises, starts talking to the robot. False with *error (one line
  // per bad parameter) and nothing started otherwise.
  bool start(std::string* error);

private:
  struct Settings;
  bool readSettings(Settings* settings, std::string* error);
  void publishStaticTransforms(const RobotParams& params);
  void onCmdVel(const geometry_msgs::Twist::ConstPtr& msg);
  void publishApplied(const VelocityCommand& applied);
  bool onEnableMotors(std_srvs::SetBool::Request& request, std_srvs::SetBool::Response& response);
  void onSip(const SipData& sip, const OdometryIntegrator& odometry);
  void onConnected(const ConnectInfo& info);
  void publishDiagnostics(const ros::TimerEvent&);
  std::string frame(const std::string& name) const;

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  std::string robot_;
  std::string map_frame_ = "map";
  std::array<double, 3> initial_pose_{};
  bool publish_map_transform_ = true;  // false: a localiser (AMCL, ...) publishes map -> <robot>/odom
  bool publish_tf_ = true;
  double battery_warn_v_ = 11.75;
  double battery_error_v_ = 11.0;
  double cmd_vel_timeout_s_ = 0.5;
  std::string port_;

  ros::Subscriber cmd_vel_sub_;
  ros::Publisher odom_pub_;
  ros::Publisher cmd_vel_applied_pub_;  // what was sent for each cmd_vel (quantised as the protocol carries it)
  std::array<ros::Publisher, AMIGOBOT_SONAR_COUNT> sonar_pubs_;
  ros::Publisher battery_pub_;
  ros::Publisher motor_state_pub_;
  ros::Publisher diagnostics_pub_;
  ros::ServiceServer enable_motors_srv_;
  ros::Timer diagnostics_timer_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  tf2_ros::StaticTransformBroadcaster static_broadcaster_;

  std::mutex sip_mutex_;  // guards the fields below (written by the I/O thread, read by diagnostics)
  RobotParams params_;
  bool have_sip_ = false;
  SipData last_sip_;
  int last_motor_state_ = -1;
  ros::Time last_battery_publish_;
  uint64_t last_error_count_ = 0;

  std::unique_ptr<RobotClient> client_;
};

}  // namespace amigobot_driver
