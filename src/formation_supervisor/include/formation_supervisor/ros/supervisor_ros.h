// ROS shell of the formation supervisor (docs/dropout.md), on the central machine with the broadcaster: robots'
// poses, controllers' heartbeats (observer_state) and drivers' connection diagnostics in; a new design for the
// robots that remain (or rejoin) out, numbered, on the latched /platoon/design. The decisions are the ROS-free
// Supervisor's, the designs the Redesigner's; this class only wires topics, services, timers and diagnostics.
#ifndef FORMATION_SUPERVISOR_ROS_SUPERVISOR_ROS_H
#define FORMATION_SUPERVISOR_ROS_SUPERVISOR_ROS_H

#include "formation_supervisor/ChangeRobot.h"
#include "formation_supervisor/redesign.h"
#include "formation_supervisor/supervisor.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <formation_control/ros/sync_port.h>
#include <ros/ros.h>

#include <memory>
#include <string>
#include <vector>

namespace formation_supervisor
{
class SupervisorRos
{
public:
  /// Private parameters (docs/dropout.md, "The supervisor"): spec_file (required), on_loss (the spec's
  /// scenario.supervisor.on_loss, else keep_slots), rate [Hz] (20), loss_timeout [s] (1), heartbeat_timeout [s] (1),
  /// monitor_heartbeat (true), rejoin_after [s] (2), rejoin_max_gap [s] (0.5), pose_source (odometry_topic |
  /// pose_topic | ground_truth), odometry_topic_pattern, pose_topic_pattern, design_topic (/platoon/design),
  /// precompute (true: every single loss designed at start). Throws formation_control::ConfigurationError.
  SupervisorRos(ros::NodeHandle nh, ros::NodeHandle pnh);

private:
  void onTimer(const ros::TimerEvent& event);
  /// One update at `now` (sim time, or t_k in sync mode): the decisions, a redesign, the design published.
  void update(const ros::Time& now);
  /// Sync mode: an update per period once the period's poses and the heartbeats of the one before are in.
  void onSyncChange();
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg);
  bool onRemove(ChangeRobot::Request& request, ChangeRobot::Response& response);
  bool onAdd(ChangeRobot::Request& request, ChangeRobot::Response& response);
  void report(unsigned char level, const std::string& message);

  std::unique_ptr<Redesigner> redesigner_;
  std::unique_ptr<Supervisor> supervisor_;
  std::vector<std::string> team_;
  Observations observations_;  ///< gathered by the callbacks, applied at the next update
  std::string last_reason_;    ///< the events that asked for the redesign in flight
  ros::Time last_detected_;
  std::vector<ros::Subscriber> subscribers_;
  ros::ServiceServer remove_service_, add_service_;
  ros::Publisher design_pub_, diagnostics_pub_;
  ros::Timer timer_;
  std::unique_ptr<formation_control::SyncPort> sync_;
  std::vector<std::string> pose_keys_, state_keys_;
  std::string design_key_;
  std::string reported_;
  ros::Time last_report_;
};

}  // namespace formation_supervisor

#endif  // FORMATION_SUPERVISOR_ROS_SUPERVISOR_ROS_H
