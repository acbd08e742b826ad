// Ranks, staircase controllability, pseudo-inverse, sorted spectra and spectrum matching.
#include "numerics_internal.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <iomanip>
#include <limits>
#include <numeric>
#include <queue>

extern "C"
{
  // LAPACK (multishift QR with aggressive early deflation): much faster than Eigen's EigenSolver for n ~ 500.
  void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* wr, double* wi,
              double* vl, const int* ldvl, double* vr, const int* ldvr, double* work, const int* lwork, int* info,
              std::size_t, std::size_t);
}

namespace observer_design
{
namespace internal
{
Matrix leftNullSpace(const Matrix& m, double absolute_threshold)
{
  const Eigen::Index rows = m.rows();
  if (rows == 0)
  {
    return Matrix(0, 0);
  }
  if (m.cols() == 0)
  {
    return Matrix::Identity(rows, rows);
  }
  Eigen::BDCSVD<Matrix> svd(m, Eigen::ComputeFullU);
  const Vector& s = svd.singularValues();
  Eigen::Index rank = 0;
  for (Eigen::Index k = 0; k < s.size(); ++k)
  {
    if (s(k) > absolute_threshold)
    {
      ++rank;
    }
  }
  return svd.matrixU().rightCols(rows - rank);
}

Matrix rangeBasis(const Matrix& m, double absolute_threshold)
{
  if (m.cols() == 0 || m.rows() == 0)
  {
    return Matrix(m.rows(), 0);
  }
  Eigen::BDCSVD<Matrix> svd(m, Eigen::ComputeThinU);
  const Vector& s = svd.singularValues();
  Eigen::Index rank = 0;
  for (Eigen::Index k = 0; k < s.size(); ++k)
  {
    if (s(k) > absolute_threshold)
    {
      ++rank;
    }
  }
  return svd.matrixU().leftCols(rank);
}

ComplexMatrix complexLeftNullRows(const ComplexMatrix& m, double absolute_threshold)
{
  const Eigen::Index rows = m.rows();
  if (rows == 0)
  {
    return ComplexMatrix(0, 0);
  }
  if (m.cols() == 0)
  {
    return ComplexMatrix::Identity(rows, rows);
  }
  Eigen::BDCSVD<ComplexMatrix> svd(m, Eigen::ComputeFullU);
  const Vector& s = svd.singularValues();
  Eigen::Index rank = 0;
  for (Eigen::Index k = 0; k < s.size(); ++k)
  {
    if (s(k) > absolute_threshold)
    {
      ++rank;
    }
  }
  // Columns u of U with u^H m = 0, returned as rows u^H.
  return svd.matrixU().rightCols(rows - rank).adjoint();
}

bool isSelectionMatrix(const Matrix& c, std::vector<int>* selected, std::vector<int>* others)
{
  const Eigen::Index n = c.cols();
  std::vector<bool> used(static_cast<size_t>(n), false);
  std::vector<int> picked;
  picked.reserve(static_cast<size_t>(c.rows()));
  for (Eigen::Index row = 0; row < c.rows(); ++row)
  {
    int column = -1;
    for (Eigen::Index j = 0; j < n; ++j)
    {
      const double v = c(row, j);
      if (v == 0.0)
      {
        continue;
      }
      if (v != 1.0 || column >= 0)
      {
        return false;
      }
      column = static_cast<int>(j);
    }
    if (column < 0 || used[static_cast<size_t>(column)])
    {
      return false;
    }
    used[static_cast<size_t>(column)] = true;
    picked.push_back(column);
  }
  if (selected != nullptr)
  {
    *selected = picked;
  }
  if (others != nullptr)
  {
    others->clear();
    for (Eigen::Index j = 0; j < n; ++j)
    {
      if (!used[static_cast<size_t>(j)])
      {
        others->push_back(static_cast<int>(j));
      }
    }
  }
  return true;
}

Matrix kron(const Matrix& a, const Matrix& b)
{
  Matrix out(a.rows() * b.rows(), a.cols() * b.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i)
  {
    for (Eigen::Index j = 0; j < a.cols(); ++j)
    {
      out.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
    }
  }
  return out;
}

std::vector<EigenCluster> clusterEigenvalues(const ComplexVector& values, double tolerance)
{
  const int n = static_cast<int>(values.size());
  std::vector<int> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int k) { return parent[k] == k ? k : parent[k] = find(parent[k]); };
  for (int i = 0; i < n; ++i)
  {
    for (int j = i + 1; j < n; ++j)
    {
      if (std::abs(values(i) - values(j)) <= tolerance)
      {
        parent[find(i)] = find(j);
      }
    }
  }
  std::vector<EigenCluster> clusters;
  std::vector<int> cluster_of_root(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i)
  {
    const int root = find(i);
    if (cluster_of_root[root] < 0)
    {
      cluster_of_root[root] = static_cast<int>(clusters.size());
      clusters.push_back(EigenCluster{});
    }
    EigenCluster& cluster = clusters[static_cast<size_t>(cluster_of_root[root])];
    cluster.value += values(i);
    ++cluster.multiplicity;
  }
  for (EigenCluster& cluster : clusters)
  {
    cluster.value /= static_cast<double>(cluster.multiplicity);
    if (std::abs(cluster.value.imag()) <= tolerance)
    {
      cluster.value = {cluster.value.real(), 0.0};
    }
  }
  return clusters;
}

std::string formatComplex(std::complex<double> value, int precision)
{
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << std::showpos << value.real();
  if (value.imag() != 0.0)
  {
    out << value.imag() << "i";
  }
  return out.str();
}

std::string formatComplexList(const std::vector<std::complex<double>>& values, int precision)
{
  std::string out = "{";
  for (size_t k = 0; k < values.size(); ++k)
  {
    out += (k == 0 ? "" : ", ") + formatComplex(values[k], precision);
  }
  return out + "}";
}

}  // namespace internal

int rankFromSingularValues(const Vector& singular_values, double relative_tolerance)
{
  if (singular_values.size() == 0)
  {
    return 0;
  }
  const double sigma_max = singular_values(0);
  if (!(sigma_max > 0.0))
  {
    return 0;
  }
  int rank = 0;
  for (Eigen::Index k = 0; k < singular_values.size(); ++k)
  {
    if (singular_values(k) > relative_tolerance * sigma_max)
    {
      ++rank;
    }
  }
  return rank;
}

int numericalRank(const Matrix& m, double relative_tolerance)
{
  if (!m.allFinite())
  {
    return -1;
  }
  if (m.size() == 0)
  {
    return 0;
  }
  Eigen::BDCSVD<Matrix> svd(m);
  return rankFromSingularValues(svd.singularValues(), relative_tolerance);
}

int controllabilityRank(const Matrix& a, const Matrix& b, double relative_tolerance)
{
  if (a.rows() != a.cols() || b.rows() != a.rows() || !a.allFinite() || !b.allFinite())
  {
    return -1;
  }
  // One absolute threshold for every step, from the original data: a relative test on the (shrinking)
  // coupling blocks would promote rounding noise to a controllable direction.
  const double scale = std::max(a.norm(), b.norm());
  if (a.rows() == 0 || !(scale > 0.0))
  {
    return 0;
  }
  const double threshold = relative_tolerance * scale;
  Matrix a_k = a;
  Matrix b_k = b;
  int rank = 0;
  while (b_k.cols() > 0 && a_k.rows() > 0)
  {
    Eigen::BDCSVD<Matrix> svd(b_k, Eigen::ComputeFullU);
    const Vector& s = svd.singularValues();
    Eigen::Index step_rank = 0;
    for (Eigen::Index k = 0; k < s.size(); ++k)
    {
      if (s(k) > threshold)
      {
        ++step_rank;
      }
    }
    if (step_rank == 0)
    {
      break;
    }
    rank += static_cast<int>(step_rank);
    const Eigen::Index remaining = a_k.rows() - step_rank;
    if (remaining == 0)
    {
      break;
    }
    const Matrix u1 = svd.matrixU().leftCols(step_rank);
    const Matrix u2 = svd.matrixU().rightCols(remaining);
    const Matrix a_u2 = a_k * u2;
    b_k = u2.transpose() * (a_k * u1);
    a_k = u2.transpose() * a_u2;
  }
  return rank;
}

Matrix pseudoInverse(const Matrix& m, double relative_tolerance)
{
  if (m.size() == 0)
  {
    return Matrix::Zero(m.cols(), m.rows());
  }
  if (!m.allFinite())
  {
    return Matrix::Constant(m.cols(), m.rows(), std::numeric_limits<double>::quiet_NaN());
  }
  Eigen::BDCSVD<Matrix> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Vector& s = svd.singularValues();
  const int rank = rankFromSingularValues(s, relative_tolerance);
  const Vector inverse_s = s.head(rank).cwiseInverse();
  return svd.matrixV().leftCols(rank) * inverse_s.asDiagonal() * svd.matrixU().leftCols(rank).transpose();
}

ComplexVector sortedSpectrum(const ComplexVector& values)
{
  std::vector<std::complex<double>> v(values.data(), values.data() + values.size());
  std::sort(v.begin(), v.end(), [](const std::complex<double>& x, const std::complex<double>& y) {
    return x.real() < y.real() || (x.real() == y.real() && x.imag() < y.imag());
  });
  ComplexVector out(static_cast<Eigen::Index>(v.size()));
  for (size_t k = 0; k < v.size(); ++k)
  {
    out(static_cast<Eigen::Index>(k)) = v[k];
  }
  return out;
}

ComplexVector sortedEigenvalues(const Matrix& m)
{
  if (m.rows() != m.cols() || !m.allFinite())
  {
    return ComplexVector();
  }
  if (m.rows() == 0)
  {
    return ComplexVector();
  }
  const int n = static_cast<int>(m.rows()), one = 1;
  Matrix work_matrix = m;
  std::vector<double> wr(static_cast<size_t>(n)), wi(static_cast<size_t>(n));
  double dummy = 0.0, optimal = 0.0;
  int lwork = -1, info = 0;
  dgeev_("N", "N", &n, work_matrix.data(), &n, wr.data(), wi.data(), &dummy, &one, &dummy, &one, &optimal, &lwork,
         &info, 1, 1);
  lwork = std::max(3 * n, static_cast<int>(optimal));
  std::vector<double> work(static_cast<size_t>(lwork));
  dgeev_("N", "N", &n, work_matrix.data(), &n, wr.data(), wi.data(), &dummy, &one, &dummy, &one, work.data(), &lwork,
         &info, 1, 1);
  if (info == 0)
  {
    ComplexVector values(n);
    for (int k = 0; k < n; ++k)
    {
      values(k) = std::complex<double>(wr[static_cast<size_t>(k)], wi[static_cast<size_t>(k)]);
    }
    return sortedSpectrum(values);
  }
  Eigen::EigenSolver<Matrix> solver(m, false);  // fallback if LAPACK's QR did not converge
  if (solver.info() != Eigen::Success)
  {
    return ComplexVector();
  }
  return sortedSpectrum(solver.eigenvalues());
}

namespace
{
/// Hopcroft-Karp perfect-matching test on the bipartite graph {(i, j) : distance(i, j) <= threshold}.
class ThresholdMatcher
{
public:
  explicit ThresholdMatcher(const Matrix& distance) : distance_(distance), n_(static_cast<int>(distance.rows())) {}

  bool perfect(double threshold)
  {
    threshold_ = threshold;
    match_left_.assign(static_cast<size_t>(n_), -1);
    match_right_.assign(static_cast<size_t>(n_), -1);
    int matched = 0;
    while (layer())
    {
      for (int u = 0; u < n_; ++u)
      {
        if (match_left_[u] < 0 && augment(u))
        {
          ++matched;
        }
      }
    }
    return matched == n_;
  }

private:
  bool layer()
  {
    level_.assign(static_cast<size_t>(n_), -1);
    std::queue<int> queue;
    for (int u = 0; u < n_; ++u)
    {
      if (match_left_[u] < 0)
      {
        level_[u] = 0;
        queue.push(u);
      }
    }
    bool found_free = false;
    while (!queue.empty())
    {
      const int u = queue.front();
      queue.pop();
      for (int v = 0; v < n_; ++v)
      {
        if (distance_(u, v) > threshold_)
        {
          continue;
        }
        const int w = match_right_[v];
        if (w < 0)
        {
          found_free = true;
        }
        else if (level_[w] < 0)
        {
          level_[w] = level_[u] + 1;
          queue.push(w);
        }
      }
    }
    return found_free;
  }

  bool augment(int u)
  {
    for (int v = 0; v < n_; ++v)
    {
      if (distance_(u, v) > threshold_)
      {
        continue;
      }
      const int w = match_right_[v];
      if (w < 0 || (level_[w] == level_[u] + 1 && augment(w)))
      {
        match_left_[u] = v;
        match_right_[v] = u;
        return true;
      }
    }
    level_[u] = -1;  // dead end in this phase
    return false;
  }

  const Matrix& distance_;
  int n_;
  double threshold_ = 0.0;
  std::vector<int> match_left_, match_right_, level_;
};
}  // namespace

double spectrumDistance(const ComplexVector& x, const ComplexVector& y)
{
  constexpr double UNBOUNDED = std::numeric_limits<double>::infinity();
  if (x.size() != y.size() || !x.allFinite() || !y.allFinite())
  {
    return UNBOUNDED;
  }
  const Eigen::Index n = x.size();
  if (n == 0)
  {
    return 0.0;
  }
  Matrix distance(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
  {
    for (Eigen::Index j = 0; j < n; ++j)
    {
      distance(i, j) = std::abs(x(i) - y(j));
    }
  }
  // Bottleneck assignment: the smallest threshold admitting a perfect matching. It is at least the largest
  // nearest-neighbour distance on either side, which is the answer in the common (well separated) case.
  const double lower = std::max(distance.rowwise().minCoeff().maxCoeff(), distance.colwise().minCoeff().maxCoeff());
  ThresholdMatcher matcher(distance);
  if (matcher.perfect(lower))
  {
    return lower;
  }
  std::vector<double> candidates;
  for (Eigen::Index k = 0; k < distance.size(); ++k)
  {
    if (distance.data()[k] > lower)
    {
      candidates.push_back(distance.data()[k]);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  size_t low = 0, high = candidates.size() - 1;  // candidates.back() always admits a matching
  while (low < high)
  {
    const size_t mid = (low + high) / 2;
    if (matcher.perfect(candidates[mid]))
    {
      high = mid;
    }
    else
    {
      low = mid + 1;
    }
  }
  return candidates[low];
}

}  // namespace observer_design
