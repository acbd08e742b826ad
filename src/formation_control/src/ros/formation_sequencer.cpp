#include "formation_control/ros/formation_sequencer.h"

#include "formation_control/FormationCommand.h"
#include "formation_control/ros/common.h"

#include <cmath>

namespace formation_control
{
FormationSequencer::FormationSequencer(ros::NodeHandle nh, ros::NodeHandle pnh) : design_(loadDesignParameter(pnh))
{
  ParameterReader params(pnh);
  const bool run_schedule = params.boolean("run_schedule", true);
  // The schedule's t = 0: sim time 0 (the simulator starts when every node listens); on the wall clock the first
  // broadcast with every robot of the design in it, when the formation starts, however late a robot connects
  // (docs/fleet_file.md); "start" is this node's own start.
  const std::string origin =
      params.choice("time_origin", ros::Time::isSimTime() ? "zero" : "formation", {"zero", "start", "formation"});
  const std::string platoon_topic = params.text("platoon_topic", "/platoon/state");
  sync_ = std::make_unique<SyncPort>(params, pnh);
  params.throwIfAnyProblem();
  origin_ = origin == "start" ? Origin::START : (origin == "formation" ? Origin::FORMATION : Origin::ZERO);
  if (origin_ == Origin::FORMATION)
  {
    platoon_sub_ = nh.subscribe(platoon_topic, 5, &FormationSequencer::onPlatoon, this);
  }
  cursor_ = std::make_unique<ScheduleCursor>(run_schedule ? design_.scenario.schedule : std::vector<ScheduleEntry>());
  command_pub_ = nh.advertise<FormationCommand>("/platoon/command", 10, true);
  switch_srv_ = pnh.advertiseService("switch_formation", &FormationSequencer::onSwitch, this);
  if (sync_->enabled())
  {
    sync_->addProducer(sync_->simulatorTopic());
    sync_->start(nh, "", [this] { onSyncChange(); });
  }
  else
  {
    timer_ = nh.createTimer(ros::Duration(0.02), &FormationSequencer::onTimer, this);
  }
  ROS_INFO_STREAM("formation_sequencer: " << design_.scenario.schedule.size() << " schedule entries"
                                          << (run_schedule ? "" : " (not run)") << ", time origin " << origin);
}

void FormationSequencer::onTimer(const ros::TimerEvent&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  runSchedule(ros::Time::now().toSec());
}

void FormationSequencer::onSyncChange()
{
  std::lock_guard<std::mutex> lock(mutex_);
  while (sync_->ready())
  {
    // The commands due at t_k go out before the answer, so the broadcaster applies them in period k.
    sync_now_ = sync_->stamp();
    runSchedule(sync_now_.toSec());
    sync_->publishedId(command_pub_.getTopic(), next_id_ - 1);
    sync_->answer();
  }
}

void FormationSequencer::onPlatoon(const PlatoonState::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (origin_set_ || msg->halt || msg->robots.size() != static_cast<size_t>(design_.robotCount()))
  {
    return;
  }
  time_origin_ = msg->header.stamp.toSec();
  origin_set_ = true;
  ROS_INFO_STREAM("formation_sequencer: the formation started (first broadcast with all "
                  << design_.robotCount() << " robots, stamp " << std::fixed << time_origin_
                  << "): the schedule's t = 0");
}

void FormationSequencer::runSchedule(double now)
{
  if (!origin_set_ && origin_ == Origin::FORMATION)
  {
    return;  // not started yet (onPlatoon sets the origin)
  }
  if (!origin_set_)
  {
    time_origin_ = origin_ == Origin::START ? now : 0.0;
    origin_set_ = true;
  }
  FormationEvent event;
  if (cursor_->takeDue(now - time_origin_, &event))
  {
    send(event, "schedule");
  }
}

bool FormationSequencer::onSwitch(SwitchFormation::Request& request, SwitchFormation::Response& response)
{
  if (!request.shape.empty() && !design_.hasShape(request.shape))
  {
    response.success = false;
    response.message = "unknown shape '" + request.shape + "'";
    return true;
  }
  if (request.set_heading && !std::isfinite(request.heading))
  {
    response.success = false;
    response.message = "heading is not finite";
    return true;
  }
  if (request.shape.empty() && !request.set_heading)
  {
    response.success = false;
    response.message = "nothing to switch: give a shape, a heading or both";
    return true;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  FormationEvent event;
  event.shape = request.shape;
  event.has_heading = request.set_heading;
  event.heading = request.heading;
  send(event, "service");
  response.success = true;
  response.message = "sent";
  return true;
}

void FormationSequencer::send(const FormationEvent& event, const std::string& origin)
{
  FormationCommand command;
  command.header.stamp = sync_->enabled() ? sync_now_ : ros::Time::now();
  command.command_id = next_id_++;
  command.shape = event.shape;
  command.set_heading = event.has_heading;
  command.heading = event.heading;
  command_pub_.publish(command);
  ROS_INFO_STREAM("formation_sequencer: " << origin << " command " << command.command_id << " at t = "
                                          << command.header.stamp.toSec() << " s: shape '" << event.shape << "'"
                                          << (event.has_heading ? ", heading " + std::to_string(event.heading) : ""));
}

}  // namespace formation_control
