// Benchmark (prints figures, never fails on time): how long a robot's controller takes from receiving the
// design text to being ready (its block parsed alone, observer discretised), and a whole-design read, for
// the design files given on the command line.
//   bench_design_load DESIGN...
#include "formation_control/design.h"
#include "formation_control/observer_controller.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace
{
double millisecondsSince(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::cerr << "usage: bench_design_load DESIGN...\n";
    return 1;
  }
  std::printf("%-28s %6s %9s %14s %14s %14s\n", "design", "N", "size [kB]", "whole read [ms]",
              "robot ready: median [ms]", "max [ms]");
  for (int a = 1; a < argc; ++a)
  {
    std::string text;
    try
    {
      text = formation_design::readTextFile(argv[a]);
    }
    catch (const std::exception& e)
    {
      std::cerr << e.what() << "\n";
      return 2;
    }
    formation_control::Design whole;
    std::string error;
    double whole_ms = 1e9;
    for (int repeat = 0; repeat < 3; ++repeat)
    {
      const auto start = std::chrono::steady_clock::now();
      if (!formation_control::parseDesign(text, &whole, &error))
      {
        std::cerr << argv[a] << ": " << error << "\n";
        return 2;
      }
      whole_ms = std::min(whole_ms, millisecondsSince(start));
    }
    std::vector<double> ready_ms;
    for (int i = 0; i < whole.robotCount(); ++i)
    {
      const auto start = std::chrono::steady_clock::now();
      formation_control::Design mine;
      if (!formation_control::parseDesign(text, &mine, &error,
                                          formation_control::ReadOptions::robotOnly(whole.robots[i])))
      {
        std::cerr << error << "\n";
        return 2;
      }
      formation_control::ObserverController controller(mine, i);
      // The first step discretises the observer (matrix exponential): part of being ready.
      controller.step(Eigen::VectorXd::Zero(mine.measurementCount()), 0.05);
      ready_ms.push_back(millisecondsSince(start));
    }
    std::sort(ready_ms.begin(), ready_ms.end());
    std::string name = argv[a];
    name = name.substr(name.find_last_of('/') + 1);
    std::printf("%-28s %6d %9.1f %14.2f %14.3f %14.3f\n", name.c_str(), whole.robotCount(), text.size() / 1024.0,
                whole_ms, ready_ms[ready_ms.size() / 2], ready_ms.back());
  }
  return 0;
}
