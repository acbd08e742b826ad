// Approximate observers by bilinear least squares with Ceres (docs/observer_design.md, approximate design), E fixed.
// Residuals: w20 vec(G C - L A + E L), w21 vec(L B_rest), w22 vec(F_i - K L - W C), the gauge
// w_g (||L P_perp||^2 - p) (without it L -> 0, K -> inf fakes small residuals), and a small Tikhonov term on K
// in the first phase only (a second phase without it and with (20), (21) weighted by ||K|| polishes).
#include "numerics_internal.h"

#include <ceres/ceres.h>

#include <cmath>
#include <limits>
#include <random>

namespace observer_design
{
namespace
{
struct Weights
{
  double w20 = 1.0, w21 = 1.0, w22 = 1.0, gauge = 1.0, k_regularisation = 1e-3;
};

/// Analytic Jacobians of the bilinear residuals; parameter blocks vec L, vec G, vec K, vec W (column-major).
class BilinearObserverCost : public ceres::CostFunction
{
public:
  BilinearObserverCost(const RobotProblem& problem, const Matrix& e, const Matrix& p_perp, const Weights& weights)
    : problem_(problem), e_(e), p_perp_(p_perp), weights_(weights)
  {
    n_ = problem.A.rows();
    r_ = problem.C.rows();
    m_ = problem.F_i.rows();
    m_rest_ = problem.B_rest.cols();
    p_ = e.rows();
    set_num_residuals(static_cast<int>(p_ * n_ + p_ * m_rest_ + m_ * n_ + 1 + m_ * p_));
    mutable_parameter_block_sizes()->assign(
        {static_cast<int>(p_ * n_), static_cast<int>(p_ * r_), static_cast<int>(m_ * p_), static_cast<int>(m_ * r_)});
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override
  {
    const Eigen::Map<const Matrix> l(parameters[0], p_, n_), g(parameters[1], p_, r_), k(parameters[2], m_, p_),
        w(parameters[3], m_, r_);
    const Matrix& a = problem_.A;
    const Matrix& c = problem_.C;
    const Matrix l_perp = l * p_perp_;
    Eigen::Map<Vector> out(residuals, num_residuals());
    Eigen::Index at = 0;
    const Matrix r20 = weights_.w20 * (g * c - l * a + e_ * l);
    out.segment(at, p_ * n_) = Eigen::Map<const Vector>(r20.data(), p_ * n_);
    at += p_ * n_;
    if (m_rest_ > 0)
    {
      const Matrix r21 = weights_.w21 * (l * problem_.B_rest);
      out.segment(at, p_ * m_rest_) = Eigen::Map<const Vector>(r21.data(), p_ * m_rest_);
      at += p_ * m_rest_;
    }
    const Matrix r22 = weights_.w22 * (problem_.F_i - k * l - w * c);
    out.segment(at, m_ * n_) = Eigen::Map<const Vector>(r22.data(), m_ * n_);
    at += m_ * n_;
    out(at++) = weights_.gauge * (l_perp.squaredNorm() - static_cast<double>(p_));
    const Eigen::Map<const Vector> k_vec(parameters[2], m_ * p_);
    out.segment(at, m_ * p_) = weights_.k_regularisation * k_vec;
    if (jacobians == nullptr)
    {
      return true;
    }
    // Row-major Jacobians: residual index x parameter index. Index of X(i, j) in vec X is i + rows * j.
    const Eigen::Index rows = num_residuals();
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const Eigen::Index row_21 = p_ * n_, row_22 = row_21 + p_ * m_rest_, row_gauge = row_22 + m_ * n_,
                       row_k = row_gauge + 1;
    if (jacobians[0] != nullptr)
    {
      Eigen::Map<RowMajor> j(jacobians[0], rows, p_ * n_);
      j.setZero();
      for (Eigen::Index col = 0; col < n_; ++col)
      {
        for (Eigen::Index i = 0; i < p_; ++i)
        {
          const Eigen::Index res = i + p_ * col;
          // r20(i, col) = sum_k G(i,k) C(k,col) - sum_k L(i,k) A(k,col) + sum_b E(i,b) L(b,col)
          for (Eigen::Index kk = 0; kk < n_; ++kk)
          {
            j(res, i + p_ * kk) -= weights_.w20 * a(kk, col);
          }
          for (Eigen::Index bb = 0; bb < p_; ++bb)
          {
            j(res, bb + p_ * col) += weights_.w20 * e_(i, bb);
          }
        }
      }
      for (Eigen::Index col = 0; col < m_rest_; ++col)
      {
        for (Eigen::Index i = 0; i < p_; ++i)
        {
          for (Eigen::Index kk = 0; kk < n_; ++kk)
          {
            j(row_21 + i + p_ * col, i + p_ * kk) = weights_.w21 * problem_.B_rest(kk, col);
          }
        }
      }
      for (Eigen::Index col = 0; col < n_; ++col)
      {
        for (Eigen::Index i = 0; i < m_; ++i)
        {
          for (Eigen::Index bb = 0; bb < p_; ++bb)
          {
            j(row_22 + i + m_ * col, bb + p_ * col) = -weights_.w22 * k(i, bb);
          }
        }
      }
      for (Eigen::Index col = 0; col < n_; ++col)
      {
        for (Eigen::Index i = 0; i < p_; ++i)
        {
          j(row_gauge, i + p_ * col) = 2.0 * weights_.gauge * l_perp(i, col);
        }
      }
    }
    if (jacobians[1] != nullptr)
    {
      Eigen::Map<RowMajor> j(jacobians[1], rows, p_ * r_);
      j.setZero();
      for (Eigen::Index col = 0; col < n_; ++col)
      {
        for (Eigen::Index i = 0; i < p_; ++i)
        {
          for (Eigen::Index kk = 0; kk < r_; ++kk)
          {
            j(i + p_ * col, i + p_ * kk) = weights_.w20 * c(kk, col);
          }
        }
      }
    }
    if (jacobians[2] != nullptr)
    {
      Eigen::Map<RowMajor> j(jacobians[2], rows, m_ * p_);
      j.setZero();
      for (Eigen::Index col = 0; col < n_; ++col)
      {
        for (Eigen::Index i = 0; i < m_; ++i)
        {
          for (Eigen::Index bb = 0; bb < p_; ++bb)
          {
            j(row_22 + i + m_ * col, i + m_ * bb) = -weights_.w22 * l(bb, col);
          }
        }
      }
      for (Eigen::Index q = 0; q < m_ * p_; ++q)
      {
        j(row_k + q, q) = weights_.k_regularisation;
      }
    }
    if (jacobians[3] != nullptr)
    {
      Eigen::Map<RowMajor> j(jacobians[3], rows, m_ * r_);
      j.setZero();
      for (Eigen::Index col = 0; col < n_; ++col)
      {
        for (Eigen::Index i = 0; i < m_; ++i)
        {
          for (Eigen::Index kk = 0; kk < r_; ++kk)
          {
            j(row_22 + i + m_ * col, i + m_ * kk) = -weights_.w22 * c(kk, col);
          }
        }
      }
    }
    return true;
  }

private:
  const RobotProblem& problem_;
  const Matrix& e_;
  const Matrix& p_perp_;
  Weights weights_;
  Eigen::Index n_ = 0, r_ = 0, m_ = 0, m_rest_ = 0, p_ = 0;
};

struct Parameters
{
  Matrix l, g, k, w;
};

/// Wall-clock budget for one synthesizeApproximate call, shared by its starts and phases (dense LM on a few
/// hundred unknowns costs ~0.1-1 s per iteration on this hardware, so unbounded runs could stall a design).
constexpr double APPROXIMATE_TIME_BUDGET_S = 20.0;
/// Beyond this many unknowns the dense Jacobian is impractical; the exact methods are the tools there.
constexpr Eigen::Index APPROXIMATE_MAX_UNKNOWNS = 1000;

double solve(const RobotProblem& problem, const Matrix& e, const Matrix& p_perp, const Weights& weights,
             double time_limit_s, Parameters* x)
{
  ceres::Problem ceres_problem;
  ceres_problem.AddResidualBlock(new BilinearObserverCost(problem, e, p_perp, weights), nullptr, x->l.data(),
                                 x->g.data(), x->k.data(), x->w.data());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.max_solver_time_in_seconds = time_limit_s;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);
  return summary.final_cost;
}
}  // namespace

ObserverResult synthesizeApproximate(const RobotProblem& problem, const Matrix& e, int random_starts, unsigned seed)
{
  ObserverResult result;
  result.method = "approximate";
  std::string error = validateRobotProblem(problem);
  const Eigen::Index n = problem.A.rows(), r = problem.C.rows(), p = e.rows();
  if (error.empty() && (p == 0 || e.cols() != p || !e.allFinite()))
  {
    error = "E must be a finite p x p matrix with p >= 1";
  }
  if (error.empty() && r == 0)
  {
    error = "robot measures nothing (C has no rows)";
  }
  if (error.empty() && (random_starts < 1 || random_starts > 1000))
  {
    error = "random_starts must lie in [1, 1000]";
  }
  const Eigen::Index unknowns = p * n + p * r + problem.F_i.rows() * (p + r);
  if (error.empty() && unknowns > APPROXIMATE_MAX_UNKNOWNS)
  {
    error = "too large for the dense bilinear solver (" + std::to_string(unknowns) + " unknowns, limit " +
            std::to_string(APPROXIMATE_MAX_UNKNOWNS) + "); use the exact methods";
  }
  if (error.empty())
  {
    const ComplexVector poles = sortedEigenvalues(e);
    if (poles.size() != p || !(poles.real().maxCoeff() < 0.0))
    {
      error = "E is not Hurwitz";
    }
  }
  if (!error.empty())
  {
    result.message = "approximate synthesis: " + error;
    return result;
  }
  const Matrix c_pinv = pseudoInverse(problem.C);
  const Matrix p_perp = Matrix::Identity(n, n) - c_pinv * problem.C;
  std::mt19937 generator(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double best_cost = std::numeric_limits<double>::infinity();
  Parameters best;
  for (int start = 0; start < random_starts; ++start)
  {
    Parameters x;
    x.l.resize(p, n);
    for (Eigen::Index k = 0; k < x.l.size(); ++k)
    {
      x.l.data()[k] = normal(generator);
    }
    const double perp_norm = (x.l * p_perp).norm();
    if (perp_norm > 1e-12)
    {
      x.l *= std::sqrt(static_cast<double>(p)) / perp_norm;  // start on the gauge
    }
    x.g = (x.l * problem.A - e * x.l) * c_pinv;
    Matrix stacked(p + r, n);
    stacked << x.l, problem.C;
    const Matrix kw = problem.F_i * pseudoInverse(stacked);
    x.k = kw.leftCols(p);
    x.w = kw.rightCols(r);
    Weights weights;
    const double time_per_phase = APPROXIMATE_TIME_BUDGET_S / (2.0 * random_starts);
    solve(problem, e, p_perp, weights, time_per_phase, &x);
    // Polish: no Tikhonov bias, and (20), (21) weighted by ||K|| since the error enters u_i through K.
    weights.k_regularisation = 0.0;
    weights.w20 = weights.w21 = std::max(1.0, x.k.norm());
    const double cost = solve(problem, e, p_perp, weights, time_per_phase, &x) / (weights.w20 * weights.w20);
    if (x.l.allFinite() && x.g.allFinite() && x.k.allFinite() && x.w.allFinite() && cost < best_cost)
    {
      best_cost = cost;
      best = x;
    }
  }
  if (!std::isfinite(best_cost))
  {
    result.message = "approximate synthesis: every start diverged";
    return result;
  }
  FunctionalObserver& observer = result.observer;
  observer.order = static_cast<int>(p);
  observer.E = e;
  observer.L = best.l;
  observer.G = best.g;
  observer.K = best.k;
  observer.W = best.w;
  result.residuals = observerResiduals(problem, observer);
  result.exact = residualsAreExact(problem, observer, result.residuals);
  result.ok = true;
  std::ostringstream note;
  note << (result.exact ? "exact" : "approximate, not exact") << " after " << random_starts
       << " start(s): residuals (20) " << result.residuals.residual_20 << ", (21) " << result.residuals.residual_21
       << ", (22) " << result.residuals.residual_22 << ", ||K|| " << observer.K.norm()
       << "; check the closed-loop spectrum before use";
  result.message = "approximate synthesis: " + note.str();
  return result;
}

}  // namespace observer_design
