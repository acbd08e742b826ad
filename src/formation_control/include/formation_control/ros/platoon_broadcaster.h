// ROS shell of the exogenous unit: robot poses (tf, a PoseStamped or an Odometry topic per robot) to /platoon/state
// at a fixed rate,
// with each formation command's jump applied in the broadcast in which it takes effect.
#ifndef FORMATION_CONTROL_ROS_PLATOON_BROADCASTER_H
#define FORMATION_CONTROL_ROS_PLATOON_BROADCASTER_H

#include "formation_control/DesignUpdate.h"
#include "formation_control/FormationCommand.h"
#include "formation_control/ObserverState.h"
#include "formation_control/PlatoonState.h"
#include "formation_control/broadcast_tracker.h"
#include "formation_control/platoon_broadcast.h"
#include "formation_control/platoon_functions.h"

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "formation_control/ros/sync_port.h"

#include <memory>
#include <string>
#include <vector>

namespace formation_control
{
class PlatoonBroadcaster
{
public:
  /// Parameters (private): rate [Hz] (20), pose_source (tf | pose_topic | odometry_topic | ground_truth, the
  /// last being odometry_topic on the simulator's <robot>/ground_truth), timeout [s] (0.3, pose age),
  /// pose_topic_pattern ({robot}/pose), odometry_topic_pattern ({robot}/ground_truth): topic names with {robot}
  /// replaced by each robot's name; map_frame (map), base_frame_suffix (/base_link, tf), monitor_controllers
  /// (true), controller_timeout [s] (1.0),
  /// initial_shape, path_point [x, y] (m), state_topic (/platoon/state), robot_radius [m] (0.18, rviz only),
  /// design_topic (/platoon/design), join_speed and join_lateral_speed [m/s] (0.45, 0.2: a joining robot's slot
  /// ramp, docs/dropout.md).
  /// Throws ConfigurationError.
  PlatoonBroadcaster(ros::NodeHandle nh, ros::NodeHandle pnh);

private:
  void onTimer(const ros::TimerEvent& event);
  /// One broadcast from the current poses (or, when a pose is missing or stale, none and a diagnostic).
  void broadcast();
  /// Sync mode: broadcasts each period once every pose, command and heartbeat it depends on is in.
  void onSyncChange();
  ros::Time now() const;
  ros::Time last_broadcast_stamp_;
  void onCommand(const FormationCommand::ConstPtr& msg);
  /// The supervisor's new design (docs/dropout.md): the next broadcast carries its functions and version.
  void onDesign(const DesignUpdate::ConstPtr& msg);
  void handleDesign(const DesignUpdate::ConstPtr& msg);
  /// A pose from a topic source: kept unless it is older than the last one of the same robot (out of order).
  void onTopicPose(int robot, const std_msgs::Header& header, const geometry_msgs::Pose& pose);
  void onControllerState(int robot, const ObserverState::ConstPtr& msg);
  /// Fills poses; returns false with the offending robots in `why`.
  bool gatherPoses(const ros::Time& now, std::vector<Pose2D>* poses, std::string* why);
  void report(unsigned char level, const std::string& message);
  /// rviz: desired slots, footprints, trails and the path line on /platoon/markers (throttled, wall clock).
  void publishMarkers(const std::vector<Pose2D>& poses, const PlatoonState& broadcast);

  Design design_;                  ///< the design in force (the launch design, or the supervisor's latest)
  std::vector<std::string> team_;  ///< every robot (the launch design's): poses and heartbeats are kept per team robot
  std::vector<int> team_index_;    ///< per robot of design_, its index in team_
  /// The supervisor's designs (the header of each: what the broadcaster evaluates), checked against team_.
  DesignSwitch design_switch_{""};
  std::string pose_source_, map_frame_, base_frame_suffix_;
  double timeout_ = 0.3, controller_timeout_ = 1.0;
  bool monitor_controllers_ = true;
  std::unique_ptr<PlatoonBroadcastEncoder> encoder_;  ///< the protocol: events, wraps, sequence numbers

  struct TopicPose  ///< the last pose of a robot from pose_topic / odometry_topic
  {
    bool received = false;
    Pose2D pose;
    ros::Time stamp, receipt;
    uint64_t out_of_order = 0;
  };
  std::vector<TopicPose> topic_poses_;
  std::vector<ros::Time> controller_heard_;
  std::vector<ros::Subscriber> subscribers_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber command_sub_, design_sub_;
  ros::Publisher state_pub_, diagnostics_pub_, marker_pub_;
  ros::WallTime last_markers_;
  ros::Time last_trail_sample_;
  std::vector<std::vector<geometry_msgs::Point>> trails_;
  double robot_radius_ = 0.18;  ///< [m] footprint drawn in rviz
  ros::Timer timer_;
  std::unique_ptr<SyncPort> sync_;
  std::vector<std::string> pose_keys_, state_keys_;  ///< per team robot: the resolved topics counted
  std::string command_key_;
  std::string tf_key_ = "/tf";  ///< sync mode with poses from tf: the simulator counts its /tf messages
  ros::Time sync_now_;
  std::string reported_;
  ros::Time last_report_;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_PLATOON_BROADCASTER_H
