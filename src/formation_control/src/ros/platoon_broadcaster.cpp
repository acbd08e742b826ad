#include "formation_control/ros/platoon_broadcaster.h"

#include "formation_control/parameter_rules.h"
#include "formation_control/ros/common.h"

#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace formation_control
{
PlatoonBroadcaster::PlatoonBroadcaster(ros::NodeHandle nh, ros::NodeHandle pnh) : design_(loadDesignParameter(pnh))
{
  ParameterReader params(pnh);
  const double rate = params.positiveNumber("rate", 20.0);
  timeout_ = params.positiveNumber("timeout", 0.3);
  controller_timeout_ = params.positiveNumber("controller_timeout", 1.0);
  monitor_controllers_ = params.boolean("monitor_controllers", true);
  pose_source_ = params.choice("pose_source", "ground_truth", {"tf", "pose_topic", "odometry_topic", "ground_truth"});
  const std::string pose_topic_pattern = params.text("pose_topic_pattern", "{robot}/pose");
  params.fail("pose_topic_pattern", topicPatternRule(pose_topic_pattern));
  const std::string odometry_topic_pattern =
      params.text("odometry_topic_pattern", pose_source_ == "ground_truth" ? "{robot}/ground_truth" : "{robot}/odom");
  params.fail("odometry_topic_pattern", topicPatternRule(odometry_topic_pattern));
  map_frame_ = params.text("map_frame", "map");
  params.fail("map_frame", nonEmptyRule(map_frame_));
  base_frame_suffix_ = params.text("base_frame_suffix", "/base_link");
  std::string initial_shape = design_.shapes.front().name;
  if (!design_.scenario.schedule.empty() && design_.scenario.schedule.front().shape)
  {
    initial_shape = *design_.scenario.schedule.front().shape;
  }
  initial_shape = params.choice("initial_shape", initial_shape, design_.shapeNames());
  const std::vector<double> point = params.numbers("path_point", {0.0, 0.0}, 2, "[x, y] in metres");
  const std::string state_topic = params.text("state_topic", "/platoon/state");
  const std::string design_topic = params.text("design_topic", "/platoon/design");
  const double join_speed = params.positiveNumber("join_speed", 0.45);
  const double join_lateral_speed = params.positiveNumber("join_lateral_speed", 0.2);
  robot_radius_ = params.positiveNumber("robot_radius", formation_design::AMIGOBOT_RADIUS);
  sync_ = std::make_unique<SyncPort>(params, pnh);
  const std::string sync_sequencer = params.text("sync_sequencer", "/formation_sequencer/sync");
  // With the drop-out supervisor: its answers announce the designs (it answers a period before the broadcast).
  const std::string sync_supervisor = params.text("sync_supervisor", "");
  // Whose answers carry each robot's heartbeat (observer_state): its observer controller ({robot} in the name), or
  // the centralised one (no {robot}: one for all).
  const std::string sync_controllers = params.text("sync_controllers", "/{robot}/observer_controller/sync");
  params.throwIfAnyProblem();
  encoder_ = std::make_unique<PlatoonBroadcastEncoder>(
      design_, initialFormationState(design_, initial_shape, point[0], point[1]));
  encoder_->setJoinSpeeds(join_speed, join_lateral_speed);

  team_ = design_.robots;
  for (int i = 0; i < design_.robotCount(); ++i)
  {
    team_index_.push_back(i);
  }
  design_switch_ = DesignSwitch("", 0, team_, ReadOptions::headerOnly());
  const int robot_count = design_.robotCount();
  topic_poses_.resize(robot_count);
  controller_heard_.resize(robot_count);
  for (int i = 0; i < robot_count; ++i)
  {
    const std::string& robot = design_.robots[i];
    if (pose_source_ == "ground_truth" || pose_source_ == "odometry_topic")
    {
      pose_keys_.push_back(nh.resolveName(expandTopicPattern(odometry_topic_pattern, robot)));
      subscribers_.push_back(nh.subscribe<nav_msgs::Odometry>(
          expandTopicPattern(odometry_topic_pattern, robot), 2,
          [this, i](const nav_msgs::Odometry::ConstPtr& msg) { onTopicPose(i, msg->header, msg->pose.pose); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    }
    else if (pose_source_ == "pose_topic")
    {
      pose_keys_.push_back(nh.resolveName(expandTopicPattern(pose_topic_pattern, robot)));
      subscribers_.push_back(nh.subscribe<geometry_msgs::PoseStamped>(
          expandTopicPattern(pose_topic_pattern, robot), 2,
          [this, i](const geometry_msgs::PoseStamped::ConstPtr& msg) { onTopicPose(i, msg->header, msg->pose); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    }
    else
    {
      pose_keys_.emplace_back();
    }
    state_keys_.push_back(nh.resolveName(robot + "/observer_state"));
    if (monitor_controllers_)
    {
      subscribers_.push_back(nh.subscribe<ObserverState>(
          robot + "/observer_state", 10, [this, i](const ObserverState::ConstPtr& msg) { onControllerState(i, msg); }));
    }
  }
  if (pose_source_ == "tf")
  {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    if (!sync_->enabled())
    {
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    }
    else
    {
      // Sync mode: the transforms are taken in this node's own callbacks (a listener takes them on a thread of its
      // own), and the simulator's /tf messages are counted like any input.
      const auto take = [this](const tf2_msgs::TFMessage::ConstPtr& msg, bool is_static) {
        for (const auto& transform : msg->transforms)
        {
          tf_buffer_->setTransform(transform, "sync", is_static);
        }
      };
      subscribers_.push_back(nh.subscribe<tf2_msgs::TFMessage>(
          "/tf_static", 100, [take](const tf2_msgs::TFMessage::ConstPtr& msg) { take(msg, true); }));
      subscribers_.push_back(nh.subscribe<tf2_msgs::TFMessage>(
          "/tf", 1000,
          [this, take](const tf2_msgs::TFMessage::ConstPtr& msg) {
            take(msg, false);
            sync_->received(tf_key_);
          },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    }
  }
  command_sub_ = nh.subscribe("/platoon/command", 10, &PlatoonBroadcaster::onCommand, this);
  design_sub_ = nh.subscribe(design_topic, 1, &PlatoonBroadcaster::onDesign, this);
  state_pub_ = nh.advertise<PlatoonState>(state_topic, sync_->queueSize(5));
  marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/platoon/markers", 2);
  trails_.resize(robot_count);
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  command_key_ = command_sub_.getTopic();
  if (!sync_->enabled())
  {
    timer_ = nh.createTimer(ros::Duration(1.0 / rate), &PlatoonBroadcaster::onTimer, this);
  }
  else
  {
    // Period k: every pose of t_k (simulator), the commands the sequencer sent up to t_k, and each controller's
    // heartbeat of period k - 1 (its heartbeat of period k needs this broadcast).
    sync_->addProducer(sync_->simulatorTopic());
    sync_->addProducer(sync_sequencer);
    sync_->addInput(command_key_);
    if (!sync_supervisor.empty())
    {
      sync_->addProducer(sync_supervisor);
      sync_->addInput(design_sub_.getTopic());
    }
    if (pose_source_ == "tf")
    {
      sync_->addInput(tf_key_);
    }
    for (int i = 0; i < robot_count; ++i)
    {
      sync_->addInput(pose_keys_[i]);
      if (monitor_controllers_)
      {
        sync_->addProducer(expandTopicPattern(sync_controllers, design_.robots[i]), 1);
        sync_->addInput(state_keys_[i]);
      }
    }
    sync_->start(nh, "", [this] { onSyncChange(); });
  }
  ROS_INFO_STREAM("platoon_broadcaster: design '" << design_.name << "', " << robot_count << " robots, "
                                                  << design_.functionCount() << " functions, poses from "
                                                  << pose_source_ << ", " << rate << " Hz, shape '" << initial_shape
                                                  << "'");
}

void PlatoonBroadcaster::onTopicPose(int robot, const std_msgs::Header& header, const geometry_msgs::Pose& pose)
{
  TopicPose& last = topic_poses_[robot];
  if (last.received && header.stamp < last.stamp)
  {
    ++last.out_of_order;  // a reordered message: the newer pose stays
    return;
  }
  const auto& q = pose.orientation;
  last.received = true;
  last.pose = Pose2D{pose.position.x, pose.position.y, yawOf(q.x, q.y, q.z, q.w)};
  last.stamp = header.stamp;
  // In sync mode the receipt is the pose's own period: the same in every run.
  last.receipt = sync_->enabled() ? header.stamp : ros::Time::now();
  sync_->received(pose_keys_[robot]);
}

void PlatoonBroadcaster::onControllerState(int robot, const ObserverState::ConstPtr& msg)
{
  controller_heard_[robot] = sync_->enabled() ? msg->header.stamp : ros::Time::now();
  sync_->received(state_keys_[robot]);
}

ros::Time PlatoonBroadcaster::now() const
{
  return sync_->enabled() ? sync_now_ : ros::Time::now();
}

void PlatoonBroadcaster::onSyncChange()
{
  while (sync_->ready())
  {
    sync_now_ = sync_->stamp();
    broadcast();
    sync_->answer();
  }
}

void PlatoonBroadcaster::onCommand(const FormationCommand::ConstPtr& msg)
{
  FormationEvent event;
  event.shape = msg->shape;
  event.has_heading = msg->set_heading;
  event.heading = msg->heading;
  encoder_->queueCommand(msg->command_id, event);  // false: already queued (a latched re-delivery)
  sync_->receivedId(command_key_, msg->command_id);
}

void PlatoonBroadcaster::onDesign(const DesignUpdate::ConstPtr& msg)
{
  handleDesign(msg);
  sync_->receivedId(design_sub_.getTopic(), msg->version);  // after it is taken: the period may go on
}

void PlatoonBroadcaster::handleDesign(const DesignUpdate::ConstPtr& msg)
{
  const std::string name = "design version " + std::to_string(msg->version);
  auto refuse = [&](const std::string& refusal) {
    report(diagnostic_msgs::DiagnosticStatus::ERROR, refusal);
    ROS_ERROR_STREAM("platoon_broadcaster: " << refusal);
  };
  if (msg->version <= encoder_->designVersion())
  {
    return;  // a latched re-delivery of the design in force (or an older one)
  }
  // The header is what the broadcaster evaluates (the robots' blocks are their controllers' to check): at N = 20 it
  // reads in a tenth of the whole file's time. The broadcaster switches at once, in the broadcast below.
  const std::string refusal = design_switch_.offer(msg->version, msg->robots, msg->design_yaml);
  if (!refusal.empty())
  {
    return refuse(refusal);
  }
  const DesignSwitch::Step step = design_switch_.onBroadcast(msg->version);
  if (step.kind != DesignSwitch::Step::Kind::SWITCH || !step.design)
  {
    return refuse(name + " refused: " + step.reason);  // not reached: the broadcaster serves every robot
  }
  const Design& design = *step.design;
  std::vector<int> team_index;
  for (const std::string& robot : design.robots)
  {
    team_index.push_back(static_cast<int>(std::find(team_.begin(), team_.end(), robot) - team_.begin()));
  }
  try
  {
    encoder_->switchDesign(design, msg->version);
  }
  catch (const std::invalid_argument& e)
  {
    return refuse(name + " refused: " + e.what());
  }
  design_ = design;
  team_index_ = team_index;
  ROS_INFO_STREAM("platoon_broadcaster: " << name << " (" << design_.robotCount()
                                          << " robots) from now: " << msg->reason);
  // At once, not at the next period: the robots of the new design have waited since the loss (up to 50 ms saved).
  // In sync mode at the next period (a broadcast between periods would be nobody's answer).
  if (!sync_->enabled())
  {
    broadcast();
  }
}

bool PlatoonBroadcaster::gatherPoses(const ros::Time& now, std::vector<Pose2D>* poses, std::string* why)
{
  std::ostringstream problems;
  poses->resize(design_.robotCount());
  for (int i = 0; i < design_.robotCount(); ++i)
  {
    const std::string& robot = design_.robots[i];
    Pose2D& pose = (*poses)[i];
    if (pose_source_ != "tf")
    {
      const TopicPose& last = topic_poses_[team_index_[i]];
      if (!last.received)
      {
        problems << robot << ": no pose yet (" << pose_source_ << "); ";
        continue;
      }
      // Receipt age, not stamp age: a pose source's clock (a motion-capture PC) need not be this machine's.
      const double age = (now - last.receipt).toSec();
      if (age > timeout_)
      {
        problems << robot << ": pose (" << pose_source_ << ") " << age << " s old";
        if (last.out_of_order > 0)
        {
          problems << ", " << last.out_of_order << " out-of-order poses dropped";
        }
        problems << "; ";
        continue;
      }
      pose = last.pose;
    }
    else
    {
      const std::string frame = robot + base_frame_suffix_;
      geometry_msgs::TransformStamped t;
      try
      {
        t = tf_buffer_->lookupTransform(map_frame_, frame, ros::Time(0));
      }
      catch (const tf2::TransformException& e)
      {
        problems << robot << ": tf " << map_frame_ << " -> " << frame << ": " << e.what() << "; ";
        continue;
      }
      const double age = (now - t.header.stamp).toSec();
      if (age > timeout_)
      {
        problems << robot << ": tf " << map_frame_ << " -> " << frame << " " << age << " s old; ";
        continue;
      }
      const auto& q = t.transform.rotation;
      pose = Pose2D{t.transform.translation.x, t.transform.translation.y, yawOf(q.x, q.y, q.z, q.w)};
    }
    if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta))
    {
      problems << robot << ": pose is not finite; ";
    }
  }
  *why = problems.str();
  return why->empty();
}

void PlatoonBroadcaster::onTimer(const ros::TimerEvent&)
{
  broadcast();
}

void PlatoonBroadcaster::broadcast()
{
  const ros::Time now = this->now();
  if (now <= last_broadcast_stamp_)
  {
    return;  // one broadcast per instant (an immediate one after a new design, then the timer's)
  }
  std::vector<Pose2D> poses;
  std::string why;
  if (!gatherPoses(now, &poses, &why))
  {
    // Publish nothing: every controller's watchdog stops its robot; say why here.
    report(diagnostic_msgs::DiagnosticStatus::ERROR, "not broadcasting: " + why);
    return;
  }
  std::vector<CommandOutcome> outcomes;
  const PlatoonState::Ptr msg = toMessage(encoder_->encode(now.toSec(), poses, &outcomes), map_frame_);
  msg->header.stamp = now;  // exact, not through seconds
  for (const auto& outcome : outcomes)
  {
    if (outcome.kind == CommandOutcome::Kind::REJECTED)
    {
      ROS_ERROR_STREAM("platoon_broadcaster: formation command " << outcome.command_id
                                                                 << " rejected: " << outcome.message);
    }
    else if (outcome.kind == CommandOutcome::Kind::APPLIED)
    {
      ROS_INFO_STREAM("platoon_broadcaster: command " << outcome.command_id << " in event " << msg->event_id
                                                      << " at t = " << now.toSec() << " s: " << outcome.message);
    }
  }
  if (monitor_controllers_)
  {
    std::ostringstream silent;
    for (int i = 0; i < design_.robotCount(); ++i)
    {
      const ros::Time& heard = controller_heard_[team_index_[i]];
      if (!heard.isZero() && (now - heard).toSec() > controller_timeout_)
      {
        silent << (silent.tellp() > 0 ? ", " : "") << design_.robots[i] << " controller silent";
      }
    }
    if (!silent.str().empty())
    {
      msg->halt = true;  // a formation with a dead member is not safe to keep driving
      msg->halt_reason =
          silent.str() + " (no observer_state for more than " + std::to_string(controller_timeout_) + " s)";
    }
  }
  state_pub_.publish(msg);
  sync_->publishedId(state_pub_.getTopic(), msg->sequence);
  last_broadcast_stamp_ = now;
  publishMarkers(poses, *msg);
  if (msg->halt)
  {
    report(diagnostic_msgs::DiagnosticStatus::ERROR, "halting the formation: " + msg->halt_reason);
  }
  else
  {
    report(diagnostic_msgs::DiagnosticStatus::OK, "broadcasting shape '" + msg->shape + "'");
  }
}

void PlatoonBroadcaster::report(unsigned char level, const std::string& message)
{
  const ros::Time now = this->now();
  if (message == reported_ && (now - last_report_).toSec() < 1.0)
  {
    return;
  }
  if (message != reported_ && level != diagnostic_msgs::DiagnosticStatus::OK)
  {
    ROS_WARN_STREAM_THROTTLE(1.0, "platoon_broadcaster: " << message);
  }
  reported_ = message;
  last_report_ = now;
  publishDiagnostic(diagnostics_pub_, "formation_control: platoon broadcaster", "platoon", level, message,
                    {{"shape", encoder_->state().shape}, {"event_id", std::to_string(encoder_->state().event_id)}});
}

}  // namespace formation_control

namespace formation_control
{
void PlatoonBroadcaster::publishMarkers(const std::vector<Pose2D>& poses, const PlatoonState& broadcast)
{
  const ros::Time now = this->now();
  if ((now - last_trail_sample_).toSec() >= 0.5 || now < last_trail_sample_)
  {
    last_trail_sample_ = now;
    for (std::size_t i = 0; i < poses.size(); ++i)
    {
      geometry_msgs::Point p;
      p.x = poses[i].x;
      p.y = poses[i].y;
      auto& trail = trails_[team_index_[i]];
      trail.push_back(p);
      if (trail.size() > 2000)
      {
        trail.erase(trail.begin(), trail.begin() + 1000);
      }
    }
  }
  if (marker_pub_.getNumSubscribers() == 0 || (ros::WallTime::now() - last_markers_).toSec() < 0.2)
  {
    return;
  }
  last_markers_ = ros::WallTime::now();
  visualization_msgs::MarkerArray array;
  auto base = [&](const std::string& ns, int id, int type) {
    visualization_msgs::Marker m;
    m.header.stamp = now;
    m.header.frame_id = map_frame_;
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.color.a = 1.0;
    return m;
  };
  const FormationState& state = encoder_->state();
  const Matrix offsets = slotOffsets(design_, state);  // a joining robot's slot moves to its place
  double ref_x = 0.0, ref_y = 0.0;
  formationReferencePoint(offsets, state.segment, poses, &ref_x, &ref_y);
  const double c = std::cos(state.segment.heading), s = std::sin(state.segment.heading);
  for (std::size_t i = 0; i < poses.size(); ++i)
  {
    const int id = team_index_[i];  // a robot keeps its markers across designs
    visualization_msgs::Marker slot = base("slots", id, visualization_msgs::Marker::CYLINDER);
    slot.pose.position.x = ref_x + c * offsets(i, 0) - s * offsets(i, 1);
    slot.pose.position.y = ref_y + s * offsets(i, 0) + c * offsets(i, 1);
    if (state.track)
    {
      const TrackPoint on_track = trackSlot(*state.track, broadcast.reference_arc_length, offsets(i, 0), offsets(i, 1));
      slot.pose.position.x = on_track.x;
      slot.pose.position.y = on_track.y;
    }
    slot.scale.x = slot.scale.y = 2.0 * robot_radius_;
    slot.scale.z = 0.01;
    slot.color.g = 0.8;
    slot.color.a = 0.4;
    array.markers.push_back(slot);
    visualization_msgs::Marker body = base("footprints", id, visualization_msgs::Marker::CYLINDER);
    body.pose.position.x = poses[i].x;
    body.pose.position.y = poses[i].y;
    body.pose.position.z = 0.1;
    body.scale.x = body.scale.y = 2.0 * robot_radius_;
    body.scale.z = 0.2;
    body.color.b = 0.9;
    body.color.r = 0.2;
    body.color.a = 0.7;
    array.markers.push_back(body);
    visualization_msgs::Marker heading = base("headings", id, visualization_msgs::Marker::ARROW);
    heading.pose.position = body.pose.position;
    heading.pose.position.z = 0.21;
    heading.pose.orientation.z = std::sin(0.5 * poses[i].theta);
    heading.pose.orientation.w = std::cos(0.5 * poses[i].theta);
    heading.scale.x = 2.0 * robot_radius_;
    heading.scale.y = heading.scale.z = 0.05;
    heading.color.r = heading.color.g = 1.0;
    array.markers.push_back(heading);
    visualization_msgs::Marker trail = base("trails", id, visualization_msgs::Marker::LINE_STRIP);
    trail.points = trails_[team_index_[i]];
    trail.scale.x = 0.03;
    trail.color.r = 0.3;
    trail.color.g = 0.3;
    trail.color.b = 1.0;
    if (trail.points.size() >= 2)
    {
      array.markers.push_back(trail);
    }
    visualization_msgs::Marker label = base("names", id, visualization_msgs::Marker::TEXT_VIEW_FACING);
    label.pose.position = body.pose.position;
    label.pose.position.z = 0.5;
    label.scale.z = 0.2;
    label.color.r = label.color.g = label.color.b = 1.0;
    label.text = design_.robots[i];
    array.markers.push_back(label);
  }
  visualization_msgs::Marker path = base("path", 0, visualization_msgs::Marker::LINE_LIST);
  geometry_msgs::Point a, b;
  a.x = state.segment.point_x - 100.0 * c;
  a.y = state.segment.point_y - 100.0 * s;
  b.x = state.segment.point_x + 100.0 * c;
  b.y = state.segment.point_y + 100.0 * s;
  path.points = {a, b};
  if (state.track)
  {
    path.type = visualization_msgs::Marker::LINE_STRIP;
    path.points.clear();
    for (const TrackPoint& point : sampleTrack(*state.track, 0.05))
    {
      geometry_msgs::Point p;
      p.x = point.x;
      p.y = point.y;
      path.points.push_back(p);
    }
  }
  path.scale.x = 0.02;
  path.color.r = 1.0;
  path.color.g = 0.5;
  array.markers.push_back(path);
  // A robot left out of the design in force (the supervisor's): its slot and body markers go (its trail stays).
  for (int t = 0; t < static_cast<int>(team_.size()); ++t)
  {
    if (std::find(team_index_.begin(), team_index_.end(), t) != team_index_.end())
    {
      continue;
    }
    for (const char* ns : {"slots", "footprints", "headings", "names"})
    {
      visualization_msgs::Marker gone = base(ns, t, visualization_msgs::Marker::CYLINDER);
      gone.action = visualization_msgs::Marker::DELETE;
      array.markers.push_back(gone);
    }
  }
  marker_pub_.publish(array);
}

}  // namespace formation_control
