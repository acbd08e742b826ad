// The design pipeline, one function per stage: model, structure checks, global feedback F, observers,
// closed-loop verification, design file content. The report text lives in report.cpp.
#include <observer_design/pipeline.h>
#include <observer_design/report.h>

#include "report_text.h"

#include <formation_design/track.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace observer_design
{
namespace
{
using Clock = std::chrono::steady_clock;
using formation_design::ControlMode;
using formation_design::Track;
using internal::formatComplexNumber;
using internal::formatNumber;

/// Absolute threshold on the singular values of N_J in rankWithoutColumns: they are cosines of angles between
/// unit vectors, so they lie in [0, 1] whatever the scale of B, and rounding leaves them near 1e-15.
constexpr double KERNEL_COSINE_THRESHOLD = 1e-8;

/// Order of the observers that the fixed-E fallbacks (Kronecker, approximate) look for: the paper's p_i = 2.
constexpr int FALLBACK_OBSERVER_ORDER = 2;

/// Default observer poles sit at -FIRST_DEFAULT_POLE_FACTOR, -(FIRST_DEFAULT_POLE_FACTOR + 1), ... times the
/// fastest controller rate: three times faster than the closed loop, so the estimate converges first.
constexpr int FIRST_DEFAULT_POLE_FACTOR = 3;

/// Lower bound of the rate used for the default observer poles [1/s], so a very slow controller still gets
/// observer poles of at least -FIRST_DEFAULT_POLE_FACTOR.
constexpr double MIN_CONTROLLER_RATE = 1.0;

/// Measures stages into outcome.timings.
class StageTimer
{
public:
  explicit StageTimer(DesignOutcome* outcome) : outcome_(outcome), start_(Clock::now()), total_start_(start_) {}
  void finish(const std::string& stage)
  {
    const auto now = Clock::now();
    outcome_->timings.push_back({stage, std::chrono::duration<double>(now - start_).count()});
    outcome_->total_seconds = std::chrono::duration<double>(now - total_start_).count();
    start_ = now;
  }

private:
  DesignOutcome* outcome_;
  Clock::time_point start_;
  Clock::time_point total_start_;
};

/// Marks the outcome infeasible with `reason`; returns false so that a stage can `return infeasible(...)`.
bool infeasible(DesignOutcome* out, const std::string& reason)
{
  out->status = DesignStatus::INFEASIBLE;
  out->reason = reason;
  return false;
}

/// rank(X without the columns `removed`) from X's SVD: rank - |J| + rank(N_J), N a basis of ker X. The
/// singular values of N_J are cosines of the angles between span(e_J) and ker X, so an absolute threshold fits.
int rankWithoutColumns(const Matrix& v, int rank, const std::vector<int>& removed)
{
  const int m = static_cast<int>(v.rows());
  const int nullity = m - rank;
  if (nullity == 0)
  {
    return rank - static_cast<int>(removed.size());
  }
  Matrix nj(removed.size(), nullity);
  for (size_t t = 0; t < removed.size(); ++t)
  {
    nj.row(static_cast<Eigen::Index>(t)) = v.row(removed[t]).tail(nullity);
  }
  const Vector sigma = Eigen::JacobiSVD<Matrix>(nj).singularValues();
  int dependent = 0;
  for (int s = 0; s < sigma.size(); ++s)
  {
    dependent += sigma(s) > KERNEL_COSINE_THRESHOLD ? 1 : 0;
  }
  return rank - static_cast<int>(removed.size()) + dependent;
}

/// Observer dynamics for the fixed-E methods: stable invariant zeros first, then the extra poles, then
/// defaults well left of the controller's poles; complex pairs become real 2 x 2 blocks.
Matrix chooseObserverDynamics(const ComplexVector& zeros, const std::vector<std::complex<double>>& extra,
                              const ComplexVector& controller_poles, int order)
{
  std::vector<std::complex<double>> candidates;
  for (int z = 0; z < zeros.size(); ++z)
  {
    if (zeros(z).real() < 0.0 && zeros(z).imag() >= 0.0)
    {
      candidates.push_back(zeros(z));
    }
  }
  for (const auto& e : extra)
  {
    if (e.imag() >= 0.0)
    {
      candidates.push_back(e);
    }
  }
  double fastest = MIN_CONTROLLER_RATE;
  for (int i = 0; i < controller_poles.size(); ++i)
  {
    fastest = std::max(fastest, std::abs(controller_poles(i).real()));
  }
  for (int factor = FIRST_DEFAULT_POLE_FACTOR; factor <= FIRST_DEFAULT_POLE_FACTOR + order; ++factor)
  {
    candidates.push_back(-factor * fastest);
  }
  Matrix e = Matrix::Zero(order, order);
  int filled = 0;
  for (const auto& c : candidates)
  {
    if (filled == order)
    {
      break;
    }
    if (c.imag() == 0.0)
    {
      e(filled, filled) = c.real();
      ++filled;
    }
    else if (filled + 2 <= order)
    {
      e.block(filled, filled, 2, 2) << c.real(), -c.imag(), c.imag(), c.real();
      filled += 2;
    }
  }
  return e;
}

/// Empty observer matrices get their documented shapes (p = 0: L is 0 x n, K is 2 x 0, ...).
FunctionalObserver normalized(FunctionalObserver o, int n, int r)
{
  const int p = o.order;
  if (p == 0)
  {
    o.E = Matrix(0, 0);
    o.L = Matrix(0, n);
    o.G = Matrix(0, r);
    o.K = Matrix(2, 0);
  }
  if (o.W.size() == 0)
  {
    o.W = Matrix::Zero(2, r);
  }
  return o;
}

ComplexVector toComplexVector(const std::vector<std::complex<double>>& values)
{
  ComplexVector v(values.size());
  for (size_t i = 0; i < values.size(); ++i)
  {
    v(static_cast<Eigen::Index>(i)) = values[i];
  }
  return v;
}

// --- Stage: the problem and its model.

/// What the report says about the problem before any numbers are computed.
void describeProblem(const FormationSpec& spec, DesignOutcome* out)
{
  out->name = spec.name;
  out->robots = spec.robots;
  out->platoon_description = internal::describePlatoonFunctions(spec.platoon_functions);
  out->controller_method = toString(spec.controller.method);
  out->observer_method = toString(spec.observer.method);
}

/// H of the platoon functions: generated from the tree, or as given.
Matrix platoonFunctionMatrix(const FormationSpec& spec)
{
  const PlatoonFunctions& pf = spec.platoon_functions;
  return pf.generated ? generatedPlatoonH(spec.numRobots(), pf.edges, pf.alpha, pf.beta) : pf.H;
}

void recordSizes(const PlatoonModel& model, DesignOutcome* out)
{
  out->n = model.stateDimension();
  out->k = model.num_functions;
  out->m = 2 * model.num_robots;
}

// --- Stage: structure checks (ranks, invariant zeros, decentralized fixed modes).

/// rank B, rank ctrb(A, B) and, per robot, rank B_ri, rank C_i B_ri and the matching condition.
void checkRanks(const PlatoonModel& model, const Matrix& B, DesignOutcome* out)
{
  Eigen::BDCSVD<Matrix> svd_b(B, Eigen::ComputeFullV);
  out->rank_B = rankFromSingularValues(svd_b.singularValues(), DEFAULT_RANK_TOLERANCE);
  out->controllability_rank = controllabilityRank(model.A, B);
  const Matrix b_h = B.bottomRows(out->k);  // C_i B = [row i of B; B_h] and row i of B_ri is zero
  Eigen::BDCSVD<Matrix> svd_bh(b_h, Eigen::ComputeFullV);
  const int rank_bh = rankFromSingularValues(svd_bh.singularValues(), DEFAULT_RANK_TOLERANCE);
  out->structure.resize(model.num_robots);
  for (int i = 0; i < model.num_robots; ++i)
  {
    RobotStructure& s = out->structure[i];
    const std::vector<int> own = {2 * i, 2 * i + 1};
    s.rank_B = rankWithoutColumns(svd_b.matrixV(), out->rank_B, own);
    s.rank_CB = rankWithoutColumns(svd_bh.matrixV(), rank_bh, own);
    s.matching = s.rank_CB == s.rank_B;
  }
}

/// Invariant zeros of (A, B_ri, C_i) for every robot.
void computeZeros(const PlatoonModel& model, DesignOutcome* out)
{
  const std::vector<ZerosResult> all = computeInvariantZerosAll(model.A, model.B, model.C);
  for (int i = 0; i < model.num_robots; ++i)
  {
    RobotStructure& s = out->structure[i];
    const ZerosResult& zeros = all[static_cast<size_t>(i)];
    s.zeros_ok = zeros.ok;
    s.zeros = zeros.zeros;
    s.zeros_message = zeros.message;
  }
}

void checkFixedModes(const PlatoonModel& model, const DesignOptions& options, DesignOutcome* out)
{
  const FixedModesResult fixed =
      computeDecentralizedFixedModes(model.A, model.B, model.C, options.max_rank_test_robots, options.seed);
  out->fixed_modes_checked = fixed.ok;
  out->fixed_modes_message = fixed.message;
  out->fixed_modes = fixed.fixed_modes;
}

/// False (with the reason) when the structure rules out every stable design: an uncontrollable plant, an
/// unstable decentralized fixed mode, or beta <= 0 (unstable invariant zero -a/beta, docs/observer_design.md).
bool structureAdmitsDesign(const FormationSpec& spec, DesignOutcome* out)
{
  if (out->controllability_rank < out->n)
  {
    return infeasible(out, "uncontrollable: rank ctrb(A, B) = " + std::to_string(out->controllability_rank) +
                               " < n = " + std::to_string(out->n) +
                               ", so no state feedback u = F S can stabilise every state");
  }
  if (!out->fixed_modes_checked)
  {
    return infeasible(out, "decentralized fixed modes could not be computed: " + out->fixed_modes_message);
  }
  for (int f = 0; f < out->fixed_modes.size(); ++f)
  {
    if (out->fixed_modes(f).real() >= 0.0)
    {
      return infeasible(out, "decentralized fixed mode at " + formatComplexNumber(out->fixed_modes(f)) +
                                 ": no decentralized controller (observers included) can move it "
                                 "into the left half plane");
    }
  }
  const PlatoonFunctions& pf = spec.platoon_functions;
  if (pf.generated && pf.beta <= 0.0)
  {
    std::string zeros;
    for (int i = 0; i < spec.numRobots() && zeros.empty(); ++i)
    {
      zeros = formatSpectrum(out->structure[i].zeros);
    }
    return infeasible(out, "platoon_functions.beta = " + formatNumber(pf.beta) +
                               " <= 0: the look-ahead point must be ahead of the axle. beta < 0 puts the observers' "
                               "invariant zero -a/beta = " +
                               formatNumber(pf.beta < 0.0 ? -spec.nominal_speed / pf.beta : INFINITY) +
                               " in the right half plane and beta = 0 breaks the matching condition, so no stable "
                               "exact observer exists (zeros of robot 1: " +
                               zeros + ")");
  }
  return true;
}

// --- Stage: the global feedback F (u = F S, closed loop A + B F).

/// F by the spec's method, eig(A + B F) and the distance to the expected poles. False when the solver fails.
bool designController(const ControllerSpec& c, const PlatoonModel& model, const Matrix& B, Matrix* F,
                      DesignOutcome* out)
{
  if (c.method == ControllerMethod::LQR)
  {
    const Matrix q = c.q_diagonal.asDiagonal();
    Matrix rr = Matrix::Zero(out->m, out->m);
    for (int i = 0; i < model.num_robots; ++i)
    {
      const auto row = 2 * static_cast<Eigen::Index>(i);
      rr(row, row) = c.r[i][0];
      rr(row + 1, row + 1) = c.r[i][1];
    }
    const FeedbackResult lqr = solveLqr(model.A, B, q, rr);
    out->controller_message = lqr.message;
    if (!lqr.ok)
    {
      return infeasible(out, "LQR failed: " + lqr.message);
    }
    *F = lqr.F;
    out->controller_eigenvalues = lqr.closed_loop_eigenvalues;  // sortedEigenvalues(A + B F), computed once
  }
  else if (c.method == ControllerMethod::POLES)
  {
    const FeedbackResult placed = placePoles(model.A, B, toComplexVector(c.poles));
    out->controller_message = placed.message;
    if (!placed.ok)
    {
      return infeasible(out, "pole placement failed: " + placed.message);
    }
    *F = placed.F;
  }
  else
  {
    *F = c.F;
    out->controller_message = "F as given in the spec";
  }
  if (out->controller_eigenvalues.size() == 0)
  {
    out->controller_eigenvalues = sortedEigenvalues(model.A + B * *F);
  }
  if (!c.expected_poles.empty())
  {
    out->expected_poles_distance =
        spectrumDistance(sortedSpectrum(toComplexVector(c.expected_poles)), out->controller_eigenvalues);
  }
  return true;
}

/// False (with the reason) unless A + B F is stable and matches the expected poles, if any.
bool controllerAcceptable(DesignOutcome* out)
{
  double controller_abscissa = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < out->controller_eigenvalues.size(); ++i)
  {
    controller_abscissa = std::max(controller_abscissa, out->controller_eigenvalues(i).real());
  }
  if (out->controller_eigenvalues.size() != out->n || !(controller_abscissa < 0.0))
  {
    return infeasible(
        out, "the feedback F does not stabilise the plant: max Re eig(A + B F) = " + formatNumber(controller_abscissa) +
                 " (eigenvalues " + formatSpectrum(out->controller_eigenvalues) + ")");
  }
  if (out->expected_poles_distance > EXPECTED_POLES_TOLERANCE)
  {
    return infeasible(out, "controller.expected_poles do not match eig(A + B F): the largest deviation is " +
                               formatNumber(out->expected_poles_distance) + " > " +
                               formatNumber(EXPECTED_POLES_TOLERANCE) +
                               " (eig(A + B F) = " + formatSpectrum(out->controller_eigenvalues) + ")");
  }
  return true;
}

// --- Stage: one observer per robot.

/// Observer method `given`: the stated observers, checked against (20)-(22).
void adoptGivenObservers(const FormationSpec& spec, const PlatoonModel& model, const Matrix& F, DesignOutcome* out)
{
  const ObserverSpec& os = spec.observer;
  const int r = 1 + out->k;
  out->given_checked = true;
  out->given_check = checkGivenObservers(model, F, spec.robots, os.given);
  for (int i = 0; i < spec.numRobots(); ++i)
  {
    RobotDesign& rd = out->observers[i];
    const RobotGivenCheck& check = out->given_check.robots[i];
    rd.result.ok = true;
    rd.result.method = "given";
    rd.result.observer = normalized(check.stated, out->n, r);
    rd.result.residuals = check.stated_residuals;
    rd.result.exact = check.stated_exact;
    rd.result.message = check.e_source;
    rd.attempts.push_back(std::string("given (") + os.given_source +
                          "): " + (check.stated_exact ? "consistent with (20)-(22)" : "violates (20)-(22)"));
  }
}

/// Robot i's observer by the fallbacks for a fixed E (Kronecker, then approximate), as far as the observer
/// method allows; every attempt is recorded. False when none succeeded.
bool synthesizeWithFixedDynamics(const FormationSpec& spec, const PlatoonModel& model, const Matrix& F, int i,
                                 const DesignOptions& options, DesignOutcome* out)
{
  const ObserverSpec& os = spec.observer;
  RobotDesign& rd = out->observers[i];
  const RobotProblem problem = model.robotProblem(i, F);
  const Matrix e_fixed = chooseObserverDynamics(out->structure[i].zeros, os.extra_poles, out->controller_eigenvalues,
                                                FALLBACK_OBSERVER_ORDER);
  if (os.method != ObserverMethod::APPROXIMATE)
  {
    const ObserverResult kr = synthesizeKronecker(problem, e_fixed, Matrix::Identity(2, FALLBACK_OBSERVER_ORDER));
    rd.attempts.push_back("kronecker (E = diag(" + formatSpectrum(sortedEigenvalues(e_fixed)) +
                          "), K = I): " + (kr.ok ? "exact" : "failed: " + kr.message));
    if (kr.ok)
    {
      rd.result = kr;
      return true;
    }
  }
  if (os.method != ObserverMethod::EXACT)
  {
    const ObserverResult ap =
        synthesizeApproximate(problem, e_fixed, options.approximate_starts, options.seed + static_cast<unsigned>(i));
    rd.attempts.push_back("approximate (Ceres, E = diag(" + formatSpectrum(sortedEigenvalues(e_fixed)) +
                          ")): " + (ap.ok ? "" : "failed: ") + ap.message);
    if (ap.ok)
    {
      rd.result = ap;
      return true;
    }
  }
  return false;
}

/// Observer methods auto/exact/approximate: the exact pole-wise design for all robots at once (auto, exact),
/// then per robot the fixed-E fallbacks. False (with the attempts in the reason) at the first robot without one.
bool synthesizeObservers(const FormationSpec& spec, const PlatoonModel& model, const Matrix& F,
                         const DesignOptions& options, DesignOutcome* out)
{
  const ObserverSpec& os = spec.observer;
  std::vector<ObserverResult> polewise;
  if (os.method == ObserverMethod::AUTO || os.method == ObserverMethod::EXACT)
  {
    polewise = synthesizePolewiseAll(model.A, model.B, model.C, F, os.extra_poles);
  }
  for (int i = 0; i < spec.numRobots(); ++i)
  {
    RobotDesign& rd = out->observers[i];
    bool done = false;
    if (i < static_cast<int>(polewise.size()))
    {
      const ObserverResult& pw = polewise[i];
      rd.attempts.push_back("polewise: " + std::string(pw.ok ? "exact, order " + std::to_string(pw.observer.order) :
                                                               "no exact observer: " + pw.message));
      if (pw.ok)
      {
        rd.result = pw;
        done = true;
      }
    }
    if (!done && !synthesizeWithFixedDynamics(spec, model, F, i, options, out))
    {
      std::string tried;
      for (const auto& a : rd.attempts)
      {
        tried += "\n    " + a;
      }
      return infeasible(out, "no observer for " + spec.robots[i] + " (observer method " + toString(os.method) +
                                 "):" + tried);
    }
    rd.result.observer = normalized(rd.result.observer, out->n, 1 + out->k);
  }
  return true;
}

/// Every robot's observer and its poles eig(E_i). False (with the reason) when a robot has none.
bool designObservers(const FormationSpec& spec, const PlatoonModel& model, const Matrix& F,
                     const DesignOptions& options, DesignOutcome* out)
{
  out->observers.resize(spec.numRobots());
  if (spec.observer.method == ObserverMethod::GIVEN)
  {
    adoptGivenObservers(spec, model, F, out);
  }
  else if (!synthesizeObservers(spec, model, F, options, out))
  {
    return false;
  }
  for (auto& rd : out->observers)
  {
    rd.poles = rd.result.observer.order > 0 ? sortedEigenvalues(rd.result.observer.E) : ComplexVector(0);
  }
  return true;
}

bool allObserversExact(const DesignOutcome& out)
{
  return std::all_of(out.observers.begin(), out.observers.end(), [](const RobotDesign& rd) { return rd.result.exact; });
}

// --- Stage: verification of the full closed loop of the plant and all N observers.

/// The closed loop and, for exact observers, its distance to eig(A + B F) U eig(E_i).
void verifyClosedLoop(const PlatoonModel& model, DesignOutcome* out)
{
  std::vector<FunctionalObserver> observers;
  for (const auto& rd : out->observers)
  {
    observers.push_back(rd.result.observer);
  }
  out->closed_loop = closedLoop(model.A, model.B, model.C, observers);
  out->verified = out->closed_loop.ok;
  if (allObserversExact(*out) && out->closed_loop.ok)
  {
    std::vector<std::complex<double>> expected(out->controller_eigenvalues.data(),
                                               out->controller_eigenvalues.data() + out->controller_eigenvalues.size());
    for (const auto& rd : out->observers)
    {
      expected.insert(expected.end(), rd.poles.data(), rd.poles.data() + rd.poles.size());
    }
    out->exact_spectrum_distance =
        spectrumDistance(sortedSpectrum(toComplexVector(expected)), out->closed_loop.eigenvalues);
  }
}

/// False (with the reason) unless the closed loop is stable and, for exact observers, has the expected spectrum.
bool closedLoopAcceptable(DesignOutcome* out)
{
  if (!out->closed_loop.ok)
  {
    return infeasible(out, "closed-loop verification failed: " + out->closed_loop.message);
  }
  const bool all_exact = allObserversExact(*out);
  if (!(out->closed_loop.spectral_abscissa < 0.0))
  {
    std::string reason = "the closed loop of the plant and all observers is unstable: spectral abscissa " +
                         formatNumber(out->closed_loop.spectral_abscissa);
    if (out->given_checked)
    {
      reason += out->given_check.stated_exact ? " although the given observers satisfy (20)-(22)" :
                                                "; the given observers violate (20)-(22) as stated";
      if (out->given_check.common_interpretation)
      {
        reason +=
            " and are consistent only in the ordering " + out->given_check.common_description + " (see the report)";
      }
    }
    else if (!all_exact)
    {
      reason += "; no exact observer exists and the approximate one does not stabilise the loop";
    }
    return infeasible(out, reason);
  }
  if (all_exact && out->exact_spectrum_distance >
                       EXACT_SPECTRUM_TOLERANCE * (1.0 + out->controller_eigenvalues.cwiseAbs().maxCoeff()))
  {
    return infeasible(out, "verification failed: the closed-loop spectrum differs from eig(A + B F) U eig(E_i) by " +
                               formatNumber(out->exact_spectrum_distance) + " although every observer is exact");
  }
  return true;
}

// --- The design file content (docs/design_file.md).

ControlMode modeContent(const PlatoonModel& model, const Matrix& F, const DesignOutcome& out)
{
  ControlMode d;
  d.A = model.A;
  d.B = model.B;
  d.C = model.C;
  d.F = F;
  d.verification.exact = allObserversExact(out);
  d.verification.closed_loop_eigenvalues = out.closed_loop.eigenvalues;
  d.verification.spectral_abscissa = out.closed_loop.spectral_abscissa;
  d.verification.controller_eigenvalues = out.controller_eigenvalues;
  for (const auto& rd : out.observers)
  {
    ObserverDesign od;
    const FunctionalObserver& o = rd.result.observer;
    od.order = o.order;
    od.method = rd.result.method;
    od.exact = rd.result.exact;
    od.E = o.E;
    od.L = o.L;
    od.G = o.G;
    od.K = o.K;
    od.W = o.W;
    d.observers.push_back(od);
    RobotVerification rv;
    rv.residual_20 = rd.result.residuals.residual_20;
    rv.residual_21 = rd.result.residuals.residual_21;
    rv.residual_22 = rd.result.residuals.residual_22;
    rv.observer_poles = rd.poles;
    d.verification.per_robot.push_back(rv);
  }
  return d;
}

Design designFileContent(const FormationSpec& spec, const Matrix& H, const PlatoonModel& model, const Matrix& F,
                         const DesignOutcome& out)
{
  Design d;
  static_cast<ControlMode&>(d) = modeContent(model, F, out);
  d.name = spec.name;
  d.robots = spec.robots;
  d.nominal_speed = spec.nominal_speed;
  d.path_heading = spec.path_heading;
  d.platoon_functions = spec.platoon_functions;
  d.platoon_functions.H = H;
  d.shapes = spec.shapes;
  d.limits = spec.limits;
  d.states = model.states;
  d.scenario_yaml = spec.scenario_yaml;
  d.scenario = spec.scenario;
  return d;
}

/// Every stage after the model, for one model: structure, F, observers, verification. False (status and reason
/// set) as soon as one fails.
bool designForModel(const FormationSpec& spec, const PlatoonModel& model, const DesignOptions& options,
                    StageTimer* timer, DesignOutcome* out, Matrix* F)
{
  recordSizes(model, out);
  const Matrix B = model.stackedB();
  checkRanks(model, B, out);
  timer->finish("ranks");
  computeZeros(model, out);
  timer->finish("zeros");
  checkFixedModes(model, options, out);
  timer->finish("fixed_modes");
  if (!structureAdmitsDesign(spec, out))
  {
    return false;
  }
  if (!designController(spec.controller, model, B, F, out))
  {
    return false;
  }
  timer->finish("controller");
  if (!controllerAcceptable(out))
  {
    return false;
  }
  const bool have_observers = designObservers(spec, model, *F, options, out);
  timer->finish("observers");
  if (!have_observers)
  {
    return false;
  }
  verifyClosedLoop(model, out);
  timer->finish("verification");
  return closedLoopAcceptable(out);
}

/// The lanes a shape puts the robots in on an arc of curvature kappa are feasible: 1 - kappa q > 0, and the lane
/// speed a (1 - kappa q) and the turn rate kappa a within the limits. False with the reason otherwise.
bool lanesFeasible(const FormationSpec& spec, const Shape& shape, double kappa, std::string* reason)
{
  const double a = spec.nominal_speed;
  if (std::abs(kappa) * a > spec.limits.max_angular_speed)
  {
    *reason = "the track's arcs (curvature " + formatNumber(kappa) +
              " 1/m) need a turn rate kappa a = " + formatNumber(std::abs(kappa) * a) +
              " rad/s above limits.max_angular_speed";
    return false;
  }
  for (int j = 0; j < spec.numRobots(); ++j)
  {
    const double q = shape.offsets(j, 1);
    const double stretch = 1.0 - kappa * q;
    if (!(stretch > 0.0))
    {
      *reason = "shape '" + shape.name + "' puts " + spec.robots[j] + " in lane q = " + formatNumber(q) +
                " m, at or beyond the centre of the track's arcs (curvature " + formatNumber(kappa) +
                " 1/m: kappa q must be < 1); use a larger corner_radius or a narrower shape";
      return false;
    }
    if (a * stretch > spec.limits.max_linear_speed)
    {
      *reason = "shape '" + shape.name + "' on the track's arcs (curvature " + formatNumber(kappa) + " 1/m) needs " +
                spec.robots[j] + " to drive its outer lane at a (1 - kappa q) = " + formatNumber(a * stretch) +
                " m/s, above limits.max_linear_speed";
      return false;
    }
  }
  return true;
}

/// One design per (shape, arc curvature) of the track (docs/observer_design.md, "Curved tracks"): the arc's
/// model closes in S exactly, so its observers are exact there too. False (status and reason set) on failure.
bool designTrackModes(const FormationSpec& spec, const Matrix& H, const DesignOptions& options, DesignOutcome* out,
                      std::vector<ControlMode>* modes)
{
  if (!spec.scenario.track)
  {
    return true;
  }
  if (spec.observer.method == ObserverMethod::GIVEN)
  {
    return infeasible(out,
                      "observer.method given describes straight-path observers only; a spec with "
                      "scenario.track needs designed observers for its arcs (method auto, exact or approximate)");
  }
  const Track track = Track::build(*spec.scenario.track);
  for (const double kappa : track.curvatures())
  {
    if (kappa == 0.0)
    {
      continue;
    }
    for (const Shape& shape : spec.shapes)
    {
      std::string reason;
      if (!lanesFeasible(spec, shape, kappa, &reason))
      {
        return infeasible(out, reason);
      }
      double closure = 0.0;
      const PlatoonModel model =
          buildArcPlatoonModel(H, spec.numRobots(), spec.nominal_speed, kappa, shape.offsets.col(1), &closure);
      const std::string label = "shape '" + shape.name + "' on the arcs (curvature " + formatNumber(kappa) + " 1/m)";
      if (closure > MODEL_CLOSURE_TOLERANCE * (1.0 + model.A.norm()))
      {
        return infeasible(out, "the platoon functions do not close on the track's arcs for " + label +
                                   ": ||A T - T A_x|| = " + formatNumber(closure) +
                                   " (tree-generated functions always do; explicit H must span the lateral offsets)");
      }
      DesignOutcome mode_out;
      describeProblem(spec, &mode_out);
      mode_out.mode_shape = shape.name;
      mode_out.mode_curvature = kappa;
      StageTimer mode_timer(&mode_out);
      Matrix F;
      if (!designForModel(spec, model, options, &mode_timer, &mode_out, &F))
      {
        out->track_modes.push_back(mode_out);
        return infeasible(out, label + ": " + mode_out.reason);
      }
      mode_out.status = DesignStatus::SUCCESS;
      ControlMode mode = modeContent(model, F, mode_out);
      mode.shape = shape.name;
      mode.curvature = kappa;
      modes->push_back(mode);
      out->track_modes.push_back(mode_out);
    }
  }
  return true;
}

}  // namespace

DesignOutcome designFormation(const FormationSpec& spec, const DesignOptions& options)
{
  DesignOutcome out;
  StageTimer timer(&out);
  describeProblem(spec, &out);

  const Matrix H = platoonFunctionMatrix(spec);
  const PlatoonModel model = buildPlatoonModel(H, spec.numRobots(), spec.nominal_speed);
  recordSizes(model, &out);
  timer.finish("model");

  Matrix F;
  if (!designForModel(spec, model, options, &timer, &out, &F))
  {
    return out;
  }
  std::vector<ControlMode> track_modes;
  const bool have_modes = designTrackModes(spec, H, options, &out, &track_modes);
  timer.finish("track_modes");
  if (!have_modes)
  {
    return out;
  }
  out.design = designFileContent(spec, H, model, F, out);
  out.design.track_modes = std::move(track_modes);
  out.status = DesignStatus::SUCCESS;
  return out;
}

}  // namespace observer_design
