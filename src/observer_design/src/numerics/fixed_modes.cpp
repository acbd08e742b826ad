// Decentralised fixed modes: Anderson-Clements rank test over all partitions of the stations, or random
// block-diagonal static output feedback (Wang-Davison) when 2^N partitions are too many.
#include "numerics_internal.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace observer_design
{
namespace
{
using internal::ComplexMatrix;

/// Orthonormal complement of range(m) (columns), numerical rank via column-pivoting QR with a relative
/// threshold; also returns that rank.
Matrix complementOfRange(const Matrix& m, double relative_tolerance, int* rank)
{
  const Eigen::Index n = m.rows();
  if (m.cols() == 0 || m.norm() == 0.0)
  {
    *rank = 0;
    return Matrix::Identity(n, n);
  }
  Eigen::ColPivHouseholderQR<Matrix> qr(m);
  qr.setThreshold(relative_tolerance);
  *rank = static_cast<int>(qr.rank());
  const Matrix q = qr.householderQ();
  return q.rightCols(n - *rank);
}

/// Anderson-Clements: lambda is fixed iff rank [[A - lambda I, B_J], [C_Jc, 0]] < n for some subset J. With
/// X = A - lambda I this rank is rank(B_J) + rank(C_Jc) + rank(Ub' X Vc), Ub (Vc) spanning the complement of
/// range(B_J) (of rowspace(C_Jc)): three small decompositions instead of one large SVD per subset.
bool isFixedByRankTest(const Matrix& a, const std::vector<Matrix>& b, const std::vector<Matrix>& c,
                       std::complex<double> lambda, double relative_tolerance)
{
  const Eigen::Index n = a.rows();
  const int stations = static_cast<int>(b.size());
  const ComplexMatrix x = a.cast<std::complex<double>>() - lambda * ComplexMatrix::Identity(n, n);
  double scale = x.norm();
  for (int i = 0; i < stations; ++i)
  {
    scale = std::max({scale, b[i].norm(), c[i].norm()});
  }
  const double threshold = relative_tolerance * std::max(scale, 1e-300);
  const unsigned long subsets = 1UL << stations;
  for (unsigned long mask = 0; mask < subsets; ++mask)
  {
    Eigen::Index input_columns = 0, output_rows = 0;
    for (int i = 0; i < stations; ++i)
    {
      if (mask & (1UL << i))
      {
        input_columns += b[i].cols();
      }
      else
      {
        output_rows += c[i].rows();
      }
    }
    Matrix b_j(n, input_columns), c_jc_transposed(n, output_rows);
    for (int i = 0, col = 0, row = 0; i < stations; ++i)
    {
      if (mask & (1UL << i))
      {
        b_j.middleCols(col, b[i].cols()) = b[i];
        col += static_cast<int>(b[i].cols());
      }
      else
      {
        c_jc_transposed.middleCols(row, c[i].rows()) = c[i].transpose();
        row += static_cast<int>(c[i].rows());
      }
    }
    int rank_b = 0, rank_c = 0;
    const Matrix u_perp = complementOfRange(b_j, relative_tolerance, &rank_b);
    const Matrix v_perp = complementOfRange(c_jc_transposed, relative_tolerance, &rank_c);
    int rank = rank_b + rank_c;
    if (u_perp.cols() > 0 && v_perp.cols() > 0)
    {
      const ComplexMatrix core = u_perp.transpose().cast<std::complex<double>>() * x * v_perp;
      Eigen::BDCSVD<ComplexMatrix> svd(core);
      for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
      {
        rank += svd.singularValues()(k) > threshold ? 1 : 0;
      }
    }
    if (rank < n)
    {
      return true;
    }
  }
  return false;
}
}  // namespace

FixedModesResult computeDecentralizedFixedModes(const Matrix& a, const std::vector<Matrix>& b,
                                                const std::vector<Matrix>& c, int max_rank_test_stations, unsigned seed)
{
  FixedModesResult result;
  const Eigen::Index n = a.rows();
  if (n == 0 || a.cols() != n || b.empty() || b.size() != c.size())
  {
    result.message = "fixed modes: A must be square and non-empty, with as many B_i as C_i (at least one)";
    return result;
  }
  if (!a.allFinite())
  {
    result.message = "fixed modes: A contains NaN or Inf";
    return result;
  }
  for (size_t i = 0; i < b.size(); ++i)
  {
    if (b[i].rows() != n || c[i].cols() != n || !b[i].allFinite() || !c[i].allFinite())
    {
      result.message = "fixed modes: station " + std::to_string(i) + " has B_i with " + std::to_string(b[i].rows()) +
                       " rows / C_i with " + std::to_string(c[i].cols()) + " columns (need " + std::to_string(n) +
                       ") or non-finite entries";
      return result;
    }
  }
  const int stations = static_cast<int>(b.size());
  max_rank_test_stations = std::min(max_rank_test_stations, 20);  // 2^20 subsets is already a lot
  // Cluster A's eigenvalues: a Jordan block of size k spreads to about eps^(1/k); the cluster mean is exact to
  // rounding (trace invariance), which the rank test needs.
  const double a_scale = 1.0 + a.norm();
  const std::vector<internal::EigenCluster> clusters =
      internal::clusterEigenvalues(sortedEigenvalues(a), 1e-5 * a_scale);
  std::vector<std::complex<double>> fixed;
  if (stations <= max_rank_test_stations)
  {
    for (const internal::EigenCluster& cluster : clusters)
    {
      if (cluster.value.imag() < 0.0)
      {
        continue;  // decided with its conjugate
      }
      if (isFixedByRankTest(a, b, c, cluster.value, DEFAULT_RANK_TOLERANCE))
      {
        fixed.push_back(cluster.value);
        if (cluster.value.imag() > 0.0)
        {
          fixed.push_back(std::conj(cluster.value));
        }
      }
    }
    result.message = "Anderson-Clements rank test over " + std::to_string(1UL << stations) + " partitions";
  }
  else
  {
    // An eigenvalue of A that survives several random block-diagonal feedbacks A + sum B_i K_i C_i is fixed.
    std::mt19937 generator(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    constexpr int TRIALS = 4;
    std::vector<int> survived(clusters.size(), 0);
    // An eigenvalue is fixed only if it survives every trial: once none is left that survived all trials so
    // far, the remaining trials cannot change the result (the common case, no fixed modes, needs one).
    bool candidates_left = !clusters.empty();
    int trials_run = 0;
    for (int trial = 0; trial < TRIALS && candidates_left; ++trial)
    {
      ++trials_run;
      Matrix closed = a;
      for (int i = 0; i < stations; ++i)
      {
        Matrix k(b[i].cols(), c[i].rows());
        for (Eigen::Index e = 0; e < k.size(); ++e)
        {
          k.data()[e] = normal(generator);
        }
        const double gain_scale = a_scale / std::max(1e-300, (1.0 + b[i].norm()) * (1.0 + c[i].norm()));
        closed += b[i] * (gain_scale * k * c[i]);  // this order: O(n m_i r_i), not O(n^2 r_i)
      }
      const ComplexVector moved = sortedEigenvalues(closed);
      for (size_t j = 0; j < clusters.size(); ++j)
      {
        double nearest = std::numeric_limits<double>::infinity();
        for (Eigen::Index e = 0; e < moved.size(); ++e)
        {
          nearest = std::min(nearest, std::abs(moved(e) - clusters[j].value));
        }
        if (nearest <= 1e-6 * (a_scale + std::abs(clusters[j].value)))
        {
          ++survived[j];
        }
      }
      candidates_left = std::any_of(survived.begin(), survived.end(), [&](int s) { return s == trial + 1; });
    }
    for (size_t j = 0; j < clusters.size(); ++j)
    {
      if (survived[j] == TRIALS)
      {
        fixed.push_back(clusters[j].value);
      }
    }
    result.message = "random block-diagonal output feedback, " + std::to_string(trials_run) + " of at most " +
                     std::to_string(TRIALS) + " trials";
  }
  ComplexVector out(static_cast<Eigen::Index>(fixed.size()));
  for (size_t k = 0; k < fixed.size(); ++k)
  {
    out(static_cast<Eigen::Index>(k)) = fixed[k];
  }
  result.fixed_modes = sortedSpectrum(out);
  result.ok = true;
  return result;
}

ComplexVector decentralizedFixedModes(const Matrix& a, const std::vector<Matrix>& b, const std::vector<Matrix>& c)
{
  return computeDecentralizedFixedModes(a, b, c).fixed_modes;
}

}  // namespace observer_design
