#include "formation_control/ros/safety_layer_ros.h"

#include "formation_control/ros/common.h"

#include <std_msgs/Float64.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace formation_control
{
namespace
{
std::string lastName(const std::string& ns)
{
  const auto slash = ns.find_last_of('/');
  return slash == std::string::npos ? ns : ns.substr(slash + 1);
}

std::string fixed(double value, int digits = 3)
{
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}
}  // namespace

SafetyLayerRos::SafetyLayerRos(ros::NodeHandle nh, ros::NodeHandle pnh)
{
  ParameterReader params(pnh);
  robot_ = params.text("robot", lastName(nh.getNamespace()));
  Design design;
  try
  {
    design = loadDesignParameter(pnh, ReadOptions::robotOnly(robot_));
  }
  catch (const ConfigurationError& e)
  {
    throw ConfigurationError(std::string(e.what()) + " [robot from parameter ~robot, default: the namespace]");
  }
  SafetyConfig config;
  config.limits = design.limits;
  config.deceleration = params.positiveNumber("deceleration", 0.8 * design.limits.max_linear_acceleration);
  config.margin = params.number("margin", config.margin);
  config.latency = params.number("latency", config.latency);
  config.latency_memory = params.number("latency_memory", config.latency_memory);
  config.corridor_margin = params.number("corridor_margin", config.corridor_margin);
  config.side_distance = params.positiveNumber("side_distance", config.side_distance);
  config.side_slowdown = params.number("side_slowdown", config.side_slowdown);
  config.side_turn_rate = params.number("side_turn_rate", config.side_turn_rate);
  config.ahead_turn_distance = params.number("ahead_turn_distance", config.ahead_turn_distance);
  config.ahead_turn_rate = params.number("ahead_turn_rate", config.ahead_turn_rate);
  config.yield_after = params.number("yield_after", config.yield_after);
  config.yield_duration = params.number("yield_duration", config.yield_duration);
  config.yield_turn_rate = params.number("yield_turn_rate", config.yield_turn_rate);
  config.yield_speed = params.number("yield_speed", config.yield_speed);
  config.sonar_timeout = params.positiveNumber("sonar_timeout", config.sonar_timeout);
  config.beam_width = params.positiveNumber("beam_width_deg", 30.0) * M_PI / 180.0;
  config.approach_threshold = params.number("approach_threshold", config.approach_threshold);
  max_rate_gap_ = params.positiveNumber("max_rate_gap", 0.35);
  const std::string demand_topic = params.text("demand_topic", "safety_demand");
  const std::string applied_topic = params.text("applied_topic", "safety_applied");
  const std::string command_topic = params.text("command_topic", "cmd_vel");
  const std::string sonar_prefix = params.text("sonar_prefix", "sonar/");
  max_gap_ = params.positiveNumber("max_gap", 0.2);
  sync_ = std::make_unique<SyncPort>(params, pnh);
  // Sync mode: its demand comes from the robot's observer controller, or from the centralised baseline (their
  // first-stage answers: the demand is out).
  const std::string sync_controller = params.text("sync_controller", "observer_controller/sync_partial");
  // The core's rules (deceleration within the limits, ranges of each value), each with the parameter's name.
  std::istringstream problems(config.validate());
  for (std::string line; std::getline(problems, line);)
  {
    const auto space = line.find(' ');
    params.fail(line.substr(0, space), line.substr(line.find("must")));
  }
  params.throwIfAnyProblem();
  layer_ = std::make_unique<SafetyLayer>(config);

  stamps_.assign(AMIGOBOT_SONAR_COUNT, -1.0);
  last_rates_.assign(AMIGOBOT_SONAR_COUNT, std::numeric_limits<double>::quiet_NaN());
  cmd_pub_ = nh.advertise<geometry_msgs::Twist>(command_topic, sync_->queueSize(1));
  applied_pub_ = nh.advertise<geometry_msgs::Twist>(applied_topic, sync_->queueSize(10));
  time_pub_ = nh.advertise<std_msgs::Float64>("safety_intervention_time", 1, true);
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    sonar_subs_.push_back(nh.subscribe<sensor_msgs::Range>(
        sonar_prefix + std::to_string(k), 5, [this, k](const sensor_msgs::Range::ConstPtr& m) { onSonar(k, m); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
  }
  // Last: a connected demand means the sonar subscriptions exist (the simulator's start gate counts it).
  demand_sub_ = nh.subscribe(demand_topic, 10, &SafetyLayerRos::onDemand, this, ros::TransportHints().tcpNoDelay());
  report_timer_ = nh.createTimer(ros::Duration(1.0), &SafetyLayerRos::onReport, this);
  sonar_key_ = nh.resolveName("sonar");
  demand_key_ = demand_sub_.getTopic();
  sync_->addProducer(sync_->simulatorTopic());
  sync_->addProducer(nh.resolveName(sync_controller));
  sync_->addInput(sonar_key_);
  sync_->addInput(demand_key_);
  sync_->start(nh, robot_, [this] { onSyncChange(); });
  ROS_INFO_STREAM("safety_layer " << robot_ << ": deceleration " << config.deceleration << " m/s^2, margin "
                                  << config.margin << " m, latency " << config.latency << " s, side_distance "
                                  << config.side_distance << " m, sonar_timeout " << config.sonar_timeout << " s; "
                                  << demand_sub_.getTopic() << " -> " << cmd_pub_.getTopic() << " (applied on "
                                  << applied_pub_.getTopic() << ")");
  std_msgs::Float64 zero;
  time_pub_.publish(zero);
}

void SafetyLayerRos::onSonar(int k, const sensor_msgs::Range::ConstPtr& msg)
{
  const double stamp = msg->header.stamp.toSec() > 0.0 ? msg->header.stamp.toSec() : ros::Time::now().toSec();
  const double previous = readings_[k].range, dt = stamp - stamps_[k];
  const double range = msg->range;
  // The range rate from this transducer's last two readings (a moving obstacle; unknown across a gap). A jump of
  // the echo (the cone turning from one object to another as the robot turns) gives one large rate followed by a
  // small one, a robot closing in gives large rates in a row: the smaller of the last two rates is kept.
  const double rate =
      stamps_[k] >= 0.0 && dt > 0.0 && dt <= max_rate_gap_ && std::isfinite(previous) && std::isfinite(range) ?
          (previous - range) / dt :
          std::numeric_limits<double>::quiet_NaN();
  readings_[k].closing_speed = std::isnan(rate) || std::isnan(last_rates_[k]) ?
                                   std::numeric_limits<double>::quiet_NaN() :
                                   std::min(rate, last_rates_[k]);
  last_rates_[k] = rate;
  readings_[k].range = range;
  stamps_[k] = stamp;
  // Each transducer's readings come in order on its own topic and depend on nothing else: taken at once.
  sync_->received(sonar_key_);
}

void SafetyLayerRos::onDemand(const geometry_msgs::Twist::ConstPtr& msg)
{
  if (sync_->enabled())
  {
    pending_demands_.push_back(msg);
    sync_->received(demand_key_);
    return;
  }
  applyDemand(*msg, ros::Time::now());
}

void SafetyLayerRos::onSyncChange()
{
  while (sync_->ready())
  {
    // Every reading up to t_k and this period's demand (if the controller sent one) are here: the same inputs in
    // whatever order the connections delivered them.
    const ros::Time now = sync_->stamp();
    for (const auto& demand : pending_demands_)
    {
      applyDemand(*demand, now);
    }
    pending_demands_.clear();
    sync_->answer();
  }
}

void SafetyLayerRos::applyDemand(const geometry_msgs::Twist& demand, const ros::Time& now_time)
{
  const double now = now_time.toSec();
  SonarReadings readings = readings_;
  for (int k = 0; k < AMIGOBOT_SONAR_COUNT; ++k)
  {
    readings[k].age = stamps_[k] < 0.0 ? std::numeric_limits<double>::infinity() : std::max(0.0, now - stamps_[k]);
  }
  const double since_last = last_demand_time_ >= 0.0 ? now - last_demand_time_ : 0.0;
  const SafetyOutput out =
      layer_->step({demand.linear.x, demand.angular.z}, readings, last_applied_.linear, since_last);
  // Time in effect of the previous command: counted as intervention time when it was an intervention.
  if (last_demand_time_ >= 0.0 && last_.intervened())
  {
    total_time_ += std::min(max_gap_, std::max(0.0, now - last_demand_time_));
  }
  last_demand_time_ = now;
  last_ = out;
  last_applied_ = out.command;
  geometry_msgs::Twist cmd;
  cmd.linear.x = out.command.linear;
  cmd.angular.z = out.command.angular;
  cmd_pub_.publish(cmd);
  applied_pub_.publish(cmd);
  sync_->published(cmd_pub_.getTopic());
  sync_->published(applied_pub_.getTopic());
  if (out.intervened() && !intervening_)
  {
    intervening_ = true;
    ++episodes_;
    episode_start_ = now;
    episode_reasons_ = out.reasons;
    episode_text_ = out.text;
    ROS_INFO_STREAM("safety_layer " << robot_ << ": intervening at t = " << fixed(now) << " s: " << out.text);
    publishReport(now_time);
  }
  else if (out.intervened())
  {
    episode_reasons_ |= out.reasons;
  }
  else if (intervening_)
  {
    intervening_ = false;
    ROS_INFO_STREAM("safety_layer " << robot_ << ": intervened for " << fixed(now - episode_start_)
                                    << " s from t = " << fixed(episode_start_) << " s ("
                                    << describeReasons(episode_reasons_) << "); total " << fixed(total_time_) << " s");
    publishReport(now_time);
  }
}

void SafetyLayerRos::onReport(const ros::TimerEvent&)
{
  publishReport(ros::Time::now());
}

void SafetyLayerRos::publishReport(const ros::Time& now)
{
  std_msgs::Float64 total;
  total.data = total_time_;
  time_pub_.publish(total);
  std::string message;
  unsigned char level = diagnostic_msgs::DiagnosticStatus::OK;
  if (intervening_)
  {
    level = diagnostic_msgs::DiagnosticStatus::WARN;
    message = "intervening since t = " + fixed(episode_start_) + " s (" + fixed(now.toSec() - episode_start_) +
              " s): " + last_.text;
  }
  else
  {
    message = episodes_ == 0 ? "not intervened" :
                               "not intervening; " + std::to_string(episodes_) + " interventions, " +
                                   fixed(total_time_) + " s in total";
  }
  publishDiagnostic(diagnostics_pub_, "formation_control: " + robot_ + " safety layer", robot_, level, message,
                    {{"intervening", intervening_ ? "true" : "false"},
                     {"episode_start", intervening_ ? fixed(episode_start_) : ""},
                     {"episode_duration", intervening_ ? fixed(now.toSec() - episode_start_) : "0"},
                     {"episode_reasons", intervening_ ? describeReasons(episode_reasons_) : ""},
                     {"episodes", std::to_string(episodes_)},
                     {"intervention_time_total", fixed(total_time_)},
                     {"distance_ahead", fixed(last_.distance_ahead)},
                     {"distance_behind", fixed(last_.distance_behind)},
                     {"max_forward_speed", fixed(last_.max_forward)}});
}

}  // namespace formation_control
