// The nodelet form: odometry at the SIP rate and cmd_vel reaching the emulated robot.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <atomic>

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>

#include "amigobot_driver/emulator.h"

namespace amigobot_driver
{
TEST(DriverNodelet, PublishesOdometryAndForwardsCmdVel)
{
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string pty;
  ASSERT_TRUE(pnh.getParam("pty", pty));
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(pty);
  std::atomic<int> odom_count{0};
  ros::Subscriber sub =
      nh.subscribe<nav_msgs::Odometry>("/robot2/odom", 20, [&odom_count](const nav_msgs::Odometry::ConstPtr& msg) {
        if (msg->header.frame_id == "robot2/odom" && msg->child_frame_id == "robot2/base_link")
        {
          ++odom_count;
        }
      });
  ros::Publisher cmd = nh.advertise<geometry_msgs::Twist>("/robot2/cmd_vel", 5);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20.0);
  while (odom_count == 0 && ros::WallTime::now() < end)
  {
    ros::WallDuration(0.05).sleep();
  }
  ASSERT_GT(odom_count.load(), 0) << "no odometry from the nodelet";
  const int before = odom_count;
  ros::WallDuration(1.0).sleep();
  EXPECT_NEAR(10.0, odom_count - before, 2.0);
  geometry_msgs::Twist t;
  t.linear.x = 0.25;
  const ros::WallTime publish_end = ros::WallTime::now() + ros::WallDuration(2.0);
  while (emulator.state().target_v_mm_s != 250.0 && ros::WallTime::now() < publish_end)
  {
    cmd.publish(t);
    ros::WallDuration(0.05).sleep();
  }
  EXPECT_EQ(250.0, emulator.state().target_v_mm_s);
}
}  // namespace amigobot_driver
