#include "formation_control/ros/centralized_controller_ros.h"

#include "formation_control/ObserverState.h"
#include "formation_control/parameter_rules.h"
#include "formation_control/ros/common.h"

#include <geometry_msgs/Twist.h>

#include <algorithm>
#include <cmath>

namespace formation_control
{
CentralizedControllerRos::CentralizedControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh)
  : design_(loadDesignParameter(pnh))
{
  ParameterReader params(pnh);
  period_ = 1.0 / params.positiveNumber("rate", 20.0);
  timeout_ = params.positiveNumber("timeout", 0.3);
  const std::string platoon_topic = params.text("platoon_topic", "/platoon/state");
  const std::string design_topic = params.text("design_topic", "/platoon/design");
  // With the sonar safety layers: each robot's demand goes to its layer, what it applied comes back.
  const std::string command_topic = params.text("command_topic", "cmd_vel");
  const std::string applied_topic = params.text("applied_topic", "");
  command_latency_ = params.number("command_latency", 0.0);
  if (command_latency_ < 0.0)
  {
    params.fail("command_latency", "must be >= 0 [s], got " + std::to_string(command_latency_));
  }
  compensate_broadcast_age_ = params.boolean("compensate_broadcast_age", false);
  sync_ = std::make_unique<SyncPort>(params, pnh);
  const std::string sync_broadcaster = params.text("sync_broadcaster", "/platoon_broadcaster/sync");
  const std::string sync_layers = params.text("sync_layers", "/{robot}/safety_layer/sync");
  const std::string sync_supervisor = params.text("sync_supervisor", "");  // with the drop-out supervisor
  params.throwIfAnyProblem();
  if (design_.scenario.track)
  {
    track_ = std::make_shared<const Track>(Track::build(*design_.scenario.track));
  }
  team_ = design_.robots;
  design_switch_ = DesignSwitch("", 0, team_);
  useDesign(design_);
  for (const auto& robot : team_)
  {
    cmd_pubs_.push_back(nh.advertise<geometry_msgs::Twist>(robot + "/" + command_topic, sync_->queueSize(1)));
    state_pubs_.push_back(nh.advertise<ObserverState>(robot + "/observer_state", sync_->queueSize(10)));
  }
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  for (int t = 0; !applied_topic.empty() && t < static_cast<int>(team_.size()); ++t)
  {
    applied_keys_.push_back(nh.resolveName(team_[t] + "/" + applied_topic));
    // The limiter's reference is what the robot's safety layer applied.
    applied_subs_.push_back(nh.subscribe<geometry_msgs::Twist>(
        team_[t] + "/" + applied_topic, 10,
        [this, t](const geometry_msgs::Twist::ConstPtr& m) {
          const int i = active_of_team_[t];
          if (running_ && i >= 0 && std::isfinite(m->linear.x) && std::isfinite(m->angular.z))
          {
            controller_->resetApplied(i, {m->linear.x, m->angular.z});
          }
          sync_->received(applied_keys_[t]);
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
  platoon_sub_ =
      nh.subscribe(platoon_topic, 5, &CentralizedControllerRos::onPlatoon, this, ros::TransportHints().tcpNoDelay());
  design_sub_ = nh.subscribe(design_topic, 1, &CentralizedControllerRos::onDesign, this);
  platoon_key_ = platoon_sub_.getTopic();
  if (!sync_->enabled())
  {
    watchdog_ = nh.createTimer(ros::Duration(period_), &CentralizedControllerRos::onWatchdog, this);
  }
  else
  {
    sync_->addProducer(sync_->simulatorTopic());
    sync_->addProducer(sync_broadcaster);
    sync_->addInput(platoon_key_);
    if (!sync_supervisor.empty())
    {
      sync_->addProducer(sync_supervisor);
      sync_->addInput(design_sub_.getTopic());
    }
    for (std::size_t t = 0; t < applied_keys_.size(); ++t)
    {
      sync_->addProducer(expandTopicPattern(sync_layers, team_[t]), 0, false, 1);
      sync_->addInput(applied_keys_[t]);
    }
    sync_->start(nh, "", [this] { onSyncChange(); });
  }
  ROS_INFO_STREAM("centralized_controller: design '" << design_.name << "', " << design_.robotCount()
                                                     << " robots, u = F S, timeout " << timeout_ << " s");
}

void CentralizedControllerRos::useDesign(const Design& design)
{
  design_ = design;
  active_of_team_.assign(team_.size(), -1);
  for (std::size_t t = 0; t < team_.size(); ++t)
  {
    active_of_team_[t] = design_.robotIndex(team_[t]);
  }
  controller_ = std::make_unique<CentralizedController>(design_);
  tracker_ = std::make_unique<BroadcastTracker>(design_, period_, timeout_);
}

void CentralizedControllerRos::onDesign(const DesignUpdate::ConstPtr& msg)
{
  const std::string refusal = design_switch_.offer(msg->version, msg->robots, msg->design_yaml);
  if (!refusal.empty())
  {
    ROS_ERROR_STREAM("centralized_controller: " << refusal);
    publishDiagnostic(diagnostics_pub_, "formation_control: centralized controller", "platoon",
                      diagnostic_msgs::DiagnosticStatus::WARN, refusal);
  }
  else
  {
    ROS_INFO_STREAM("centralized_controller: design version " << msg->version << " received (" << msg->robots.size()
                                                              << " robots: " << msg->reason << ")");
  }
  sync_->receivedId(design_sub_.getTopic(), msg->version);
}

ros::Time CentralizedControllerRos::now() const
{
  return sync_->enabled() ? sync_now_ : ros::Time::now();
}

void CentralizedControllerRos::onSyncChange()
{
  // Stage 0: every robot's command; stage 1 (with safety layers): their answers (what they applied is taken as it
  // comes).
  sync_->runStages(!applied_keys_.empty(), [this](const ros::Time& now) {
    sync_now_ = now;
    std::vector<PlatoonState::ConstPtr> broadcasts;
    broadcasts.swap(pending_broadcasts_);
    for (const auto& msg : broadcasts)
    {
      handlePlatoon(msg);
    }
    watchdog();  // what the timer does on the wall clock, once a period
  });
}

void CentralizedControllerRos::onPlatoon(const PlatoonState::ConstPtr& msg)
{
  if (sync_->enabled())
  {
    pending_broadcasts_.push_back(msg);
    sync_->receivedId(platoon_key_, msg->sequence);
    return;
  }
  handlePlatoon(msg);
}

void CentralizedControllerRos::handlePlatoon(const PlatoonState::ConstPtr& msg)
{
  const DesignSwitch::Step next = design_switch_.onBroadcast(msg->design_version);
  if (next.kind == DesignSwitch::Step::Kind::WAITING)
  {
    // Like a lost broadcast: its update arrives within milliseconds, or the watchdog stops the robots.
    ROS_INFO_STREAM_THROTTLE(1.0, "centralized_controller: " << next.reason);
    return;
  }
  if (next.kind == DesignSwitch::Step::Kind::SWITCH)
  {
    useDesign(*next.design);
    ROS_INFO_STREAM("centralized_controller: switched to design version " << next.version << " ("
                                                                          << design_.robotCount() << " robots)");
  }
  const PlatoonBroadcast broadcast = fromMessage(*msg);
  const BroadcastDecision decision = tracker_->offer(broadcast, now().toSec());
  if (decision.action == BroadcastDecision::Action::STOP)
  {
    stop(decision.reason);
    return;
  }
  if (decision.action == BroadcastDecision::Action::IGNORE)
  {
    return;  // nothing new (u = F S needs no jumps: S arrives whole)
  }
  if (decision.initialise)
  {
    for (int i = 0; i < design_.robotCount(); ++i)
    {
      controller_->resetApplied(i, VelocityCommand());  // the robots were told to stand still
    }
  }
  running_ = true;
  status_ = "running";
  event_id_ = msg->event_id;
  if (broadcast.on_track)
  {
    // Over a link the command takes effect (age of the broadcast + command latency) after the poses it is made
    // from: the feed-forward is then taken that far ahead of each robot's slot (its own arc length is not in the
    // broadcast), so a delayed command still turns where the lane turns.
    const double ahead = (command_latency_ > 0.0 || compensate_broadcast_age_) && track_ ?
                             design_.nominal_speed * (now().toSec() - broadcast.stamp + command_latency_) :
                             0.0;  // [m]
    const Matrix& offsets = design_.shapeOffsets(broadcast.shape);
    for (int i = 0; i < design_.robotCount(); ++i)
    {
      const double lane = offsets(i, 1);
      const double curvature = ahead > 0.0 ?
                                   laneCurvature(*track_, design_.limits, design_.nominal_speed,
                                                 broadcast.reference_arc_length + offsets(i, 0) + ahead, lane) :
                                   broadcast.track_curvature[i];
      controller_->setNominal(i, laneNominal(design_.nominal_speed, curvature, lane));
    }
  }
  controller_->setMode(static_cast<int>(broadcast.mode));
  const Vector s = platoonState(broadcast);
  publish(msg->header.stamp, controller_->step(s, decision.dt), s);
}

void CentralizedControllerRos::publish(const ros::Time& stamp, const std::vector<ControllerStep>& steps,
                                       const Vector& s)
{
  const int robot_count = design_.robotCount();
  for (std::size_t t = 0; t < team_.size(); ++t)
  {
    const int i = active_of_team_[t];
    ObserverState::Ptr state(new ObserverState);
    state->header.stamp = stamp;
    state->robot = team_[t];
    state->design_version = design_switch_.version();
    if (i < 0)
    {
      // Not in the design in force: told to stand still, its state says so (a heartbeat of the baseline).
      cmd_pubs_[t].publish(geometry_msgs::Twist());
      sync_->published(cmd_pubs_[t].getTopic());
      state->status = "not in design version " + std::to_string(design_switch_.version());
      state_pubs_[t].publish(state);
      sync_->published(state_pubs_[t].getTopic());
      continue;
    }
    geometry_msgs::Twist cmd;
    cmd.linear.x = steps[i].applied.linear;
    cmd.angular.z = steps[i].applied.angular;
    cmd_pubs_[t].publish(cmd);
    sync_->published(cmd_pubs_[t].getTopic());
    state->running = running_;
    state->status = status_;
    if (running_)
    {
      state->y.push_back(s(i));
      state->y.insert(state->y.end(), s.data() + robot_count, s.data() + s.size());
    }
    state->demand.linear.x = steps[i].demand.linear;
    state->demand.angular.z = steps[i].demand.angular;
    state->applied = cmd;
    state->saturated = steps[i].saturated;
    state->event_id = event_id_;
    state_pubs_[t].publish(state);
    sync_->published(state_pubs_[t].getTopic());
  }
  if (announcer_.shouldAnnounce(running_, status_, now().toSec()))
  {
    publishDiagnostic(diagnostics_pub_, "formation_control: centralized controller", "platoon",
                      running_ ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
                      status_);
  }
}

void CentralizedControllerRos::onWatchdog(const ros::TimerEvent&)
{
  watchdog();
}

void CentralizedControllerRos::watchdog()
{
  const ros::Time now = this->now();
  if (running_ && now.toSec() - tracker_->lastUsedStamp() > timeout_)
  {
    stop("broadcast stale: none for more than the timeout of " + std::to_string(timeout_) + " s");
  }
  else if (!running_)
  {
    stop(status_);
  }
}

void CentralizedControllerRos::stop(const std::string& why)
{
  if (running_ || why != status_)
  {
    ROS_WARN_STREAM_THROTTLE(1.0, "centralized_controller: stopping: " << why);
  }
  running_ = false;
  status_ = why;
  tracker_->reset();  // the next valid broadcast starts a new run
  publish(now(), std::vector<ControllerStep>(design_.robotCount()), Vector());
}

}  // namespace formation_control
