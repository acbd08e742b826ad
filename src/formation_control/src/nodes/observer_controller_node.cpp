// Node form of formation_control/ObserverController (the same class as the nodelet).
#include "formation_control/ros/component.h"
#include "formation_control/ros/observer_controller_ros.h"

int main(int argc, char** argv)
{
  return formation_control::runComponentNode<formation_control::ObserverControllerRos>(argc, argv,
                                                                                       "observer_controller");
}
