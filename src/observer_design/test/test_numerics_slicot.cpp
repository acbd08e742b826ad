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

/// computeInvariantZeros (with the elimination of the directly actuated unmeasured states) against both
/// reference paths: AB08ND on the reduced system and on the full pencil.
void expectSameZerosAsReferences(const Matrix& a, const Matrix& b, const Matrix& c, const std::string& what)
{
  const ZerosResult fast = computeInvariantZeros(a, b, c);
  const ZerosResult reduced = computeInvariantZerosReducedPencil(a, b, c);
  const ZerosResult full = computeInvariantZerosFullPencil(a, b, c);
  ASSERT_TRUE(fast.ok && reduced.ok && full.ok) << what << ": " << fast.message << reduced.message << full.message;
  ASSERT_EQ(reduced.zeros.size(), full.zeros.size()) << what;
  ASSERT_EQ(fast.zeros.size(), full.zeros.size()) << what;
  const double scale = 1.0 + (full.zeros.size() > 0 ? full.zeros.cwiseAbs().maxCoeff() : 0.0);
  EXPECT_LT(spectrumDistance(fast.zeros, full.zeros), 1e-8 * scale) << what;
  EXPECT_LT(spectrumDistance(fast.zeros, reduced.zeros), 1e-8 * scale) << what;
  EXPECT_EQ(fast.normal_rank, full.normal_rank) << what;
  EXPECT_EQ(reduced.normal_rank, full.normal_rank) << what;
}

Matrix randomMatrix(std::mt19937* generator, int rows, int cols)
{
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix out(rows, cols);
  for (Eigen::Index k = 0; k < out.size(); ++k)
  {
    out.data()[k] = normal(*generator);
  }
  return out;
}

TEST(InvariantZeros, InputEliminationMatchesTheReferencePathsOnRandomSystems)
{
  std::mt19937 generator(20261215);
  // n = 9 states, the first 4 measured (in a scrambled order, one row scaled), 5 unmeasured ones each driven
  // by an input of its own (entries d_k != 1, columns out of order), plus `extra` inputs on the measured rows.
  const int n = 9, p = 4, n2 = n - p;
  Matrix c = Matrix::Zero(p, n);
  c(0, 2) = 1.0;
  c(1, 0) = -3.0;
  c(2, 3) = 1.0;
  c(3, 1) = 0.5;
  for (int extra : {0, 1, 2, 3})
  {
    for (int trial = 0; trial < 4; ++trial)
    {
      const int m = n2 + extra;
      Matrix b = randomMatrix(&generator, n, m);
      b.bottomRows(n2).setZero();
      const std::vector<int> driver = {3, 0, 4, 1, 2};  // input of each unmeasured state
      for (int k = 0; k < n2; ++k)
      {
        b(p + k, driver[static_cast<size_t>(k)] + extra) = 0.5 + k;
      }
      Matrix a = randomMatrix(&generator, n, n);
      if (trial % 2 == 1)
      {
        a.bottomRightCorner(n2, n2).setZero();  // A22 = 0, as in the straight platoon model
      }
      expectSameZerosAsReferences(a, b, c, "extra " + std::to_string(extra) + ", trial " + std::to_string(trial));
    }
  }
  // With p = n2 outputs and no extra input the eliminated pencil is square: n2 finite zeros generically.
  const Matrix a_square = randomMatrix(&generator, 8, 8);
  Matrix b_square = Matrix::Zero(8, 4);
  Matrix c_square = Matrix::Zero(4, 8);
  for (int k = 0; k < 4; ++k)
  {
    c_square(k, k) = 1.0;
    b_square(4 + k, k) = 2.0;
    b_square.block(0, k, 4, 1) = randomMatrix(&generator, 4, 1);
  }
  ASSERT_EQ(computeInvariantZerosFullPencil(a_square, b_square, c_square).zeros.size(), 4);
  expectSameZerosAsReferences(a_square, b_square, c_square, "square");
}

/// A plant with the platoon's structure in random numbers: robot j's private state j is measured by it alone
/// and driven by its first input (entry 1 + j); its second input acts on the q common states only, through
/// Y = P R of rank `rank_y`; every robot measures its private state and all common ones.
Plant randomPlatoonLikePlant(std::mt19937* generator, int robots, int common, int rank_y)
{
  Plant plant;
  const int n = robots + common;
  plant.A = randomMatrix(generator, n, n);
  const Matrix y = randomMatrix(generator, common, rank_y) * randomMatrix(generator, rank_y, robots);
  for (int j = 0; j < robots; ++j)
  {
    Matrix b = Matrix::Zero(n, 2);
    b(j, 0) = 1.0 + j;
    b.block(robots, 0, common, 1) = randomMatrix(generator, common, 1);
    b.block(robots, 1, common, 1) = y.col(j);
    plant.B.push_back(b);
    Matrix c = Matrix::Zero(1 + common, n);
    c(0, j) = 1.0;
    c.block(1, robots, common, common).setIdentity();
    plant.C.push_back(c);
  }
  return plant;
}

/// computeInvariantZerosAll against computeInvariantZerosReducedPencil and the full pencil, robot by robot.
void expectAllRobotsMatchTheReference(const Plant& plant, const std::string& what)
{
  const std::vector<ZerosResult> all = computeInvariantZerosAll(plant.A, plant.B, plant.C);
  ASSERT_EQ(all.size(), plant.B.size()) << what;
  for (size_t i = 0; i < plant.B.size(); ++i)
  {
    const RobotProblem problem = plant.problem(i, Matrix::Zero(plant.B_all().cols(), plant.A.rows()));
    const ZerosResult reference = computeInvariantZerosReducedPencil(problem.A, problem.B_rest, problem.C);
    const ZerosResult full = computeInvariantZerosFullPencil(problem.A, problem.B_rest, problem.C);
    const std::string robot = what + ", robot " + std::to_string(i);
    ASSERT_TRUE(all[i].ok && reference.ok && full.ok) << robot << ": " << all[i].message;
    ASSERT_EQ(all[i].zeros.size(), full.zeros.size()) << robot;
    ASSERT_EQ(reference.zeros.size(), full.zeros.size()) << robot;
    const double scale = 1.0 + (full.zeros.size() > 0 ? full.zeros.cwiseAbs().maxCoeff() : 0.0);
    EXPECT_LT(spectrumDistance(all[i].zeros, full.zeros), 1e-8 * scale) << robot;
    EXPECT_LT(spectrumDistance(all[i].zeros, reference.zeros), 1e-8 * scale) << robot;
    EXPECT_EQ(all[i].normal_rank, full.normal_rank) << robot;
  }
}

TEST(InvariantZeros, SharedCompressionMatchesPerRobotZerosOnChainsAndRandomPlants)
{
  for (int robots : {2, 3, 5, 8, 13})
  {
    expectAllRobotsMatchTheReference(chainPlant(robots), std::to_string(robots) + "-robot chain");
  }
  expectAllRobotsMatchTheReference(paperPlant(), "paper");
  std::mt19937 generator(777);
  // Square compressed pencils (1 + q - rank = robots - 1 rows and columns); the private row is constant (no
  // other robot drives robot i's state), so robots - 2 finite zeros per robot.
  const Plant square = randomPlatoonLikePlant(&generator, 6, 6, 2);
  ASSERT_EQ(computeInvariantZerosAll(square.A, square.B, square.C)[0].zeros.size(), 4);
  expectAllRobotsMatchTheReference(square, "random, square");
  expectAllRobotsMatchTheReference(randomPlatoonLikePlant(&generator, 5, 7, 2), "random, tall");
  expectAllRobotsMatchTheReference(randomPlatoonLikePlant(&generator, 5, 3, 3), "random, wide");
  // Y of full column rank: removing a robot's column loses rank, so every robot takes the per-robot path.
  expectAllRobotsMatchTheReference(randomPlatoonLikePlant(&generator, 4, 6, 4), "random, Y full column rank");
  // A second input that also drives a private state: no scaled selection, per-robot path.
  Plant mixed = randomPlatoonLikePlant(&generator, 5, 6, 2);
  mixed.B[2](1, 1) = 0.7;
  expectAllRobotsMatchTheReference(mixed, "random, mixed inputs");
  // One robot measuring an extra common state only it sees: its private rows differ from the others'.
  Plant extra_row = randomPlatoonLikePlant(&generator, 5, 6, 2);
  extra_row.C[3].row(1).setZero();
  extra_row.C[3](1, 0) = 1.0;  // robot 3 measures robot 0's private state instead of the first common one
  expectAllRobotsMatchTheReference(extra_row, "random, one robot with another measurement");
  EXPECT_FALSE(computeInvariantZerosAll(paperPlant().A, paperPlant().B, {paperPlant().C[0]})[0].ok);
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
  EXPECT_NE(by_random.message.find("4 of at most 4 trials"), std::string::npos) << by_random.message;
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
    // No eigenvalue survives the first trial, so the other three are not needed.
    EXPECT_NE(random.message.find("1 of at most 4 trials"), std::string::npos) << random.message;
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
