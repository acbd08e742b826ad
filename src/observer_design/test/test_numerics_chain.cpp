// The N-robot chain (docs/observer_design.md, the model): LQR with Q = I, R = I, then an exact observer per robot.
#include "observer_design/numerics.h"
#include "test_numerics_models.h"

#include <gtest/gtest.h>

namespace observer_design
{
namespace
{
using Complex = std::complex<double>;
using test_models::chainPlant;
using test_models::Plant;

Matrix lqrFeedback(const Plant& plant)
{
  const Matrix b = plant.B_all();
  const FeedbackResult lqr =
      solveLqr(plant.A, b, Matrix::Identity(plant.A.rows(), plant.A.rows()), Matrix::Identity(b.cols(), b.cols()));
  EXPECT_TRUE(lqr.ok) << lqr.message;
  return lqr.F;
}

class ChainTest : public ::testing::TestWithParam<int>
{};

TEST_P(ChainTest, ExactObserversOfOrderAtMostTwoReproduceTheController)
{
  const int robots = GetParam();
  const Plant plant = chainPlant(robots);
  const Matrix f = lqrFeedback(plant);
  const std::vector<ObserverResult> results = synthesizePolewiseAll(plant.A, plant.B, plant.C, f, {});
  ASSERT_EQ(results.size(), static_cast<size_t>(robots));
  std::vector<FunctionalObserver> observers;
  for (int i = 0; i < robots; ++i)
  {
    const ObserverResult& result = results[static_cast<size_t>(i)];
    ASSERT_TRUE(result.ok) << "robot " << i << ": " << result.message;
    EXPECT_TRUE(result.exact);
    EXPECT_GE(result.observer.order, 1);
    EXPECT_LE(result.observer.order, 2) << "robot " << i;
    const ComplexVector poles = sortedEigenvalues(result.observer.E);
    EXPECT_LT(spectrumDistance(poles, ComplexVector::Constant(poles.size(), Complex(-4, 0))), 1e-8);
    observers.push_back(result.observer);
  }
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, observers);
  ASSERT_TRUE(loop.ok) << loop.message;
  EXPECT_LT(spectrumDistance(loop.eigenvalues, test_models::expectedClosedLoop(plant, f, observers)), 1e-8);
  EXPECT_LT(loop.spectral_abscissa, -0.3);
}

INSTANTIATE_TEST_SUITE_P(Robots, ChainTest, ::testing::Values(2, 3, 5, 8));

TEST(Chain, ThreeRobotsMatchTheReferenceSpectrumAndOrders)
{
  const Plant plant = chainPlant(3);
  const Matrix f = lqrFeedback(plant);
  ComplexVector controller(8);
  controller << -1.752, Complex(-1.473, 1.138), Complex(-1.473, -1.138), Complex(-1.470, 1.123),
      Complex(-1.470, -1.123), Complex(-1.146, 0.821), Complex(-1.146, -0.821), -1.005;
  EXPECT_LT(spectrumDistance(sortedEigenvalues(plant.A + plant.B_all() * f), controller), 1.5e-3);
  const std::vector<ObserverResult> results = synthesizePolewiseAll(plant.A, plant.B, plant.C, f, {});
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[0].observer.order, 2);
  EXPECT_EQ(results[1].observer.order, 1);
  EXPECT_EQ(results[2].observer.order, 2);
}

TEST(Chain, SingleRobotCallsMatchTheBatch)
{
  const Plant plant = chainPlant(5);
  const Matrix f = lqrFeedback(plant);
  const std::vector<ObserverResult> batch = synthesizePolewiseAll(plant.A, plant.B, plant.C, f, {});
  for (size_t i = 0; i < 5; ++i)
  {
    const ObserverResult single = synthesizePolewise(plant.problem(i, f), {});
    ASSERT_TRUE(single.ok) << single.message;
    EXPECT_EQ(single.observer.order, batch[i].observer.order);
    EXPECT_LT((single.observer.K * single.observer.L - batch[i].observer.K * batch[i].observer.L).norm(), 1e-8);
    EXPECT_LT((single.observer.W - batch[i].observer.W).norm(), 1e-8);
  }
}

TEST(Chain, LookAheadOneMovesTheZeroAndGivesFirstOrderObservers)
{
  // alpha = 0, beta = 1 (N = 5): zeros at -a/beta = -2 and p_i = 1 (docs/observer_design.md, poles at -a/beta).
  const Plant plant = chainPlant(5, 2.0, 0.0, 1.0);
  const Matrix f = lqrFeedback(plant);
  const std::vector<ObserverResult> results = synthesizePolewiseAll(plant.A, plant.B, plant.C, f, {});
  for (const ObserverResult& result : results)
  {
    ASSERT_TRUE(result.ok) << result.message;
    EXPECT_EQ(result.observer.order, 1);
    EXPECT_NEAR(result.observer.E(0, 0), -2.0, 1e-8);
  }
}

TEST(Chain, NegativeLookAheadHasNoStableExactObserver)
{
  const Plant plant = chainPlant(3, 2.0, 0.2, -0.5);
  const Matrix f = lqrFeedback(plant);
  const std::vector<ObserverResult> results = synthesizePolewiseAll(plant.A, plant.B, plant.C, f, {Complex(-3, 0)});
  bool any_failed = false;
  for (const ObserverResult& result : results)
  {
    if (!result.ok)
    {
      any_failed = true;
      EXPECT_NE(result.message.find("unstable"), std::string::npos) << result.message;
    }
  }
  EXPECT_TRUE(any_failed);
}

}  // namespace
}  // namespace observer_design

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
