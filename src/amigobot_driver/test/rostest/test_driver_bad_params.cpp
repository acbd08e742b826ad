// The driver node with invalid parameters must exit without opening the robot's port or advertising topics.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include "amigobot_driver/emulator.h"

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
}  // namespace amigobot_driver
