// amigobot_driver_ros_benchmark (launch/benchmark.launch): the driver node talks to an emulator owned by this
// process over a pty. Prints the latency from publishing cmd_vel to the VEL packet parsed on the robot side,
// and the driver process's CPU use at the 10 Hz SIP rate. Never fails on timing.
#include <ros/ros.h>
#include <unistd.h>

#include <geometry_msgs/Twist.h>
#include <xmlrpcpp/XmlRpc.h>
#include <fstream>
#include <sstream>
#include <thread>

#include "amigobot_driver/emulator.h"
#include "amigobot_driver/session.h"
#include "bench_util.h"

using namespace amigobot_driver;

namespace
{
// CPU seconds (user + system) of a process, from /proc/<pid>/stat.
double processCpuSeconds(int pid)
{
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');
  if (close == std::string::npos)
  {
    return -1.0;
  }
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  double utime = 0.0;
  double stime = 0.0;
  for (int i = 3; i <= 15 && fields >> field; ++i)
  {
    if (i == 14)
    {
      utime = std::stod(field);
    }
    if (i == 15)
    {
      stime = std::stod(field);
    }
  }
  return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

int nodePid(const std::string& node)
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false))
  {
    return -1;
  }
  std::string uri = static_cast<std::string>(payload);
  const size_t scheme = uri.find("://");
  const size_t colon = uri.rfind(':');
  const std::string host = uri.substr(scheme + 3, colon - scheme - 3);
  const int port = std::stoi(uri.substr(colon + 1));
  XmlRpc::XmlRpcClient client(host.c_str(), port, "/");
  XmlRpc::XmlRpcValue pid_args, pid_result;
  pid_args[0] = ros::this_node::getName();
  if (!client.execute("getPid", pid_args, pid_result) || pid_result.size() < 3)
  {
    return -1;
  }
  return static_cast<int>(pid_result[2]);
}
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "amigobot_driver_ros_benchmark");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string pty = "/tmp/amigobot_ros_benchmark";
  pnh.getParam("pty", pty);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  RobotEmulator emulator(EmulatorOptions{});
  emulator.startPty(pty);
  ros::Publisher cmd = nh.advertise<geometry_msgs::Twist>("/robot1/cmd_vel", 10);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && (emulator.state().session != EmulatorState::OPEN || cmd.getNumSubscribers() == 0))
  {
    if (ros::WallTime::now() > deadline)
    {
      std::printf("ros benchmark: the driver did not connect\n");
      return 1;
    }
    ros::WallDuration(0.05).sleep();
  }
  ros::WallDuration(0.5).sleep();
  std::vector<double> samples;
  for (int i = 1; i <= 200 && ros::ok(); ++i)
  {
    emulator.clearCommands();
    geometry_msgs::Twist t;
    const int mm_s = i % 400 + 1;
    t.linear.x = mm_s / 1000.0;
    const double sent = monotonicSeconds();
    cmd.publish(t);
    const double end = sent + 0.5;
    while (monotonicSeconds() < end)
    {
      bool found = false;
      for (const auto& c : emulator.commands())
      {
        if (c.command == protocol::VEL && c.value == mm_s)
        {
          samples.push_back(c.time_s - sent);
          found = true;
          break;
        }
      }
      if (found)
      {
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ros::WallDuration(0.05).sleep();
  }
  bench::printLatency("cmd_vel publish -> VEL parsed by the robot", samples);
  const int pid = nodePid("/robot1/amigobot_driver");
  if (pid > 0)
  {
    const double cpu0 = processCpuSeconds(pid);
    const ros::WallTime t0 = ros::WallTime::now();
    ros::WallRate rate(10.0);
    while (ros::ok() && (ros::WallTime::now() - t0).toSec() < 10.0)
    {
      geometry_msgs::Twist t;
      t.linear.x = 0.2;
      cmd.publish(t);
      rate.sleep();
    }
    const double wall = (ros::WallTime::now() - t0).toSec();
    std::printf(
        "driver node CPU at 10 Hz SIPs + 10 Hz cmd_vel  %.2f %% of one core (pid %d, %.0f s; publishing "
        "odom, tf, 4 sonar ranges per SIP)\n",
        100.0 * (processCpuSeconds(pid) - cpu0) / wall, pid, wall);
  }
  else
  {
    std::printf("ros benchmark: could not find the driver's pid\n");
  }
  emulator.stop();
  return 0;
}
