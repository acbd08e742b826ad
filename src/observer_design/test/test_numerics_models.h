// Small test models built inline (the production model builder belongs to the design tool):
// the paper's Section 4 example and the N-robot chain of docs/observer_design.md (the model).
#ifndef OBSERVER_DESIGN_TEST_NUMERICS_MODELS_H
#define OBSERVER_DESIGN_TEST_NUMERICS_MODELS_H

#include "observer_design/numerics.h"

#include <complex>
#include <vector>

namespace observer_design
{
namespace test_models
{
struct Plant
{
  Matrix A;
  std::vector<Matrix> B;  ///< per robot, columns (v_bar_i, omega_i)
  std::vector<Matrix> C;  ///< per robot
  Matrix B_all() const
  {
    Eigen::Index m = 0;
    for (const Matrix& b : B)
    {
      m += b.cols();
    }
    Matrix out(A.rows(), m);
    Eigen::Index col = 0;
    for (const Matrix& b : B)
    {
      out.middleCols(col, b.cols()) = b;
      col += b.cols();
    }
    return out;
  }
  /// Robot i's problem for the global feedback f (rows in robot order).
  RobotProblem problem(size_t i, const Matrix& f) const
  {
    RobotProblem p;
    p.A = A;
    p.B_own = B[i];
    Eigen::Index m_rest = 0, row = 0;
    for (size_t j = 0; j < B.size(); ++j)
    {
      m_rest += j == i ? 0 : B[j].cols();
      row += j < i ? B[j].cols() : 0;
    }
    p.B_rest.resize(A.rows(), m_rest);
    for (size_t j = 0, col = 0; j < B.size(); ++j)
    {
      if (j != i)
      {
        p.B_rest.middleCols(static_cast<Eigen::Index>(col), B[j].cols()) = B[j];
        col += static_cast<size_t>(B[j].cols());
      }
    }
    p.C = C[i];
    p.F_i = f.middleRows(row, B[i].cols());
    return p;
  }
};

/// The paper's example: S = (theta1, theta2, h1, h2), a = 2, alpha = 0.2, beta = 0.5 (beta may be varied).
inline Plant paperPlant(double beta = 0.5, double alpha = 0.2, double a = 2.0)
{
  Plant plant;
  plant.A = Matrix::Zero(4, 4);
  plant.A(3, 0) = a;
  plant.A(3, 1) = a;
  Matrix b1(4, 2), b2(4, 2);
  b1 << 0, 1, 0, 0, 1, alpha, 0, beta;
  b2 << 0, 0, 0, 1, -1, -alpha, 0, beta;
  plant.B = {b1, b2};
  Matrix c1 = Matrix::Zero(3, 4), c2 = Matrix::Zero(3, 4);
  c1(0, 0) = 1;
  c1(1, 2) = 1;
  c1(2, 3) = 1;
  c2(0, 1) = 1;
  c2(1, 2) = 1;
  c2(2, 3) = 1;
  plant.C = {c1, c2};
  return plant;
}

/// The paper's F (printed to 4 decimals), rows (v1, omega1, v2, omega2).
inline Matrix paperF()
{
  Matrix f(4, 4);
  f << 0.0098, -0.1411, -0.25, -0.0568,  //
      -1.1826, -0.1268, 0, -0.7958,      //
      -0.0098, 0.1411, 0.25, 0.0568,     //
      -1.0851, -1.5376, 0, -1.3638;
  return f;
}

/// N-robot chain in the formation frame: S = [theta_bar_1..N; D(xi-p+alpha theta); D(eta-q+beta theta);
/// 1'(eta-q+beta theta)], n = 3N - 1, C_i = [e_i'; 0 I].
inline Plant chainPlant(int robots, double a = 2.0, double alpha = 0.2, double beta = 0.5)
{
  const int n_robots = robots, edges = robots - 1, n = 3 * robots - 1;
  Matrix d = Matrix::Zero(edges, n_robots);
  for (int k = 0; k < edges; ++k)
  {
    d(k, k) = 1.0;
    d(k, k + 1) = -1.0;
  }
  Matrix h_eta(n_robots, n_robots);
  h_eta << d, Matrix::Ones(1, n_robots);
  const int row_xi = n_robots, row_eta = n_robots + edges;
  Plant plant;
  plant.A = Matrix::Zero(n, n);
  plant.A.block(row_eta, 0, n_robots, n_robots) = a * h_eta;
  for (int j = 0; j < n_robots; ++j)
  {
    Matrix b = Matrix::Zero(n, 2);
    b(j, 1) = 1.0;
    b.block(row_xi, 0, edges, 1) = d.col(j);
    b.block(row_xi, 1, edges, 1) = alpha * d.col(j);
    b.block(row_eta, 1, n_robots, 1) = beta * h_eta.col(j);
    plant.B.push_back(b);
    Matrix c = Matrix::Zero(1 + n - n_robots, n);
    c(0, j) = 1.0;
    c.block(1, n_robots, n - n_robots, n - n_robots).setIdentity();
    plant.C.push_back(c);
  }
  return plant;
}

inline ComplexVector toVector(const std::vector<std::complex<double>>& values)
{
  ComplexVector out(static_cast<Eigen::Index>(values.size()));
  for (size_t k = 0; k < values.size(); ++k)
  {
    out(static_cast<Eigen::Index>(k)) = values[k];
  }
  return out;
}

/// eig(A + B F) together with every observer's eig(E_i).
inline ComplexVector expectedClosedLoop(const Plant& plant, const Matrix& f,
                                        const std::vector<FunctionalObserver>& observers)
{
  const ComplexVector controller = sortedEigenvalues(plant.A + plant.B_all() * f);
  std::vector<std::complex<double>> all(controller.data(), controller.data() + controller.size());
  for (const FunctionalObserver& o : observers)
  {
    if (o.order > 0)
    {
      const ComplexVector e = sortedEigenvalues(o.E);
      all.insert(all.end(), e.data(), e.data() + e.size());
    }
  }
  return sortedSpectrum(toVector(all));
}

}  // namespace test_models
}  // namespace observer_design

#endif  // OBSERVER_DESIGN_TEST_NUMERICS_MODELS_H
