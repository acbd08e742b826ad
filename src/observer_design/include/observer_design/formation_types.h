// Plain data shared by the formation spec (input) and the design file (output). ROS-free.
#ifndef OBSERVER_DESIGN_FORMATION_TYPES_H
#define OBSERVER_DESIGN_FORMATION_TYPES_H

#include <observer_design/numerics.h>

#include <array>
#include <string>
#include <vector>

namespace observer_design
{
/// Actuation limits applied at run time; defaults are the simulator's AmigoBot-like figures.
struct Limits
{
  double max_linear_speed = 1.0;           ///< m/s
  double max_angular_speed = 5.236;        ///< rad/s (300 deg/s)
  double max_linear_acceleration = 0.3;    ///< m/s^2
  double max_angular_acceleration = 1.75;  ///< rad/s^2 (100 deg/s^2)
};

/// One named formation shape: per robot (p along-track, q cross-track) offsets [m] in the formation frame.
struct Shape
{
  std::string name;
  std::vector<std::array<double, 2>> offsets;
};

/// Platoon-level functions h = H [xi - p; eta - q; theta_bar], generated from a spanning tree or explicit.
struct PlatoonFunctions
{
  bool generated = true;
  std::string tree = "chain";             ///< generated only: "chain", "star" or "edges"
  std::vector<std::array<int, 2>> edges;  ///< generated only: 0-based tree edges (i, j) giving rows e_i - e_j
  double alpha = 0.0;                     ///< generated only: along-track theta coupling [m]
  double beta = 0.0;                      ///< generated only: cross-track look-ahead [m]
  Matrix H;                               ///< k x 3N, always filled once the model is built
};

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_FORMATION_TYPES_H
