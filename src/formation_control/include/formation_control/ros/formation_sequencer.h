// Runs the scenario's schedule (times on the ROS clock, from 0 in simulation) and offers a service to
// switch shape and/or heading by hand; both send FormationCommand on /platoon/command.
#ifndef FORMATION_CONTROL_ROS_FORMATION_SEQUENCER_H
#define FORMATION_CONTROL_ROS_FORMATION_SEQUENCER_H

#include "formation_control/PlatoonState.h"
#include "formation_control/SwitchFormation.h"
#include "formation_control/platoon_functions.h"
#include "formation_control/ros/sync_port.h"

#include <ros/ros.h>

#include <memory>
#include <mutex>

namespace formation_control
{
class FormationSequencer
{
public:
  /// Private parameters: run_schedule (true), time_origin (zero | start | formation; default zero on sim time,
  /// formation on the wall clock: the first broadcast on platoon_topic [/platoon/state] with every robot in it).
  FormationSequencer(ros::NodeHandle nh, ros::NodeHandle pnh);

private:
  void onTimer(const ros::TimerEvent& event);
  /// The schedule at `now` [s on the ROS clock]: sends what has come due.
  void runSchedule(double now);
  void onSyncChange();
  void onPlatoon(const PlatoonState::ConstPtr& msg);
  bool onSwitch(SwitchFormation::Request& request, SwitchFormation::Response& response);
  void send(const FormationEvent& event, const std::string& origin);

  Design design_;
  std::unique_ptr<ScheduleCursor> cursor_;
  double time_origin_ = 0.0;  ///< [s] on the ROS clock
  bool origin_set_ = false;
  /// time_origin: sim time 0, this node's first run, or the formation's first broadcast with every robot.
  enum class Origin
  {
    ZERO,
    START,
    FORMATION
  } origin_ = Origin::ZERO;
  std::mutex mutex_;  ///< the timer and the broadcast may run on two of a manager's threads
  uint32_t next_id_ = 1;
  ros::Publisher command_pub_;
  ros::ServiceServer switch_srv_;
  ros::Timer timer_;
  ros::Subscriber platoon_sub_;  ///< time_origin formation, until the formation has started
  std::unique_ptr<SyncPort> sync_;
  ros::Time sync_now_;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_FORMATION_SEQUENCER_H
