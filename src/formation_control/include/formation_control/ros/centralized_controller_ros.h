// ROS shell of the centralised baseline: /platoon/state in, u = F S out on every robot's cmd_vel
// (and a per-robot observer_state with an empty z, so monitoring is the same as for the observers).
#ifndef FORMATION_CONTROL_ROS_CENTRALIZED_CONTROLLER_ROS_H
#define FORMATION_CONTROL_ROS_CENTRALIZED_CONTROLLER_ROS_H

#include "formation_control/DesignUpdate.h"
#include "formation_control/PlatoonState.h"
#include "formation_control/broadcast_tracker.h"
#include "formation_control/observer_controller.h"
#include "formation_control/platoon_functions.h"

#include <ros/ros.h>

#include "formation_control/ros/sync_port.h"

#include <memory>
#include <string>
#include <vector>

namespace formation_control
{
class CentralizedControllerRos
{
public:
  /// Private parameters: rate [Hz] (20), timeout [s] (0.3), platoon_topic, command_topic, applied_topic,
  /// command_latency [s] (0), compensate_broadcast_age (false). Throws ConfigurationError.
  CentralizedControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh);

private:
  void onPlatoon(const PlatoonState::ConstPtr& msg);
  /// The supervisor's new design (docs/dropout.md): validated now, switched to at the broadcast that carries it.
  void onDesign(const DesignUpdate::ConstPtr& msg);
  /// Runs `design` (for a subset of the team) from now on; the next broadcast starts a new run.
  void useDesign(const Design& design);
  void onWatchdog(const ros::TimerEvent& event);
  void watchdog();
  void handlePlatoon(const PlatoonState::ConstPtr& msg);
  /// Sync mode: stage 0 (the commands) once the period's broadcast is in, stage 1 once every layer has answered.
  void onSyncChange();
  ros::Time now() const;
  void stop(const std::string& why);
  void publish(const ros::Time& stamp, const std::vector<ControllerStep>& steps, const Vector& s);

  Design design_;                    ///< the design in force
  std::vector<std::string> team_;    ///< every robot (the launch design's): one cmd_vel and observer_state each
  std::vector<int> active_of_team_;  ///< per team robot, its index in design_ (-1: not in it, told to stand still)
  DesignSwitch design_switch_{""};
  ros::Subscriber design_sub_;
  double period_ = 0.05, timeout_ = 0.3;
  /// [s] expected time from a command to the robot (a cmd_vel link's mean delay). When > 0, each robot's track
  /// feed-forward is taken at its slot, ahead by the broadcast's age plus this latency (docs/link_emulator.md).
  double command_latency_ = 0.0;
  /// Behind a link on the broadcast: the feed-forward also ahead by the broadcast's age (now - stamp).
  bool compensate_broadcast_age_ = false;
  std::shared_ptr<const Track> track_;
  std::unique_ptr<CentralizedController> controller_;
  std::unique_ptr<BroadcastTracker> tracker_;  ///< the protocol: validation, order, gaps
  StatusAnnouncer announcer_;
  std::vector<ros::Publisher> cmd_pubs_, state_pubs_;
  ros::Publisher diagnostics_pub_;
  ros::Subscriber platoon_sub_;
  ros::Timer watchdog_;
  std::unique_ptr<SyncPort> sync_;
  std::vector<PlatoonState::ConstPtr> pending_broadcasts_;
  std::string platoon_key_;
  std::vector<std::string> applied_keys_;
  ros::Time sync_now_;
  bool running_ = false;
  std::string status_ = "waiting for the first broadcast";
  uint32_t event_id_ = 0;
  std::vector<ros::Subscriber> applied_subs_;  ///< ~applied_topic: what each robot's safety layer applied
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_CENTRALIZED_CONTROLLER_ROS_H
