// Node form of the simulator: same class as the nodelet. Exits with status 1 on bad parameters, and when the
// start-paused wait gives up (~start_timeout).
#include <string>

#include <ros/ros.h>

#include "amigobot_sim/ros/simulator_ros.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "amigobot_sim");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  amigobot_sim::SimulatorRos simulator(nh, pnh);
  std::string error;
  if (!simulator.init(error))
  {
    ROS_FATAL("amigobot_sim: %s", error.c_str());
    return 1;
  }
  simulator.start();
  ros::spin();
  simulator.stop();
  return simulator.startFailed() ? 1 : 0;
}
