// Exact minimal-order functional observers, pole by pole (docs/observer_design.md: (20)-(22), minimal order).
//
// Every row [l, -g] of an exact observer at pole lambda lies in the left null space of the Rosenbrock matrix
// [[A - lambda I, B_rest], [C, 0]]. With Q2 an orthonormal basis of ker C and W one of the left null space of
// B_rest, such rows are exactly l = w W' with w (T - lambda S) = 0, T = W' A Q2, S = W' Q2 (then g follows from
// l (A - lambda I) = g C). Removing the common left kernel of [T S] leaves a small pencil T~ - lambda S~ whose
// left null vectors are all "useful" (l Q2 != 0) and whose finite eigenvalues are the invariant zeros that
// carry such rows. The work per robot is then on matrices of size dim ker C, not n + r.
#include "numerics_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace observer_design
{
namespace
{
using internal::ComplexMatrix;
using internal::formatComplexList;
using Complex = std::complex<double>;

/// One candidate observer pole (a complex value stands for the conjugate pair) and its admissible rows.
struct Candidate
{
  Complex pole;
  bool invariant_zero = false;
  ComplexMatrix rows;      ///< d x rho in reduced coordinates, projections (rows S~) orthonormal
  Matrix projection_rows;  ///< real rows for the least squares: d x c (real pole) or 2d x c ([Re; Im])
};

/// The robot's problem reduced to ker C coordinates.
struct ReducedProblem
{
  Matrix w;         ///< n x nw, orthonormal basis of the left null space of B_rest
  Matrix vr;        ///< nw x rho: l = w (vr w~')
  Matrix t, s;      ///< rho x c
  Matrix f_kernel;  ///< F_i Q2, m_i x c
  Matrix c_pinv;    ///< n x r
};

bool isReal(const Complex& value)
{
  return value.imag() == 0.0;
}

/// Orthonormal basis (rows) of the left null space of m, by column-pivoting QR: m P = Q R, and the rows of
/// Q' beyond the numerical rank (pivots <= absolute_threshold) annihilate m.
template <typename MatrixType>
MatrixType leftNullRowsByQr(const MatrixType& m, double absolute_threshold)
{
  const Eigen::Index rows = m.rows();
  Eigen::ColPivHouseholderQR<MatrixType> qr(m);
  const double max_pivot = qr.maxPivot();
  Eigen::Index rank = 0;
  if (max_pivot > absolute_threshold)
  {
    qr.setThreshold(absolute_threshold / max_pivot);
    rank = qr.rank();
  }
  const MatrixType q = qr.householderQ();
  return q.rightCols(rows - rank).adjoint();
}

/// Admissible rows at one pole: an orthonormal basis of the left null space of T~ - lambda S~ (every such
/// row is useful, see the file comment) and its projections onto ker C (rows of S~).
Candidate admissibleRows(const ReducedProblem& reduced, Complex pole, bool invariant_zero, double tolerance)
{
  Candidate out;
  out.pole = pole;
  out.invariant_zero = invariant_zero;
  const double scale = reduced.t.norm() + std::abs(pole) * reduced.s.norm();
  const double null_threshold = tolerance * std::max(scale, 1e-300);
  if (isReal(pole))
  {
    // Real pole: a real null space keeps L real.
    const Matrix null_rows = leftNullRowsByQr<Matrix>(reduced.t - pole.real() * reduced.s, null_threshold);
    out.rows = null_rows.cast<Complex>();
    out.projection_rows = null_rows * reduced.s;
    return out;
  }
  const ComplexMatrix null_rows =
      leftNullRowsByQr<ComplexMatrix>(reduced.t.cast<Complex>() - pole * reduced.s.cast<Complex>(), null_threshold);
  out.rows = null_rows;
  const ComplexMatrix projections = null_rows * reduced.s.cast<Complex>();
  out.projection_rows.resize(2 * projections.rows(), reduced.t.cols());
  out.projection_rows << projections.real(), projections.imag();
  return out;
}

/// Least squares M R = F_kernel over the stacked projection rows of the chosen candidates.
struct LeastSquares
{
  Matrix m;  ///< m_i x (total rows)
  double residual = std::numeric_limits<double>::infinity();
};

LeastSquares solveOnCandidates(const ReducedProblem& reduced, const std::vector<Candidate>& candidates,
                               const std::vector<int>& chosen)
{
  Eigen::Index total = 0;
  for (int k : chosen)
  {
    total += candidates[k].projection_rows.rows();
  }
  LeastSquares out;
  const Eigen::Index c = reduced.f_kernel.cols();
  if (total == 0)
  {
    out.m = Matrix(reduced.f_kernel.rows(), 0);
    out.residual = reduced.f_kernel.norm();
    return out;
  }
  Matrix stacked(total, c);
  Eigen::Index row = 0;
  for (int k : chosen)
  {
    stacked.middleRows(row, candidates[k].projection_rows.rows()) = candidates[k].projection_rows;
    row += candidates[k].projection_rows.rows();
  }
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(stacked.transpose());
  cod.setThreshold(1e-10);
  out.m = cod.solve(reduced.f_kernel.transpose()).transpose();
  out.residual = (out.m * stacked - reduced.f_kernel).norm();
  return out;
}

/// Builds the real observer from the chosen candidates and their least-squares blocks (SVD compression).
FunctionalObserver buildObserver(const RobotProblem& problem, const ReducedProblem& reduced,
                                 const std::vector<Candidate>& candidates, const std::vector<int>& chosen,
                                 const Matrix& m, double tolerance, std::vector<Complex>* poles_used)
{
  const Eigen::Index n = problem.A.rows(), m_i = problem.F_i.rows();
  std::vector<Vector> l_rows;
  std::vector<Vector> k_columns;
  std::vector<std::pair<Complex, int>> blocks;  // pole, size (1 or 2)
  const double threshold = tolerance * std::max(1.0, m.norm());
  Eigen::Index column = 0;
  for (int index : chosen)
  {
    const Candidate& candidate = candidates[index];
    const Eigen::Index width = candidate.projection_rows.rows();
    const Matrix block = m.middleCols(column, width);
    column += width;
    if (isReal(candidate.pole))
    {
      Eigen::BDCSVD<Matrix> svd(block, Eigen::ComputeThinU | Eigen::ComputeThinV);
      const Matrix rows = candidate.rows.real();
      for (Eigen::Index k = 0; k < svd.singularValues().size() && svd.singularValues()(k) > threshold; ++k)
      {
        const Vector reduced_row = rows.transpose() * svd.matrixV().col(k);
        l_rows.push_back(reduced.w * (reduced.vr * reduced_row));
        k_columns.push_back(svd.singularValues()(k) * svd.matrixU().col(k));
        blocks.push_back({candidate.pole, 1});
        poles_used->push_back(candidate.pole);
      }
    }
    else
    {
      const Eigen::Index d = width / 2;
      const ComplexMatrix m_complex = block.leftCols(d).cast<Complex>() - Complex(0.0, 1.0) * block.rightCols(d);
      Eigen::BDCSVD<ComplexMatrix> svd(m_complex, Eigen::ComputeThinU | Eigen::ComputeThinV);
      for (Eigen::Index k = 0; k < svd.singularValues().size() && svd.singularValues()(k) > threshold; ++k)
      {
        // complex row V_k^H rows, gain U_k sigma_k; real realisation (Re l, Im l) with gains (Re K, -Im K)
        const Eigen::VectorXcd reduced_row = candidate.rows.transpose() * svd.matrixV().col(k).conjugate();
        const Eigen::VectorXcd gain = svd.singularValues()(k) * svd.matrixU().col(k);
        l_rows.push_back(reduced.w * (reduced.vr * reduced_row.real()));
        l_rows.push_back(reduced.w * (reduced.vr * reduced_row.imag()));
        k_columns.push_back(gain.real());
        k_columns.push_back(-gain.imag());
        blocks.push_back({candidate.pole, 2});
        poles_used->push_back(candidate.pole);
        poles_used->push_back(std::conj(candidate.pole));
      }
    }
  }
  FunctionalObserver observer;
  const Eigen::Index p = static_cast<Eigen::Index>(l_rows.size());
  observer.order = static_cast<int>(p);
  observer.E = Matrix::Zero(p, p);
  observer.L.resize(p, n);
  observer.K.resize(m_i, p);
  for (Eigen::Index k = 0; k < p; ++k)
  {
    observer.L.row(k) = l_rows[static_cast<size_t>(k)].transpose();
    observer.K.col(k) = k_columns[static_cast<size_t>(k)];
  }
  Eigen::Index at = 0;
  for (const auto& block : blocks)
  {
    if (block.second == 1)
    {
      observer.E(at, at) = block.first.real();
    }
    else
    {
      const double sigma = block.first.real(), omega = block.first.imag();
      observer.E.block(at, at, 2, 2) << sigma, -omega, omega, sigma;
    }
    at += block.second;
  }
  observer.W = (problem.F_i - observer.K * observer.L) * reduced.c_pinv;
  observer.G = (observer.L * problem.A - observer.E * observer.L) * reduced.c_pinv;
  return observer;
}

/// Finite eigenvalues of the pencil T~ - lambda S~ at which its rank drops below the normal rank, clustered.
/// Rank by column-pivoting QR (relative to the largest pivot): cheap, and enough where the gap is clear.
int qrRank(const Matrix& m, double tolerance)
{
  if (m.size() == 0 || m.norm() == 0.0)
  {
    return 0;
  }
  Eigen::ColPivHouseholderQR<Matrix> qr(m);
  qr.setThreshold(tolerance);
  return static_cast<int>(qr.rank());
}

/// Orthonormal matrix (rows x cols) from a seeded Gaussian draw: the same result on every run.
Matrix randomOrthonormal(Eigen::Index rows, Eigen::Index cols, std::mt19937* generator)
{
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix random(rows, cols);
  for (Eigen::Index k = 0; k < random.size(); ++k)
  {
    random.data()[k] = normal(*generator);
  }
  return Eigen::HouseholderQR<Matrix>(random).householderQ() * Matrix::Identity(rows, cols);
}

/// Finite eigenvalues of the pencil T~ - lambda S~ at which its rank drops below the normal rank, clustered.
std::vector<internal::EigenCluster> pencilZeros(const ReducedProblem& reduced, double tolerance, int* normal_rank)
{
  const Eigen::Index rho = reduced.t.rows(), c = reduced.t.cols();
  const double ratio = (reduced.t.norm() + 1e-300) / (reduced.s.norm() + 1e-300);
  std::vector<internal::EigenCluster> out;
  ComplexVector values;
  bool regular_square = false;
  if (rho == c && rho > 0)
  {
    // A square pencil with a well-conditioned S~ is regular of normal rank rho (det(T~ - lambda S~) has the
    // leading coefficient det S~ != 0), and it is the standard problem S~^-1 T~ (LAPACK's QR is several times
    // faster than QZ). No rank tests at sample points are needed then.
    Eigen::ColPivHouseholderQR<Matrix> s_qr(reduced.s);
    const Vector pivots = s_qr.matrixQR().diagonal().cwiseAbs();
    if (pivots.minCoeff() > 1e-3 * pivots.maxCoeff())
    {
      *normal_rank = static_cast<int>(rho);
      regular_square = true;
      values = sortedEigenvalues(s_qr.solve(reduced.t));
    }
  }
  if (!regular_square)
  {
    // Normal rank at two fixed, unremarkable real points (hitting a zero exactly has probability zero).
    *normal_rank = std::max(qrRank(reduced.t - 0.7316931 * ratio * reduced.s, tolerance),
                            qrRank(reduced.t + 1.3713559 * ratio * reduced.s, tolerance));
  }
  const Eigen::Index nu = *normal_rank;
  if (nu == 0)
  {
    return out;
  }
  regular_square = regular_square || (rho == nu && c == nu);
  if (values.size() == 0)
  {
    Matrix t_square = reduced.t, s_square = reduced.s;
    if (!regular_square)
    {
      // A random orthonormal square-down keeps the finite zeros (plus spurious ones, filtered below).
      std::mt19937 generator(20240521);
      const Matrix z1 = randomOrthonormal(rho, nu, &generator), z2 = randomOrthonormal(c, nu, &generator);
      t_square = z1.transpose() * reduced.t * z2;
      s_square = z1.transpose() * reduced.s * z2;
    }
    Eigen::GeneralizedEigenSolver<Matrix> solver(t_square, s_square, false);
    if (solver.info() != Eigen::Success)
    {
      return out;
    }
    const ComplexVector alphas = solver.alphas();
    const Vector betas = solver.betas();
    std::vector<Complex> finite;
    const double infinite_threshold = 1e-10 * (1.0 + s_square.norm());
    for (Eigen::Index k = 0; k < alphas.size(); ++k)
    {
      if (std::abs(betas(k)) > infinite_threshold)
      {
        const Complex value = alphas(k) / betas(k);
        if (std::abs(value) < 1e8 * (1.0 + ratio))
        {
          finite.push_back(value);
        }
      }
    }
    values.resize(static_cast<Eigen::Index>(finite.size()));
    for (size_t k = 0; k < finite.size(); ++k)
    {
      values(static_cast<Eigen::Index>(k)) = finite[k];
    }
  }
  double magnitude = 1.0;
  for (Eigen::Index k = 0; k < values.size(); ++k)
  {
    magnitude = std::max(magnitude, std::abs(values(k)));
  }
  for (const internal::EigenCluster& cluster : internal::clusterEigenvalues(values, 1e-6 * magnitude))
  {
    if (regular_square)
    {
      out.push_back(cluster);  // every finite eigenvalue of a regular square pencil drops its rank
      continue;
    }
    // Verify the rank drop (the square-down may add spurious values).
    const double scale = reduced.t.norm() + std::abs(cluster.value) * reduced.s.norm();
    int rank = 0;
    if (isReal(cluster.value))
    {
      Eigen::BDCSVD<Matrix> svd(reduced.t - cluster.value.real() * reduced.s);
      for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
      {
        rank += svd.singularValues()(k) > 1e-7 * scale ? 1 : 0;
      }
    }
    else
    {
      Eigen::BDCSVD<ComplexMatrix> svd(reduced.t.cast<Complex>() - cluster.value * reduced.s.cast<Complex>());
      for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
      {
        rank += svd.singularValues()(k) > 1e-7 * scale ? 1 : 0;
      }
    }
    if (rank < nu)
    {
      out.push_back(cluster);
    }
  }
  return out;
}

ObserverResult failure(const std::string& message)
{
  ObserverResult result;
  result.method = "polewise";
  result.message = "polewise synthesis: " + message;
  return result;
}

/// The synthesis once W (orthonormal basis of the left null space of B_rest) and W' A are known.
ObserverResult polewiseWithNullBasis(const RobotProblem& problem, const Matrix& w, const Matrix& wt_a,
                                     const std::vector<Complex>& extra_poles, double tolerance)
{
  const Eigen::Index n = problem.A.rows();
  ReducedProblem reduced;
  std::vector<int> selected, others;
  Matrix t, s;
  if (internal::isSelectionMatrix(problem.C, &selected, &others))
  {
    // C picks coordinates: ker C is spanned by the other unit vectors and C^+ = C'.
    const Eigen::Index c = static_cast<Eigen::Index>(others.size());
    t.resize(w.cols(), c);
    s.resize(w.cols(), c);
    reduced.f_kernel.resize(problem.F_i.rows(), c);
    for (Eigen::Index k = 0; k < c; ++k)
    {
      t.col(k) = wt_a.col(others[k]);
      s.col(k) = w.row(others[k]).transpose();
      reduced.f_kernel.col(k) = problem.F_i.col(others[k]);
    }
    reduced.c_pinv = problem.C.transpose();
  }
  else
  {
    Eigen::BDCSVD<Matrix> svd(problem.C, Eigen::ComputeFullV);
    const int rank = rankFromSingularValues(svd.singularValues(), tolerance);
    const Matrix q2 = svd.matrixV().rightCols(n - rank);
    t = wt_a * q2;
    s = w.transpose() * q2;
    reduced.f_kernel = problem.F_i * q2;
    reduced.c_pinv = pseudoInverse(problem.C, tolerance);
  }
  const double f_threshold = DEFAULT_EXACT_TOLERANCE * (1.0 + problem.F_i.norm());

  ObserverResult result;
  result.method = "polewise";
  if (reduced.f_kernel.norm() <= f_threshold)
  {
    // F_i is a function of the measurements: u_i = W y_i, no observer state.
    result.observer.order = 0;
    result.observer.E = Matrix(0, 0);
    result.observer.L = Matrix(0, n);
    result.observer.G = Matrix(0, problem.C.rows());
    result.observer.K = Matrix(problem.F_i.rows(), 0);
    result.observer.W = problem.F_i * reduced.c_pinv;
    result.residuals = observerResiduals(problem, result.observer);
    result.exact = residualsAreExact(problem, result.observer, result.residuals);
    result.ok = result.exact;
    result.message = result.ok ? "order 0: F_i lies in rowspace(C_i), u_i = W y_i" :
                                 "order 0 expected, but the residual of F_i = W C_i is too large";
    return result;
  }
  if (w.cols() == 0)
  {
    return failure("B_rest has full row rank, so no observer row can satisfy L B_rest = 0");
  }
  // Remove the common left kernel of [T S] (rows useless at every pole).
  Matrix ts(t.rows(), 2 * t.cols());
  ts << t, s;
  Eigen::ColPivHouseholderQR<Matrix> ts_qr(ts);
  ts_qr.setThreshold(tolerance);
  const Eigen::Index rho = ts_qr.rank();
  if (rho == 0)
  {
    return failure("no admissible observer row has a component outside rowspace(C_i)");
  }
  const Matrix vr = ts_qr.householderQ() * Matrix::Identity(ts.rows(), rho);
  reduced.t = vr.transpose() * t;
  reduced.s = vr.transpose() * s;
  reduced.w = w;
  reduced.vr = vr;

  int normal_rank = 0;
  const std::vector<internal::EigenCluster> zeros = pencilZeros(reduced, tolerance, &normal_rank);
  const bool rows_at_every_pole = normal_rank < rho;
  std::vector<Complex> stable_zeros, unstable_zeros;
  for (const internal::EigenCluster& zero : zeros)
  {
    if (zero.value.imag() < 0.0)
    {
      continue;  // represented by its conjugate
    }
    const bool stable = zero.value.real() < -1e-9 * (1.0 + std::abs(zero.value));
    (stable ? stable_zeros : unstable_zeros).push_back(zero.value);
  }
  std::sort(stable_zeros.begin(), stable_zeros.end(),
            [](const Complex& x, const Complex& y) { return x.real() < y.real(); });

  std::vector<Candidate> candidates;
  candidates.reserve(stable_zeros.size() + extra_poles.size());
  for (const Complex& zero : stable_zeros)
  {
    candidates.push_back(admissibleRows(reduced, zero, true, tolerance));
  }
  for (const Complex& raw : extra_poles)
  {
    if (!std::isfinite(raw.real()) || !std::isfinite(raw.imag()))
    {
      return failure("an extra pole is NaN or Inf");
    }
    if (!(raw.real() < 0.0))
    {
      return failure("extra pole " + internal::formatComplex(raw) + " is not stable");
    }
    const Complex pole(raw.real(), std::abs(raw.imag()) <= 1e-12 * (1.0 + std::abs(raw)) ? 0.0 : std::abs(raw.imag()));
    bool duplicate = false;
    for (const Candidate& candidate : candidates)
    {
      duplicate = duplicate || std::abs(candidate.pole - pole) <= 1e-6 * (1.0 + std::abs(pole));
    }
    if (!duplicate)
    {
      candidates.push_back(admissibleRows(reduced, pole, false, tolerance));
    }
  }

  // Smallest prefix of the candidates that reproduces F_i, then drop candidates it does not need.
  std::vector<int> chosen;
  bool feasible = false;
  LeastSquares solution;
  for (int k = 0; k < static_cast<int>(candidates.size()) && !feasible; ++k)
  {
    if (candidates[k].projection_rows.rows() == 0)
    {
      continue;
    }
    chosen.push_back(k);
    solution = solveOnCandidates(reduced, candidates, chosen);
    feasible = solution.residual <= f_threshold;
  }
  if (feasible)
  {
    for (int position = static_cast<int>(chosen.size()) - 1; position >= 0 && chosen.size() > 1; --position)
    {
      std::vector<int> fewer;
      for (size_t k = 0; k < chosen.size(); ++k)
      {
        if (static_cast<int>(k) != position)
        {
          fewer.push_back(chosen[k]);
        }
      }
      const LeastSquares trial = solveOnCandidates(reduced, candidates, fewer);
      if (trial.residual <= f_threshold)
      {
        chosen.swap(fewer);
        solution = trial;
      }
    }
  }
  std::vector<Complex> candidate_poles;
  candidate_poles.reserve(candidates.size());
  for (const Candidate& candidate : candidates)
  {
    candidate_poles.push_back(candidate.pole);
  }
  if (!feasible)
  {
    const double stable_residual =
        solution.residual < std::numeric_limits<double>::infinity() ? solution.residual : reduced.f_kernel.norm();
    std::ostringstream out;
    // Would the unstable zeros have done it? Then they are the reason.
    std::vector<Candidate> with_unstable = candidates;
    std::vector<int> all;
    all.reserve(with_unstable.size());
    for (int k = 0; k < static_cast<int>(with_unstable.size()); ++k)
    {
      all.push_back(k);
    }
    for (const Complex& zero : unstable_zeros)
    {
      with_unstable.push_back(admissibleRows(reduced, zero, true, tolerance));
      all.push_back(static_cast<int>(with_unstable.size()) - 1);
    }
    const LeastSquares unstable_solution = solveOnCandidates(reduced, with_unstable, all);
    if (!unstable_zeros.empty() && unstable_solution.residual <= f_threshold)
    {
      out << "no exact stable observer: the only admissible observer poles that realise F_i are invariant zeros "
             "of (A, B_rest, C_i) at "
          << formatComplexList(unstable_zeros) << ", which are unstable";
    }
    else
    {
      out << "no exact observer: F_i's part outside rowspace(C_i) is not spanned by the admissible observer rows";
      if (!unstable_zeros.empty())
      {
        out << " (unstable invariant zeros with rows: " << formatComplexList(unstable_zeros) << ")";
      }
    }
    out << "; stable candidate poles " << formatComplexList(candidate_poles)
        << (rows_at_every_pole ? " (rows exist at every pole)" : "") << ", least-squares residual " << stable_residual
        << " (tolerance " << f_threshold << ")";
    return failure(out.str());
  }

  std::vector<Complex> poles_used;
  std::vector<Candidate> chosen_candidates;
  std::vector<int> renumbered;
  for (int k : chosen)
  {
    renumbered.push_back(static_cast<int>(chosen_candidates.size()));
    chosen_candidates.push_back(candidates[k]);
  }
  result.observer = buildObserver(problem, reduced, chosen_candidates, renumbered, solution.m, tolerance, &poles_used);
  result.residuals = observerResiduals(problem, result.observer);
  result.exact = residualsAreExact(problem, result.observer, result.residuals);
  result.ok = result.exact;
  std::ostringstream note;
  note << "order " << result.observer.order << ", observer poles " << formatComplexList(poles_used)
       << "; stable invariant zeros with admissible rows " << formatComplexList(stable_zeros);
  if (!unstable_zeros.empty())
  {
    note << ", unstable ones " << formatComplexList(unstable_zeros);
  }
  note << "; residuals (20) " << result.residuals.residual_20 << ", (21) " << result.residuals.residual_21 << ", (22) "
       << result.residuals.residual_22;
  result.message = (result.ok ? "" : "residual check failed: ") + note.str();
  return result;
}

std::string sizeText(const Matrix& m)
{
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}
}  // namespace

ObserverResult synthesizePolewise(const RobotProblem& problem, const std::vector<std::complex<double>>& extra_poles,
                                  double relative_tolerance)
{
  const std::string error = validateRobotProblem(problem);
  if (!error.empty())
  {
    return failure(error);
  }
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1e-2))
  {
    return failure("relative_tolerance must lie in (0, 0.01)");
  }
  const Eigen::Index n = problem.A.rows();
  Matrix w;
  if (problem.B_rest.cols() == 0)
  {
    w = Matrix::Identity(n, n);
  }
  else
  {
    Eigen::BDCSVD<Matrix> svd(problem.B_rest, Eigen::ComputeFullU);
    const int rank = rankFromSingularValues(svd.singularValues(), relative_tolerance);
    w = svd.matrixU().rightCols(n - rank);
  }
  return polewiseWithNullBasis(problem, w, w.transpose() * problem.A, extra_poles, relative_tolerance);
}

std::vector<ObserverResult> synthesizePolewiseAll(const Matrix& a, const std::vector<Matrix>& b,
                                                  const std::vector<Matrix>& c, const Matrix& f,
                                                  const std::vector<std::complex<double>>& extra_poles,
                                                  double relative_tolerance)
{
  const Eigen::Index n = a.rows();
  const size_t robots = b.size();
  if (robots == 0 || c.size() != robots)
  {
    return {failure("need as many C_i as B_i, and at least one robot")};
  }
  std::string error;
  Eigen::Index m = 0;
  std::vector<Eigen::Index> offsets;
  for (size_t i = 0; i < robots && error.empty(); ++i)
  {
    offsets.push_back(m);
    m += b[i].cols();
    if (b[i].rows() != n || b[i].cols() == 0 || c[i].cols() != n)
    {
      error = "robot " + std::to_string(i) + ": B_i " + sizeText(b[i]) + " or C_i " + sizeText(c[i]) +
              " does not fit A " + sizeText(a);
    }
    else if (!b[i].allFinite() || !c[i].allFinite())
    {
      error = "robot " + std::to_string(i) + ": B_i or C_i contains NaN or Inf";
    }
  }
  if (error.empty() && (n == 0 || a.cols() != n || !a.allFinite()))
  {
    error = "A must be square, non-empty and finite, got " + sizeText(a);
  }
  if (error.empty() && (f.rows() != m || f.cols() != n || !f.allFinite()))
  {
    error = "F must be " + std::to_string(m) + "x" + std::to_string(n) + " and finite, got " + sizeText(f);
  }
  if (error.empty() && !(relative_tolerance > 0.0 && relative_tolerance < 1e-2))
  {
    error = "relative_tolerance must lie in (0, 0.01)";
  }
  if (!error.empty())
  {
    return std::vector<ObserverResult>(robots == 0 ? 1 : robots, failure(error));
  }
  Matrix b_all(n, m);
  for (size_t i = 0; i < robots; ++i)
  {
    b_all.middleCols(offsets[i], b[i].cols()) = b[i];
  }
  // Shared: B = U1 S1 V1' (+ U2 = left null space of B, V2 = kernel of B). The left null space of robot i's
  // B_rest is U2 plus the directions l = y' E_J' V1 S1^-1 U1' where y (on robot i's inputs J) satisfies
  // y' V2(J, :) = 0: then l B is supported on J alone, so l B_rest = 0.
  Eigen::BDCSVD<Matrix> svd(b_all, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const int rank_b = rankFromSingularValues(svd.singularValues(), relative_tolerance);
  const Matrix u1 = svd.matrixU().leftCols(rank_b), u2 = svd.matrixU().rightCols(n - rank_b);
  const Matrix v1_scaled =
      svd.matrixV().leftCols(rank_b) * svd.singularValues().head(rank_b).cwiseInverse().asDiagonal();
  const Matrix v2 = svd.matrixV().rightCols(m - rank_b);
  const Matrix u2t_a = u2.transpose() * a;
  std::vector<ObserverResult> results;
  results.reserve(robots);
  for (size_t i = 0; i < robots; ++i)
  {
    const Eigen::Index m_i = b[i].cols();
    RobotProblem problem;
    problem.A = a;
    problem.B_own = b[i];
    problem.B_rest.resize(n, m - m_i);
    for (size_t j = 0, col = 0; j < robots; ++j)
    {
      if (j != i)
      {
        problem.B_rest.middleCols(static_cast<Eigen::Index>(col), b[j].cols()) = b[j];
        col += static_cast<size_t>(b[j].cols());
      }
    }
    problem.C = c[i];
    problem.F_i = f.middleRows(offsets[i], m_i);
    const Matrix y = v2.cols() == 0 ? Matrix(Matrix::Identity(m_i, m_i)) :
                                      internal::leftNullSpace(v2.middleRows(offsets[i], m_i), relative_tolerance);
    const Matrix extra_rows = y.transpose() * v1_scaled.middleRows(offsets[i], m_i) * u1.transpose();
    const Matrix extra_basis =
        internal::rangeBasis(extra_rows.transpose(), relative_tolerance * std::max(1e-300, extra_rows.norm()));
    Matrix w(n, u2.cols() + extra_basis.cols());
    w << u2, extra_basis;
    Matrix wt_a(w.cols(), n);
    wt_a << u2t_a, extra_basis.transpose() * a;
    results.push_back(polewiseWithNullBasis(problem, w, wt_a, extra_poles, relative_tolerance));
  }
  return results;
}

}  // namespace observer_design
