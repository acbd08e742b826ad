// LQR (SB02OD), pole placement (SB01BD) and invariant zeros (AB08ND) through SLICOT's Fortran interface.
// All arrays are column-major (Eigen's default). Every argument is checked here first, because an illegal
// value makes SLICOT call XERBLA, which stops the whole process.
#include "numerics_internal.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>

extern "C"
{
  // gfortran passes CHARACTER lengths as trailing hidden size_t arguments; they are supplied (= 1) for safety.
  void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl,
               const char* sort, const int* n, const int* m, const int* p, const double* a, const int* lda,
               const double* b, const int* ldb, const double* q, const int* ldq, const double* r, const int* ldr,
               const double* l, const int* ldl, double* rcond, double* x, const int* ldx, double* alfar, double* alfai,
               double* beta, double* s, const int* lds, double* t, const int* ldt, double* u, const int* ldu,
               const double* tol, int* iwork, double* dwork, const int* ldwork, int* bwork, int* info, std::size_t,
               std::size_t, std::size_t, std::size_t, std::size_t, std::size_t);
  void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal, const char* sort, const int* n,
               double* a, const int* lda, double* g, const int* ldg, double* q, const int* ldq, double* rcond,
               double* wr, double* wi, double* s, const int* lds, double* u, const int* ldu, int* iwork, double* dwork,
               const int* ldwork, int* bwork, int* info, std::size_t, std::size_t, std::size_t, std::size_t,
               std::size_t);
  void sb01bd_(const char* dico, const int* n, const int* m, const int* np, const double* alpha, double* a,
               const int* lda, double* b, const int* ldb, double* wr, double* wi, int* nfp, int* nap, int* nup,
               double* f, const int* ldf, double* z, const int* ldz, const double* tol, double* dwork,
               const int* ldwork, int* iwarn, int* info, std::size_t);
  void ag08bd_(const char* equil, const int* l, const int* n, const int* m, const int* p, double* a, const int* lda,
               double* e, const int* lde, double* b, const int* ldb, double* c, const int* ldc, const double* d,
               const int* ldd, int* nfz, int* nrank, int* niz, int* dinfz, int* nkror, int* ninfe, int* nkrol,
               int* infz, int* kronr, int* infe, int* kronl, const double* tol, int* iwork, double* dwork,
               const int* ldwork, int* info, std::size_t);
  void dggev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* b, const int* ldb,
              double* alphar, double* alphai, double* beta, double* vl, const int* ldvl, double* vr, const int* ldvr,
              double* work, const int* lwork, int* info, std::size_t, std::size_t);
  void ab08nd_(const char* equil, const int* n, const int* m, const int* p, const double* a, const int* lda,
               const double* b, const int* ldb, const double* c, const int* ldc, const double* d, const int* ldd,
               int* nu, int* rank, int* dinfz, int* nkror, int* nkrol, int* infz, int* kronr, int* kronl, double* af,
               const int* ldaf, double* bf, const int* ldbf, const double* tol, int* iwork, double* dwork,
               const int* ldwork, int* info, std::size_t);
}

namespace observer_design
{
namespace
{
using internal::formatComplex;

std::string sizeText(const Matrix& m)
{
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

/// Copy into a Fortran array of at least one element (SLICOT reads LD >= 1 even for empty matrices).
std::vector<double> fortranArray(const Matrix& m, int leading_dimension, int columns)
{
  std::vector<double> out(static_cast<size_t>(std::max(1, leading_dimension * std::max(columns, 1))), 0.0);
  for (Eigen::Index j = 0; j < m.cols(); ++j)
  {
    for (Eigen::Index i = 0; i < m.rows(); ++i)
    {
      out[static_cast<size_t>(i + j * leading_dimension)] = m(i, j);
    }
  }
  return out;
}

Matrix fromFortran(const std::vector<double>& data, int leading_dimension, int rows, int columns)
{
  Matrix out(rows, columns);
  for (int j = 0; j < columns; ++j)
  {
    for (int i = 0; i < rows; ++i)
    {
      out(i, j) = data[static_cast<size_t>(i) + static_cast<size_t>(j) * static_cast<size_t>(leading_dimension)];
    }
  }
  return out;
}

double maxRealPart(const ComplexVector& values)
{
  double out = -std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < values.size(); ++k)
  {
    out = std::max(out, values(k).real());
  }
  return out;
}

/// Above this state dimension solveLqr tries the faster Hamiltonian Schur method first.
constexpr int LARGE_RICCATI_ORDER = 60;

struct RiccatiSolution
{
  bool ok = false;
  std::string message;
  Matrix x;
  double rcond = 0.0;
  std::string routine;
};

/// SB02OD: the extended (2n + m) pencil, B and R given separately (R is never inverted).
RiccatiSolution riccatiByPencil(const Matrix& a, const Matrix& b, const Matrix& q, const Matrix& r)
{
  RiccatiSolution out;
  out.routine = "SB02OD";
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(b.cols());
  const int two_n = 2 * n;
  const int lda = n, ldb = n, ldq = n, ldr = m, ldl = 1, ldx = n, lds = two_n + m, ldt = two_n + m, ldu = two_n;
  const int p = 0;
  std::vector<double> a_f = fortranArray(a, lda, n), b_f = fortranArray(b, ldb, m);
  std::vector<double> q_f = fortranArray(q, ldq, n), r_f = fortranArray(r, ldr, m);
  std::vector<double> l_f(1, 0.0), x_f(static_cast<size_t>(ldx * n), 0.0);
  std::vector<double> alfar(static_cast<size_t>(two_n)), alfai(static_cast<size_t>(two_n)),
      beta(static_cast<size_t>(two_n));
  std::vector<double> s_f(static_cast<size_t>(lds * (two_n + m))), t_f(static_cast<size_t>(ldt * two_n)),
      u_f(static_cast<size_t>(ldu * two_n));
  const int minimum_work = std::max({7 * (two_n + 1) + 16, 16 * n, two_n + m, 3 * m});
  const int ldwork = std::max(minimum_work, 64 * (two_n + m));  // generous: blocked QZ is faster
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  std::vector<int> iwork(static_cast<size_t>(std::max({1, m, two_n}))), bwork(static_cast<size_t>(two_n));
  const double tol = 0.0;  // SLICOT default (machine epsilon) for the singularity test of the pencil
  int info = 0;
  sb02od_("C", "B", "N", "U", "Z", "S", &n, &m, &p, a_f.data(), &lda, b_f.data(), &ldb, q_f.data(), &ldq, r_f.data(),
          &ldr, l_f.data(), &ldl, &out.rcond, x_f.data(), &ldx, alfar.data(), alfai.data(), beta.data(), s_f.data(),
          &lds, t_f.data(), &ldt, u_f.data(), &ldu, &tol, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1,
          1, 1, 1, 1, 1);
  if (info != 0)
  {
    // One message is split over three literals on purpose.
    // NOLINTBEGIN(bugprone-suspicious-missing-comma)
    static const char* const REASONS[] = {"",
                                          "the extended Hamiltonian pencil is singular",
                                          "the QZ algorithm failed",
                                          "reordering of the generalized eigenvalues failed",
                                          "rounding changed the stable/unstable split of complex eigenvalues",
                                          "the stable deflating subspace does not have dimension n: (A, B) is "
                                          "probably not stabilisable or (Q, A) has an unobservable mode on the "
                                          "imaginary axis",
                                          "the solution matrix could not be formed (singular U11)"};
    // NOLINTEND(bugprone-suspicious-missing-comma)
    out.message = "LQR: SLICOT SB02OD failed (INFO = " + std::to_string(info) +
                  "): " + (info > 0 && info <= 6 ? REASONS[info] : "illegal argument");
    return out;
  }
  out.x = fromFortran(x_f, ldx, n, n);
  out.ok = true;
  return out;
}

/// SB02MD: Laub's Schur method on the 2n Hamiltonian [[A, -G], [-Q, -A']] with G = B R^-1 B'.
RiccatiSolution riccatiBySchur(const Matrix& a, const Matrix& b, const Matrix& q, const Eigen::LLT<Matrix>& r_llt)
{
  RiccatiSolution out;
  out.routine = "SB02MD";
  const int n = static_cast<int>(a.rows()), two_n = 2 * n;
  const Matrix g = b * r_llt.solve(b.transpose());
  std::vector<double> a_f = fortranArray(a, n, n), g_f = fortranArray(0.5 * (g + g.transpose()), n, n),
                      q_f = fortranArray(q, n, n);
  std::vector<double> wr(static_cast<size_t>(two_n)), wi(static_cast<size_t>(two_n)),
      s_f(static_cast<size_t>(two_n * two_n)), u_f(static_cast<size_t>(two_n * two_n));
  const int ldwork = 6 * n + 64 * two_n;
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  std::vector<int> iwork(static_cast<size_t>(two_n)), bwork(static_cast<size_t>(two_n));
  int info = 0;
  sb02md_("C", "D", "U", "N", "S", &n, a_f.data(), &n, g_f.data(), &n, q_f.data(), &n, &out.rcond, wr.data(), wi.data(),
          s_f.data(), &two_n, u_f.data(), &two_n, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1,
          1);
  if (info != 0)
  {
    out.message = "SLICOT SB02MD failed (INFO = " + std::to_string(info) + ")";
    return out;
  }
  out.x = fromFortran(q_f, n, n, n);  // SB02MD overwrites Q with X
  out.ok = true;
  return out;
}

/// F = -R^-1 B' X, with the checks every solution must pass (finite, small residual, stable closed loop).
FeedbackResult finishLqr(const Matrix& a, const Matrix& b, const Matrix& q, const Eigen::LLT<Matrix>& r_llt,
                         const RiccatiSolution& solution)
{
  FeedbackResult result;
  const Matrix x = 0.5 * (solution.x + solution.x.transpose());
  result.F = -r_llt.solve(b.transpose() * x);
  result.P = x;
  if (!result.F.allFinite())
  {
    result.message = "LQR: the Riccati solution from " + solution.routine + " is not finite";
    return result;
  }
  const Matrix xb = x * b;
  const Matrix residual = a.transpose() * x + x * a - xb * r_llt.solve(xb.transpose()) + q;
  const double residual_scale = 1.0 + q.norm() + 2.0 * a.norm() * x.norm() + (-xb * result.F).norm();
  const double relative_residual = residual.norm() / residual_scale;
  result.closed_loop_eigenvalues = sortedEigenvalues(a + b * result.F);
  const double abscissa = maxRealPart(result.closed_loop_eigenvalues);
  std::ostringstream note;
  note << "LQR via SLICOT " << solution.routine << ": relative Riccati residual " << relative_residual << ", rcond "
       << solution.rcond << ", max Re eig(A+BF) " << abscissa;
  if (!(abscissa < 0.0))
  {
    result.message =
        "LQR: the closed loop A+BF is not stable (max Re " + std::to_string(abscissa) + "); is (A, B) stabilisable?";
    return result;
  }
  if (!(relative_residual < 1e-8))
  {
    result.message = "LQR: inaccurate Riccati solution (" + note.str() + ")";
    return result;
  }
  result.ok = true;
  result.message = note.str();
  return result;
}

std::string feedbackInputError(const Matrix& a, const Matrix& b)
{
  if (a.rows() == 0 || a.rows() != a.cols())
  {
    return "A must be square and non-empty, got " + sizeText(a);
  }
  if (b.rows() != a.rows() || b.cols() == 0)
  {
    return "B must have " + std::to_string(a.rows()) + " rows and at least one column, got " + sizeText(b);
  }
  if (!a.allFinite() || !b.allFinite())
  {
    return "A or B contains NaN or Inf";
  }
  return "";
}
}  // namespace

FeedbackResult solveLqr(const Matrix& a, const Matrix& b, const Matrix& q, const Matrix& r)
{
  FeedbackResult result;
  result.message = feedbackInputError(a, b);
  const int n = static_cast<int>(a.rows());
  const int m = static_cast<int>(b.cols());
  if (result.message.empty() && (q.rows() != n || q.cols() != n || r.rows() != m || r.cols() != m))
  {
    result.message = "Q must be " + std::to_string(n) + "x" + std::to_string(n) + " and R " + std::to_string(m) + "x" +
                     std::to_string(m) + ", got " + sizeText(q) + " and " + sizeText(r);
  }
  if (result.message.empty() && (!q.allFinite() || !r.allFinite()))
  {
    result.message = "Q or R contains NaN or Inf";
  }
  if (!result.message.empty())
  {
    result.message = "LQR: " + result.message;
    return result;
  }
  if ((q - q.transpose()).norm() > 1e-9 * (1.0 + q.norm()) || (r - r.transpose()).norm() > 1e-9 * (1.0 + r.norm()))
  {
    result.message = "LQR: Q and R must be symmetric";
    return result;
  }
  const Matrix q_sym = 0.5 * (q + q.transpose());
  const Matrix r_sym = 0.5 * (r + r.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix> q_eigen(q_sym, Eigen::EigenvaluesOnly);
  if (q_eigen.eigenvalues().minCoeff() < -1e-9 * (1.0 + q_sym.norm()))
  {
    result.message = "LQR: Q must be positive semidefinite (smallest eigenvalue " +
                     std::to_string(q_eigen.eigenvalues().minCoeff()) + ")";
    return result;
  }
  Eigen::SelfAdjointEigenSolver<Matrix> r_eigen(r_sym, Eigen::EigenvaluesOnly);
  if (!(r_eigen.eigenvalues().minCoeff() > 1e-12 * r_eigen.eigenvalues().cwiseAbs().maxCoeff()))
  {
    result.message = "LQR: R must be positive definite (smallest eigenvalue " +
                     std::to_string(r_eigen.eigenvalues().minCoeff()) + ")";
    return result;
  }

  Eigen::LLT<Matrix> r_llt(r_sym);
  const double r_condition = r_eigen.eigenvalues().maxCoeff() / r_eigen.eigenvalues().minCoeff();
  // SB02OD (deflating subspaces of the extended pencil, no inverse of R) is the default. Its QZ step costs
  // about 3 s of CPU at n = 300, so large problems with a well-conditioned R first try SB02MD (Laub's Schur
  // method on the Hamiltonian, about 4x faster) and fall back to SB02OD if it fails or is inaccurate.
  std::string fast_path_failure;
  if (n > LARGE_RICCATI_ORDER && r_condition < 1e6)
  {
    const RiccatiSolution schur = riccatiBySchur(a, b, q_sym, r_llt);
    if (schur.ok)
    {
      FeedbackResult fast = finishLqr(a, b, q_sym, r_llt, schur);
      if (fast.ok)
      {
        return fast;
      }
      fast_path_failure = fast.message;
    }
    else
    {
      fast_path_failure = schur.message;
    }
  }
  const RiccatiSolution pencil = riccatiByPencil(a, b, q_sym, r_sym);
  if (!pencil.ok)
  {
    result.message = pencil.message;
    return result;
  }
  result = finishLqr(a, b, q_sym, r_llt, pencil);
  if (!fast_path_failure.empty())
  {
    result.message += " (SB02MD was tried first: " + fast_path_failure + ")";
  }
  return result;
}

namespace
{
struct PlacementAttempt
{
  bool assigned = false;
  std::string message;
  Matrix f;  ///< rho x n, for the compressed input
  int warnings = 0;
  int uncontrollable = 0;
};

/// One SB01BD call on (A, B~) with B~ of full column rank.
PlacementAttempt placeOnce(const Matrix& a, const Matrix& b_compressed, std::vector<double> wr, std::vector<double> wi)
{
  PlacementAttempt out;
  const int n = static_cast<int>(a.rows()), rho = static_cast<int>(b_compressed.cols());
  const int lda = n, ldb = n, ldf = rho, ldz = n, np = n;
  std::vector<double> a_f = fortranArray(a, lda, n), b_f = fortranArray(b_compressed, ldb, rho);
  std::vector<double> f_f(static_cast<size_t>(ldf * n), 0.0), z_f(static_cast<size_t>(ldz * n), 0.0);
  const int ldwork = std::max({1, 5 * rho, 5 * n, 2 * n + 4 * rho}) + 64 * n;
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  // Alpha below every eigenvalue's real part: all of A's eigenvalues are reassigned.
  const double alpha = -std::numeric_limits<double>::max();
  const double tol = 0.0;
  int nfp = 0, nap = 0, nup = 0, iwarn = 0, info = 0;
  sb01bd_("C", &n, &rho, &np, &alpha, a_f.data(), &lda, b_f.data(), &ldb, wr.data(), wi.data(), &nfp, &nap, &nup,
          f_f.data(), &ldf, z_f.data(), &ldz, &tol, dwork.data(), &ldwork, &iwarn, &info, 1);
  out.uncontrollable = nup;
  out.warnings = iwarn;
  if (info != 0 || nup > 0 || nap != n)
  {
    std::ostringstream text;
    text << "SLICOT SB01BD assigned " << nap << " of " << n << " poles (INFO = " << info << ")";
    if (nup > 0)
    {
      text << "; " << nup << " uncontrollable eigenvalue(s) of (A, B) cannot be moved";
    }
    if (info == 4)
    {
      text << "; a complex pair cannot be placed on the last real eigenvalue";
    }
    out.message = text.str();
    return out;
  }
  out.assigned = true;
  out.f = fromFortran(f_f, ldf, rho, n);
  return out;
}
}  // namespace

FeedbackResult placePoles(const Matrix& a, const Matrix& b, const ComplexVector& poles)
{
  FeedbackResult result;
  result.message = feedbackInputError(a, b);
  const int n = static_cast<int>(a.rows());
  if (result.message.empty() && poles.size() != n)
  {
    result.message = std::to_string(poles.size()) + " poles given for a state of dimension " + std::to_string(n);
  }
  if (result.message.empty() && !poles.allFinite())
  {
    result.message = "the poles contain NaN or Inf";
  }
  // Pair the poles: SB01BD wants each complex pair consecutive, real ones alone.
  std::vector<double> wr, wi;
  if (result.message.empty())
  {
    std::vector<bool> used(static_cast<size_t>(n), false);
    for (int k = 0; k < n; ++k)
    {
      if (used[k])
      {
        continue;
      }
      const std::complex<double> pole = poles(k);
      const double pairing_tolerance = 1e-9 * (1.0 + std::abs(pole));
      used[k] = true;
      if (std::abs(pole.imag()) <= pairing_tolerance)
      {
        wr.push_back(pole.real());
        wi.push_back(0.0);
        continue;
      }
      int partner = -1;
      for (int j = 0; j < n && partner < 0; ++j)
      {
        if (!used[j] && std::abs(poles(j) - std::conj(pole)) <= pairing_tolerance)
        {
          partner = j;
        }
      }
      if (partner < 0)
      {
        result.message = "pole " + formatComplex(pole) + " has no complex conjugate in the list";
        break;
      }
      used[partner] = true;
      wr.push_back(pole.real());
      wi.push_back(std::abs(pole.imag()));
      wr.push_back(pole.real());
      wi.push_back(-std::abs(pole.imag()));
    }
  }
  if (!result.message.empty())
  {
    result.message = "pole placement: " + result.message;
    return result;
  }

  // Compress the input: B = U1 S1 V1' with rank rho, place on B~ = U1 S1, F = V1 F~ (then B F = B~ F~).
  Eigen::BDCSVD<Matrix> svd(b, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const int rho = rankFromSingularValues(svd.singularValues(), DEFAULT_RANK_TOLERANCE);
  if (rho == 0)
  {
    result.message = "pole placement: B is zero";
    return result;
  }
  const Matrix b_compressed = svd.matrixU().leftCols(rho) * svd.singularValues().head(rho).asDiagonal();

  // Repeated poles of a defective closed loop are only accurate to about eps^(1/multiplicity).
  double scale = 1.0 + a.norm();
  int multiplicity = 1;
  for (const internal::EigenCluster& cluster : internal::clusterEigenvalues(poles, 1e-9))
  {
    multiplicity = std::max(multiplicity, cluster.multiplicity);
    scale = std::max(scale, 1.0 + std::abs(cluster.value));
  }
  const double tolerance = scale * std::max(1e-6, 10.0 * std::pow(1e-13, 1.0 / multiplicity));

  // Varga's Schur method can break down on exactly structured data (e.g. a nilpotent A whose Jordan blocks
  // round to tiny complex pairs; seen on the 3-robot chain with gains ~1e16). A random orthogonal change of
  // coordinates x = Q x' removes the exact structure without changing the problem, so retry with a few (which basis
  // works depends on the BLAS and the CPU: on one machine none of the first four did for that chain).
  std::mt19937 generator(12345);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr int ATTEMPTS = 16;
  std::string last_failure;
  for (int attempt = 0; attempt < ATTEMPTS; ++attempt)
  {
    Matrix q = Matrix::Identity(n, n);
    if (attempt > 0)
    {
      Matrix random(n, n);
      for (Eigen::Index k = 0; k < random.size(); ++k)
      {
        random.data()[k] = normal(generator);
      }
      q = Eigen::HouseholderQR<Matrix>(random).householderQ();
    }
    const PlacementAttempt placed = placeOnce(q.transpose() * a * q, q.transpose() * b_compressed, wr, wi);
    if (!placed.assigned)
    {
      last_failure = placed.message;
      if (placed.uncontrollable > 0)
      {
        break;  // structural, another basis will not help
      }
      continue;
    }
    const Matrix f = svd.matrixV().leftCols(rho) * placed.f * q.transpose();
    const double distance = spectrumDistance(sortedEigenvalues(a + b * f), poles);
    std::ostringstream note;
    note << "pole placement via SLICOT SB01BD";
    if (rho < b.cols())
    {
      note << " (B compressed from " << b.cols() << " columns to rank " << rho << ")";
    }
    if (attempt > 0)
    {
      note << " after " << attempt << " orthogonal change(s) of coordinates";
    }
    note << ": placement error " << distance;
    if (placed.warnings > 0)
    {
      note << ", " << placed.warnings << " step(s) with a large gain (||F|| > 100 ||A|| / ||B||)";
    }
    if (distance <= tolerance)
    {
      result.ok = true;
      result.F = f;
      result.message = note.str();
      return result;
    }
    last_failure = note.str() + " exceeds " + std::to_string(tolerance);
  }
  result.message = "pole placement failed: " + last_failure;
  return result;
}

namespace
{
/// AB08ND on the full system pencil [sI - A, -B; C, D] (inputs already validated; D is p x m).
ZerosResult zerosOfSystemPencil(const Matrix& a, const Matrix& b, const Matrix& c, const Matrix& d)
{
  ZerosResult result;
  const int n = static_cast<int>(a.rows()), m = static_cast<int>(b.cols()), p = static_cast<int>(c.rows());
  result.ok = true;
  if (n == 0)
  {
    return result;
  }
  const int s = std::max(m, p);
  const int lda = n, ldb = n, ldc = std::max(1, p), ldd = std::max(1, p);
  const int ldaf = n + s, ldbf = n + p;
  std::vector<double> a_f = fortranArray(a, lda, n), b_f = fortranArray(b, ldb, m), c_f = fortranArray(c, ldc, n);
  std::vector<double> d_f = fortranArray(d, ldd, m);
  std::vector<double> af(static_cast<size_t>(ldaf * (n + s))), bf(static_cast<size_t>(ldbf * (n + m)));
  std::vector<int> infz(static_cast<size_t>(n + 1)), kronr(static_cast<size_t>(std::max(n, m) + 1)),
      kronl(static_cast<size_t>(std::max(n, p) + 1)), iwork(static_cast<size_t>(s + 1));
  const int ldwork = std::max(s + 1, n) + std::max(3 * (s + 1), n + s) + 64 * (n + s);
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  const double tol = 0.0;  // SLICOT default, sqrt((n+p)(n+m)) * eps
  int nu = 0, rank = 0, dinfz = 0, nkror = 0, nkrol = 0, info = 0;
  ab08nd_("N", &n, &m, &p, a_f.data(), &lda, b_f.data(), &ldb, c_f.data(), &ldc, d_f.data(), &ldd, &nu, &rank, &dinfz,
          &nkror, &nkrol, infz.data(), kronr.data(), kronl.data(), af.data(), &ldaf, bf.data(), &ldbf, &tol,
          iwork.data(), dwork.data(), &ldwork, &info, 1);
  if (info != 0)
  {
    result.ok = false;
    result.message = "invariant zeros: SLICOT AB08ND failed (INFO = " + std::to_string(info) + ")";
    return result;
  }
  result.normal_rank = rank;
  if (nu == 0)
  {
    return result;
  }
  const Matrix a_reduced = fromFortran(af, ldaf, nu, nu);
  const Matrix b_reduced = fromFortran(bf, ldbf, nu, nu);
  Eigen::GeneralizedEigenSolver<Matrix> pencil(a_reduced, b_reduced, false);
  const ComplexVector alphas = pencil.alphas();
  const Vector betas = pencil.betas();
  const double infinite_threshold = 1e3 * std::numeric_limits<double>::epsilon() * (1.0 + b_reduced.norm());
  std::vector<std::complex<double>> zeros;
  for (Eigen::Index k = 0; k < alphas.size(); ++k)
  {
    if (std::abs(betas(k)) > infinite_threshold)
    {
      zeros.push_back(alphas(k) / betas(k));
    }
  }
  ComplexVector z(static_cast<Eigen::Index>(zeros.size()));
  for (size_t k = 0; k < zeros.size(); ++k)
  {
    z(static_cast<Eigen::Index>(k)) = zeros[k];
  }
  result.zeros = sortedSpectrum(z);
  return result;
}

/// Above this reciprocal condition number of Ef, the regular pencil Af - lambda Ef is solved as the standard
/// problem Ef^-1 Af (eigenvalue errors about eps / rcond relative); below it by QZ.
constexpr double STANDARD_PROBLEM_MIN_RCOND = 1e-5;

/// Eigenvalues of the regular pencil Af - lambda Ef with Ef invertible (as AG08BD returns it), infinite ones
/// dropped, sorted. LAPACK's QR on Ef^-1 Af is several times faster than QZ; QZ (dggev) when Ef is ill
/// conditioned.
ComplexVector regularPencilEigenvalues(const Matrix& af, const Matrix& ef)
{
  const int n = static_cast<int>(af.rows());
  if (n == 0)
  {
    return ComplexVector();
  }
  const Eigen::PartialPivLU<Matrix> lu(ef);
  if (lu.rcond() > STANDARD_PROBLEM_MIN_RCOND)
  {
    ComplexVector values = sortedEigenvalues(lu.solve(af));
    if (values.size() == n)
    {
      return values;
    }
  }
  Matrix a_work = af, e_work = ef;
  std::vector<double> alphar(static_cast<size_t>(n)), alphai(static_cast<size_t>(n)), beta(static_cast<size_t>(n));
  double dummy = 0.0, optimal = 0.0;
  int one = 1, lwork = -1, info = 0;
  dggev_("N", "N", &n, a_work.data(), &n, e_work.data(), &n, alphar.data(), alphai.data(), beta.data(), &dummy, &one,
         &dummy, &one, &optimal, &lwork, &info, 1, 1);
  lwork = std::max(8 * n + 16, static_cast<int>(optimal));
  std::vector<double> work(static_cast<size_t>(lwork));
  dggev_("N", "N", &n, a_work.data(), &n, e_work.data(), &n, alphar.data(), alphai.data(), beta.data(), &dummy, &one,
         &dummy, &one, work.data(), &lwork, &info, 1, 1);
  if (info != 0)
  {
    return ComplexVector();
  }
  const double infinite_threshold = 1e3 * std::numeric_limits<double>::epsilon() * (1.0 + ef.norm());
  std::vector<std::complex<double>> finite;
  for (size_t k = 0; k < beta.size(); ++k)
  {
    if (std::abs(beta[k]) > infinite_threshold)
    {
      finite.emplace_back(alphar[k] / beta[k], alphai[k] / beta[k]);
    }
  }
  ComplexVector values(static_cast<Eigen::Index>(finite.size()));
  for (size_t k = 0; k < finite.size(); ++k)
  {
    values(static_cast<Eigen::Index>(k)) = finite[k];
  }
  return sortedSpectrum(values);
}

/// Finite zeros of the pencil [G0 + s G1, N0] (p rows, n2 + m2 columns, N0 constant) by AG08BD on the
/// descriptor system (A - s E, B) = (G0 + s G1, N0) with no outputs; normal_rank is the normal rank of the
/// pencil. Inputs already validated.
ZerosResult zerosOfDescriptorPencil(const Matrix& g0, const Matrix& g1, const Matrix& n0)
{
  ZerosResult result;
  const int l = static_cast<int>(g0.rows()), n = static_cast<int>(g0.cols()), m = static_cast<int>(n0.cols());
  const int p = 0, ld = std::max(1, l), ldc = 1, ldd = 1;
  std::vector<double> a_f = fortranArray(g0, ld, n), e_f = fortranArray(-g1, ld, n), b_f = fortranArray(n0, ld, m);
  std::vector<double> c_f(static_cast<size_t>(std::max(1, n)), 0.0), d_f(static_cast<size_t>(std::max(1, m)), 0.0);
  std::vector<int> infz(static_cast<size_t>(n + 1)), kronr(static_cast<size_t>(n + m + 1)),
      infe(static_cast<size_t>(1 + std::min(l + p, n + m))), kronl(static_cast<size_t>(l + p + 1)),
      iwork(static_cast<size_t>(n + std::max(1, m)));
  const double tol = 0.0;  // SLICOT default, (L + P)(N + M) eps
  int nfz = 0, nrank = 0, niz = 0, dinfz = 0, nkror = 0, ninfe = 0, nkrol = 0, info = 0;
  const int big = std::max(l + p, n + m);
  int ldwork = -1;
  double optimal = 0.0;
  ag08bd_("N", &l, &n, &m, &p, a_f.data(), &ld, e_f.data(), &ld, b_f.data(), &ld, c_f.data(), &ldc, d_f.data(), &ldd,
          &nfz, &nrank, &niz, &dinfz, &nkror, &ninfe, &nkrol, infz.data(), kronr.data(), infe.data(), kronl.data(),
          &tol, iwork.data(), &optimal, &ldwork, &info, 1);
  ldwork = std::max(big * (n + m) + std::max(1, 5 * big), static_cast<int>(optimal));
  std::vector<double> dwork(static_cast<size_t>(ldwork));
  info = 0;
  ag08bd_("N", &l, &n, &m, &p, a_f.data(), &ld, e_f.data(), &ld, b_f.data(), &ld, c_f.data(), &ldc, d_f.data(), &ldd,
          &nfz, &nrank, &niz, &dinfz, &nkror, &ninfe, &nkrol, infz.data(), kronr.data(), infe.data(), kronl.data(),
          &tol, iwork.data(), dwork.data(), &ldwork, &info, 1);
  if (info != 0)
  {
    result.message = "invariant zeros: SLICOT AG08BD failed (INFO = " + std::to_string(info) + ")";
    return result;
  }
  result.ok = true;
  result.normal_rank = nrank;
  if (nfz > 0)
  {
    result.zeros = regularPencilEigenvalues(fromFortran(a_f, ld, nfz, nfz), fromFortran(e_f, ld, nfz, nfz));
    if (result.zeros.size() != nfz)
    {
      result.ok = false;
      result.message = "invariant zeros: the eigenvalues of the reduced zero pencil could not be computed";
    }
  }
  return result;
}

/// Column of the single non-zero entry of each row of C, or an empty vector when C is not a selection of
/// distinct states (a row with zero or several non-zero entries, or two rows on the same state).
std::vector<int> selectedStates(const Matrix& c)
{
  std::vector<int> columns;
  std::vector<bool> used(static_cast<size_t>(c.cols()), false);
  for (Eigen::Index i = 0; i < c.rows(); ++i)
  {
    int column = -1;
    for (Eigen::Index j = 0; j < c.cols(); ++j)
    {
      if (c(i, j) != 0.0)
      {
        if (column >= 0)
        {
          return {};
        }
        column = static_cast<int>(j);
      }
    }
    if (column < 0 || used[static_cast<size_t>(column)])
    {
      return {};
    }
    used[static_cast<size_t>(column)] = true;
    columns.push_back(column);
  }
  return columns;
}

std::string zerosInputError(const Matrix& a, const Matrix& b, const Matrix& c)
{
  if (a.rows() != a.cols() || b.rows() != a.rows() || c.cols() != a.rows())
  {
    return "invariant zeros: inconsistent sizes A " + sizeText(a) + ", B " + sizeText(b) + ", C " + sizeText(c);
  }
  if (!a.allFinite() || !b.allFinite() || !c.allFinite())
  {
    return "invariant zeros: A, B or C contains NaN or Inf";
  }
  return "";
}
}  // namespace

ZerosResult computeInvariantZerosFullPencil(const Matrix& a, const Matrix& b, const Matrix& c)
{
  ZerosResult result;
  result.message = zerosInputError(a, b, c);
  if (!result.message.empty())
  {
    return result;
  }
  return zerosOfSystemPencil(a, b, c, Matrix::Zero(c.rows(), b.cols()));
}

namespace
{
/// computeInvariantZeros, with the elimination of the directly actuated unmeasured states optional (the
/// reference path computeInvariantZerosReducedPencil goes without it).
ZerosResult invariantZerosOfSelection(const Matrix& a, const Matrix& b, const Matrix& c, bool eliminate_inputs)
{
  ZerosResult result;
  result.message = zerosInputError(a, b, c);
  if (!result.message.empty())
  {
    return result;
  }
  const std::vector<int> measured = selectedStates(c);
  if (measured.empty())
  {
    return zerosOfSystemPencil(a, b, c, Matrix::Zero(c.rows(), b.cols()));
  }
  // C = diag(c_j) [x1 rows] with x1 the measured and x2 the unmeasured states. In the system pencil
  //   [sI - A11, -A12, -B1; -A21, sI - A22, -B2; diag(c), 0, 0]
  // the (unimodular) row operations with the block diag(c) clear the whole first column, so the pencil is
  // equivalent to diag(I, [sI - A22, -B2; A12, B1]): same finite zeros with the same multiplicities (Smith
  // form) and the same normal rank of the transfer matrix. Zero dynamics: y = 0 forces x1 = 0, hence A21 and
  // A11 drop out. AB08ND then works on n - p states instead of n.
  const Eigen::Index n = a.rows();
  std::vector<bool> is_measured(static_cast<size_t>(n), false);
  for (int column : measured)
  {
    is_measured[static_cast<size_t>(column)] = true;
  }
  std::vector<Eigen::Index> unmeasured;
  for (Eigen::Index j = 0; j < n; ++j)
  {
    if (!is_measured[static_cast<size_t>(j)])
    {
      unmeasured.push_back(j);
    }
  }
  const Eigen::Index n2 = static_cast<Eigen::Index>(unmeasured.size()), p = c.rows(), m = b.cols();
  Matrix a22(n2, n2), b2(n2, m), a12(p, n2), b1(p, m);
  for (Eigen::Index i = 0; i < n2; ++i)
  {
    for (Eigen::Index j = 0; j < n2; ++j)
    {
      a22(i, j) = a(unmeasured[static_cast<size_t>(i)], unmeasured[static_cast<size_t>(j)]);
    }
    b2.row(i) = b.row(unmeasured[static_cast<size_t>(i)]);
  }
  for (Eigen::Index i = 0; i < p; ++i)
  {
    const Eigen::Index state = measured[static_cast<size_t>(i)];
    for (Eigen::Index j = 0; j < n2; ++j)
    {
      a12(i, j) = a(state, unmeasured[static_cast<size_t>(j)]);
    }
    b1.row(i) = b.row(state);
  }
  if (n2 == 0)
  {
    // The reduced pencil is the constant matrix B1: no finite zeros; the transfer matrix is C (sI - A)^-1 B.
    result.ok = true;
    result.message.clear();
    result.normal_rank = m == 0 || p == 0 ? 0 : numericalRank(b1);
    return result;
  }
  const std::vector<int> actuating = eliminate_inputs ? selectedStates(b2) : std::vector<int>();
  if (actuating.empty())
  {
    return zerosOfSystemPencil(a22, b2, a12, b1);
  }
  // Every unmeasured state k is driven by an input of its own: row k of B2 is d_k e_j(k)' (distinct j(k)). In
  //   [sI - A22, -B2; A12, B1]
  // the columns j(k) then give u_j(k) = ((sI - A22) x2)_k / d_k, a unimodular (polynomial) column operation
  // that leaves diag(-D, G(s)) with G(s) = [A12 - G1 A22 + s G1, B1_rest], G1 = B1(:, j) D^-1 and B1_rest the
  // other input columns. Same finite zeros with the same multiplicities (Smith form), and normal rank n2 +
  // nrank G(s), so nrank G(s) is the transfer matrix's. G(s) has p rows and m columns instead of n2 + p and
  // n2 + m, and D^-1 is only a division by each row's single entry.
  std::vector<bool> is_actuating(static_cast<size_t>(m), false);
  Matrix g1(p, n2);
  for (Eigen::Index k = 0; k < n2; ++k)
  {
    const int column = actuating[static_cast<size_t>(k)];
    is_actuating[static_cast<size_t>(column)] = true;
    g1.col(k) = b1.col(column) / b2(k, column);
  }
  Matrix n0(p, m - n2);
  for (Eigen::Index j = 0, rest = 0; j < m; ++j)
  {
    if (!is_actuating[static_cast<size_t>(j)])
    {
      n0.col(rest++) = b1.col(j);
    }
  }
  Matrix g0 = a12;
  if (!a22.isZero(0.0))
  {
    g0.noalias() -= g1 * a22;
  }
  return zerosOfDescriptorPencil(g0, g1, n0);
}
}  // namespace

ZerosResult computeInvariantZeros(const Matrix& a, const Matrix& b, const Matrix& c)
{
  return invariantZerosOfSelection(a, b, c, true);
}

ZerosResult computeInvariantZerosReducedPencil(const Matrix& a, const Matrix& b, const Matrix& c)
{
  return invariantZerosOfSelection(a, b, c, false);
}

namespace
{
/// A shared compression is used for a robot only when V2(J, :) is clearly of full row rank (its smallest
/// singular value, a cosine of an angle between unit vectors, above this); otherwise that robot takes the
/// per-robot path, which decides the rank itself.
constexpr double SHARED_COMPRESSION_MIN_COSINE = 1e-6;

/// Indices in [0, n) that are not in `members` (a sorted or unsorted list of distinct indices).
std::vector<int> complementOf(const std::vector<int>& members, int n)
{
  std::vector<bool> in(static_cast<size_t>(n), false);
  for (int k : members)
  {
    in[static_cast<size_t>(k)] = true;
  }
  std::vector<int> out;
  for (int k = 0; k < n; ++k)
  {
    if (!in[static_cast<size_t>(k)])
    {
      out.push_back(k);
    }
  }
  return out;
}

Matrix submatrix(const Matrix& m, const std::vector<int>& rows, const std::vector<int>& cols)
{
  Matrix out(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
  for (size_t j = 0; j < cols.size(); ++j)
  {
    for (size_t i = 0; i < rows.size(); ++i)
    {
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = m(rows[i], cols[j]);
    }
  }
  return out;
}

/// Robot i's structure for the shared path: measured states (C_i a selection), the unmeasured ones, the input
/// column (global) driving each unmeasured state and its entry, and the remaining other-robot input columns.
struct SelectionStructure
{
  bool usable = false;
  std::vector<int> measured, unmeasured, actuating, rest;
  std::vector<double> actuating_entry;
};

SelectionStructure selectionStructure(const Matrix& b_all, const Matrix& c, const std::vector<int>& other_columns)
{
  SelectionStructure out;
  out.measured = selectedStates(c);
  if (out.measured.empty())
  {
    return out;
  }
  const int n = static_cast<int>(b_all.rows());
  out.unmeasured = complementOf(out.measured, n);
  std::vector<bool> used(static_cast<size_t>(b_all.cols()), false);
  for (int state : out.unmeasured)
  {
    int column = -1;
    for (int j : other_columns)
    {
      if (b_all(state, j) != 0.0)
      {
        if (column >= 0)
        {
          return out;
        }
        column = j;
      }
    }
    if (column < 0 || used[static_cast<size_t>(column)])
    {
      return out;
    }
    used[static_cast<size_t>(column)] = true;
    out.actuating.push_back(column);
    out.actuating_entry.push_back(b_all(state, column));
  }
  for (int j : other_columns)
  {
    if (!used[static_cast<size_t>(j)])
    {
      out.rest.push_back(j);
    }
  }
  out.usable = true;
  return out;
}
}  // namespace

std::vector<ZerosResult> computeInvariantZerosAll(const Matrix& a, const std::vector<Matrix>& b,
                                                  const std::vector<Matrix>& c)
{
  const size_t robots = b.size();
  const Eigen::Index n = a.rows();
  bool sizes_ok = robots > 0 && c.size() == robots && a.cols() == n;
  Eigen::Index m = 0;
  std::vector<Eigen::Index> offsets;
  for (size_t i = 0; i < robots && sizes_ok; ++i)
  {
    offsets.push_back(m);
    m += b[i].cols();
    sizes_ok = b[i].rows() == n && c[i].cols() == n;
  }
  if (!sizes_ok)
  {
    ZerosResult failed;
    failed.message = "invariant zeros: need as many C_i as B_i (at least one), all fitting a square A";
    return std::vector<ZerosResult>(std::max<size_t>(robots, 1), failed);
  }
  Matrix b_all(n, m);
  for (size_t i = 0; i < robots; ++i)
  {
    b_all.middleCols(offsets[i], b[i].cols()) = b[i];
  }
  std::vector<std::vector<int>> other_columns(robots);
  for (size_t i = 0; i < robots; ++i)
  {
    for (Eigen::Index j = 0; j < m; ++j)
    {
      if (j < offsets[i] || j >= offsets[i] + b[i].cols())
      {
        other_columns[i].push_back(static_cast<int>(j));
      }
    }
  }
  const std::vector<int> all_states = complementOf({}, static_cast<int>(n));
  std::vector<ZerosResult> results(robots);
  std::vector<bool> done(robots, false);
  const bool finite = a.allFinite() && b_all.allFinite() &&
                      std::all_of(c.begin(), c.end(), [](const Matrix& ci) { return ci.allFinite(); });
  std::vector<SelectionStructure> structure(robots);
  bool shared = finite && n > 0;
  for (size_t i = 0; i < robots && shared; ++i)
  {
    structure[i] = selectionStructure(b_all, c[i], other_columns[i]);
    shared = structure[i].usable && !structure[i].unmeasured.empty();
  }
  if (shared)
  {
    // Robot i's zeros are those of G_i(s) = [A(M_i, U_i) - G1 A22 + s G1, B(M_i, R_i)] (see
    // computeInvariantZeros; M_i measured, U_i unmeasured states, R_i the other robots' inputs that drive no
    // unmeasured state). Rows measured by every robot (h) are common: with Y = B(common rows, union of the R_i)
    // = U S V' and U2 its left null space, if B(private rows, R_i) = 0 and Y(:, R_i) has Y's rank r (V2 of full
    // row rank on the columns missing from R_i), the row operation diag(I, U') and a unimodular column
    // elimination with the invertible r x r block U1' Y(:, R_i) leave [G_i(private rows, x2); U2' G_i(common
    // rows, x2)]: same finite zeros, normal rank r less. One SVD of Y for all robots instead of compressing
    // the constant columns of every robot's pencil.
    std::vector<int> common;
    for (Eigen::Index state = 0; state < n; ++state)
    {
      bool everywhere = true;
      for (size_t i = 0; i < robots && everywhere; ++i)
      {
        everywhere =
            std::find(structure[i].measured.begin(), structure[i].measured.end(), state) != structure[i].measured.end();
      }
      if (everywhere)
      {
        common.push_back(static_cast<int>(state));
      }
    }
    std::vector<int> union_rest;
    {
      std::vector<bool> in(static_cast<size_t>(m), false);
      for (const auto& s : structure)
      {
        for (int j : s.rest)
        {
          in[static_cast<size_t>(j)] = true;
        }
      }
      for (Eigen::Index j = 0; j < m; ++j)
      {
        if (in[static_cast<size_t>(j)])
        {
          union_rest.push_back(static_cast<int>(j));
        }
      }
    }
    const Matrix y = submatrix(b_all, common, union_rest);
    Eigen::BDCSVD<Matrix> svd(y, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const int rank_y = y.size() == 0 ? 0 : rankFromSingularValues(svd.singularValues(), DEFAULT_RANK_TOLERANCE);
    const Matrix u2 = svd.matrixU().rightCols(y.rows() - rank_y);
    const Matrix v2 = svd.matrixV().rightCols(y.cols() - rank_y);
    const Matrix u2t_a = u2.transpose() * submatrix(a, common, all_states);
    const Matrix u2t_b = u2.transpose() * submatrix(b_all, common, complementOf({}, static_cast<int>(m)));
    std::vector<int> position_in_union(static_cast<size_t>(m), -1);
    for (size_t k = 0; k < union_rest.size(); ++k)
    {
      position_in_union[static_cast<size_t>(union_rest[k])] = static_cast<int>(k);
    }
    for (size_t i = 0; i < robots; ++i)
    {
      const SelectionStructure& s = structure[i];
      std::vector<int> private_rows;
      for (int state : s.measured)
      {
        if (!std::binary_search(common.begin(), common.end(), state))
        {
          private_rows.push_back(state);
        }
      }
      bool fits = submatrix(b_all, private_rows, s.rest).isZero(0.0);
      // Columns of the union missing from R_i: V2 must have full row rank there.
      std::vector<bool> in_rest(static_cast<size_t>(m), false);
      for (int j : s.rest)
      {
        in_rest[static_cast<size_t>(j)] = true;
      }
      std::vector<int> missing;
      for (int j : union_rest)
      {
        if (!in_rest[static_cast<size_t>(j)])
        {
          missing.push_back(position_in_union[static_cast<size_t>(j)]);
        }
      }
      if (fits && !missing.empty())
      {
        if (static_cast<Eigen::Index>(missing.size()) > v2.cols())
        {
          fits = false;
        }
        else
        {
          const Vector cosines =
              Eigen::JacobiSVD<Matrix>(submatrix(v2, missing, complementOf({}, static_cast<int>(v2.cols()))))
                  .singularValues();
          fits = cosines.size() == static_cast<Eigen::Index>(missing.size()) &&
                 cosines.minCoeff() > SHARED_COMPRESSION_MIN_COSINE;
        }
      }
      if (!fits)
      {
        continue;
      }
      const Eigen::Index n2 = static_cast<Eigen::Index>(s.unmeasured.size());
      const Eigen::Index rows = static_cast<Eigen::Index>(private_rows.size()) + u2.cols();
      Matrix g1(rows, n2), g0(rows, n2);
      const Matrix a22 = submatrix(a, s.unmeasured, s.unmeasured);
      for (Eigen::Index k = 0; k < n2; ++k)
      {
        const int column = s.actuating[static_cast<size_t>(k)], state = s.unmeasured[static_cast<size_t>(k)];
        const double entry = s.actuating_entry[static_cast<size_t>(k)];
        for (size_t r = 0; r < private_rows.size(); ++r)
        {
          g1(static_cast<Eigen::Index>(r), k) = b_all(private_rows[r], column) / entry;
          g0(static_cast<Eigen::Index>(r), k) = a(private_rows[r], state);
        }
        g1.col(k).tail(u2.cols()) = u2t_b.col(column) / entry;
        g0.col(k).tail(u2.cols()) = u2t_a.col(state);
      }
      if (!a22.isZero(0.0))
      {
        g0.noalias() -= g1 * a22;
      }
      results[i] = zerosOfDescriptorPencil(g0, g1, Matrix(rows, 0));
      results[i].normal_rank += rank_y;
      done[i] = results[i].ok;
    }
  }
  for (size_t i = 0; i < robots; ++i)
  {
    if (!done[i])
    {
      results[i] = computeInvariantZeros(a, submatrix(b_all, all_states, other_columns[i]), c[i]);
    }
  }
  return results;
}

ComplexVector invariantZeros(const Matrix& a, const Matrix& b, const Matrix& c)
{
  return computeInvariantZeros(a, b, c).zeros;
}

}  // namespace observer_design
