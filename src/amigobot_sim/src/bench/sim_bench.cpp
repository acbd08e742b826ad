// Benchmark (prints, never fails on time): real-time factor of the simulator for N robots with all sonars, split
// into core physics, core sonar and ROS message building/publishing. Needs a ROS master (scripts/run_bench.sh
// starts one). Usage: amigobot_sim_bench [--world FILE] [--layout arena|room] [--seconds SIM_SECONDS]
// [--robots 1,10,50] [--subscribe true]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>

#include "amigobot_sim/ros/simulator_ros.h"
#include "amigobot_sim/simulator.h"

namespace
{
using amigobot_sim::Pose2D;
using amigobot_sim::RobotSpec;

constexpr double STEP = 0.01;        // 100 Hz physics
constexpr double SONAR_RATE = 10.0;  // Hz per transducer
// Every robot drives the same left circle of 0.5 m radius from heading 0, in step: each is a translated copy of
// the others, so they never meet while the grid spacing exceeds a robot's diameter (0.36 m).
constexpr double SPEED = 0.3;  // m/s
constexpr double TURN = 0.6;   // rad/s
constexpr int REPEATS = 3;

enum class Layout
{
  ARENA,  ///< a square grid, 1.5 m spacing, from (-5.25, -5.25): inside arena16's +-8 m walls
  ROOM,   ///< rows of up to 10, 0.6 m spacing, centred: inside room_8x6's +-4 m x +-3 m walls
};

std::vector<RobotSpec> layout(int count, Layout kind)
{
  std::vector<RobotSpec> robots;
  if (kind == Layout::ARENA)
  {
    const int columns = static_cast<int>(std::ceil(std::sqrt(count)));
    for (int i = 0; i < count; ++i)
    {
      const double x = -5.25 + 1.5 * (i % columns);
      const double y = -5.25 + 1.5 * (i / columns);
      robots.push_back({"r" + std::to_string(i), {x, y, 0.0}});
    }
    return robots;
  }
  // 10 columns span +-2.7 m and 5 rows -1.7..0.7 m; with the circles (+-0.5 m in x, 0..1 m in y from the start)
  // and the robot radius every path stays >= 0.4 m inside the walls.
  constexpr double spacing = 0.6;  // m
  constexpr int max_columns = 10;
  const int columns = std::min(count, max_columns);
  const int rows = (count + columns - 1) / columns;
  for (int i = 0; i < count; ++i)
  {
    const double x = spacing * ((i % columns) - 0.5 * (columns - 1));
    const double y = spacing * ((i / columns) - 0.5 * (rows - 1)) - 0.5;  // circle centres 0.5 m above the starts
    robots.push_back({"r" + std::to_string(i), {x, y, 0.0}});
  }
  return robots;
}

double seconds(std::chrono::steady_clock::time_point since)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Core alone: returns the wall time of sim_seconds of simulation. grid_fan: the sonar casts its ray fan on the
// grid even in a shapes world (the model before the exact cone), for comparison.
double runCore(int count, Layout kind, double sim_seconds, double sonar_rate,
               const std::shared_ptr<const amigobot_sim::World>& world, bool grid_fan = false)
{
  amigobot_sim::SimulatorConfig config;
  config.step = STEP;
  config.sonar.rate = sonar_rate;
  config.sonar.grid_rays_on_shapes = grid_fan;
  amigobot_sim::Simulator sim(config, layout(count, kind), world);
  const auto start = std::chrono::steady_clock::now();
  const auto steps = static_cast<uint64_t>(std::llround(sim_seconds / STEP));
  for (uint64_t k = 0; k < steps; ++k)
  {
    for (int i = 0; i < count; ++i)
    {
      sim.setCommand(i, SPEED, TURN);
    }
    sim.step();
  }
  if (sim.collisionCount() != 0)
  {
    std::printf("  (warning: %lu collisions in the core run)\n", static_cast<unsigned long>(sim.collisionCount()));
  }
  return seconds(start);
}
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "amigobot_sim_bench", ros::init_options::AnonymousName);
  std::string world_file;
  double sim_seconds = 20.0;
  std::vector<int> counts{1, 10, 50};
  bool subscribe = false;  // --subscribe true: in-process subscribers to every odom, ground_truth and /tf
  Layout kind = Layout::ARENA;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string flag = argv[i];
    if (flag == "--world")
    {
      world_file = argv[i + 1];
    }
    else if (flag == "--seconds")
    {
      sim_seconds = std::stod(argv[i + 1]);
    }
    else if (flag == "--layout")
    {
      const std::string value = argv[i + 1];
      if (value != "arena" && value != "room")
      {
        std::fprintf(stderr, "--layout must be arena or room, not '%s'\n", value.c_str());
        return 2;
      }
      kind = value == "room" ? Layout::ROOM : Layout::ARENA;
    }
    else if (flag == "--subscribe")
    {
      subscribe = std::string(argv[i + 1]) == "true";
    }
    else if (flag == "--robots")
    {
      counts.clear();
      std::stringstream list(argv[i + 1]);
      std::string item;
      while (std::getline(list, item, ','))
      {
        counts.push_back(std::stoi(item));
      }
    }
  }
  auto world = world_file.empty() ? std::make_shared<amigobot_sim::World>() :
                                    std::make_shared<amigobot_sim::World>(amigobot_sim::loadWorldFile(world_file));
  std::printf(
      "amigobot_sim benchmark%s: %.0f s simulated per case, physics %.0f Hz, 8 sonars x %.0f Hz per robot, "
      "odometry noise on, world %s, %s layout, one thread\n",
      subscribe ? " WITH in-process subscribers to every odom, ground_truth and /tf" : "", sim_seconds, 1.0 / STEP,
      SONAR_RATE, world_file.empty() ? "empty" : world_file.c_str(),
      kind == Layout::ROOM ? "room (0.6 m grid, rows of 10)" : "arena (1.5 m grid)");
  std::printf("%6s | %12s %12s %12s | %9s %9s %9s\n", "robots", "core physics", "core+sonar", "full ROS", "physics%",
              "sonar%", "ROS pub%");
  for (int count : counts)
  {
    // Best of REPEATS: the machine is shared, and the minimum is the least disturbed measurement.
    double physics_wall = 1e300;
    double core_wall = 1e300;
    double grid_fan_wall = 1e300;
    for (int r = 0; r < REPEATS; ++r)
    {
      physics_wall = std::min(physics_wall, runCore(count, kind, sim_seconds, 0.0, world));
      core_wall = std::min(core_wall, runCore(count, kind, sim_seconds, SONAR_RATE, world));
      if (world->hasShapes())
      {
        grid_fan_wall = std::min(grid_fan_wall, runCore(count, kind, sim_seconds, SONAR_RATE, world, true));
      }
    }

    const std::string ns = "bench_n" + std::to_string(count);
    ros::NodeHandle pnh("~" + ns);
    XmlRpc::XmlRpcValue names;
    XmlRpc::XmlRpcValue poses;
    const auto robots = layout(count, kind);
    for (int i = 0; i < count; ++i)
    {
      names[i] = robots[i].name;
      poses[i][0] = robots[i].initial_pose.x;
      poses[i][1] = robots[i].initial_pose.y;
      poses[i][2] = robots[i].initial_pose.theta;
    }
    pnh.setParam("robots", names);
    pnh.setParam("initial_poses", poses);
    pnh.setParam("lockstep", true);  // the loop thread stays idle; we step here
    pnh.setParam("step", STEP);
    pnh.setParam("sonar_rate", SONAR_RATE);
    if (!world_file.empty())
    {
      pnh.setParam("world", world_file);
    }
    amigobot_sim::SimulatorRos simulator(ros::NodeHandle(ns), pnh);
    std::string error;
    if (!simulator.init(error))
    {
      std::printf("init failed: %s\n", error.c_str());
      return 1;
    }
    // A controller's view: someone listens to every odom, ground truth and /tf (deserialised on a spinner thread).
    std::vector<ros::Subscriber> listeners;
    std::unique_ptr<ros::AsyncSpinner> spinner;
    uint64_t received = 0;
    if (subscribe)
    {
      ros::NodeHandle nh(ns);
      auto count_odometry = [&received](const nav_msgs::Odometry::ConstPtr&) { ++received; };
      for (const auto& robot : robots)
      {
        listeners.push_back(nh.subscribe<nav_msgs::Odometry>(robot.name + "/odom", 100, count_odometry));
        listeners.push_back(nh.subscribe<nav_msgs::Odometry>(robot.name + "/ground_truth", 100, count_odometry));
      }
      listeners.push_back(nh.subscribe<tf2_msgs::TFMessage>(
          "/tf", 100, [&received](const tf2_msgs::TFMessage::ConstPtr&) { ++received; }));
      spinner = std::make_unique<ros::AsyncSpinner>(1);
      spinner->start();
      ros::WallDuration(1.0).sleep();  // connections and connect callbacks
    }
    const auto steps = static_cast<uint64_t>(std::llround(sim_seconds / STEP));
    double full_wall = 1e300;
    for (int r = 0; r < REPEATS; ++r)
    {
      const auto start = std::chrono::steady_clock::now();
      for (uint64_t k = 0; k < steps; ++k)
      {
        for (int i = 0; i < count; ++i)
        {
          simulator.setCommand(i, SPEED, TURN);
        }
        simulator.runSteps(1);
      }
      full_wall = std::min(full_wall, seconds(start));
    }
    // Where the time goes in the full run: the node's own timers split core step vs publishing; the core step is
    // split into physics and sonar in the proportion measured on the core alone.
    const double in_node = simulator.corePhysicsSeconds() + simulator.publishSeconds();
    const double core_share = in_node > 0.0 ? simulator.corePhysicsSeconds() / in_node : 0.0;
    const double physics_share = core_share * std::min(1.0, physics_wall / core_wall);
    std::printf("%6d | %10.1fx %11.1fx %11.1fx | %8.0f%% %8.0f%% %8.0f%%\n", count, sim_seconds / physics_wall,
                sim_seconds / core_wall, sim_seconds / full_wall, 100.0 * physics_share,
                100.0 * (core_share - physics_share), 100.0 * (1.0 - core_share));
    if (world->hasShapes())
    {
      std::printf("       | core+sonar with the grid's ray fan instead of the exact cone (the former model): %.1fx\n",
                  sim_seconds / grid_fan_wall);
    }
    if (spinner)
    {
      spinner->stop();
      std::printf("       | the subscribers received %lu messages\n", static_cast<unsigned long>(received));
    }
    std::printf(
        "       | in-node timers over %d runs: core step %.3f s, message building + publishing %.3f s; "
        "%.0f sonar + %.0f odom/ground_truth messages per simulated s\n",
        REPEATS, simulator.corePhysicsSeconds(), simulator.publishSeconds(), count * 8 * SONAR_RATE, count * 2 * 50.0);
  }
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) > 0)
  {
    std::printf(
        "(columns 2-4: real-time factor = simulated s / wall s, best of %d; %s; "
        "load average %.2f on this machine while measuring)\n",
        REPEATS, subscribe ? "subscribers connected" : "no subscribers connected", load[0]);
  }
  return 0;
}
