// SimulatorRos's services (~fail_robot, ~revive_robot, ~reset, ~set_pose, ~step, <robot>/enable_motors) and its
// inputs (<robot>/cmd_vel, the benchmark's setCommand). Each takes the step lock, so that it acts between two steps.
#include <cmath>

#include "amigobot_sim/ros/simulator_ros.h"

namespace amigobot_sim
{
namespace
{
/// A fail/revive request's answer: the core's result in the response, and in the log (a refusal as an error).
template <typename Response>
bool answer(const RequestResult& result, Response* res, ros::console::levels::Level done_level)
{
  res->success = result.success;
  res->message = result.message;
  if (result.success)
  {
    ROS_LOG(done_level, ROSCONSOLE_DEFAULT_NAME, "amigobot_sim: %s", result.message.c_str());
  }
  else
  {
    ROS_ERROR("amigobot_sim: refused: %s", result.message.c_str());
  }
  return true;
}
}  // namespace

bool SimulatorRos::onFailRobot(FailRobot::Request& req, FailRobot::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  return answer(sim_->failRobot(req.robot, req.mode), &res, ros::console::levels::Warn);
}

bool SimulatorRos::onReviveRobot(ReviveRobot::Request& req, ReviveRobot::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  return answer(sim_->reviveRobot(req.robot, req.pose), &res, ros::console::levels::Info);
}

bool SimulatorRos::onEnableMotors(size_t robot, std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  if (!sim_->active(robot))
  {
    res.success = false;
    res.message = io_[robot].name + " is " + conditionName(sim_->condition(robot)) + " (~fail_robot): revive it first";
    ROS_ERROR("amigobot_sim: enable_motors refused: %s", res.message.c_str());
    return true;
  }
  sim_->setMotorsEnabled(robot, req.data);
  res.success = true;
  res.message = io_[robot].name + (req.data ? ": motors enabled" : ": motors disabled");
  ROS_INFO("amigobot_sim: %s", res.message.c_str());
  return true;
}

bool SimulatorRos::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  StepLock::CallbackLock lock(lock_);
  sim_->resetRobots();
  ROS_INFO("amigobot_sim: robots reset to their initial poses at t = %.3f s", sim_->time());
  publishStates();
  return true;
}

bool SimulatorRos::onSetPose(SetPose::Request& req, SetPose::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  const long index = sim_->find(req.robot);
  if (index < 0)
  {
    res.success = false;
    res.message = "unknown robot '" + req.robot + "'";
  }
  else if (!sim_->active(static_cast<size_t>(index)))
  {
    res.success = false;
    res.message = req.robot + " is " + conditionName(sim_->condition(static_cast<size_t>(index))) +
                  " (~fail_robot): revive it, with a pose if need be (~revive_robot)";
  }
  else if (!sim_->setPose(static_cast<size_t>(index), {req.x, req.y, req.theta}))
  {
    res.success = false;
    res.message = "pose must be finite";
  }
  else
  {
    res.success = true;
    res.message = req.robot + " moved";
    publishStates();
  }
  if (!res.success)
  {
    ROS_ERROR("amigobot_sim: set_pose refused: %s", res.message.c_str());
  }
  return true;
}

bool SimulatorRos::onStep(Step::Request& req, Step::Response& res)
{
  StepLock::CallbackLock lock(lock_);
  uint64_t steps = req.steps;
  if (steps == 0 && std::isfinite(req.duration) && req.duration > 0.0)
  {
    steps = static_cast<uint64_t>(std::llround(req.duration / sim_->config().step));
  }
  if (!options_.lockstep)
  {
    res.success = false;
    res.message = "not in lock-step mode (set ~lockstep: true)";
  }
  else if (steps == 0)
  {
    res.success = false;
    res.message = "give steps > 0 or a finite duration > 0";
  }
  else
  {
    for (uint64_t k = 0; k < steps; ++k)
    {
      stepAndPublish();
    }
    res.success = true;
    res.message = "advanced " + std::to_string(steps) + " steps";
  }
  res.time = sim_->time();
  return true;
}

void SimulatorRos::onCommand(size_t robot, const geometry_msgs::Twist::ConstPtr& msg)
{
  bool complete = false;
  {
    StepLock::CallbackLock lock(lock_);
    if (!sim_->setCommand(robot, msg->linear.x, msg->angular.z))
    {
      ROS_ERROR_THROTTLE(1.0,
                         "amigobot_sim: %s: rejected cmd_vel with a non-finite value (linear.x %f, angular.z %f);"
                         " stopping the robot",
                         io_[robot].name.c_str(), msg->linear.x, msg->angular.z);
    }
    // What the command path sent (quantised with the command model), for the observer to integrate; in sync mode
    // announced with the next period, which the observer computes after integrating it.
    RobotIo& io = io_[robot];
    if (sim_->active(robot))
    {
      geometry_msgs::Twist::Ptr applied(new geometry_msgs::Twist);
      applied->linear.x = sim_->state(robot).sent_v;
      applied->angular.z = sim_->state(robot).sent_omega;
      io.cmd_vel_applied.pub.publish(applied);
      ++io.cmd_vel_applied_sent;
    }
    sync_gate_.onMessage(io.cmd_vel_key);
    complete = options_.sync && sync_gate_.ready(sync_period_index_);
  }
  if (complete && pacer_)
  {
    pacer_->notify();  // only once the period's answers are all in (a wake-up per message costs a context switch)
  }
}

void SimulatorRos::setCommand(size_t robot, double v, double omega)
{
  StepLock::CallbackLock lock(lock_);
  sim_->setCommand(robot, v, omega);
}

}  // namespace amigobot_sim
