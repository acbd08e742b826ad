#include "formation_control/ros/link_emulator.h"

#include "formation_control/PlatoonState.h"
#include "formation_control/parameter_rules.h"
#include "formation_control/ros/common.h"

#include <geometry_msgs/Twist.h>

#include <sstream>

namespace formation_control
{
namespace
{
const char* const PLATOON_STATE_TYPE = "formation_control/PlatoonState";
const char* const TWIST_TYPE = "geometry_msgs/Twist";
}  // namespace

LinkEmulatorRos::LinkEmulatorRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh)
{
  ParameterReader params(pnh);
  LinkParameters link;
  link.delay = params.number("delay", 0.0);
  link.jitter = params.number("jitter", 0.0);
  link.loss = params.number("loss", 0.0);
  link.reorder = params.number("reorder", 0.0);
  link.reorder_delay = params.number("reorder_delay", 0.0);
  for (const auto& row : params.numberRows("outages", 2, "[start, duration] in seconds"))
  {
    link.outages.push_back({row[0], row[1]});
  }
  link.outages_absolute = params.boolean("outages_absolute", false);
  const int seed = params.integer("seed", 1);
  params.fail("seed", nonNegativeIntegerRule(seed));
  link.seed = static_cast<uint64_t>(std::max(seed, 0));
  type_ = params.choice("type", "", {"", PLATOON_STATE_TYPE, TWIST_TYPE});
  queue_size_ = params.integer("queue_size", 100);
  if (queue_size_ <= 0)
  {
    params.fail("queue_size", "must be a positive integer, got " + std::to_string(queue_size_));
  }
  sync_ = std::make_unique<SyncPort>(params, pnh);
  // Sync mode: whose answers announce the messages on `in` (the broadcaster, or a robot's last layer).
  const std::string sync_upstream = params.text("sync_upstream", "");
  if (sync_->enabled() && sync_upstream.empty())
  {
    params.fail("sync_upstream", "must name the answer topic of the node that publishes on `in` in sync mode");
  }
  if (sync_->enabled() && type_.empty())
  {
    params.fail("type", "must be given in sync mode (its answer counts what it publishes on `out` from the start)");
  }
  const std::string link_problems = findLinkParameterProblems(link);
  std::istringstream lines(link_problems);
  for (std::string line; std::getline(lines, line);)
  {
    // "link parameter delay = -1 is invalid: ..." -> "parameter /ns/link/delay = -1 is invalid: ..."
    const std::string prefix = "link parameter ";
    const std::string rest = line.compare(0, prefix.size(), prefix) == 0 ? line.substr(prefix.size()) : line;
    const auto space = rest.find(' ');
    const std::string name = rest.substr(0, std::min(rest.find('['), space));
    params.fail(name, "(" + rest + ", docs/link_emulator.md)");
  }
  params.throwIfAnyProblem();
  model_ = std::make_unique<LinkModel>(link);

  if (type_ == PLATOON_STATE_TYPE)
  {
    connectTyped<PlatoonState>(queue_size_);
  }
  else if (type_ == TWIST_TYPE)
  {
    connectTyped<geometry_msgs::Twist>(queue_size_);
  }
  else
  {
    sub_ = nh_.subscribe("in", static_cast<uint32_t>(queue_size_), &LinkEmulatorRos::onAnyMessage, this,
                         ros::TransportHints().tcpNoDelay());
  }
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  report_timer_ = nh_.createTimer(ros::Duration(1.0), &LinkEmulatorRos::onReport, this);
  in_key_ = sub_.getTopic();
  out_key_ = nh_.resolveName("out");
  sync_->addProducer(sync_->simulatorTopic());
  sync_->addProducer(sync_upstream);
  sync_->addInput(in_key_);
  sync_->start(nh_, "", [this] { onSyncChange(); });
  std::ostringstream outages;
  for (const LinkOutage& outage : link.outages)
  {
    outages << " [" << outage.start << ", " << outage.duration << "]";
  }
  ROS_INFO_STREAM("link_emulator " << sub_.getTopic() << " -> " << nh_.resolveName("out") << ": delay " << link.delay
                                   << " s, jitter " << link.jitter << " s, loss " << link.loss << ", reorder "
                                   << link.reorder << " (+" << link.reorder_delay << " s), outages"
                                   << (link.outages.empty() ? " none" : outages.str())
                                   << (link.outages_absolute ? " (absolute)" : " (from the first message)") << ", seed "
                                   << link.seed << ", type " << (type_.empty() ? "any" : type_));
}

template <class Message>
void LinkEmulatorRos::connectTyped(int queue_size)
{
  // Advertise before subscribing: a subscriber of `out` can connect (and a start-paused simulator count it)
  // before the first message.
  pub_ = nh_.advertise<Message>("out", sync_->queueSize(static_cast<uint32_t>(queue_size)));
  sub_ = nh_.subscribe<Message>("in", static_cast<uint32_t>(queue_size), &LinkEmulatorRos::onTypedMessage<Message>,
                                this, ros::TransportHints().tcpNoDelay());
}

void LinkEmulatorRos::onAnyMessage(const topic_tools::ShapeShifter::ConstPtr& message)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!pub_)
    {
      // The first message tells the type; a later message of another type is dropped by roscpp's md5 check.
      pub_ = message->advertise(nh_, "out", static_cast<uint32_t>(queue_size_));
    }
  }
  arrive([message](ros::Publisher& publisher) { publisher.publish(message); });
}

void LinkEmulatorRos::arrive(std::function<void(ros::Publisher&)> publish)
{
  if (!sync_->enabled())
  {
    offer(std::move(publish), ros::Time::now());
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    arrived_.push_back(std::move(publish));
  }
  sync_->received(in_key_);
}

void LinkEmulatorRos::onSyncChange()
{
  while (sync_->ready())
  {
    const ros::Time now = sync_->stamp();
    std::vector<std::function<void(ros::Publisher&)>> arrived;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      arrived.swap(arrived_);
    }
    for (auto& publish : arrived)
    {
      offer(std::move(publish), now);  // sent at t_k, in the order they came
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // Delivered at the first period at or after its delivery time: the loop computes at period boundaries only
      // (1 ns of slack for a delay of whole periods).
      deliverDue(now.toSec() + 1e-9);
    }
    sync_->answer();
  }
}

void LinkEmulatorRos::offer(std::function<void(ros::Publisher&)> publish, const ros::Time& now)
{
  std::list<Wakeup> finished;  // destroyed outside the lock (a timer's destructor waits for its callback)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const LinkFate fate = model_->offer(now.toSec());
    if (!fate.delivered())
    {
      return;
    }
    pending_.push({fate.delivery_time, arrivals_++, std::move(publish)});
    if (sync_->enabled())
    {
      return;  // delivered by onSyncChange at its period
    }
    if (fate.delivery_time <= now.toSec())
    {
      deliverDue(now.toSec());  // no delay: at once (after any overdue one), without a timer
      return;
    }
    // One one-shot timer per delayed message; each delivers everything due when it fires. The fired ones are
    // dropped here, a second after their time, when they are surely done.
    for (auto it = wakeups_.begin(); it != wakeups_.end();)
    {
      auto next = std::next(it);
      if (it->time < now.toSec() - 1.0)
      {
        finished.splice(finished.end(), wakeups_, it);
      }
      it = next;
    }
    const double wait = std::max(fate.delivery_time - now.toSec(), 1e-6);
    wakeups_.push_back({fate.delivery_time,
                        nh_.createTimer(ros::Duration(wait), &LinkEmulatorRos::onWakeup, this, true /* one shot */)});
  }
}

void LinkEmulatorRos::onWakeup(const ros::TimerEvent&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  deliverDue(ros::Time::now().toSec());
}

void LinkEmulatorRos::deliverDue(double now)
{
  while (!pending_.empty() && pending_.top().delivery_time <= now)
  {
    pending_.top().publish(pub_);
    pending_.pop();
    sync_->published(out_key_);
  }
}

void LinkEmulatorRos::onReport(const ros::TimerEvent&)
{
  LinkCounters counters;
  std::size_t pending = 0;
  bool in_outage = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    counters = model_->counters();
    pending = pending_.size();
    in_outage = model_->inOutage(ros::Time::now().toSec());
  }
  publishDiagnostic(diagnostics_pub_, "formation_control: link " + sub_.getTopic() + " -> " + nh_.resolveName("out"),
                    sub_.getTopic(),
                    in_outage ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK,
                    in_outage ? "in an outage" : "emulating",
                    {{"offered", std::to_string(counters.offered)},
                     {"delivered", std::to_string(counters.delivered)},
                     {"lost", std::to_string(counters.lost)},
                     {"outage", std::to_string(counters.outage)},
                     {"held_back", std::to_string(counters.held_back)},
                     {"pending", std::to_string(pending)}});
}

}  // namespace formation_control
