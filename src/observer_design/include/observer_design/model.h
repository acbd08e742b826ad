// Linear platoon model (docs/observer_design.md, the model; its spec: docs/spec_format.md), ROS-free.
//
// S = [theta_bar_1..N; h] with h = H [xi - p; eta - q; theta_bar]. Linearised about v = a, theta = b in the
// path frame: xi' = v_bar, eta' = a theta_bar, theta_bar' = omega. Hence
//   h' = H_xi v_bar + a H_eta theta_bar + H_theta omega,
// which gives A (only the h rows, theta columns are non-zero), B_j (columns v_bar_j, omega_j) and
// C_i = rows (theta_bar_i, h_1..h_k).
#ifndef OBSERVER_DESIGN_MODEL_H
#define OBSERVER_DESIGN_MODEL_H

#include <observer_design/formation_types.h>
#include <observer_design/numerics.h>

#include <string>
#include <vector>

namespace observer_design
{
struct PlatoonModel
{
  int num_robots = 0;               ///< N
  int num_functions = 0;            ///< k
  Matrix H;                         ///< k x 3N over [xi - p; eta - q; theta_bar]
  Matrix A;                         ///< n x n, n = N + k
  std::vector<Matrix> B;            ///< per robot, n x 2, columns (v_bar_i, omega_i)
  std::vector<Matrix> C;            ///< per robot, (1 + k) x n, rows (theta_bar_i, h_1..h_k)
  std::vector<std::string> states;  ///< names of S

  int stateDimension() const { return num_robots + num_functions; }
  /// All inputs side by side: n x 2N, columns (v_bar_1, omega_1, v_bar_2, ...).
  Matrix stackedB() const;
  /// Every other robot's inputs: n x 2(N - 1), in robot order.
  Matrix otherInputs(int robot) const;
  /// The observer design problem of robot i for the global feedback F (2N x n).
  RobotProblem robotProblem(int robot, const Matrix& F) const;
};

/// H of the generated functions: [D(xi - p + alpha theta); D(eta - q + beta theta); 1'(eta - q + beta theta)]
/// with D the incidence matrix of `edges` (row e_i - e_j per edge). k = 2N - 1.
Matrix generatedPlatoonH(int num_robots, const std::vector<std::array<int, 2>>& edges, double alpha, double beta);

/// Builds A, B_i, C_i from H (k x 3N) and the nominal speed a [m/s].
PlatoonModel buildPlatoonModel(const Matrix& H, int num_robots, double nominal_speed);

/// The model on a circular arc of curvature kappa [1/m] (docs/observer_design.md, "Curved tracks"): each robot j
/// in its lane d* = lanes(j) [m] (the shape's cross-track offsets q, left positive) advancing at s' = a, with the
/// feed-forward v* = a (1 - kappa q_j), omega* = kappa a. theta_bar is the heading error to the local tangent.
/// For kappa = 0 this is buildPlatoonModel. `closure_residual` (optional) receives ||A T - T A_x||: 0 (to
/// rounding) when S = [theta_bar; h] closes under the arc dynamics, as it does for tree-generated functions.
PlatoonModel buildArcPlatoonModel(const Matrix& H, int num_robots, double nominal_speed, double curvature,
                                  const Vector& lanes, double* closure_residual = nullptr);

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_MODEL_H
