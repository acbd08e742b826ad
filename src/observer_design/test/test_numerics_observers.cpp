// Functional observer synthesis and verification on the paper's two-robot example (docs/observer_design.md).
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
using test_models::paperF;
using test_models::paperPlant;
using test_models::Plant;

ComplexVector paperPoles()
{
  ComplexVector poles(4);
  poles << Complex(-1.5, 1.5), Complex(-1.5, -1.5), Complex(-0.8, 0), Complex(-0.5, 0);
  return poles;
}

Matrix exactPaperF(const Plant& plant)
{
  const FeedbackResult placed = placePoles(plant.A, plant.B_all(), paperPoles());
  EXPECT_TRUE(placed.ok) << placed.message;
  return placed.F;
}

TEST(Polewise, PaperObserversAreFirstOrderAtTheInvariantZero)
{
  const Plant plant = paperPlant();
  const Matrix f = paperF();
  std::vector<FunctionalObserver> observers;
  for (size_t i = 0; i < 2; ++i)
  {
    const RobotProblem problem = plant.problem(i, f);
    const ObserverResult result = synthesizePolewise(problem, {});
    ASSERT_TRUE(result.ok) << result.message;
    EXPECT_TRUE(result.exact);
    EXPECT_EQ(result.method, "polewise");
    ASSERT_EQ(result.observer.order, 1) << result.message;
    EXPECT_NEAR(result.observer.E(0, 0), -4.0, 1e-10);
    EXPECT_LT(result.residuals.residual_20, 1e-12);
    EXPECT_LT(result.residuals.residual_21, 1e-12);
    EXPECT_LT(result.residuals.residual_22, 1e-12);
    // The observer state is a multiple of h2 - beta theta_j (docs/observer_design.md, poles at -a/beta).
    const Matrix& l = result.observer.L;
    const int other = 1 - static_cast<int>(i);
    EXPECT_NEAR(l(0, other) / l(0, 3), -0.5, 1e-10);
    EXPECT_NEAR(l(0, 2), 0.0, 1e-10);
    EXPECT_NEAR(l(0, static_cast<int>(i)), 0.0, 1e-10);
    observers.push_back(result.observer);
  }
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, observers);
  ASSERT_TRUE(loop.ok) << loop.message;
  ASSERT_EQ(loop.eigenvalues.size(), 6);
  EXPECT_LT(spectrumDistance(loop.eigenvalues, test_models::expectedClosedLoop(plant, f, observers)), 1e-8);
  EXPECT_LT(loop.spectral_abscissa, -0.49);
}

TEST(Polewise, ExactFeedbackGivesThePaperSpectrum)
{
  const Plant plant = paperPlant();
  const Matrix f = exactPaperF(plant);
  const std::vector<ObserverResult> results = synthesizePolewiseAll(plant.A, plant.B, plant.C, f, {});
  ASSERT_EQ(results.size(), 2u);
  std::vector<FunctionalObserver> observers;
  for (const ObserverResult& result : results)
  {
    ASSERT_TRUE(result.ok) << result.message;
    EXPECT_EQ(result.observer.order, 1);
    observers.push_back(result.observer);
  }
  ComplexVector expected(6);
  expected << Complex(-1.5, 1.5), Complex(-1.5, -1.5), -0.8, -0.5, -4, -4;
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, observers);
  ASSERT_TRUE(loop.ok);
  EXPECT_LT(spectrumDistance(loop.eigenvalues, expected), 1e-8);
}

TEST(Polewise, BatchAndSingleRobotAgree)
{
  const Plant plant = paperPlant();
  const Matrix f = paperF();
  const std::vector<ObserverResult> batch = synthesizePolewiseAll(plant.A, plant.B, plant.C, f, {});
  for (size_t i = 0; i < 2; ++i)
  {
    const ObserverResult single = synthesizePolewise(plant.problem(i, f), {});
    ASSERT_TRUE(batch[i].ok && single.ok);
    EXPECT_EQ(batch[i].observer.order, single.observer.order);
    // Same observer up to scaling of z: K L and W agree.
    EXPECT_LT((batch[i].observer.K * batch[i].observer.L - single.observer.K * single.observer.L).norm(), 1e-10);
    EXPECT_LT((batch[i].observer.W - single.observer.W).norm(), 1e-10);
  }
}

TEST(Polewise, ExtraPolesAreNotUsedWhenTheZeroSuffices)
{
  const Plant plant = paperPlant();
  const ObserverResult result = synthesizePolewise(plant.problem(0, paperF()), {Complex(-6, 0), Complex(-2, 1)});
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_EQ(result.observer.order, 1);
  EXPECT_NEAR(result.observer.E(0, 0), -4.0, 1e-10);
}

TEST(Polewise, OrderZeroWhenFeedbackUsesOnlyMeasurements)
{
  const Plant plant = paperPlant();
  Matrix f = paperF();
  Matrix w1(2, 3);
  w1 << 0.3, -1.0, 2.0, 0.5, 0.25, -0.75;
  f.topRows(2) = w1 * plant.C[0];
  const ObserverResult result = synthesizePolewise(plant.problem(0, f), {});
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_EQ(result.observer.order, 0);
  EXPECT_LT((result.observer.W - w1).norm(), 1e-12);
  EXPECT_EQ(result.observer.L.rows(), 0);
  EXPECT_EQ(result.observer.L.cols(), 4);
  EXPECT_EQ(result.observer.K.rows(), 2);
  EXPECT_EQ(result.observer.K.cols(), 0);
}

TEST(Polewise, LookBehindPointMakesExactObserversUnstable)
{
  const Plant plant = paperPlant(-0.5);  // zero at +4
  const Matrix f = exactPaperF(plant);
  const ObserverResult result = synthesizePolewise(plant.problem(0, f), {Complex(-3, 0)});
  EXPECT_FALSE(result.ok);
  EXPECT_FALSE(result.exact);
  EXPECT_NE(result.message.find("+4.0"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("unstable"), std::string::npos) << result.message;
}

TEST(Polewise, GeneralOutputMatrixGivesTheSameObserver)
{
  // Mixing robot 1's measurements (C -> T C) changes no admissible row: same order, same realised feedback.
  const Plant plant = paperPlant();
  RobotProblem problem = plant.problem(0, paperF());
  const ObserverResult reference = synthesizePolewise(problem, {});
  Matrix mix(3, 3);
  mix << 1, 2, 0, 0, 1, -1, 0.5, 0, 2;  // invertible (det 1)
  problem.C = mix * problem.C;
  const ObserverResult mixed = synthesizePolewise(problem, {});
  ASSERT_TRUE(reference.ok && mixed.ok) << mixed.message;
  EXPECT_EQ(mixed.observer.order, 1);
  EXPECT_NEAR(mixed.observer.E(0, 0), -4.0, 1e-10);
  EXPECT_LT((mixed.observer.K * mixed.observer.L - reference.observer.K * reference.observer.L).norm(), 1e-10);
  EXPECT_LT((mixed.observer.W * mix - reference.observer.W).norm(), 1e-10);
}

TEST(Polewise, ComplexExtraPolesGiveARealSecondOrderBlock)
{
  // One robot, no unknown inputs, one measurement: admissible rows exist at every pole, so the offered
  // complex pair -2 +- 1i supplies the two rows F needs beyond rowspace(C).
  Matrix a(3, 3);
  a << 0, 1, 0, 0, 0, 1, -1, -2, -3;
  Matrix b(3, 1);
  b << 0, 0, 1;
  Matrix c(1, 3);
  c << 1, 0, 0;
  Matrix f(1, 3);
  f << -2.0, -3.0, -1.5;
  RobotProblem problem;
  problem.A = a;
  problem.B_own = b;
  problem.B_rest = Matrix(3, 0);
  problem.C = c;
  problem.F_i = f;
  const ObserverResult result = synthesizePolewise(problem, {Complex(-2, 1), Complex(-5, 0)});
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.observer.order, 2) << result.message;
  const ComplexVector poles = sortedEigenvalues(result.observer.E);
  ComplexVector expected(2);
  expected << Complex(-2, -1), Complex(-2, 1);
  EXPECT_LT(spectrumDistance(poles, expected), 1e-10);
  EXPECT_LT(result.residuals.residual_20 + result.residuals.residual_22, 1e-10);
  const ClosedLoop loop = closedLoop(a, {b}, {c}, {result.observer});
  ASSERT_TRUE(loop.ok);
  const ComplexVector controller = sortedEigenvalues(a + b * f);
  ComplexVector all(5);
  all << controller, expected;
  EXPECT_LT(spectrumDistance(loop.eigenvalues, all), 1e-8);
  // Without extra poles there is nothing to build the observer from.
  const ObserverResult none = synthesizePolewise(problem, {});
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.message.find("rows exist at every pole"), std::string::npos) << none.message;
}

TEST(Polewise, SingularPencilUsesQzAndKeepsOnlyTheFiniteZero)
{
  // x2 takes the unknown input; the reduced pencil [[1, 2], [0.5, -3 - s]] - s 0 has one infinite eigenvalue
  // and the finite zero -3 - 2 * 0.5 / 1 = -4, whose row l = x1 - 2 x3 realises any F with no x2 term.
  Matrix a(3, 3);
  a << -1, 1, 2, 0, -2, 1, 1, 0.5, -3;
  RobotProblem problem;
  problem.A = a;
  problem.B_own = Matrix::Zero(3, 1);
  problem.B_own(0, 0) = 1.0;
  problem.B_rest = Matrix::Zero(3, 1);
  problem.B_rest(1, 0) = 1.0;
  problem.C = Matrix::Zero(1, 3);
  problem.C(0, 0) = 1.0;
  problem.F_i.resize(1, 3);
  problem.F_i << 0.7, 0.0, -1.3;
  const ComplexVector zeros = invariantZeros(problem.A, problem.B_rest, problem.C);
  ASSERT_EQ(zeros.size(), 1);
  EXPECT_NEAR(zeros(0).real(), -4.0, 1e-10);
  const ObserverResult result = synthesizePolewise(problem, {});
  ASSERT_TRUE(result.ok) << result.message;
  ASSERT_EQ(result.observer.order, 1);
  EXPECT_NEAR(result.observer.E(0, 0), -4.0, 1e-10);
  EXPECT_NEAR(result.observer.L(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(result.observer.L(0, 2) / result.observer.L(0, 0), -2.0, 1e-10);
  // An x2 term in F cannot be realised: no admissible row sees x2.
  problem.F_i(0, 1) = 0.4;
  const ObserverResult impossible = synthesizePolewise(problem, {Complex(-2, 0)});
  EXPECT_FALSE(impossible.ok);
  EXPECT_NE(impossible.message.find("not spanned"), std::string::npos) << impossible.message;
}

TEST(Polewise, RejectsBadInput)
{
  const Plant plant = paperPlant();
  RobotProblem problem = plant.problem(0, paperF());
  problem.F_i(1, 2) = std::numeric_limits<double>::quiet_NaN();
  const ObserverResult nan_result = synthesizePolewise(problem, {});
  EXPECT_FALSE(nan_result.ok);
  EXPECT_NE(nan_result.message.find("NaN"), std::string::npos) << nan_result.message;
  problem = plant.problem(0, paperF());
  problem.C = Matrix::Identity(3, 5);
  EXPECT_FALSE(synthesizePolewise(problem, {}).ok);
  problem = plant.problem(0, paperF());
  EXPECT_FALSE(synthesizePolewise(problem, {Complex(1.0, 0)}).ok);  // unstable extra pole
  const std::vector<ObserverResult> batch = synthesizePolewiseAll(plant.A, plant.B, {plant.C[0]}, paperF(), {});
  ASSERT_FALSE(batch.empty());
  EXPECT_FALSE(batch[0].ok);
  Matrix nan_a = plant.A;
  nan_a(3, 0) = std::numeric_limits<double>::quiet_NaN();
  const std::vector<ObserverResult> nan_batch = synthesizePolewiseAll(nan_a, plant.B, plant.C, paperF(), {});
  ASSERT_EQ(nan_batch.size(), 2u);
  EXPECT_FALSE(nan_batch[0].ok);
  const std::vector<ObserverResult> wrong_f = synthesizePolewiseAll(plant.A, plant.B, plant.C, paperF().topRows(3), {});
  ASSERT_EQ(wrong_f.size(), 2u);
  EXPECT_FALSE(wrong_f[0].ok);
  EXPECT_FALSE(wrong_f[1].ok);
}

TEST(Kronecker, MinusFourIsSolvableAndMinusTwoMinusThreeIsNot)
{
  const Plant plant = paperPlant();
  const Matrix f = paperF();
  std::vector<FunctionalObserver> observers;
  for (size_t i = 0; i < 2; ++i)
  {
    const ObserverResult result =
        synthesizeKronecker(plant.problem(i, f), -4.0 * Matrix::Identity(2, 2), Matrix::Identity(2, 2));
    ASSERT_TRUE(result.ok) << result.message;
    EXPECT_TRUE(result.exact);
    EXPECT_EQ(result.observer.order, 2);
    EXPECT_LT(result.residuals.residual_20 + result.residuals.residual_21 + result.residuals.residual_22, 1e-12);
    observers.push_back(result.observer);
  }
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, observers);
  ASSERT_TRUE(loop.ok);
  EXPECT_LT(spectrumDistance(loop.eigenvalues, test_models::expectedClosedLoop(plant, f, observers)), 1e-8);

  Matrix e = Matrix::Zero(2, 2);
  e.diagonal() << -2, -3;
  const ObserverResult inconsistent = synthesizeKronecker(plant.problem(0, f), e, Matrix::Identity(2, 2));
  EXPECT_FALSE(inconsistent.ok);
  EXPECT_NE(inconsistent.message.find("rank M = 18, rank [M f] = 19"), std::string::npos) << inconsistent.message;
}

TEST(Kronecker, RejectsBadInput)
{
  const Plant plant = paperPlant();
  const RobotProblem problem = plant.problem(0, paperF());
  EXPECT_FALSE(synthesizeKronecker(problem, Matrix::Identity(2, 2), Matrix::Identity(2, 2)).ok);   // not Hurwitz
  EXPECT_FALSE(synthesizeKronecker(problem, -Matrix::Identity(2, 2), Matrix::Identity(3, 2)).ok);  // K size
  Matrix e = -Matrix::Identity(1, 1);
  e(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(synthesizeKronecker(problem, e, Matrix::Ones(2, 1)).ok);
}

TEST(Approximate, ConvergesAtTheZeroAndStallsElsewhere)
{
  const Plant plant = paperPlant();
  const RobotProblem problem = plant.problem(0, paperF());
  const ObserverResult at_zero = synthesizeApproximate(problem, -4.0 * Matrix::Identity(1, 1), 5, 3);
  ASSERT_TRUE(at_zero.ok) << at_zero.message;
  EXPECT_TRUE(at_zero.exact) << at_zero.message;
  EXPECT_LT(at_zero.residuals.residual_20 + at_zero.residuals.residual_21 + at_zero.residuals.residual_22, 1e-8);
  // The gauge keeps the observer from collapsing (L -> 0, K -> inf).
  const Matrix p_perp = Matrix::Identity(4, 4) - pseudoInverse(problem.C) * problem.C;
  EXPECT_NEAR((at_zero.observer.L * p_perp).squaredNorm(), 1.0, 1e-6);

  const ObserverResult off_zero = synthesizeApproximate(problem, -3.0 * Matrix::Identity(1, 1), 5, 3);
  ASSERT_TRUE(off_zero.ok) << off_zero.message;
  EXPECT_FALSE(off_zero.exact);
  EXPECT_GT(off_zero.residuals.residual_20 + off_zero.residuals.residual_21, 1e-3) << off_zero.message;
  EXPECT_NE(off_zero.message.find("not exact"), std::string::npos);
}

TEST(Approximate, RejectsBadInput)
{
  const Plant plant = paperPlant();
  const RobotProblem problem = plant.problem(0, paperF());
  EXPECT_FALSE(synthesizeApproximate(problem, Matrix::Identity(1, 1)).ok);  // not Hurwitz
  EXPECT_FALSE(synthesizeApproximate(problem, -Matrix::Identity(1, 1), 0).ok);
  const test_models::Plant big = test_models::chainPlant(100);
  const ObserverResult too_big =
      synthesizeApproximate(big.problem(0, Matrix::Zero(200, 299)), -4.0 * Matrix::Identity(2, 2));
  EXPECT_FALSE(too_big.ok);
  EXPECT_NE(too_big.message.find("too large"), std::string::npos) << too_big.message;
  RobotProblem bad = problem;
  bad.A(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(synthesizeApproximate(bad, -Matrix::Identity(1, 1)).ok);
}

/// The published observers (paper Section 4.2), as printed in the scenario file.
struct Published
{
  Matrix k, l, w, g;
};

std::vector<Published> publishedObservers(bool fix_k2_typo)
{
  Published r1, r2;
  r1.k.resize(2, 2);
  r1.k << 0.07055, 0.07055, 0.0634, 0.0634;
  r1.l.resize(2, 4);
  r1.l << 0, 2, 0, -1, 0, 2, 0, -1;
  r1.w.resize(2, 3);
  r1.w << -0.25, -0.339, 0.0098, 0, -1.0494, -1.1826;
  r1.g.resize(2, 3);
  r1.g << 0, 8, 4, 0, 8, 4;
  r2 = r1;
  r2.k << 0.0049, 0.0049, fix_k2_typo ? 0.54255 : 0.054255, 0.54255;
  r2.w << 0.25, 0.0372, 0.1411, 0, -3.534, -1.5376;
  return {r1, r2};
}

FunctionalObserver asStated(const Published& p)
{
  FunctionalObserver o;
  o.order = 2;
  o.E = -4.0 * Matrix::Identity(2, 2);
  o.K = p.k;
  o.L = p.l;
  o.W = p.w;
  o.G = p.g;
  return o;
}

/// The consistent reading: L on (h1, h2, theta_i, theta_j), W and G on (h1, h2, theta_i); mapped to
/// S = (theta1, theta2, h1, h2) and y_i = (theta_i, h1, h2).
FunctionalObserver asConsistent(const Published& p, int robot)
{
  FunctionalObserver o = asStated(p);
  const int own = robot, other = 1 - robot;
  for (int row = 0; row < 2; ++row)
  {
    o.L(row, 2) = p.l(row, 0);
    o.L(row, 3) = p.l(row, 1);
    o.L(row, own) = p.l(row, 2);
    o.L(row, other) = p.l(row, 3);
  }
  Eigen::PermutationMatrix<3> to_ours;
  to_ours.indices() << 1, 2, 0;  // column k of the printed matrix goes to position indices[k]
  o.W = p.w * to_ours.transpose();
  o.G = p.g * to_ours.transpose();
  return o;
}

TEST(PublishedObservers, StatedOrderingDoesNotSatisfyTheDesignEquations)
{
  const Plant plant = paperPlant();
  const Matrix f = paperF();
  const std::vector<Published> printed = publishedObservers(false);
  const ObserverResiduals r1 = observerResiduals(plant.problem(0, f), asStated(printed[0]));
  EXPECT_NEAR(r1.residual_20, 18.33, 0.01);
  EXPECT_NEAR(r1.residual_21, 2.121, 0.001);
  EXPECT_NEAR(r1.residual_22, 1.78, 0.01);
  const ObserverResiduals r2 = observerResiduals(plant.problem(1, f), asStated(printed[1]));
  EXPECT_NEAR(r2.residual_20, 18.33, 0.01);
  EXPECT_NEAR(r2.residual_21, 0.707, 0.001);
  EXPECT_NEAR(r2.residual_22, 4.67, 0.01);
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, {asStated(printed[0]), asStated(printed[1])});
  ASSERT_TRUE(loop.ok);
  EXPECT_NEAR(loop.spectral_abscissa, 0.321, 1e-3);  // unstable
}

TEST(PublishedObservers, ConsistentOrderingWithCorrectedGainIsExact)
{
  const Plant plant = paperPlant();
  const Matrix f = paperF();
  const std::vector<Published> corrected = publishedObservers(true);
  std::vector<FunctionalObserver> observers;
  for (int i = 0; i < 2; ++i)
  {
    const FunctionalObserver o = asConsistent(corrected[static_cast<size_t>(i)], i);
    const RobotProblem problem = plant.problem(static_cast<size_t>(i), f);
    const ObserverResiduals r = observerResiduals(problem, o);
    EXPECT_LT(r.residual_20, 1e-12) << "robot " << i;
    EXPECT_LT(r.residual_21, 1e-12) << "robot " << i;
    EXPECT_LT(r.residual_22, 1e-12) << "robot " << i;
    EXPECT_TRUE(residualsAreExact(problem, o, r));
    observers.push_back(o);
  }
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, observers);
  ASSERT_TRUE(loop.ok);
  EXPECT_LT(spectrumDistance(loop.eigenvalues, test_models::expectedClosedLoop(plant, f, observers)), 1e-8);
  // With the typo the consistent reading is still stable but realises another F: residual (22) = 1.09.
  const FunctionalObserver typo = asConsistent(publishedObservers(false)[1], 1);
  EXPECT_NEAR(observerResiduals(plant.problem(1, f), typo).residual_22, 1.09, 0.01);
}

TEST(ObserverChecks, SizeMismatchesAreReportedNotFatal)
{
  const Plant plant = paperPlant();
  const RobotProblem problem = plant.problem(0, paperF());
  FunctionalObserver wrong = asStated(publishedObservers(true)[0]);
  wrong.G = Matrix::Zero(2, 2);
  const ObserverResiduals r = observerResiduals(problem, wrong);
  EXPECT_TRUE(std::isinf(r.residual_20) && std::isinf(r.residual_21) && std::isinf(r.residual_22));
  EXPECT_FALSE(residualsAreExact(problem, wrong, r));
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, {wrong, wrong});
  EXPECT_FALSE(loop.ok);
  EXPECT_FALSE(loop.message.empty());
  EXPECT_EQ(loop.M.size(), 0);
  EXPECT_FALSE(closedLoop(plant.A, plant.B, plant.C, {wrong}).ok);
  FunctionalObserver nan_observer = asStated(publishedObservers(true)[0]);
  nan_observer.K(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isinf(observerResiduals(problem, nan_observer).residual_22));
  EXPECT_FALSE(closedLoop(plant.A, plant.B, plant.C, {nan_observer, nan_observer}).ok);
}

}  // namespace
}  // namespace observer_design

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
