// Ranks, staircase controllability, pseudo-inverse, sorted spectra and optimal spectrum matching.
#include "observer_design/numerics.h"
#include "test_numerics_models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace observer_design
{
namespace
{
using Complex = std::complex<double>;

TEST(NumericalRank, CountsRelativeToLargestSingularValue)
{
  Matrix m(3, 3);
  m << 1, 2, 3, 2, 4, 6, 1, 0, 1;
  EXPECT_EQ(numericalRank(m), 2);
  Matrix tiny = Matrix::Identity(3, 3);
  tiny(2, 2) = 1e-12;  // below 1e-9 relative
  EXPECT_EQ(numericalRank(tiny), 2);
  tiny(2, 2) = 1e-6;
  EXPECT_EQ(numericalRank(tiny), 3);
  EXPECT_EQ(numericalRank(1e-20 * Matrix::Identity(4, 4)), 4);  // relative, not absolute
  EXPECT_EQ(numericalRank(Matrix::Zero(3, 2)), 0);
  EXPECT_EQ(numericalRank(Matrix(0, 3)), 0);
  m(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(numericalRank(m), -1);
}

TEST(NumericalRank, PaperInputMatrixHasRankThree)
{
  const test_models::Plant plant = test_models::paperPlant();
  EXPECT_EQ(numericalRank(plant.B_all()), 3);
}

TEST(ControllabilityRank, PaperAndChainsAreControllable)
{
  const test_models::Plant paper = test_models::paperPlant();
  EXPECT_EQ(controllabilityRank(paper.A, paper.B_all()), 4);
  for (int robots : {2, 3, 5, 8})
  {
    const test_models::Plant chain = test_models::chainPlant(robots);
    EXPECT_EQ(controllabilityRank(chain.A, chain.B_all()), 3 * robots - 1) << robots << " robots";
  }
}

TEST(ControllabilityRank, DetectsUncontrollableModes)
{
  Matrix a = Matrix::Zero(3, 3);
  a.diagonal() << 1, 2, 3;
  Vector b(3);
  b << 1, 1, 0;
  EXPECT_EQ(controllabilityRank(a, b), 2);
  // A similarity transform hides the structure but not the rank.
  Matrix t(3, 3);
  t << 1, 2, 0, 0, 1, 3, 1, 0, 1;
  EXPECT_EQ(controllabilityRank(t * a * t.inverse(), t * b), 2);
  EXPECT_EQ(controllabilityRank(a, Matrix::Zero(3, 1)), 0);
  EXPECT_EQ(controllabilityRank(a, Matrix::Zero(2, 1)), -1);  // size mismatch
}

TEST(ControllabilityRank, StaircaseSucceedsWhereKrylovPowersFail)
{
  // diag(1..20) with b = 1 is controllable, but [b, Ab, ..., A^19 b] is numerically rank deficient.
  const int n = 20;
  Matrix a = Matrix::Zero(n, n);
  for (int k = 0; k < n; ++k)
  {
    a(k, k) = k + 1.0;
  }
  const Vector b = Vector::Ones(n);
  Matrix krylov(n, n);
  krylov.col(0) = b;
  for (int k = 1; k < n; ++k)
  {
    krylov.col(k) = a * krylov.col(k - 1);
  }
  EXPECT_LT(numericalRank(krylov), n);
  EXPECT_EQ(controllabilityRank(a, b), n);
}

TEST(PseudoInverse, MatchesMoorePenroseConditions)
{
  Matrix m(3, 2);
  m << 1, 2, 2, 4, 0, 0;  // rank 1
  const Matrix p = pseudoInverse(m);
  EXPECT_LT((m * p * m - m).norm(), 1e-12);
  EXPECT_LT((p * m * p - p).norm(), 1e-12);
  EXPECT_LT((m * p - (m * p).transpose()).norm(), 1e-12);
  EXPECT_LT((p * m - (p * m).transpose()).norm(), 1e-12);
}

TEST(SortedEigenvalues, SortsByRealThenImaginary)
{
  Matrix m(4, 4);
  m << -1, 2, 0, 0, -2, -1, 0, 0, 0, 0, -3, 0, 0, 0, 0, 5;
  const ComplexVector e = sortedEigenvalues(m);
  ASSERT_EQ(e.size(), 4);
  EXPECT_NEAR(std::abs(e(0) - Complex(-3, 0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(e(1) - Complex(-1, -2)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(e(2) - Complex(-1, 2)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(e(3) - Complex(5, 0)), 0.0, 1e-12);
  EXPECT_EQ(sortedEigenvalues(Matrix::Zero(2, 3)).size(), 0);
  Matrix bad = Matrix::Identity(2, 2);
  bad(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sortedEigenvalues(bad).size(), 0);
}

TEST(SpectrumDistance, IsTheOptimalBottleneckMatching)
{
  // A greedy nearest-first match in sorted order pairs 0 with 0.9 and leaves 1 for -1 (distance 2);
  // the optimum pairs 0 with -1 and 1 with 0.9 (distance 1).
  ComplexVector x(2), y(2);
  x << Complex(1, 0), Complex(0, 0);
  y << Complex(0.9, 0), Complex(-1, 0);
  EXPECT_NEAR(spectrumDistance(x, y), 1.0, 1e-15);
  EXPECT_NEAR(spectrumDistance(y, x), 1.0, 1e-15);
}

TEST(SpectrumDistance, HandlesRepeatedAndComplexValues)
{
  ComplexVector x(4), y(4);
  x << -4, -4, -4, -1;
  y << -1, -4, -1, -4;
  EXPECT_NEAR(spectrumDistance(x, y), 3.0, 1e-15);  // one -4 must go to a -1
  ComplexVector p(3), q(3);
  p << Complex(-1, 2), Complex(-1, -2), Complex(-4, 0);
  q << Complex(-4, 1e-9), Complex(-1, -2), Complex(-1, 2 + 1e-3);
  EXPECT_NEAR(spectrumDistance(p, q), 1e-3, 1e-12);
  ComplexVector many = ComplexVector::Constant(50, Complex(-4, 0));
  ComplexVector perturbed = many;
  perturbed(17) += Complex(0, 1e-7);
  EXPECT_NEAR(spectrumDistance(many, perturbed), 1e-7, 1e-15);
}

TEST(SpectrumDistance, RejectsDifferentSizesAndNonFinite)
{
  EXPECT_TRUE(std::isinf(spectrumDistance(ComplexVector::Zero(2), ComplexVector::Zero(3))));
  ComplexVector x = ComplexVector::Zero(2);
  x(1) = Complex(std::numeric_limits<double>::quiet_NaN(), 0);
  EXPECT_TRUE(std::isinf(spectrumDistance(x, ComplexVector::Zero(2))));
  EXPECT_EQ(spectrumDistance(ComplexVector(), ComplexVector()), 0.0);
}

}  // namespace
}  // namespace observer_design

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
