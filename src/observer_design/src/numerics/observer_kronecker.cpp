// Observer residuals (20)-(22), problem validation, and the Kronecker-form linear synthesis with E, K fixed.
#include "numerics_internal.h"

#include <cmath>
#include <limits>

namespace observer_design
{
namespace
{
std::string sizeText(const Matrix& m)
{
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

/// Empty if the observer's matrices fit the problem, else the reason.
std::string observerSizeError(const RobotProblem& problem, const FunctionalObserver& observer)
{
  const Eigen::Index n = problem.A.rows(), p = observer.order, r = problem.C.rows(), m = problem.B_own.cols();
  if (p < 0)
  {
    return "negative observer order";
  }
  const bool ok = observer.E.rows() == p && observer.E.cols() == p && observer.L.rows() == p &&
                  observer.L.cols() == n && observer.G.rows() == p && observer.G.cols() == r &&
                  observer.K.rows() == m && observer.K.cols() == p && observer.W.rows() == m && observer.W.cols() == r;
  if (!ok)
  {
    return "observer of order " + std::to_string(p) + " needs E " + std::to_string(p) + "x" + std::to_string(p) +
           ", L " + std::to_string(p) + "x" + std::to_string(n) + ", G " + std::to_string(p) + "x" + std::to_string(r) +
           ", K " + std::to_string(m) + "x" + std::to_string(p) + ", W " + std::to_string(m) + "x" + std::to_string(r) +
           "; got E " + sizeText(observer.E) + ", L " + sizeText(observer.L) + ", G " + sizeText(observer.G) + ", K " +
           sizeText(observer.K) + ", W " + sizeText(observer.W);
  }
  return "";
}
}  // namespace

std::string validateRobotProblem(const RobotProblem& problem)
{
  const Eigen::Index n = problem.A.rows();
  if (n == 0 || problem.A.cols() != n)
  {
    return "A must be square and non-empty, got " + sizeText(problem.A);
  }
  if (problem.B_own.rows() != n || problem.B_own.cols() == 0)
  {
    return "B_own must be " + std::to_string(n) + " x m_i with m_i >= 1, got " + sizeText(problem.B_own);
  }
  if (problem.B_rest.rows() != n && problem.B_rest.size() != 0)
  {
    return "B_rest must have " + std::to_string(n) + " rows, got " + sizeText(problem.B_rest);
  }
  if (problem.C.cols() != n)
  {
    return "C must have " + std::to_string(n) + " columns, got " + sizeText(problem.C);
  }
  if (problem.F_i.rows() != problem.B_own.cols() || problem.F_i.cols() != n)
  {
    return "F_i must be " + std::to_string(problem.B_own.cols()) + "x" + std::to_string(n) + ", got " +
           sizeText(problem.F_i);
  }
  if (!problem.A.allFinite() || !problem.B_own.allFinite() || !problem.B_rest.allFinite() || !problem.C.allFinite() ||
      !problem.F_i.allFinite())
  {
    return "A, B_own, B_rest, C or F_i contains NaN or Inf";
  }
  return "";
}

ObserverResiduals observerResiduals(const RobotProblem& problem, const FunctionalObserver& observer)
{
  ObserverResiduals out;
  if (!validateRobotProblem(problem).empty() || !observerSizeError(problem, observer).empty())
  {
    out.residual_20 = out.residual_21 = out.residual_22 = std::numeric_limits<double>::infinity();
    return out;
  }
  const Matrix& l = observer.L;
  out.residual_20 = (observer.G * problem.C - l * problem.A + observer.E * l).norm();
  out.residual_21 = problem.B_rest.cols() == 0 ? 0.0 : (l * problem.B_rest).norm();
  out.residual_22 = (problem.F_i - observer.K * l - observer.W * problem.C).norm();
  // NaN in the observer must not read as "small"
  if (std::isnan(out.residual_20) || std::isnan(out.residual_21) || std::isnan(out.residual_22))
  {
    out.residual_20 = out.residual_21 = out.residual_22 = std::numeric_limits<double>::infinity();
  }
  return out;
}

bool residualsAreExact(const RobotProblem& problem, const FunctionalObserver& observer,
                       const ObserverResiduals& residuals, double relative_tolerance)
{
  if (!validateRobotProblem(problem).empty() || !observerSizeError(problem, observer).empty())
  {
    return false;
  }
  const double l = observer.L.norm();
  const double scale_20 = l * (problem.A.norm() + observer.E.norm()) + observer.G.norm() * problem.C.norm();
  const double scale_21 = l * problem.B_rest.norm();
  const double scale_22 = problem.F_i.norm() + observer.K.norm() * l + observer.W.norm() * problem.C.norm();
  return residuals.residual_20 <= relative_tolerance * (1.0 + scale_20) &&
         residuals.residual_21 <= relative_tolerance * (1.0 + scale_21) &&
         residuals.residual_22 <= relative_tolerance * (1.0 + scale_22);
}

ObserverResult synthesizeKronecker(const RobotProblem& problem, const Matrix& e, const Matrix& k,
                                   double relative_tolerance)
{
  ObserverResult result;
  result.method = "kronecker";
  std::string error = validateRobotProblem(problem);
  const Eigen::Index n = problem.A.rows(), r = problem.C.rows(), m_i = problem.B_own.cols(),
                     m_rest = problem.B_rest.cols(), p = e.rows();
  if (error.empty() && (p == 0 || e.cols() != p || k.rows() != m_i || k.cols() != p))
  {
    error = "E must be p x p with p >= 1 and K " + std::to_string(m_i) + " x p, got E " + sizeText(e) + ", K " +
            sizeText(k);
  }
  if (error.empty() && (!e.allFinite() || !k.allFinite()))
  {
    error = "E or K contains NaN or Inf";
  }
  if (error.empty())
  {
    const ComplexVector e_poles = sortedEigenvalues(e);
    if (e_poles.size() != p || !(e_poles.real().maxCoeff() < 0.0))
    {
      error = "E is not Hurwitz (max Re eig " + std::to_string(e_poles.real().maxCoeff()) + ")";
    }
  }
  if (!error.empty())
  {
    result.message = "Kronecker synthesis: " + error;
    return result;
  }
  // Unknowns x = [vec L (p n); vec G (p r); vec W (m_i r)], column-major vec: vec(X Y Z) = (Z' kron X) vec Y.
  const Eigen::Index rows = p * n + p * m_rest + m_i * n;
  const Eigen::Index cols = p * n + p * r + m_i * r;
  const Matrix i_n = Matrix::Identity(n, n), i_p = Matrix::Identity(p, p), i_m = Matrix::Identity(m_i, m_i);
  Matrix m = Matrix::Zero(rows, cols);
  Vector f = Vector::Zero(rows);
  // (20) E L - L A + G C = 0
  m.block(0, 0, p * n, p * n) = internal::kron(i_n, e) - internal::kron(problem.A.transpose(), i_p);
  if (r > 0)
  {
    m.block(0, p * n, p * n, p * r) = internal::kron(problem.C.transpose(), i_p);
  }
  // (21) L B_rest = 0
  if (m_rest > 0)
  {
    m.block(p * n, 0, p * m_rest, p * n) = internal::kron(problem.B_rest.transpose(), i_p);
  }
  // (22) K L + W C = F_i
  const Eigen::Index row_22 = p * n + p * m_rest;
  m.block(row_22, 0, m_i * n, p * n) = internal::kron(i_n, k);
  if (r > 0)
  {
    m.block(row_22, p * n + p * r, m_i * n, m_i * r) = internal::kron(problem.C.transpose(), i_m);
  }
  f.tail(m_i * n) = Eigen::Map<const Vector>(problem.F_i.data(), m_i * n);

  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(m);
  cod.setThreshold(relative_tolerance);
  Matrix augmented(rows, cols + 1);
  augmented << m, f;
  Eigen::ColPivHouseholderQR<Matrix> augmented_qr(augmented);
  augmented_qr.setThreshold(relative_tolerance);
  const Vector x = cod.solve(f);
  const double residual = (m * x - f).norm();
  const long rank_m = static_cast<long>(cod.rank()), rank_augmented = static_cast<long>(augmented_qr.rank());
  std::ostringstream note;
  note << "rank M = " << rank_m << ", rank [M f] = " << rank_augmented << ", least-squares residual " << residual;
  if (!(residual <= DEFAULT_EXACT_TOLERANCE * (1.0 + problem.F_i.norm())))
  {
    result.message =
        "Kronecker synthesis: the linear system (20)-(22) with this E and K is inconsistent (" + note.str() + ")";
    return result;
  }
  FunctionalObserver& observer = result.observer;
  observer.order = static_cast<int>(p);
  observer.E = e;
  observer.K = k;
  observer.L = Eigen::Map<const Matrix>(x.data(), p, n);
  observer.G = Eigen::Map<const Matrix>(x.data() + p * n, p, r);
  observer.W = Eigen::Map<const Matrix>(x.data() + p * n + p * r, m_i, r);
  result.residuals = observerResiduals(problem, observer);
  result.exact = residualsAreExact(problem, observer, result.residuals);
  result.ok = result.exact;
  result.message = "Kronecker synthesis: " + note.str();
  if (observer.L.norm() <= relative_tolerance * (1.0 + problem.F_i.norm()))
  {
    result.message += "; L = 0 (F_i is a function of the measurements alone, the observer states are unused)";
  }
  if (!result.exact)
  {
    result.message += "; residuals of the minimum-norm solution are not small enough to call it exact";
  }
  return result;
}

}  // namespace observer_design
