// Helpers of the simulator's ROS tests: run the node as a user would, and spin for a while of wall time.
#ifndef AMIGOBOT_SIM_TEST_ROS_TEST_HELPERS_H
#define AMIGOBOT_SIM_TEST_ROS_TEST_HELPERS_H

#include <ros/ros.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <utility>

/// Runs the simulator node (SIM_NODE_PATH, set by CMake) with extra command-line arguments; returns its exit
/// status and everything it printed.
inline std::pair<int, std::string> runNode(const std::string& args)
{
  const std::string command = std::string(SIM_NODE_PATH) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 512> buffer{};
  while (pipe && fgets(buffer.data(), buffer.size(), pipe))
  {
    output += buffer.data();
  }
  const int status = pipe ? pclose(pipe) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

/// Processes callbacks for `wall_seconds` of wall time.
inline void spinFor(double wall_seconds)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    ros::spinOnce();
    ros::WallDuration(0.002).sleep();
  }
}

#endif  // AMIGOBOT_SIM_TEST_ROS_TEST_HELPERS_H
