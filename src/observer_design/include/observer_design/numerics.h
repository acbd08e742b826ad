// Control numerics for the decentralised functional observer design: ROS-free, Eigen + SLICOT + Ceres.
//
// Conventions (docs/observer_design.md): state feedback is u = F x, so the closed loop is A + B F
// (SLICOT SB01BD's convention; scipy/MATLAB return K for A - B K, F = -K). Robot i's observer is
//   z_i' = E_i z_i + L_i B_i u_i + G_i y_i,   u_i = K_i z_i + W_i y_i,   y_i = C_i S,
// exact when (20) G C - L A + E L = 0, (21) L B_ri = 0, (22) F_i = K L + W C.
#ifndef OBSERVER_DESIGN_NUMERICS_H
#define OBSERVER_DESIGN_NUMERICS_H

#include <Eigen/Dense>

#include <complex>
#include <string>
#include <vector>

namespace observer_design
{
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
using ComplexVector = Eigen::VectorXcd;

/// Relative rank tolerance used throughout: sigma <= tol * sigma_max counts as zero.
constexpr double DEFAULT_RANK_TOLERANCE = 1e-9;

/// Count of singular values (in decreasing order) above relative_tolerance * sigma_max; 0 when there are none
/// or sigma_max is 0 (or NaN).
int rankFromSingularValues(const Vector& singular_values, double relative_tolerance = DEFAULT_RANK_TOLERANCE);

/// Numerical rank from a rank-revealing decomposition (SVD or COD), relative tolerance.
/// Returns -1 for a matrix with NaN or Inf entries.
int numericalRank(const Matrix& m, double relative_tolerance = DEFAULT_RANK_TOLERANCE);

/// Rank of the controllability matrix computed by an orthogonal staircase (never by powers of A).
/// Returns -1 for non-finite or inconsistently sized input.
int controllabilityRank(const Matrix& a, const Matrix& b, double relative_tolerance = DEFAULT_RANK_TOLERANCE);

/// Relative residual tolerance below which an observer counts as exact (see residualsAreExact).
constexpr double DEFAULT_EXACT_TOLERANCE = 1e-9;

/// Moore-Penrose pseudo-inverse by SVD; singular values <= tol * sigma_max are treated as zero.
Matrix pseudoInverse(const Matrix& m, double relative_tolerance = DEFAULT_RANK_TOLERANCE);

struct FeedbackResult
{
  bool ok = false;
  std::string message;                    ///< why it failed, or what was done (e.g. "B compressed from rank 4 to 3")
  Matrix F;                               ///< u = F x
  Matrix P;                               ///< Riccati solution (LQR only, else empty)
  ComplexVector closed_loop_eigenvalues;  ///< sortedEigenvalues(A + B F) when it was computed (LQR), else empty
};

/// Continuous LQR, minimising int x'Qx + u'Ru, via SLICOT SB02OD. Accepts a rank-deficient B (R > 0).
FeedbackResult solveLqr(const Matrix& a, const Matrix& b, const Matrix& q, const Matrix& r);

/// Pole placement with u = F x via SLICOT SB01BD, robust to a rank-deficient B (input compressed first).
/// `poles` must be closed under conjugation; its size must equal the state dimension.
FeedbackResult placePoles(const Matrix& a, const Matrix& b, const ComplexVector& poles);

/// Invariant zeros of the (square or not) system (A, B, C, 0), via SLICOT AB08ND. Infinite zeros are dropped.
/// Returns an empty vector for invalid input (use computeInvariantZeros for the reason).
ComplexVector invariantZeros(const Matrix& a, const Matrix& b, const Matrix& c);

struct ZerosResult
{
  bool ok = false;
  std::string message;  ///< why it failed
  ComplexVector zeros;  ///< finite invariant zeros, sorted by real part, then imaginary part
  int normal_rank = 0;  ///< normal rank of the transfer matrix C (sI - A)^-1 B
};

/// invariantZeros with input validation and a reason on failure. When C selects distinct states (one non-zero
/// per row), the zeros are those of the equivalent system of the unmeasured states only, (A22, B2, A12, B1)
/// with feedthrough B1: same finite zeros and multiplicities, n - p instead of n states. When moreover every
/// unmeasured state is driven by an input of its own (B2 selects distinct inputs, one non-zero per row, as in
/// the platoon models), those inputs are eliminated too and AG08BD works on the p x m pencil
/// [A12 - G1 A22 + s G1, B1_rest] (G1 = B1's actuating columns scaled by B2's entries). Otherwise AB08ND on
/// the reduced system, or on the full pencil when C is not a selection.
ZerosResult computeInvariantZeros(const Matrix& a, const Matrix& b, const Matrix& c);

/// computeInvariantZeros(A, B_rest_i, C_i) for every robot i of one plant (B_rest_i = the other robots' inputs,
/// b[i] robot i's, c[i] its outputs), same zeros and normal ranks to rounding. When every C_i is a selection,
/// every unmeasured state is driven by an input of its own, and the remaining inputs act on the states that
/// every robot measures only (the platoon models), the constant columns of all robots' pencils are compressed
/// with one SVD and AG08BD works on a (private + k - rank) x (unmeasured) pencil per robot; any robot that does
/// not fit takes computeInvariantZeros. One failed result per robot (at least one) for inconsistent sizes.
std::vector<ZerosResult> computeInvariantZerosAll(const Matrix& a, const std::vector<Matrix>& b,
                                                  const std::vector<Matrix>& c);

/// Reference path: AB08ND on the reduced system (A22, B2, A12, B1) for a selection C (no input elimination),
/// the full pencil otherwise.
ZerosResult computeInvariantZerosReducedPencil(const Matrix& a, const Matrix& b, const Matrix& c);

/// Reference path: AB08ND on the full (n + p) x (n + m) system pencil, whatever C is.
ZerosResult computeInvariantZerosFullPencil(const Matrix& a, const Matrix& b, const Matrix& c);

/// Decentralised fixed modes of (A, {B_i}, {C_i}) among the eigenvalues of A.
/// N <= 12: Anderson-Clements rank test over all partitions; beyond: random block-diagonal output feedback.
/// Each distinct fixed eigenvalue is listed once (conjugates both); empty for invalid input.
ComplexVector decentralizedFixedModes(const Matrix& a, const std::vector<Matrix>& b, const std::vector<Matrix>& c);

struct FixedModesResult
{
  bool ok = false;
  std::string message;        ///< method used, or why it failed
  ComplexVector fixed_modes;  ///< as decentralizedFixedModes
};

/// decentralizedFixedModes with input validation and a reason on failure. `max_rank_test_stations` selects
/// the exhaustive rank test up to that many stations (2^N partitions); `seed` drives the random gains beyond.
FixedModesResult computeDecentralizedFixedModes(const Matrix& a, const std::vector<Matrix>& b,
                                                const std::vector<Matrix>& c, int max_rank_test_stations = 12,
                                                unsigned seed = 1);

/// One robot's functional observer; order 0 is valid (then E, L, G, K are empty and u_i = W y_i).
struct FunctionalObserver
{
  int order = 0;
  Matrix E, L, G, K, W;
};

struct ObserverResiduals
{
  double residual_20 = 0.0;  ///< ||G C - L A + E L||_F
  double residual_21 = 0.0;  ///< ||L B_ri||_F
  double residual_22 = 0.0;  ///< ||F_i - K L - W C||_F
};

/// What robot i's observer is designed against.
struct RobotProblem
{
  Matrix A;       ///< n x n
  Matrix B_own;   ///< n x m_i, robot i's inputs
  Matrix B_rest;  ///< n x (m - m_i), every other robot's inputs
  Matrix C;       ///< r_i x n
  Matrix F_i;     ///< m_i x n, robot i's rows of F
};

/// Frobenius norms of (20)-(22). All three are +inf when the observer's sizes do not fit the problem.
ObserverResiduals observerResiduals(const RobotProblem& problem, const FunctionalObserver& observer);

/// Empty if the problem is well formed (consistent sizes, finite entries), else the reason.
std::string validateRobotProblem(const RobotProblem& problem);

/// True when every residual is at most relative_tolerance times (1 + the size of the terms it compares), e.g.
/// ||F_i - K L - W C|| <= tol (1 + ||F_i|| + ||K|| ||L|| + ||W|| ||C||).
bool residualsAreExact(const RobotProblem& problem, const FunctionalObserver& observer,
                       const ObserverResiduals& residuals, double relative_tolerance = DEFAULT_EXACT_TOLERANCE);

struct ObserverResult
{
  bool ok = false;
  bool exact = false;
  std::string method;   ///< "polewise", "kronecker", "approximate", "given"
  std::string message;  ///< reason for failure, or notes
  FunctionalObserver observer;
  ObserverResiduals residuals;
};

/// Exact, minimal-order pole-wise synthesis (docs/observer_design.md, minimal order): stable invariant zeros first,
/// then `extra_poles` (offered besides the zeros). Fails with a reason when no exact observer exists.
ObserverResult synthesizePolewise(const RobotProblem& problem, const std::vector<std::complex<double>>& extra_poles,
                                  double relative_tolerance = DEFAULT_RANK_TOLERANCE);

/// synthesizePolewise for every robot of one plant at once, sharing the decompositions common to all robots
/// (the SVD of the full B = [B_1 .. B_N]); much faster for large N, same results. `f` is the global feedback
/// (sum m_i rows in robot order, u = F x); b[i] and c[i] are robot i's input and output matrices.
/// Invalid input gives one failed result per robot (or a single one if even the robot count is unusable).
std::vector<ObserverResult> synthesizePolewiseAll(const Matrix& a, const std::vector<Matrix>& b,
                                                  const std::vector<Matrix>& c, const Matrix& f,
                                                  const std::vector<std::complex<double>>& extra_poles,
                                                  double relative_tolerance = DEFAULT_RANK_TOLERANCE);

/// The paper's linear system (23) with E and K fixed (Kronecker form, section 4.1). Exact or fails.
ObserverResult synthesizeKronecker(const RobotProblem& problem, const Matrix& e, const Matrix& k,
                                   double relative_tolerance = DEFAULT_RANK_TOLERANCE);

/// Approximate synthesis with Ceres (section 4.3): bilinear residuals, gauge ||L P_perp||^2 = p, E fixed.
ObserverResult synthesizeApproximate(const RobotProblem& problem, const Matrix& e, int random_starts = 10,
                                     unsigned seed = 1);

struct ClosedLoop
{
  Matrix M;                   ///< plant + all observers, (n + sum p_i) square
  ComplexVector eigenvalues;  ///< sorted by real part, then imaginary part
  double spectral_abscissa = 0.0;
  bool ok = false;      ///< false for inconsistent sizes or non-finite input (then M is empty)
  std::string message;  ///< why it failed
};

/// Full closed loop of the plant and every robot's observer (section 4.4).
ClosedLoop closedLoop(const Matrix& a, const std::vector<Matrix>& b, const std::vector<Matrix>& c,
                      const std::vector<FunctionalObserver>& observers);

/// Largest distance of an optimal one-to-one matching between two spectra (same size); +inf if sizes differ.
double spectrumDistance(const ComplexVector& x, const ComplexVector& y);

/// Eigenvalues of a real square matrix, sorted by real part, then imaginary part. Empty if not square or
/// not finite.
ComplexVector sortedEigenvalues(const Matrix& m);

/// Sorts a spectrum by real part, then imaginary part (the order used throughout).
ComplexVector sortedSpectrum(const ComplexVector& values);

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_NUMERICS_H
