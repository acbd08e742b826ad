// ROS shell around amigobot_sim::Simulator: parameters, per-robot topics/services (DESIGN.md section 3), /clock,
// tf, /map, diagnostics, and the pacing loop (real time x rate_factor, flat out, or lock-step by service).
// Used by both the node (amigobot_sim_node) and the nodelet (amigobot_sim/Simulator).
#ifndef AMIGOBOT_SIM_ROS_SIMULATOR_ROS_H
#define AMIGOBOT_SIM_ROS_SIMULATOR_ROS_H

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <amigobot_sim/SetPose.h>
#include <amigobot_sim/Step.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Range.h>
#include <std_srvs/Empty.h>
#include <std_srvs/SetBool.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "amigobot_sim/simulator.h"

namespace amigobot_sim
{
class SimulatorRos
{
public:
  /// nh: namespace of the robots' topics; pnh: private parameters and services.
  SimulatorRos(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);
  ~SimulatorRos();
  SimulatorRos(const SimulatorRos&) = delete;
  SimulatorRos& operator=(const SimulatorRos&) = delete;

  /// Reads and validates every parameter, builds the world and the robots, advertises everything and publishes the
  /// latched/static data. Returns false with a message naming the parameter on any problem (nothing is started).
  bool init(std::string& error);
  /// Starts the pacing thread (does nothing in lock-step mode but publish diagnostics).
  void start();
  void stop();

  /// Sets a robot's command as a cmd_vel message would (for the benchmark).
  void setCommand(size_t robot, double v, double omega);
  /// Steps n times as fast as possible, publishing exactly as the loop does (for the benchmark).
  void runSteps(uint64_t n);
  /// Wall time [s] spent so far in physics+sonar (core step) and in building/publishing messages.
  double corePhysicsSeconds() const { return core_seconds_; }
  double publishSeconds() const { return publish_seconds_; }
  const Simulator& simulator() const { return *sim_; }

private:
  /// A publisher that knows whether anyone listens, without roscpp's by-name lookup (linear in the number of
  /// publications: with 50 robots it dominated the cost of publishing to topics nobody subscribed to).
  struct CountedPublisher
  {
    ros::Publisher pub;
    std::shared_ptr<std::atomic<int>> subscribers{std::make_shared<std::atomic<int>>(0)};
    bool wanted() const { return subscribers->load(std::memory_order_relaxed) > 0; }
  };
  template <typename M>
  static CountedPublisher advertiseCounted(ros::NodeHandle& nh, const std::string& topic, uint32_t queue_size);

  struct RobotIo
  {
    std::string name;
    ros::Subscriber cmd_vel;
    CountedPublisher odom;
    CountedPublisher ground_truth;
    std::array<CountedPublisher, AMIGOBOT_SONAR_COUNT> sonar;
    ros::ServiceServer enable_motors;
    nav_msgs::Odometry odom_msg;
    nav_msgs::Odometry ground_truth_msg;
    std::array<sensor_msgs::Range, AMIGOBOT_SONAR_COUNT> range_msgs;
  };

  bool readParameters(SimulatorConfig& config, std::vector<RobotSpec>& robots, std::string& world_file,
                      std::string& error);
  void advertise();
  void publishStatic();
  void publishMap();
  void loop();
  void stepAndPublish();  // caller holds mutex_
  void publishStates();
  void publishDiagnostics();
  void publishCollisions();
  void onCommand(size_t robot, const geometry_msgs::Twist::ConstPtr& msg);

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  std::unique_ptr<Simulator> sim_;
  std::shared_ptr<const World> world_;
  std::vector<RobotIo> io_;
  std::string map_frame_{"map"};
  double rate_factor_{1.0};
  bool lockstep_{false};
  uint64_t publish_every_{2};        ///< steps between odom/tf/ground_truth messages
  uint64_t diagnostics_every_{100};  ///< steps between diagnostics
  ros::Publisher clock_pub_;
  ros::Publisher map_pub_;
  ros::Publisher diagnostics_pub_;
  ros::Publisher collisions_pub_;
  ros::ServiceServer reset_srv_;
  ros::ServiceServer set_pose_srv_;
  ros::ServiceServer step_srv_;
  CountedPublisher tf_pub_;  ///< /tf (what tf2_ros::TransformBroadcaster does, plus the subscriber count)
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_broadcaster_;
  tf2_msgs::TFMessage transforms_;

  std::mutex mutex_;
  /// Callbacks waiting for mutex_: the flat-out loop steps aside for them (std::mutex is not fair).
  std::atomic<int> waiters_{0};
  class WaitingLock;
  std::thread thread_;
  std::atomic<bool> running_{false};
  double core_seconds_{0.0};
  double publish_seconds_{0.0};
  // Real-time factor over the last diagnostics period.
  std::chrono::steady_clock::time_point rtf_wall_start_;
  double rtf_sim_start_{0.0};
  double real_time_factor_{0.0};
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_ROS_SIMULATOR_ROS_H
