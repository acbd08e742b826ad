// Node form of formation_control/LinkEmulator (the same class as the nodelet).
#include "formation_control/ros/component.h"
#include "formation_control/ros/link_emulator.h"

int main(int argc, char** argv)
{
  return formation_control::runComponentNode<formation_control::LinkEmulatorRos>(argc, argv, "link_emulator");
}
