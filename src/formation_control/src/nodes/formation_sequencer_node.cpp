// Node form of formation_control/FormationSequencer (the same class as the nodelet).
#include "formation_control/ros/component.h"
#include "formation_control/ros/formation_sequencer.h"

int main(int argc, char** argv)
{
  return formation_control::runComponentNode<formation_control::FormationSequencer>(argc, argv, "formation_sequencer");
}
