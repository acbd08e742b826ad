// One class, two entry points: every formation_control component runs as a nodelet (ComponentNodelet<T>) or as a
// node (runComponentNode<T>), constructed from (node handle, private node handle) either way.
#ifndef FORMATION_CONTROL_ROS_COMPONENT_H
#define FORMATION_CONTROL_ROS_COMPONENT_H

#include "formation_control/ros/common.h"

#include <nodelet/nodelet.h>
#include <ros/ros.h>

#include <memory>

namespace formation_control
{
template <class Component>
class ComponentNodelet : public nodelet::Nodelet
{
protected:
  void onInit() override
  {
    try
    {
      component_ = std::make_unique<Component>(getNodeHandle(), getPrivateNodeHandle());
    }
    catch (const ConfigurationError& e)
    {
      NODELET_FATAL_STREAM(getName() << ": cannot start: " << e.what());
      throw;  // the loader reports the failure and `nodelet load` exits non-zero
    }
  }

private:
  std::unique_ptr<Component> component_;
};

template <class Component>
int runComponentNode(int argc, char** argv, const char* name)
{
  ros::init(argc, argv, name);
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<Component> component;
  try
  {
    component = std::make_unique<Component>(nh, pnh);
  }
  catch (const ConfigurationError& e)
  {
    ROS_FATAL_STREAM(ros::this_node::getName() << ": cannot start: " << e.what());
    return 1;
  }
  ros::spin();
  return 0;
}

}  // namespace formation_control

#endif  // FORMATION_CONTROL_ROS_COMPONENT_H
