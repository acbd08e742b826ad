#include <observer_design/model.h>

#include <algorithm>
#include <cmath>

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

PlatoonModel buildArcPlatoonModel(const Matrix& H, int num_robots, double nominal_speed, double curvature,
                                  const Vector& lanes, double* closure_residual)
{
  PlatoonModel model = buildPlatoonModel(H, num_robots, nominal_speed);
  const Eigen::Index n_robots = num_robots;
  const Eigen::Index k = H.rows();
  const Eigen::Index n = n_robots + k;
  const double a = nominal_speed;
  const double kappa = curvature;
  // Per-robot Frenet deviations x = [ds; dd; dth] (3N) about every robot in its lane d* = q at s' = a:
  //   ds'  = (dv + a kappa dd) / (1 - kappa q)
  //   dd'  = a (1 - kappa q) dth
  //   dth' = domega - kappa (dv + a kappa dd) / (1 - kappa q)
  Matrix a_x = Matrix::Zero(3 * n_robots, 3 * n_robots);
  Matrix b_x = Matrix::Zero(3 * n_robots, 2 * n_robots);
  for (Eigen::Index j = 0; j < n_robots; ++j)
  {
    const double stretch = 1.0 - kappa * lanes(j);  // > 0: the spec check refuses kappa q >= 1
    const Eigen::Index s = j;
    const Eigen::Index d = n_robots + j;
    const Eigen::Index th = 2 * n_robots + j;
    a_x(s, d) = a * kappa / stretch;
    a_x(d, th) = a * stretch;
    a_x(th, d) = -a * kappa * kappa / stretch;
    b_x(s, 2 * j) = 1.0 / stretch;
    b_x(th, 2 * j) = -kappa / stretch;
    b_x(th, 2 * j + 1) = 1.0;
  }
  // S = T x with T = [0 0 I; H]. A = T A_x pinv(T) is exact when A_x maps T's kernel (the common along-track
  // shift, for a tree-generated H) into it; the residual ||A T - T A_x|| says whether it does.
  Matrix t = Matrix::Zero(n, 3 * n_robots);
  t.block(0, 2 * n_robots, n_robots, n_robots).setIdentity();
  t.bottomRows(k) = H;
  const Matrix t_pinv = t.completeOrthogonalDecomposition().pseudoInverse();
  model.A = t * a_x * t_pinv;
  const Matrix b_all = t * b_x;
  for (Eigen::Index j = 0; j < n_robots; ++j)
  {
    model.B[static_cast<size_t>(j)] = b_all.middleCols(2 * j, 2);
  }
  // Entries that are zero in exact arithmetic come out of the pseudo-inverse at ~1e-16: clear them.
  const double scale = std::max(1.0, model.A.cwiseAbs().maxCoeff());
  model.A = model.A.unaryExpr([scale](double v) { return std::abs(v) < 1e-13 * scale ? 0.0 : v; });
  if (closure_residual != nullptr)
  {
    *closure_residual = (model.A * t - t * a_x).norm();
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
