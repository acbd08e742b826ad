// Node form of formation_control/PlatoonBroadcaster (the same class as the nodelet).
#include "formation_control/ros/component.h"
#include "formation_control/ros/platoon_broadcaster.h"

int main(int argc, char** argv)
{
  return formation_control::runComponentNode<formation_control::PlatoonBroadcaster>(argc, argv, "platoon_broadcaster");
}
