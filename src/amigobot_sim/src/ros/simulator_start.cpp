// How SimulatorRos starts and steps (the one place to read the stepping protocol). start() builds the pacing thread
// (Pacer, src/core/pacer.cpp) with these hooks: before_start = waitForStart() (with ~start_paused, /clock held at 0
// until the required subscribers have connected; countSubscribers() counts them), step = stepAndPublish() (one core
// step, then what goes out after it: /clock, the states every publish_every_ steps, the sonar readings, collisions,
// ~closest_wall, diagnostics every diagnostics_every_ steps). The pacer calls the step hook at real time x
// ~rate_factor or flat out; in sync mode it steps one control period at a time through the sync hooks of
// sync_stepping.cpp (periodAnswered; stepPeriod: stepsPerPeriod() steps, then the states and the period's answer;
// onSyncTimeout), a period only once every node of ~sync_nodes has answered the last. In lock-step mode there is no
// thread: the ~step service (onStep, simulator_services.cpp) calls stepAndPublish(). The pacer, the services and the
// callbacks hold the step lock (StepLock), so that nothing acts in the middle of a step.
#include <algorithm>
#include <chrono>
#include <limits>
#include <set>
#include <thread>

#include <ros/network.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include "amigobot_sim/ros/simulator_ros.h"

namespace amigobot_sim
{
void SimulatorRos::start()
{
  if (!sim_ || pacer_ || options_.lockstep)
  {
    return;
  }
  Pacer::Hooks hooks;
  hooks.sim_time = [this] { return sim_->time(); };
  hooks.step = [this] { stepAndPublish(); };
  hooks.keep_running = [] { return ros::ok(); };
  hooks.before_start = [this] { return waitForStart(); };
  if (options_.sync)
  {
    Pacer::SyncHooks sync;
    sync.period_answered = [this](std::string* missing) { return periodAnswered(missing); };
    sync.step_period = [this] { stepPeriod(); };
    sync.on_timeout = [this](const std::string& missing) { onSyncTimeout(missing); };
    sync.period = options_.sync_period;
    sync.timeout = options_.sync_timeout;
    pacer_ =
        std::make_unique<Pacer>(lock_, sim_->config().step, options_.rate_factor, std::move(hooks), std::move(sync));
  }
  else
  {
    pacer_ = std::make_unique<Pacer>(lock_, sim_->config().step, options_.rate_factor, std::move(hooks));
  }
  pacer_->start();
}

void SimulatorRos::stop()
{
  if (pacer_)
  {
    pacer_->stop();
  }
}

bool SimulatorRos::waitForStart()
{
  using Clock = std::chrono::steady_clock;
  if (options_.start.start_paused)
  {
    // The requirements of the robots not failed: a robot failed while the clock is held (by ~fail_robot, which
    // is served during the wait) publishes nothing, so nobody needs to listen to it, and per_robot counts only
    // the others; revived before the start, it is waited for again.
    std::vector<std::string> active_names;
    std::vector<std::string> topics;
    std::string listing;
    auto requirementsNow = [&]() {
      std::vector<SubscriberRequirement> requirements;
      {
        StepLock::CallbackLock lock(lock_);
        active_names = activeRobotNames();
      }
      requirements = expandRequirements(options_.start, active_names);
      topics.clear();
      listing.clear();
      for (SubscriberRequirement& requirement : requirements)
      {
        requirement.topic = nh_.resolveName(requirement.topic);
        topics.push_back(requirement.topic);
        listing += (listing.empty() ? "" : ", ") + requirement.topic + " " + std::to_string(requirement.minimum);
      }
      return requirements;
    };
    StartGate gate(requirementsNow(), options_.start.start_timeout, options_.start.report_period);
    std::vector<std::string> waited_for = active_names;
    ROS_INFO("amigobot_sim: start paused: /clock held at 0 until these topics have connected subscribers: %s",
             listing.c_str());
    const Clock::time_point began = Clock::now();
    const Clock::duration poll_period = std::chrono::milliseconds(50);
    while (true)
    {
      if (!pacer_->running() || !ros::ok())
      {
        return false;
      }
      publishClock();  // at 0: nodes that wait for a valid time see that time is simulated
      gate.setRequirements(requirementsNow());
      if (active_names != waited_for)
      {
        waited_for = active_names;
        ROS_INFO("amigobot_sim: start paused: a robot was failed or revived; now waiting for: %s",
                 listing.empty() ? "nothing" : listing.c_str());
      }
      const double elapsed = std::chrono::duration<double>(Clock::now() - began).count();
      std::string report;
      const StartGate::Verdict verdict = gate.update(elapsed, countSubscribers(topics), report);
      if (verdict == StartGate::Verdict::START)
      {
        ROS_INFO("amigobot_sim: every required subscriber connected after %.2f s (wall); the clock starts", elapsed);
        break;
      }
      if (verdict == StartGate::Verdict::GIVE_UP)
      {
        ROS_FATAL("amigobot_sim: %s", report.c_str());
        start_failed_ = true;
        ros::requestShutdown();
        return false;
      }
      if (!report.empty())
      {
        ROS_INFO("amigobot_sim: %s", report.c_str());
      }
      std::this_thread::sleep_for(poll_period);
    }
  }
  std::lock_guard<std::mutex> lock(lock_.mutex());
  rtf_wall_start_ = Clock::now();
  rtf_sim_start_ = sim_->time();
  publishStates();  // the initial state, stamped with the start time, before the first step
  if (options_.sync)
  {
    publishSyncAnswer();  // period 0: the initial state
  }
  return true;
}

std::vector<std::string> SimulatorRos::activeRobotNames() const
{
  std::vector<std::string> names;
  for (size_t i = 0; i < io_.size(); ++i)
  {
    if (sim_->active(i))
    {
      names.push_back(io_[i].name);
    }
  }
  return names;
}

std::vector<int> SimulatorRos::countSubscribers(const std::vector<std::string>& topics)
{
  std::vector<int> counts(topics.size(), 0);
  std::set<std::string> foreign;
  for (size_t k = 0; k < topics.size(); ++k)
  {
    const auto own = own_subscriber_counts_.find(topics[k]);
    if (own != own_subscriber_counts_.end())
    {
      counts[k] = own->second->load();
    }
    else
    {
      foreign.insert(topics[k]);
    }
  }
  if (foreign.empty())
  {
    return counts;
  }
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, false))
  {
    return counts;  // no master answer this time: not ready
  }
  // Publishers per foreign topic, then each publisher's outgoing connections (bus info: [id, destination,
  // direction, transport, topic, connected, ...]) per topic.
  std::map<std::string, std::vector<std::string>> publishers;
  XmlRpc::XmlRpcValue& publications = payload[0];
  for (int i = 0; i < publications.size(); ++i)
  {
    const std::string topic = static_cast<std::string>(publications[i][0]);
    if (foreign.count(topic))
    {
      for (int j = 0; j < publications[i][1].size(); ++j)
      {
        publishers[topic].push_back(static_cast<std::string>(publications[i][1][j]));
      }
    }
  }
  std::map<std::string, std::map<std::string, int>> links;  // node -> topic -> outgoing connections
  for (const auto& entry : publishers)
  {
    for (const std::string& node : entry.second)
    {
      if (links.count(node))
      {
        continue;
      }
      std::map<std::string, int>& node_links = links[node];
      XmlRpc::XmlRpcValue lookup_args, lookup_result, uri;
      lookup_args[0] = ros::this_node::getName();
      lookup_args[1] = node;
      std::string host;
      uint32_t port = 0;
      if (!ros::master::execute("lookupNode", lookup_args, lookup_result, uri, false) ||
          !ros::network::splitURI(static_cast<std::string>(uri), host, port))
      {
        continue;
      }
      XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
      XmlRpc::XmlRpcValue info_args, info;
      info_args[0] = ros::this_node::getName();
      if (!client.execute("getBusInfo", info_args, info) || client.isFault() ||
          info.getType() != XmlRpc::XmlRpcValue::TypeArray || info.size() < 3 ||
          info[2].getType() != XmlRpc::XmlRpcValue::TypeArray)
      {
        continue;
      }
      for (int i = 0; i < info[2].size(); ++i)
      {
        XmlRpc::XmlRpcValue& connection = info[2][i];
        if (connection.getType() != XmlRpc::XmlRpcValue::TypeArray || connection.size() < 5 ||
            connection[2].getType() != XmlRpc::XmlRpcValue::TypeString ||
            connection[4].getType() != XmlRpc::XmlRpcValue::TypeString)
        {
          continue;
        }
        const bool connected = connection.size() < 6 || connection[5].getType() != XmlRpc::XmlRpcValue::TypeBoolean ||
                               static_cast<bool>(connection[5]);
        if (static_cast<std::string>(connection[2]) == "o" && connected)
        {
          ++node_links[static_cast<std::string>(connection[4])];
        }
      }
    }
  }
  for (size_t k = 0; k < topics.size(); ++k)
  {
    const auto entry = publishers.find(topics[k]);
    if (!foreign.count(topics[k]) || entry == publishers.end())
    {
      continue;
    }
    int smallest = std::numeric_limits<int>::max();
    for (const std::string& node : entry->second)
    {
      const auto& node_links = links[node];
      const auto count = node_links.find(topics[k]);
      smallest = std::min(smallest, count == node_links.end() ? 0 : count->second);
    }
    counts[k] = smallest;
  }
  return counts;
}

void SimulatorRos::stepAndPublish()
{
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  sim_->step();
  const auto t1 = Clock::now();
  if (!options_.sync)
  {
    publishClock();  // in sync mode once a period, with its states (stepPeriod): no node reads the steps between
  }
  if (!options_.sync && sim_->stepCount() % publish_every_ == 0)
  {
    publishStates();  // in sync mode at the end of each period instead (stepPeriod)
  }
  publishSonar();
  if (!sim_->lastCollisions().empty())
  {
    for (const CollisionEvent& event : sim_->lastCollisions())
    {
      ROS_WARN("amigobot_sim: collision at t = %.3f s: %s hit %s", event.time, io_[event.robot].name.c_str(),
               event.other < 0 ? "a wall" : io_[static_cast<size_t>(event.other)].name.c_str());
    }
    publishCollisions();
    publishClosestWall(true);
  }
  publishClosestWall(false);
  if (sim_->stepCount() % diagnostics_every_ == 0)
  {
    publishDiagnostics();
  }
  const auto t2 = Clock::now();
  core_seconds_ += std::chrono::duration<double>(t1 - t0).count();
  publish_seconds_ += std::chrono::duration<double>(t2 - t1).count();
}

void SimulatorRos::runSteps(uint64_t n)
{
  std::lock_guard<std::mutex> lock(lock_.mutex());
  for (uint64_t k = 0; k < n; ++k)
  {
    stepAndPublish();
  }
}

}  // namespace amigobot_sim
