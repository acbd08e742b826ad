// ROS shell of the wireless link emulator (link_model.h, docs/link_emulator.md): every message on `in`, of any type,
// is republished on `out` at the delivery time the link model decides (ROS time, so sim time under use_sim_time),
// or dropped. Runs as the nodelet formation_control/LinkEmulator or the node link_emulator.
#ifndef FORMATION_CONTROL_ROS_LINK_EMULATOR_H
#define FORMATION_CONTROL_ROS_LINK_EMULATOR_H

#include "formation_control/link_model.h"
#include "formation_control/ros/sync_port.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <topic_tools/shape_shifter.h>

#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <queue>
#include <string>
#include <vector>

namespace formation_control
{
class LinkEmulatorRos
{
public:
  /// nh: where `in` and `out` are resolved (remap them); pnh: the link's parameters (docs/link_emulator.md).
  /// Throws ConfigurationError naming every bad parameter.
  LinkEmulatorRos(ros::NodeHandle nh, ros::NodeHandle pnh);

private:
  struct Pending
  {
    double delivery_time = 0.0;  ///< [s] ROS time
    uint64_t order = 0;          ///< arrival order: equal delivery times keep it
    std::function<void(ros::Publisher&)> publish;
    bool operator>(const Pending& other) const
    {
      return delivery_time > other.delivery_time || (delivery_time == other.delivery_time && order > other.order);
    }
  };
  struct Wakeup
  {
    double time = 0.0;  ///< [s] when it fires
    ros::Timer timer;
  };

  /// `in` of any type (`type` ""): advertised like the first message.
  void onAnyMessage(const topic_tools::ShapeShifter::ConstPtr& message);
  /// `in` of the declared `type`: subscribed and advertised with it at start (so the topic exists before the first
  /// message, which a start-paused simulator waits for), and no ShapeShifter in a nodelet manager.
  template <class Message>
  void onTypedMessage(const typename Message::ConstPtr& message)
  {
    arrive([message](ros::Publisher& publisher) { publisher.publish(message); });
  }
  /// A message on `in`: offered to the link at once, or in sync mode at its period (onSyncChange).
  void arrive(std::function<void(ros::Publisher&)> publish);
  /// Sync mode: period k's messages are sent at t_k; what is due by t_k is delivered, then the link answers.
  void onSyncChange();
  template <class Message>
  void connectTyped(int queue_size);
  /// Decides the message's fate and queues or publishes it.
  void offer(std::function<void(ros::Publisher&)> publish, const ros::Time& now);
  void onWakeup(const ros::TimerEvent& event);
  /// Publishes every pending message due at `now` [s], in delivery order; caller holds mutex_.
  void deliverDue(double now);
  void onReport(const ros::TimerEvent& event);

  ros::NodeHandle nh_;
  std::mutex mutex_;  ///< a nodelet manager calls the message and timer callbacks from several threads
  std::unique_ptr<LinkModel> model_;
  std::string type_;  ///< "" any type, advertised on the first message; else the declared type
  int queue_size_ = 100;
  ros::Subscriber sub_;
  ros::Publisher pub_;  ///< empty until the first message when type_ is ""
  uint64_t arrivals_ = 0;
  std::priority_queue<Pending, std::vector<Pending>, std::greater<Pending>> pending_;
  std::list<Wakeup> wakeups_;
  ros::Publisher diagnostics_pub_;
  ros::Timer report_timer_;
  std::unique_ptr<SyncPort> sync_;
  std::vector<std::function<void(ros::Publisher&)>> arrived_;  ///< sync mode: received in this period
  std::string in_key_, out_key_;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_LINK_EMULATOR_H
