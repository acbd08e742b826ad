// Shared by the workspace's ROS system tests (formation_control's, formation_supervisor's): waiting on the
// simulator's clock, killing a node.
#ifndef FORMATION_CONTROL_TEST_SIM_CLOCK_H
#define FORMATION_CONTROL_TEST_SIM_CLOCK_H

#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <string>

namespace formation_control
{
/// Sleeps (an AsyncSpinner delivers the callbacks) until sim time reaches `until` [s]; false if the clock stops
/// advancing for `stall_seconds` of wall time (the simulator died or never started).
inline bool runUntilSimTime(double until, double stall_seconds = 30.0)
{
  ros::WallTime last_progress = ros::WallTime::now();
  double last_t = ros::Time::now().toSec();
  while (ros::ok() && ros::Time::now().toSec() < until)
  {
    ros::WallDuration(0.01).sleep();
    const double t = ros::Time::now().toSec();
    if (t > last_t)
    {
      last_t = t;
      last_progress = ros::WallTime::now();
    }
    else if ((ros::WallTime::now() - last_progress).toSec() > stall_seconds)
    {
      return false;
    }
  }
  return true;
}

/// Asks a node to shut down through its XML-RPC API, as `rosnode kill` does (but within milliseconds).
inline bool killNode(const std::string& node)
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  std::string host;
  uint32_t port = 0;
  if (!ros::master::execute("lookupNode", args, result, payload, true) ||
      !ros::network::splitURI(static_cast<std::string>(payload), host, port))
  {
    return false;
  }
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue kill_args, kill_result;
  kill_args[0] = ros::this_node::getName();
  kill_args[1] = std::string("killed by ") + ros::this_node::getName();
  return client.execute("shutdown", kill_args, kill_result);
}

}  // namespace formation_control

#endif  // FORMATION_CONTROL_TEST_SIM_CLOCK_H
