#include <observer_design/given_check.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

namespace observer_design
{
namespace
{
std::string fmt(double value)
{
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", std::abs(value) < 1e-300 ? 0.0 : value);
  return buffer;
}

/// Printed column c of `printed` goes to column order[c] of the result.
Matrix reorderColumns(const Matrix& printed, const std::vector<int>& order, int columns)
{
  Matrix m = Matrix::Zero(printed.rows(), columns);
  for (size_t c = 0; c < order.size(); ++c)
  {
    m.col(order[c]) = printed.col(static_cast<int>(c));
  }
  return m;
}

struct Scales
{
  double s20, s21, s22;
};

Scales residualScales(const RobotProblem& p, const FunctionalObserver& o)
{
  const double l = o.L.norm();
  return {1.0 + l * p.A.norm() + o.G.norm() * p.C.norm() + o.E.norm() * l, 1.0 + l * p.B_rest.norm(),
          1.0 + p.F_i.norm() + o.K.norm() * l + o.W.norm() * p.C.norm()};
}

bool withinPrinted(const RobotProblem& p, const FunctionalObserver& o, const ObserverResiduals& r)
{
  const Scales s = residualScales(p, o);
  return r.residual_20 <= PRINTED_TOLERANCE * s.s20 && r.residual_21 <= PRINTED_TOLERANCE * s.s21 &&
         r.residual_22 <= PRINTED_TOLERANCE * s.s22;
}

/// E for (20) E L = L A - G C when the source does not give it: a multiple of I if that fits, else least squares.
Matrix inferE(const RobotProblem& p, const Matrix& l, const Matrix& g, std::string* how)
{
  const int order = static_cast<int>(l.rows());
  if (order == 0)
  {
    *how = "order 0, no E";
    return Matrix(0, 0);
  }
  const Matrix rhs = l * p.A - g * p.C;
  const double ll = l.squaredNorm();
  const double lambda = ll > 0.0 ? (l.cwiseProduct(rhs)).sum() / ll : 0.0;
  const double scale = 1.0 + l.norm() * p.A.norm() + g.norm() * p.C.norm();
  if ((rhs - lambda * l).norm() <= PRINTED_TOLERANCE * scale)
  {
    *how = "E = " + fmt(lambda) + " I, the multiple of I that satisfies (20)";
    return lambda * Matrix::Identity(order, order);
  }
  *how = "least-squares E = (L A - G C) L^+";
  return rhs * pseudoInverse(l);
}

std::string stateLabel(int state, int robot, int num_robots)
{
  if (state < num_robots)
  {
    if (state == robot)
    {
      return "theta_i";
    }
    return num_robots == 2 ? "theta_j" : "theta_bar_" + std::to_string(state + 1);
  }
  return "h_" + std::to_string(state - num_robots + 1);
}

std::string outputLabel(int output)
{
  return output == 0 ? "theta_i" : "h_" + std::to_string(output);
}

std::string describeOrdering(const std::vector<int>& state_order, const std::vector<int>& output_order, int robot,
                             int num_robots)
{
  std::string text = "S = (";
  for (size_t c = 0; c < state_order.size(); ++c)
  {
    text += (c ? ", " : "") + stateLabel(state_order[c], robot, num_robots);
  }
  text += "), y_i = (";
  for (size_t c = 0; c < output_order.size(); ++c)
  {
    text += (c ? ", " : "") + outputLabel(output_order[c]);
  }
  return text + ")";
}

/// The y ordering equals the order in which the measured states appear in the S ordering (C_i = [I 0] form).
bool isCoupled(const std::vector<int>& state_order, const std::vector<int>& output_order, int robot, int num_robots)
{
  std::vector<int> measured;
  for (int s : state_order)
  {
    if (s == robot)
    {
      measured.push_back(0);
    }
    else if (s >= num_robots)
    {
      measured.push_back(1 + s - num_robots);
    }
  }
  return measured == output_order;
}

double factorial(int n)
{
  double f = 1.0;
  for (int i = 2; i <= n; ++i)
  {
    f *= i;
  }
  return f;
}

/// Least-squares K given L and W; reports the entries it changes, and single entries that alone zero (22).
void correctK(const RobotProblem& p, OrderingInterpretation* reading)
{
  FunctionalObserver& o = reading->observer;
  if (o.order == 0)
  {
    return;
  }
  const Matrix target = p.F_i - o.W * p.C;  // must equal K L
  const Matrix k_fit = target * pseudoInverse(o.L);
  const Scales s = residualScales(p, o);
  if ((target - k_fit * o.L).norm() > PRINTED_TOLERANCE * s.s22)
  {
    return;  // no K at all fixes (22) with these L, W
  }
  std::vector<std::pair<int, int>> changed;
  for (int a = 0; a < o.K.rows(); ++a)
  {
    for (int b = 0; b < o.K.cols(); ++b)
    {
      if (std::abs(k_fit(a, b) - o.K(a, b)) > PRINTED_TOLERANCE * (1.0 + std::abs(k_fit(a, b))))
      {
        changed.emplace_back(a, b);
      }
    }
  }
  // Any single entry whose best value zeroes (22) on its own (K is not unique when L is rank deficient).
  const Matrix residual = target - o.K * o.L;
  for (int a = 0; a < o.K.rows(); ++a)
  {
    for (int b = 0; b < o.K.cols(); ++b)
    {
      const double lb = o.L.row(b).squaredNorm();
      if (lb == 0.0)
      {
        continue;
      }
      const double delta = residual.row(a).dot(o.L.row(b)) / lb;
      Matrix new_residual = residual;
      new_residual.row(a) -= delta * o.L.row(b);
      if (new_residual.norm() <= PRINTED_TOLERANCE * s.s22 &&
          !(changed.size() == 1 && changed[0].first == a && changed[0].second == b))
      {
        reading->alternative_corrections.push_back("K(" + std::to_string(a + 1) + "," + std::to_string(b + 1) +
                                                   ") = " + fmt(o.K(a, b) + delta));
      }
    }
  }
  if (changed.size() == 1)
  {
    const int a = changed[0].first;
    const int b = changed[0].second;
    Matrix k_fixed = o.K;
    k_fixed(a, b) = k_fit(a, b);
    const double r22 = (target - k_fixed * o.L).norm();
    if (r22 <= PRINTED_TOLERANCE * s.s22)
    {
      reading->k_corrected = true;
      reading->k_row = a;
      reading->k_col = b;
      reading->k_printed = o.K(a, b);
      reading->k_corrected_value = k_fit(a, b);
      reading->residual_22_corrected = r22;
    }
  }
}

std::string spectrumText(const ComplexVector& values)
{
  std::string text;
  for (int i = 0; i < values.size(); ++i)
  {
    const auto v = values(i);
    text += (i ? ", " : "") + fmt(v.real());
    if (std::abs(v.imag()) > 1e-12 * (1.0 + std::abs(v)))
    {
      text += (v.imag() > 0 ? "+" : "-") + fmt(std::abs(v.imag())) + "i";
    }
  }
  return text;
}

}  // namespace

GivenCheckResult checkGivenObservers(const PlatoonModel& model, const Matrix& F, const std::vector<std::string>& robots,
                                     const std::vector<GivenObserver>& given)
{
  GivenCheckResult result;
  const int n_robots = model.num_robots;
  const int n = model.stateDimension();
  const int r = 1 + model.num_functions;
  std::ostringstream out;
  constexpr double MAX_SEARCH = 2e6;  // orderings of (S, y) tried per robot
  const bool search = factorial(n) * factorial(r) <= MAX_SEARCH;

  result.robots.resize(n_robots);
  result.stated_exact = true;
  for (int i = 0; i < n_robots; ++i)
  {
    const RobotProblem problem = model.robotProblem(i, F);
    const GivenObserver& g = given[i];
    RobotGivenCheck& check = result.robots[i];
    const int p = static_cast<int>(g.L.rows());

    // The ordering search: every permutation of S for L's columns and of y for G's and W's columns.
    if (search && p > 0)
    {
      std::vector<int> state_order(n);
      std::iota(state_order.begin(), state_order.end(), 0);
      do
      {
        const Matrix l = reorderColumns(g.L, state_order, n);
        const double r21 = (l * problem.B_rest).norm();
        const bool holds21 = r21 <= PRINTED_TOLERANCE * (1.0 + l.norm() * problem.B_rest.norm());
        std::vector<int> output_order(r);
        std::iota(output_order.begin(), output_order.end(), 0);
        do
        {
          ++check.orderings_searched;
          if (!holds21)
          {
            continue;
          }
          FunctionalObserver o;
          o.order = p;
          o.L = l;
          o.G = reorderColumns(g.G, output_order, r);
          o.W = reorderColumns(g.W, output_order, r);
          o.K = g.K;
          std::string how;
          o.E = g.has_E ? g.E : inferE(problem, o.L, o.G, &how);
          ObserverResiduals res = observerResiduals(problem, o);
          const Scales s = residualScales(problem, o);
          if (res.residual_20 > PRINTED_TOLERANCE * s.s20)
          {
            continue;
          }
          // Orderings that give identical matrices (e.g. permuting states L ignores) are one reading.
          auto same = std::find_if(check.consistent.begin(), check.consistent.end(), [&](const auto& c) {
            return c.observer.L == o.L && c.observer.G == o.G && c.observer.W == o.W;
          });
          if (same != check.consistent.end())
          {
            ++same->equivalent_orderings;
            if (!isCoupled(same->state_order, same->output_order, i, n_robots) &&
                isCoupled(state_order, output_order, i, n_robots))
            {
              same->state_order = state_order;
              same->output_order = output_order;
            }
            continue;
          }
          OrderingInterpretation reading;
          reading.state_order = state_order;
          reading.output_order = output_order;
          reading.observer = o;
          reading.residuals = res;
          reading.exact = withinPrinted(problem, o, res);
          check.consistent.push_back(reading);
        } while (std::next_permutation(output_order.begin(), output_order.end()));
      } while (std::next_permutation(state_order.begin(), state_order.end()));
      for (auto& reading : check.consistent)
      {
        reading.description = describeOrdering(reading.state_order, reading.output_order, i, n_robots);
        reading.relative_key = reading.description;
        if (!reading.exact)
        {
          correctK(problem, &reading);
        }
      }
    }
    check.search_skipped = !search;

    // The stated ordering: the model's own (S as in `states`, y_i = (theta_bar_i, h_1..h_k)).
    check.stated.order = p;
    check.stated.L = p > 0 ? g.L : Matrix(0, n);
    check.stated.G = p > 0 ? g.G : Matrix(0, r);
    check.stated.K = p > 0 ? g.K : Matrix(2, 0);
    check.stated.W = g.W;
    if (g.has_E)
    {
      check.stated.E = g.E;
      check.e_source = "E as given";
    }
    else if (!check.consistent.empty())
    {
      // E acts on z only, so it does not depend on how S is ordered: take it from the consistent reading.
      check.stated.E = check.consistent.front().observer.E;
      check.e_source = "E not given; taken from the consistent reading (E acts on z, whatever the order of S)";
    }
    else
    {
      check.stated.E = inferE(problem, check.stated.L, check.stated.G, &check.e_source);
      check.e_source = "E not given; " + check.e_source + " in the stated ordering";
    }
    check.stated_residuals = observerResiduals(problem, check.stated);
    check.stated_exact = withinPrinted(problem, check.stated, check.stated_residuals);
    result.stated_exact = result.stated_exact && check.stated_exact;
  }

  std::vector<FunctionalObserver> stated;
  for (const auto& check : result.robots)
  {
    stated.push_back(check.stated);
  }
  result.stated_loop = closedLoop(model.A, model.B, model.C, stated);

  // A reading, in robot-relative names, that is consistent for every robot.
  if (n_robots > 0 && !result.robots[0].consistent.empty())
  {
    for (const auto& candidate : result.robots[0].consistent)
    {
      bool everywhere = true;
      std::vector<FunctionalObserver> corrected;
      bool exact = true;
      for (int i = 0; i < n_robots && everywhere; ++i)
      {
        const auto& list = result.robots[i].consistent;
        const auto match = std::find_if(list.begin(), list.end(),
                                        [&](const auto& c) { return c.relative_key == candidate.relative_key; });
        everywhere = match != list.end();
        if (everywhere)
        {
          FunctionalObserver o = match->observer;
          if (match->k_corrected)
          {
            o.K(match->k_row, match->k_col) = match->k_corrected_value;
          }
          exact = exact && (match->exact || match->k_corrected);
          corrected.push_back(o);
        }
      }
      if (everywhere)
      {
        result.common_interpretation = true;
        result.common_description = candidate.relative_key;
        result.corrected_exact = exact;
        result.corrected = corrected;
        result.corrected_loop = closedLoop(model.A, model.B, model.C, corrected);
        break;
      }
    }
  }

  // Findings, as the report prints them.
  const auto residual_text = [](const ObserverResiduals& res) {
    return "residual_20 " + fmt(res.residual_20) + ", residual_21 " + fmt(res.residual_21) + ", residual_22 " +
           fmt(res.residual_22);
  };
  std::vector<int> identity_s(n), identity_y(r);
  std::iota(identity_s.begin(), identity_s.end(), 0);
  std::iota(identity_y.begin(), identity_y.end(), 0);
  out << "  stated ordering (the model's: S = (";
  for (int s = 0; s < n; ++s)
  {
    out << (s ? ", " : "") << model.states[s];
  }
  out << "), y_i = (theta_bar_i, h_1..h_" << model.num_functions << ")):\n";
  for (int i = 0; i < n_robots; ++i)
  {
    const auto& check = result.robots[i];
    out << "    " << robots[i] << ": " << residual_text(check.stated_residuals) << " -> "
        << (check.stated_exact ? "consistent" : "VIOLATES (20)-(22)") << " [" << check.e_source << "]\n";
  }
  const bool stated_stable = result.stated_loop.ok && result.stated_loop.spectral_abscissa < 0.0;
  out << "  closed loop as stated: " << (stated_stable ? "stable" : "UNSTABLE") << ", spectral abscissa "
      << fmt(result.stated_loop.spectral_abscissa)
      << "\n    eigenvalues: " << spectrumText(result.stated_loop.eigenvalues) << "\n";
  for (int i = 0; i < n_robots; ++i)
  {
    const auto& check = result.robots[i];
    if (check.search_skipped)
    {
      out << "  ordering search skipped for " << robots[i] << ": n! r! = " << fmt(factorial(n) * factorial(r))
          << " orderings is too many\n";
      continue;
    }
    out << "  ordering search, " << robots[i] << ": " << check.orderings_searched
        << " orderings of (S, y) tried; readings where (20) and (21) hold: " << check.consistent.size() << "\n";
    for (const auto& reading : check.consistent)
    {
      out << "    " << reading.description;
      if (reading.equivalent_orderings > 1)
      {
        out << " (" << reading.equivalent_orderings << " orderings give these same matrices)";
      }
      out << ": " << residual_text(reading.residuals);
      if (reading.exact)
      {
        out << " -> consistent\n";
      }
      else if (reading.k_corrected)
      {
        out << "\n      (22) fails; the least-squares K given L and W differs from the printed K in one entry only: K("
            << reading.k_row + 1 << "," << reading.k_col + 1 << ") = " << fmt(reading.k_corrected_value)
            << " instead of the printed " << fmt(reading.k_printed) << " (residual_22 then "
            << fmt(reading.residual_22_corrected) << ")\n";
        for (const auto& alternative : reading.alternative_corrections)
        {
          out << "      (changing only " << alternative << " would also zero (22); the least-squares fit keeps the "
              << "printed value there)\n";
        }
      }
      else
      {
        out << " -> (22) fails and no single-entry correction of K fixes it\n";
      }
    }
  }
  if (result.common_interpretation)
  {
    out << "  consistent for every robot only in the ordering " << result.common_description;
    for (int i = 0; i < n_robots; ++i)
    {
      for (const auto& reading : result.robots[i].consistent)
      {
        if (reading.relative_key == result.common_description && reading.k_corrected)
        {
          out << ", with K_" << i + 1 << "(" << reading.k_row + 1 << "," << reading.k_col + 1
              << ") = " << fmt(reading.k_corrected_value) << " instead of the printed " << fmt(reading.k_printed);
        }
      }
    }
    out << "\n  closed loop in that reading: "
        << (result.corrected_loop.ok && result.corrected_loop.spectral_abscissa < 0.0 ? "stable" : "UNSTABLE")
        << ", spectral abscissa " << fmt(result.corrected_loop.spectral_abscissa)
        << "\n    eigenvalues: " << spectrumText(result.corrected_loop.eigenvalues) << "\n";
  }
  else if (!result.stated_exact)
  {
    out << "  no ordering makes the given observers consistent for every robot\n";
  }
  result.findings = out.str();
  return result;
}

}  // namespace observer_design
