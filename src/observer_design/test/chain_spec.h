// Test/bench helper: the text of a generated chain spec for N robots.
#ifndef OBSERVER_DESIGN_TEST_CHAIN_SPEC_H
#define OBSERVER_DESIGN_TEST_CHAIN_SPEC_H

#include <string>

namespace observer_design
{
/// A chain of N robots in a line across the path, LQR with Q = I, R = I, observer method `observer`.
inline std::string chainSpecText(int num_robots, double nominal_speed = 2.0, double alpha = 0.2, double beta = 0.5,
                                 const std::string& observer = "auto")
{
  std::string robots, offsets;
  for (int i = 0; i < num_robots; ++i)
  {
    robots += (i ? ", " : "") + std::string("robot") + std::to_string(i + 1);
    offsets += (i ? ", [0.0, " : "[0.0, ") + std::to_string(1.0 * i) + "]";
  }
  return "name: chain" + std::to_string(num_robots) + "\nrobots: [" + robots +
         "]\nnominal_speed: " + std::to_string(nominal_speed) +
         "\nplatoon_functions: {tree: chain, alpha: " + std::to_string(alpha) + ", beta: " + std::to_string(beta) +
         "}\nshapes:\n  line: [" + offsets +
         "]\ncontroller: {method: lqr, q: 1.0, r: [1.0, 1.0]}\nobserver: {method: " + observer + "}\n";
}
}  // namespace observer_design

#endif  // OBSERVER_DESIGN_TEST_CHAIN_SPEC_H
