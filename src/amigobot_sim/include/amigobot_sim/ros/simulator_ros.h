// ROS shell around amigobot_sim::Simulator: parameters, per-robot topics/services (docs/architecture.md, topics and
// parameters), /clock, tf, /map, diagnostics, the start-paused wait and the pacing thread (real time x rate_factor,
// flat out, or lock-step by service). Used by both the node (amigobot_sim_node) and the nodelet
// (amigobot_sim/Simulator). Its members are defined in src/ros/, one file a job: simulator_ros.cpp (construction,
// init), simulator_parameters.cpp (readParameters), simulator_services.cpp (services, cmd_vel),
// simulator_publishing.cpp (advertise and every publish*), simulator_start.cpp (the start-paused wait, the pacing
// thread's hooks and the step: the stepping protocol) and sync_stepping.cpp (sync mode's periods).
#ifndef AMIGOBOT_SIM_ROS_SIMULATOR_ROS_H
#define AMIGOBOT_SIM_ROS_SIMULATOR_ROS_H

#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <amigobot_sim/FailRobot.h>
#include <amigobot_sim/ReviveRobot.h>
#include <amigobot_sim/SetPose.h>
#include <amigobot_sim/Step.h>
#include <diagnostic_msgs/DiagnosticStatus.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Range.h>
#include <std_srvs/Empty.h>
#include <std_srvs/SetBool.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "amigobot_sim/pacer.h"
#include "amigobot_sim/sim_options.h"
#include "amigobot_sim/simulator.h"
#include "formation_design/sync.h"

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
  /// latched/static data. Returns false with a message naming the parameter(s) on any problem (nothing started).
  bool init(std::string& error);
  /// Starts the pacing thread, which first holds the clock at 0 while ~start_paused waits for subscribers (does
  /// nothing in lock-step mode).
  void start();
  void stop();
  /// True once the start-paused wait gave up (~start_timeout); the simulator then requested a ROS shutdown.
  /// The start-paused wait gave up, or (sync mode) a period's answers did not come.
  bool startFailed() const { return start_failed_.load(); }
  /// The nodelet's: end the process with status 1 when sync mode gives up (a node cannot return a status).
  void exitOnFailure() { exit_on_failure_ = true; }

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
  CountedPublisher advertiseCounted(ros::NodeHandle& nh, const std::string& topic, uint32_t queue_size);

  struct RobotIo
  {
    std::string name;
    ros::Subscriber cmd_vel;
    CountedPublisher cmd_vel_applied;  ///< what the command path sent for each cmd_vel (docs/simulator.md)
    CountedPublisher odom;
    CountedPublisher ground_truth;
    std::array<CountedPublisher, AMIGOBOT_SONAR_COUNT> sonar;
    ros::ServiceServer enable_motors;
    nav_msgs::Odometry odom_msg;
    nav_msgs::Odometry ground_truth_msg;
    std::array<sensor_msgs::Range, AMIGOBOT_SONAR_COUNT> range_msgs;
    // Sync mode: what was published since the start, by key of the answer (resolved topic; "<ns>/sonar" for all
    // transducers), and the command topic the gate counts.
    std::string odom_key, ground_truth_key, sonar_key, cmd_vel_key, cmd_vel_applied_key;
    uint64_t odom_sent = 0, ground_truth_sent = 0, sonar_sent = 0, cmd_vel_applied_sent = 0;
  };

  bool readParameters(SimOptions& options, std::string& error);
  void advertise();
  void publishStatic();
  void publishMap();

  /// Start-paused: publishes /clock = 0 and polls the subscriber counts until every requirement is met (true),
  /// ~start_timeout passes (false: ROS_FATAL, shutdown requested) or the simulator stops (false).
  bool waitForStart();
  /// Connected subscribers per resolved topic: the simulator's own publications from their connect callbacks,
  /// other topics from their publishers' XML-RPC getBusInfo (what `rosnode info` shows), the smallest over several
  /// publishers (each must reach them), 0 while nobody publishes the topic.
  std::vector<int> countSubscribers(const std::vector<std::string>& topics);

  void stepAndPublish();  // caller holds the step lock
  void publishClock();
  void publishStates();
  /// The last step's sonar readings, on the transducers' topics that have subscribers.
  void publishSonar();
  void publishDiagnostics();
  void publishCollisions();
  /// ~closest_wall (std_msgs/Float64, latched): the smallest surface distance [m] of any robot to a wall or box so
  /// far (capped at WALL_CLEARANCE_REACH; +inf in an empty world).
  void publishClosestWall(bool always);

  // Sync mode (sync_stepping.cpp; the rules are formation_design::SyncGate's).
  void setUpSync();
  void stepPeriod();  // caller holds the step lock
  void publishSyncAnswer();
  bool periodAnswered(std::string* missing);
  void onSyncAnswer(const std::string& topic, const diagnostic_msgs::DiagnosticStatus::ConstPtr& msg);
  void onSyncTimeout(const std::string& missing);

  void onCommand(size_t robot, const geometry_msgs::Twist::ConstPtr& msg);
  bool onEnableMotors(size_t robot, std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res);
  bool onReset(std_srvs::Empty::Request& req, std_srvs::Empty::Response& res);
  bool onSetPose(SetPose::Request& req, SetPose::Response& res);
  bool onStep(Step::Request& req, Step::Response& res);
  bool onFailRobot(FailRobot::Request& req, FailRobot::Response& res);
  bool onReviveRobot(ReviveRobot::Request& req, ReviveRobot::Response& res);
  /// Names of the robots that are not failed (the ones whose topics the start-paused wait counts).
  std::vector<std::string> activeRobotNames() const;

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  SimOptions options_;
  std::unique_ptr<Simulator> sim_;
  std::shared_ptr<const World> world_;
  std::vector<RobotIo> io_;
  uint64_t publish_every_{2};        ///< steps between odom/tf/ground_truth messages
  uint64_t diagnostics_every_{100};  ///< steps between diagnostics
  ros::Publisher clock_pub_;
  ros::Publisher map_pub_;
  ros::Publisher diagnostics_pub_;
  ros::Publisher collisions_pub_;
  ros::Publisher closest_wall_pub_;
  double published_closest_wall_ = std::numeric_limits<double>::infinity();
  ros::ServiceServer reset_srv_;
  ros::ServiceServer set_pose_srv_;
  ros::ServiceServer step_srv_;
  ros::ServiceServer fail_robot_srv_;
  ros::ServiceServer revive_robot_srv_;
  CountedPublisher tf_pub_;  ///< /tf (what tf2_ros::TransformBroadcaster does, plus the subscriber count)
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_broadcaster_;
  tf2_msgs::TFMessage transforms_;
  /// Resolved topic -> connected subscribers, for every counted publication (the start-paused wait).
  std::map<std::string, std::shared_ptr<std::atomic<int>>> own_subscriber_counts_;

  formation_design::SyncGate sync_gate_;
  /// Where the time of a sync run goes (logged every 10 s of simulated time): the simulator's own parts and each
  /// kind of node's compute (by its ~sync_nodes entry, e.g. "/{robot}/safety_layer/sync"), [s] of wall time.
  struct SyncStats
  {
    uint64_t periods = 0;
    std::chrono::steady_clock::time_point began, last_step_end;
    double stepping = 0.0, publishing = 0.0, waiting = 0.0;
    std::map<std::string, double> compute;
    std::map<std::string, std::string> kind_of;  ///< answer topic -> its sync_nodes entry
  };
  SyncStats sync_stats_;
  void logSyncStats();
  uint64_t sync_period_index_{0};
  uint64_t tf_sent_{0};  ///< /tf messages published (sync mode: a broadcaster with poses from tf counts them)  ///< the
                         ///< period last published (its answers are awaited)
  ros::Publisher sync_pub_;
  std::vector<ros::Subscriber> sync_subs_;

  StepLock lock_;
  std::unique_ptr<Pacer> pacer_;
  std::atomic<bool> start_failed_{false};
  bool exit_on_failure_{false};
  double core_seconds_{0.0};
  double publish_seconds_{0.0};
  // Real-time factor over the last diagnostics period.
  std::chrono::steady_clock::time_point rtf_wall_start_;
  double rtf_sim_start_{0.0};
  double real_time_factor_{0.0};
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_ROS_SIMULATOR_ROS_H
