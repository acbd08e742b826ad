// The driver node with invalid parameters must exit without opening the robot's port or advertising topics.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include "amigobot_driver/emulator.h"

#include <sys/wait.h>
#include <cstdio>

namespace amigobot_driver
{
TEST(DriverBadParams, RefusesToStartAndNeverTalksToTheRobot)
{
  ros::NodeHandle pnh("~");
  std::string pty;
  ASSERT_TRUE(pnh.getParam("pty", pty));
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(pty);
  ros::Duration(4.0).sleep();  // a valid driver connects in < 1 s
  EXPECT_EQ(0u, emulator.state().packets_received);
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& t : topics)
  {
    EXPECT_NE("/bad/odom", t.name);
  }
  std::vector<std::string> nodes;
  ASSERT_TRUE(ros::master::getNodes(nodes));
  for (const auto& n : nodes)
  {
    EXPECT_NE("/bad/amigobot_driver", n) << "the driver should have exited";
  }
}

// The same node, started by hand with the same bad values: it exits non-zero and its message names every bad
// parameter (a wrong type as well as an out-of-range value).
TEST(DriverBadParams, MessageNamesEveryBadParameter)
{
  ros::NodeHandle pnh("~");
  std::string pty;
  ASSERT_TRUE(pnh.getParam("pty", pty));
  const std::string command = std::string(DRIVER_NODE_BIN) +
                              " __ns:=/bad_by_hand __name:=amigobot_driver _port:=" + pty +
                              "_unused _cmd_vel_timeout:=-1.0 _baud:=4800 _use_vel2:=maybe 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[512];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0)
  {
    output.append(buffer, n);
  }
  const int status = pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_NE(WEXITSTATUS(status), 0) << output;
  EXPECT_NE(output.find("not starting"), std::string::npos) << output;
  for (const char* name : {"cmd_vel_timeout", "baud", "use_vel2"})
  {
    EXPECT_NE(output.find(name), std::string::npos) << "the message does not name " << name << ":\n" << output;
  }
  // The wrong type in the words of every shell's reader (formation_control::ParameterReader): full name, rule, value.
  EXPECT_NE(
      output.find("parameter /bad_by_hand/amigobot_driver/use_vel2 must be true or false, got the string 'maybe'"),
      std::string::npos)
      << output;
}
}  // namespace amigobot_driver
