#include <observer_design/model.h>

namespace observer_design
{
Matrix generatedPlatoonH(int num_robots, const std::vector<std::array<int, 2>>& edges, double alpha, double beta)
{
  const Eigen::Index n = num_robots;
  const auto tree_rows = static_cast<Eigen::Index>(edges.size());
  Matrix incidence = Matrix::Zero(tree_rows, n);
  for (Eigen::Index e = 0; e < tree_rows; ++e)
  {
    incidence(e, edges[e][0]) = 1.0;
    incidence(e, edges[e][1]) = -1.0;
  }
  const Eigen::Index k = 2 * tree_rows + 1;
  Matrix h = Matrix::Zero(k, 3 * n);
  // Along-track spacing errors: D (xi - p + alpha theta_bar).
  h.block(0, 0, tree_rows, n) = incidence;
  h.block(0, 2 * n, tree_rows, n) = alpha * incidence;
  // Cross-track spacing errors of the look-ahead points: D (eta - q + beta theta_bar).
  h.block(tree_rows, n, tree_rows, n) = incidence;
  h.block(tree_rows, 2 * n, tree_rows, n) = beta * incidence;
  // Lateral position of the formation: 1' (eta - q + beta theta_bar).
  h.block(k - 1, n, 1, n).setOnes();
  h.block(k - 1, 2 * n, 1, n).setConstant(beta);
  return h;
}

PlatoonModel buildPlatoonModel(const Matrix& H, int num_robots, double nominal_speed)
{
  PlatoonModel model;
  const int n_robots = num_robots;
  const int k = static_cast<int>(H.rows());
  const int n = n_robots + k;
  model.num_robots = n_robots;
  model.num_functions = k;
  model.H = H;
  const Matrix h_xi = H.leftCols(n_robots);
  const Matrix h_eta = H.middleCols(n_robots, n_robots);
  const Matrix h_theta = H.rightCols(n_robots);

  model.A = Matrix::Zero(n, n);
  model.A.block(n_robots, 0, k, n_robots) = nominal_speed * h_eta;  // eta' = a theta_bar
  for (int j = 0; j < n_robots; ++j)
  {
    Matrix b = Matrix::Zero(n, 2);
    b.block(n_robots, 0, k, 1) = h_xi.col(j);     // xi_j' = v_bar_j
    b(j, 1) = 1.0;                                // theta_bar_j' = omega_j
    b.block(n_robots, 1, k, 1) = h_theta.col(j);  // h depends on theta_bar_j directly
    model.B.push_back(b);

    Matrix c = Matrix::Zero(1 + k, n);
    c(0, j) = 1.0;
    c.block(1, n_robots, k, k).setIdentity();
    model.C.push_back(c);
  }
  for (int j = 0; j < n_robots; ++j)
  {
    model.states.push_back("theta_bar_" + std::to_string(j + 1));
  }
  for (int f = 0; f < k; ++f)
  {
    model.states.push_back("h_" + std::to_string(f + 1));
  }
  return model;
}

Matrix PlatoonModel::stackedB() const
{
  Matrix b(stateDimension(), 2 * static_cast<Eigen::Index>(num_robots));
  for (int j = 0; j < num_robots; ++j)
  {
    b.middleCols(2 * static_cast<Eigen::Index>(j), 2) = B[j];
  }
  return b;
}

Matrix PlatoonModel::otherInputs(int robot) const
{
  Matrix b(stateDimension(), 2 * (num_robots - 1));
  int column = 0;
  for (int j = 0; j < num_robots; ++j)
  {
    if (j != robot)
    {
      b.middleCols(column, 2) = B[j];
      column += 2;
    }
  }
  return b;
}

RobotProblem PlatoonModel::robotProblem(int robot, const Matrix& F) const
{
  RobotProblem problem;
  problem.A = A;
  problem.B_own = B[robot];
  problem.B_rest = otherInputs(robot);
  problem.C = C[robot];
  problem.F_i = F.middleRows(2 * static_cast<Eigen::Index>(robot), 2);
  return problem;
}

}  // namespace observer_design
