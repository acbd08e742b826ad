#include <observer_design/pipeline.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace observer_design
{
namespace
{
using Clock = std::chrono::steady_clock;

std::string fmt(double value, int digits = 6)
{
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, std::abs(value) < 1e-300 ? 0.0 : value);
  return buffer;
}

std::string complexText(std::complex<double> v)
{
  if (v.imag() == 0.0)
  {
    return fmt(v.real());
  }
  return fmt(v.real()) + (v.imag() > 0 ? " + " : " - ") + fmt(std::abs(v.imag())) + "i";
}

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
    nj.row(t) = v.row(removed[t]).tail(nullity);
  }
  const Vector sigma = Eigen::JacobiSVD<Matrix>(nj).singularValues();
  int dependent = 0;
  for (int s = 0; s < sigma.size(); ++s)
  {
    dependent += sigma(s) > 1e-8 ? 1 : 0;
  }
  return rank - static_cast<int>(removed.size()) + dependent;
}

int rankFromSingularValues(const Vector& sigma, double relative_tolerance)
{
  if (sigma.size() == 0 || sigma(0) == 0.0)
  {
    return 0;
  }
  int rank = 0;
  for (int s = 0; s < sigma.size(); ++s)
  {
    rank += sigma(s) > relative_tolerance * sigma(0) ? 1 : 0;
  }
  return rank;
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
  double fastest = 1.0;
  for (int i = 0; i < controller_poles.size(); ++i)
  {
    fastest = std::max(fastest, std::abs(controller_poles(i).real()));
  }
  for (int factor = 3; factor <= 3 + order; ++factor)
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

std::string platoonText(const FormationSpec& spec)
{
  const PlatoonFunctions& pf = spec.platoon_functions;
  if (!pf.generated)
  {
    return "explicit H";
  }
  std::string tree = pf.tree;
  if (tree == "edges")
  {
    tree = "[";
    for (size_t e = 0; e < pf.edges.size(); ++e)
    {
      tree += (e ? ", [" : "[") + std::to_string(pf.edges[e][0]) + ", " + std::to_string(pf.edges[e][1]) + "]";
    }
    tree += "]";
  }
  return "generated, tree " + tree + ", alpha " + fmt(pf.alpha) + " m, beta " + fmt(pf.beta) + " m";
}

}  // namespace

std::string formatSpectrum(const ComplexVector& values, int max_items)
{
  const ComplexVector sorted = sortedSpectrum(values);
  std::vector<std::pair<std::complex<double>, int>> groups;  // (value with im >= 0, count of pairs or reals)
  for (int i = 0; i < sorted.size(); ++i)
  {
    std::complex<double> v = sorted(i);
    const double scale = 1e-6 * (1.0 + std::abs(v));
    if (std::abs(v.imag()) <= 1e-12 * (1.0 + std::abs(v)))
    {
      v = {v.real(), 0.0};
    }
    else if (v.imag() < 0.0)
    {
      continue;  // printed with its partner
    }
    if (!groups.empty() && std::abs(groups.back().first - v) <= scale)
    {
      ++groups.back().second;
    }
    else
    {
      groups.emplace_back(v, 1);
    }
  }
  std::string text;
  int shown = 0;
  for (const auto& g : groups)
  {
    if (shown == max_items)
    {
      text += ", ... (" + std::to_string(groups.size() - shown) + " more)";
      break;
    }
    const auto v = g.first;
    std::string item = v.imag() == 0.0 ? fmt(v.real()) : fmt(v.real()) + " +/- " + fmt(v.imag()) + "i";
    if (g.second > 1)
    {
      item += " (x" + std::to_string(g.second) + ")";
    }
    text += (shown ? ", " : "") + item;
    ++shown;
  }
  return text.empty() ? "none" : text;
}

DesignOutcome designFormation(const FormationSpec& spec, const DesignOptions& options)
{
  DesignOutcome out;
  StageTimer timer(&out);
  const auto fail = [&out](DesignStatus status, const std::string& reason) {
    out.status = status;
    out.reason = reason;
    return out;
  };
  out.name = spec.name;
  out.robots = spec.robots;
  out.platoon_description = platoonText(spec);
  out.controller_method = toString(spec.controller.method);
  out.observer_method = toString(spec.observer.method);
  const int n_robots = spec.numRobots();

  // --- Model.
  const PlatoonFunctions& pf = spec.platoon_functions;
  const Matrix H = pf.generated ? generatedPlatoonH(n_robots, pf.edges, pf.alpha, pf.beta) : pf.H;
  const PlatoonModel model = buildPlatoonModel(H, n_robots, spec.nominal_speed);
  out.n = model.stateDimension();
  out.k = model.num_functions;
  out.m = 2 * n_robots;
  const int n = out.n;
  const int r = 1 + out.k;
  timer.finish("model");

  // --- Structural checks.
  const Matrix B = model.stackedB();
  Eigen::BDCSVD<Matrix> svd_b(B, Eigen::ComputeFullV);
  out.rank_B = rankFromSingularValues(svd_b.singularValues(), DEFAULT_RANK_TOLERANCE);
  out.controllability_rank = controllabilityRank(model.A, B);
  const Matrix b_h = B.bottomRows(out.k);  // C_i B = [row i of B; B_h] and row i of B_ri is zero
  Eigen::BDCSVD<Matrix> svd_bh(b_h, Eigen::ComputeFullV);
  const int rank_bh = rankFromSingularValues(svd_bh.singularValues(), DEFAULT_RANK_TOLERANCE);
  out.structure.resize(n_robots);
  for (int i = 0; i < n_robots; ++i)
  {
    RobotStructure& s = out.structure[i];
    const std::vector<int> own = {2 * i, 2 * i + 1};
    s.rank_B = rankWithoutColumns(svd_b.matrixV(), out.rank_B, own);
    s.rank_CB = rankWithoutColumns(svd_bh.matrixV(), rank_bh, own);
    s.matching = s.rank_CB == s.rank_B;
  }
  timer.finish("ranks");
  for (int i = 0; i < n_robots; ++i)
  {
    RobotStructure& s = out.structure[i];
    const ZerosResult zeros = computeInvariantZeros(model.A, model.otherInputs(i), model.C[i]);
    s.zeros_ok = zeros.ok;
    s.zeros = zeros.zeros;
    s.zeros_message = zeros.message;
  }
  timer.finish("zeros");
  const FixedModesResult fixed =
      computeDecentralizedFixedModes(model.A, model.B, model.C, options.max_rank_test_robots, options.seed);
  out.fixed_modes_checked = fixed.ok;
  out.fixed_modes_message = fixed.message;
  out.fixed_modes = fixed.fixed_modes;
  timer.finish("fixed_modes");

  if (out.controllability_rank < n)
  {
    return fail(DesignStatus::INFEASIBLE,
                "uncontrollable: rank ctrb(A, B) = " + std::to_string(out.controllability_rank) +
                    " < n = " + std::to_string(n) + ", so no state feedback u = F S can stabilise every state");
  }
  if (!fixed.ok)
  {
    return fail(DesignStatus::INFEASIBLE, "decentralized fixed modes could not be computed: " + fixed.message);
  }
  for (int f = 0; f < out.fixed_modes.size(); ++f)
  {
    if (out.fixed_modes(f).real() >= 0.0)
    {
      return fail(DesignStatus::INFEASIBLE, "decentralized fixed mode at " + complexText(out.fixed_modes(f)) +
                                                ": no decentralized controller (observers included) can move it "
                                                "into the left half plane");
    }
  }
  if (pf.generated && pf.beta <= 0.0)
  {
    std::string zeros;
    for (int i = 0; i < n_robots && zeros.empty(); ++i)
    {
      zeros = formatSpectrum(out.structure[i].zeros);
    }
    return fail(DesignStatus::INFEASIBLE,
                "platoon_functions.beta = " + fmt(pf.beta) +
                    " <= 0: the look-ahead point must be ahead of the axle. beta < 0 puts the observers' invariant "
                    "zero -a/beta = " +
                    fmt(pf.beta < 0.0 ? -spec.nominal_speed / pf.beta : INFINITY) +
                    " in the right half plane and beta = 0 breaks the matching condition, so no stable exact "
                    "observer exists (zeros of robot 1: " +
                    zeros + ")");
  }

  // --- Global feedback F (u = F S, closed loop A + B F).
  Matrix F;
  const ControllerSpec& c = spec.controller;
  if (c.method == ControllerMethod::LQR)
  {
    Matrix q = c.q_diagonal.asDiagonal();
    Matrix rr = Matrix::Zero(out.m, out.m);
    for (int i = 0; i < n_robots; ++i)
    {
      rr(2 * i, 2 * i) = c.r[i][0];
      rr(2 * i + 1, 2 * i + 1) = c.r[i][1];
    }
    const FeedbackResult lqr = solveLqr(model.A, B, q, rr);
    out.controller_message = lqr.message;
    if (!lqr.ok)
    {
      return fail(DesignStatus::INFEASIBLE, "LQR failed: " + lqr.message);
    }
    F = lqr.F;
  }
  else if (c.method == ControllerMethod::POLES)
  {
    ComplexVector poles(c.poles.size());
    for (size_t i = 0; i < c.poles.size(); ++i)
    {
      poles(i) = c.poles[i];
    }
    const FeedbackResult placed = placePoles(model.A, B, poles);
    out.controller_message = placed.message;
    if (!placed.ok)
    {
      return fail(DesignStatus::INFEASIBLE, "pole placement failed: " + placed.message);
    }
    F = placed.F;
  }
  else
  {
    F = c.F;
    out.controller_message = "F as given in the spec";
  }
  out.controller_eigenvalues = sortedEigenvalues(model.A + B * F);
  double controller_abscissa = -INFINITY;
  for (int i = 0; i < out.controller_eigenvalues.size(); ++i)
  {
    controller_abscissa = std::max(controller_abscissa, out.controller_eigenvalues(i).real());
  }
  if (!c.expected_poles.empty())
  {
    ComplexVector expected(c.expected_poles.size());
    for (size_t i = 0; i < c.expected_poles.size(); ++i)
    {
      expected(i) = c.expected_poles[i];
    }
    out.expected_poles_distance = spectrumDistance(sortedSpectrum(expected), out.controller_eigenvalues);
  }
  timer.finish("controller");
  if (out.controller_eigenvalues.size() != n || !(controller_abscissa < 0.0))
  {
    return fail(DesignStatus::INFEASIBLE,
                "the feedback F does not stabilise the plant: max Re eig(A + B F) = " + fmt(controller_abscissa) +
                    " (eigenvalues " + formatSpectrum(out.controller_eigenvalues) + ")");
  }
  if (out.expected_poles_distance > EXPECTED_POLES_TOLERANCE)
  {
    return fail(DesignStatus::INFEASIBLE,
                "controller.expected_poles do not match eig(A + B F): the largest deviation is " +
                    fmt(out.expected_poles_distance) + " > " + fmt(EXPECTED_POLES_TOLERANCE) +
                    " (eig(A + B F) = " + formatSpectrum(out.controller_eigenvalues) + ")");
  }

  // --- Observers.
  const ObserverSpec& os = spec.observer;
  out.observers.resize(n_robots);
  if (os.method == ObserverMethod::GIVEN)
  {
    out.given_checked = true;
    out.given_check = checkGivenObservers(model, F, spec.robots, os.given);
    for (int i = 0; i < n_robots; ++i)
    {
      RobotDesign& rd = out.observers[i];
      const RobotGivenCheck& check = out.given_check.robots[i];
      rd.result.ok = true;
      rd.result.method = "given";
      rd.result.observer = normalized(check.stated, n, r);
      rd.result.residuals = check.stated_residuals;
      rd.result.exact = check.stated_exact;
      rd.result.message = check.e_source;
      rd.attempts.push_back(std::string("given (") + os.given_source +
                            "): " + (check.stated_exact ? "consistent with (20)-(22)" : "violates (20)-(22)"));
    }
  }
  else
  {
    std::vector<ObserverResult> polewise;
    if (os.method == ObserverMethod::AUTO || os.method == ObserverMethod::EXACT)
    {
      polewise = synthesizePolewiseAll(model.A, model.B, model.C, F, os.extra_poles);
    }
    for (int i = 0; i < n_robots; ++i)
    {
      RobotDesign& rd = out.observers[i];
      const RobotProblem problem = model.robotProblem(i, F);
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
      const int fallback_order = 2;
      const Matrix e_fixed =
          chooseObserverDynamics(out.structure[i].zeros, os.extra_poles, out.controller_eigenvalues, fallback_order);
      if (!done && os.method != ObserverMethod::APPROXIMATE)
      {
        const ObserverResult kr = synthesizeKronecker(problem, e_fixed, Matrix::Identity(2, fallback_order));
        rd.attempts.push_back("kronecker (E = diag(" + formatSpectrum(sortedEigenvalues(e_fixed)) +
                              "), K = I): " + (kr.ok ? "exact" : "failed: " + kr.message));
        if (kr.ok)
        {
          rd.result = kr;
          done = true;
        }
      }
      if (!done && os.method != ObserverMethod::EXACT)
      {
        const ObserverResult ap = synthesizeApproximate(problem, e_fixed, options.approximate_starts,
                                                        options.seed + static_cast<unsigned>(i));
        rd.attempts.push_back("approximate (Ceres, E = diag(" + formatSpectrum(sortedEigenvalues(e_fixed)) +
                              ")): " + (ap.ok ? "" : "failed: ") + ap.message);
        if (ap.ok)
        {
          rd.result = ap;
          done = true;
        }
      }
      if (!done)
      {
        timer.finish("observers");
        std::string tried;
        for (const auto& a : rd.attempts)
        {
          tried += "\n    " + a;
        }
        return fail(DesignStatus::INFEASIBLE,
                    "no observer for " + spec.robots[i] + " (observer method " + toString(os.method) + "):" + tried);
      }
      rd.result.observer = normalized(rd.result.observer, n, r);
    }
  }
  for (auto& rd : out.observers)
  {
    rd.poles = rd.result.observer.order > 0 ? sortedEigenvalues(rd.result.observer.E) : ComplexVector(0);
  }
  timer.finish("observers");

  // --- Verification: the full closed loop of the plant and all N observers.
  std::vector<FunctionalObserver> observers;
  bool all_exact = true;
  for (const auto& rd : out.observers)
  {
    observers.push_back(rd.result.observer);
    all_exact = all_exact && rd.result.exact;
  }
  out.closed_loop = closedLoop(model.A, model.B, model.C, observers);
  out.verified = out.closed_loop.ok;
  if (all_exact && out.closed_loop.ok)
  {
    std::vector<std::complex<double>> expected(out.controller_eigenvalues.data(),
                                               out.controller_eigenvalues.data() + out.controller_eigenvalues.size());
    for (const auto& rd : out.observers)
    {
      expected.insert(expected.end(), rd.poles.data(), rd.poles.data() + rd.poles.size());
    }
    ComplexVector union_spectrum(expected.size());
    for (size_t i = 0; i < expected.size(); ++i)
    {
      union_spectrum(i) = expected[i];
    }
    out.exact_spectrum_distance = spectrumDistance(sortedSpectrum(union_spectrum), out.closed_loop.eigenvalues);
  }
  timer.finish("verification");
  if (!out.closed_loop.ok)
  {
    return fail(DesignStatus::INFEASIBLE, "closed-loop verification failed: " + out.closed_loop.message);
  }
  if (!(out.closed_loop.spectral_abscissa < 0.0))
  {
    std::string reason = "the closed loop of the plant and all observers is unstable: spectral abscissa " +
                         fmt(out.closed_loop.spectral_abscissa);
    if (out.given_checked)
    {
      reason += out.given_check.stated_exact ? " although the given observers satisfy (20)-(22)" :
                                               "; the given observers violate (20)-(22) as stated";
      if (out.given_check.common_interpretation)
      {
        reason +=
            " and are consistent only in the ordering " + out.given_check.common_description + " (see the report)";
      }
    }
    else if (!all_exact)
    {
      reason += "; no exact observer exists and the approximate one does not stabilise the loop";
    }
    return fail(DesignStatus::INFEASIBLE, reason);
  }
  if (all_exact &&
      out.exact_spectrum_distance > EXACT_SPECTRUM_TOLERANCE * (1.0 + out.controller_eigenvalues.cwiseAbs().maxCoeff()))
  {
    return fail(DesignStatus::INFEASIBLE,
                "verification failed: the closed-loop spectrum differs from eig(A + B F) U eig(E_i) by " +
                    fmt(out.exact_spectrum_distance) + " although every observer is exact");
  }

  // --- The design file content.
  Design& d = out.design;
  d.name = spec.name;
  d.robots = spec.robots;
  d.nominal_speed = spec.nominal_speed;
  d.path_heading = spec.path_heading;
  d.platoon_functions = pf;
  d.platoon_functions.H = H;
  d.shapes = spec.shapes;
  d.limits = spec.limits;
  d.states = model.states;
  d.A = model.A;
  d.B = model.B;
  d.C = model.C;
  d.F = F;
  d.verification.exact = all_exact;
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
  d.scenario_yaml = spec.scenario_yaml;
  out.status = DesignStatus::SUCCESS;
  return out;
}

std::string briefReport(const DesignOutcome& o)
{
  std::ostringstream s;
  s << "design_formation: " << o.name << ": "
    << (o.status == DesignStatus::SUCCESS    ? "SUCCESS" :
        o.status == DesignStatus::INFEASIBLE ? "INFEASIBLE" :
                                               "INVALID")
    << ", N = " << o.robots.size() << ", n = " << o.n;
  if (o.verified)
  {
    s << ", closed-loop abscissa " << fmt(o.closed_loop.spectral_abscissa);
  }
  s << ", " << fmt(o.total_seconds, 3) << " s";
  return s.str();
}

std::string fullReport(const DesignOutcome& o)
{
  std::ostringstream s;
  const std::string title = "design_formation report: " + o.name;
  s << title << "\n" << std::string(title.size(), '=') << "\n";
  s << "Status: "
    << (o.status == DesignStatus::SUCCESS ?
            "SUCCESS" :
            (o.status == DesignStatus::INFEASIBLE ? "INFEASIBLE: " : "INVALID: ") + o.reason)
    << "\n\n";
  const int n_robots = static_cast<int>(o.robots.size());
  s << "Problem\n";
  std::string names;
  for (const auto& r : o.robots)
  {
    names += (names.empty() ? "" : ", ") + r;
  }
  s << "  robots N                  " << n_robots << " (" << names << ")\n";
  s << "  platoon functions k       " << o.k << " (" << o.platoon_description << ")\n";
  s << "  states n = N + k          " << o.n << "\n";
  s << "  inputs m = 2N             " << o.m << ", rank B = " << o.rank_B << "\n";
  s << "  measurements per robot    " << 1 + o.k << " (theta_bar_i and all of h)\n";
  if (o.controllability_rank >= 0)
  {
    s << "  rank ctrb(A, B)           " << o.controllability_rank << " of " << o.n << " (orthogonal staircase)\n";
  }
  if (!o.fixed_modes_message.empty() || o.fixed_modes_checked)
  {
    s << "  decentralized fixed modes " << formatSpectrum(o.fixed_modes) << " (" << o.fixed_modes_message << ")\n";
  }
  if (!o.structure.empty())
  {
    s << "\nStructure per robot (robot i treats the other robots' inputs B_ri as unknown)\n";
    s << "  robot             rank C_i B_ri  rank B_ri  matching  invariant zeros of (A, B_ri, C_i)\n";
    for (int i = 0; i < n_robots && i < static_cast<int>(o.structure.size()); ++i)
    {
      const auto& st = o.structure[i];
      char line[160];
      std::snprintf(line, sizeof(line), "  %-16s  %13d  %9d  %-8s  ", o.robots[i].c_str(), st.rank_CB, st.rank_B,
                    st.matching ? "yes" : "NO");
      s << line << (st.zeros_ok ? formatSpectrum(st.zeros, 8) : "not computed: " + st.zeros_message) << "\n";
    }
  }
  if (o.controller_eigenvalues.size() > 0 || !o.controller_message.empty())
  {
    s << "\nController u = F S (method " << o.controller_method << ")\n";
    if (!o.controller_message.empty())
    {
      s << "  " << o.controller_message << "\n";
    }
    s << "  eig(A + B F): " << formatSpectrum(o.controller_eigenvalues) << "\n";
    if (o.expected_poles_distance >= 0.0)
    {
      s << "  expected poles: largest deviation " << fmt(o.expected_poles_distance) << " (tolerance "
        << fmt(EXPECTED_POLES_TOLERANCE) << ")\n";
    }
  }
  if (!o.observers.empty())
  {
    s << "\nObservers (method " << o.observer_method << ")\n";
    s << "  robot             method       order  exact  residual_20  residual_21  residual_22  poles\n";
    for (int i = 0; i < n_robots && i < static_cast<int>(o.observers.size()); ++i)
    {
      const auto& rd = o.observers[i];
      if (rd.result.method.empty())
      {
        continue;
      }
      char line[200];
      std::snprintf(line, sizeof(line), "  %-16s  %-11s  %5d  %-5s  %11.3g  %11.3g  %11.3g  ", o.robots[i].c_str(),
                    rd.result.method.c_str(), rd.result.observer.order, rd.result.exact ? "yes" : "no",
                    rd.result.residuals.residual_20, rd.result.residuals.residual_21, rd.result.residuals.residual_22);
      s << line << (rd.result.observer.order > 0 ? formatSpectrum(rd.poles, 6) : "(no observer state)") << "\n";
    }
    for (int i = 0; i < n_robots && i < static_cast<int>(o.observers.size()); ++i)
    {
      for (const auto& a : o.observers[i].attempts)
      {
        s << "  " << o.robots[i] << ": " << a << "\n";
      }
    }
  }
  if (o.given_checked)
  {
    s << "\nGiven observers checked against (20)-(22)\n" << o.given_check.findings;
  }
  if (o.verified)
  {
    s << "\nClosed loop (plant + all observers, size " << o.closed_loop.M.rows() << ")\n";
    s << "  spectral abscissa " << fmt(o.closed_loop.spectral_abscissa) << " ("
      << (o.closed_loop.spectral_abscissa < 0.0 ? "stable" : "UNSTABLE") << ")\n";
    s << "  eigenvalues: " << formatSpectrum(o.closed_loop.eigenvalues) << "\n";
    if (o.exact_spectrum_distance >= 0.0)
    {
      s << "  distance to eig(A + B F) U eig(E_i): " << fmt(o.exact_spectrum_distance, 3) << " (tolerance "
        << fmt(EXACT_SPECTRUM_TOLERANCE) << ")\n";
    }
  }
  s << "\nTime per stage\n";
  for (const auto& t : o.timings)
  {
    char line[80];
    std::snprintf(line, sizeof(line), "  %-14s %10.6f s\n", t.stage.c_str(), t.seconds);
    s << line;
  }
  char total[80];
  std::snprintf(total, sizeof(total), "  %-14s %10.6f s\n", "total", o.total_seconds);
  s << total;
  return s.str();
}

}  // namespace observer_design
