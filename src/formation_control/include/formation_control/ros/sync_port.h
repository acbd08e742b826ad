// A formation_control node's part in sync mode (docs/simulator.md, "Sync mode"): it hears its producers' answers,
// counts the messages it receives and publishes, and answers each period on its own `~sync` topic (latched). The
// rules are formation_design::SyncGate's; this class only wires them to ROS.
#ifndef FORMATION_CONTROL_ROS_SYNC_PORT_H
#define FORMATION_CONTROL_ROS_SYNC_PORT_H

#include "formation_design/sync.h"

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <ros/ros.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace formation_control
{
class ParameterReader;

class SyncPort
{
public:
  /// Reads `sync` (private, else the global /formation/sync; default false) and `sync_simulator` [/amigobot_sim/sync].
  /// Disabled, every call below does nothing.
  SyncPort(ParameterReader& params, const ros::NodeHandle& pnh);

  bool enabled() const { return enabled_; }
  /// A publisher's queue: in sync mode at least 1000, so that a listener outside the loop (a recorder, a checker)
  /// that lags behind a flat-out run loses nothing.
  uint32_t queueSize(uint32_t normal) const { return enabled_.load() ? std::max<uint32_t>(normal, 1000) : normal; }
  /// The simulator's answer topic (every node's first producer).
  const std::string& simulatorTopic() const { return simulator_topic_; }

  /// Subscribes to the producers' answers (lag, final: formation_design::SyncGate::addProducer) and advertises this
  /// node's own answer topic `~sync`; `on_change` runs after every answer or counted message (the node computes what
  /// has become ready). Call once the producers and inputs are known.
  void start(ros::NodeHandle& nh, const std::string& robot, std::function<void()> on_change);
  void addProducer(const std::string& topic, int lag = 0, bool final = false, int stage = 0);
  /// Stops hearing and answering (a test's checker before it is torn down, while its spinner still runs).
  void shutdown();
  void addInput(const std::string& topic);

  /// A message received on an input (resolved topic name); runs on_change.
  void received(const std::string& topic);
  void receivedId(const std::string& topic, uint64_t id);
  /// A message published on one of this node's loop outputs (resolved topic name).
  void published(const std::string& topic);
  void publishedId(const std::string& topic, uint64_t id);

  /// The period to compute next (0 first) and whether its inputs are all in.
  uint64_t nextPeriod() const
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    return next_period_;
  }
  bool ready(int stage = 0, std::string* missing = nullptr) const
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    return gate_.ready(next_period_, missing, stage);
  }
  /// t_k of the period to compute (from the simulator's answer); valid once ready().
  ros::Time stamp() const;
  /// A node that computes a period in two stages (a controller: its commands; then, once its safety layers have
  /// answered, its observers, which take what the layers applied as it comes): for each period whose stage-0
  /// inputs are in, runs `first` with t_k; with `second_stage` it answers that as a first stage and the period once
  /// the stage-1 producers are in, without it at once. Call from on_change.
  void runStages(bool second_stage, const std::function<void(const ros::Time&)>& first);
  /// Answers the period on `~sync`, or a first stage (not final) on `~sync_partial`; final moves on to the next.
  void answer(bool final = true);

private:
  void onAnswer(const std::string& topic, const diagnostic_msgs::DiagnosticStatus::ConstPtr& msg);
  /// Runs on_change, adding its wall time to the period's compute time (reported in the answer).
  void changed();

  std::atomic<bool> enabled_{false};
  std::string simulator_topic_;
  std::string node_name_;
  std::string robot_;
  ros::NodeHandle pnh_;
  formation_design::SyncGate gate_;
  std::vector<std::string> producers_;
  std::vector<ros::Subscriber> subscribers_;
  ros::Publisher answer_pub_, partial_pub_;
  std::map<std::string, uint64_t> outputs_;
  std::function<void()> on_change_;
  /// A node with several callback threads (a test's checker) may call in from any; on_change runs under it.
  mutable std::recursive_mutex mutex_;
  uint64_t next_period_ = 0;
  bool first_stage_answered_ = false;  ///< runStages: the current period's first stage is out
  int64_t compute_ns_ = 0;             ///< [ns] wall time in on_change since the last final answer
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_SYNC_PORT_H
