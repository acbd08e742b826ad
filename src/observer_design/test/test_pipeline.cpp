// The design pipeline end to end: the paper's example, the published observers, the scenarios, N-robot chains
// and infeasible inputs.
#include <observer_design/pipeline.h>
#include <observer_design/report.h>

#include "chain_spec.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace observer_design;

namespace
{
std::string scenario(const std::string& name)
{
  return std::string(SCENARIO_DIR) + "/" + name;
}

ComplexVector spectrum(const std::vector<std::complex<double>>& values)
{
  ComplexVector v(values.size());
  for (size_t i = 0; i < values.size(); ++i)
  {
    v(i) = values[i];
  }
  return sortedSpectrum(v);
}

FormationSpec loadSpec(const std::string& name)
{
  const SpecParseResult parsed = parseSpecFile(scenario(name));
  EXPECT_TRUE(parsed.ok()) << parsed.errorText();
  return parsed.spec;
}

FormationSpec specFromText(const std::string& text)
{
  const SpecParseResult parsed = parseSpecText(text);
  EXPECT_TRUE(parsed.ok()) << parsed.errorText() << text;
  return parsed.spec;
}

const std::complex<double> PAIR(-1.5, 1.5);
}  // namespace

TEST(PaperSectionFour, GivenFPlacesThePapersPolesWithinPrintingPrecision)
{
  const DesignOutcome outcome = designFormation(loadSpec("paper_section4.yaml"));
  ASSERT_EQ(outcome.status, DesignStatus::SUCCESS) << outcome.reason;
  const ComplexVector wanted = spectrum({PAIR, std::conj(PAIR), -0.8, -0.5});
  EXPECT_LE(spectrumDistance(wanted, outcome.controller_eigenvalues), 1e-3) << outcome.controller_eigenvalues;
  EXPECT_GE(outcome.expected_poles_distance, 0.0);
  EXPECT_LE(outcome.expected_poles_distance, 1e-3);
  EXPECT_EQ(outcome.rank_B, 3);  // the v_bar columns are negatives of each other
  EXPECT_EQ(outcome.controllability_rank, 4);
  EXPECT_EQ(outcome.fixed_modes.size(), 0);
}

TEST(PaperSectionFour, ExactObserversSitAtTheInvariantZeroMinusFour)
{
  const DesignOutcome outcome = designFormation(loadSpec("paper_section4.yaml"));
  ASSERT_EQ(outcome.status, DesignStatus::SUCCESS) << outcome.reason;
  std::vector<std::complex<double>> wanted = {PAIR, std::conj(PAIR), -0.8, -0.5};
  for (int i = 0; i < 2; ++i)
  {
    const auto& st = outcome.structure[i];
    EXPECT_TRUE(st.matching);
    EXPECT_EQ(st.rank_CB, 2);
    ASSERT_EQ(st.zeros.size(), 1);
    EXPECT_NEAR(st.zeros(0).real(), -4.0, 1e-9);  // -a/beta = -2/0.5
    const auto& rd = outcome.observers[i];
    EXPECT_TRUE(rd.result.exact);
    EXPECT_EQ(rd.result.observer.order, 1);  // minimal, although the bound (25) says 2
    ASSERT_EQ(rd.poles.size(), 1);
    EXPECT_NEAR(rd.poles(0).real(), -4.0, 1e-8);
    EXPECT_LE(rd.result.residuals.residual_20, 1e-12);
    EXPECT_LE(rd.result.residuals.residual_21, 1e-12);
    EXPECT_LE(rd.result.residuals.residual_22, 1e-12);
    wanted.push_back(-4.0);
  }
  // Closed loop of the plant and both observers: eig(A+BF) U {-4, -4} exactly, the paper's poles to 1e-3.
  EXPECT_LE(outcome.exact_spectrum_distance, 1e-8);
  EXPECT_LE(spectrumDistance(spectrum(wanted), outcome.closed_loop.eigenvalues), 1e-3)
      << outcome.closed_loop.eigenvalues;
  EXPECT_NEAR(outcome.closed_loop.spectral_abscissa, -0.5, 1e-3);
  EXPECT_TRUE(outcome.design.verification.exact);
  // The design carries the spec's scenario and all four limits.
  EXPECT_NE(outcome.design.scenario_yaml.find("initial_poses"), std::string::npos);
  EXPECT_EQ(outcome.design.limits.max_angular_acceleration, 1000.0);
  const Design back = parseDesign(writeDesign(outcome.design));
  EXPECT_EQ(back.F, outcome.design.F);
  EXPECT_EQ(back.observers[1].L, outcome.design.observers[1].L);
}

TEST(PaperSectionFour, PublishedObserversFitOnlyAnotherOrderingWithOneTypoInK)
{
  FormationSpec spec = loadSpec("paper_section4.yaml");
  spec.observer.method = ObserverMethod::GIVEN;
  std::vector<std::string> errors;
  bool io_error = false;
  ASSERT_TRUE(parseGivenObserversFile(scenario("paper_section4_published_observers.yaml"), spec, "file",
                                      &spec.observer.given, &errors, &io_error));
  const DesignOutcome outcome = designFormation(spec);
  // The stated ordering gives an unstable loop, so this is never a success.
  ASSERT_EQ(outcome.status, DesignStatus::INFEASIBLE);
  EXPECT_NE(outcome.reason.find("unstable"), std::string::npos) << outcome.reason;
  const GivenCheckResult& check = outcome.given_check;
  EXPECT_FALSE(check.stated_exact);
  EXPECT_NEAR(check.robots[0].stated_residuals.residual_20, 18.33, 0.01);  // with E = -4 I
  EXPECT_NEAR(check.robots[0].stated_residuals.residual_21, 2.121, 0.001);
  EXPECT_NEAR(check.stated_loop.spectral_abscissa, 0.321, 0.002);
  // The search finds exactly one consistent reading per robot, the same in robot-relative names.
  ASSERT_TRUE(check.common_interpretation);
  EXPECT_EQ(check.common_description, "S = (h_1, h_2, theta_i, theta_j), y_i = (h_1, h_2, theta_i)");
  for (int i = 0; i < 2; ++i)
  {
    ASSERT_EQ(check.robots[i].consistent.size(), 1u);
    EXPECT_EQ(check.robots[i].consistent[0].equivalent_orderings, 2);  // L ignores h_1 and theta_i
  }
  EXPECT_TRUE(check.robots[0].consistent[0].exact);
  const OrderingInterpretation& robot2 = check.robots[1].consistent[0];
  EXPECT_FALSE(robot2.exact);
  EXPECT_NEAR(robot2.residuals.residual_22, 1.09, 0.01);
  ASSERT_TRUE(robot2.k_corrected);
  EXPECT_EQ(robot2.k_row, 1);
  EXPECT_EQ(robot2.k_col, 0);
  EXPECT_DOUBLE_EQ(robot2.k_printed, 0.054255);
  EXPECT_NEAR(robot2.k_corrected_value, 0.54255, 1e-9);
  EXPECT_LE(robot2.residual_22_corrected, 1e-12);
  EXPECT_NEAR(robot2.observer.E(0, 0), -4.0, 1e-12);
  // In that reading, with the correction, the loop is eig(A+BF) U {-4 (x4)}.
  ASSERT_TRUE(check.corrected_exact);
  const ComplexVector wanted = spectrum({PAIR, std::conj(PAIR), -0.8, -0.5, -4.0, -4.0, -4.0, -4.0});
  EXPECT_LE(spectrumDistance(wanted, check.corrected_loop.eigenvalues), 1e-3) << check.corrected_loop.eigenvalues;
  EXPECT_NE(check.findings.find("K_2(2,1) = 0.54255 instead of the printed 0.054255"), std::string::npos)
      << check.findings;
}

TEST(Scenarios, EveryScenarioDesignsExactlyWithObserversOfOrderAtMostTwo)
{
  for (const char* name : {"line2.yaml", "paper_section4.yaml", "switch3.yaml", "turn5.yaml", "wedge3.yaml"})
  {
    const DesignOutcome outcome = designFormation(loadSpec(name));
    ASSERT_EQ(outcome.status, DesignStatus::SUCCESS) << name << ": " << outcome.reason;
    EXPECT_TRUE(outcome.design.verification.exact) << name;
    EXPECT_LT(outcome.closed_loop.spectral_abscissa, 0.0) << name;
    EXPECT_LE(outcome.exact_spectrum_distance, 1e-8) << name;
    for (size_t i = 0; i < outcome.observers.size(); ++i)
    {
      EXPECT_LE(outcome.observers[i].result.observer.order, 2) << name << " robot " << i;
      EXPECT_TRUE(outcome.observers[i].result.exact) << name << " robot " << i;
    }
  }
}

TEST(Scenarios, LineOfTwoNeedsNoObserverStateAtAll)
{
  const DesignOutcome outcome = designFormation(loadSpec("line2.yaml"));
  ASSERT_EQ(outcome.status, DesignStatus::SUCCESS) << outcome.reason;
  for (const auto& rd : outcome.observers)
  {
    EXPECT_EQ(rd.result.observer.order, 0);
    EXPECT_EQ(rd.result.observer.K.rows(), 2);
    EXPECT_EQ(rd.result.observer.K.cols(), 0);
  }
  // Order 0 everywhere: the closed loop is exactly A + B F.
  EXPECT_EQ(outcome.closed_loop.eigenvalues.size(), outcome.n);
}

class Chain : public testing::TestWithParam<int>
{};

TEST_P(Chain, DesignsExactlyWithMinimalObservers)
{
  const int n_robots = GetParam();
  const DesignOutcome outcome = designFormation(specFromText(chainSpecText(n_robots)));
  ASSERT_EQ(outcome.status, DesignStatus::SUCCESS) << outcome.reason;
  EXPECT_EQ(outcome.n, 3 * n_robots - 1);
  EXPECT_EQ(outcome.controllability_rank, outcome.n);
  EXPECT_EQ(outcome.fixed_modes.size(), 0);
  EXPECT_TRUE(outcome.fixed_modes_checked);
  const Matrix h = generatedPlatoonH(n_robots, outcome.design.platoon_functions.edges, 0.2, 0.5);
  const PlatoonModel model = buildPlatoonModel(h, n_robots, 2.0);
  for (int i = 0; i < n_robots; ++i)
  {
    const auto& st = outcome.structure[i];
    // The cheap rank update agrees with a direct SVD rank.
    EXPECT_EQ(st.rank_B, numericalRank(model.otherInputs(i)));
    EXPECT_EQ(st.rank_CB, numericalRank(model.C[i] * model.otherInputs(i)));
    EXPECT_EQ(st.rank_B, 2 * (n_robots - 1));
    EXPECT_TRUE(st.matching);
    // Zeros: -a/beta = -4 with multiplicity N - 1.
    ASSERT_EQ(st.zeros.size(), n_robots - 1);
    for (int z = 0; z < st.zeros.size(); ++z)
    {
      EXPECT_NEAR(st.zeros(z).real(), -4.0, 1e-6);
    }
    const auto& rd = outcome.observers[i];
    EXPECT_TRUE(rd.result.exact);
    EXPECT_LE(rd.result.observer.order, 2);
    for (int p = 0; p < rd.poles.size(); ++p)
    {
      EXPECT_NEAR(rd.poles(p).real(), -4.0, 1e-6);
    }
  }
  EXPECT_LE(outcome.exact_spectrum_distance, 1e-8);
  EXPECT_LT(outcome.closed_loop.spectral_abscissa, 0.0);
}

INSTANTIATE_TEST_SUITE_P(SmallChains, Chain, testing::Values(2, 3, 5, 8));

TEST(Infeasible, NonPositiveBetaIsRejectedWithTheReason)
{
  for (double beta : {-0.5, 0.0})
  {
    const DesignOutcome outcome = designFormation(specFromText(chainSpecText(3, 2.0, 0.2, beta)));
    EXPECT_EQ(outcome.status, DesignStatus::INFEASIBLE);
    EXPECT_NE(outcome.reason.find("beta"), std::string::npos) << outcome.reason;
    EXPECT_NE(outcome.reason.find("right half plane"), std::string::npos) << outcome.reason;
    EXPECT_TRUE(outcome.design.robots.empty());  // nothing assembled
  }
}

TEST(Infeasible, ExpectedPolesThatDoNotMatchAreAnError)
{
  FormationSpec spec = loadSpec("paper_section4.yaml");
  spec.controller.expected_poles = {{-1.5, 1.5}, {-1.5, -1.5}, {-0.8, 0.0}, {-0.6, 0.0}};
  const DesignOutcome outcome = designFormation(spec);
  EXPECT_EQ(outcome.status, DesignStatus::INFEASIBLE);
  EXPECT_NE(outcome.reason.find("expected_poles"), std::string::npos) << outcome.reason;
  EXPECT_NEAR(outcome.expected_poles_distance, 0.1, 1e-3);
}

namespace
{
// The paper's kind of functions (x-differences and a y-sum only) for three robots; docs/observer_design.md,
// approximate design.
std::string paperLikeThreeRobotSpec(const std::string& observer_method)
{
  return R"(
name: paper_like3
robots: [robot1, robot2, robot3]
nominal_speed: 2.0
platoon_functions:
  H: [[1, -1, 0, 0, 0, 0, 0.2, -0.2, 0],
      [0, 1, -1, 0, 0, 0, 0, 0.2, -0.2],
      [0, 0, 0, 1, 1, 1, 0.5, 0.5, 0.5]]
shapes: {s: [[0, 0], [0, 0], [0, 0]]}
controller: {method: lqr}
observer: {method: )" +
         observer_method + "}\n";
}
}  // namespace

TEST(Infeasible, PapersFunctionsForThreeRobotsHaveNoExactObserver)
{
  // x-differences and a y-sum only (docs/observer_design.md, approximate design): rank(C_i B_ri) < rank(B_ri), so no
  // exact observer.
  const std::string text = paperLikeThreeRobotSpec("exact");
  const DesignOutcome exact = designFormation(specFromText(text));
  EXPECT_EQ(exact.status, DesignStatus::INFEASIBLE);
  EXPECT_NE(exact.reason.find("no observer"), std::string::npos) << exact.reason;
  bool some_mismatch = false;
  for (const auto& st : exact.structure)
  {
    some_mismatch = some_mismatch || !st.matching;
  }
  EXPECT_TRUE(some_mismatch);
}

TEST(Fallback, AutoFallsBackToAStableApproximateDesignWhenNoExactOneExists)
{
  // The same paper-like functions for N = 3 with method auto: robots 1 and 3 have no exact observer, the
  // Ceres design is approximate but the closed loop is stable (docs/observer_design.md, approximate design: max Re
  // -0.908).
  const std::string text = paperLikeThreeRobotSpec("auto");
  const DesignOutcome outcome = designFormation(specFromText(text));
  ASSERT_EQ(outcome.status, DesignStatus::SUCCESS) << outcome.reason;
  EXPECT_FALSE(outcome.design.verification.exact);
  EXPECT_EQ(outcome.observers[0].result.method, "approximate");
  EXPECT_FALSE(outcome.observers[0].result.exact);
  EXPECT_EQ(outcome.observers[1].result.method, "polewise");  // the middle robot has an exact observer
  EXPECT_TRUE(outcome.observers[1].result.exact);
  EXPECT_LT(outcome.observers[0].result.residuals.residual_22, 1e-2);
  EXPECT_NEAR(outcome.closed_loop.spectral_abscissa, -0.908, 0.02);
  EXPECT_LT(outcome.exact_spectrum_distance, 0.0);  // not applicable to an approximate design
}

TEST(Infeasible, ControllerThatDoesNotStabiliseIsRejected)
{
  FormationSpec spec = loadSpec("paper_section4.yaml");
  spec.controller.F = Matrix::Zero(4, 4);
  spec.controller.expected_poles.clear();
  const DesignOutcome outcome = designFormation(spec);
  EXPECT_EQ(outcome.status, DesignStatus::INFEASIBLE);
  EXPECT_NE(outcome.reason.find("does not stabilise"), std::string::npos) << outcome.reason;
}

TEST(Report, FullReportNamesEveryStage)
{
  const DesignOutcome outcome = designFormation(loadSpec("wedge3.yaml"));
  ASSERT_EQ(outcome.status, DesignStatus::SUCCESS) << outcome.reason;
  const std::string report = fullReport(outcome);
  for (const char* fragment : {"Status: SUCCESS", "rank ctrb(A, B)", "decentralized fixed modes", "invariant zeros",
                               "eig(A + B F)", "residual_22", "spectral abscissa", "Time per stage", "total"})
  {
    EXPECT_NE(report.find(fragment), std::string::npos) << fragment << "\n" << report;
  }
  // model, ranks, zeros, fixed_modes, controller, observers, verification, track_modes (none here)
  ASSERT_EQ(outcome.timings.size(), 8u);
  EXPECT_GT(outcome.total_seconds, 0.0);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
