// redesign: every one- and two-robot loss of the repository's scenarios gives a design that verifies (checked
// here again from the written matrices: residuals of (20)-(22), the closed-loop spectrum) and reads back with
// formation_design's reader; numbering, refusals, timings.
#include <formation_supervisor/redesign.h>

#include <formation_design/design_file.h>

#include "scenario_sets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <string>
#include <vector>

namespace formation_supervisor
{
namespace
{
using formation_design::ControlMode;
using formation_design::Design;
using observer_design::FormationSpec;
using observer_design::Matrix;

const std::vector<std::string>& SCENARIOS = testScenarios();

/// The pipeline's acceptance tolerances (observer_design): exact observers to 1e-9 (1 + size of the terms),
/// eig(M) = eig(A + B F) U eig(E_i) to 1e-8 (1 + max |eig(A + B F)|).
constexpr double RESIDUAL_TOLERANCE = 1e-9;

std::vector<std::complex<double>> sortedValues(const Eigen::VectorXcd& values)
{
  std::vector<std::complex<double>> v(values.data(), values.data() + values.size());
  std::sort(v.begin(), v.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return v;
}

/// Largest distance of each value of `a` to its nearest unused value of `b` (greedy matching, same sizes).
double spectrumDistance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b)
{
  if (a.size() != b.size())
  {
    return 1e300;
  }
  std::vector<std::complex<double>> rest = sortedValues(b);
  double worst = 0.0;
  for (const auto& value : sortedValues(a))
  {
    auto best = rest.begin();
    for (auto it = rest.begin(); it != rest.end(); ++it)
    {
      if (std::abs(*it - value) < std::abs(*best - value))
      {
        best = it;
      }
    }
    worst = std::max(worst, std::abs(*best - value));
    rest.erase(best);
  }
  return worst;
}

struct ModeCheck
{
  double worst_residual = 0.0;     ///< max over robots of the relative residuals of (20), (21), (22)
  double spectral_abscissa = 0.0;  ///< of the closed loop of the plant and all observers
  double spectrum_distance = 0.0;  ///< eig(M) vs eig(A + B F) U eig(E_i), relative
};

/// The pipeline's checks recomputed from one mode's matrices as written and read back.
ModeCheck checkMode(const ControlMode& mode, int n_robots)
{
  ModeCheck c;
  const int n = static_cast<int>(mode.A.rows());
  Matrix b_all(n, 2 * n_robots);
  for (int i = 0; i < n_robots; ++i)
  {
    b_all.middleCols(2 * i, 2) = mode.B[i];
  }
  int order = 0;
  for (const auto& o : mode.observers)
  {
    order += o.order;
  }
  // Closed loop M of the plant and every observer (docs/observer_design.md, "Verification").
  Matrix m = Matrix::Zero(n + order, n + order);
  m.topLeftCorner(n, n) = mode.A;
  Eigen::VectorXcd expected(mode.F.rows() > 0 ? n + order : 0);
  const Eigen::VectorXcd controller = (mode.A + b_all * mode.F).eigenvalues();
  expected.head(n) = controller;
  int offset = n;
  for (int i = 0; i < n_robots; ++i)
  {
    const auto& o = mode.observers[i];
    const Matrix& b = mode.B[i];
    const Matrix& cm = mode.C[i];
    Matrix b_other(n, 2 * (n_robots - 1));
    for (int j = 0, col = 0; j < n_robots; ++j)
    {
      if (j != i)
      {
        b_other.middleCols(2 * col++, 2) = mode.B[j];
      }
    }
    const Matrix f_i = mode.F.middleRows(2 * i, 2);
    const Matrix r20 = o.G * cm - o.L * mode.A + o.E * o.L;
    const Matrix r21 = o.L * b_other;
    const Matrix r22 = f_i - o.K * o.L - o.W * cm;
    const double scale20 = 1.0 + (o.G * cm).norm() + (o.L * mode.A).norm() + (o.E * o.L).norm();
    const double scale21 = 1.0 + o.L.norm() * b_other.norm();
    const double scale22 = 1.0 + f_i.norm() + (o.K * o.L).norm() + (o.W * cm).norm();
    c.worst_residual = std::max({c.worst_residual, r20.norm() / scale20, r21.norm() / scale21, r22.norm() / scale22});
    m.topLeftCorner(n, n) += b * o.W * cm;
    const int p = o.order;
    if (p > 0)
    {
      m.block(0, offset, n, p) = b * o.K;
      m.block(offset, 0, p, n) = o.L * b * o.W * cm + o.G * cm;
      m.block(offset, offset, p, p) = o.E + o.L * b * o.K;
      expected.segment(offset, p) = o.E.eigenvalues();
    }
    offset += p;
  }
  const Eigen::VectorXcd closed = m.eigenvalues();
  c.spectral_abscissa = closed.real().maxCoeff();
  c.spectrum_distance = spectrumDistance(closed, expected) / (1.0 + controller.cwiseAbs().maxCoeff());
  return c;
}

/// Checks a successful redesign: names, shapes, numbering, and every mode re-verified from the text read back.
void expectVerifiedDesign(const RedesignResult& r, const FormationSpec& spec, const std::vector<std::string>& active,
                          const std::string& label, ModeCheck* worst = nullptr)
{
  ASSERT_TRUE(r.ok()) << label << ": " << r.error;
  EXPECT_EQ(r.robots, active) << label;
  EXPECT_GT(r.version, 0);
  const Design read = formation_design::parseDesign(r.design_yaml);
  EXPECT_EQ(read.robots, active) << label;
  EXPECT_EQ(read.shapes.size(), spec.shapes.size());
  EXPECT_EQ(read.modeCount(), r.design.modeCount());
  EXPECT_TRUE(read.verification.exact) << label;
  const SupervisorStamp stamp = readSupervisorStamp(read.scenario_yaml);
  EXPECT_EQ(stamp.design_version, r.version);
  EXPECT_EQ(stamp.active_robots, active);
  EXPECT_EQ(stamp.team, spec.robots);
  EXPECT_EQ(stamp.rule, toString(r.rule));
  if (!spec.scenario.initial_poses.empty())
  {
    EXPECT_EQ(read.scenario.initial_poses.size(), active.size());
  }
  EXPECT_EQ(read.scenario.track.has_value(), spec.scenario.track.has_value());
  for (int mode = 0; mode < read.modeCount(); ++mode)
  {
    const ModeCheck c = checkMode(read.mode(mode), read.robotCount());
    EXPECT_LT(c.worst_residual, RESIDUAL_TOLERANCE) << label << " mode " << mode;
    EXPECT_LT(c.spectral_abscissa, 0.0) << label << " mode " << mode;
    EXPECT_LT(c.spectrum_distance, observer_design::EXACT_SPECTRUM_TOLERANCE) << label << " mode " << mode;
    EXPECT_NEAR(c.spectral_abscissa, read.mode(mode).verification.spectral_abscissa, 1e-9) << label;
    if (worst)
    {
      worst->worst_residual = std::max(worst->worst_residual, c.worst_residual);
      worst->spectral_abscissa = std::max(worst->spectral_abscissa, c.spectral_abscissa);
      worst->spectrum_distance = std::max(worst->spectrum_distance, c.spectrum_distance);
    }
  }
  // Each robot's controller reads the header and its own blocks only.
  for (const auto& robot : active)
  {
    const Design mine = formation_design::parseDesign(r.design_yaml, formation_design::ReadOptions::robotOnly(robot));
    EXPECT_EQ(mine.robots, active);
  }
}

TEST(Redesign, EveryOneAndTwoRobotLossOfEveryScenarioVerifiesAndReadsBack)
{
  RedesignOptions options;
  options.read_back = true;
  int designs = 0;
  int modes = 0;
  double worst_total = 0.0;
  ModeCheck worst;
  worst.spectral_abscissa = -1e300;
  for (const auto& name : SCENARIOS)
  {
    const FormationSpec spec = loadScenario(name);
    for (const ReductionRule rule : {ReductionRule::KEEP_SLOTS, ReductionRule::CLOSE_RANKS})
    {
      options.rule = rule;
      for (const auto& remaining : oneAndTwoLosses(spec.robots))
      {
        const RedesignResult r = redesignFor(spec, remaining, designs + 1, options);
        std::string label = name + " " + toString(rule) + " [";
        for (const auto& robot : remaining)
        {
          label += robot + " ";
        }
        expectVerifiedDesign(r, spec, remaining, label + "]", &worst);
        modes += r.design.modeCount();
        worst_total = std::max(worst_total, r.timings.total);
        ++designs;
      }
    }
  }
  EXPECT_EQ(designs, 2 * (15 + 3 * 6));
  std::printf(
      "[ redesign ] %d reduced designs (%d modes) verified: worst relative residual of (20)-(22) %.2e, "
      "worst spectrum distance %.2e, largest spectral abscissa %.4f; slowest redesign (with read-back) "
      "%.4f s\n",
      designs, modes, worst.worst_residual, worst.spectrum_distance, worst.spectral_abscissa, worst_total);
}

TEST(Redesign, TheRecomputedChecksCatchACorruptedGain)
{
  const RedesignResult r = redesignFor(loadScenario("turn5"), {"robot1", "robot2", "robot4", "robot5"}, 1);
  ASSERT_TRUE(r.ok()) << r.error;
  Design read = formation_design::parseDesign(r.design_yaml);
  EXPECT_LT(checkMode(read, 4).worst_residual, RESIDUAL_TOLERANCE);
  read.observers[1].W(0, 1) += 1e-3;
  const ModeCheck c = checkMode(read, 4);
  EXPECT_GT(c.worst_residual, 1e-5);
  EXPECT_GT(c.spectrum_distance, 1e-6);
}

TEST(Redesign, TrackModesAreDesignedForTheReducedShapes)
{
  const FormationSpec spec = loadScenario("room_track3");
  const RedesignResult r = redesignFor(spec, {"robot1", "robot3"}, 1);
  ASSERT_TRUE(r.ok()) << r.error;
  // One straight-path mode plus one per (shape, arc curvature): column and wedge on the 1/1.2 arcs.
  EXPECT_EQ(r.design.modeCount(), 3);
  for (const auto& mode : r.design.track_modes)
  {
    EXPECT_NEAR(std::abs(mode.curvature), 1.0 / 1.2, 1e-12);
    EXPECT_TRUE(mode.verification.exact);
  }
}

TEST(Redesign, SingleRobotCarriesOnAloneWithAnOrderZeroDesign)
{
  for (const auto& name : SCENARIOS)
  {
    const FormationSpec spec = loadScenario(name);
    const RedesignResult r = redesignFor(spec, {spec.robots.back()}, 7);
    ASSERT_TRUE(r.ok()) << name << ": " << r.error;
    EXPECT_EQ(r.design.stateCount(), 2);
    EXPECT_EQ(r.design.observers[0].order, 0);
    EXPECT_LT(r.design.verification.spectral_abscissa, 0.0);
  }
}

TEST(Redesign, VersionsIncreaseOnlyWithSuccessfulDesigns)
{
  RedesignOptions options;
  options.first_version = 5;
  Redesigner redesigner(loadScenario("turn5"), options);
  EXPECT_EQ(redesigner.lastVersion(), 4);
  const RedesignResult a = redesigner.redesign({"robot1", "robot2", "robot4", "robot5"});
  ASSERT_TRUE(a.ok()) << a.error;
  EXPECT_EQ(a.version, 5);
  const RedesignResult refused = redesigner.redesign({"robot1", "nobody"});
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(refused.version, 0);
  EXPECT_TRUE(refused.design_yaml.empty());
  const RedesignResult b = redesigner.redesign({"robot1", "robot2", "robot3", "robot4", "robot5"});
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b.version, 6);
  const RedesignResult c = redesigner.redesign({"robot2", "robot4"}, ReductionRule::CLOSE_RANKS);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.version, 7);
  EXPECT_EQ(c.rule, ReductionRule::CLOSE_RANKS);
  EXPECT_EQ(redesigner.lastVersion(), 7);
  EXPECT_EQ(readSupervisorStamp(c.design.scenario_yaml).design_version, 7);
}

TEST(Redesign, PrecomputedDesignsAreNumberedAndWrittenWhenUsed)
{
  const FormationSpec spec = loadScenario("turn5");
  Redesigner redesigner(spec);
  EXPECT_EQ(redesigner.precomputeSingleLosses(), 5);
  EXPECT_EQ(redesigner.cacheSize(), 5U);
  EXPECT_EQ(redesigner.lastVersion(), 0);
  const std::vector<std::string> four = {"robot1", "robot2", "robot4", "robot5"};
  const RedesignResult hit = redesigner.redesign({"robot5", "robot4", "robot2", "robot1"});
  ASSERT_TRUE(hit.ok()) << hit.error;
  EXPECT_TRUE(hit.from_cache);
  EXPECT_EQ(hit.version, 1);
  expectVerifiedDesign(hit, spec, four, "cached");
  const RedesignResult fresh = redesignFor(spec, four, 1);
  EXPECT_EQ(hit.design_yaml, fresh.design_yaml);  // the same text as designing it now
  const RedesignResult again = redesigner.redesign(four);
  EXPECT_EQ(again.version, 2);
  EXPECT_EQ(readSupervisorStamp(formation_design::parseDesign(again.design_yaml).scenario_yaml).design_version, 2);
  const RedesignResult miss = redesigner.redesign({"robot1", "robot2", "robot3"});
  ASSERT_TRUE(miss.ok());
  EXPECT_FALSE(miss.from_cache);
  EXPECT_EQ(miss.version, 3);
  EXPECT_FALSE(redesigner.redesign({"robot1", "robot2", "robot4", "robot5"}, ReductionRule::CLOSE_RANKS).from_cache);
}

TEST(Redesign, InfeasibleReducedDesignIsRefusedWithThePipelinesReason)
{
  const auto parsed = observer_design::parseSpecText(
      "name: bad\nrobots: [a, b, c]\nnominal_speed: 0.25\nplatoon_functions: {tree: chain, beta: -0.12}\n"
      "shapes: {line: [[0, 0], [0, 1], [0, 2]]}\ncontroller: {method: lqr}\n");
  ASSERT_TRUE(parsed.ok()) << parsed.errorText();
  Redesigner redesigner(parsed.spec);
  const RedesignResult r = redesigner.redesign({"a", "c"});
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("infeasible"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("beta"), std::string::npos) << r.error;
  EXPECT_EQ(r.version, 0);
  EXPECT_EQ(redesigner.lastVersion(), 0);
}

TEST(Redesign, TimingsCoverEveryStep)
{
  RedesignOptions options;
  options.read_back = true;
  const RedesignResult r = redesignFor(loadScenario("turn5"), {"robot1", "robot2", "robot3", "robot5"}, 1, options);
  ASSERT_TRUE(r.ok());
  const auto& t = r.timings;
  EXPECT_GT(t.design, 0.0);
  EXPECT_GT(t.serialise, 0.0);
  EXPECT_GT(t.read_back, 0.0);
  EXPECT_GE(t.total, t.reduce + t.design + t.verify + t.serialise + t.read_back - 1e-9);
  std::vector<std::string> stages;
  for (const auto& s : t.stages)
  {
    stages.push_back(s.stage);
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"model", "ranks", "zeros", "fixed_modes", "controller", "observers",
                                              "verification", "track_modes"}));
}

}  // namespace
}  // namespace formation_supervisor
