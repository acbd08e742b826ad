// Node form of formation_control/CentralizedController (the same class as the nodelet).
#include "formation_control/ros/centralized_controller_ros.h"
#include "formation_control/ros/component.h"

int main(int argc, char** argv)
{
  return formation_control::runComponentNode<formation_control::CentralizedControllerRos>(argc, argv,
                                                                                          "centralized_controller");
}
