// The formation supervisor as a node (central machine): docs/dropout.md.
#include "formation_supervisor/ros/supervisor_ros.h"

#include <formation_control/ros/common.h>

int main(int argc, char** argv)
{
  ros::init(argc, argv, "formation_supervisor");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try
  {
    formation_supervisor::SupervisorRos supervisor(nh, pnh);
    ros::spin();
  }
  catch (const formation_control::ConfigurationError& e)
  {
    ROS_FATAL_STREAM(e.what());
    return 2;
  }
  return 0;
}
