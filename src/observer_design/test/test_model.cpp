// The model builder: the paper's Section 4 matrices exactly, and the generated N-robot structure.
#include <observer_design/model.h>
#include <observer_design/spec.h>

#include <gtest/gtest.h>

#include <array>
#include <complex>
#include <random>
#include <string>
#include <vector>

using observer_design::Matrix;

namespace
{
const std::string scenario(const std::string& name)
{
  return std::string(SCENARIO_DIR) + "/" + name;
}
}  // namespace

TEST(PlatoonModel, PaperSectionFourReproducesThePapersMatricesExactly)
{
  const auto parsed = observer_design::parseSpecFile(scenario("paper_section4.yaml"));
  ASSERT_TRUE(parsed.ok()) << parsed.errorText();
  const auto& spec = parsed.spec;
  const auto model = observer_design::buildPlatoonModel(spec.platoon_functions.H, 2, spec.nominal_speed);
  Matrix a = Matrix::Zero(4, 4);
  a(3, 0) = 2.0;
  a(3, 1) = 2.0;
  Matrix b1(4, 2), b2(4, 2);
  b1 << 0, 1, 0, 0, 1, 0.2, 0, 0.5;
  b2 << 0, 0, 0, 1, -1, -0.2, 0, 0.5;
  Matrix c1(3, 4), c2(3, 4);
  c1 << 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  c2 << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  // Exactly: every entry is a product of spec numbers with 0 or 1, so no rounding is involved.
  EXPECT_EQ((model.A - a).cwiseAbs().maxCoeff(), 0.0) << model.A;
  EXPECT_EQ((model.B[0] - b1).cwiseAbs().maxCoeff(), 0.0) << model.B[0];
  EXPECT_EQ((model.B[1] - b2).cwiseAbs().maxCoeff(), 0.0) << model.B[1];
  EXPECT_EQ((model.C[0] - c1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((model.C[1] - c2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(model.states, (std::vector<std::string>{"theta_bar_1", "theta_bar_2", "h_1", "h_2"}));
  EXPECT_EQ(model.otherInputs(0), b2);
  EXPECT_EQ(model.otherInputs(1), b1);
}

TEST(PlatoonModel, GeneratedChainHasTheDocumentedStructure)
{
  const int n_robots = 4;
  const double alpha = 0.2, beta = 0.5, a = 2.0;
  const std::vector<std::array<int, 2>> chain = {{0, 1}, {1, 2}, {2, 3}};
  const Matrix h = observer_design::generatedPlatoonH(n_robots, chain, alpha, beta);
  ASSERT_EQ(h.rows(), 2 * n_robots - 1);
  ASSERT_EQ(h.cols(), 3 * n_robots);
  // Row 1 (second along-track difference): xi_2 - xi_3 + alpha (theta_2 - theta_3).
  EXPECT_EQ(h(1, 1), 1.0);
  EXPECT_EQ(h(1, 2), -1.0);
  EXPECT_EQ(h(1, 2 * n_robots + 1), alpha);
  EXPECT_EQ(h(1, 2 * n_robots + 2), -alpha);
  // Last row: centroid of the look-ahead points across track.
  for (int j = 0; j < n_robots; ++j)
  {
    EXPECT_EQ(h(6, n_robots + j), 1.0);
    EXPECT_EQ(h(6, 2 * n_robots + j), beta);
    EXPECT_EQ(h(6, j), 0.0);
  }
  const auto model = observer_design::buildPlatoonModel(h, n_robots, a);
  const int n = 3 * n_robots - 1;
  ASSERT_EQ(model.stateDimension(), n);
  // A: a H_eta in the h rows, theta columns; zero elsewhere.
  EXPECT_EQ(model.A.topRows(n_robots).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(model.A.rightCols(n - n_robots).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(model.A(n_robots + 3, 0), a);  // first cross-track difference: eta_1 - eta_2
  EXPECT_EQ(model.A(n_robots + 3, 1), -a);
  // B_j: omega_j drives theta_bar_j; v_bar_j enters only the along-track differences.
  for (int j = 0; j < n_robots; ++j)
  {
    EXPECT_EQ(model.B[j](j, 1), 1.0);
    EXPECT_EQ(model.B[j].block(n_robots + n_robots - 1, 0, n_robots, 1).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(model.C[j].rows(), 2 * n_robots);
    EXPECT_EQ(model.C[j](0, j), 1.0);
  }
  EXPECT_EQ(model.stackedB().cols(), 2 * n_robots);
  const auto problem = model.robotProblem(2, Matrix::Ones(2 * n_robots, n));
  EXPECT_EQ(problem.B_rest.cols(), 2 * (n_robots - 1));
  EXPECT_EQ(problem.F_i.rows(), 2);
}

TEST(PlatoonModel, StarTreeDifferencesTheLeaderWithEveryOtherRobot)
{
  const Matrix h = observer_design::generatedPlatoonH(3, {{0, 1}, {0, 2}}, 0.0, 0.12);
  EXPECT_EQ(h(1, 0), 1.0);
  EXPECT_EQ(h(1, 2), -1.0);
  EXPECT_EQ(h(1, 1), 0.0);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

TEST(PlatoonModel, StarTreeZerosFromTheSelectionShortcutMatchTheFullPencil)
{
  // Robot 0 is the hub: edges (0, j). Every C_i is a row selection, so computeInvariantZeros works on the
  // N - 1 unmeasured headings only; AB08ND on the full (3N - 1)-state pencil must give the same zeros.
  const int n_robots = 6;
  std::vector<std::array<int, 2>> edges;
  for (int j = 1; j < n_robots; ++j)
  {
    edges.push_back({0, j});
  }
  const observer_design::PlatoonModel model =
      observer_design::buildPlatoonModel(observer_design::generatedPlatoonH(n_robots, edges, 0.2, 0.5), n_robots, 2.0);
  for (int i = 0; i < n_robots; ++i)
  {
    const observer_design::ZerosResult reduced =
        observer_design::computeInvariantZeros(model.A, model.otherInputs(i), model.C[i]);
    const observer_design::ZerosResult full =
        observer_design::computeInvariantZerosFullPencil(model.A, model.otherInputs(i), model.C[i]);
    ASSERT_TRUE(reduced.ok && full.ok) << reduced.message << full.message;
    ASSERT_EQ(full.zeros.size(), n_robots - 1) << "robot " << i;
    ASSERT_EQ(reduced.zeros.size(), full.zeros.size()) << "robot " << i;
    EXPECT_LT(observer_design::spectrumDistance(reduced.zeros, full.zeros), 1e-9) << "robot " << i;
    EXPECT_LT(observer_design::spectrumDistance(
                  reduced.zeros, observer_design::ComplexVector::Constant(n_robots - 1, std::complex<double>(-4, 0))),
              1e-9)
        << "robot " << i;
    EXPECT_EQ(reduced.normal_rank, full.normal_rank) << "robot " << i;
  }
}

namespace
{
/// The pipeline's zeros (computeInvariantZerosAll, shared compression where the structure allows) against
/// AB08ND on each robot's reduced system (the reference path), and on the full pencil for small models.
void expectAllZerosMatchThePerRobotReference(const observer_design::PlatoonModel& model, const std::string& what)
{
  const std::vector<observer_design::ZerosResult> all =
      observer_design::computeInvariantZerosAll(model.A, model.B, model.C);
  ASSERT_EQ(static_cast<int>(all.size()), model.num_robots) << what;
  for (int i = 0; i < model.num_robots; ++i)
  {
    const Matrix b_rest = model.otherInputs(i);
    const observer_design::ZerosResult reference =
        observer_design::computeInvariantZerosReducedPencil(model.A, b_rest, model.C[i]);
    const std::string robot = what + ", robot " + std::to_string(i);
    ASSERT_TRUE(all[i].ok && reference.ok) << robot << ": " << all[i].message << reference.message;
    ASSERT_EQ(all[i].zeros.size(), reference.zeros.size()) << robot;
    const double scale = 1.0 + (reference.zeros.size() > 0 ? reference.zeros.cwiseAbs().maxCoeff() : 0.0);
    EXPECT_LT(observer_design::spectrumDistance(all[i].zeros, reference.zeros), 1e-8 * scale) << robot;
    EXPECT_EQ(all[i].normal_rank, reference.normal_rank) << robot;
    if (model.stateDimension() <= 30)
    {
      const observer_design::ZerosResult full =
          observer_design::computeInvariantZerosFullPencil(model.A, b_rest, model.C[i]);
      ASSERT_EQ(all[i].zeros.size(), full.zeros.size()) << robot;
      EXPECT_LT(observer_design::spectrumDistance(all[i].zeros, full.zeros), 1e-8 * scale) << robot;
      EXPECT_EQ(all[i].normal_rank, full.normal_rank) << robot;
    }
  }
}
}  // namespace

TEST(PlatoonModel, ZerosOfAllRobotsAtOnceMatchThePerRobotPencils)
{
  // Chains and stars (the shared compression applies), for N up to 40.
  for (int n_robots : {2, 3, 4, 7, 12, 40})
  {
    std::vector<std::array<int, 2>> chain, star;
    for (int j = 1; j < n_robots; ++j)
    {
      chain.push_back({j - 1, j});
      star.push_back({0, j});
    }
    const observer_design::PlatoonModel chain_model = observer_design::buildPlatoonModel(
        observer_design::generatedPlatoonH(n_robots, chain, 0.2, 0.5), n_robots, 2.0);
    expectAllZerosMatchThePerRobotReference(chain_model, std::to_string(n_robots) + "-robot chain");
    const std::vector<observer_design::ZerosResult> zeros =
        observer_design::computeInvariantZerosAll(chain_model.A, chain_model.B, chain_model.C);
    for (const auto& z : zeros)
    {
      EXPECT_LT(observer_design::spectrumDistance(
                    z.zeros, observer_design::ComplexVector::Constant(n_robots - 1, std::complex<double>(-4, 0))),
                1e-9);
    }
    expectAllZerosMatchThePerRobotReference(
        observer_design::buildPlatoonModel(observer_design::generatedPlatoonH(n_robots, star, 0.3, 0.25), n_robots,
                                           0.5),
        std::to_string(n_robots) + "-robot star");
  }
  // Arc models (A22 and the input structure change with the curvature and the lanes).
  for (int n_robots : {3, 5})
  {
    std::vector<std::array<int, 2>> chain;
    for (int j = 1; j < n_robots; ++j)
    {
      chain.push_back({j - 1, j});
    }
    const Matrix h = observer_design::generatedPlatoonH(n_robots, chain, 0.2, 0.5);
    observer_design::Vector lanes(n_robots);
    for (int j = 0; j < n_robots; ++j)
    {
      lanes(j) = 0.4 * j - 0.6;
    }
    for (double kappa : {0.5, -0.8})
    {
      expectAllZerosMatchThePerRobotReference(observer_design::buildArcPlatoonModel(h, n_robots, 2.0, kappa, lanes),
                                              std::to_string(n_robots) + " robots on an arc " + std::to_string(kappa));
    }
  }
  // Explicit random H: k = 2N - 1 and fewer functions (the common constant columns may then keep full rank).
  std::mt19937 generator(4242);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int n_robots : {3, 4, 6})
  {
    for (int k : {2 * n_robots - 1, n_robots, n_robots - 1})
    {
      Matrix h(k, 3 * n_robots);
      for (Eigen::Index e = 0; e < h.size(); ++e)
      {
        h.data()[e] = normal(generator);
      }
      expectAllZerosMatchThePerRobotReference(observer_design::buildPlatoonModel(h, n_robots, 1.5),
                                              "random H, N = " + std::to_string(n_robots) +
                                                  ", k = " + std::to_string(k));
    }
  }
}
