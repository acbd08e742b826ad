// ROS shell of one robot's sonar safety layer (safety_layer.h): the controller's demand and the robot's own
// sonar in, cmd_vel and the applied command (for the controller's observer) out, diagnostics on when, how long and
// why it intervened. Runs in the nodelet manager of the controllers (docs/architecture.md, "Sonar safety layer").
#ifndef FORMATION_CONTROL_ROS_SAFETY_LAYER_ROS_H
#define FORMATION_CONTROL_ROS_SAFETY_LAYER_ROS_H

#include "formation_control/ros/sync_port.h"
#include "formation_control/safety_layer.h"

#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <sensor_msgs/Range.h>

#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace formation_control
{
class SafetyLayerRos
{
public:
  /// nh: the robot's namespace (topics sonar/<k>, the demand, cmd_vel, the applied command); pnh: private
  /// parameters (docs/architecture.md). Throws ConfigurationError naming every bad parameter.
  SafetyLayerRos(ros::NodeHandle nh, ros::NodeHandle pnh);

private:
  void onSonar(int k, const sensor_msgs::Range::ConstPtr& msg);
  void onDemand(const geometry_msgs::Twist::ConstPtr& msg);
  /// One demand at `now_time` (sim time, or t_k in sync mode).
  void applyDemand(const geometry_msgs::Twist& demand, const ros::Time& now_time);
  /// Sync mode: answers each period once its sonar and its controller's demand are all in.
  void onSyncChange();
  void onReport(const ros::TimerEvent& event);
  void publishReport(const ros::Time& now);

  std::string robot_;
  std::unique_ptr<SafetyLayer> layer_;
  SonarReadings readings_;          ///< range [m], age filled in at use
  std::vector<double> stamps_;      ///< [s] of each transducer's latest reading (-1: none)
  std::vector<double> last_rates_;  ///< [m/s] each transducer's previous range rate (NaN: none)
  std::vector<ros::Subscriber> sonar_subs_;
  ros::Subscriber demand_sub_;
  ros::Publisher cmd_pub_, applied_pub_, time_pub_, diagnostics_pub_;
  ros::Timer report_timer_;
  std::unique_ptr<SyncPort> sync_;
  std::deque<geometry_msgs::Twist::ConstPtr> pending_demands_;  ///< sync mode: received, not yet applied
  std::string sonar_key_, demand_key_;

  VelocityCommand last_applied_;
  SafetyOutput last_;
  double last_demand_time_ = -1.0;  ///< [s]
  double max_gap_ = 0.2;            ///< [s] longest gap between demands counted as intervention time
  double max_rate_gap_ = 0.35;      ///< [s] longest gap between two readings that gives a range rate
  double total_time_ = 0.0;         ///< [s] cumulative intervention time
  int episodes_ = 0;
  bool intervening_ = false;
  double episode_start_ = 0.0;
  unsigned episode_reasons_ = SAFETY_NONE;
  std::string episode_text_;  ///< the first description of the episode's intervention
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_SAFETY_LAYER_ROS_H
