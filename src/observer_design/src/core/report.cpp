// Report text of a design outcome (fullReport, briefReport) and the number formatting it shares with the
// pipeline's failure reasons.
#include <observer_design/report.h>

#include "report_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace observer_design
{
namespace
{
using internal::formatNumber;

/// Magnitudes below this print as 0: they are rounding noise, and %g would show them as 1e-310 or -0.
constexpr double PRINTED_ZERO = 1e-300;

/// Eigenvalues within this relative distance (to 1 + |v|) are printed once, as v (xk): a repeated eigenvalue
/// splits by about sqrt(eps) ~ 1e-8 under rounding, well below the 6 printed digits.
constexpr double SAME_PRINTED_VALUE = 1e-6;

/// |Im| below this relative size (to 1 + |v|) prints as a real value: rounding of a real eigenvalue.
constexpr double PRINTED_REAL = 1e-12;

std::string statusWord(DesignStatus status)
{
  return status == DesignStatus::SUCCESS ? "SUCCESS" : status == DesignStatus::INFEASIBLE ? "INFEASIBLE" : "INVALID";
}

void reportProblem(const DesignOutcome& o, std::ostream& s)
{
  s << "Problem\n";
  std::string names;
  for (const auto& r : o.robots)
  {
    names += (names.empty() ? "" : ", ") + r;
  }
  s << "  robots N                  " << o.robots.size() << " (" << names << ")\n";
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
}

void reportStructure(const DesignOutcome& o, std::ostream& s)
{
  if (o.structure.empty())
  {
    return;
  }
  const int n_robots = static_cast<int>(o.robots.size());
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

void reportController(const DesignOutcome& o, std::ostream& s)
{
  if (o.controller_eigenvalues.size() == 0 && o.controller_message.empty())
  {
    return;
  }
  s << "\nController u = F S (method " << o.controller_method << ")\n";
  if (!o.controller_message.empty())
  {
    s << "  " << o.controller_message << "\n";
  }
  s << "  eig(A + B F): " << formatSpectrum(o.controller_eigenvalues) << "\n";
  if (o.expected_poles_distance >= 0.0)
  {
    s << "  expected poles: largest deviation " << formatNumber(o.expected_poles_distance) << " (tolerance "
      << formatNumber(EXPECTED_POLES_TOLERANCE) << ")\n";
  }
}

void reportObservers(const DesignOutcome& o, std::ostream& s)
{
  if (o.observers.empty())
  {
    return;
  }
  const int n_robots = static_cast<int>(o.robots.size());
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

void reportClosedLoop(const DesignOutcome& o, std::ostream& s)
{
  if (!o.verified)
  {
    return;
  }
  s << "\nClosed loop (plant + all observers, size " << o.closed_loop.M.rows() << ")\n";
  s << "  spectral abscissa " << formatNumber(o.closed_loop.spectral_abscissa) << " ("
    << (o.closed_loop.spectral_abscissa < 0.0 ? "stable" : "UNSTABLE") << ")\n";
  s << "  eigenvalues: " << formatSpectrum(o.closed_loop.eigenvalues) << "\n";
  if (o.exact_spectrum_distance >= 0.0)
  {
    s << "  distance to eig(A + B F) U eig(E_i): " << formatNumber(o.exact_spectrum_distance, 3) << " (tolerance "
      << formatNumber(EXACT_SPECTRUM_TOLERANCE) << ")\n";
  }
}

/// One line per (shape, arc curvature) mode of a track: the model changes with the curvature and the lanes, so
/// each has its own F and observers (docs/observer_design.md, "Curved tracks").
void reportTrackModes(const DesignOutcome& o, std::ostream& s)
{
  if (o.track_modes.empty())
  {
    return;
  }
  s << "\nTrack modes (one design per shape and arc curvature; mode 0 is the straight-path design above)\n";
  s << "  mode  shape         curvature  exact  orders        max residual  max Re eig(A+BF)  spectral abscissa\n";
  for (size_t m = 0; m < o.track_modes.size(); ++m)
  {
    const DesignOutcome& mode = o.track_modes[m];
    std::string orders;
    bool exact = !mode.observers.empty();
    double residual = 0.0;
    for (const auto& rd : mode.observers)
    {
      orders += (orders.empty() ? "" : ",") + std::to_string(rd.result.observer.order);
      exact = exact && rd.result.exact;
      residual = std::max({residual, rd.result.residuals.residual_20, rd.result.residuals.residual_21,
                           rd.result.residuals.residual_22});
    }
    const double controller_abscissa =
        mode.controller_eigenvalues.size() > 0 ? mode.controller_eigenvalues.real().maxCoeff() : 0.0;
    char line[220];
    std::snprintf(line, sizeof(line), "  %4zu  %-12s  %9.5g  %-5s  %-12s  %12.3g  %16.6g  %17.6g%s\n", m + 1,
                  mode.mode_shape.c_str(), mode.mode_curvature, exact ? "yes" : "no", orders.c_str(), residual,
                  controller_abscissa, mode.closed_loop.spectral_abscissa,
                  mode.status == DesignStatus::SUCCESS ? "" : ("  FAILED: " + mode.reason).c_str());
    s << line;
  }
}

void reportTimings(const DesignOutcome& o, std::ostream& s)
{
  s << "\nTime per stage\n";
  char line[80];
  for (const auto& t : o.timings)
  {
    std::snprintf(line, sizeof(line), "  %-14s %10.6f s\n", t.stage.c_str(), t.seconds);
    s << line;
  }
  std::snprintf(line, sizeof(line), "  %-14s %10.6f s\n", "total", o.total_seconds);
  s << line;
}

}  // namespace

namespace internal
{
std::string formatNumber(double value, int digits)
{
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, std::abs(value) < PRINTED_ZERO ? 0.0 : value);
  return buffer;
}

std::string formatComplexNumber(std::complex<double> value)
{
  if (value.imag() == 0.0)
  {
    return formatNumber(value.real());
  }
  return formatNumber(value.real()) + (value.imag() > 0 ? " + " : " - ") + formatNumber(std::abs(value.imag())) + "i";
}

std::string describePlatoonFunctions(const PlatoonFunctions& functions)
{
  if (!functions.generated)
  {
    return "explicit H";
  }
  std::string tree = functions.tree;
  if (tree == "edges")
  {
    tree = "[";
    for (size_t e = 0; e < functions.edges.size(); ++e)
    {
      tree += (e ? ", [" : "[") + std::to_string(functions.edges[e][0]) + ", " + std::to_string(functions.edges[e][1]) +
              "]";
    }
    tree += "]";
  }
  return "generated, tree " + tree + ", alpha " + formatNumber(functions.alpha) + " m, beta " +
         formatNumber(functions.beta) + " m";
}

}  // namespace internal

std::string formatSpectrum(const ComplexVector& values, int max_items)
{
  const ComplexVector sorted = sortedSpectrum(values);
  std::vector<std::pair<std::complex<double>, int>> groups;  // (value with im >= 0, count of pairs or reals)
  for (int i = 0; i < sorted.size(); ++i)
  {
    std::complex<double> v = sorted(i);
    const double scale = SAME_PRINTED_VALUE * (1.0 + std::abs(v));
    if (std::abs(v.imag()) <= PRINTED_REAL * (1.0 + std::abs(v)))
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
    std::string item =
        v.imag() == 0.0 ? formatNumber(v.real()) : formatNumber(v.real()) + " +/- " + formatNumber(v.imag()) + "i";
    if (g.second > 1)
    {
      item += " (x" + std::to_string(g.second) + ")";
    }
    text += (shown ? ", " : "") + item;
    ++shown;
  }
  return text.empty() ? "none" : text;
}

std::string briefReport(const DesignOutcome& o)
{
  std::ostringstream s;
  s << "design_formation: " << o.name << ": " << statusWord(o.status) << ", N = " << o.robots.size() << ", n = " << o.n;
  if (o.verified)
  {
    s << ", closed-loop abscissa " << formatNumber(o.closed_loop.spectral_abscissa);
  }
  s << ", " << formatNumber(o.total_seconds, 3) << " s";
  return s.str();
}

std::string fullReport(const DesignOutcome& o)
{
  std::ostringstream s;
  const std::string title = "design_formation report: " + o.name;
  s << title << "\n" << std::string(title.size(), '=') << "\n";
  s << "Status: " << statusWord(o.status) << (o.status == DesignStatus::SUCCESS ? "" : ": " + o.reason) << "\n\n";
  reportProblem(o, s);
  reportStructure(o, s);
  reportController(o, s);
  reportObservers(o, s);
  if (o.given_checked)
  {
    s << "\nGiven observers checked against (20)-(22)\n" << o.given_check.findings;
  }
  reportClosedLoop(o, s);
  reportTrackModes(o, s);
  reportTimings(o, s);
  return s.str();
}

}  // namespace observer_design
