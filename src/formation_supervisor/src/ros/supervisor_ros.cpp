#include "formation_supervisor/ros/supervisor_ros.h"

#include <formation_control/DesignUpdate.h>
#include <formation_control/ObserverState.h>
#include <formation_control/parameter_rules.h>
#include <formation_control/ros/common.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <observer_design/spec.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <sstream>

namespace formation_supervisor
{
namespace
{
using formation_control::ConfigurationError;

/// The spec's scenario.supervisor.on_loss, or keep_slots.
std::string specOnLoss(const observer_design::FormationSpec& spec)
{
  if (spec.scenario_yaml.empty())
  {
    return "keep_slots";
  }
  const YAML::Node scenario = YAML::Load(spec.scenario_yaml);
  const YAML::Node rule = scenario["supervisor"] ? scenario["supervisor"]["on_loss"] : YAML::Node();
  return rule && rule.IsScalar() ? rule.as<std::string>() : "keep_slots";
}

std::string joined(const std::vector<std::string>& names)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    out << (i ? ", " : "") << names[i];
  }
  return out.str();
}
}  // namespace

SupervisorRos::SupervisorRos(ros::NodeHandle nh, ros::NodeHandle pnh)
{
  formation_control::ParameterReader params(pnh);
  const std::string spec_file = params.text("spec_file", "");
  params.fail("spec_file", formation_control::nonEmptyRule(spec_file));
  const double rate = params.positiveNumber("rate", 20.0);
  SupervisorConfig config;
  config.loss_timeout = params.positiveNumber("loss_timeout", config.loss_timeout);
  config.heartbeat_timeout = params.positiveNumber("heartbeat_timeout", config.heartbeat_timeout);
  config.monitor_heartbeat = params.boolean("monitor_heartbeat", config.monitor_heartbeat);
  config.rejoin_after = params.positiveNumber("rejoin_after", config.rejoin_after);
  config.rejoin_max_gap = params.positiveNumber("rejoin_max_gap", config.rejoin_max_gap);
  const std::string pose_source =
      params.choice("pose_source", "ground_truth", {"pose_topic", "odometry_topic", "ground_truth"});
  const std::string pose_topic_pattern = params.text("pose_topic_pattern", "{robot}/pose");
  params.fail("pose_topic_pattern", formation_control::topicPatternRule(pose_topic_pattern));
  const std::string odometry_topic_pattern =
      params.text("odometry_topic_pattern", pose_source == "ground_truth" ? "{robot}/ground_truth" : "{robot}/odom");
  params.fail("odometry_topic_pattern", formation_control::topicPatternRule(odometry_topic_pattern));
  const std::string design_topic = params.text("design_topic", "/platoon/design");
  const bool precompute = params.boolean("precompute", true);
  sync_ = std::make_unique<formation_control::SyncPort>(params, pnh);
  const std::string sync_controllers = params.text("sync_controllers", "/{robot}/observer_controller/sync");
  params.throwIfAnyProblem();

  const observer_design::SpecParseResult parsed = observer_design::parseSpecFile(spec_file);
  if (!parsed.ok())
  {
    throw ConfigurationError("formation_supervisor: ~spec_file " + spec_file + ":\n" + parsed.errorText());
  }
  RedesignOptions options;
  const std::string on_loss = params.text("on_loss", specOnLoss(parsed.spec));
  if (!parseReductionRule(on_loss, &options.rule))
  {
    params.fail("on_loss", "must be keep_slots or close_ranks (docs/dropout.md), got '" + on_loss + "'");
  }
  params.throwIfAnyProblem();
  team_ = parsed.spec.robots;
  redesigner_ = std::make_unique<Redesigner>(parsed.spec, options);
  if (precompute)
  {
    const auto start = std::chrono::steady_clock::now();
    const int designed = redesigner_->precomputeSingleLosses();
    ROS_INFO_STREAM("formation_supervisor: "
                    << designed << " single-loss designs precomputed in "
                    << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s");
  }
  supervisor_ = std::make_unique<Supervisor>(team_, ros::Time::now().toSec(), config);

  for (std::size_t t = 0; t < team_.size(); ++t)
  {
    const std::string& robot = team_[t];
    const std::string pose_topic = formation_control::expandTopicPattern(
        pose_source == "pose_topic" ? pose_topic_pattern : odometry_topic_pattern, robot);
    pose_keys_.push_back(nh.resolveName(pose_topic));
    state_keys_.push_back(nh.resolveName(robot + "/observer_state"));
    const auto note_pose = [this, robot, t](const ros::Time& stamp) {
      // Receipt time (the source's clock may differ); in sync mode the pose's own period.
      observations_.poses.push_back({robot, sync_->enabled() ? stamp.toSec() : ros::Time::now().toSec()});
      sync_->received(pose_keys_[t]);
    };
    if (pose_source == "pose_topic")
    {
      subscribers_.push_back(nh.subscribe<geometry_msgs::PoseStamped>(
          formation_control::expandTopicPattern(pose_topic_pattern, robot), sync_->queueSize(2),
          [note_pose](const geometry_msgs::PoseStamped::ConstPtr& m) { note_pose(m->header.stamp); }));
    }
    else
    {
      subscribers_.push_back(nh.subscribe<nav_msgs::Odometry>(
          formation_control::expandTopicPattern(odometry_topic_pattern, robot), sync_->queueSize(2),
          [note_pose](const nav_msgs::Odometry::ConstPtr& m) { note_pose(m->header.stamp); }));
    }
    subscribers_.push_back(nh.subscribe<formation_control::ObserverState>(
        robot + "/observer_state", sync_->queueSize(10),
        [this, robot, t](const formation_control::ObserverState::ConstPtr& m) {
          observations_.heartbeats.push_back(
              {robot, sync_->enabled() ? m->header.stamp.toSec() : ros::Time::now().toSec()});
          sync_->received(state_keys_[t]);
        }));
  }
  subscribers_.push_back(nh.subscribe("/diagnostics", 50, &SupervisorRos::onDiagnostics, this));
  remove_service_ = pnh.advertiseService("remove_robot", &SupervisorRos::onRemove, this);
  add_service_ = pnh.advertiseService("add_robot", &SupervisorRos::onAdd, this);
  design_pub_ = nh.advertise<formation_control::DesignUpdate>(design_topic, 1, true);
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  design_key_ = design_pub_.getTopic();
  if (!sync_->enabled())
  {
    timer_ = nh.createTimer(ros::Duration(1.0 / rate), &SupervisorRos::onTimer, this);
  }
  else
  {
    // Sync mode: an update every period, from the period's poses and the heartbeats of the period before.
    sync_->addProducer(sync_->simulatorTopic());
    for (std::size_t t = 0; t < team_.size(); ++t)
    {
      sync_->addInput(pose_keys_[t]);
      sync_->addInput(state_keys_[t]);
      sync_->addProducer(formation_control::expandTopicPattern(sync_controllers, team_[t]), 1);
    }
    sync_->start(nh, "", [this] { onSyncChange(); });
  }
  ROS_INFO_STREAM("formation_supervisor: team " << joined(team_) << ", on_loss " << toString(options.rule)
                                                << ", loss_timeout " << config.loss_timeout << " s, rejoin_after "
                                                << config.rejoin_after << " s, designs on " << design_topic);
}

void SupervisorRos::onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
{
  // The driver's "amigobot_driver <robot>: connection" status (docs/deployment.md): OK means connected.
  for (const auto& status : msg->status)
  {
    const std::string prefix = "amigobot_driver ", suffix = ": connection";
    if (status.name.size() <= prefix.size() + suffix.size() || status.name.compare(0, prefix.size(), prefix) != 0 ||
        status.name.compare(status.name.size() - suffix.size(), suffix.size(), suffix) != 0)
    {
      continue;
    }
    const std::string robot = status.name.substr(prefix.size(), status.name.size() - prefix.size() - suffix.size());
    if (std::find(team_.begin(), team_.end(), robot) != team_.end())
    {
      observations_.links.push_back(
          {robot, status.level == diagnostic_msgs::DiagnosticStatus::OK, ros::Time::now().toSec()});
    }
  }
}

bool SupervisorRos::onRemove(ChangeRobot::Request& request, ChangeRobot::Response& response)
{
  std::string error;
  response.success = supervisor_->requestRemove(request.robot, &error);
  response.message = response.success ? request.robot + " will be removed at the next update" : error;
  return true;
}

bool SupervisorRos::onAdd(ChangeRobot::Request& request, ChangeRobot::Response& response)
{
  std::string error;
  response.success = supervisor_->requestAdd(request.robot, &error);
  response.message = response.success ? request.robot + " will rejoin at the next update if it is healthy" : error;
  return true;
}

void SupervisorRos::onTimer(const ros::TimerEvent&)
{
  update(ros::Time::now());
}

void SupervisorRos::onSyncChange()
{
  while (sync_->ready())
  {
    update(sync_->stamp());
    sync_->answer();
  }
}

void SupervisorRos::update(const ros::Time& now)
{
  const Decision decision = supervisor_->update(now.toSec(), observations_);
  observations_ = Observations();
  std::ostringstream events;
  for (const SupervisorEvent& event : decision.events)
  {
    ROS_WARN_STREAM("formation_supervisor: " << event.message);
    events << (events.tellp() > 0 ? "; " : "") << event.message;
  }
  if (!decision.events.empty())
  {
    last_reason_ = events.str();
    last_detected_ = now;
  }
  if (decision.halt)
  {
    report(diagnostic_msgs::DiagnosticStatus::ERROR,
           "every robot lost: nothing to design for, the formation stops (" + last_reason_ + ")");
    return;
  }
  if (decision.redesign)
  {
    // On the supervisor's own thread: under 0.03 s up to N = 20, 0.3 s at N = 50 (precomputed: under 0.01 s).
    const RedesignResult result = redesigner_->redesign(decision.redesign_robots);
    supervisor_->redesignFinished(result.ok(), result.version);
    if (!result.ok())
    {
      report(diagnostic_msgs::DiagnosticStatus::ERROR,
             "no design for [" + joined(decision.redesign_robots) + "]: " + result.error);
      return;
    }
    formation_control::DesignUpdate::Ptr update(new formation_control::DesignUpdate);
    update->header.stamp = now;
    update->version = static_cast<uint32_t>(result.version);
    update->robots = result.robots;
    update->team = team_;
    update->rule = toString(result.rule);
    update->reason = last_reason_;
    update->detected = last_detected_;
    update->design_seconds = result.timings.total;
    update->design_yaml = result.design_yaml;
    design_pub_.publish(update);
    sync_->publishedId(design_key_, update->version);
    ROS_INFO_STREAM("formation_supervisor: design version " << result.version << " for " << joined(result.robots)
                                                            << " published (" << result.timings.total << " s"
                                                            << (result.from_cache ? ", precomputed" : "") << ")");
  }
  const bool whole = decision.active.size() == team_.size() && !decision.in_flight;
  std::ostringstream status;
  status << "design version " << decision.active_version << ": " << joined(decision.active);
  if (!whole && !last_reason_.empty())
  {
    status << " (" << last_reason_ << ")";
  }
  report(whole ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN, status.str());
}

void SupervisorRos::report(unsigned char level, const std::string& message)
{
  const ros::Time now = ros::Time::now();
  if (message == reported_ && (now - last_report_).toSec() < 1.0)
  {
    return;
  }
  reported_ = message;
  last_report_ = now;
  formation_control::publishDiagnostic(diagnostics_pub_, "formation_supervisor", "platoon", level, message);
}

}  // namespace formation_supervisor
