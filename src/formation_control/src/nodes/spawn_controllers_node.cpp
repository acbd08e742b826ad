// Loads one formation_control/ObserverController nodelet per robot of the design into a nodelet manager
// (a launch file cannot loop over a spec's robots), as /<robot>/observer_controller with the given
// rate and timeout, and unloads them when it shuts down. Exits non-zero if any of them fails to load.
#include "formation_control/design.h"
#include "formation_control/ros/common.h"

#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>

int main(int argc, char** argv)
{
  ros::init(argc, argv, "spawn_controllers");
  ros::NodeHandle nh, pnh("~");
  formation_control::Design design;
  std::string manager, type;
  double rate = 20.0, timeout = 0.3, wait = 30.0;
  try
  {
    design = formation_control::loadDesignParameter(pnh);
    formation_control::ParameterReader params(pnh);
    rate = params.positiveNumber("rate", 20.0);
    timeout = params.positiveNumber("timeout", 0.3);
    wait = params.positiveNumber("wait_for_manager", 30.0);
    manager = params.text("manager", "");
    if (manager.empty())
    {
      params.fail("manager", "(the nodelet manager's name) is required");
    }
    type = params.text("type", "formation_control/ObserverController");
    params.throwIfAnyProblem();
  }
  catch (const formation_control::ConfigurationError& e)
  {
    ROS_FATAL_STREAM("spawn_controllers: cannot start: " << e.what());
    return 1;
  }
  if (manager.front() != '/')
  {
    manager = ros::names::resolve(manager);
  }
  const std::string load_name = manager + "/load_nodelet";
  if (!ros::service::waitForService(load_name, ros::Duration(wait)))
  {
    ROS_FATAL_STREAM("spawn_controllers: no nodelet manager: " << load_name << " did not appear in " << wait << " s");
    return 1;
  }
  std::vector<std::string> loaded;
  for (const auto& robot : design.robots)
  {
    const std::string name = "/" + robot + "/observer_controller";
    ros::param::set(name + "/robot", robot);
    ros::param::set(name + "/rate", rate);
    ros::param::set(name + "/timeout", timeout);
    nodelet::NodeletLoad load;
    load.request.name = name;
    load.request.type = type;
    if (!ros::service::call(load_name, load) || !load.response.success)
    {
      ROS_FATAL_STREAM("spawn_controllers: loading " << type << " as " << name << " into " << manager
                                                     << " failed (see the manager's log for why)");
      return 1;
    }
    loaded.push_back(name);
  }
  ROS_INFO_STREAM("spawn_controllers: " << loaded.size() << " observer controllers loaded into " << manager);
  ros::spin();
  for (const auto& name : loaded)
  {
    nodelet::NodeletUnload unload;
    unload.request.name = name;
    ros::service::call(manager + "/unload_nodelet", unload);
  }
  return 0;
}
