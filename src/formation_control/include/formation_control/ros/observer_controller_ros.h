// ROS shell of one robot's observer controller: own `odom` and `/platoon/state` in, `cmd_vel` and
// `observer_state` out. Steps once per broadcast; a watchdog stops the robot when inputs go bad.
#ifndef FORMATION_CONTROL_ROS_OBSERVER_CONTROLLER_ROS_H
#define FORMATION_CONTROL_ROS_OBSERVER_CONTROLLER_ROS_H

#include "formation_control/DesignUpdate.h"
#include "formation_control/ObserverState.h"
#include "formation_control/PlatoonState.h"
#include "formation_control/broadcast_tracker.h"
#include "formation_control/observer_controller.h"
#include "formation_control/platoon_functions.h"

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include "formation_control/ros/sync_port.h"

#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>

#include <map>
#include <memory>
#include <string>

namespace formation_control
{
class ObserverControllerRos
{
public:
  /// nh: the robot's namespace (topics odom, cmd_vel, observer_state); pnh: private parameters
  /// (robot, rate [Hz], timeout [s], map_frame, odom_frame, platoon_topic). Throws ConfigurationError.
  ObserverControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh);

private:
  void onPlatoon(const PlatoonState::ConstPtr& msg);
  /// The supervisor's new design (docs/dropout.md): validated now, switched to at the broadcast that carries it.
  void onDesign(const DesignUpdate::ConstPtr& msg);
  /// Runs `design` from now on: its gains, lanes and broadcast protocol; the observer re-initialises at once.
  void useDesign(const Design& design);
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);
  void onStaticTf(const tf2_msgs::TFMessage::ConstPtr& msg);
  void onWatchdog(const ros::TimerEvent& event);
  void watchdog();
  /// One broadcast (at once on the wall clock; in sync mode when its period's inputs are all in).
  void handlePlatoon(const PlatoonState::ConstPtr& msg);
  /// Sync mode: stage 0 (the demand) once the period's odometry and broadcast are in, stage 1 (the observer, the
  /// heartbeat) once the safety layer has answered.
  void onSyncChange();
  /// Sim time, or in sync mode t_k of the period being computed.
  ros::Time now() const;
  void publishCommand(const geometry_msgs::Twist& cmd);
  /// Zero command, observer forgotten (re-initialised on resume), status and diagnostics say why.
  void stop(const std::string& why);
  bool mapHeading(double* theta);
  /// With the safety layer, the state of a step waits for the layer's answer (what it applied).
  void publishState(const ros::Time& stamp, const Vector& y, const ControllerStep& step);
  void flushPendingState();
  void reportStatus();

  ros::NodeHandle nh_;
  std::string robot_;
  int robot_index_ = -1;
  double period_ = 0.05;  ///< nominal control period [s]
  double timeout_ = 0.3;  ///< input age at which the robot stops [s]
  std::string map_frame_, odom_frame_;
  std::unique_ptr<ObserverController> controller_;
  std::unique_ptr<BroadcastTracker> tracker_;  ///< the protocol: validation, order, gaps, jumps
  DesignSwitch design_switch_{""};             ///< the supervisor's designs: which one runs
  ros::Subscriber design_sub_;
  StatusAnnouncer announcer_;

  ros::Subscriber platoon_sub_, odom_sub_, tf_static_sub_;
  ros::Publisher cmd_pub_, state_pub_, diagnostics_pub_;
  ros::Timer watchdog_;
  std::unique_ptr<SyncPort> sync_;
  std::vector<PlatoonState::ConstPtr> pending_broadcasts_;  ///< sync mode: received, not yet used
  std::string odom_key_, platoon_key_, applied_key_;
  ros::Time sync_now_;
  tf2_ros::Buffer static_tf_;

  nav_msgs::Odometry::ConstPtr odom_;
  ros::Time last_odom_receipt_;
  uint32_t last_event_id_ = 0;
  bool running_ = false;
  bool have_map_offset_ = false;
  double map_offset_yaw_ = 0.0;  ///< yaw of map -> odom [rad]
  double map_offset_x_ = 0.0;    ///< translation of map -> odom [m]
  double map_offset_y_ = 0.0;
  // A track: the robot's own lane and projection give its heading error and its nominal command.
  std::shared_ptr<const Track> track_;
  ArcLengthFollower own_arc_;
  double nominal_speed_ = 0.0;  ///< a [m/s]
  /// [s] expected time from a command to the robot (a link's mean delay): the track's feed-forward is taken that far
  /// ahead along the robot's lane, so that a delayed command still turns where the lane turns.
  double command_latency_ = 0.0;
  Limits limits_;
  std::map<std::string, double> lanes_;  ///< this robot's lane q_i [m] in each shape
  std::string status_ = "waiting for the first broadcast";
  /// The sonar safety layer (~applied_topic): what it applied replaces the last step's input in the observer.
  void onApplied(const geometry_msgs::Twist::ConstPtr& msg);
  ros::Subscriber applied_sub_;
  bool awaiting_applied_ = false;
  ObserverState::Ptr pending_state_;  ///< the last step's state until the safety layer's answer
  /// The robot's command path (~robot_applied_topic: a driver's or the simulator's cmd_vel_applied): what it sent
  /// to the robot, quantised as the protocol carries it. Kept until the next step, which integrates it in place of
  /// the last step's input before anything else (so the order in which it and the layer's answer arrive does not
  /// matter).
  void onRobotApplied(const geometry_msgs::Twist::ConstPtr& msg);
  ros::Subscriber robot_applied_sub_;
  std::string robot_applied_key_;
  bool awaiting_robot_applied_ = false;
  geometry_msgs::Twist::ConstPtr robot_applied_;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_OBSERVER_CONTROLLER_ROS_H
