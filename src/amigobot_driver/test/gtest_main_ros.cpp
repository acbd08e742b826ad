// main() of the rostest gtest nodes: ros::init, a spinner thread for the callbacks, then the tests.
#include <gtest/gtest.h>
#include <ros/ros.h>

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "amigobot_driver_test");
  ros::NodeHandle nh;  // keeps the node alive for the whole run
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return result;
}
