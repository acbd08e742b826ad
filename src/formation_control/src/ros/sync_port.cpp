#include "formation_control/ros/sync_port.h"

#include "formation_control/ros/common.h"

#include <chrono>

namespace formation_control
{
SyncPort::SyncPort(ParameterReader& params, const ros::NodeHandle& pnh) : pnh_(pnh)
{
  bool global = false;
  ros::param::get("/formation/sync", global);
  enabled_ = params.boolean("sync", global);
  simulator_topic_ = params.text("sync_simulator", "/amigobot_sim/sync");
  node_name_ = pnh.getNamespace();
}

void SyncPort::addProducer(const std::string& topic, int lag, bool final, int stage)
{
  if (!enabled_)
  {
    return;
  }
  const std::string resolved = ros::names::resolve(topic);
  gate_.addProducer(resolved, lag, final, stage);
  producers_.push_back(resolved);
}

void SyncPort::addInput(const std::string& topic)
{
  if (enabled_)
  {
    gate_.addInput(topic);
  }
}

void SyncPort::start(ros::NodeHandle& nh, const std::string& robot, std::function<void()> on_change)
{
  if (!enabled_)
  {
    return;
  }
  robot_ = robot;
  on_change_ = std::move(on_change);
  // Latched: a consumer that connects after an answer still hears it (its own wait names what it lacks otherwise).
  answer_pub_ = pnh_.advertise<diagnostic_msgs::DiagnosticStatus>("sync", 4, true);
  // A first stage's answers on a topic of their own: only the node's safety layers read them (fewer deliveries).
  partial_pub_ = pnh_.advertise<diagnostic_msgs::DiagnosticStatus>("sync_partial", 4, true);
  for (const std::string& topic : producers_)
  {
    subscribers_.push_back(nh.subscribe<diagnostic_msgs::DiagnosticStatus>(
        topic, 16, [this, topic](const diagnostic_msgs::DiagnosticStatus::ConstPtr& msg) { onAnswer(topic, msg); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
}

void SyncPort::shutdown()
{
  std::vector<ros::Subscriber> subscribers;
  {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    on_change_ = nullptr;
    enabled_ = false;  // a callback in progress returns at once
    subscribers.swap(subscribers_);
  }
  // Outside the lock: a subscriber's shutdown waits for its callback in progress, which may be waiting for the lock.
  for (auto& subscriber : subscribers)
  {
    subscriber.shutdown();
  }
}

void SyncPort::onAnswer(const std::string& topic, const diagnostic_msgs::DiagnosticStatus::ConstPtr& msg)
{
  if (!enabled_)
  {
    return;  // shut down
  }
  formation_design::SyncAnswer answer;
  std::string error;
  if (!formation_design::fromStatus(*msg, &answer, &error))
  {
    ROS_ERROR_STREAM_THROTTLE(1.0, node_name_ << ": malformed sync answer on " << topic << ": " << error
                                              << " (docs/simulator.md, Sync mode)");
    return;
  }
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  gate_.onAnswer(topic, answer);
  changed();
}

void SyncPort::changed()
{
  if (!on_change_)
  {
    return;
  }
  const auto begin = std::chrono::steady_clock::now();
  on_change_();
  compute_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - begin).count();
}

void SyncPort::received(const std::string& topic)
{
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (!enabled_)
  {
    return;
  }
  gate_.onMessage(topic);
  changed();
}

void SyncPort::receivedId(const std::string& topic, uint64_t id)
{
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (!enabled_)
  {
    return;
  }
  gate_.onMessageId(topic, id);
  changed();
}

void SyncPort::published(const std::string& topic)
{
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (enabled_)
  {
    ++outputs_[topic];
  }
}

void SyncPort::publishedId(const std::string& topic, uint64_t id)
{
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (enabled_)
  {
    outputs_[topic] = id;
  }
}

ros::Time SyncPort::stamp() const
{
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  ros::Time t;
  const int64_t ns = gate_.stampOf(next_period_);
  t.fromNSec(static_cast<uint64_t>(ns < 0 ? 0 : ns));
  return t;
}

void SyncPort::runStages(bool second_stage, const std::function<void(const ros::Time&)>& first)
{
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  while (true)
  {
    if (!first_stage_answered_)
    {
      if (!ready(0))
      {
        return;
      }
      first(stamp());
      if (!second_stage)
      {
        answer();
        continue;
      }
      answer(false);  // the commands are out: the layers may answer
      first_stage_answered_ = true;
    }
    if (!ready(1))
    {
      return;
    }
    first_stage_answered_ = false;
    answer();
  }
}

void SyncPort::answer(bool final)
{
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  if (!enabled_)
  {
    return;
  }
  formation_design::SyncAnswer answer;
  answer.node = node_name_;
  answer.robot = robot_;
  answer.period = next_period_;
  answer.stamp_ns = gate_.stampOf(next_period_);
  answer.final = final;
  answer.published.assign(outputs_.begin(), outputs_.end());
  if (final)
  {
    // The call in progress counts towards the next period: over a run the figures add up.
    answer.compute_ns = compute_ns_;
    compute_ns_ = 0;
  }
  diagnostic_msgs::DiagnosticStatus::Ptr msg(new diagnostic_msgs::DiagnosticStatus);
  formation_design::toStatus(answer, msg.get());
  (final ? answer_pub_ : partial_pub_).publish(msg);
  if (final)
  {
    ++next_period_;
  }
}

}  // namespace formation_control
