// The six nodelet classes (nodelet_plugins.xml); each wraps the same class as its node.
#include "formation_control/ros/centralized_controller_ros.h"
#include "formation_control/ros/component.h"
#include "formation_control/ros/formation_sequencer.h"
#include "formation_control/ros/link_emulator.h"
#include "formation_control/ros/observer_controller_ros.h"
#include "formation_control/ros/platoon_broadcaster.h"
#include "formation_control/ros/safety_layer_ros.h"

#include <pluginlib/class_list_macros.hpp>

namespace formation_control
{
class PlatoonBroadcasterNodelet : public ComponentNodelet<PlatoonBroadcaster>
{};
class ObserverControllerNodelet : public ComponentNodelet<ObserverControllerRos>
{};
class CentralizedControllerNodelet : public ComponentNodelet<CentralizedControllerRos>
{};
class FormationSequencerNodelet : public ComponentNodelet<FormationSequencer>
{};
class SafetyLayerNodelet : public ComponentNodelet<SafetyLayerRos>
{};
class LinkEmulatorNodelet : public ComponentNodelet<LinkEmulatorRos>
{};
}  // namespace formation_control

PLUGINLIB_EXPORT_CLASS(formation_control::PlatoonBroadcasterNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(formation_control::ObserverControllerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(formation_control::CentralizedControllerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(formation_control::FormationSequencerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(formation_control::SafetyLayerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(formation_control::LinkEmulatorNodelet, nodelet::Nodelet)
