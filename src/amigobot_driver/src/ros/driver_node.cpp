// amigobot_driver_node: the Driver class as a stand-alone node (run it in the robot's namespace).
#include <ros/ros.h>

#include "amigobot_driver/ros/driver.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "amigobot_driver");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  amigobot_driver::Driver driver(nh, pnh);
  std::string error;
  if (!driver.start(&error))
  {
    ROS_FATAL_STREAM("amigobot_driver: not starting (the robot is left untouched):\n" << error);
    return 1;
  }
  ros::spin();
  return 0;
}
