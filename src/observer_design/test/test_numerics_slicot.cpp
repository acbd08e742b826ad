// LQR (SB02OD), pole placement (SB01BD), invariant zeros (AB08ND) and decentralised fixed modes.
#include "observer_design/numerics.h"
#include "test_numerics_models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace observer_design
{
namespace
{
using Complex = std::complex<double>;
using test_models::chainPlant;
using test_models::paperPlant;
using test_models::Plant;

ComplexVector paperPoles()
{
  ComplexVector poles(4);
  poles << Complex(-1.5, 1.5), Complex(-1.5, -1.5), Complex(-0.8, 0), Complex(-0.5, 0);
  return poles;
}

double riccatiResidual(const Matrix& a, const Matrix& b, const Matrix& q, const Matrix& r, const Matrix& x)
{
  return (a.transpose() * x + x * a - x * b * r.inverse() * b.transpose() * x + q).norm();
}

TEST(Lqr, PaperRankDeficientInputSatisfiesRiccati)
{
  const Plant plant = paperPlant();
  const Matrix b = plant.B_all();
  const Matrix q = Matrix::Identity(4, 4), r = Matrix::Identity(4, 4);
  const FeedbackResult lqr = solveLqr(plant.A, b, q, r);
  ASSERT_TRUE(lqr.ok) << lqr.message;
  EXPECT_LT(riccatiResidual(plant.A, b, q, r, lqr.P), 1e-10);
  EXPECT_LT((lqr.P - lqr.P.transpose()).norm(), 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix>(lqr.P).eigenvalues().minCoeff(), 0.0);
  EXPECT_LT((lqr.F + b.transpose() * lqr.P).norm(), 1e-12);  // F = -R^-1 B' P
  EXPECT_LT(sortedEigenvalues(plant.A + b * lqr.F).real().maxCoeff(), 0.0);
  // Rank-3 B: the v1 and v2 columns are opposite, so are the optimal gains' rows.
  EXPECT_LT((lqr.F.row(0) + lqr.F.row(2)).norm(), 1e-10);
}

TEST(Lqr, WeightedChainSatisfiesRiccati)
{
  const Plant plant = chainPlant(5);
  const Matrix b = plant.B_all();
  const Matrix q = Matrix::Identity(14, 14);
  Matrix r = Matrix::Identity(10, 10);
  for (int k = 1; k < 10; k += 2)
  {
    r(k, k) = 20.0;  // omega weights
  }
  const FeedbackResult lqr = solveLqr(plant.A, b, q, r);
  ASSERT_TRUE(lqr.ok) << lqr.message;
  EXPECT_LT(riccatiResidual(plant.A, b, q, r, lqr.P), 1e-9);
  EXPECT_LT(sortedEigenvalues(plant.A + b * lqr.F).real().maxCoeff(), 0.0);
}

TEST(Lqr, LargeProblemUsesTheSchurMethodAndSatisfiesRiccati)
{
  const Plant plant = chainPlant(25);  // n = 74: above the size where SB02MD is tried first
  const Matrix b = plant.B_all();
  const Eigen::Index n = plant.A.rows();
  const Matrix q = Matrix::Identity(n, n), r = Matrix::Identity(b.cols(), b.cols());
  const FeedbackResult lqr = solveLqr(plant.A, b, q, r);
  ASSERT_TRUE(lqr.ok) << lqr.message;
  EXPECT_NE(lqr.message.find("SB02MD"), std::string::npos) << lqr.message;
  EXPECT_LT(riccatiResidual(plant.A, b, q, r, lqr.P) / (1.0 + lqr.P.norm()), 1e-10);
  EXPECT_LT(sortedEigenvalues(plant.A + b * lqr.F).real().maxCoeff(), 0.0);
  // An ill-conditioned R keeps SB02OD (no R^-1 formed).
  Matrix r_stiff = r;
  r_stiff(0, 0) = 1e-8;
  const FeedbackResult stiff = solveLqr(plant.A, b, q, r_stiff);
  ASSERT_TRUE(stiff.ok) << stiff.message;
  EXPECT_NE(stiff.message.find("SB02OD"), std::string::npos) << stiff.message;
}

TEST(Lqr, RejectsBadInput)
{
  Matrix a = Matrix::Zero(2, 2);
  a(0, 0) = 1.0;
  a(1, 1) = -1.0;
  Matrix b(2, 1);
  b << 0, 1;  // the unstable mode is not controllable
  const FeedbackResult unstabilisable = solveLqr(a, b, Matrix::Identity(2, 2), Matrix::Identity(1, 1));
  EXPECT_FALSE(unstabilisable.ok);
  EXPECT_FALSE(unstabilisable.message.empty());
  b << 1, 1;
  EXPECT_FALSE(solveLqr(a, b, Matrix::Identity(2, 2), Matrix::Zero(1, 1)).ok);       // R singular
  EXPECT_FALSE(solveLqr(a, b, -Matrix::Identity(2, 2), Matrix::Identity(1, 1)).ok);  // Q indefinite
  EXPECT_FALSE(solveLqr(a, b, Matrix::Identity(3, 3), Matrix::Identity(1, 1)).ok);   // size
  Matrix nan_a = a;
  nan_a(0, 1) = std::numeric_limits<double>::quiet_NaN();
  const FeedbackResult with_nan = solveLqr(nan_a, b, Matrix::Identity(2, 2), Matrix::Identity(1, 1));
  EXPECT_FALSE(with_nan.ok);
  EXPECT_NE(with_nan.message.find("NaN"), std::string::npos) << with_nan.message;
  ASSERT_TRUE(solveLqr(a, b, Matrix::Identity(2, 2), Matrix::Identity(1, 1)).ok);
}

TEST(PlacePoles, PaperPolesWithRankThreeInput)
{
  const Plant plant = paperPlant();
  const Matrix b = plant.B_all();
  const FeedbackResult placed = placePoles(plant.A, b, paperPoles());
  ASSERT_TRUE(placed.ok) << placed.message;
  EXPECT_NE(placed.message.find("rank 3"), std::string::npos) << placed.message;
  EXPECT_LT(spectrumDistance(sortedEigenvalues(plant.A + b * placed.F), paperPoles()), 1e-10);
}

TEST(PlacePoles, PaperFeedbackHasThePublishedPoles)
{
  const Plant plant = paperPlant();
  const ComplexVector eig = sortedEigenvalues(plant.A + plant.B_all() * test_models::paperF());
  EXPECT_LT(spectrumDistance(eig, paperPoles()), 1e-3);
  EXPECT_GT(spectrumDistance(eig, paperPoles()), 1e-7);  // printed to 4 decimals, so not exact
}

TEST(PlacePoles, RepeatedPoles)
{
  const Plant plant = paperPlant();
  const Matrix b = plant.B_all();
  ComplexVector twice(4);
  twice << -1, -1, -2, -2;
  const FeedbackResult placed = placePoles(plant.A, b, twice);
  ASSERT_TRUE(placed.ok) << placed.message;
  EXPECT_LT(spectrumDistance(sortedEigenvalues(plant.A + b * placed.F), twice), 1e-6);
  // Multiplicity 4 > rank B = 3 forces a Jordan block; eigenvalues are then only accurate to ~eps^(1/2).
  const ComplexVector four = ComplexVector::Constant(4, Complex(-2, 0));
  const FeedbackResult jordan = placePoles(plant.A, b, four);
  ASSERT_TRUE(jordan.ok) << jordan.message;
  const Matrix closed = plant.A + b * jordan.F;
  EXPECT_LT(spectrumDistance(sortedEigenvalues(closed), four), 1e-3);
  // The characteristic polynomial is exactly (s + 2)^4: check det(closed + 2 I) and the trace.
  EXPECT_NEAR(closed.trace(), -8.0, 1e-9);
  EXPECT_NEAR((closed + 2.0 * Matrix::Identity(4, 4)).determinant(), 0.0, 1e-9);
}

TEST(PlacePoles, ChainWithComplexPoles)
{
  const Plant plant = chainPlant(3);
  const Matrix b = plant.B_all();
  ComplexVector poles(8);
  poles << Complex(-1, 1), Complex(-1, -1), Complex(-2, 0.5), Complex(-2, -0.5), -1.5, -2.5, -3, -0.7;
  const FeedbackResult placed = placePoles(plant.A, b, poles);
  ASSERT_TRUE(placed.ok) << placed.message;
  EXPECT_LT(spectrumDistance(sortedEigenvalues(plant.A + b * placed.F), poles), 1e-8);
}

TEST(PlacePoles, RejectsBadInput)
{
  const Plant plant = paperPlant();
  const Matrix b = plant.B_all();
  ComplexVector no_conjugate(4);
  no_conjugate << Complex(-1, 1), Complex(-1, 2), -1, -2;
  const FeedbackResult unpaired = placePoles(plant.A, b, no_conjugate);
  EXPECT_FALSE(unpaired.ok);
  EXPECT_NE(unpaired.message.find("conjugate"), std::string::npos) << unpaired.message;
  EXPECT_FALSE(placePoles(plant.A, b, paperPoles().head(3)).ok);
  Matrix a = Matrix::Zero(2, 2);
  a(0, 0) = 1.0;
  Matrix b_unc(2, 1);
  b_unc << 0, 1;
  ComplexVector two(2);
  two << -1, -2;
  const FeedbackResult uncontrollable = placePoles(a, b_unc, two);
  EXPECT_FALSE(uncontrollable.ok);
  EXPECT_NE(uncontrollable.message.find("uncontrollable"), std::string::npos) << uncontrollable.message;
}

TEST(InvariantZeros, SisoTransferFunction)
{
  // (s + 5) / ((s + 1)(s + 2)(s + 3)) in controllable canonical form.
  Matrix a(3, 3);
  a << 0, 1, 0, 0, 0, 1, -6, -11, -6;
  Matrix b(3, 1);
  b << 0, 0, 1;
  Matrix c(1, 3);
  c << 5, 1, 0;
  const ComplexVector zeros = invariantZeros(a, b, c);
  ASSERT_EQ(zeros.size(), 1);
  EXPECT_NEAR(std::abs(zeros(0) - Complex(-5, 0)), 0.0, 1e-10);
}

TEST(InvariantZeros, PaperRobotsHaveZeroAtMinusAOverBeta)
{
  const Plant plant = paperPlant();
  // Robot 1: inputs of robot 2 are the unknown ones, and vice versa.
  for (int i = 0; i < 2; ++i)
  {
    const ZerosResult zeros = computeInvariantZeros(plant.A, plant.B[1 - i], plant.C[i]);
    ASSERT_TRUE(zeros.ok) << zeros.message;
    ASSERT_EQ(zeros.zeros.size(), 1) << "robot " << i;
    EXPECT_NEAR(std::abs(zeros.zeros(0) - Complex(-4, 0)), 0.0, 1e-10);
  }
  const Plant behind = paperPlant(-0.5);  // look-behind point: the zero moves to +4
  const ComplexVector unstable = invariantZeros(behind.A, behind.B[1], behind.C[0]);
  ASSERT_EQ(unstable.size(), 1);
  EXPECT_NEAR(std::abs(unstable(0) - Complex(4, 0)), 0.0, 1e-10);
}

TEST(InvariantZeros, ChainZerosHaveMultiplicityNMinusOne)
{
  for (int robots : {2, 3, 5})
  {
    const Plant plant = chainPlant(robots);
    for (int i : {0, robots / 2, robots - 1})
    {
      const RobotProblem problem = plant.problem(static_cast<size_t>(i), Matrix::Zero(2 * robots, 3 * robots - 1));
      const ComplexVector zeros = invariantZeros(problem.A, problem.B_rest, problem.C);
      ASSERT_EQ(zeros.size(), robots - 1) << robots << " robots, robot " << i;
      EXPECT_LT(spectrumDistance(zeros, ComplexVector::Constant(robots - 1, Complex(-4, 0))), 1e-8);
    }
  }
}

/// The reduced (unmeasured-states) pencil used for a selection C against AB08ND on the full pencil.
void expectSameZerosAsFullPencil(const Matrix& a, const Matrix& b, const Matrix& c, int expected_count,
                                 const std::string& what)
{
  const ZerosResult reduced = computeInvariantZeros(a, b, c);
  const ZerosResult full = computeInvariantZerosFullPencil(a, b, c);
  ASSERT_TRUE(reduced.ok) << what << ": " << reduced.message;
  ASSERT_TRUE(full.ok) << what << ": " << full.message;
  ASSERT_EQ(full.zeros.size(), expected_count) << what;
  ASSERT_EQ(reduced.zeros.size(), full.zeros.size()) << what;
  EXPECT_LT(spectrumDistance(reduced.zeros, full.zeros), 1e-9) << what;
  EXPECT_EQ(reduced.normal_rank, full.normal_rank) << what;
}

TEST(InvariantZeros, SelectionShortcutMatchesFullPencilOnPaperAndChains)
{
  const Plant plant = paperPlant();
  for (int i = 0; i < 2; ++i)
  {
    expectSameZerosAsFullPencil(plant.A, plant.B[1 - i], plant.C[i], 1, "paper robot " + std::to_string(i));
  }
  for (int robots : {2, 3, 5, 8})
  {
    const Plant chain = chainPlant(robots);
    for (int i = 0; i < robots; ++i)
    {
      const RobotProblem problem = chain.problem(static_cast<size_t>(i), Matrix::Zero(2 * robots, 3 * robots - 1));
      const std::string what = std::to_string(robots) + " robots, robot " + std::to_string(i);
      expectSameZerosAsFullPencil(problem.A, problem.B_rest, problem.C, robots - 1, what);
      const ComplexVector zeros = invariantZeros(problem.A, problem.B_rest, problem.C);
      EXPECT_LT(spectrumDistance(zeros, ComplexVector::Constant(robots - 1, Complex(-4, 0))), 1e-9) << what;
    }
  }
}

TEST(InvariantZeros, SelectionShortcutMatchesFullPencilOnRandomSystems)
{
  std::mt19937 generator(20261213);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto random = [&](int rows, int cols) {
    Matrix out(rows, cols);
    for (int j = 0; j < cols; ++j)
    {
      for (int i = 0; i < rows; ++i)
      {
        out(i, j) = normal(generator);
      }
    }
    return out;
  };
  const int n = 7;
  // Square (3 in, 3 out, C B invertible): n - 3 = 4 finite zeros. Rows select states 5, 1, 3 out of order,
  // one with a non-unit gain.
  Matrix c = Matrix::Zero(3, n);
  c(0, 5) = 1.0;
  c(1, 1) = -2.5;
  c(2, 3) = 1.0;
  for (int trial = 0; trial < 5; ++trial)
  {
    expectSameZerosAsFullPencil(random(n, n), random(n, 3), c, 4, "square trial " + std::to_string(trial));
  }
  // C B = 0 (inputs act on unmeasured states only) and fewer inputs than outputs: tall system, generically
  // no zeros; 2 inputs, 2 outputs with C B = 0: relative degree 2 in each channel, n - 4 = 3 zeros.
  Matrix b = random(n, 2);
  b.row(5).setZero();
  b.row(1).setZero();
  b.row(3).setZero();
  expectSameZerosAsFullPencil(random(n, n), b, c, 0, "tall, C B = 0");
  const Matrix a = random(n, n);
  expectSameZerosAsFullPencil(a, b, c.topRows(2), 3, "square, C B = 0");
  // Every state measured: no finite zeros, normal rank = rank B.
  const ZerosResult all = computeInvariantZeros(a, b, Matrix::Identity(n, n));
  ASSERT_TRUE(all.ok) << all.message;
  EXPECT_EQ(all.zeros.size(), 0);
  EXPECT_EQ(all.normal_rank, 2);
  // Not a selection (two non-zeros in a row, or the same state twice): the full pencil is used.
  Matrix mixed = c;
  mixed(0, 2) = 0.3;
  expectSameZerosAsFullPencil(a, random(n, 3), mixed, 4, "general C");
  Matrix repeated = c;
  repeated(2, 3) = 0.0;
  repeated(2, 5) = 1.0;
  const ZerosResult twice = computeInvariantZeros(a, b, repeated);
  const ZerosResult twice_full = computeInvariantZerosFullPencil(a, b, repeated);
  ASSERT_TRUE(twice.ok && twice_full.ok);
  EXPECT_EQ(twice.zeros.size(), twice_full.zeros.size());
  EXPECT_LT(spectrumDistance(twice.zeros, twice_full.zeros), 1e-9);
}

TEST(InvariantZeros, RejectsBadInput)
{
  const ZerosResult bad = computeInvariantZeros(Matrix::Zero(3, 3), Matrix::Zero(2, 1), Matrix::Zero(1, 3));
  EXPECT_FALSE(bad.ok);
  EXPECT_FALSE(bad.message.empty());
  Matrix a = Matrix::Identity(2, 2);
  a(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(computeInvariantZeros(a, Matrix::Ones(2, 1), Matrix::Ones(1, 2)).ok);
  EXPECT_EQ(invariantZeros(a, Matrix::Ones(2, 1), Matrix::Ones(1, 2)).size(), 0);
}

/// x1' = x2 + u1, x2' = x3, x3' = u2; y1 = x1, y2 = x3: centrally controllable and observable, but with
/// u1 = k1 y1, u2 = k2 y2 the closed loop is upper triangular with the mode 0 untouched.
void systemWithFixedMode(Matrix* a, std::vector<Matrix>* b, std::vector<Matrix>* c)
{
  *a = Matrix::Zero(3, 3);
  (*a)(0, 1) = 1.0;
  (*a)(1, 2) = 1.0;
  Matrix b1 = Matrix::Zero(3, 1), b2 = Matrix::Zero(3, 1), c1 = Matrix::Zero(1, 3), c2 = Matrix::Zero(1, 3);
  b1(0, 0) = 1.0;
  b2(2, 0) = 1.0;
  c1(0, 0) = 1.0;
  c2(0, 2) = 1.0;
  *b = {b1, b2};
  *c = {c1, c2};
}

TEST(FixedModes, ConstructedSystemHasOne)
{
  Matrix a;
  std::vector<Matrix> b, c;
  systemWithFixedMode(&a, &b, &c);
  Matrix b_all(3, 2), c_all(2, 3);
  b_all << b[0], b[1];
  c_all << c[0], c[1];
  ASSERT_EQ(controllabilityRank(a, b_all), 3);
  ASSERT_EQ(controllabilityRank(a.transpose(), c_all.transpose()), 3);
  const FixedModesResult by_rank = computeDecentralizedFixedModes(a, b, c);
  ASSERT_TRUE(by_rank.ok) << by_rank.message;
  ASSERT_EQ(by_rank.fixed_modes.size(), 1);
  EXPECT_LT(std::abs(by_rank.fixed_modes(0)), 1e-6);
  const FixedModesResult by_random = computeDecentralizedFixedModes(a, b, c, 0);
  ASSERT_TRUE(by_random.ok) << by_random.message;
  EXPECT_NE(by_random.message.find("random"), std::string::npos);
  ASSERT_EQ(by_random.fixed_modes.size(), 1);
  EXPECT_LT(std::abs(by_random.fixed_modes(0)), 1e-6);
  // Letting station 2 also see x2 closes a loop through the mode and frees it.
  c[1](0, 1) = 1.0;
  EXPECT_EQ(decentralizedFixedModes(a, b, c).size(), 0);
}

TEST(FixedModes, ComplexFixedModeIsFoundWithItsConjugate)
{
  // An oscillator (+-2i) that only station 1 can move and only station 2 can see, plus a stable chain
  // that connects them only through the oscillator's input path: fixed iff the rank test drops at +-2i.
  Matrix a = Matrix::Zero(3, 3);
  a(0, 1) = 2.0;
  a(1, 0) = -2.0;
  a(2, 2) = -1.0;
  Matrix b1 = Matrix::Zero(3, 1), b2 = Matrix::Zero(3, 1), c1 = Matrix::Zero(1, 3), c2 = Matrix::Zero(1, 3);
  b1(0, 0) = 1.0;  // station 1 drives the oscillator ...
  c1(0, 2) = 1.0;  // ... but sees only x3
  b2(2, 0) = 1.0;  // station 2 drives x3 ...
  c2(0, 0) = 1.0;  // ... and sees the oscillator
  const ComplexVector fixed = decentralizedFixedModes(a, {b1, b2}, {c1, c2});
  // Loop: oscillator -> y2 -> u2 -> x3 -> y1 -> u1 -> oscillator, so nothing is fixed here ...
  EXPECT_EQ(fixed.size(), 0);
  // ... but with station 1 blind, neither the oscillator nor x3 (which nobody then sees) can be moved.
  c1(0, 2) = 0.0;
  const ComplexVector blind = decentralizedFixedModes(a, {b1, b2}, {c1, c2});
  ASSERT_EQ(blind.size(), 3);
  EXPECT_NEAR(std::abs(blind(0) - Complex(-1, 0)), 0.0, 1e-6);
  EXPECT_NEAR(std::abs(blind(1) - Complex(0, -2)), 0.0, 1e-6);
  EXPECT_NEAR(std::abs(blind(2) - Complex(0, 2)), 0.0, 1e-6);
}

TEST(FixedModes, NoneForPaperAndChains)
{
  const Plant paper = paperPlant();
  const FixedModesResult result = computeDecentralizedFixedModes(paper.A, paper.B, paper.C);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_EQ(result.fixed_modes.size(), 0);
  for (int robots : {2, 3, 5, 8})
  {
    const Plant chain = chainPlant(robots);
    EXPECT_EQ(decentralizedFixedModes(chain.A, chain.B, chain.C).size(), 0) << robots << " robots";
    const FixedModesResult random = computeDecentralizedFixedModes(chain.A, chain.B, chain.C, 0, 7);
    ASSERT_TRUE(random.ok);
    EXPECT_EQ(random.fixed_modes.size(), 0) << robots << " robots, random gains";
  }
}

TEST(FixedModes, RejectsBadInput)
{
  const Plant paper = paperPlant();
  EXPECT_FALSE(computeDecentralizedFixedModes(paper.A, paper.B, {paper.C[0]}).ok);
  std::vector<Matrix> bad_b = paper.B;
  bad_b[1](0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(computeDecentralizedFixedModes(paper.A, bad_b, paper.C).ok);
}

}  // namespace
}  // namespace observer_design

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
