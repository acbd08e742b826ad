// Sync mode's stepping (docs/simulator.md, "Sync mode"): the simulator publishes a period's sensor messages and
// its answer (how many of each it has published), waits until every node of ~sync_nodes has answered that period
// and every command announced has arrived, then steps the next period. The waiting rules are
// formation_design::SyncGate's; the pacing thread (Pacer::runSync) calls these with the step lock held.
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include <diagnostic_msgs/DiagnosticArray.h>

#include "amigobot_sim/ros/simulator_ros.h"

namespace amigobot_sim
{
void SimulatorRos::setUpSync()
{
  std::vector<std::string> robots;
  for (const RobotIo& io : io_)
  {
    robots.push_back(io.name);
    sync_gate_.addInput(io.cmd_vel_key);
  }
  // Latched: a node that subscribes late still hears the period it must answer.
  sync_pub_ = pnh_.advertise<diagnostic_msgs::DiagnosticStatus>("sync", 4, true);
  for (const std::string& pattern : options_.sync_nodes)
  {
    SimOptions one = options_;
    one.sync_nodes = {pattern};
    for (const std::string& topic : one.expandSyncNodes(robots))
    {
      sync_stats_.kind_of[topic] = pattern;
    }
  }
  for (const std::string& topic : options_.expandSyncNodes(robots))
  {
    sync_gate_.addProducer(topic, 0, true);
    sync_subs_.push_back(nh_.subscribe<diagnostic_msgs::DiagnosticStatus>(
        topic, 16, [this, topic](const diagnostic_msgs::DiagnosticStatus::ConstPtr& msg) { onSyncAnswer(topic, msg); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
  ROS_INFO(
      "amigobot_sim: sync mode: %.3f s periods (%llu steps), waits for %zu nodes' answers, gives up after %.1f s "
      "(wall) without one",
      options_.sync_period, static_cast<unsigned long long>(options_.stepsPerPeriod()), sync_gate_.producerCount(),
      options_.sync_timeout);
}

void SimulatorRos::onSyncAnswer(const std::string& topic, const diagnostic_msgs::DiagnosticStatus::ConstPtr& msg)
{
  formation_design::SyncAnswer answer;
  std::string error;
  if (!formation_design::fromStatus(*msg, &answer, &error))
  {
    ROS_ERROR_THROTTLE(1.0, "amigobot_sim: malformed sync answer on %s: %s (docs/simulator.md, Sync mode)",
                       topic.c_str(), error.c_str());
    return;
  }
  bool complete = false;
  {
    StepLock::CallbackLock lock(lock_);
    sync_gate_.onAnswer(topic, answer);
    if (answer.final && answer.compute_ns > 0)
    {
      sync_stats_.compute[sync_stats_.kind_of[topic]] += 1e-9 * static_cast<double>(answer.compute_ns);
    }
    complete = sync_gate_.ready(sync_period_index_);
  }
  if (complete && pacer_)
  {
    pacer_->notify();  // only then: waking the pacing thread for every answer costs a context switch each
  }
}

bool SimulatorRos::periodAnswered(std::string* missing)
{
  return sync_gate_.ready(sync_period_index_, missing);
}

void SimulatorRos::stepPeriod()
{
  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  SyncStats& stats = sync_stats_;
  if (stats.periods == 0)
  {
    stats.began = begin;
  }
  else
  {
    stats.waiting += std::chrono::duration<double>(begin - stats.last_step_end).count();
  }
  const double core_before = core_seconds_;
  for (uint64_t k = 0; k < options_.stepsPerPeriod(); ++k)
  {
    stepAndPublish();
  }
  publishClock();
  publishStates();
  ++sync_period_index_;
  publishSyncAnswer();
  stats.last_step_end = Clock::now();
  const double stepping = core_seconds_ - core_before;
  stats.stepping += stepping;
  stats.publishing += std::chrono::duration<double>(stats.last_step_end - begin).count() - stepping;
  ++stats.periods;
  if (stats.periods % static_cast<uint64_t>(std::llround(10.0 / options_.sync_period)) == 0)
  {
    logSyncStats();
  }
}

void SimulatorRos::logSyncStats()
{
  const SyncStats& stats = sync_stats_;
  const double wall = std::chrono::duration<double>(stats.last_step_end - stats.began).count();
  const double simulated = static_cast<double>(stats.periods) * options_.sync_period;
  const double per_period = 1e3 / static_cast<double>(std::max<uint64_t>(stats.periods, 1));  // [ms] per [s]
  std::ostringstream nodes;
  for (const auto& entry : stats.compute)
  {
    nodes << (nodes.tellp() > 0 ? ", " : "") << entry.first << " " << std::fixed << std::setprecision(3)
          << entry.second * per_period;
  }
  ROS_INFO(
      "amigobot_sim: sync: %llu periods (%.1f s simulated) in %.2f s wall: %.1fx real time; per period [ms]: "
      "simulator step (physics, sonar) %.3f, publishing %.3f, waiting for the answers %.3f; the nodes' compute "
      "per period [ms], all robots: %s",
      static_cast<unsigned long long>(stats.periods), simulated, wall, wall > 0.0 ? simulated / wall : 0.0,
      stats.stepping * per_period, stats.publishing * per_period, stats.waiting * per_period, nodes.str().c_str());
}

void SimulatorRos::publishSyncAnswer()
{
  formation_design::SyncAnswer answer;
  answer.node = pnh_.getNamespace();
  answer.period = sync_period_index_;
  answer.stamp_ns = static_cast<int64_t>(ros::Time(sim_->time()).toNSec());
  answer.final = true;
  answer.published.emplace_back(tf_pub_.pub.getTopic(), tf_sent_);
  for (const RobotIo& io : io_)
  {
    answer.published.emplace_back(io.ground_truth_key, io.ground_truth_sent);
    answer.published.emplace_back(io.odom_key, io.odom_sent);
    answer.published.emplace_back(io.sonar_key, io.sonar_sent);
    answer.published.emplace_back(io.cmd_vel_applied_key, io.cmd_vel_applied_sent);
  }
  diagnostic_msgs::DiagnosticStatus::Ptr msg(new diagnostic_msgs::DiagnosticStatus);
  formation_design::toStatus(answer, msg.get());
  sync_pub_.publish(msg);
}

void SimulatorRos::onSyncTimeout(const std::string& missing)
{
  std::string period;
  double time = 0.0;
  {
    StepLock::CallbackLock lock(lock_);
    period = std::to_string(sync_period_index_);
    time = sim_->time();
  }
  const std::string message = "sync mode: no answer within " + std::to_string(options_.sync_timeout) +
                              " s (wall) for period " + period + " (t = " + std::to_string(time) + " s): waiting for " +
                              missing;
  ROS_FATAL("amigobot_sim: %s; the simulation ends", message.c_str());
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time(time);
  diagnostic_msgs::DiagnosticStatus status;
  status.level = diagnostic_msgs::DiagnosticStatus::ERROR;
  status.name = "amigobot_sim: sync";
  status.message = message;
  array.status.push_back(status);
  diagnostics_pub_.publish(array);
  start_failed_ = true;
  ros::requestShutdown();
  if (exit_on_failure_)
  {
    // A nodelet cannot make its manager exit non-zero otherwise; a test then fails with the reason above.
    ros::WallDuration(0.5).sleep();
    std::_Exit(1);
  }
}

}  // namespace amigobot_sim
