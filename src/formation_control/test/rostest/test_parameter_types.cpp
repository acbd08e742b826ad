// A parameter of the wrong type (e.g. rate: "fast") makes every formation_control component refuse to start, with
// the parameter's name in the message, instead of running on the default. The components are built in this process
// (on the real master) so their refusal can be read; one is also launched as a node, which must exit.
#include "formation_control/ros/centralized_controller_ros.h"
#include "formation_control/ros/common.h"
#include "formation_control/ros/formation_sequencer.h"
#include "formation_control/ros/link_emulator.h"
#include "formation_control/ros/observer_controller_ros.h"
#include "formation_control/ros/platoon_broadcaster.h"

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <map>
#include <string>
#include <vector>

namespace formation_control
{
namespace
{
using Parameters = std::map<std::string, XmlRpc::XmlRpcValue>;

/// Builds a Component with private parameters `parameters` under `private_ns`; returns why it refused ("" if it
/// started). Its topics are under `ns`.
template <class Component>
std::string refusal(const std::string& ns, const std::string& private_ns, const Parameters& parameters)
{
  ros::NodeHandle nh(ns), pnh(private_ns);
  for (const auto& [name, value] : parameters)
  {
    pnh.setParam(name, value);
  }
  std::string why;
  try
  {
    Component component(nh, pnh);
  }
  catch (const ConfigurationError& e)
  {
    why = e.what();
  }
  for (const auto& entry : parameters)
  {
    pnh.deleteParam(entry.first);
  }
  return why;
}

#define EXPECT_NAMES(message, text) EXPECT_NE((message).find(text), std::string::npos) << (message)

TEST(ParameterTypes, TheObserverControllerRefusesAWrongTypeNamingTheParameter)
{
  const std::string ns = "/types/robot1", pnh = "/types/robot1/observer_controller";
  EXPECT_EQ(refusal<ObserverControllerRos>(ns, pnh, {}), "");
  const std::string rate = refusal<ObserverControllerRos>(ns, pnh, {{"rate", XmlRpc::XmlRpcValue("fast")}});
  EXPECT_NAMES(rate, "parameter /types/robot1/observer_controller/rate must be a number, got the string 'fast'");
  EXPECT_NAMES(refusal<ObserverControllerRos>(ns, pnh, {{"timeout", XmlRpc::XmlRpcValue(true)}}),
               "observer_controller/timeout must be a number");
  EXPECT_NAMES(refusal<ObserverControllerRos>(ns, pnh, {{"robot", XmlRpc::XmlRpcValue(1)}}),
               "observer_controller/robot must be a string");
  EXPECT_NAMES(refusal<ObserverControllerRos>(ns, pnh, {{"rate", XmlRpc::XmlRpcValue(-20)}}),
               "observer_controller/rate must be a positive number, got -20");
  // Every problem at once, each named.
  const std::string both = refusal<ObserverControllerRos>(
      ns, pnh, {{"map_frame", XmlRpc::XmlRpcValue(0.5)}, {"platoon_topic", XmlRpc::XmlRpcValue(false)}});
  EXPECT_NAMES(both, "observer_controller/map_frame must be a string");
  EXPECT_NAMES(both, "observer_controller/platoon_topic must be a string");
  // An integer where a number is asked for is a number.
  EXPECT_EQ(refusal<ObserverControllerRos>(ns, pnh, {{"rate", XmlRpc::XmlRpcValue(10)}}), "");
  EXPECT_NAMES(refusal<ObserverControllerRos>(ns, pnh, {{"design_wait", XmlRpc::XmlRpcValue("long")}}),
               "observer_controller/design_wait must be a number, got the string 'long'");
  EXPECT_NAMES(refusal<ObserverControllerRos>(ns, pnh, {{"design_wait", XmlRpc::XmlRpcValue(-1.0)}}),
               "observer_controller/design_wait must be >= 0 [s], got -1");
  EXPECT_EQ(refusal<ObserverControllerRos>(ns, pnh, {{"design_wait", XmlRpc::XmlRpcValue(2)}}), "");
}

TEST(ParameterTypes, TheLinkEmulatorRefusesAWrongTypeOrABrokenRuleNamingTheParameter)
{
  const std::string ns = "/types/link", pnh = "/types/link/link";
  EXPECT_EQ(refusal<LinkEmulatorRos>(ns, pnh, {}), "");
  EXPECT_NAMES(refusal<LinkEmulatorRos>(ns, pnh, {{"delay", XmlRpc::XmlRpcValue("slow")}}),
               "parameter /types/link/link/delay must be a number, got the string 'slow'");
  EXPECT_NAMES(refusal<LinkEmulatorRos>(ns, pnh, {{"seed", XmlRpc::XmlRpcValue(1.5)}}), "link/seed must be an integer");
  EXPECT_NAMES(refusal<LinkEmulatorRos>(ns, pnh, {{"outages_absolute", XmlRpc::XmlRpcValue(1)}}),
               "link/outages_absolute must be true or false");
  EXPECT_NAMES(refusal<LinkEmulatorRos>(ns, pnh, {{"type", XmlRpc::XmlRpcValue("std_msgs/String")}}), "link/type");
  XmlRpc::XmlRpcValue short_row;
  short_row[0][0] = 1.0;  // [[1.0]]: a start without a duration
  EXPECT_NAMES(refusal<LinkEmulatorRos>(ns, pnh, {{"outages", short_row}}),
               "link/outages must be a list of lists of 2 finite numbers");
  // The model's rules, with the parameter's full name.
  const std::string rules =
      refusal<LinkEmulatorRos>(ns, pnh, {{"loss", XmlRpc::XmlRpcValue(1.5)}, {"jitter", XmlRpc::XmlRpcValue(-0.01)}});
  EXPECT_NAMES(rules, "parameter /types/link/link/loss");
  EXPECT_NAMES(rules, "must be a probability in [0, 1]");
  EXPECT_NAMES(rules, "parameter /types/link/link/jitter");
  XmlRpc::XmlRpcValue outages;
  outages[0][0] = 2.0;
  outages[0][1] = 1;  // an integer duration is a number
  EXPECT_EQ(
      refusal<LinkEmulatorRos>(ns, pnh, {{"outages", outages}, {"type", XmlRpc::XmlRpcValue("geometry_msgs/Twist")}}),
      "");
}

TEST(ParameterTypes, TheCentralizedControllerRefusesAWrongTypeNamingTheParameter)
{
  const std::string ns = "/types/central", pnh = "/types/central/centralized_controller";
  EXPECT_EQ(refusal<CentralizedControllerRos>(ns, pnh, {}), "");
  EXPECT_NAMES(refusal<CentralizedControllerRos>(ns, pnh, {{"rate", XmlRpc::XmlRpcValue("fast")}}),
               "centralized_controller/rate must be a number");
  EXPECT_NAMES(refusal<CentralizedControllerRos>(ns, pnh, {{"platoon_topic", XmlRpc::XmlRpcValue(3)}}),
               "centralized_controller/platoon_topic must be a string");
}

TEST(ParameterTypes, TheBroadcasterRefusesAWrongTypeNamingTheParameter)
{
  const std::string ns = "/types", pnh = "/types/platoon_broadcaster";
  EXPECT_EQ(refusal<PlatoonBroadcaster>(ns, pnh, {}), "");
  EXPECT_NAMES(refusal<PlatoonBroadcaster>(ns, pnh, {{"rate", XmlRpc::XmlRpcValue("fast")}}),
               "platoon_broadcaster/rate must be a number");
  EXPECT_NAMES(refusal<PlatoonBroadcaster>(ns, pnh, {{"monitor_controllers", XmlRpc::XmlRpcValue("yes")}}),
               "platoon_broadcaster/monitor_controllers must be true or false");
  EXPECT_NAMES(refusal<PlatoonBroadcaster>(ns, pnh, {{"path_point", XmlRpc::XmlRpcValue("here")}}),
               "platoon_broadcaster/path_point must be a list of 2 finite numbers");
  EXPECT_NAMES(
      refusal<PlatoonBroadcaster>(ns, pnh, {{"pose_source", XmlRpc::XmlRpcValue("odom")}}),
      "platoon_broadcaster/pose_source must be 'tf', 'pose_topic', 'odometry_topic' or 'ground_truth', got 'odom'");
  EXPECT_NAMES(refusal<PlatoonBroadcaster>(ns, pnh, {{"pose_topic_pattern", XmlRpc::XmlRpcValue("/mocap/pose")}}),
               "platoon_broadcaster/pose_topic_pattern must contain {robot}");
  EXPECT_NAMES(refusal<PlatoonBroadcaster>(ns, pnh, {{"odometry_topic_pattern", XmlRpc::XmlRpcValue(3)}}),
               "platoon_broadcaster/odometry_topic_pattern must be a string");
  EXPECT_NAMES(refusal<PlatoonBroadcaster>(ns, pnh, {{"initial_shape", XmlRpc::XmlRpcValue("circle")}}),
               "platoon_broadcaster/initial_shape must be 'paper' or 'shifted', got 'circle'");
}

TEST(ParameterTypes, TheSequencerRefusesAWrongTypeNamingTheParameter)
{
  const std::string ns = "/types", pnh = "/types/formation_sequencer";
  EXPECT_EQ(refusal<FormationSequencer>(ns, pnh, {}), "");
  EXPECT_NAMES(refusal<FormationSequencer>(ns, pnh, {{"run_schedule", XmlRpc::XmlRpcValue(1)}}),
               "formation_sequencer/run_schedule must be true or false");
  EXPECT_NAMES(refusal<FormationSequencer>(ns, pnh, {{"time_origin", XmlRpc::XmlRpcValue(0.0)}}),
               "formation_sequencer/time_origin must be a string");
}

// The reader itself, as the simulator and the driver use it: in-place defaults, a list of strings, a core's rule
// lines, every problem at once with the full name.
TEST(ParameterTypes, TheReaderCollectsEveryProblemWithTheFullName)
{
  ros::NodeHandle pnh("/types/reader");
  XmlRpc::XmlRpcValue nodes;
  nodes[0] = std::string("/robot1/observer_controller");
  nodes[1] = 3;
  XmlRpc::XmlRpcValue names;
  names[0] = std::string("a");
  names[1] = std::string("b");
  pnh.setParam("nodes", nodes);
  pnh.setParam("names", names);
  pnh.setParam("rate", std::string("fast"));
  pnh.setParam("step", 2);
  ParameterReader params(pnh);
  double step = 0.01;
  step = params.number("step", step);
  EXPECT_EQ(step, 2.0);  // an integer is a number
  EXPECT_EQ(params.number("unset", 0.5), 0.5);
  EXPECT_EQ(params.number("rate", 1.0), 1.0);  // the default, and a problem
  EXPECT_EQ(params.texts("names", {}), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(params.texts("nodes", {"x"}), std::vector<std::string>{"x"});
  EXPECT_EQ(params.texts("unset", {"x"}), std::vector<std::string>{"x"});
  params.failEach("step must be at most 0.1 s\nseed must be an integer >= 0\n");
  EXPECT_EQ(params.problems(),
            "parameter /types/reader/rate must be a number, got the string 'fast'\n"
            "parameter /types/reader/nodes must be a list of strings, got a list of 2 entries\n"
            "parameter /types/reader/step must be at most 0.1 s\n"
            "parameter /types/reader/seed must be an integer >= 0");
  EXPECT_THROW(params.throwIfAnyProblem(), ConfigurationError);
  for (const char* name : {"nodes", "names", "rate", "step"})
  {
    pnh.deleteParam(name);
  }
  ParameterReader clean(pnh);
  EXPECT_EQ(clean.problems(), "");
  EXPECT_NO_THROW(clean.throwIfAnyProblem());
}

TEST(ParameterTypes, ALaunchedNodeWithAWrongTypeDoesNotStart)
{
  ros::Duration(2.0).sleep();
  std::vector<std::string> nodes;
  ASSERT_TRUE(ros::master::getNodes(nodes));
  for (const auto& node : nodes)
  {
    EXPECT_NE(node, "/robot2/observer_controller");
  }
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_parameter_types");
  ros::NodeHandle nh;  // keeps the node up between the components built and destroyed
  return RUN_ALL_TESTS();
}
