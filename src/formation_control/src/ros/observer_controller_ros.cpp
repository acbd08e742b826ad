#include "formation_control/ros/observer_controller_ros.h"

#include "formation_control/ObserverState.h"
#include "formation_control/platoon_functions.h"
#include "formation_control/ros/common.h"

#include <geometry_msgs/Twist.h>

#include <cmath>

namespace formation_control
{
namespace
{
std::string lastName(const std::string& ns)
{
  const auto slash = ns.find_last_of('/');
  return slash == std::string::npos ? ns : ns.substr(slash + 1);
}
}  // namespace

ObserverControllerRos::ObserverControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh)
{
  ParameterReader params(pnh);
  robot_ = params.text("robot", lastName(nh.getNamespace()));
  period_ = 1.0 / params.positiveNumber("rate", 20.0);
  timeout_ = params.positiveNumber("timeout", 0.3);
  map_frame_ = params.text("map_frame", "map");
  odom_frame_ = params.text("odom_frame", robot_ + "/odom");
  const std::string platoon_topic = params.text("platoon_topic", "/platoon/state");
  const std::string design_topic = params.text("design_topic", "/platoon/design");
  // With the sonar safety layer: the demand goes to it, and what it applied comes back for the observer.
  const std::string command_topic = params.text("command_topic", "cmd_vel");
  const std::string applied_topic = params.text("applied_topic", "");
  // What the robot was sent (the driver's or the simulator's command path), for the observer to integrate.
  const std::string robot_applied_topic = params.text("robot_applied_topic", "");
  command_latency_ = params.number("command_latency", 0.0);
  if (command_latency_ < 0.0)
  {
    params.fail("command_latency", "must be >= 0 [s], got " + std::to_string(command_latency_));
  }
  sync_ = std::make_unique<SyncPort>(params, pnh);
  const std::string sync_broadcaster = params.text("sync_broadcaster", "/platoon_broadcaster/sync");
  const std::string sync_layer = params.text("sync_layer", "safety_layer/sync");
  const std::string sync_supervisor = params.text("sync_supervisor", "");  // with the drop-out supervisor
  params.throwIfAnyProblem();
  // Only this robot's block of the design is parsed (the reader says so when the robot is not in it).
  Design design;
  try
  {
    design = loadDesignParameter(pnh, ReadOptions::robotOnly(robot_));
  }
  catch (const ConfigurationError& e)
  {
    throw ConfigurationError(std::string(e.what()) + " [robot from parameter ~robot, default: the namespace]");
  }
  useDesign(design);
  design_switch_ = DesignSwitch(robot_);
  ROS_INFO_STREAM("observer_controller " << robot_ << ": design '" << design.name << "', observer order "
                                         << controller_->order() << ", rate " << 1.0 / period_ << " Hz, timeout "
                                         << timeout_ << " s, heading from odom + " << map_frame_ << " -> "
                                         << odom_frame_);

  cmd_pub_ = nh.advertise<geometry_msgs::Twist>(command_topic, sync_->queueSize(1));
  state_pub_ = nh.advertise<ObserverState>("observer_state", sync_->queueSize(10));
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  odom_sub_ = nh.subscribe("odom", 5, &ObserverControllerRos::onOdom, this, ros::TransportHints().tcpNoDelay());
  tf_static_sub_ = nh.subscribe("/tf_static", 10, &ObserverControllerRos::onStaticTf, this);
  if (!applied_topic.empty())
  {
    applied_sub_ =
        nh.subscribe(applied_topic, 10, &ObserverControllerRos::onApplied, this, ros::TransportHints().tcpNoDelay());
  }
  if (!robot_applied_topic.empty())
  {
    robot_applied_sub_ = nh.subscribe(robot_applied_topic, 10, &ObserverControllerRos::onRobotApplied, this,
                                      ros::TransportHints().tcpNoDelay());
    robot_applied_key_ = robot_applied_sub_.getTopic();
  }
  platoon_sub_ =
      nh.subscribe(platoon_topic, 5, &ObserverControllerRos::onPlatoon, this, ros::TransportHints().tcpNoDelay());
  design_sub_ = nh.subscribe(design_topic, 1, &ObserverControllerRos::onDesign, this);
  odom_key_ = odom_sub_.getTopic();
  platoon_key_ = platoon_sub_.getTopic();
  if (!sync_->enabled())
  {
    watchdog_ = nh.createTimer(ros::Duration(period_), &ObserverControllerRos::onWatchdog, this);
    return;
  }
  // Sync mode: the period's odometry (simulator) and broadcast (broadcaster) for the demand; with a safety layer,
  // its answer and what it applied for the observer.
  sync_->addProducer(sync_->simulatorTopic());
  sync_->addProducer(sync_broadcaster);
  sync_->addInput(odom_key_);
  sync_->addInput(platoon_key_);
  if (robot_applied_sub_)
  {
    sync_->addInput(robot_applied_key_);  // the simulator's, announced with the next period's odometry
  }
  if (!sync_supervisor.empty())
  {
    sync_->addProducer(sync_supervisor);
    sync_->addInput(design_sub_.getTopic());
  }
  if (applied_sub_)
  {
    applied_key_ = applied_sub_.getTopic();
    sync_->addProducer(nh.resolveName(sync_layer), 0, false, 1);
    sync_->addInput(applied_key_);
  }
  sync_->start(nh, robot_, [this] { onSyncChange(); });
}

ros::Time ObserverControllerRos::now() const
{
  return sync_->enabled() ? sync_now_ : ros::Time::now();
}

void ObserverControllerRos::publishCommand(const geometry_msgs::Twist& cmd)
{
  cmd_pub_.publish(cmd);
  sync_->published(cmd_pub_.getTopic());
}

void ObserverControllerRos::onSyncChange()
{
  // Stage 0: the demand; stage 1 (with a safety layer): its answer and what it applied (onApplied), then the
  // observer_state has gone out with it.
  sync_->runStages(static_cast<bool>(applied_sub_), [this](const ros::Time& now) {
    sync_now_ = now;
    std::vector<PlatoonState::ConstPtr> broadcasts;
    broadcasts.swap(pending_broadcasts_);
    for (const auto& msg : broadcasts)
    {
      handlePlatoon(msg);
    }
    watchdog();  // what the timer does on the wall clock, once a period (a stopped robot's heartbeat too)
  });
}

void ObserverControllerRos::useDesign(const Design& design)
{
  robot_index_ = design.robotIndex(robot_);
  controller_ = std::make_unique<ObserverController>(design, robot_index_);
  nominal_speed_ = design.nominal_speed;
  limits_ = design.limits;
  for (const Shape& shape : design.shapes)
  {
    lanes_[shape.name] = shape.offsets(robot_index_, 1);
  }
  if (design.scenario.track)
  {
    track_ = std::make_shared<const Track>(Track::build(*design.scenario.track));
  }
  tracker_ = std::make_unique<BroadcastTracker>(design, period_, timeout_);
}

void ObserverControllerRos::onDesign(const DesignUpdate::ConstPtr& msg)
{
  const std::string refusal = design_switch_.offer(msg->version, msg->robots, msg->design_yaml);
  if (!refusal.empty())
  {
    ROS_ERROR_STREAM("observer_controller " << robot_ << ": " << refusal);
    publishDiagnostic(diagnostics_pub_, "formation_control: " + robot_ + " observer controller", robot_,
                      diagnostic_msgs::DiagnosticStatus::WARN, refusal, {});
  }
  else
  {
    ROS_INFO_STREAM("observer_controller " << robot_ << ": design version " << msg->version << " received ("
                                           << msg->robots.size() << " robots: " << msg->reason << ")");
  }
  sync_->receivedId(design_sub_.getTopic(), msg->version);
}

void ObserverControllerRos::onStaticTf(const tf2_msgs::TFMessage::ConstPtr& msg)
{
  for (const auto& transform : msg->transforms)
  {
    static_tf_.setTransform(transform, "tf_static", true);
  }
  if (!have_map_offset_ && static_tf_.canTransform(map_frame_, odom_frame_, ros::Time(0)))
  {
    const auto t = static_tf_.lookupTransform(map_frame_, odom_frame_, ros::Time(0));
    const auto& q = t.transform.rotation;
    map_offset_yaw_ = yawOf(q.x, q.y, q.z, q.w);
    map_offset_x_ = t.transform.translation.x;
    map_offset_y_ = t.transform.translation.y;
    have_map_offset_ = true;
  }
}

void ObserverControllerRos::onOdom(const nav_msgs::Odometry::ConstPtr& msg)
{
  odom_ = msg;
  // In sync mode the receipt is the message's own period: the same in every run.
  last_odom_receipt_ = sync_->enabled() ? msg->header.stamp : ros::Time::now();
  sync_->received(odom_key_);
}

bool ObserverControllerRos::mapHeading(double* theta)
{
  if (!odom_ || !have_map_offset_)
  {
    return false;
  }
  const auto& q = odom_->pose.pose.orientation;
  *theta = wrapAngle(map_offset_yaw_ + yawOf(q.x, q.y, q.z, q.w));
  return std::isfinite(*theta);
}

void ObserverControllerRos::onPlatoon(const PlatoonState::ConstPtr& msg)
{
  if (sync_->enabled())
  {
    pending_broadcasts_.push_back(msg);
    sync_->receivedId(platoon_key_, msg->sequence);
    return;
  }
  handlePlatoon(msg);
}

void ObserverControllerRos::handlePlatoon(const PlatoonState::ConstPtr& msg)
{
  const ros::Time now = this->now();
  const DesignSwitch::Step next = design_switch_.onBroadcast(msg->design_version);
  if (next.kind == DesignSwitch::Step::Kind::WAITING)
  {
    // Like a lost broadcast: the update overtaken by this broadcast arrives within milliseconds; if it does not, the
    // watchdog stops the robot at the timeout.
    ROS_INFO_STREAM_THROTTLE(1.0, "observer_controller " << robot_ << ": " << next.reason);
    return;
  }
  if (next.kind == DesignSwitch::Step::Kind::LEFT_OUT)
  {
    if (running_ || status_ != next.reason)
    {
      stop(next.reason);  // a robot left out stands still; its heartbeat goes on (onWatchdog)
    }
    return;
  }
  if (next.kind == DesignSwitch::Step::Kind::SWITCH)
  {
    useDesign(*next.design);  // its tracker initialises the observer at this broadcast (z = L pinv(C) y)
    ROS_INFO_STREAM("observer_controller " << robot_ << ": switched to design version " << next.version << " ("
                                           << next.design->robotCount() << " robots)");
  }
  const PlatoonBroadcast broadcast = fromMessage(*msg);
  const BroadcastDecision decision = tracker_->offer(broadcast, now.toSec());
  if (decision.action == BroadcastDecision::Action::STOP)
  {
    stop(decision.reason);
    return;
  }
  if (decision.action == BroadcastDecision::Action::IGNORE)
  {
    ROS_DEBUG_STREAM("observer_controller " << robot_ << ": broadcast " << msg->sequence
                                            << " ignored: " << decision.reason);
    return;
  }
  if (!odom_ || (now - last_odom_receipt_).toSec() > timeout_)
  {
    stop("odometry stale or missing on " + odom_sub_.getTopic());
    return;
  }
  double theta = 0.0;
  if (!mapHeading(&theta))
  {
    stop("no heading: waiting for odometry and the static transform " + map_frame_ + " -> " + odom_frame_);
    return;
  }
  double path_heading = broadcast.path_heading;
  if (track_)
  {
    // The heading error to the tangent at the robot's own projection, and its lane's nominal command there.
    const auto& p = odom_->pose.pose.position;
    const double c = std::cos(map_offset_yaw_);
    const double s = std::sin(map_offset_yaw_);
    const FrenetPoint own =
        own_arc_.update(*track_, map_offset_x_ + c * p.x - s * p.y, map_offset_y_ + s * p.x + c * p.y);
    path_heading = own.heading;
    const double lane = lanes_.at(broadcast.shape);
    const double command_takes_effect_at = own.s + nominal_speed_ * command_latency_;  // [m] of arc length
    controller_->setNominal(laneNominal(
        nominal_speed_, laneCurvature(*track_, limits_, nominal_speed_, command_takes_effect_at, lane), lane));
  }
  const Vector y = observerMeasurement(broadcast, robot_index_, wrapAngle(theta - path_heading));
  geometry_msgs::Twist::ConstPtr robot_applied;
  robot_applied.swap(robot_applied_);
  if (decision.initialise)
  {
    controller_->reset();
    controller_->resetApplied({odom_->twist.twist.linear.x, odom_->twist.twist.angular.z});
    ROS_INFO_STREAM("observer_controller " << robot_ << ": running (observer initialised from the broadcast)");
  }
  else
  {
    // The last step's command and measurement were held until this broadcast's stamp: integrate the true interval
    // (longer than predicted after a lost broadcast). Then the wraps and events since the last used broadcast, the
    // missed ones included: z keeps tracking L S. What the robot was sent replaces the step's input first.
    if (robot_applied)
    {
      controller_->correctApplied({robot_applied->linear.x, robot_applied->angular.z});
    }
    controller_->retimeLastStep(decision.dt);
    controller_->applyStateJump(decision.state_jump);
    if (decision.missed > 0 && decision.new_events > 0)
    {
      ROS_INFO_STREAM("observer_controller " << robot_ << ": " << decision.missed << " broadcasts missed, with "
                                             << decision.new_events << " events: their jumps applied");
    }
  }
  // After the jumps: z then matches this broadcast's S under the old gains, from which the new mode's z is mapped
  // (a shape change on an arc is an event and a mode switch at once).
  controller_->setMode(static_cast<int>(broadcast.mode), y);
  last_event_id_ = msg->event_id;
  running_ = true;
  status_ = "running";
  const ControllerStep step = controller_->step(y, decision.dt);
  geometry_msgs::Twist cmd;
  cmd.linear.x = step.applied.linear;
  cmd.angular.z = step.applied.angular;
  publishCommand(cmd);
  flushPendingState();  // the layer never answered the last step: its state goes out as commanded
  awaiting_applied_ = static_cast<bool>(applied_sub_);  // the safety layer answers this step with what it applied
  awaiting_robot_applied_ = static_cast<bool>(robot_applied_sub_);
  publishState(msg->header.stamp, y, step);
  reportStatus();
}

void ObserverControllerRos::onWatchdog(const ros::TimerEvent&)
{
  watchdog();
}

void ObserverControllerRos::watchdog()
{
  const ros::Time now = this->now();
  if (running_ && now.toSec() - tracker_->lastUsedStamp() > timeout_)
  {
    stop("broadcast stale: none for more than the timeout of " + std::to_string(timeout_) + " s");
  }
  else if (running_ && (now - last_odom_receipt_).toSec() > timeout_)
  {
    stop("odometry stale: none for more than the timeout of " + std::to_string(timeout_) + " s");
  }
  else if (!running_)
  {
    // Keep telling a stopped robot to stand still (its own cmd_vel watchdog may be longer than ours), and keep the
    // heartbeat: the supervisor tells a stopped controller from a dead one by it.
    publishCommand(geometry_msgs::Twist());
    ControllerStep zero;
    publishState(now, Vector(), zero);
  }
  reportStatus();
}

void ObserverControllerRos::stop(const std::string& why)
{
  if (running_ || status_ != why)
  {
    ROS_WARN_STREAM_THROTTLE(1.0, "observer_controller " << robot_ << ": stopping: " << why);
  }
  running_ = false;
  awaiting_applied_ = false;
  awaiting_robot_applied_ = false;
  robot_applied_.reset();
  flushPendingState();
  status_ = why;
  tracker_->reset();  // the next valid broadcast starts a new run
  controller_->reset();
  publishCommand(geometry_msgs::Twist());
  ControllerStep zero;
  publishState(now(), Vector(), zero);
  reportStatus();
}

void ObserverControllerRos::onApplied(const geometry_msgs::Twist::ConstPtr& msg)
{
  // The answer to the last step (the layer answers every command in order; the next step is a period away).
  if (awaiting_applied_ && running_)
  {
    controller_->correctApplied({msg->linear.x, msg->angular.z});
    if (pending_state_)
    {
      // observer_state reports what reached cmd_vel (and the observer integrates), not the controller's command.
      pending_state_->safety_limited =
          pending_state_->applied.linear.x != msg->linear.x || pending_state_->applied.angular.z != msg->angular.z;
      pending_state_->applied.linear.x = msg->linear.x;
      pending_state_->applied.angular.z = msg->angular.z;
      const Vector& z = controller_->observerState();  // integrated with what was applied
      pending_state_->z.assign(z.data(), z.data() + z.size());
    }
  }
  awaiting_applied_ = false;
  flushPendingState();
  sync_->received(applied_key_);  // last: the period may end now
}

void ObserverControllerRos::onRobotApplied(const geometry_msgs::Twist::ConstPtr& msg)
{
  // The first answer to the last step counts (the command path answers every command in order).
  if (awaiting_robot_applied_ && running_)
  {
    robot_applied_ = msg;
  }
  awaiting_robot_applied_ = false;
  sync_->received(robot_applied_key_);
}

void ObserverControllerRos::flushPendingState()
{
  if (pending_state_)
  {
    state_pub_.publish(pending_state_);
    sync_->published(state_pub_.getTopic());
    pending_state_.reset();
  }
}

void ObserverControllerRos::publishState(const ros::Time& stamp, const Vector& y, const ControllerStep& step)
{
  ObserverState::Ptr state(new ObserverState);
  state->header.stamp = stamp;
  state->robot = robot_;
  state->running = running_;
  state->status = status_;
  const Vector& z = controller_->observerState();
  if (running_)
  {
    state->z.assign(z.data(), z.data() + z.size());
    state->y.assign(y.data(), y.data() + y.size());
  }
  state->demand.linear.x = step.demand.linear;
  state->demand.angular.z = step.demand.angular;
  state->applied.linear.x = step.applied.linear;
  state->applied.angular.z = step.applied.angular;
  state->saturated = step.saturated;
  state->event_id = last_event_id_;
  state->design_version = design_switch_.version();
  if (awaiting_applied_)
  {
    pending_state_ = state;  // published when the safety layer says what it applied (onApplied)
    return;
  }
  state_pub_.publish(state);
  sync_->published(state_pub_.getTopic());
}

void ObserverControllerRos::reportStatus()
{
  if (!announcer_.shouldAnnounce(running_, status_, now().toSec()))
  {
    return;
  }
  publishDiagnostic(diagnostics_pub_, "formation_control: " + robot_ + " observer controller", robot_,
                    running_ ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR,
                    status_, {{"event_id", std::to_string(last_event_id_)}});
}

}  // namespace formation_control
