// Loads one formation_control/ObserverController nodelet per robot of the design into a nodelet manager
// (a launch file cannot loop over a spec's robots), as /<robot>/observer_controller with the given
// rate and timeout, and unloads them when it shuts down. Exits non-zero if any of them fails to load.
// With ~safety, also one formation_control/SafetyLayer per robot as /<robot>/safety_layer (its parameters from
// ~safety_params), loaded first, and the controllers send their demand to it (~controllers: false loads only the
// layers, for the centralised baseline).
// With ~link, also one formation_control/LinkEmulator per robot as /<robot>/cmd_vel_link between the robot's command
// (the layer's, else the controller's, published on <robot>/cmd_vel_sent) and <robot>/cmd_vel, loaded first; its
// parameters from ~link_params, its seed that seed + 1 + the robot's index (every robot's link draws its own
// sequence, none the broadcast link's).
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
  std::string manager, type, sync_broadcaster, sync_supervisor, robot_applied_topic;
  bool controllers = true, safety = false, link = false;
  XmlRpc::XmlRpcValue safety_params, link_params;
  double rate = 20.0, timeout = 0.3, wait = 30.0, command_latency = 0.0;
  try
  {
    design = formation_control::loadDesignParameter(pnh);
    formation_control::ParameterReader params(pnh);
    rate = params.positiveNumber("rate", 20.0);
    timeout = params.positiveNumber("timeout", 0.3);
    wait = params.positiveNumber("wait_for_manager", 30.0);
    command_latency = params.number("command_latency", 0.0);
    manager = params.text("manager", "");
    if (manager.empty())
    {
      params.fail("manager", "(the nodelet manager's name) is required");
    }
    type = params.text("type", "formation_control/ObserverController");
    controllers = params.boolean("controllers", true);
    safety = params.boolean("safety", false);
    link = params.boolean("link", false);
    // Sync mode: whose answers announce the broadcast the controllers receive (the broadcast link's, with one).
    sync_broadcaster = params.text("sync_broadcaster", "");
    sync_supervisor = params.text("sync_supervisor", "");  // with the drop-out supervisor
    // The robot's command path publishes what it sent (the simulator's or a driver's cmd_vel_applied).
    robot_applied_topic = params.text("robot_applied_topic", "");
    params.throwIfAnyProblem();
    if (pnh.hasParam("safety_params") &&
        (!pnh.getParam("safety_params", safety_params) || safety_params.getType() != XmlRpc::XmlRpcValue::TypeStruct))
    {
      throw formation_control::ConfigurationError("parameter " + pnh.resolveName("safety_params") +
                                                  " must be a dictionary of the safety layer's parameters");
    }
    if (pnh.hasParam("link_params") &&
        (!pnh.getParam("link_params", link_params) || link_params.getType() != XmlRpc::XmlRpcValue::TypeStruct))
    {
      throw formation_control::ConfigurationError("parameter " + pnh.resolveName("link_params") +
                                                  " must be a dictionary of the link emulator's parameters");
    }
    if (link_params.valid() && link_params.hasMember("seed") &&
        link_params["seed"].getType() != XmlRpc::XmlRpcValue::TypeInt)
    {
      throw formation_control::ConfigurationError("parameter " + pnh.resolveName("link_params") +
                                                  "/seed must be an integer");
    }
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
  const auto load_one = [&](const std::string& name, const std::string& nodelet_type,
                            const std::vector<std::pair<std::string, std::string>>& remaps = {}) {
    nodelet::NodeletLoad load;
    load.request.name = name;
    load.request.type = nodelet_type;
    for (const auto& [from, to] : remaps)
    {
      load.request.remap_source_args.push_back(from);
      load.request.remap_target_args.push_back(to);
    }
    if (!ros::service::call(load_name, load) || !load.response.success)
    {
      ROS_FATAL_STREAM("spawn_controllers: loading " << nodelet_type << " as " << name << " into " << manager
                                                     << " failed (see the manager's log for why)");
      return false;
    }
    loaded.push_back(name);
    return true;
  };
  const int link_seed =
      link_params.valid() && link_params.hasMember("seed") ? static_cast<int>(link_params["seed"]) : 1;
  const std::string command_topic = link ? "cmd_vel_sent" : "cmd_vel";  // what the robot's last layer publishes
  for (std::size_t index = 0; index < design.robots.size(); ++index)
  {
    const std::string& robot = design.robots[index];
    if (link)
    {
      const std::string name = "/" + robot + "/cmd_vel_link";
      if (link_params.valid())
      {
        for (auto& entry : link_params)
        {
          ros::param::set(name + "/" + entry.first, entry.second);
        }
      }
      ros::param::set(name + "/seed", link_seed + 1 + static_cast<int>(index));
      ros::param::set(name + "/type", std::string("geometry_msgs/Twist"));
      // Sync mode: its messages come from the robot's safety layer, else from its controller or the baseline.
      ros::param::set(name + "/sync_upstream", safety ? "/" + robot + "/safety_layer/sync" :
                                                        (controllers ? "/" + robot + "/observer_controller/sync" :
                                                                       std::string("/centralized_controller/sync")));
      if (!load_one(
              name, "formation_control/LinkEmulator",
              {{"/" + robot + "/in", "/" + robot + "/cmd_vel_sent"}, {"/" + robot + "/out", "/" + robot + "/cmd_vel"}}))
      {
        return 1;
      }
    }
    if (safety)
    {
      const std::string name = "/" + robot + "/safety_layer";
      if (safety_params.valid())
      {
        for (auto& entry : safety_params)
        {
          ros::param::set(name + "/" + entry.first, entry.second);
        }
      }
      ros::param::set(name + "/robot", robot);
      if (link)
      {
        ros::param::set(name + "/command_topic", command_topic);
      }
      if (!controllers && !(safety_params.valid() && safety_params.hasMember("sync_controller")))
      {
        // Sync mode: without observer controllers the demands come from the centralised baseline.
        ros::param::set(name + "/sync_controller", std::string("/centralized_controller/sync_partial"));
      }
      if (!load_one(name, "formation_control/SafetyLayer"))
      {
        return 1;
      }
    }
    if (controllers)
    {
      const std::string name = "/" + robot + "/observer_controller";
      ros::param::set(name + "/robot", robot);
      ros::param::set(name + "/rate", rate);
      ros::param::set(name + "/timeout", timeout);
      ros::param::set(name + "/command_latency", command_latency);
      ros::param::set(name + "/robot_applied_topic", robot_applied_topic);
      if (!sync_broadcaster.empty())
      {
        ros::param::set(name + "/sync_broadcaster", sync_broadcaster);
      }
      if (!sync_supervisor.empty())
      {
        ros::param::set(name + "/sync_supervisor", sync_supervisor);
      }
      if (safety)
      {
        ros::param::set(name + "/command_topic", std::string("safety_demand"));
        ros::param::set(name + "/applied_topic", std::string("safety_applied"));
      }
      else
      {
        ros::param::set(name + "/command_topic", command_topic);
      }
      if (!load_one(name, type))
      {
        return 1;
      }
    }
  }
  ROS_INFO_STREAM("spawn_controllers: " << loaded.size() << " nodelets loaded into " << manager << " ("
                                        << (controllers ? "observer controllers" : "no controllers")
                                        << (safety ? ", safety layers" : "") << (link ? ", cmd_vel links" : "") << ")");
  ros::spin();
  for (const auto& name : loaded)
  {
    nodelet::NodeletUnload unload;
    unload.request.name = name;
    ros::service::call(manager + "/unload_nodelet", unload);
  }
  return 0;
}
